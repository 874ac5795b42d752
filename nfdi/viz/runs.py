"""What the figures read from Results: labels, joints, windows, titles, divergence, limits.

A figure draws one Result or a ``{label: Result}`` mapping (:func:`as_runs`); everything it
says about the runs — the window's span, the title's arm, controller and δ, where a run
diverged, the effort limits — comes from the Results' arrays and ``meta`` through this module.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from nfdi.errors import ConfigError, InvalidChoiceError, ShapeError

__all__ = [
    "WINDOWS",
    "Window",
    "as_runs",
    "check_runs",
    "controller_name",
    "disturbance_spans",
    "divergence",
    "effort_limits",
    "joint_names",
    "planned_duration",
    "resolve_window",
    "run_title",
]

#: Time windows: the whole run (``auto``, ``all``), the paper's first 40 s, the last 10 s.
WINDOWS = ("auto", "all", "first40", "last10")


@dataclass(frozen=True)
class Window:
    """A time window [start, end] (s) of a figure and how its title names it."""

    name: str
    start: float
    end: float

    def mask(self, t: np.ndarray) -> np.ndarray:
        """The samples of ``t`` inside the window (closed, 1e-9 s of slack)."""
        return (t >= self.start - 1e-9) & (t <= self.end + 1e-9)

    @property
    def text(self) -> str:
        """``"first 40 s"``, ``"last 10 s (50–60 s)"``, ``"whole run (0–2 s)"`` — a run
        shorter than the paper's window is its whole run."""
        span = f"{self.start:g}–{self.end:g} s"
        length = self.end - self.start
        if self.name == "first40" and length >= 40.0 - 1e-9:
            return "first 40 s"
        if self.name == "last10" and length >= 10.0 - 1e-9:
            return f"last 10 s ({span})"
        return f"whole run ({span})"


def as_runs(results: Any) -> dict[str, Any]:
    """``{label: Result}`` from a Result (labelled by its controller) or a mapping."""
    if isinstance(results, Mapping):
        out = {str(k): v for k, v in results.items()}
    elif hasattr(results, "t"):
        out = {controller_name(results) or "run": results}
    else:
        raise ConfigError("expected a Result or a {label: Result} mapping, got "
                          f"{type(results).__name__}")
    if not out:
        raise ConfigError("no results to plot (the mapping is empty)")
    return out


def check_runs(runs: dict[str, Any]) -> int:
    """The runs' common joint count n; ShapeError when a run's arrays or n disagree."""
    n = None
    for label, r in runs.items():
        q, t = np.asarray(r.q), np.asarray(r.t)
        if q.ndim != 2 or q.shape[0] != t.shape[0]:
            raise ShapeError(f"result '{label}': q has shape {q.shape}, t {t.shape}; expected "
                             "q (K+1, n) with t (K+1,)")
        if n is not None and q.shape[1] != n:
            raise ShapeError(f"result '{label}' has {q.shape[1]} joints; the others have {n}")
        n = q.shape[1]
    assert n is not None
    return n


def _meta(result: Any) -> dict[str, Any]:
    return getattr(result, "meta", None) or {}


def controller_name(result: Any) -> str | None:
    """The run's controller name (``meta["controller_name"]``), if recorded."""
    name = _meta(result).get("controller_name")
    return str(name) if name else None


def joint_names(runs: dict[str, Any], n: int) -> list[str]:
    """The joints' names from the first run that records them, else ``joint 1`` …"""
    for r in runs.values():
        names = _meta(r).get("joint_names")
        if names and len(names) == n:
            return [str(s) for s in names]
    return [f"joint {j + 1}" for j in range(n)]


def planned_duration(result: Any) -> float | None:
    """The scenario's duration T (s), which a diverged run did not reach; None if unknown."""
    value = (_meta(result).get("scenario") or {}).get("duration")
    return None if value is None else float(value)


