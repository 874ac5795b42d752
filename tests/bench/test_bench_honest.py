"""The figures beside the score (effort, start-up), the stricter "tracks", and the pages that
show the losses (nfdi.bench.cell_figures, leaderboard, losses, runs_csv, report)."""

from types import SimpleNamespace

import numpy as np
import pytest

from nfdi.bench.leaderboard import Cell, _delta_range, cells_of, outcome, win_tie_loss
from nfdi.bench.losses import losses_markdown
from nfdi.study.statistics import summarize


def _run(controller, score, *, scenario="nominal", tv=0.01, peak=1.0, status="completed",
         seed=0):
    ok = status == "completed"
    return {"key": f"{controller}-{scenario}-{seed}", "arm": "ur5", "scenario": scenario,
            "controller": controller, "seed": seed, "delta": 0.005, "control_delta": 0.005,
            "duration": 3.0, "status": status, "diverged_at": None if ok else 1.5,
            "score": score if ok else None, "n": 2, "joints": ["a", "b"],
            "metrics": {"saturation": 0.0, "saturation_first": 0.1, "rms": [score, score],
                        "max_error": [2 * score, score], "settling": [0.2, None],
                        "torque_variation": [tv, tv / 2], "sign_flips": [4.0, 2.0],
                        "peak_speed": [peak, 0.5]} if ok else {}}


def test_effort_metrics_count_variation_flips_and_peak_speed():
    """Σ|Δu|/s ÷ τ_max, Δu sign flips per second, first-second peak |q̇|/v̄ on a known signal."""
    from nfdi.bench.runs import effort_metrics
    from nfdi.bench.stresses import effort_limit_of
    from nfdi.bench.suite import suite_robot

    t = np.arange(0, 3.0 + 1e-9, 0.5)  # 6 steps: 0, 0.5, ..., 2.5 (+ the end 3.0)
    u = np.array([[0, 0], [0, 0], [1, 0], [0, 0], [1, 0], [3, 0]], dtype=float)
    qd = np.zeros((7, 2))
    qd[1] = [4.0, 0.0]  # t = 0.5 s: inside the first second
    res = SimpleNamespace(t=t, u=u, qd=qd, qd_d=np.zeros((7, 2)),
                          saturated=np.array([1, 0, 0, 0, 0, 0], dtype=bool))
    robot = suite_robot("two_link")
    m = effort_metrics(res, "two_link")
    tau = effort_limit_of("two_link", robot)
    # after 1 s: u1 = 1, 0, 1, 3 → |Δu| = 1, 1, 2 over 2 s; signs −, +, + → one flip
    assert m["torque_variation"][0] == pytest.approx(4.0 / 2.0 / tau[0])
    assert m["sign_flips"] == [0.5, 0.0]
    vmax = robot.velocity_limit[0] if np.isfinite(robot.velocity_limit[0]) else 1.0
    assert m["peak_speed"][0] == pytest.approx(4.0 / vmax)
    assert m["saturation_first"] == 0.5
    assert effort_metrics(res, None)["torque_variation"] is None


def test_tracks_needs_the_speed_and_the_variation_conditions():
    """3× ct-exact's variation and 1.5 v̄ bound "tracks"; in initial-error the speed is only
    reported; where ct-exact fails the median of the completing controllers is the reference."""
    recs = [_run("ct-exact", 0.001, tv=0.01), _run("pd-g", 0.002, tv=0.02),
            _run("dnf", 0.001, tv=0.05), _run("slotine-li", 0.001, peak=2.0)]
    cells = {c.controller: c for c in cells_of(recs)}
    assert cells["ct-exact"].variation_reference == 0.01
    assert cells["pd-g"].tracks and not cells["dnf"].tracks  # 0.05 > 3 × 0.01
    assert cells["dnf"].tracks_error and cells["dnf"].variation_ok is False
    assert not cells["slotine-li"].tracks and cells["slotine-li"].speed_ok is False
    assert (cells["dnf"].untracked_mark, cells["slotine-li"].untracked_mark) == (" ✗TV", " ✗q̇")
    raw = {c.controller: c for c in cells_of(
        [_run("slotine-li", 0.001, scenario="initial-error", peak=2.0),
         _run("ct-exact", 0.001, scenario="initial-error", status="diverged"),
         _run("pd-g", 0.001, scenario="initial-error", tv=0.004)])}
    assert raw["slotine-li"].tracks  # the speed is reported, not required, here
    assert raw["pd-g"].variation_reference == pytest.approx(0.007)  # median of 0.01, 0.004


