"""The metrics of one run as a typed object: ``result.metrics()`` / ``compute_metrics(...)``.

    m = result.metrics()
    m.rms                      # whole-run RMS tracking error per joint (rad), an array
    m.window("last_10s").rms   # a window's RMS per joint
    m.to_dict()                # the JSON form, :func:`nfdi.sim.metrics.metrics_record`

Per-joint figures are (n,) float arrays, NaN where a figure does not exist (a joint that never
settled or never recovered, an empty window); ``print(m)`` shows NaN as ``—``. Metrics is not
subscriptable: ``m["rms"]`` raises a TypeError naming the field to use.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nfdi.errors import ConfigError

__all__ = ["DisturbanceStats", "Metrics", "WindowStats"]


def _per_joint(values: Any, n: int) -> np.ndarray:
    """(n,) floats from a list with None (→ NaN), or all-NaN when the list is missing."""
    if values is None:
        return np.full(n, np.nan)
    return np.array([np.nan if v is None else float(v) for v in values], dtype=float)


def _number(value: Any) -> float:
    return np.nan if value is None else float(value)


@dataclass(frozen=True)
class WindowStats:
    """RMS and max |e| per joint over a time window [t0, t1] (clipped to the run)."""

    start: float
    end: float
    samples: int
    rms: np.ndarray
    max: np.ndarray


@dataclass(frozen=True)
class DisturbanceStats:
    """A disturbance window and the time to recover after it, per joint (NaN: never)."""

    start: float
    end: float
    recovery_time: np.ndarray


@dataclass(frozen=True)
class Metrics:
    """Tracking, recovery, effort and compute-time figures of a run (per joint, n,).

    Attributes:
        status: ``"completed"``, ``"diverged"``, ...
        duration: recorded duration (s).
        windows: {name: WindowStats} (``all``, ``first_40s``, ``last_10s``, ``disturbance``…).
        settling_time: first time after which |e| stays ≤ ``settling_threshold`` (s).
        settling_threshold: its threshold (rad).
        disturbances: one DisturbanceStats per disturbance.
        torque_rms, torque_peak: RMS and max |u| (N·m).
        chattering: mean |u(k+1) − u(k)| over the last 10 s (N·m per step).
        saturation_fraction: share of steps where saturation clipped u.
        step_time_median: median seconds per controller step.
        step_time_p99: 99th percentile of the seconds per controller step.
        dnf_state: the DNF state's own error q̂ − q_d in the same windows (DNF runs; else
            None).
        conditions: the learning conditions' fractions and worst margins (runs with
            ``diagnostics="full"``; else None), :func:`nfdi.control.conditions.summarize_margins`.
    """

    status: str | None
    duration: float
    windows: dict[str, WindowStats]
    settling_time: np.ndarray
    settling_threshold: float
    disturbances: tuple[DisturbanceStats, ...]
    torque_rms: np.ndarray
    torque_peak: np.ndarray
    chattering: np.ndarray
    saturation_fraction: float
    step_time_median: float
    step_time_p99: float = np.nan
    dnf_state: dict[str, WindowStats] | None = None
    conditions: dict[str, Any] | None = None
    _raw: dict[str, Any] = field(repr=False, compare=False, default_factory=dict)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Metrics:
        """From the JSON dict of :func:`~nfdi.sim.metrics.metrics_record` (or a run record)."""
        n = len(data["windows"]["all"]["rms"] or data.get("torque", {}).get("rms") or [])

        def stats(spans: dict[str, Any]) -> dict[str, WindowStats]:
            return {name: WindowStats(float(w["window"][0]), float(w["window"][1]),
                                      int(w["samples"]), _per_joint(w["rms"], n),
                                      _per_joint(w["max"], n))
                    for name, w in spans.items()}

        windows = stats(data["windows"])
        dnf_state = stats(data["dnf_state"]) if data.get("dnf_state") else None
        dists = tuple(DisturbanceStats(float(d["start"]), float(d["end"]),
                                       _per_joint(d["recovery_time"], n))
                      for d in data.get("disturbances", []))
        torque, chat = data.get("torque", {}), data.get("chattering", {})
        sat, steps = data.get("saturation_fraction"), data.get("step_time") or {}
        return cls(
            status=data.get("status"), duration=float(data["duration"]), windows=windows,
            settling_time=_per_joint(data.get("settling", {}).get("time"), n),
            settling_threshold=float(data.get("settling", {}).get("threshold", np.nan)),
            disturbances=dists, torque_rms=_per_joint(torque.get("rms"), n),
            torque_peak=_per_joint(torque.get("peak"), n),
            chattering=_per_joint(chat.get("last_10s"), n),
            saturation_fraction=_number(sat),
            step_time_median=_number(steps.get("median")),
            step_time_p99=_number(steps.get("p99")), dnf_state=dnf_state,
            conditions=copy.deepcopy(data.get("conditions")), _raw=copy.deepcopy(data))

    def to_dict(self) -> dict[str, Any]:
        """The JSON dict (the format of :func:`~nfdi.sim.metrics.metrics_record`)."""
        return copy.deepcopy(self._raw)

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.torque_rms.shape[0])

    def window(self, name: str) -> WindowStats:
        """A window by name (``"last_10s"``, ``"first_40s"``, ``"disturbance"``, ...)."""
        try:
            return self.windows[name]
        except KeyError:
            raise ConfigError(f"no window {name!r} in these metrics; windows: "
                              f"{', '.join(self.windows)}") from None

    @property
    def rms(self) -> np.ndarray:
        """Whole-run RMS tracking error per joint (rad)."""
        return self.windows["all"].rms

    @property
    def max_error(self) -> np.ndarray:
        """Whole-run max |e| per joint (rad)."""
        return self.windows["all"].max

    @property
    def recovery_time(self) -> np.ndarray:
        """Recovery time after the first disturbance per joint (s; NaN: none or never)."""
        return self.disturbances[0].recovery_time if self.disturbances else np.full(self.n,
                                                                                    np.nan)

    def __eq__(self, other: object) -> bool:
        """Equal when their JSON forms are (the typed fields derive from it)."""
        if not isinstance(other, Metrics):
            return NotImplemented
        return self._raw == other._raw

    __hash__ = None  # type: ignore[assignment]

    def __getitem__(self, key: Any) -> Any:
        """Not a dict: the TypeError names the typed field (or ``to_dict()``) to use."""
        fields = {"rms": "m.rms", "max": "m.max_error", "windows": "m.window(name).rms",
                  "disturbances": "m.recovery_time / m.disturbances",
                  "torque": "m.torque_rms / m.torque_peak", "settling": "m.settling_time",
                  "step_time": "m.step_time_median", "chattering": "m.chattering",
                  "saturation_fraction": "m.saturation_fraction", "status": "m.status"}
        hint = (fields.get(key) if isinstance(key, str) else None) or "its named fields"
        raise TypeError(f"Metrics is typed, not a dict: use {hint} instead of m[{key!r}] "
                        "(per-joint arrays, NaN where a figure does not exist), or "
                        "m.to_dict() for the JSON dict")

    def __str__(self) -> str:
        def fmt(a: np.ndarray) -> str:
            return "[" + ", ".join("—" if v != v else f"{v:.3g}" for v in a) + "]"

        lines = [f"Metrics: {self.status}, {self.duration:g} s, {self.n} joints",
                 f"  RMS error [rad]   {fmt(self.rms)}",
                 f"  max |e| [rad]     {fmt(self.max_error)}",
                 f"  settling [s]      {fmt(self.settling_time)}  (|e| ≤ "
                 f"{self.settling_threshold:g} rad)",
                 f"  torque RMS [N·m]  {fmt(self.torque_rms)}",
                 f"  torque peak [N·m] {fmt(self.torque_peak)}",
                 f"  saturated steps   {self.saturation_fraction:.3g}"]
        if self.disturbances:
            lines.insert(4, f"  recovery [s]      {fmt(self.recovery_time)}")
        return "\n".join(lines)
