"""The `nfdi simulate` and `nfdi reproduce` sub-commands write what they promise."""

from __future__ import annotations

import json

import pytest

from nfdi.cli import main
from nfdi.sim import Result


@pytest.mark.parametrize("controller", ["dnf", "ct", "pd", "slotine-li", "dnn"])
def test_simulate_two_link_every_controller(tmp_path, controller):
    """Each controller runs 1 s on the shipped arm; result, metrics and figures are written."""
    out = tmp_path / controller
    rc = main(["simulate", "--robot", "two_link", "--controller", controller, "--duration", "1",
               "--out", str(out)])
    assert rc == 0
    result = Result.load(out / "result.npz")
    assert result.q.shape == (51, 2)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "completed"
    assert (out / "errors.png").stat().st_size > 0 and (out / "torques.pdf").exists()


def test_simulate_ur5_dnf_with_html(tmp_path):
    """DNF on UR5 (additive rules, physical priors) for 0.5 s, with an HTML snapshot."""
    html = tmp_path / "ur5.html"
    rc = main(["simulate", "--robot", "ur5", "--controller", "dnf", "--duration", "0.5",
               "--out", str(tmp_path), "--no-figures", "--html", str(html)])
    assert rc == 0
    assert html.stat().st_size > 100_000
    assert Result.load(tmp_path / "result.npz").meta["plant_name"] == "ur5"


def test_simulate_reference_paper_needs_two_joints(tmp_path, capsys):
    """--reference paper on a 6-joint arm is a clear error, exit code 2."""
    rc = main(["simulate", "--robot", "ur5", "--reference", "paper", "--out", str(tmp_path)])
    assert rc == 2
    assert "two-joint arms" in capsys.readouterr().err


def test_reproduce_experiment_one(tmp_path, capsys):
    """`nfdi reproduce --experiment 1` writes both runs, metrics, summary and Figs. 1-2; it
    prints no warning: the state leaving the model's box is a summary line and a count."""
    rc = main(["reproduce", "--experiment", "1", "--out", str(tmp_path)])
    assert rc == 0
    err = capsys.readouterr().err
    assert "Warning" not in err and "warning" not in err, err
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert set(metrics) == {"exp1", "exp1_saturated"}
    last, first = (metrics["exp1"]["windows"][w]["rms"] for w in ("last_10s", "first_40s"))
    assert all(a < 0.5 * b for a, b in zip(last, first, strict=True))  # converges
    for stem in ("fig1_exp1_first40", "fig2_exp1_last10"):
        assert (tmp_path / f"{stem}.png").exists() and (tmp_path / f"{stem}.pdf").exists()
    summary = (tmp_path / "summary.md").read_text()
    assert "exp1_saturated" in summary
    # the printed last-10-s RMS, to the 3 digits the table shows (golden: 1.34, 1.06 mrad)
    assert "| exp1 | 1.34e-03, 1.06e-03 |" in summary
    # joint 1 at −20.58 rad/s at k = 1: outside the box's ±20 rad/s, 2 steps in all
    exp1_row = next(line for line in summary.splitlines() if line.startswith("| exp1 |"))
    assert metrics["exp1"]["outside_box"] == 2 and exp1_row.endswith("| 2 |")
    assert ("- exp1: the state left the sector model's box at k = 1 (joint 'joint1' velocity "
            "-20.58 rad/s ∉ [-20, 20]); 2 step(s) outside in all") in summary


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["reproduce", "--seed", "-1"], "argument --seed: expected an integer ≥ 0"),
        (["simulate", "--duration", "0"], "argument --duration: expected a finite number > 0"),
        (["extract", "two_link", "--velocity-limit", "-3"], "expected a finite number > 0"),
        (["compare", "--seeds", "0"], "argument --seeds: expected an integer ≥ 1"),
    ],
)
def test_bad_numbers_are_argparse_errors(argv, message, capsys):
    """Bad numeric options exit with status 2 and a message naming the option."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_simulate_errors_are_messages_not_tracebacks(tmp_path, capsys):
    """Locking a joint of two_link, or an HTML path in a missing folder: exit 2, a message."""
    assert main(["simulate", "--locked-joints", "joint9", "--out", str(tmp_path)]) == 2
    assert "no joints to lock" in capsys.readouterr().err
    rc = main(["simulate", "--controller", "pd", "--duration", "0.2", "--no-figures",
               "--out", str(tmp_path), "--html", str(tmp_path / "missing" / "x.html")])
    assert rc == 2
    assert "cannot write the snapshot" in capsys.readouterr().err


def test_simulate_starts_at_the_reference_velocity(tmp_path):
    """`nfdi simulate` starts --initial-offset rad off the reference at its velocity (as its
    --help says), not at rest."""
    rc = main(["simulate", "--robot", "two_link", "--controller", "pd", "--duration", "0.1",
               "--initial-offset", "0.2", "--out", str(tmp_path), "--no-figures"])
    assert rc == 0
    result = Result.load(tmp_path / "result.npz")
    assert result.q[0] - result.q_d[0] == pytest.approx([0.2, 0.2])
    assert result.qd[0] == pytest.approx(result.qd_d[0]) and abs(result.qd[0]).max() > 0.1


def test_simulate_prints_a_one_line_model_summary_and_the_model_with_v(tmp_path, capsys):
    """``nfdi simulate`` prints one line about the sector model; ``-v`` prints all of it."""
    argv = ["simulate", "--controller", "dnf", "--duration", "0.2", "--no-figures", "--out"]
    assert main([*argv, str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    line = [x for x in err.splitlines() if "sector model" in x]
    assert len(line) == 1 and "rules, δ = 0.02 s, certificate PASS" in line[0]
    assert "premises:" not in err
    assert main([*argv, str(tmp_path / "b"), "-v"]) == 0
    assert "premises:" in capsys.readouterr().err
