"""The suite's physical stresses (nfdi.bench.stresses), where the variant rows run, and the
leaderboard's best-of-two count."""

import json
import math

import numpy as np
import pytest

from nfdi.bench import plan
from nfdi.bench.leaderboard import Cell, cells_of, win_tie_loss
from nfdi.bench.stresses import SCENARIO_TABLE, SCENARIOS, scenario_table_markdown
from nfdi.study.statistics import summarize


def _built(scenario, controller="ct-exact", arm="two_link", delta=0.02):
    from nfdi.bench.suite import BenchSpec
    from nfdi.study.runner import build_run

    spec = BenchSpec(arm, controller, scenario, None, delta, 1.0).run_spec()
    return build_run(spec, spec.key)


def test_stresses_are_physical_and_the_same_for_every_controller():
    """Latency in seconds, the noise's σ_q̇ = √2 σ_q / 5 ms, encoder at 2^16 counts/rev
    differenced over δ; one period of delay is still the controller's own period."""
    for name, L in (("latency-1ms", 1e-3), ("latency-2ms", 2e-3), ("latency-5ms", 5e-3)):
        assert _built(name)[1].measurement_latency == pytest.approx(L, abs=1e-15)
    noise = _built("noise")[1].sensor_noise
    assert noise[2:] == pytest.approx((math.sqrt(2) * 1e-4 / 0.005,) * 2, rel=1e-12)
    assert noise[2] == pytest.approx(0.028, abs=5e-4)
    enc = _built("encoder")[1].encoder
    assert enc.counts_per_rev == 2**16 and enc.velocity == "difference"
    assert _built("delay-1-period")[1].measurement_delay == 1
    assert _built("delay")[1].measurement_delay == 1  # the earlier suite's name


def test_flexible_scenario_puts_every_joint_at_twenty_hertz():
    """The Pinocchio plant with motors B_l = max(D_ll(q_c), 0.05 max_j D_jj(q_c)) behind
    springs at 20 Hz damped at ζ = 0.05, sensed on the motor side; the controller is the rigid
    one (it knows neither B nor K)."""
    from nfdi.sim.flexible_plant import FlexibleJointPlant, resonance_hz
    from nfdi.study.setup import ArmSetup

    arm, _, ctrl, plant = _built("flexible")
    assert isinstance(plant, FlexibleJointPlant)
    D = np.diag(arm.robot.inertia(ArmSetup(arm.robot).centre))
    np.testing.assert_allclose(plant.B, np.maximum(D, 0.05 * D.max()), rtol=1e-12)
    assert plant.spec.spring_damping == 0.05 and plant.spec.measured_side == "motor"
    np.testing.assert_allclose(resonance_hz(plant.B, plant.K, D), 20.0, rtol=1e-12)
    assert ctrl.robot.fingerprint == _built("nominal")[2].robot.fingerprint


def test_so100_saturates_at_its_servos_torque():
    """so100: 3 N·m (Scenario.effort_limit), not the URDF's 35 N·m; other arms: the URDF's."""
    scen = _built("nominal", arm="so100", delta=0.005)[1]
    assert scen.effort_limit == 3.0
    assert _built("nominal")[1].effort_limit is None


def test_variants_run_only_in_their_scenarios():
    """X+pred rows in the latency scenarios only, X+obs and dnf-raw rows in encoder only; the
    default controller list adds every registered variant of a listed controller."""
    from nfdi.bench.suite import with_variants

    names = with_variants(("dnf", "pd-g"))
    assert {"dnf+pred", "dnf+obs", "pd-g+pred", "pd-g+obs"} <= set(names)
    assert "dnf-raw" in names  # the DNF without the estimate its default runs on an encoder
    specs = plan(["two_link"], names, ["nominal", "latency-2ms", "encoder"], 1, duration=1.0)
    where = {(s.controller, s.scenario) for s in specs}
    assert ("dnf+pred", "latency-2ms") in where and ("pd-g+obs", "encoder") in where
    assert {s for c, s in where if c == "dnf-raw"} == {"encoder"}
    assert not {(c, s) for c, s in where if c.endswith("+pred") and s != "latency-2ms"}
    assert not {(c, s) for c, s in where if c.endswith("+obs") and s != "encoder"}
    full = plan(["two_link"], scenarios=["latency-5ms"], seeds=1)
    assert {"dnf", "dnf+pred", "ct-perturbed+pred"} <= {s.controller for s in full}


