"""The benchmark suite (nfdi.bench: suite, runs, step_times, leaderboard, report) and
``nfdi bench``."""

import csv
import json

import numpy as np
import pytest

from nfdi.bench import DELTAS, plan
from nfdi.bench.leaderboard import Cell, compare
from nfdi.cli import main
from nfdi.study.statistics import summarize


def test_quick_plan_has_the_stated_size():
    """Quick tier: 3 arms × 2 scenarios × (2 seeded controllers × 2 seeds + pd-g once)."""
    specs = plan(tier="quick")
    assert len(specs) == 3 * 2 * (2 * 2 + 1)
    assert {s.duration for s in specs} == {3.0}


def test_delta_sweep_plans_every_period_and_reuses_the_default():
    """The sweep runs the nominal scenario at each δ; its default-δ runs are the nominal's."""
    specs = plan(["ur5"], ["pd-g", "dnn-1ms"], ["nominal", "delta-sweep"], 2)
    deltas = sorted(s.delta for s in specs if s.controller == "pd-g")
    assert deltas == sorted(DELTAS)  # pd-g once per δ (5 ms: the nominal run's key)
    assert sum(s.controller == "dnn-1ms" for s in specs) == 1  # dnn-1ms is not swept
    assert sum(s.controller == "dnn-1ms" for s in specs) == 1


def _cell(values, failed=0, name="x"):
    return Cell("ur5", "nominal", 0.005, name, len(values) + failed, failed, summarize(values),
                0.0, 0.01, ())


def test_win_tie_loss_follow_the_intervals():
    """Disjoint intervals decide; overlapping ones tie; a failed cell loses."""
    low = _cell([1.0, 1.1, 1.2, 1.05])
    high = _cell([2.0, 2.1, 2.2, 2.05])
    assert compare(low, high) == "win" and compare(high, low) == "loss"
    assert compare(low, _cell([1.1])) == "tie"  # a point inside the interval
    assert compare(low, _cell([1.0, 2.0], failed=1)) == "win"
    assert compare(_cell([], failed=2), _cell([], failed=1)) == "tie"


@pytest.mark.roundoff  # re-timed = fresh extraction to 1e-12
def test_arm_model_at_another_delta_equals_a_fresh_extraction():
    """ArmSetup re-times its one extraction for δ: rules and physical priors equal a fresh
    extraction (and fit) at δ, and the DNF accepts them."""
    from nfdi.control.dnf import DNFController
    from nfdi.fuzzy import extract_sector_model
    from nfdi.study.setup import ArmSetup

    arm = ArmSetup("two_link")
    arm.priors("physical", seed=3)  # fitted at the arm's δ = 0.02 s, then re-timed
    moved = arm.model_at(0.01)
    fresh = extract_sector_model(arm.robot, arm.box, delta=0.01, samples=2048, seed=0)
    for name in ("M", "A", "b"):
        np.testing.assert_allclose(getattr(moved.rules, name), getattr(fresh.rules, name),
                                   rtol=1e-12, atol=1e-12)
    assert moved.alpha_M_estimate == pytest.approx(fresh.alpha_M_estimate, rel=1e-12)
    priors, direct = arm.priors("physical", seed=3, delta=0.01), fresh.physical_priors(0.5, 3)
    for name in ("M", "A", "b"):
        np.testing.assert_allclose(getattr(priors, name), getattr(direct, name), rtol=1e-12,
                                   atol=1e-12)
    DNFController(moved, priors, arm.gains("dnf")["gains"].replace(delta=0.01))


def test_bench_cli_writes_every_output_and_resumes(tmp_path):
    """nfdi bench: tidy runs.csv, summary, leaderboard with the oracle label, report; resume."""
    out = tmp_path / "b"
    argv = ["bench", "--arms", "two_link", "--controllers", "ct-exact", "ct-perturbed",
            "--scenarios", "nominal", "--seeds", "2", "--duration", "1.5", "--workers", "1",
            "--out", str(out), "--no-timing"]
    assert main(argv) == 0
    for name in ("runs.csv", "summary.csv", "leaderboard.md", "leaderboard.tex",
                 "report.html"):
        assert (out / name).stat().st_size > 0, name
    rows = list(csv.DictReader(open(out / "runs.csv")))
    assert len(rows) == 3 * 2  # 3 runs × 2 joints
    board = (out / "leaderboard.md").read_text()
    assert "ct-exact (oracle)" in board
    run_file = next((out / "runs").glob("*ct-exact*.json"))
    before = json.loads(run_file.read_text())["wall_time"]
    assert main(argv) == 0  # resumed: nothing re-run
    assert json.loads(run_file.read_text())["wall_time"] == before
    assert "data:image/png;base64," in (out / "report.html").read_text()