def test_cells_without_the_new_figures_are_not_checked_on_them():
    """An older run without torque_variation / peak_speed: those figures are None (n/r) and
    do not decide "tracks"; the variation comes from chattering where that was recorded."""
    rec = _run("pd-g", 0.001)
    for k in ("torque_variation", "peak_speed", "sign_flips", "saturation_first"):
        rec["metrics"].pop(k)
    (cell,) = cells_of([rec])
    assert cell.peak_speed is None and cell.sign_flips is None and cell.tracks
    from nfdi.bench.leaderboard import ranked_tables

    text = ranked_tables([cell], {"ur5": 0.005})
    assert "not shown: TV, flips, q̇/v̄, sat₁." in text and "| TV |" not in text
    rec["metrics"]["chattering"] = [0.01, 0.0]
    (cell,) = cells_of([rec])
    from nfdi.bench.stresses import effort_limit_of
    from nfdi.bench.suite import suite_robot

    tau = effort_limit_of("ur5", suite_robot("ur5"))
    assert cell.torque_variation == pytest.approx(0.01 / 0.005 / tau[0])


def test_both_failed_is_not_a_tie_and_the_losses_are_said():
    """F (both failed) is counted apart from T; the paragraph names the arm and the rival."""
    fail = Cell("ur5", "nominal", 0.005, "dnf", 2, 2, summarize([]), None, None, (1.0, 2.0))
    other = Cell("ur5", "nominal", 0.005, "pid-g", 1, 1, summarize([]), None, None, (1.0,))
    assert outcome(fail, other) == "both failed"
    recs = [_run("dnf", 0.01, seed=s) for s in range(3)] + \
        [_run("pid-g", 0.001), _run("slotine-li", 0.0, status="diverged")]
    recs += [_run("ct-exact", 0.0001)]
    cells = cells_of(recs)
    text = win_tie_loss(cells, {"ur5": 0.005})
    assert "| pid-g | L | 0/0/1/0 |" in text and "| slotine-li | W | 1/0/0/0 |" in text
    said = losses_markdown(cells, {"ur5": 0.005})
    assert "on **ur5** to ct-exact (oracle), pid-g" in said
    assert "2 losses (1 to non-oracles)" in said
    from nfdi.bench.losses import best_rival_markdown

    row = "| ur5 | pid-g | 0.001 | 0.01 [0.01, 0.01] | L |"
    assert row in best_rival_markdown(cells, {"ur5": 0.005})


def test_delta_range_marks_the_failures_inside_it():
    assert _delta_range([0.002, 0.005, 0.02], [0.001, 0.002, 0.005, 0.01, 0.02]) == \
        "2–20 ms (✗ 10 ms)"
    assert _delta_range([0.005], [0.005]) == "5 ms" and _delta_range([], [0.005]) == "none"


def test_runs_csv_reads_back_into_the_same_cells(tmp_path):
    """write_runs_csv → read_runs_csv → the same cells' figures (the report rebuilt from a
    committed runs.csv.gz)."""
    import gzip

    from nfdi.bench.leaderboard import write_runs_csv
    from nfdi.bench.runs_csv import read_runs_csv

    recs = [_run("dnf", 0.01, seed=s) for s in range(3)] + [_run("pd-g", 0.0, status="diverged")]
    path = write_runs_csv(recs, tmp_path / "runs.csv")
    gz = tmp_path / "runs.csv.gz"
    gz.write_bytes(gzip.compress(path.read_bytes()))
    back = {c.controller: c for c in cells_of(read_runs_csv(gz))}
    want = {c.controller: c for c in cells_of(recs)}
    for name in ("dnf", "pd-g"):
        a, b = back[name], want[name]
        assert (a.failed, a.score.mean, a.torque_variation, a.peak_speed, a.settling) == \
            (b.failed, b.score.mean, b.torque_variation, b.peak_speed, b.settling)
    assert back["dnf"].settling == float("inf")  # joint b never settled


def test_report_colours_the_marks_and_lists_its_contents(tmp_path):
    """report.html: W/T/L/F cells classed, `code` as code, a contents list, the methods."""
    from nfdi.bench.report import write_outputs

    recs = [_run("dnf", 0.01, seed=s) for s in range(3)] + [_run("pd-g", 0.001)]
    for r in recs:
        r["default_delta"] = 0.005
    page = (write_outputs(recs, tmp_path, figures=True)["report.html"]).read_text()
    assert "<td class='wtl-L'>L</td>" in page and "td.wtl-L{" in page
    assert '<nav class="toc">' in page and 'href="#methods"' in page
    assert 'href="#where-the-dnf-loses"' in page and "Tuning budget" in page
    assert "`" not in page.split("<body>")[1].split("<img")[0]  # no Markdown left
    assert 'alt="pareto nominal"' in page
