"""Tests of the comparison harness (nfdi.study.compare) and the ``nfdi compare`` parser."""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json

import pytest

from nfdi.errors import ConfigError
from nfdi.study.compare import CONTROLLERS, SEEDED, plan_runs, run_comparison


def test_plan_runs_seeds_only_seeded_controllers():
    """Seeded controllers run once per seed, the others once per experiment."""
    specs = plan_runs((1, 2), 3)
    per_exp = len(SEEDED) * 3 + len(CONTROLLERS) - len(SEEDED)
    assert len(specs) == 2 * per_exp
    assert len({s.key for s in specs}) == len(specs)
    with pytest.raises(ConfigError, match="unknown controllers"):
        plan_runs((1,), 1, ["nope"])


def test_comparison_records_divergence_and_writes_as_it_goes(tmp_path):
    """A diverging DNN is recorded with its time; files exist; a rerun skips finished runs."""
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        rep = run_comparison((1,), 2, tmp_path, controllers=["dnn", "ct-perturbed"],
                             executor=pool, duration=1.0, figures=False, progress=False)
    status = {r["key"]: r for r in rep["records"]}
    assert status["exp1-dnn"]["status"] == "diverged"
    assert 0 < status["exp1-dnn"]["diverged_at"] < 1.0
    assert status["exp1-ct-perturbed-s1"]["status"] == "completed"
    assert (tmp_path / "runs" / "exp1-ct-perturbed-s0.npz").exists()
    doc = json.loads((tmp_path / "comparison.json").read_text())
    assert doc["runs_done"] == 3
    assert "diverged at t =" in (tmp_path / "comparison.md").read_text()
    row = next(r for r in rep["summary"] if r["controller"] == "ct-perturbed")
    stat = row["last10_rms"]  # 2 seeds: the bootstrap interval of nfdi.study.statistics
    assert stat["count"] == 2 and stat["min"] <= stat["ci_low"] <= stat["mean"]
    assert stat["mean"] <= stat["ci_high"] <= stat["max"]
    before = (tmp_path / "runs" / "exp1-dnn.json").stat().st_mtime_ns
    with cf.ThreadPoolExecutor(1) as pool:
        run_comparison((1,), 2, tmp_path, controllers=["dnn", "ct-perturbed"],
                       executor=pool, duration=1.0, figures=False, progress=False)
    assert (tmp_path / "runs" / "exp1-dnn.json").stat().st_mtime_ns == before


def test_resume_reruns_runs_made_with_other_settings(tmp_path):
    """A short smoke run on disk is not reused as the result of a longer comparison."""
    with cf.ThreadPoolExecutor(1) as pool:
        run_comparison((1,), 1, tmp_path, controllers=["pd-g"], executor=pool, duration=0.4,
                       figures=False, progress=False)
        rep = run_comparison((1,), 1, tmp_path, controllers=["pd-g"], executor=pool,
                             duration=1.0, figures=False, progress=False)
    record = rep["records"][0]
    assert record["spec"]["scenario"]["duration"] == 1.0
    assert record["metrics"]["duration"] == pytest.approx(1.0)


def test_comparison_writes_the_summary_as_csv_and_booktabs(tmp_path):
    """comparison.csv parses back to the summary's rows and means; comparison.tex is a
    booktabs table with one row per summary row."""
    import csv

    from nfdi.study.report import TABLE_COLUMNS

    with cf.ThreadPoolExecutor(1) as pool:
        rep = run_comparison((1,), 2, tmp_path, controllers=["ct-perturbed", "pd-g"],
                             executor=pool, duration=1.0, figures=False, progress=False)
    with open(tmp_path / "comparison.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    summary = rep["summary"]
    assert len(table) == len(summary) == 4  # 2 controllers × 2 joints
    titles = dict(TABLE_COLUMNS)
    for got, row in zip(table, summary, strict=True):
        assert (got["controller"], int(got["exp"]), int(got["joint"])) == (
            row["controller"], row["experiment"], row["joint"])
        assert int(got["completed"]) == row["completed"] == 2 - (row["controller"] == "pd-g")
        for name in ("last10_rms", "torque_rms", "chattering"):
            stat = row[name]
            assert float(got[f"{titles[name]} mean"]) == stat["mean"]
            std = got[f"{titles[name]} std"]
            assert (std == "") if stat.get("std") is None else float(std) == stat["std"]
    tex = (tmp_path / "comparison.tex").read_text()
    for rule in (r"\toprule", r"\midrule", r"\bottomrule"):
        assert tex.count(rule) == 1
    body = tex.split("\\midrule")[1].split("\\bottomrule")[0].strip().splitlines()
    assert [line.split(" & ")[0] for line in body] == [r["controller"] for r in summary]


def test_compare_cli_parser_registers():
    """``nfdi compare`` registers its options and handler."""
    from nfdi.cli import compare

    parser = argparse.ArgumentParser()
    compare.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["compare", "--experiment", "2", "--seeds", "3", "--out", "x"])
    assert (args.experiment, args.seeds, args.out) == ("2", 3, "x")
    assert args.func is compare.run


def test_last_10_s_figure_uses_the_planned_duration_and_marks_divergence():
    """Fig. 2/4 layout: [T − 10, T] of the planned T, a diverged DNN marked in the legend,
    y limits from the run that did not diverge."""
    import numpy as np

    from nfdi.errors import DivergenceWarning
    from nfdi.study import ArmSetup
    from nfdi.viz.plots import paper_figure

    arm = ArmSetup.paper()
    ok = arm.simulate("pd-g", duration=12.0, experiment=1)
    with pytest.warns(DivergenceWarning, match="dnn on 'two_link'"):
        diverged = arm.simulate("dnn", duration=12.0, experiment=1)
    assert diverged.meta["status"] == "diverged"
    assert diverged.t[-1] < 1.0
    fig = paper_figure({"PD": ok, "DNN": diverged}, "last10", duration=12.0)
    axes = fig.axes
    assert axes[0].get_xlim() == pytest.approx((2.0, 12.0))
    labels = [t.get_text() for t in fig.legends[0].get_texts()]  # legend outside the axes
    assert any(lab.startswith("DNN (diverged at t = 0.") for lab in labels)
    tail = np.abs(ok.error[ok.t >= 2.0 - 1e-9, 0])
    lo, hi = axes[0].get_ylim()
    assert hi - lo < 3 * (tail.max() * 2 + 1e-6)  # not stretched by the diverged run
