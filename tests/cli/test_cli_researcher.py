"""`nfdi simulate` with a researcher's own reference (CSV, min-jerk) and stresses."""

from __future__ import annotations

import json

import numpy as np

from nfdi.cli import main
from nfdi.sim import MinimumJerkReference, Result
from nfdi.sim.tabulated import write_trajectory_csv


def test_ur5_tracks_a_minjerk_csv_from_the_cli(tmp_path, ur5):
    """A min-jerk move written as CSV (t, q only) is tracked on UR5 (computed torque, exact)."""
    lo, hi = ur5.position_lower, ur5.position_upper
    start = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
    move = MinimumJerkReference(start, start + 0.4, move_time=1.0, start_time=0.2)
    csv_path = write_trajectory_csv(tmp_path / "move.csv", move, np.linspace(0, 1.5, 151),
                                    derivatives=0)
    out = tmp_path / "run"
    rc = main(["simulate", "--robot", "ur5", "--controller", "ct", "--model", "exact",
               "--duration", "1.5",
               "--reference", str(csv_path), "--initial-offset", "0", "--out", str(out),
               "--no-figures"])
    assert rc == 0
    r = Result.load(out / "result.npz")
    q_d, _, _ = move.sample(r.t)
    np.testing.assert_allclose(r.q_d, q_d, atol=1e-4)  # the spline reproduces the move
    assert np.abs(r.q[-1] - (start + 0.4)).max() < 0.05  # and the arm arrives
    assert r.meta["scenario"]["reference"]["kind"] == "tabulated"


def test_stresses_reach_the_scenario_and_metrics(tmp_path, two_link):
    """--noise-q/-v, --delay-steps, --payload KG@T and min-jerk are echoed and applied."""
    out = tmp_path / "stress"
    rc = main(["simulate", "--controller", "pd", "--duration", "1", "--reference", "minjerk",
               "--goal", "0.5,-0.5", "--move-time", "0.8", "--noise-q", "0.001",
               "--noise-v", "0.01", "--delay-steps", "2", "--payload", "1.5@0.4",
               "--out", str(out), "--no-figures"])
    assert rc == 0
    sc = Result.load(out / "result.npz").meta["scenario"]
    assert sc["sensor_noise"] == [0.001, 0.001, 0.01, 0.01] and sc["measurement_delay"] == 2
    assert sc["measurement_latency"] == 0.04  # 2 δ at the two-link arm's δ = 20 ms
    assert sc["payload_changes"][0]["point_mass"] == 1.5 and sc["reference"]["kind"] == "minjerk"
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["stresses"]["payload"]["time"] == 0.4
    assert metrics["stresses"]["payload"]["link"] == two_link.end_effector_frame


def test_bad_reference_file_is_a_clear_error(tmp_path, capsys):
    """A CSV with a NaN names file, row and column; exit code 2."""
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1,q2\n" + "".join(f"{0.1 * j:g},0,0\n" for j in range(9)) + "0.9,nan,0\n")
    rc = main(["simulate", "--controller", "pd", "--reference", str(bad), "--duration", "0.5",
               "--out", str(tmp_path / "o")])
    assert rc == 2
    assert "bad.csv: row 11, column 'q1'" in capsys.readouterr().err


def test_payload_option_parsing():
    """KG and KG@T parse; nonsense is a ConfigError naming the option."""
    import pytest

    from nfdi.cli._stress import parse_payload
    from nfdi.errors import ConfigError

    assert parse_payload("2.5") == (2.5, 0.0) and parse_payload("1@10") == (1.0, 10.0)
    assert parse_payload(None) is None
    for bad in ("x", "-1", "1@-2", "1@y"):
        with pytest.raises(ConfigError, match="--payload"):
            parse_payload(bad)


def test_reproduce_figures_overlay_dnn_and_write_diagnostics(tmp_path, two_link, monkeypatch):
    """With DNN runs, Figs. 1–4 carry both labelled curves; diagnostics figures are written."""
    from nfdi.cli.reproduce import _write_figures
    from nfdi.control import DNFController, DNFGains
    from nfdi.control.baselines import DNNController
    from nfdi.fuzzy import extract_sector_model
    from nfdi.sim import paper_experiment, simulate

    sc = paper_experiment(1).replace(duration=0.4, disturbances=())
    model = extract_sector_model(two_link, delta=0.02, premises="paper")
    dnf = simulate(two_link, DNFController(model, model.exact_priors(), DNFGains.tuned()), sc)
    dnn = simulate(two_link, DNNController.two_link(0.001), sc.replace(delta=0.001))
    import nfdi.viz.plots as plots

    seen = []
    real = plots.paper_figure
    monkeypatch.setattr(plots, "paper_figure", lambda runs, *a, **k: seen.append(list(runs))
                        or real(runs, *a, **k))
    _write_figures({"exp1": dnf}, {"exp1": dnn}, tmp_path)
    assert seen == [["DNF (δ = 20 ms)", "DNN (δ = 1 ms)"]] * 2
    assert (tmp_path / "fig1_exp1_first40.png").exists()
    assert (tmp_path / "diagnostics_exp1.pdf").exists()
    assert not (tmp_path / "fig3_exp2_first40.png").exists()


