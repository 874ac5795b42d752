"""The benchmark suite's tables: runs.csv, summary.csv, leaderboard.md / .tex, the δ sweep.

Score of a run: the mean over joints of the RMS tracking error after the first second (rad);
lower is better. A cell (arm, scenario, δ, controller) summarizes its runs' scores with
:func:`nfdi.study.statistics.summarize` (mean, std, 95 % percentile bootstrap interval); a
cell with one run (a seed-independent controller) has no interval, and with fewer than
:data:`INTERVAL_MIN_RUNS` runs the range min–max stands in for the interval. A cell *fails*
when any of its runs diverged or errored (it ranks below every cell that did not).

DNF against a baseline, per (arm, scenario): **win** when DNF's interval lies entirely below
the baseline's, **loss** when entirely above, **tie** when they overlap (a point counts as a
zero-width interval); a failed cell loses to one that did not fail, two failed cells tie.
Where a scenario has a controller's variant (``X+pred`` in the latency scenarios, ``X+obs``
and ``dnf-raw`` in ``encoder``: :func:`nfdi.bench.suite.variant_of`), each side counts the
better of X and its variants (:func:`best_of`; the DNF's side too, ``dnf`` / ``dnf+pred``, or
``dnf`` / ``dnf+obs`` / ``dnf-raw``), and the row is named for both.

A controller *tracks* a cell when every run completed, saturated at most 20 % of its steps
after the first second, and had an RMS error ≤ :data:`TRACK_BAND` on every joint.
``ct-exact`` and ``dct-exact`` know the exact plant model: they are oracles, labelled so.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nfdi.study.statistics import Summary, summarize

__all__ = [
    "INTERVAL_MIN_RUNS",
    "ORACLES",
    "TRACK_BAND",
    "Cell",
    "best_of",
    "cells_of",
    "compare",
    "is_oracle",
    "leaderboard_markdown",
    "leaderboard_tex",
    "sweep_table",
    "write_runs_csv",
    "write_summary_csv",
]

#: RMS band (rad, per joint, after the first second) of "tracks".
TRACK_BAND = 0.05
#: Largest saturated fraction of the steps after the first second for "tracks".
MAX_SATURATION = 0.2
#: Below this many runs a cell's interval is its min–max range.
INTERVAL_MIN_RUNS = 3
#: Controllers that know the plant's exact rigid-body model at t = 0 (oracles in the nominal,
#: noise and delay scenarios; see leaderboard_markdown for where they are not).
#: ct-nominal: the nominal model is the plant's in every suite scenario (the payload comes at
#: T/2), i.e. ct-exact's; the -exact+pred ones predict with the plant's model too.
ORACLES = frozenset({"ct-exact", "dct-exact", "ct-nominal", "ct-exact+pred", "dct-exact+pred"})
_METRICS = ("rms", "rms_last20", "max_error", "settling", "torque_rms", "torque_peak",
            "chattering")


@dataclass(frozen=True)
class Cell:
    """The runs of one (arm, scenario, δ, controller)."""

    arm: str
    scenario: str
    delta: float
    controller: str
    runs: int
    failed: int
    score: Summary
    max_saturation: float | None
    worst_joint_rms: float | None
    diverged_at: tuple[float, ...]

    @property
    def interval(self) -> tuple[float, float] | None:
        """The score's interval (bootstrap, or min–max below INTERVAL_MIN_RUNS runs)."""
        s = self.score
        if s.mean is None:
            return None
        if s.n >= INTERVAL_MIN_RUNS and s.ci_low is not None:
            return (s.ci_low, s.ci_high)
        return (s.minimum, s.maximum)

    @property
    def tracks(self) -> bool:
        """Completed, ≤ 20 % saturated after 1 s, every joint's RMS ≤ TRACK_BAND."""
        return (self.failed == 0 and self.score.n > 0 and self.max_saturation is not None
                and self.max_saturation <= MAX_SATURATION
                and self.worst_joint_rms is not None and self.worst_joint_rms <= TRACK_BAND)

    def label(self) -> str:
        """The controller's name, with "(oracle)" for the exact-model ones."""
        return _labelled(self.controller)

    def score_text(self, digits: int = 3) -> str:
        """``mean [low, high]`` (or ``mean``), plus ``failed k/N`` when runs failed."""
        s, iv = self.score, self.interval
        text = "—" if s.mean is None else f"{s.mean:.{digits}g}"
        if iv is not None and s.n > 1:
            text += f" [{iv[0]:.{digits}g}, {iv[1]:.{digits}g}]"
        if self.failed:
            when = ", ".join(f"{t:.2f}" for t in self.diverged_at)
            text += f" · failed {self.failed}/{self.runs}" + (f" (t = {when} s)" if when else "")
        return text


