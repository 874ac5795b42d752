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
after the first second, had an RMS error ≤ :data:`TRACK_BAND` on every joint, a first-second
peak speed ≤ :data:`MAX_PEAK_SPEED` v̄_l on every joint (except in ``initial-error``, where it
is reported beside the score, not required: the raw 0.1-rad start is that scenario's point),
and a torque variation ≤ :data:`MAX_VARIATION_RATIO` × the cell's reference: ct-exact's in
the same (arm, scenario, δ), or where ct-exact does not complete every run, the median over
the controllers that do (:func:`variation_reference`). A condition whose figure the runs did
not record (a suite run before these figures existed) is not checked, and the tables say so.

Beside the score, per cell (:class:`Cell`): the worst joint's RMS, max |e| after 1 s, the
torque total variation per second ÷ τ_max and the Δu sign-flip rate (worst joint, mean over
runs), the first-second peak |q̇_l|/v̄_l and saturated share (worst run), and the settling
time (worst joint and run; :func:`nfdi.bench.runs.effort_metrics`).
``ct-exact`` and ``dct-exact`` know the exact plant model: they are oracles, labelled so.
Every name a table shows is :func:`nfdi.bench.names.display_name`'s (``dnf-hand`` is shown
"dnf (hand)"); the DNF's own rows with other gains (:data:`nfdi.bench.names.NOT_RIVALS`) are
ranked but are not baselines of its W/T/L.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nfdi.bench.names import NOT_RIVALS, display_name
from nfdi.study.statistics import Summary, summarize

__all__ = [
    "INTERVAL_MIN_RUNS",
    "MAX_PEAK_SPEED",
    "MAX_VARIATION_RATIO",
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
    "variation_reference",
    "write_runs_csv",
    "write_summary_csv",
]

#: RMS band (rad, per joint, after the first second) of "tracks".
TRACK_BAND = 0.05
#: Largest saturated fraction of the steps after the first second for "tracks".
MAX_SATURATION = 0.2
#: Largest first-second peak |q̇_l| / v̄_l for "tracks" (not in initial-error).
MAX_PEAK_SPEED = 1.5
#: Largest torque variation per second, as a multiple of the cell's reference, for "tracks".
MAX_VARIATION_RATIO = 3.0
#: The scenario whose peak speed is reported, not required, for "tracks".
RAW_START_SCENARIO = "initial-error"
#: Below this many runs a cell's interval is its min–max range.
INTERVAL_MIN_RUNS = 3
#: Controllers that know the plant's exact rigid-body model at t = 0 (oracles in the nominal,
#: noise and delay scenarios; see leaderboard_markdown for where they are not).
#: ct-nominal: the nominal model is the plant's in every suite scenario (the payload comes at
#: T/2), i.e. ct-exact's; the -exact+pred ones predict with the plant's model too. pd-g
#: compensates the nominal robot's gravity, the plant's exact gravity in the suite (its
#: non-oracle counterpart is pid-g, on the perturbed robot).
ORACLES = frozenset({"ct-exact", "dct-exact", "ct-nominal", "ct-exact+pred", "dct-exact+pred",
                     "pd-g"})