def test_delta_sweep_takes_the_gain_rule_and_records_it(tmp_path, two_link):
    """simulate --delta 0.01 on the two-link arm: the rule's gains at 0.01 s, in metrics.json."""
    from nfdi.fuzzy import StateBox
    from nfdi.study.presets import rule_gains

    out = tmp_path / "d10"
    rc = main(["simulate", "--controller", "dnf", "--delta", "0.01", "--duration", "0.5",
               "--out", str(out), "--no-figures"])
    assert rc == 0
    used = json.loads((out / "metrics.json").read_text())["controller"]["gains"]
    want = rule_gains(two_link, StateBox.from_robot(two_link), "dnf", 0.01).to_dict()
    assert used == want and used["delta"] == 0.01
    assert used["lam"] != [23.0, 25.0]  # the paper's Λ (for δ = 20 ms) is rescaled, not kept


def test_soft_start_and_effort_limit_reach_the_scenario_and_the_gains(tmp_path, capsys, ur5):
    """--soft-start T_S and --effort-limit TAU set the scenario's fields; the clip and the
    controller's gain rule use the limit; the default is the ArmSetup's 0.5-s soft start."""
    out = tmp_path / "soft"
    rc = main(["simulate", "--robot", "ur5", "--controller", "ct", "--duration", "0.5",
               "--soft-start", "0.3", "--effort-limit", "20", "--out", str(out), "--no-figures"])
    assert rc == 0
    r = Result.load(out / "result.npz")
    sc = r.meta["scenario"]
    assert sc["soft_start"] == 0.3 and sc["effort_limit"] == 20.0
    assert np.abs(r.u).max() <= 20.0 and r.q_blend is not None
    default = main(["simulate", "--robot", "ur5", "--controller", "ct", "--duration", "0.5",
                    "--out", str(tmp_path / "default"), "--no-figures"])
    assert default == 0
    plain = Result.load(tmp_path / "default" / "result.npz")
    assert plain.meta["scenario"]["soft_start"] == 0.5 and plain.meta["scenario"][
        "effort_limit"] is None
    kp, kp_urdf = (np.array(x.meta["controller"]["kp"]) for x in (r, plain))
    assert np.all(kp <= kp_urdf) and np.any(kp < kp_urdf)  # designed for 20 N·m
    rc = main(["simulate", "--effort-limit", "1,2,3", "--out", str(tmp_path / "bad")])
    assert rc == 2 and "--effort-limit needs one value or 2" in capsys.readouterr().err


def test_encoder_flags_reach_the_scenario_and_the_dnf_estimates(tmp_path):
    """--encoder-counts sets Scenario.encoder (differenced velocity by default), echoed in
    metrics.json; the dnf, told its sensor, runs the velocity estimate; --velocity-estimate
    off runs it without."""
    out = tmp_path / "enc"
    rc = main(["simulate", "--controller", "dnf", "--duration", "0.4", "--encoder-counts",
               "65536", "--out", str(out), "--no-figures"])
    assert rc == 0
    sc = Result.load(out / "result.npz").meta["scenario"]
    assert sc["encoder"] == {"counts_per_rev": 65536.0, "metres_per_count": None,
                             "velocity": "difference", "velocity_cutoff": None}
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["stresses"]["encoder"]["counts_per_rev"] == 65536.0
    assert metrics["controller"]["velocity_estimate"]["kind"] == "extended-state observer"
    assert metrics["controller"]["gains"]["alpha_M_margin"] == 2.0
    raw = tmp_path / "raw"
    rc = main(["simulate", "--controller", "dnf", "--duration", "0.4", "--encoder-counts",
               "65536", "--velocity-estimate", "off", "--out", str(raw), "--no-figures"])
    assert rc == 0
    assert "velocity_estimate" not in json.loads((raw / "metrics.json").read_text())["controller"]