def is_oracle(name: str) -> bool:
    """Whether ``name`` knows the plant's exact rigid-body model: in :data:`ORACLES`, or a
    variant (``X+pred``, ``X+obs``) of one."""
    from nfdi.bench.suite import variant_of

    v = variant_of(name)
    return name in ORACLES or (v is not None and v[0] in ORACLES)


def _labelled(name: str) -> str:
    return name + (" (oracle)" if is_oracle(name) else "")


def cells_of(records: Iterable[dict[str, Any]]) -> list[Cell]:
    """Group run records into cells (runs that errored — the harness, not the controller —
    are left out; the command line lists them)."""
    groups: dict[tuple[str, str, float, str], list[dict[str, Any]]] = {}
    seen: set[tuple[Any, ...]] = set()
    for rec in records:
        if rec.get("status") == "error":  # the harness failed, not the controller
            continue
        run = (rec["arm"], rec["scenario"], rec["controller"], rec.get("seed"),
               float(rec.get("delta") or 0.0), rec.get("duration"))
        if run in seen:  # the same run under two keys (δ given or the default): count once
            continue
        seen.add(run)
        key = (rec["arm"], rec["scenario"], float(rec.get("delta") or 0.0), rec["controller"])
        groups.setdefault(key, []).append(rec)
    return [_cell(key, recs) for key, recs in groups.items()]


def _cell(key: tuple[str, str, float, str], recs: list[dict[str, Any]]) -> Cell:
    ok = [r for r in recs if r.get("status") == "completed" and r.get("score") is not None]
    sats = [r["metrics"]["saturation"] for r in ok]
    worst = [max(r["metrics"]["rms"]) for r in ok]
    diverged = tuple(sorted(r["diverged_at"] for r in recs if r.get("diverged_at") is not None))
    return Cell(*key, runs=len(recs), failed=len(recs) - len(ok),
                score=summarize([r["score"] for r in ok]),
                max_saturation=max(sats) if sats else None,
                worst_joint_rms=max(worst) if worst else None, diverged_at=diverged)


def _rank_key(cell: Cell) -> tuple[int, float]:
    return (1 if cell.failed or cell.score.mean is None else 0,
            cell.score.mean if cell.score.mean is not None else float("inf"))


def compare(dnf: Cell, other: Cell) -> str:
    """``"win"``, ``"tie"`` or ``"loss"`` of DNF against ``other`` (module docstring)."""
    a_bad, b_bad = bool(dnf.failed) or dnf.interval is None, bool(other.failed) or \
        other.interval is None
    if a_bad or b_bad:
        return "tie" if a_bad and b_bad else ("loss" if a_bad else "win")
    (a_lo, a_hi), (b_lo, b_hi) = dnf.interval, other.interval
    if a_hi < b_lo:
        return "win"
    if a_lo > b_hi:
        return "loss"
    return "tie"