_METRICS = ("rms", "rms_last20", "max_error", "settling", "torque_rms", "torque_peak",
            "chattering", "torque_variation", "sign_flips", "peak_speed")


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
    max_error: float | None = None
    torque_variation: float | None = None
    sign_flips: float | None = None
    peak_speed: float | None = None
    saturation_first: float | None = None
    settling: float | None = None
    variation_reference: float | None = None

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
    def tracks_error(self) -> bool:
        """Completed, ≤ 20 % saturated after 1 s, every joint's RMS ≤ TRACK_BAND."""
        return (self.failed == 0 and self.score.n > 0 and self.max_saturation is not None
                and self.max_saturation <= MAX_SATURATION
                and self.worst_joint_rms is not None and self.worst_joint_rms <= TRACK_BAND)

    @property
    def speed_ok(self) -> bool | None:
        """First-second peak |q̇_l| ≤ MAX_PEAK_SPEED v̄_l on every joint (None: not recorded)."""
        return None if self.peak_speed is None else self.peak_speed <= MAX_PEAK_SPEED

    @property
    def variation_ok(self) -> bool | None:
        """Torque variation ≤ MAX_VARIATION_RATIO × the cell's reference (None: unknown)."""
        if self.torque_variation is None or self.variation_reference is None:
            return None
        return self.torque_variation <= MAX_VARIATION_RATIO * self.variation_reference

    @property
    def tracks(self) -> bool:
        """tracks_error, and the peak-speed (not in initial-error) and torque-variation
        conditions where the runs recorded their figures (module docstring)."""
        checks = [self.variation_ok]
        if self.scenario != RAW_START_SCENARIO:
            checks.append(self.speed_ok)
        return self.tracks_error and all(c is not False for c in checks)

    @property
    def untracked_mark(self) -> str:
        """``""`` when the cell tracks; else ``" ✗"`` (error, saturation or a failed run),
        ``" ✗TV"`` (the torque variation) or ``" ✗q̇"`` (the first-second peak speed)."""
        if self.tracks:
            return ""
        if not self.tracks_error:
            return " ✗"
        return " ✗TV" if self.variation_ok is False else " ✗q̇"

    def label(self) -> str:
        """The controller's name as shown (:func:`nfdi.bench.names.display_name`), with
        "(oracle)" for the exact-model ones."""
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
    return display_name(name) + (" (oracle)" if is_oracle(name) else "")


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
    return with_references([_cell(key, recs) for key, recs in groups.items()])


def _cell(key: tuple[str, str, float, str], recs: list[dict[str, Any]]) -> Cell:
    from nfdi.bench.cell_figures import cell_figures

    ok = [r for r in recs if r.get("status") == "completed" and r.get("score") is not None]
    sats = [r["metrics"]["saturation"] for r in ok]
    worst = [max(r["metrics"]["rms"]) for r in ok]
    diverged = tuple(sorted(r["diverged_at"] for r in recs if r.get("diverged_at") is not None))
    return Cell(*key, runs=len(recs), failed=len(recs) - len(ok),
                score=summarize([r["score"] for r in ok]),
                max_saturation=max(sats) if sats else None,
                worst_joint_rms=max(worst) if worst else None, diverged_at=diverged,
                **cell_figures(ok))


def variation_reference(cells: Sequence[Cell]) -> float | None:
    """The torque-variation reference of one (arm, scenario, δ)'s cells: ct-exact's when it
    completed every run, else the median over the controllers that did (None: no figure)."""
    import statistics

    done = [c for c in cells if c.failed == 0 and c.score.n > 0
            and c.torque_variation is not None]
    exact = [c for c in done if c.controller == "ct-exact"]
    if exact:
        return exact[0].torque_variation
    return statistics.median(c.torque_variation for c in done) if done else None


def with_references(cells: Sequence[Cell]) -> list[Cell]:
    """The cells with their :attr:`Cell.variation_reference` set (per arm, scenario, δ)."""
    import dataclasses

    groups: dict[tuple[str, str, float], list[Cell]] = {}
    for c in cells:
        groups.setdefault((c.arm, c.scenario, c.delta), []).append(c)
    refs = {key: variation_reference(group) for key, group in groups.items()}
    return [dataclasses.replace(c, variation_reference=refs[(c.arm, c.scenario, c.delta)])
            for c in cells]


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
    header = [*settings, "joint", "joint_name", "saturation", "saturation_first", *_METRICS]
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
                                 m.get("saturation"), m.get("saturation_first"), *vals])
    return path


def _summary_row(c: Cell) -> dict[str, Any]:
    return {"arm": c.arm, "scenario": c.scenario, "delta": c.delta, "controller": c.controller,
            "oracle": is_oracle(c.controller), "runs": c.runs, "failed": c.failed,
            "score": c.score, "max_saturation": c.max_saturation,
            "worst_joint_rms": c.worst_joint_rms, "max_error": c.max_error,
            "torque_variation": c.torque_variation, "variation_reference":
            c.variation_reference, "sign_flips": c.sign_flips, "peak_speed": c.peak_speed,
            "saturation_first": c.saturation_first, "settling": c.settling,
            "tracks": c.tracks}


