"""Tables and figures of studies (the only module of ``nfdi.study`` that imports ``nfdi.viz``).

- :func:`summarize` / :func:`markdown_table`: the comparison table (controller × experiment ×
  joint; mean and [min, max] over the prior seeds), from the runs' typed metrics;
- :func:`write_comparison`: ``comparison.json``, ``comparison.md`` and the same summary rows as
  ``comparison.csv`` and ``comparison.tex`` (``booktabs``, :mod:`nfdi.study.tables`), written
  atomically;
- :func:`write_paper_figures`: the paper's Figs. 1–4 (first 40 s and last 10 s of each
  experiment) with DNF and the DNN baseline overlaid. The windows are taken from the
  *planned* duration T ([0, 40] and [T − 10, T]); a diverged run is drawn until it diverged,
  marked on the axes and "(diverged at t = …)" in the legend, and the axis limits come from
  the runs that did not diverge; every run in its controller's style (:mod:`nfdi.viz.style`).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.sim.run_metrics import Metrics

__all__ = ["FIELDS", "TABLE_COLUMNS", "markdown_table", "summarize", "table_rows",
           "write_comparison", "write_paper_figures"]


def _window_rms(name: str) -> Any:
    return lambda m, j: m.windows[name].rms[j] if name in m.windows else np.nan


def _window_max(name: str) -> Any:
    return lambda m, j: m.windows[name].max[j] if name in m.windows else np.nan


#: The table's figures: (name, column title, value of joint j from a run's Metrics).
FIELDS = (
    ("last10_rms", "last-10-s RMS [rad]", _window_rms("last_10s")),
    ("first40_rms", "first-40-s RMS [rad]", _window_rms("first_40s")),
    ("settling", "settles to 0.02 rad [s]", lambda m, j: m.settling_time[j]),
    ("dist_max", "max |e| in disturbance [rad]", _window_max("disturbance")),
    ("recovery", "recovery [s]", lambda m, j: m.recovery_time[j]),
    ("torque_rms", "τ RMS [N·m]", lambda m, j: m.torque_rms[j]),
    ("torque_peak", "τ peak [N·m]", lambda m, j: m.torque_peak[j]),
    ("chattering", "chattering [N·m/step]", lambda m, j: m.chattering[j]),
)


def _stat(values: list[float], intervals: bool) -> dict[str, Any]:
    from nfdi.study.statistics import summarize as summary_of

    got = [v for v in values if np.isfinite(v)]
    out: dict[str, Any] = {"mean": float(np.mean(got)) if got else None,
                           "min": float(np.min(got)) if got else None,
                           "max": float(np.max(got)) if got else None, "count": len(got)}
    if intervals:
        s = summary_of(got)
        out.update(std=s.std, ci_low=s.ci_low, ci_high=s.ci_high)
    return out


def summarize(records: Iterable[dict[str, Any]], order: Sequence[str] = (), *,
              intervals: bool = True) -> list[dict[str, Any]]:
    """Rows (controller × experiment × joint): mean, min and max over completed seeds.

    Each row: controller, experiment, joint, runs, completed, diverged_at (list), errors,
    step_time_us (median over runs of the per-run median), delta, and for every field of
    :data:`FIELDS` ``{name: {"mean", "min", "max", "count"}}``, with ``intervals`` also
    ``std``, ``ci_low``, ``ci_high`` (:func:`nfdi.study.statistics.summarize`: the 95 %
    percentile-bootstrap interval of the mean over the seeds; None for one seed).
    ``recovery`` counts only runs that recovered (``recovered`` says how many).
    """
    groups: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for rec in records:
        groups.setdefault((rec["controller"], rec.get("experiment", 0)), []).append(rec)
    rank = {c: i for i, c in enumerate(order)}
    rows = []
    for ctrl, exp in sorted(groups, key=lambda k: (k[1], rank.get(k[0], len(rank)), k[0])):
        recs = groups[(ctrl, exp)]
        done = [Metrics.from_dict(r["metrics"]) for r in recs if r.get("status") == "completed"]
        timed = [Metrics.from_dict(r["metrics"]).step_time_median for r in recs
                 if r.get("metrics")]
        timed = [s for s in timed if np.isfinite(s)]
        n = done[-1].n if done else 2
        for j in range(n):
            row: dict[str, Any] = {
                "controller": ctrl, "experiment": exp, "joint": j + 1, "runs": len(recs),
                "completed": len(done),
                "diverged_at": sorted(r.get("diverged_at") for r in recs
                                      if r.get("status") == "diverged"),
                "errors": [r.get("error") for r in recs if r.get("status") == "error"],
                "step_time_us": float(np.median(timed)) * 1e6 if timed else None,
                "delta": recs[0].get("delta"),
            }
            for name, _, value in FIELDS:
                row[name] = _stat([float(value(m, j)) for m in done], intervals)
            row["recovered"] = row["recovery"]["count"]
            rows.append(row)
    return rows


def _fmt(stat: dict[str, Any], digits: int = 3, spread: bool = False) -> str:
    if stat["mean"] is None:
        return "—"
    text = f"{stat['mean']:.{digits}g}"
    if spread and stat["count"] > 1 and stat["max"] > stat["min"]:
        text += f" [{stat['min']:.{digits}g}, {stat['max']:.{digits}g}]"
    return text


def _runs_cell(r: dict[str, Any]) -> str:
    ok = f"{r['completed']}/{r['runs']}"
    if r["diverged_at"]:
        times = ", ".join(f"{t:.2f}" if t is not None else "?" for t in r["diverged_at"])
        ok += f" (diverged at t = {times} s)"
    if r["errors"]:
        ok += f" ({len(r['errors'])} errors)"
    return ok


def _interval(stat: dict[str, Any]) -> str:
    if stat.get("ci_low") is None:
        return "—"
    return f"[{stat['ci_low']:.3g}, {stat['ci_high']:.3g}]"


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """The comparison table (controller × experiment × joint), means over seeds.

    Seeded controllers show the mean and [min, max] over seeds of the tracking figures; a
    recovery time counts only the runs that recovered ("n/N rec."); diverged runs show the
    time of divergence; the last column is the bootstrap interval of the last-10-s RMS
    (seeded controllers, when :func:`summarize` computed intervals).
    """
    head = ["controller", "δ [ms]", "exp", "joint", "runs ok", *[t for _, t, _ in FIELDS],
            "step [µs]", "last-10-s RMS, 95 % CI of the mean"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        rec = _fmt(r["recovery"], 3, spread=True)
        if r["dist_max"]["count"] and r["recovered"] < r["completed"]:
            rec += f" ({r['recovered']}/{r['completed']} rec.)"
        settle = _fmt(r["settling"], 3, spread=True)
        if r["settling"]["count"] < r["completed"]:
            settle += f" ({r['settling']['count']}/{r['completed']} settled)"
        cells = [r["controller"], f"{(r['delta'] or 0) * 1e3:g}", str(r["experiment"]),
                 str(r["joint"]), _runs_cell(r),
                 _fmt(r["last10_rms"], 3, True), _fmt(r["first40_rms"], 3, True),
                 settle, _fmt(r["dist_max"], 3, True), rec, _fmt(r["torque_rms"], 4),
                 _fmt(r["torque_peak"], 4), _fmt(r["chattering"], 3),
                 "—" if r["step_time_us"] is None else f"{r['step_time_us']:.1f}",
                 _interval(r["last10_rms"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


#: Columns of ``comparison.csv`` / ``comparison.tex`` (:func:`table_rows`; a figure of
#: :data:`FIELDS` is a Summary: mean, std, 95 % interval in CSV, mean ± std in LaTeX). The
#: titles are ASCII so that the table compiles with plain pdflatex.
TABLE_COLUMNS = (("controller", "controller"), ("delta_ms", "delta [ms]"),
                 ("experiment", "exp"), ("joint", "joint"), ("runs", "runs"),
                 ("completed", "completed"), ("last10_rms", "last-10-s RMS [rad]"),
                 ("first40_rms", "first-40-s RMS [rad]"), ("settling", "settling [s]"),
                 ("dist_max", "max abs e in disturbance [rad]"), ("recovery", "recovery [s]"),
                 ("torque_rms", "tau RMS [N m]"), ("torque_peak", "tau peak [N m]"),
                 ("chattering", "chattering [N m/step]"), ("step_time_us", "step [us]"))


def table_rows(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The :func:`summarize` rows for :mod:`nfdi.study.tables`: each figure of :data:`FIELDS`
    as a :class:`~nfdi.study.statistics.Summary`, δ in ms."""
    from nfdi.study.statistics import Summary

    def summary(stat: dict[str, Any]) -> Summary:
        return Summary(n=stat["count"], mean=stat["mean"], std=stat.get("std"),
                       ci_low=stat.get("ci_low"), ci_high=stat.get("ci_high"),
                       minimum=stat["min"], maximum=stat["max"])

    return [{**{k: r[k] for k in ("controller", "experiment", "joint", "runs", "completed",
                                  "step_time_us")},
             "delta_ms": None if r["delta"] is None else r["delta"] * 1e3,
             **{name: summary(r[name]) for name, _, _ in FIELDS}} for r in rows]


