"""The figures beside a cell's score, from its completed runs' records
(:mod:`nfdi.bench.leaderboard`; the per-run figures are :func:`nfdi.bench.runs.run_metrics`'s).

Per cell: ``max_error`` max |e| after 1 s (worst joint and run, rad); ``torque_variation``
Σ|Δu| per second ÷ τ_max and ``sign_flips`` the Δu sign changes per second (worst joint,
mean over runs); ``peak_speed`` first-second max |q̇_l|/v̄_l and ``saturation_first`` the
first second's saturated share (worst joint and run); ``settling`` the time |e| stays within
:data:`nfdi.bench.runs.SETTLING_BAND` from (worst joint and run; inf when a joint never
settled). A figure the runs did not record is None — except the torque variation of a run
recorded before it existed, derived from its ``chattering`` (mean |Δu| per step after 1 s):
÷ the control period and ÷ the suite's τ_max of the arm, the same quantity.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

__all__ = ["cell_figures", "run_torque_variation"]


def cell_figures(runs: Sequence[dict[str, Any]]) -> dict[str, float | None]:
    """The :class:`~nfdi.bench.leaderboard.Cell` fields beside the score (module docstring)."""
    return {
        "max_error": _worst(runs, lambda r: _per_joint(r, "max_error"), max),
        "torque_variation": _mean(runs, run_torque_variation),
        "sign_flips": _mean(runs, lambda r: _max_of(_per_joint(r, "sign_flips"))),
        "peak_speed": _worst(runs, lambda r: _per_joint(r, "peak_speed"), max),
        "saturation_first": _worst(runs, lambda r: _scalar(r, "saturation_first"), max),
        "settling": _worst(runs, _settling, max),
    }


def run_torque_variation(run: dict[str, Any]) -> float | None:
    """The worst joint's Σ|Δu| per second ÷ τ_max,l after 1 s of one run (None: unknown)."""
    recorded = _per_joint(run, "torque_variation")
    if recorded is not None:
        return _max_of(recorded)
    chat, period = _per_joint(run, "chattering"), run.get("control_delta") or run.get("delta")
    if chat is None or not period or not run.get("arm"):
        return None
    from nfdi.bench.stresses import effort_limit_of
    from nfdi.bench.suite import suite_robot

    try:
        tau_max = effort_limit_of(run["arm"], suite_robot(run["arm"]))
    except Exception:  # an arm the suite does not know: the figure is unknown, not an error
        return None
    return _max_of([c / float(period) / float(t) if c is not None else None
                    for c, t in zip(chat, tau_max, strict=False)])


def _per_joint(run: dict[str, Any], name: str) -> list[Any] | None:
    value = (run.get("metrics") or {}).get(name)
    return value if isinstance(value, list) and value else None


def _scalar(run: dict[str, Any], name: str) -> float | None:
    value = (run.get("metrics") or {}).get(name)
    return None if value is None else float(value)


def _settling(run: dict[str, Any]) -> float | None:
    times = _per_joint(run, "settling")
    if times is None:
        return None
    return max(math.inf if t is None else float(t) for t in times)


def _max_of(values: list[Any] | None) -> float | None:
    if values is None:
        return None
    vals = [float(v) for v in values if v is not None]
    return max(vals) if vals else None


def _worst(runs: Sequence[dict[str, Any]], figure: Any, pick: Any) -> float | None:
    vals = []
    for run in runs:
        v = figure(run)
        v = _max_of(v) if isinstance(v, list) else v
        if v is None:
            return None  # a run without the figure: the cell's worst is unknown
        vals.append(v)
    return pick(vals) if vals else None


def _mean(runs: Sequence[dict[str, Any]], figure: Any) -> float | None:
    vals = [figure(r) for r in runs]
    if not vals or any(v is None for v in vals):
        return None
    return sum(vals) / len(vals)