def test_scenarios_carry_their_documented_stresses():
    """Payload 20 % of the moving mass at the tool at T/2; friction 0.5 %/1 % of τ_max; noise;
    one period of delay; MuJoCo with armature and damping; the soft start everywhere but in
    initial-error — as the runs build them (the other stresses: test_bench_stresses.py)."""
    from nfdi.bench.suite import BenchSpec, moving_mass
    from nfdi.study.runner import build_run

    def built(scenario, controller="ct-exact"):
        spec = BenchSpec("two_link", controller, scenario, None, 0.02, 10.0).run_spec()
        return build_run(spec, spec.key)

    _, scen, ct, _ = built("payload")
    pay = scen.payload_changes[0]
    assert pay.time == pytest.approx(5.0) and pay.point_mass == pytest.approx(0.2 * 16.25)
    assert moving_mass(ct.robot) == pytest.approx(16.25)
    assert ct.robot.fingerprint == built("nominal")[2].robot.fingerprint  # not told
    fric = built("friction")[1].joint_friction
    assert fric.viscous == (5.0, 5.0) and fric.coulomb == (10.0, 10.0)
    assert built("noise")[1].sensor_noise == pytest.approx((1e-4, 1e-4, 0.028284, 0.028284),
                                                           rel=1e-4)
    assert built("delay-1-period")[1].measurement_delay == 1
    assert built("nominal")[1].saturate and built("delay-1-period")[1].saturate
    plant = built("mujoco")[3]
    assert type(plant).__name__ == "MuJoCoPlant"
    from nfdi.study.setup import SOFT_START

    assert built("initial-error")[1].soft_start == 0.0  # the raw start: the transient kept
    assert built("nominal")[1].soft_start == built("friction")[1].soft_start == SOFT_START


def test_step_time_pass_times_every_controller_in_this_process():
    """The single-process timing pass gives a median step time (µs) per arm and controller."""
    from nfdi.bench import step_times

    table = step_times(["two_link"], ["pd-g", "ct-perturbed"], duration=0.4)
    assert set(table["two_link"]) == {"pd-g", "ct-perturbed"}
    assert all(0.0 < v < 1e5 for v in table["two_link"].values())


def test_step_time_pass_times_a_hand_tuned_row_on_its_own_arm_only(monkeypatch):
    """dnf-hand (two_link's hand-tuned DNF) is timed on two_link only, as the suite plans it;
    another arm's row leaves it out (timing it there raised: ur5 has no hand-tuned gains)."""
    import importlib

    module = importlib.import_module("nfdi.bench.step_times")  # not nfdi.bench's function
    timed = []
    monkeypatch.setattr(module, "_median_step_us", lambda arm, c, *a: timed.append((arm, c)) or 1.0)
    table = module.step_times(["two_link", "ur5"], ["dnf", "dnf-hand"])
    assert table == {"two_link": {"dnf": 1.0, "dnf-hand": 1.0}, "ur5": {"dnf": 1.0}}
    assert ("ur5", "dnf-hand") not in timed


def test_tuning_scenario_has_the_test_scenarios_soft_start():
    """The tuning scenario uses the same initial-error policy (the ArmSetup's soft start)."""
    from nfdi.bench.tuning import tuning_scenario
    from nfdi.study.setup import SOFT_START, ArmSetup

    scenario = tuning_scenario(ArmSetup("two_link"), seed=100)
    assert scenario.soft_start == SOFT_START and scenario.x0 is not None


def test_tuning_raw_start_runs_decide_admissibility_not_the_score():
    """A candidate whose raw-start run diverged is not admissible; its scored runs alone give
    the score, and a raw-start run is the short, soft-start-free scenario."""
    from nfdi.bench.tuning import RAW_START_DURATION, _candidate_summary, tuning_scenario
    from nfdi.study.setup import ArmSetup

    scored = [{"seed": 100, "diverged": False, "rms": [1e-3, 3e-3], "saturation": 0.0,
               "diverged_at": None}]
    ok_raw = [{"seed": 100, "raw_start": True, "diverged": False, "diverged_at": None}]
    bad_raw = [{"seed": 100, "raw_start": True, "diverged": True, "diverged_at": 0.005}]
    good = _candidate_summary(1.0, scored + ok_raw)
    assert good["admissible"] and good["score"] == pytest.approx(2e-3)
    bad = _candidate_summary(1.0, scored + bad_raw)
    assert not bad["admissible"] and bad["diverged"]
    raw = tuning_scenario(ArmSetup("two_link"), seed=100, raw_start=True)
    assert raw.soft_start == 0.0 and raw.duration == RAW_START_DURATION


def test_tuning_meets_criterion_reads_the_scored_runs_only():
    """A search record whose chosen candidate has raw-start runs (no RMS) still gets its
    verdict from the scored runs."""
    from nfdi.bench.tuning import _candidate_summary, meets_criterion

    scored = [{"seed": 100, "diverged": False, "rms": [1e-3, 3e-3], "saturation": 0.0,
               "diverged_at": None}]
    raw = [{"seed": 100, "raw_start": True, "diverged": False, "diverged_at": None}]
    cands = [_candidate_summary(s, scored + raw) for s in (1.0, 2.0)]
    assert meets_criterion({"candidates": cands})
    far = [{**scored[0], "rms": [1e-3, 0.2]}]
    assert not meets_criterion({"candidates": [_candidate_summary(1.0, far + raw)]})
