"""The suite's step-time pass: the median controller step time per arm and controller.

A separate pass in the calling process (never inside parallel workers, whose timings share the
cores); ``nfdi bench`` writes its table to ``OUT/step_times.json``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from nfdi.bench.names import display_name
from nfdi.bench.suite import HAND_ROWS, BenchSpec, default_delta_of
from nfdi.errors import NfdiError

__all__ = ["TIMING_REPEATS", "step_time_markdown", "step_times"]

#: Runs per (arm, controller) of the step-time pass (the median of their medians is kept).
TIMING_REPEATS = 3


def step_times(arms: Sequence[str], controllers: Sequence[str], *, duration: float = 1.0,
               cache: str | Path | None = None, polish: bool = True
               ) -> dict[str, dict[str, float | None]]:
    """Median controller step time (µs) per arm and controller, in this process, one by one.

    A separate pass (never inside parallel workers, whose timings share the cores): the
    nominal scenario for ``duration`` s at the arm's default δ (1 ms for ``-1ms``), seed 0 —
    or the next seed up to 4 when a run diverges before half of its steps (a median over a
    few steps would time the first call, not the controller); None when every seed does.
    Each is run :data:`TIMING_REPEATS` times; the median of the runs' medians is kept. A
    hand-tuned row (``dnf-hand``) is timed on its own arm only (:data:`HAND_ROWS`; the suite
    plans it nowhere else), and left out of the other arms' rows.
    """
    table: dict[str, dict[str, float | None]] = {}
    for arm in arms:
        table[arm] = {c: _median_step_us(arm, c, duration, polish, cache) for c in controllers
                      if arm in HAND_ROWS.get(c, (arm,))}
    return table


def _median_step_us(arm: str, controller: str, duration: float, polish: bool,
                    cache: str | Path | None) -> float | None:
    for seed in range(5):
        spec = BenchSpec(arm, controller, "nominal", seed, default_delta_of(arm), duration,
                         polish)
        medians = []
        for _ in range(TIMING_REPEATS):
            steps, planned = _timed_run(spec, cache)
            if steps is None or len(steps) < planned / 2:
                break
            medians.append(float(np.median(steps) * 1e6))
        else:
            return float(np.median(medians))
    return None


def _timed_run(spec: BenchSpec, cache: str | Path | None) -> tuple[np.ndarray | None, int]:
    """The step times of one run (a diverged run's partial ones) and its planned steps."""
    from nfdi.sim.closed_loop import simulate
    from nfdi.study.runner import build_run

    _, scenario, controller, plant = build_run(spec.run_spec(cache), spec.key)
    try:
        return simulate(plant, controller, scenario, progress=False).step_time, scenario.n_steps
    except NfdiError as exc:
        partial = getattr(exc, "partial_result", None)
        return (None if partial is None else partial.step_time), scenario.n_steps


def step_time_markdown(table: dict[str, dict[str, float | None]]) -> str:
    """The step-time table (µs): controllers as rows, arms as columns (the suite has ~40
    controller rows and 8 arms: this way round the table fits a page's width); "—" where a
    controller was not timed on an arm or every timing run diverged."""
    arms = list(table)
    ctrls = list(dict.fromkeys(c for row in table.values() for c in row))
    lines = ["| controller | " + " | ".join(arms) + " |", "|---|" + "---:|" * len(arms)]
    for c in ctrls:
        cells = ["—" if table[a].get(c) is None else f"{table[a][c]:.0f}" for a in arms]
        lines.append(f"| {display_name(c)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
