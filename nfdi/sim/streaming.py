"""Run metrics computed step by step, for runs that record only every k-th step.

:class:`StreamingMetrics` sees every controller step of a run (t_k, e_k = q_k − q_d(k), u_k,
saturation, step time, the DNF state's error) and produces the same dict as
:func:`nfdi.sim.metrics.metrics_record` on the full recording, without keeping the run:
window sums (RMS, max) accumulate as the samples arrive; the last 10 s (``last_10s``
windows, chattering over the last 10 s) come from a ring buffer of that length; recovery
times from a trailing 1-s buffer of e² after each disturbance; the step time is kept whole
(8 bytes per step) so its median and 99th percentile are exact too. Every figure is over
every step; sums run in another order than the batch form, so they agree to round-off.
"""

from __future__ import annotations

import collections
import math
from array import array
from typing import Any

import numpy as np

from nfdi._checks import jsonable
from nfdi.sim.metrics import (
    RECOVERY_BASELINE,
    RECOVERY_FACTOR,
    RECOVERY_WINDOW,
    SETTLING_THRESHOLD,
    _windows,
    window_stats,
)

__all__ = ["StreamingMetrics"]


class _Window:
    """Count, Σe² and max |e| per joint of the samples with t0 ≤ t ≤ t1 (tolerance 1e-9)."""

    def __init__(self, t0: float, t1: float, n: int, t1_report: float | None = None) -> None:
        self.t0, self.t1 = t0, t1  # t1 = inf: the window runs to the end of the run
        self.t1_report = t1 if t1_report is None else t1_report
        self.count, self.sq, self.max = 0, np.zeros(n), np.zeros(n)

    def add(self, t: float, e: np.ndarray) -> None:
        tol = 1e-9 * max(1.0, abs(t))
        if self.t0 - tol <= t <= self.t1 + tol:
            self.count += 1
            self.sq += e * e
            np.maximum(self.max, np.abs(e), out=self.max)

    def stats(self, t_first: float, t_last: float) -> dict[str, Any]:
        lo, hi = max(self.t0, t_first), min(self.t1, t_last)
        if hi < lo or self.count == 0:
            return {"window": [self.t0, min(self.t1_report, t_last)], "samples": 0,
                    "rms": None, "max": None}
        return {"window": [lo, hi], "samples": self.count,
                "rms": np.sqrt(self.sq / self.count).tolist(), "max": self.max.tolist()}


class _Recovery:
    """Recovery time of one disturbance (as :func:`~nfdi.sim.metrics.recovery_time`)."""

    def __init__(self, start: float, end: float, n: int, width: int) -> None:
        self.start, self.end, self.n = start, end, n
        self.baseline = _Window(start - RECOVERY_BASELINE, start, n)
        self.recent: collections.deque = collections.deque(maxlen=width)  # e² of the last w
        self.width = width
        self.time: list[float | None] = [None] * n
        self.threshold: np.ndarray | None = None

    def add(self, t: float, e: np.ndarray) -> None:
        tol = 1e-9 * max(1.0, abs(self.start))
        if self.start - RECOVERY_BASELINE - tol <= t < self.start - tol:
            self.baseline.add(t, e)
        self.recent.append(e * e)
        tol_end = 1e-9 * max(1.0, abs(self.end))
        if t < self.end - tol_end or len(self.recent) < self.width or self.baseline.count == 0:
            return
        if self.threshold is None:
            self.threshold = RECOVERY_FACTOR * np.sqrt(self.baseline.sq / self.baseline.count)
        if all(v is not None for v in self.time):
            return
        mrms = np.sqrt(np.sum(self.recent, axis=0) / self.width)
        for j in range(self.n):
            if self.time[j] is None and mrms[j] < self.threshold[j]:
                self.time[j] = float(t - self.end)