SUMMARY_COLUMNS = (("arm", "arm"), ("scenario", "scenario"), ("delta", "delta [s]"),
                   ("controller", "controller"), ("oracle", "oracle"), ("runs", "runs"),
                   ("failed", "failed"), ("score", "score [rad]"),
                   ("max_saturation", "max saturation"),
                   ("worst_joint_rms", "worst joint RMS [rad]"),
                   ("max_error", "max |e| after 1 s [rad]"),
                   ("torque_variation", "torque variation [1/s]"),
                   ("variation_reference", "torque variation reference [1/s]"),
                   ("sign_flips", "du sign flips [1/s]"),
                   ("peak_speed", "first-second peak speed / v_max"),
                   ("saturation_first", "first-second saturation"),
                   ("settling", "settling [s]"), ("tracks", "tracks"))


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


def _fig(value: float | None, fmt: str = "{:.2g}") -> str:
    if value is None:
        return "n/r"
    return "never" if value == float("inf") else fmt.format(value)


def _flag(ok: bool | None, text: str) -> str:
    return text + (" ✗" if ok is False else "")


RANKING_KEY = ("*worst*: the worst joint's RMS after 1 s; *max e*: max |e| after 1 s (rad); "
               "*TV*: torque total variation per second ÷ τ_max (1/s, worst joint, mean over "
               "runs; ✗ above 3× the cell's reference); *flips*: Δu sign changes per second; "
               "*q̇/v̄*: first-second peak |q̇_l| / v̄_l (✗ above 1.5); *sat₁*: first-second "
               "saturated share; *settle*: time |e| stays ≤ 0.02 rad from (s); *tracks* "
               "no TV / no q̇: the error tracks, the variation / peak speed does not; n/r: "
               "not recorded by these runs (appears on the next re-run).\n")


def _tracks_text(c: Cell) -> str:
    """``yes``, ``no``, or ``no TV`` / ``no q̇`` (the error tracks, that condition does not)."""
    return "yes" if c.tracks else ("no " + c.untracked_mark[2:]).strip()


#: The ranking table's columns: (header, alignment, the cell's text, the figure it shows —
#: a column whose figure no cell of the leaderboard recorded is left out, said in the key).
_RANK_COLUMNS: tuple[tuple[str, str, Any, str | None], ...] = (
    ("controller", "---", lambda c: c.label(), None),
    ("score [rad] (95 % CI)", "---", lambda c: c.score_text(), None),
    ("worst", "---:", lambda c: _fig(c.worst_joint_rms), None),
    ("max e", "---:", lambda c: _fig(c.max_error), "max_error"),
    ("TV", "---:", lambda c: _flag(c.variation_ok, _fig(c.torque_variation)),
     "torque_variation"),
    ("flips", "---:", lambda c: _fig(c.sign_flips, "{:.3g}"), "sign_flips"),
    ("q̇/v̄", "---:", lambda c: _flag(c.speed_ok, _fig(c.peak_speed)), "peak_speed"),
    ("sat₁", "---:", lambda c: _fig(c.saturation_first, "{:.0%}"), "saturation_first"),
    ("settle", "---:", lambda c: _fig(c.settling, "{:.3g}"), "settling"),
    ("tracks", ":-:", _tracks_text, None),
)


def ranked_tables(cells: Sequence[Cell], defaults: dict[str, float]) -> str:
    """Per scenario and arm: the controllers ranked by score, with their intervals and the
    figures beside the score (:data:`RANKING_KEY`); a figure no cell recorded has no column."""
    chosen = _default_cells(cells, defaults)
    cols = [col for col in _RANK_COLUMNS
            if col[3] is None or any(getattr(c, col[3]) is not None for c in chosen)]
    missing = [col[0] for col in _RANK_COLUMNS if col not in cols]
    out: list[str] = [RANKING_KEY]
    if missing:
        out.append(f"Not recorded by these runs, so not shown: {', '.join(missing)}.\n")
    for scen in _ordered({c.scenario for c in chosen}):
        out.append(f"### {scen}\n")
        for arm in _ordered_arms({c.arm for c in chosen if c.scenario == scen}):
            group = sorted((c for c in chosen if c.scenario == scen and c.arm == arm),
                           key=_rank_key)
            out.append(f"**{arm}** (δ = {defaults.get(arm, group[0].delta) * 1e3:g} ms)\n")
            out.append("| # | " + " | ".join(col[0] for col in cols) + " |\n|---:|" +
                       "|".join(col[1] for col in cols) + "|")
            for i, c in enumerate(group, 1):
                out.append(f"| {i} | " + " | ".join(col[2](c) for col in cols) + " |")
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


