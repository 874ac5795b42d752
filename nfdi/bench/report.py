"""The benchmark suite's outputs: tables, the leaderboard, and one self-contained report.html.

:func:`write_outputs` writes into the suite's folder ``runs.csv``, ``summary.csv``,
``leaderboard.md``, ``leaderboard.tex`` and ``report.html`` (the leaderboard's tables and,
per arm × scenario, the error and torque norms over time of each controller's median run,
as PNGs embedded in the page), and optionally links to offline 3-D snapshots in
``snapshots/`` (each at most :data:`SNAPSHOT_MB` MB; one that does not fit is listed, not
written). The page has a contents list, a methods section
(:mod:`nfdi.bench.report_methods`), W/T/L cells coloured, the figures of
:mod:`nfdi.bench.report_figures` in the one figure style, and stays within a few MB (200
points per trace).
"""

from __future__ import annotations

import html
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
from nfdi.bench.names import NOT_RIVALS, display_name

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
    from nfdi.bench.losses import losses_section

    md = leaderboard_markdown(cells, defaults, header=header,
                              losses=losses_section(cells, defaults))
    paths = {
        "runs.csv": write_runs_csv(records, out / "runs.csv"),
        "summary.csv": write_summary_csv(cells, out / "summary.csv"),
    }
    (out / "leaderboard.md").write_text(md)
    (out / "leaderboard.tex").write_text(leaderboard_tex(cells, defaults))
    paths["leaderboard.md"], paths["leaderboard.tex"] = out / "leaderboard.md", \
        out / "leaderboard.tex"
    from nfdi.bench.report_methods import methods_markdown

    anchor = _Anchors()
    body = markdown_to_html(_with_methods(md, methods_markdown()), anchor)
    if snapshots:
        links = write_snapshots(records, out)
        if links:
            body += _snapshot_list(links)
    if figures:
        from nfdi.bench.report_figures import pareto_html

        body += pareto_html(cells, defaults, anchor)
        body += _figures_html(records, cells, defaults, anchor)
    body = body.replace("</h1>", "</h1>\n" + _contents(body), 1)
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
                     title=f"nfdi bench — {arm} — {display_name(rec['controller'])} "
                     "(median run)")
        except ConfigError as exc:  # over the budget: listed, not fatal
            written.append((arm, rec["controller"], None, str(exc)))
            continue
        written.append((arm, rec["controller"], path, f"{path.stat().st_size / 1e6:.1f} MB"))
    return written