class StreamingMetrics:
    """metrics_record's figures of a run, fed one controller step at a time.

    Args:
        n: joints.
        delta: control period δ (s).
        disturbances: the scenario's (start, end) windows.
        duration: the scenario's T (windows that end at T are open-ended here).
    """

    def __init__(self, n: int, delta: float, disturbances: list[tuple[float, float]],
                 duration: float) -> None:
        self.n, self.delta = n, float(delta)
        self.disturbances = sorted(disturbances)
        full = {name: span for name, span in
                _windows(float(duration), self.disturbances).items() if name != "last_10s"}
        end_tol = 1e-9 * max(1.0, duration)
        # windows ending at the run's end are open-ended: a run that stops early clips them
        self.spans = {name: (a, math.inf if abs(b - duration) <= end_tol else b)
                      for name, (a, b) in full.items()}
        self.err = {name: _Window(a, b, n, full[name][1]) for name, (a, b) in self.spans.items()}
        self.err_hat = {name: _Window(a, b, n, full[name][1])
                        for name, (a, b) in self.spans.items()}
        tail = math.ceil(10.0 / self.delta) + 3
        self.tail: collections.deque = collections.deque(maxlen=tail)  # (t, e, u, e_hat)
        width = max(1, round(RECOVERY_WINDOW / self.delta))
        self.recoveries = [_Recovery(a, b, n, width) for a, b in self.disturbances]
        self.until = self.disturbances[0][0] if self.disturbances else math.inf
        self.settle_time = [0.0] * n
        self.settle_pending = [False] * n
        self.u_sq, self.u_max, self.du_sum = np.zeros(n), np.zeros(n), np.zeros(n)
        self.u_prev: np.ndarray | None = None
        self.steps = self.saturated = 0
        self.step_times = array("d")  # 8 B per step (a list of floats takes 32)
        self.t_first: float | None = None
        self.t_last = 0.0
        self.has_hat = False

    def add_state(self, t: float, e: np.ndarray) -> None:
        """The tracking error e = q − q_d at instant t (every instant, t_0 … t_K)."""
        if self.t_first is None:
            self.t_first = t
        self.t_last = t
        for w in self.err.values():
            w.add(t, e)
        for r in self.recoveries:
            r.add(t, e)
        if t <= self.until + 1e-9:
            above = np.abs(e) > SETTLING_THRESHOLD
            for j in range(self.n):
                if above[j]:
                    self.settle_pending[j] = True
                elif self.settle_pending[j]:
                    self.settle_time[j] = t
                    self.settle_pending[j] = False
        self._e_last = e

    def add_step(self, t: float, e: np.ndarray, u: np.ndarray, saturated: bool,
                 step_time: float, e_hat: np.ndarray | None) -> None:
        """Controller step k at t_k: its state error e(k), torque, flags, DNF-state error."""
        self.add_state(t, e)
        self.steps += 1
        self.saturated += bool(saturated)
        self.step_times.append(step_time)
        self.u_sq += u * u
        np.maximum(self.u_max, np.abs(u), out=self.u_max)
        if self.u_prev is not None:
            self.du_sum += np.abs(u - self.u_prev)
        self.u_prev = u.copy()
        if e_hat is not None:
            self.has_hat = True
            for w in self.err_hat.values():
                w.add(t, e_hat)
        self.tail.append((t, e, u.copy(), e_hat))

    def result(self, status: str | None) -> dict[str, Any]:
        """The metrics dict (as :func:`nfdi.sim.metrics.metrics_record`)."""
        t_end, t0 = self.t_last, self.t_first or 0.0
        spans = _windows(t_end, self.disturbances)
        windows = {name: self.err[name].stats(t0, t_end) for name in self.err}
        tail_t = np.array([row[0] for row in self.tail] + [t_end])
        tail_e = np.array([row[1] for row in self.tail] + [self._e_last])
        a, b = spans["last_10s"]
        windows["last_10s"] = window_stats(tail_t, tail_e, a, b)
        metrics: dict[str, Any] = {
            "status": status, "duration": float(t_end),
            "windows": {name: windows[name] for name in spans}, "disturbances": [],
        }
        until = self.disturbances[0][0] if self.disturbances else float(t_end)
        settle = [None if p else s for s, p in zip(self.settle_time, self.settle_pending,
                                                    strict=True)]
        metrics["settling"] = {"threshold": SETTLING_THRESHOLD, "until": until, "time": settle}
        for r in self.recoveries:
            rec = r.time if r.end <= t_end else [None] * self.n
            metrics["disturbances"].append({
                "start": r.start, "end": r.end, "recovery_time": rec,
                "recovery_time_max": None if any(v is None for v in rec) else max(rec)})
        if self.steps:
            tail_u = np.array([row[2] for row in self.tail])
            last = tail_t[:-1] >= t_end - 10.0 - 1e-9
            du_last = np.abs(np.diff(tail_u[last], axis=0))
            st = np.frombuffer(self.step_times, dtype=float)
            metrics["torque"] = {"rms": np.sqrt(self.u_sq / self.steps).tolist(),
                                 "peak": self.u_max.tolist()}
            metrics["chattering"] = {
                "all": (self.du_sum / (self.steps - 1)).tolist() if self.steps > 1 else None,
                "last_10s": du_last.mean(axis=0).tolist() if du_last.shape[0] else None,
            }
            metrics["saturation_fraction"] = self.saturated / self.steps
            metrics["step_time"] = {"median": float(np.median(st)),
                                    "p99": float(np.percentile(st, 99)),
                                    "mean": float(np.mean(st))}
        else:
            metrics["torque"] = {"rms": None, "peak": None}
            metrics["chattering"] = {"all": None, "last_10s": None}
            metrics["saturation_fraction"] = None
            metrics["step_time"] = {"median": None, "p99": None, "mean": None}
        if self.has_hat:
            t_hat_end = tail_t[-2] if len(tail_t) > 1 else t_end
            hat = {name: self.err_hat[name].stats(t0, t_hat_end) for name in self.err_hat}
            tail_h = np.array([row[3] for row in self.tail])
            a, b = spans["last_10s"]
            hat["last_10s"] = window_stats(tail_t[:-1], tail_h, a, b)
            metrics["dnf_state"] = {name: hat[name] for name in spans}
        return jsonable(metrics, "metrics", nan_to_none=True)
