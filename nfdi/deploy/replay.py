"""Recorded closed-loop runs for the C++ library's checks and its step-time benchmark.

A replay file holds, per control step k of a run, what the controller was given and what the
actuators applied: x(k) (as the controller saw it), x_d(k), x_d(k+1) and u(k) after the clip.
Format (read by ``nfdi/deploy/cpp/tools/replay.hpp``): the 8 bytes ``NFDIRPL1``, int64 n,
int64 steps, then steps × 7n float64, little-endian.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.control.base import Controller

__all__ = ["RecordingController", "Replay", "read_replay", "write_replay"]

_MAGIC = b"NFDIRPL1"


@dataclass(frozen=True)
class Replay:
    """A run's controller inputs and applied torques: x, xd, xd1 (K, 2n), applied (K, n)."""

    x: np.ndarray
    xd: np.ndarray
    xd1: np.ndarray
    applied: np.ndarray

    @property
    def steps(self) -> int:
        """K."""
        return int(self.x.shape[0])


class RecordingController(Controller):
    """Wraps a controller and records what each step was given and returned (x, x_d(k),
    x_d(k+1), u_c) and what it was told (``notify_applied``: whether clipped)."""

    def __init__(self, inner: Controller) -> None:
        self.inner = inner
        self.n, self.delta, self.name = inner.n, inner.delta, inner.name
        self.inputs: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.commanded: list[np.ndarray] = []
        self.saturated: list[bool] = []

    @property
    def law_version(self) -> int | None:
        """The wrapped controller's."""
        return self.inner.law_version

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """Reset the wrapped controller and forget the record."""
        self.inputs, self.commanded, self.saturated = [], [], []
        self.inner.reset(x0, xd0)

    def step(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
             qdd_k: np.ndarray | None = None) -> np.ndarray:
        """The wrapped step, recorded."""
        self.inputs.append((np.array(x, dtype=float), np.array(xd_k, dtype=float),
                            np.array(xd_k1, dtype=float)))
        u = self.inner.step(k, x, xd_k, xd_k1, qdd_k)
        self.commanded.append(np.array(u, dtype=float))
        return u

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """Recorded (whether clipped), then passed on."""
        self.saturated.append(bool(saturated))
        self.inner.notify_applied(u, saturated)

    def diagnostics(self) -> dict[str, Any]:
        """The wrapped controller's."""
        return self.inner.diagnostics()

    def config(self) -> dict[str, Any]:
        """The wrapped controller's."""
        return self.inner.config()

    def replay(self, applied: np.ndarray) -> Replay:
        """The record as a :class:`Replay`, with the run's applied torques (``Result.u``)."""
        x, xd, xd1 = (np.array([row[i] for row in self.inputs]) for i in range(3))
        return Replay(x, xd, xd1, np.asarray(applied, dtype=float)[: len(self.inputs)])


def write_replay(replay: Replay, path: str | Path) -> Path:
    """Write ``replay`` in the binary format of the module docstring."""
    n = replay.applied.shape[1]
    rows = np.concatenate([replay.x, replay.xd, replay.xd1, replay.applied], axis=1)
    path = Path(path)
    with open(path, "wb") as f:
        f.write(_MAGIC)
        f.write(np.array([n, replay.steps], dtype="<i8").tobytes())
        f.write(np.ascontiguousarray(rows, dtype="<f8").tobytes())
    return path


def read_replay(path: str | Path) -> Replay:
    """Read a replay file."""
    data = Path(path).read_bytes()
    if data[:8] != _MAGIC:
        raise ValueError(f"'{path}' is not a replay file (NFDIRPL1)")
    n, steps = np.frombuffer(data[8:24], dtype="<i8")
    rows = np.frombuffer(data[24:], dtype="<f8").reshape(int(steps), 7 * int(n))
    n = int(n)
    return Replay(rows[:, : 2 * n], rows[:, 2 * n : 4 * n], rows[:, 4 * n : 6 * n],
                  rows[:, 6 * n :])