#: The W/T/L marks: win, tie, loss, and both failed (counted apart from the ties).
MARKS = {"win": "W", "tie": "T", "loss": "L", "both failed": "F"}
#: Arms per W/T/L table (a wider suite is split, so a table fits an 800-px column).
ARMS_PER_TABLE = 4


def outcome(dnf: Cell, other: Cell) -> str:
    """:func:`compare`, with a tie of two failed cells told apart as ``"both failed"``."""
    res = compare(dnf, other)
    if res == "tie" and (dnf.failed or dnf.interval is None) and \
            (other.failed or other.interval is None):
        return "both failed"
    return res


def wtl_outcomes(cells: Sequence[Cell], defaults: dict[str, float]
                 ) -> dict[str, dict[str, dict[str, tuple[str, Cell, Cell]]]]:
    """{scenario: {rival family label: {arm: (outcome, DNF's cell, rival's cell)}}}: DNF's best
    of family against each rival family's best (module docstring); the DNF's own rows with
    other gains (:data:`nfdi.bench.names.NOT_RIVALS`) are no rival."""
    chosen = _default_cells(cells, defaults)
    index = {(c.scenario, c.arm, c.controller): c for c in chosen}
    table: dict[str, dict[str, dict[str, tuple[str, Cell, Cell]]]] = {}
    for scen in _ordered({c.scenario for c in chosen}):
        arms = _ordered_arms({c.arm for c in chosen if c.scenario == scen})
        families = _families({c.controller for c in chosen if c.scenario == scen})
        dnf = families.pop("dnf", None)
        families = {k: v for k, v in families.items() if k not in NOT_RIVALS}
        if dnf is None or not families:
            continue
        rows: dict[str, dict[str, tuple[str, Cell, Cell]]] = {}
        for rival in _ordered_ctrls(set(families)):
            name = " / ".join(_labelled(m) for m in families[rival])
            rows[name] = {}
            for arm in arms:
                a, b = (_best_in(index, scen, arm, members)
                        for members in (dnf, families[rival]))
                if a is not None and b is not None:
                    rows[name][arm] = (outcome(a, b), a, b)
        table[scen] = rows
    return table


def win_tie_loss(cells: Sequence[Cell], defaults: dict[str, float]) -> str:
    """Per scenario: DNF against each baseline on every arm (W/T/L/F) and the totals, in
    tables of at most :data:`ARMS_PER_TABLE` arms; a controller with variants in the scenario
    counts its best (module docstring)."""
    chosen = _default_cells(cells, defaults)
    out: list[str] = []
    for scen, rows in wtl_outcomes(cells, defaults).items():
        arms = _ordered_arms({a for row in rows.values() for a in row})
        members = _families({c.controller for c in chosen if c.scenario == scen})["dnf"]
        out.append(f"### DNF against each baseline — {scen}\n")
        if len(members) > 1:
            out.append(f"DNF: the better of {', '.join(map(display_name, members))} on each "
                       "arm.\n")
        for k in range(0, len(arms), ARMS_PER_TABLE):
            part = arms[k:k + ARMS_PER_TABLE]
            last = k + ARMS_PER_TABLE >= len(arms)
            out.append("| baseline | " + " | ".join(part) + (" | W/T/L/F |" if last else " |"))
            out.append("|---|" + ":-:|" * len(part) + ("---|" if last else ""))
            for name, row in rows.items():
                marks = [MARKS[row[a][0]] if a in row else "·" for a in part]
                tally = "/".join(str(sum(r[0] == res for r in row.values())) for res in MARKS)
                out.append(f"| {name} | " + " | ".join(marks) +
                           (f" | {tally} |" if last else " |"))
            out.append("")
    return "\n".join(out)


