"""The sparse record of a long closed-loop run: every r-th step, with metrics over all of them.

``Scenario.record_every = r`` > 1 keeps the recorded instants only (0, r, 2r, … and the last),
samples the reference in chunks, and computes the metrics over every step as the run goes
(:class:`~nfdi.sim.streaming.StreamingMetrics`), so a run of millions of steps fits in memory.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi.errors import ShapeError
from nfdi.sim.divergence import speed_bounds
from nfdi.sim.recording import Recording
from nfdi.sim.result import Result, record_bytes

__all__ = ["SparseRecording"]


class _Instants:
    """t_i = i δ on demand (a sparse run keeps no array of every instant)."""

    def __init__(self, delta: float) -> None:
        self.delta = delta

    def __getitem__(self, i: int) -> float:
        return i * self.delta


class SparseRecording(Recording):
    """The record of a run that keeps every ``record_every``-th controller step (and the last
    state).

    The loop is the same; the reference is sampled in chunks, the Result keeps the states at
    the recorded instants (0, r, 2r, … and the last) with their step's u, τ_dist, flags, step
    time and diagnostics, and the metrics are computed over every step as the run goes
    (:class:`~nfdi.sim.streaming.StreamingMetrics`, in ``meta["metrics"]``).
    """

    CHUNK = 4096  # reference instants sampled at a time

    def _allocate(self) -> None:
        from nfdi.sim.streaming import StreamingMetrics

        n, K, sc = self.n, self.K, self.scenario
        r = self.every = sc.record_every
        self.rows = -(-K // r)  # recorded controller steps: 0, r, …
        self.t = _Instants(sc.delta)
        self._chunk_start = -2 * self.CHUNK  # no chunk yet
        qd_max = np.zeros((1, n))
        for c0 in range(0, K + 1, self.CHUNK):  # max |q̇_d| for the divergence bound
            _, qd, _ = self._sample(np.arange(c0, min(c0 + self.CHUNK, K + 1)))
            qd_max = np.maximum(qd_max, np.abs(qd).max(axis=0, keepdims=True))
        self.vmax = speed_bounds(self.robot, qd_max)
        self.q, self.qd = np.empty((self.rows, n)), np.empty((self.rows, n))
        self.u, self.tau_dist = np.zeros((self.rows, n)), np.zeros((self.rows, n))
        self._dist = np.zeros(n)
        self.q_last = self.qd_last = np.zeros(n)
        self.stream = StreamingMetrics(n, sc.delta, [(d.start, d.end) for d in sc.disturbances],
                                       sc.duration)

    def _record_estimate(self, diagnostics_per_step: int) -> int:
        # every step's time and saturation flag (8 + 1 B), the streamed metrics' step times (8 B)
        return record_bytes(self.n, self.rows, diagnostics_per_step) + 17 * self.K

    def _sample(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        q_d, qd_d, qdd_d = self.scenario.reference.sample(idx * self.scenario.delta)
        if q_d.shape != (idx.size, self.n):
            raise ShapeError(f"reference gives q_d of shape {q_d.shape[1:]}; "
                             f"expected ({self.n},)")
        return q_d, qd_d, qdd_d

    def _reference_at(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        if not self._chunk_start <= k < self._chunk_start + self.CHUNK:
            self._chunk_start = k
            q_d, qd_d, self._qdd = self._sample(np.arange(k, min(k + self.CHUNK + 1,
                                                                 self.K + 1)))
            self._xd = np.concatenate([q_d, qd_d], axis=1)
        i = k - self._chunk_start
        xd = self._xd
        return (xd[i].copy(), xd[min(i + 1, xd.shape[0] - 1)].copy(),
                None if self._qdd is None else self._qdd[i].copy())

    def _dist_row(self, k: int) -> np.ndarray:
        if k % self.every == 0:
            return self.tau_dist[k // self.every]
        self._dist[:] = 0.0
        return self._dist

    def _store_state(self, i: int, q: np.ndarray, v: np.ndarray) -> None:
        if i % self.every == 0 and i // self.every < self.rows:
            self.q[i // self.every], self.qd[i // self.every] = q, v
        self.q_last, self.qd_last = q, v

    def _record_step(self, k: int, u: np.ndarray, seen: np.ndarray) -> None:
        diag = self._step_diagnostics(seen)
        row = k // self.every if k % self.every == 0 else None
        self._store_diagnostics(row, k, diag, self.rows)
        q_d = self._reference_at(k)[0][: self.n]
        e = self.q_last - q_d  # the state at t_k (stored before the step)
        x_hat = diag.get("x_hat")
        e_hat = None
        if isinstance(x_hat, np.ndarray) and x_hat.shape == (2 * self.n,):
            e_hat = x_hat[: self.n] - q_d
        self.stream.add_step(k * self.scenario.delta, e, u, bool(self.saturated[k]),
                             float(self.step_time[k]), e_hat)
        if row is not None:
            self.u[row] = u

    def _result(self, states: int, status: str, extra: dict[str, Any] | None = None) -> Result:
        """Recorded rows of steps 0..states−1, the state at ``states``, streamed metrics."""
        r, delta = self.every, self.scenario.delta
        rows = -(-states // r)
        idx = np.append(np.arange(rows) * r, states)
        q_d, qd_d, _ = self._sample(idx)
        self.stream.add_state(states * delta, self.q_last - q_d[-1])
        meta = self._meta(status)
        meta["record_every"] = r
        meta["metrics"] = self.stream.result(status)
        if extra:
            meta.update(extra)
        steps = np.arange(rows) * r
        q_blend, qd_blend = self._blended(idx * delta, q_d, qd_d)
        return Result(
            t=idx * delta,
            q=np.concatenate([self.q[:rows], self.q_last[None]]),
            qd=np.concatenate([self.qd[:rows], self.qd_last[None]]),
            q_d=q_d, qd_d=qd_d,
            u=self.u[:rows], tau_dist=self.tau_dist[:rows],
            saturated=self.saturated[steps], step_time=self.step_time[steps],
            diagnostics={key: arr[:rows] for key, arr in self.diagnostics.items()},
            meta=meta, q_blend=q_blend, qd_blend=qd_blend,
        )