def write_comparison(out: Path, specs: Sequence[Any], records: dict[str, dict[str, Any]],
                     perturbation: float, *, intervals: bool = True) -> dict[str, Any]:
    """Write ``comparison.json``, ``comparison.md``, ``comparison.csv`` and ``comparison.tex``
    (atomically) for the records so far (``intervals``: with the bootstrap intervals, which
    the rewrite after every run skips)."""
    from nfdi._checks import jsonable
    from nfdi.study.files import atomic_save, atomic_write_text
    from nfdi.study.tables import latex_table, write_csv_table

    recs = [records[s.key] for s in specs if s.key in records]
    order = list(dict.fromkeys(s.controller for s in specs))
    rows = summarize(recs, order, intervals=intervals)
    table = markdown_table(rows)
    doc = {"format": "nfdi.comparison", "runs_planned": len(specs), "runs_done": len(recs),
           "perturbation": perturbation, "summary": rows, "records": recs}
    atomic_write_text(out / "comparison.json",
                      json.dumps(jsonable(doc, "comparison.json", nan_to_none=True), indent=1))
    atomic_write_text(out / "comparison.md",
                      f"# nfdi comparison ({len(recs)}/{len(specs)} runs)\n\n"
                      "Means over the prior seeds, [min, max] where they differ. "
                      "Errors e = q − q_d.\n\n" + table)
    flat = table_rows(rows)
    atomic_save(out / "comparison.csv", lambda tmp: write_csv_table(flat, TABLE_COLUMNS, tmp))
    atomic_write_text(out / "comparison.tex", latex_table(
        flat, TABLE_COLUMNS, label="tab:nfdi-comparison",
        caption=f"nfdi comparison ({len(recs)}/{len(specs)} runs): mean and std over the "
                "prior seeds; errors e = q - q_d"))
    return {"records": recs, "summary": rows, "table": table}