# ---------------------------------------------------------------------- CSV
def write_runs_csv(records: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """Tidy CSV: one row per run × joint, every setting as a column."""
    settings = ("key", "arm", "scenario", "controller", "seed", "delta", "control_delta",
                "duration", "status", "diverged_at", "score", "wall_time")
    header = [*settings, "joint", "joint_name", "saturation", *_METRICS]
    path = Path(path)
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for rec in records:
            base = [rec.get(k) for k in settings]
            m = rec.get("metrics") or {}
            names = rec.get("joints") or []
            for j in range(int(rec.get("n") or 0)):
                vals = [(m.get(k) or [None] * (j + 1))[j] if m.get(k) is not None else None
                        for k in _METRICS]
                writer.writerow([*base, j + 1, names[j] if j < len(names) else "",
                                 m.get("saturation"), *vals])
    return path


def _summary_row(c: Cell) -> dict[str, Any]:
    return {"arm": c.arm, "scenario": c.scenario, "delta": c.delta, "controller": c.controller,
            "oracle": is_oracle(c.controller), "runs": c.runs, "failed": c.failed,
            "score": c.score, "max_saturation": c.max_saturation,
            "worst_joint_rms": c.worst_joint_rms, "tracks": c.tracks}


SUMMARY_COLUMNS = (("arm", "arm"), ("scenario", "scenario"), ("delta", "delta [s]"),
                   ("controller", "controller"), ("oracle", "oracle"), ("runs", "runs"),
                   ("failed", "failed"), ("score", "score [rad]"),
                   ("max_saturation", "max saturation"),
                   ("worst_joint_rms", "worst joint RMS [rad]"), ("tracks", "tracks"))


def write_summary_csv(cells: Sequence[Cell], path: str | Path) -> Path:
    """One row per cell: the score's mean, std, interval, and the tracking figures."""
    from nfdi.study.tables import write_csv_table

    rows = [_summary_row(c) for c in sorted(cells, key=_order)]
    return write_csv_table(rows, SUMMARY_COLUMNS, path)


def _order(c: Cell) -> tuple[Any, ...]:
    return (c.scenario, c.arm, c.delta, _rank_key(c))


# ---------------------------------------------------------------------- Markdown
def _default_cells(cells: Sequence[Cell], defaults: dict[str, float]) -> list[Cell]:
    """Cells at each arm's default δ (the δ sweep's other periods are reported apart)."""
    return [c for c in cells if abs(c.delta - defaults.get(c.arm, c.delta)) < 1e-12]


def ranked_tables(cells: Sequence[Cell], defaults: dict[str, float]) -> str:
    """Per scenario and arm: the controllers ranked by score, with their intervals."""
    out: list[str] = []
    chosen = _default_cells(cells, defaults)
    for scen in _ordered({c.scenario for c in chosen}):
        out.append(f"### {scen}\n")
        for arm in _ordered_arms({c.arm for c in chosen if c.scenario == scen}):
            group = sorted((c for c in chosen if c.scenario == scen and c.arm == arm),
                           key=_rank_key)
            out.append(f"**{arm}** (δ = {defaults.get(arm, group[0].delta) * 1e3:g} ms)\n")
            out.append("| rank | controller | score [rad] (95 % CI) | runs | max sat. | "
                       "tracks |\n|---:|---|---|---:|---:|:-:|")
            for i, c in enumerate(group, 1):
                sat = "—" if c.max_saturation is None else f"{c.max_saturation:.0%}"
                out.append(f"| {i} | {c.label()} | {c.score_text()} | {c.runs} | {sat} | "
                           f"{'yes' if c.tracks else 'no'} |")
            out.append("")
    return "\n".join(out)


def best_of(cells: Iterable[Cell]) -> Cell | None:
    """The better-ranked cell (a failed one ranks below every completed one), or None."""
    ranked = sorted(cells, key=_rank_key)
    return ranked[0] if ranked else None


def _families(names: set[str]) -> dict[str, list[str]]:
    """Each controller that is not a variant of a present one, with its present variants."""
    from nfdi.bench.suite import variant_of

    families: dict[str, list[str]] = {}
    for name in names:
        v = variant_of(name)
        base = v[0] if v is not None and v[0] in names else name
        families.setdefault(base, []).append(name)
    return {base: sorted(members, key=lambda m: (m != base, m))
            for base, members in families.items()}


def _best_in(index: dict[tuple[str, str, str], Cell], scen: str, arm: str,
             members: list[str]) -> Cell | None:
    return best_of(index[(scen, arm, m)] for m in members if (scen, arm, m) in index)


def win_tie_loss(cells: Sequence[Cell], defaults: dict[str, float]) -> str:
    """Per scenario: DNF against each baseline on every arm (W/T/L) and the totals; a
    controller with variants in the scenario counts its best (module docstring)."""
    chosen = _default_cells(cells, defaults)
    index = {(c.scenario, c.arm, c.controller): c for c in chosen}
    out: list[str] = []
    for scen in _ordered({c.scenario for c in chosen}):
        arms = _ordered_arms({c.arm for c in chosen if c.scenario == scen})
        families = _families({c.controller for c in chosen if c.scenario == scen})
        dnf = families.pop("dnf", None)
        rivals = _ordered_ctrls(set(families))
        if not rivals or dnf is None:
            continue

        out.append(f"### DNF against each baseline — {scen}\n")
        if len(dnf) > 1:
            out.append(f"DNF: the better of {', '.join(dnf)} on each arm.\n")
        out.append("| baseline | " + " | ".join(arms) + " | W/T/L |")
        out.append("|---|" + ":-:|" * len(arms) + "---|")
        for rival in rivals:
            marks, tally = [], {"win": 0, "tie": 0, "loss": 0}
            for arm in arms:
                a, b = (_best_in(index, scen, arm, members)
                        for members in (dnf, families[rival]))
                if a is None or b is None:
                    marks.append("·")
                    continue
                res = compare(a, b)
                tally[res] += 1
                marks.append({"win": "W", "tie": "T", "loss": "L"}[res])
            name = " / ".join(_labelled(m) for m in families[rival])
            out.append(f"| {name} | " + " | ".join(marks) +
                       f" | {tally['win']}/{tally['tie']}/{tally['loss']} |")
        out.append("")
    return "\n".join(out)


def sweep_table(cells: Sequence[Cell]) -> str:
    """The δ sweep: per arm, each controller's score at each δ, and the largest δ it tracks."""
    sweep = [c for c in cells if c.scenario == "nominal"]
    out = []
    for arm in _ordered_arms({c.arm for c in sweep}):
        deltas = sorted({c.delta for c in sweep if c.arm == arm})
        if len(deltas) < 2:
            continue
        out.append(f"**{arm}**\n")
        out.append("| controller | " + " | ".join(f"{d * 1e3:g} ms" for d in deltas) +
                   " | largest δ tracked |")
        out.append("|---|" + "---:|" * len(deltas) + "---:|")
        for ctrl in _ordered_ctrls({c.controller for c in sweep if c.arm == arm}):
            row, best = [], None
            for d in deltas:
                c = next((x for x in sweep if x.arm == arm and x.controller == ctrl
                          and x.delta == d), None)
                if c is None:
                    row.append("·")
                    continue
                mark = "" if c.tracks else " ✗"
                row.append(("diverged" if c.failed else f"{c.score.mean:.3g}") + mark)
                if c.tracks:
                    best = d
            label = _labelled(ctrl)
            out.append(f"| {label} | " + " | ".join(row) +
                       f" | {'none' if best is None else f'{best * 1e3:g} ms'} |")
        out.append("")
    return "\n".join(out)


def leaderboard_markdown(cells: Sequence[Cell], defaults: dict[str, float], *,
                         header: str = "") -> str:
    """The whole leaderboard page (Markdown), the scenario table last."""
    from nfdi.bench.stresses import scenario_table_markdown

    parts = ["# nfdi benchmark leaderboard\n", header,
             "Score: mean over joints of the RMS tracking error after the first second (rad), "
             "lower is better; in brackets the 95 % percentile-bootstrap interval over seeds "
             f"(min–max below {INTERVAL_MIN_RUNS} runs; none for a seed-independent "
             "controller). *Oracle*: knows the plant's exact rigid-body model at t = 0 — "
             "not the payload added at T/2, nor the friction, armature and damping of the "
             "friction and mujoco scenarios, which no controller knows (there it is the "
             "nominal model, like ct-nominal). *Tracks*: every run "
             f"completed, ≤ {MAX_SATURATION:.0%} saturated steps after 1 s, every joint's "
             f"RMS ≤ {TRACK_BAND} rad.\n",
             "## Win / tie / loss of DNF\n",
             "W: DNF's interval entirely below the baseline's; L: entirely above; T: they "
             "overlap. A diverged cell loses to one that did not diverge. A row `X / X+pred` "
             "(`X / X+obs`) counts the better of the two on each arm, and so does DNF's side "
             "(in encoder: dnf, its default with the velocity estimate, dnf+obs and dnf-raw, "
             "without it).\n",
             win_tie_loss(cells, defaults), "## Rankings\n", ranked_tables(cells, defaults),
             "## Scenarios\n", scenario_table_markdown() + "\n"]
    sweep = sweep_table(cells)
    if sweep:
        parts += ["## Sampling-period sweep (nominal scenario, gains re-derived at each δ)\n",
                  "✗: does not track at that δ.\n", sweep]
    return "\n".join(p for p in parts if p) + "\n"


def leaderboard_tex(cells: Sequence[Cell], defaults: dict[str, float]) -> str:
    """booktabs tables: per scenario, every arm's controllers ranked by score."""
    from nfdi.study.tables import latex_table

    chosen = _default_cells(cells, defaults)
    cols = (("arm", "arm"), ("rank", "rank"), ("controller", "controller"),
            ("score", "score [rad]"), ("runs", "runs"), ("failed", "failed"))
    parts = []
    for scen in _ordered({c.scenario for c in chosen}):
        rows = []
        for arm in _ordered_arms({c.arm for c in chosen if c.scenario == scen}):
            group = sorted((c for c in chosen if c.scenario == scen and c.arm == arm),
                           key=_rank_key)
            rows += [{"arm": arm, "rank": i, "controller": c.label(), "score": c.score,
                      "runs": c.runs, "failed": c.failed} for i, c in enumerate(group, 1)]
        parts.append(latex_table(rows, cols, caption=f"nfdi benchmark, scenario {scen}: "
                                 "RMS error after 1 s (mean over joints, rad)",
                                 label=f"tab:bench-{scen}"))
    return "\n".join(parts)


def _ordered(names: set[str]) -> list[str]:
    from nfdi.bench.suite import SCENARIOS

    return sorted(names, key=lambda s: (SCENARIOS.index(s) if s in SCENARIOS else 99, s))


def _ordered_arms(names: set[str]) -> list[str]:
    from nfdi.bench.suite import ARMS

    return sorted(names, key=lambda s: (ARMS.index(s) if s in ARMS else 99, s))


def _ordered_ctrls(names: set[str]) -> list[str]:
    from nfdi.bench.suite import CONTROLLERS

    return sorted(names, key=lambda s: (CONTROLLERS.index(s) if s in CONTROLLERS else 99, s))