def divergence(result: Any) -> tuple[float, str] | None:
    """(t, reason) where the run diverged, or None: the last recorded instant and the
    closed loop's message without its "closed loop diverged at …:" head."""
    meta = _meta(result)
    if meta.get("status") != "diverged":
        return None
    message = str((meta.get("divergence") or {}).get("message", ""))
    reason = re.sub(r"^closed loop diverged at t = [^:]*:\s*", "", message)
    return float(np.asarray(result.t)[-1]), reason


def resolve_window(window: str, runs: dict[str, Any], duration: float | None = None) -> Window:
    """The window's span: ``auto``/``all`` the whole run, ``first40`` [0, min(40, T)],
    ``last10`` [T − 10, T] — T the given ``duration``, else the longest planned duration of
    the runs (so a diverged run does not shorten the window), else the longest record."""
    if window not in WINDOWS:
        raise InvalidChoiceError("window", window, WINDOWS)
    starts = [float(np.asarray(r.t)[0]) for r in runs.values()]
    if duration is None:
        planned = [d for d in (planned_duration(r) for r in runs.values()) if d is not None]
        recorded = [float(np.asarray(r.t)[-1]) for r in runs.values()]
        duration = max(planned + recorded)
    start = min(starts)
    if window == "first40":
        return Window("first40", start, min(start + 40.0, duration))
    if window == "last10":
        return Window("last10", max(start, duration - 10.0), duration)
    return Window("all", start, duration)


def disturbance_spans(result: Any) -> list[tuple[float, float]]:
    """[(start, end)] of the disturbance windows in ``meta["scenario"]``, sorted."""
    scenario = _meta(result).get("scenario") or {}
    return sorted((float(d["start"]), float(d["end"])) for d in scenario.get("disturbances", []))


def _common(values: list[Any]) -> Any:
    unique = list(dict.fromkeys(v for v in values if v is not None))
    return unique[0] if len(unique) == 1 else None


def run_title(runs: dict[str, Any], what: str, window: Window | None = None) -> str:
    """``"ur5 · dnf · δ = 5 ms — tracking errors, whole run (0–2 s)"``: the arm, the
    controllers (labels), δ when the runs share them, what is drawn and the window."""
    arm = _common([_meta(r).get("plant_name") for r in runs.values()])
    delta = _common([(_meta(r).get("scenario") or {}).get("delta") for r in runs.values()])
    labels = list(runs)
    who = labels[0] if len(labels) == 1 else (" vs ".join(labels) if len(labels) <= 3
                                              else f"{len(labels)} runs")
    head = " · ".join(p for p in (arm, who, None if delta is None
                                  else f"δ = {1e3 * float(delta):g} ms") if p)
    tail = what if window is None else f"{what}, {window.text}"
    return f"{head} — {tail}" if head else tail[:1].upper() + tail[1:]


def effort_limits(result: Any, limits: Any = None) -> tuple[np.ndarray | None, bool]:
    """(per-joint effort limits (n,) or None, whether the run clipped at them).

    ``limits`` (a number or (n,)) wins; then ``meta["scenario"]["effort_limit"]``; then the
    plant's URDF efforts, the plant rebuilt from ``meta["plant"]`` (None when it cannot be:
    the figure then draws no limit). Infinite entries (no limit given) are kept as inf.
    """
    n = np.asarray(result.q).shape[1]
    scenario = _meta(result).get("scenario") or {}
    clipped = bool(scenario.get("saturate", True))
    if limits is None:
        limits = scenario.get("effort_limit")
    if limits is None:
        limits = _plant_efforts(result)
    if limits is None:
        return None, clipped
    values = np.broadcast_to(np.asarray(limits, dtype=float), (n,)).copy()
    return values, clipped


def _plant_efforts(result: Any) -> np.ndarray | None:
    from nfdi.errors import NfdiError

    if not isinstance(_meta(result).get("plant"), dict):
        return None
    from nfdi.viz.meshcat_html import robot_from_result

    try:
        with warnings.catch_warnings():  # meshes left out: only the dynamics are read here
            warnings.simplefilter("ignore")
            robot = robot_from_result(result)
    except (NfdiError, OSError, ValueError):
        return None
    efforts = np.asarray(robot.effort_limit, dtype=float)
    return efforts if efforts.shape == (np.asarray(result.q).shape[1],) else None
