"""Desired trajectories from samples: a CSV file or arrays (docs/src/theory.md §0).

:class:`TabulatedReference` interpolates sampled q_d (and optionally q̇_d, q̈_d) with
interpolating B-splines of a stated order k (``scipy.interpolate.make_interp_spline``; default
k = 5, so q̈_d is continuous); a derivative that is not given is the derivative of the spline
of the quantity above it (q̇_d = d/dt spline(q_d), q̈_d = d/dt spline(q̇_d)).

CSV layout (:meth:`TabulatedReference.from_csv`): one row per sample, comma separated, time in
s strictly increasing from t = 0, positions in rad (m for prismatic joints), a header row::

    t,q1,...,qn[,qd1,...,qdn[,qdd1,...,qddn]]

(any column names: the count 1 + n, 1 + 2n or 1 + 3n decides; give ``n`` to say which).
Every bad file raises :class:`~nfdi.errors.ConfigError` naming the file, the row (1-based line
number of the file) and the column: unreadable cells, NaN/inf, non-increasing time, a wrong
column count, positions outside the robot's limits; a run longer than the table is rejected
by :class:`~nfdi.sim.scenario.Scenario` (``Reference.duration``).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.interpolate import make_interp_spline

from nfdi.errors import ConfigError, ShapeError
from nfdi.sim.reference import READERS, Reference, RefValue

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot

__all__ = ["TabulatedReference", "read_trajectory_csv", "write_trajectory_csv"]

_TIME_TOL = 1e-9


class TabulatedReference(Reference):
    """q_d(t) (and q̇_d, q̈_d) interpolated from samples with splines of order ``order``.

    Args:
        times: sample times t_j in s, shape (N,), strictly increasing, t_0 = 0.
        positions: q_d(t_j), shape (N, n).
        velocities: q̇_d(t_j), shape (N, n), or None (derivative of the position spline).
        accelerations: q̈_d(t_j), shape (N, n), or None (derivative of the velocity spline).
        order: spline order k (1..5; N > k samples are needed).
        source: where the samples came from (a file name), used in messages and metadata.
        joint_names: for the messages of :meth:`check_limits` (default q1..qn).

    Raises:
        ShapeError: arrays of inconsistent shapes.
        ConfigError: NaN/inf, non-increasing time, t_0 ≠ 0, too few samples for ``order``.
    """

    def __init__(self, times: Any, positions: Any, velocities: Any = None,
                 accelerations: Any = None, *, order: int = 5, source: str = "<array>",
                 joint_names: Any = None) -> None:
        self.source = str(source)
        t = np.array(times, dtype=float).reshape(-1)
        q = _as_table(positions, "positions", t.shape[0], None, self.source)
        n = q.shape[1]
        qd = None if velocities is None else _as_table(velocities, "velocities", t.shape[0], n,
                                                        self.source)
        qdd = None if accelerations is None else _as_table(
            accelerations, "accelerations", t.shape[0], n, self.source)
        if qdd is not None and qd is None:
            raise ConfigError(f"{self.source}: accelerations given without velocities")
        _check_times(t, self.source)
        if isinstance(order, bool) or int(order) != order or not 1 <= order <= 5:
            raise ConfigError(f"{self.source}: spline order must be an integer 1..5, got {order!r}")
        order = int(order)
        if t.shape[0] <= order:
            raise ConfigError(f"{self.source}: {t.shape[0]} samples; a spline of order {order} "
                              f"needs at least {order + 1}")
        self.n, self.order = n, order
        self.times, self.positions = t, q
        self.velocities, self.accelerations = qd, qdd
        for arr in (t, q, qd, qdd):
            if arr is not None:
                arr.flags.writeable = False
        self.joint_names = (tuple(joint_names) if joint_names is not None
                            else tuple(f"q{i + 1}" for i in range(n)))
        self.duration = float(t[-1])
        self._lines: list[int] | None = None  # file line of each sample (from_csv)
        self._pos = make_interp_spline(t, q, k=order)
        self._vel = self._pos.derivative(1) if qd is None else make_interp_spline(t, qd, k=order)
        self._acc = self._vel.derivative(1) if qdd is None else make_interp_spline(t, qdd,
                                                                                   k=order)

    @classmethod
    def from_csv(cls, path: str | Path, *, n: int | None = None, order: int = 5,
                 robot: Robot | None = None) -> TabulatedReference:
        """Read a CSV trajectory (module docstring); with ``robot``, check n and its limits.

        Args:
            path: the CSV file.
            n: number of joints (default: ``robot.n``, else the positions-only reading).
            order: spline order of the missing derivatives.
            robot: an :class:`nfdi.Robot`: n, joint names and position limits are checked.

        Raises:
            ConfigError: naming the file, row and column (module docstring).
        """
        if robot is not None and n is None:
            n = robot.n
        t, q, qd, qdd, lines = _read_csv(path, n)
        names = None if robot is None else list(robot.joint_names)
        ref = cls(t, q, qd, qdd, order=order, source=str(path), joint_names=names)
        ref._lines = lines
        if robot is not None:
            ref.check_limits(robot.position_lower, robot.position_upper)
        return ref

    def check_limits(self, lower: Any, upper: Any) -> None:
        """Check every sample (and the spline between samples) lies in [lower, upper].

        Raises:
            ConfigError: naming the joint, the time, the value and its limits.
        """
        lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
        if lo.shape != (self.n,) or hi.shape != (self.n,):
            raise ShapeError(f"{self.source}: limits must have shape ({self.n},), got "
                             f"{lo.shape}, {hi.shape}")
        dense = np.linspace(0.0, self.duration, 8 * self.times.shape[0] + 1)
        for times, values, where in ((self.times, self.positions, "sample"),
                                     (dense, self._pos(dense), "spline between samples")):
            bad = (values < lo - _TIME_TOL) | (values > hi + _TIME_TOL)
            if bad.any():
                j, l = (int(i) for i in np.argwhere(bad)[0])
                row = ""
                if where == "sample":
                    row = f" (row {self._lines[j]})" if self._lines else f" (sample {j})"
                raise ConfigError(
                    f"{self.source}: joint {self.joint_names[l]!r} position {values[j, l]:.6g} "
                    f"at t = {times[j]:.6g} s{row} ({where}) is outside its limits "
                    f"[{lo[l]:.6g}, {hi[l]:.6g}]")

    def __call__(self, t: float) -> RefValue:
        """(q_d, q̇_d, q̈_d) at time t ∈ [0, duration]."""
        self._check_time(t)
        return self._pos(t), self._vel(t), self._acc(t)

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised evaluation at ``times`` (N,): three arrays (N, n)."""
        times = np.asarray(times, dtype=float)
        if times.size:
            self._check_time(float(times.max()))
            self._check_time(float(times.min()))
        return self._pos(times), self._vel(times), self._acc(times)

    def _check_time(self, t: float) -> None:
        if not (-_TIME_TOL <= t <= self.duration * (1 + _TIME_TOL) + _TIME_TOL):
            raise ConfigError(f"{self.source}: the trajectory covers t ∈ [0, {self.duration:g}] "
                              f"s; asked for t = {t:g} s")

    def to_dict(self) -> dict[str, Any]:
        """JSON description: kind ``"tabulated"``, the samples, the order and the source."""
        return {
            "kind": "tabulated",
            "source": self.source,
            "order": self.order,
            "joint_names": list(self.joint_names),
            "times": self.times.tolist(),
            "positions": self.positions.tolist(),
            "velocities": None if self.velocities is None else self.velocities.tolist(),
            "accelerations": None if self.accelerations is None else self.accelerations.tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TabulatedReference:
        """Rebuild from :meth:`to_dict`."""
        return cls(data["times"], data["positions"], data.get("velocities"),
                   data.get("accelerations"), order=data.get("order", 5),
                   source=data.get("source", "<array>"), joint_names=data.get("joint_names"))


def read_trajectory_csv(path: str | Path, n: int | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """(t, q, q̇ or None, q̈ or None) from a CSV file with a header row (module docstring).

    Args:
        path: the file.
        n: number of joints; None: the columns are t and positions only.

    Raises:
        ConfigError: unreadable file, wrong column count, a cell that is not a finite number
            (naming row and column).
    """
    return _read_csv(path, n)[:4]


def _read_csv(path: str | Path, n: int | None) -> tuple[Any, ...]:
    """:func:`read_trajectory_csv` plus the file line number of every sample."""
    path = Path(path)
    try:
        with open(path, newline="") as fh:
            rows = [(i + 1, row) for i, row in enumerate(csv.reader(fh)) if any(c.strip()
                                                                             for c in row)]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ConfigError(f"cannot read trajectory file {path}: {exc}") from exc
    if len(rows) < 2:
        raise ConfigError(f"{path}: needs a header row and at least one sample row")
    (_, header), body = rows[0], rows[1:]
    header = [h.strip() for h in header]
    width = len(header)
    blocks = _blocks(width, n, path)
    data = np.empty((len(body), width))
    for j, (line, row) in enumerate(body):
        if len(row) != width:
            raise ConfigError(f"{path}: row {line} has {len(row)} columns; the header has "
                              f"{width} ({', '.join(header)})")
        for c, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                value = None
            if value is None or not math.isfinite(value):
                raise ConfigError(f"{path}: row {line}, column {header[c]!r}: {cell.strip()!r} "
                                  "is not a finite number")
            data[j, c] = value
    m = (width - 1) // blocks
    parts = [data[:, 1 + b * m: 1 + (b + 1) * m] for b in range(blocks)]
    parts += [None] * (3 - blocks)
    lines = [line for line, _ in body]
    _check_times(data[:, 0], str(path), lines=lines)
    return data[:, 0], parts[0], parts[1], parts[2], lines


def write_trajectory_csv(path: str | Path, reference: Reference, times: Any,
                         *, derivatives: int = 2) -> Path:
    """Sample ``reference`` at ``times`` into a CSV of the layout above.

    Args:
        path: file to write.
        reference: any :class:`Reference`.
        times: sample times (N,), starting at 0.
        derivatives: 0 (t, q), 1 (+ q̇) or 2 (+ q̈) columns.

    Returns:
        The path written.
    """
    if derivatives not in (0, 1, 2):
        raise ConfigError(f"derivatives must be 0, 1 or 2, got {derivatives!r}")
    times = np.asarray(times, dtype=float)
    q, qd, qdd = reference.sample(times)
    if derivatives == 2 and qdd is None:
        raise ConfigError("the reference does not know q̈_d; write derivatives=1")
    n = q.shape[1]
    names = ["t"] + [f"q{i + 1}" for i in range(n)]
    cols = [times[:, None], q]
    if derivatives >= 1:
        names += [f"qd{i + 1}" for i in range(n)]
        cols.append(qd)
    if derivatives == 2:
        names += [f"qdd{i + 1}" for i in range(n)]
        cols.append(qdd)
    path = Path(path)
    np.savetxt(path, np.hstack(cols), delimiter=",", header=",".join(names), comments="",
               fmt="%.17g")
    return path


def _blocks(width: int, n: int | None, path: Path) -> int:
    """How many (n-column) blocks follow the time column: 1 (q), 2 (q, q̇) or 3 (q, q̇, q̈)."""
    if n is None:
        if width < 2:
            raise ConfigError(f"{path}: {width} column(s); expected t and at least one q")
        return 1
    for blocks in (1, 2, 3):
        if width == 1 + blocks * n:
            return blocks
    raise ConfigError(
        f"{path}: {width} columns; for n = {n} joints expected {1 + n} (t, q1..q{n}), "
        f"{1 + 2 * n} (+ qd1..qd{n}) or {1 + 3 * n} (+ qdd1..qdd{n})")


def _check_times(t: np.ndarray, source: str, lines: list[int] | None = None) -> None:
    """t finite, starting at 0, strictly increasing (naming the first offending row)."""
    def row(j: int) -> str:
        return f"row {lines[j]}" if lines is not None else f"sample {j}"

    if not np.all(np.isfinite(t)):
        bad = int(np.argmin(np.isfinite(t)))
        raise ConfigError(f"{source}: time has a non-finite value at {row(bad)}")
    if t.shape[0] < 1:
        raise ConfigError(f"{source}: no samples")
    if abs(t[0]) > _TIME_TOL:
        raise ConfigError(f"{source}: time must start at 0 s, {row(0)} has t = {t[0]:g}")
    steps = np.diff(t)
    if np.any(steps <= 0):
        j = int(np.argmax(steps <= 0)) + 1
        raise ConfigError(f"{source}: time is not strictly increasing at {row(j)} "
                          f"(t = {t[j]:g} s after {t[j - 1]:g} s)")


def _as_table(values: Any, name: str, rows: int, n: int | None, source: str) -> np.ndarray:
    arr = np.array(values, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] != rows or (n is not None and arr.shape[1] != n):
        expected = f"({rows}, {'n' if n is None else n})"
        raise ShapeError(f"{source}: {name} has shape {arr.shape}; expected {expected}")
    if not np.all(np.isfinite(arr)):
        j, l = (int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ConfigError(f"{source}: {name}[{j}, {l}] is not finite ({arr[j, l]})")
    return arr


READERS["tabulated"] = TabulatedReference.from_dict
