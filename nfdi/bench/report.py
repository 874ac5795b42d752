"""The benchmark suite's outputs: tables, the leaderboard, and one self-contained report.html.

:func:`write_outputs` writes into the suite's folder ``runs.csv``, ``summary.csv``,
``leaderboard.md``, ``leaderboard.tex`` and ``report.html`` (the leaderboard's tables and,
per arm × scenario, the error and torque norms over time of each controller's median run,
as PNGs embedded in the page), and optionally links to offline 3-D snapshots in
``snapshots/`` (each at most :data:`SNAPSHOT_MB` MB; one that does not fit is listed, not
written). The page stays within a few MB: 200 points per trace,
70 dpi figures.
"""

from __future__ import annotations

import base64
import html
import io
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from nfdi.bench.leaderboard import (
    Cell,
    cells_of,
    leaderboard_markdown,
    leaderboard_tex,
    write_runs_csv,
    write_summary_csv,
)

__all__ = ["SNAPSHOT_MB", "markdown_to_html", "median_run", "write_outputs", "write_snapshots"]

#: Budget of one 3-D snapshot (MB): Panda's and xArm7's meshes alone take about 8 MB.
SNAPSHOT_MB = 12.0


def write_outputs(records: Sequence[dict[str, Any]], out: str | Path, *, header: str = "",
                  figures: bool = True, snapshots: bool = False) -> dict[str, Path]:
    """Write every output of a suite from its run records; returns {name: path}.

    ``snapshots``: also write the 3-D snapshots of the saved median runs
    (:func:`write_snapshots`), linked from report.html.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cells = cells_of(records)
    defaults = {r["arm"]: r["default_delta"] for r in records if "default_delta" in r}
    md = leaderboard_markdown(cells, defaults, header=header)
    paths = {
        "runs.csv": write_runs_csv(records, out / "runs.csv"),
        "summary.csv": write_summary_csv(cells, out / "summary.csv"),
    }
    (out / "leaderboard.md").write_text(md)
    (out / "leaderboard.tex").write_text(leaderboard_tex(cells, defaults))
    paths["leaderboard.md"], paths["leaderboard.tex"] = out / "leaderboard.md", \
        out / "leaderboard.tex"
    body = markdown_to_html(md)
    if snapshots:
        links = write_snapshots(records, out)
        if links:
            body += _snapshot_list(links)
    if figures:
        body += _figures_html(records, cells, defaults)
    (out / "report.html").write_text(_page(body))
    paths["report.html"] = out / "report.html"
    return paths


def write_snapshots(records: Sequence[dict[str, Any]], out: str | Path, *,
                    max_mb: float = SNAPSHOT_MB) -> list[tuple[str, str, Path | None, str]]:
    """Offline 3-D snapshots (``nfdi snapshot``'s HTML) of the nominal scenario's median run of
    DNF and of the best non-oracle baseline on each arm, from their saved Results
    (``out/runs/<key>.npz``), each at most ``max_mb`` MB.

    Returns (arm, controller, path, note) per chosen run: path None (and the reason in note)
    when the snapshot does not fit its budget (an arm whose meshes alone exceed it).
    """
    from nfdi.bench.suite import suite_robot
    from nfdi.errors import ConfigError
    from nfdi.sim.result import Result
    from nfdi.viz.meshcat_html import snapshot

    folder = Path(out) / "snapshots"
    folder.mkdir(parents=True, exist_ok=True)
    written: list[tuple[str, str, Path | None, str]] = []
    for arm, rec in _snapshot_runs(records):
        npz = Path(out) / "runs" / f"{rec['key']}.npz"
        if not npz.exists():
            continue
        path = folder / f"{arm}-{rec['controller']}.html"
        try:
            snapshot(Result.load(npz), path, robot=suite_robot(arm), fps=15.0,
                     max_bytes=int(max_mb * 1e6),
                     title=f"nfdi bench — {arm} — {rec['controller']} (median run)")
        except ConfigError as exc:  # over the budget: listed, not fatal
            written.append((arm, rec["controller"], None, str(exc)))
            continue
        written.append((arm, rec["controller"], path, f"{path.stat().st_size / 1e6:.1f} MB"))
    return written


def _snapshot_list(links: Sequence[tuple[str, str, Path | None, str]]) -> str:
    items = "".join(
        f'<li><a href="snapshots/{p.name}">{html.escape(a)} — {html.escape(c)}</a> '
        f"({html.escape(note)})</li>" if p is not None else
        f"<li>{html.escape(a)} — {html.escape(c)}: not written ({html.escape(note)})</li>"
        for a, c, p, note in links)
    return ("<h2>3-D snapshots (nominal scenario, median run)</h2><p>DNF and the best "
            f"non-oracle baseline on each arm (offline HTML, at most {SNAPSHOT_MB:g} MB "
            f"each).</p><ul>{items}</ul>")


def _snapshot_runs(records: Sequence[dict[str, Any]]) -> list[tuple[str, dict[str, Any]]]:
    """(arm, median run) of DNF and of the best non-oracle baseline, nominal, default δ."""
    from nfdi.bench.leaderboard import ORACLES

    chosen = []
    cells = [c for c in cells_of(records) if c.scenario == "nominal"]
    for arm in sorted({c.arm for c in cells}):
        mine = [c for c in cells if c.arm == arm and abs(c.delta - _default(records, arm)) < 1e-12]
        rivals = sorted((c for c in mine if c.controller not in ORACLES and c.controller != "dnf"
                         and not c.failed and c.score.mean is not None),
                        key=lambda c: c.score.mean)
        for cell in [c for c in mine if c.controller == "dnf"] + rivals[:1]:
            rec = median_run(records, cell)
            if rec is not None:
                chosen.append((arm, rec))
    return chosen


def _default(records: Sequence[dict[str, Any]], arm: str) -> float:
    return next(float(r["default_delta"]) for r in records
                if r["arm"] == arm and "default_delta" in r)


def median_run(records: Sequence[dict[str, Any]], cell: Cell) -> dict[str, Any] | None:
    """The run of ``cell`` whose score is the median (lower median); None if none scored."""
    runs = [r for r in records if r["arm"] == cell.arm and r["scenario"] == cell.scenario
            and r["controller"] == cell.controller and float(r.get("delta") or 0) == cell.delta
            and r.get("score") is not None]
    if not runs:
        return None
    runs.sort(key=lambda r: r["score"])
    return runs[(len(runs) - 1) // 2]


def _figures_html(records: Sequence[dict[str, Any]], cells: Sequence[Cell],
                  defaults: dict[str, float]) -> str:
    import matplotlib

    matplotlib.use("Agg")
    parts = ["<h2>Error and torque over time (median run of each controller)</h2>"]
    keys = sorted({(c.arm, c.scenario) for c in cells
                   if abs(c.delta - defaults.get(c.arm, c.delta)) < 1e-12})
    for arm, scen in keys:
        group = [c for c in cells if c.arm == arm and c.scenario == scen
                 and abs(c.delta - defaults.get(arm, c.delta)) < 1e-12]
        runs = [(c, median_run(records, c)) for c in group]
        runs = [(c, r) for c, r in runs if r is not None and r.get("trace")]
        if not runs:
            continue
        parts.append(f"<h3>{html.escape(arm)} — {html.escape(scen)}</h3>")
        parts.append(f'<img alt="{html.escape(arm)} {html.escape(scen)}" '
                     f'src="data:image/png;base64,{_figure_png(runs)}">')
    return "\n".join(parts)


def _figure_png(runs: list[tuple[Cell, dict[str, Any]]]) -> str:
    import matplotlib.pyplot as plt

    fig, (ax_e, ax_u) = plt.subplots(1, 2, figsize=(10, 3.2), dpi=70)
    for cell, rec in runs:
        tr = rec["trace"]
        ax_e.semilogy(tr["t"], [max(v, 1e-9) for v in tr["e_norm"]], label=cell.label(), lw=1)
        ax_u.plot(tr["t"], tr["u_norm"], lw=1)
    ax_e.set(xlabel="t [s]", ylabel="‖e‖ [rad]")
    ax_u.set(xlabel="t [s]", ylabel="‖τ‖ [N·m]")
    ax_e.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def markdown_to_html(text: str) -> str:
    """The leaderboard's Markdown subset (headings, paragraphs, tables, **bold**) as HTML."""
    out: list[str] = []
    table: list[list[str]] = []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                table.append(cells)
            continue
        if table:
            out.append(_table_html(table))
            table = []
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{_inline(line[level:].strip())}</h{level}>")
        elif line.strip():
            out.append(f"<p>{_inline(line)}</p>")
    return "\n".join(out)


def _table_html(rows: list[list[str]]) -> str:
    head = "".join(f"<th>{_inline(c)}</th>" for c in rows[0])
    body = "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>"
                   for r in rows[1:])
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _inline(text: str) -> str:
    text = html.escape(text)
    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)
    return re.sub(r"\*(.+?)\*", r"<i>\1</i>", text)


def _page(body: str) -> str:
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
             "table{border-collapse:collapse;margin:0.5em 0 1.5em}"
             "td,th{border:1px solid #ccc;padding:2px 6px;font-size:0.85em}"
             "th{background:#f0f0f0}img{max-width:100%}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>nfdi benchmark</title>"
            f"<style>{style}</style></head><body>\n{body}\n</body></html>\n")