def _snapshot_list(links: Sequence[tuple[str, str, Path | None, str]]) -> str:
    items = "".join(
        f'<li><a href="snapshots/{p.name}">{html.escape(a)} — {html.escape(display_name(c))}'
        f"</a> ({html.escape(note)})</li>" if p is not None else
        f"<li>{html.escape(a)} — {html.escape(display_name(c))}: not written "
        f"({html.escape(note)})</li>" for a, c, p, note in links)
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
        rivals = sorted((c for c in mine if c.controller not in ORACLES
                         and c.controller not in NOT_RIVALS and c.controller != "dnf"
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
                  defaults: dict[str, float], anchor: Any) -> str:
    """The over-time figures of every (arm, scenario) whose median runs kept a trace."""
    from nfdi.bench.leaderboard import _ordered, _ordered_arms, _ordered_ctrls
    from nfdi.bench.report_figures import time_figures_html

    chosen = [c for c in cells if abs(c.delta - defaults.get(c.arm, c.delta)) < 1e-12]
    blocks = []
    for scen in _ordered({c.scenario for c in chosen}):
        for arm in _ordered_arms({c.arm for c in chosen if c.scenario == scen}):
            group = {c.controller: c for c in chosen if c.arm == arm and c.scenario == scen}
            runs = [(group[k], median_run(records, group[k])) for k in _ordered_ctrls(set(group))]
            runs = [(c, r) for c, r in runs if r is not None and r.get("trace")]
            if runs:
                blocks.append((arm, scen, runs))
    if not blocks:
        return ("<p>No over-time figures: these runs kept no trace (a report rebuilt from "
                "runs.csv; the per-run records in OUT/runs have them).</p>")
    return time_figures_html(blocks, anchor)


class _Anchors:
    """Unique HTML ids from heading texts, remembered for the contents list."""

    def __init__(self) -> None:
        self.used: set[str] = set()

    def __call__(self, text: str) -> str:
        base = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "s"
        name, k = base, 2
        while name in self.used:
            name, k = f"{base}-{k}", k + 1
        self.used.add(name)
        return name


def _with_methods(md: str, methods: str) -> str:
    """The leaderboard's Markdown with the methods section before its "Where the DNF loses"
    (or at its end)."""
    mark = "## Where the DNF loses"
    return md.replace(mark, methods + "\n" + mark, 1) if mark in md else md + "\n" + methods


def _contents(body: str) -> str:
    """A contents list of the page's h2 (and, nested, h3) headings."""
    items, open_sub = [], False
    for level, ident, text in re.findall(r'<h([23]) id="([^"]+)">(.*?)</h\1>', body):
        if level == "2":
            if open_sub:
                items.append("</ul></li>")
                open_sub = False
            items.append(f'<li><a href="#{ident}">{text}</a>')
            items.append("<ul class='sub'>")
            open_sub = True
        else:
            items.append(f'<li><a href="#{ident}">{text}</a></li>')
    if open_sub:
        items.append("</ul></li>")
    html_items = "".join(items).replace("<ul class='sub'></ul>", "")
    return f'<nav class="toc"><h2>Contents</h2><ul>{html_items}</ul></nav>'


def markdown_to_html(text: str, anchor: Any = None) -> str:
    """The leaderboard's Markdown subset (headings with ids, paragraphs, bullets, tables,
    **bold**, *italic*, `code`) as HTML; a table cell reading W, T, L or F gets the class
    ``wtl-W`` … (coloured by the page's style)."""
    anchor = anchor or _Anchors()
    out: list[str] = []
    table: list[list[str]] = []
    bullets: list[str] = []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                table.append(cells)
            continue
        if table:
            out.append(_table_html(table))
            table = []
        if line.startswith("- "):
            bullets.append(f"<li>{_inline(line[2:])}</li>")
            continue
        if bullets:
            out.append("<ul>" + "".join(bullets) + "</ul>")
            bullets = []
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            title = line[level:].strip()
            out.append(f'<h{level} id="{anchor(title)}">{_inline(title)}</h{level}>')
        elif line.strip():
            out.append(f"<p>{_inline(line)}</p>")
    return "\n".join(out)


_WTL = {"W", "T", "L", "F"}


def _table_html(rows: list[list[str]]) -> str:
    head = "".join(f"<th>{_inline(c)}</th>" for c in rows[0])
    body = "".join("<tr>" + "".join(_td(c) for c in r) + "</tr>" for r in rows[1:])
    return (f"<div class='scroll'><table><thead><tr>{head}</tr></thead><tbody>{body}"
            "</tbody></table></div>")


def _td(cell: str) -> str:
    return f"<td class='wtl-{cell}'>{cell}</td>" if cell in _WTL else f"<td>{_inline(cell)}</td>"


def _inline(text: str) -> str:
    text = html.escape(text)
    text = re.sub(r"`(.+?)`", r"<code>\1</code>", text)
    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)
    return re.sub(r"\*(.+?)\*", r"<i>\1</i>", text)


#: The page's style: W green, L red, T grey, F (both failed) amber; tables scroll inside.
PAGE_STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;"
    "line-height:1.4}"
    "table{border-collapse:collapse;margin:0.5em 0 1.5em}"
    "div.scroll{overflow-x:auto;max-width:100%}"
    "td,th{border:1px solid #ccc;padding:2px 6px;font-size:0.85em}"
    "th{background:#f0f0f0}img{max-width:100%}"
    "td.wtl-W{background:#c7e9c0;text-align:center}"
    "td.wtl-L{background:#fcbba1;text-align:center;font-weight:bold}"
    "td.wtl-T{background:#eeeeee;text-align:center}"
    "td.wtl-F{background:#fee391;text-align:center}"
    "nav.toc{border:1px solid #ddd;padding:0.5em 1em;font-size:0.9em;columns:2}"
    "nav.toc ul.sub{font-size:0.9em}code{background:#f4f4f4;padding:0 2px}"
)


def _page(body: str) -> str:
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>nfdi benchmark</title>"
            f"<style>{PAGE_STYLE}</style></head><body>\n{body}\n</body></html>\n")