def test_scenario_table_is_the_one_definition():
    """Every scenario has a row (name, definition, parameters), rendered in that order."""
    assert SCENARIOS == tuple(s.name for s in SCENARIO_TABLE)
    assert {"latency-1ms", "latency-2ms", "latency-5ms", "delay-1-period", "encoder", "noise",
            "flexible", "initial-error"} <= set(SCENARIOS) and "delay" not in SCENARIOS
    md = scenario_table_markdown()
    assert all(f"| `{s.name}` |" in md for s in SCENARIO_TABLE)
    assert "0.028 rad/s" in md and "so100 3 N·m" in md


def _cell(scenario, controller, values, failed=0):
    return Cell("ur5", scenario, 0.005, controller, len(values) + failed, failed,
                summarize(values), 0.0, 0.01, ())


def test_win_tie_loss_counts_the_better_of_x_and_its_variant():
    """dnf loses to slotine-li, dnf+pred beats slotine-li+pred and slotine-li: the DNF's side is
    dnf+pred, the rival's the better of its two (here slotine-li): a win, in one row."""
    cells = [_cell("latency-5ms", "dnf", [3.0, 3.1, 3.2]),
             _cell("latency-5ms", "dnf+pred", [1.0, 1.1, 1.2]),
             _cell("latency-5ms", "slotine-li", [2.0, 2.1, 2.2]),
             _cell("latency-5ms", "slotine-li+pred", [2.5, 2.6, 2.7], failed=1)]
    text = win_tie_loss(cells, {"ur5": 0.005})
    assert "| slotine-li / slotine-li+pred | W | 1/0/0/0 |" in text
    assert "dnf+pred |" not in text  # no row of its own
    worse = [c for c in cells if c.controller != "dnf+pred"]
    assert "| slotine-li / slotine-li+pred | L | 0/0/1/0 |" in win_tie_loss(worse, {"ur5": 0.005})


def test_encoder_counts_the_better_of_dnf_and_dnf_raw():
    """In encoder the DNF's side is the better of dnf (its estimate) and dnf-raw (without)."""
    from nfdi.bench.leaderboard import _families

    fam = _families({"dnf", "dnf+obs", "dnf-raw", "slotine-li", "slotine-li+obs"})
    assert fam["dnf"] == ["dnf", "dnf+obs", "dnf-raw"] and "dnf-raw" not in fam
    cells = [_cell("encoder", "dnf", [3.0, 3.1, 3.2]),
             _cell("encoder", "dnf-raw", [1.0, 1.1, 1.2]),
             _cell("encoder", "slotine-li", [2.0, 2.1, 2.2])]
    text = win_tie_loss(cells, {"ur5": 0.005})
    assert "DNF: the better of dnf, dnf-raw" in text and "| slotine-li | W | 1/0/0/0 |" in text


def test_old_delay_folders_still_report(tmp_path):
    """A run saved under the earlier name ``delay`` loads for ``delay-1-period`` and reports
    under it."""
    from nfdi.bench.runs import load_records

    spec = plan(["two_link"], ["pd-g"], ["delay-1-period"], 1, duration=1.0)[0]
    old_key = spec.key.replace("-delay-1-period-", "-delay-")
    (tmp_path / "runs").mkdir()
    record = {"key": old_key, "controller": "pd-g", "seed": None, "status": "completed",
              "arm": "two_link", "scenario": "delay", "bench_delta": 0.02, "duration": 1.0,
              "summary": {"score": 1e-3, "n": 2, "metrics": {"saturation": 0.0,
                                                            "rms": [1e-3, 1e-3]}}}
    (tmp_path / "runs" / f"{old_key}.json").write_text(json.dumps(record))
    rows = load_records([spec], tmp_path)
    assert [r["scenario"] for r in rows] == ["delay-1-period"]
    assert [c.scenario for c in cells_of(rows)] == ["delay-1-period"]