# ---------------------------------------------------------------------- figures
_FIGURE_RUNS = (("DNF (seed 0)", "dnf-s0"), ("DNN δ = 20 ms", "dnn"), ("DNN δ = 1 ms", "dnn-1ms"))
_FIG_NO = {(1, "first40"): 1, (1, "last10"): 2, (2, "first40"): 3, (2, "last10"): 4}


def write_paper_figures(out_dir: str | Path, experiments: Iterable[int] = (1, 2),
                        duration: float = 60.0) -> list[str]:
    """The paper's Figs. 1–4 from the saved Results of a comparison; returns the files.

    Args:
        out_dir: the comparison's folder (``runs/exp<k>-<key>.npz``).
        experiments: which experiments (1, 2).
        duration: the planned duration T of the runs (s): the windows are [0, 40] and
            [T − 10, T] whatever a diverged run recorded.
    """
    from nfdi.sim.result import Result

    out = Path(out_dir)
    files: list[str] = []
    for exp in experiments:
        runs = {label: Result.load(path) for label, key in _FIGURE_RUNS
                if (path := out / "runs" / f"exp{exp}-{key}.npz").exists()}
        if not runs:
            continue
        arm = next(iter(runs.values())).meta.get("plant_name", "two_link")
        for window in ("first40", "last10"):
            no = _FIG_NO[(exp, window)]
            title = (f"Fig. {no} — {arm}, experiment {exp}: tracking errors, "
                     + ("first 40 s" if window == "first40" else "last 10 s"))
            files += _figure(runs, window, duration, title,
                             out / f"fig{no}_exp{exp}_{window}")
    return files


def _figure(runs: dict[str, Any], window: str, duration: float, title: str,
            stem: Path) -> list[str]:
    from nfdi.viz.plots import paper_figure, save_figure

    fig = paper_figure(runs, window, title=title, duration=duration)
    return [str(p) for p in save_figure(fig, stem, formats=("png", "pdf"))]