def sweep_table(cells: Sequence[Cell]) -> str:
    """The δ sweep: per arm, each controller's score at each δ (✗: does not track there), and
    the range of δ it tracks (:func:`_delta_range`: the failures inside it marked)."""
    sweep = [c for c in cells if c.scenario == "nominal"]
    out = []
    for arm in _ordered_arms({c.arm for c in sweep}):
        deltas = sorted({c.delta for c in sweep if c.arm == arm})
        if len(deltas) < 2:
            continue
        out.append(f"**{arm}**\n")
        out.append("| controller | " + " | ".join(f"{d * 1e3:g} ms" for d in deltas) +
                   " | δ range tracked |")
        out.append("|---|" + "---:|" * len(deltas) + "---:|")
        for ctrl in _ordered_ctrls({c.controller for c in sweep if c.arm == arm}):
            row, tracked, run = [], [], []
            for d in deltas:
                c = next((x for x in sweep if x.arm == arm and x.controller == ctrl
                          and x.delta == d), None)
                if c is None:
                    row.append("·")
                    continue
                run.append(d)
                row.append(("diverged" if c.failed else f"{c.score.mean:.3g}") +
                           c.untracked_mark)
                if c.tracks:
                    tracked.append(d)
            out.append(f"| {_labelled(ctrl)} | " + " | ".join(row) +
                       f" | {_delta_range(tracked, run)} |")
        out.append("")
    return "\n".join(out)


def _delta_range(tracked: list[float], run: list[float]) -> str:
    """``"2–20 ms"`` (smallest to largest δ tracked), with ``"✗ 10 ms"`` for the δ inside that
    range that do not track; ``"none"``."""
    if not tracked:
        return "none"
    lo, hi = min(tracked), max(tracked)
    gaps = [d for d in run if lo < d < hi and d not in tracked]
    text = f"{lo * 1e3:g} ms" if lo == hi else f"{lo * 1e3:g}–{hi * 1e3:g} ms"
    return text + (" (✗ " + ", ".join(f"{d * 1e3:g}" for d in gaps) + " ms)" if gaps else "")


def leaderboard_markdown(cells: Sequence[Cell], defaults: dict[str, float], *,
                         header: str = "", losses: str = "") -> str:
    """The whole leaderboard page (Markdown), the scenario table last; ``losses``: the
    "Where the DNF loses" section's text (:func:`nfdi.bench.losses.losses_section`), before
    the W/T/L tables."""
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
             f"RMS ≤ {TRACK_BAND} rad, a first-second peak speed ≤ {MAX_PEAK_SPEED:g} v̄_l "
             "on every joint (v̄_l the URDF velocity limit, or max(1, max|q̇_d,l|) rad/s; "
             "reported, not required, in initial-error) and a torque variation ≤ "
             f"{MAX_VARIATION_RATIO:g}× ct-exact's in the same cell (the median of the "
             "controllers completing every run where ct-exact does not); a condition whose "
             "figure the runs did not record is not checked.\n",
             "## Where the DNF loses\n" if losses else "", losses,
             "## Win / tie / loss of DNF\n",
             "W: DNF's interval entirely below the baseline's; L: entirely above; T: they "
             "overlap; F: both failed (any run diverged), counted apart from the ties. A "
             "failed cell loses to one that did not fail. A row `X / X+pred` "
             "(`X / X+obs`) counts the better of the two on each arm, and so does DNF's side "
             "(in encoder: dnf, its default with the velocity estimate, dnf+obs and dnf-raw, "
             f"without it). Arms in the suite's order, at most {ARMS_PER_TABLE} per table.\n",
             _not_rivals_note(cells), win_tie_loss(cells, defaults),
             "## Rankings\n", ranked_tables(cells, defaults),
             "## Scenarios\n", scenario_table_markdown() + "\n"]
    sweep = sweep_table(cells)
    if sweep:
        parts += ["## Sampling-period sweep (nominal scenario, gains re-derived at each δ)\n",
                  "✗: does not track at that δ (error, saturation or a failed run); ✗TV: "
                  f"tracks the error but spends more than {MAX_VARIATION_RATIO:g}× the cell's "
                  "reference torque variation; ✗q̇: its first-second peak speed exceeds "
                  f"{MAX_PEAK_SPEED:g} v̄.\n", sweep]
    return "\n".join(p for p in parts if p) + "\n"


def _not_rivals_note(cells: Sequence[Cell]) -> str:
    """The sentence saying which ranked rows the W/T/L leaves out (nothing when none ran)."""
    present = sorted({c.controller for c in cells if c.controller in NOT_RIVALS})
    return "".join(f"{display_name(n)}: {NOT_RIVALS[n]}, ranked beside dnf but not counted as "
                   "a baseline here.\n" for n in present)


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
