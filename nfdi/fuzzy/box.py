"""The state box: the region of x = [q; q̇] over which a sector model holds (docs/src/theory.md §2).

A T-S model built by sector nonlinearity is exact only while every premise stays inside its
bounds, and the bounds are computed over this box. It comes from the URDF limits by default,
from user arrays, or from a reference trajectory plus a margin.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.stats import qmc

from nfdi._checks import as_vector, readonly
from nfdi._checks import seed as check_seed
from nfdi.errors import ConfigError, MissingLimitError, ShapeError

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot

__all__ = ["StateBox"]


def _pair(value: Any, n: int, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) from a tuple (lo, hi), or from a symmetric bound v̄ (scalar or (n,))."""
    if isinstance(value, tuple):
        if len(value) != 2:
            raise ConfigError(f"{name} as a tuple must be (lower, upper), got {len(value)} items")
        return as_vector(value[0], n, f"{name}[0]"), as_vector(value[1], n, f"{name}[1]")
    bound = np.abs(as_vector(value, n, name))
    return -bound, bound


@dataclass(frozen=True)
class StateBox:
    """A box q ∈ [q_lower, q_upper], q̇ ∈ [v_lower, v_upper] (docs/src/theory.md §2).

    Attributes:
        q_lower, q_upper: (n,) joint position bounds (rad or m).
        v_lower, v_upper: (n,) joint velocity bounds (rad/s or m/s); may be asymmetric.
        joint_names: names used in error messages and summaries.
    """

    q_lower: np.ndarray
    q_upper: np.ndarray
    v_lower: np.ndarray
    v_upper: np.ndarray
    joint_names: tuple[str, ...]

    def __post_init__(self) -> None:
        n = np.asarray(self.q_lower).shape[0] if np.ndim(self.q_lower) == 1 else -1
        if n <= 0:
            raise ShapeError(f"q_lower must be a non-empty 1-D array, got {self.q_lower!r}")
        names = tuple(self.joint_names) if self.joint_names else tuple(
            f"joint{i}" for i in range(n)
        )
        if len(names) != n:
            raise ShapeError(f"joint_names has {len(names)} names for {n} joints")
        arrays = {}
        for field in ("q_lower", "q_upper", "v_lower", "v_upper"):
            arrays[field] = as_vector(getattr(self, field), n, field)
        for kind, lo_name, hi_name in (("position", "q_lower", "q_upper"),
                                        ("velocity", "v_lower", "v_upper")):
            lo, hi = arrays[lo_name], arrays[hi_name]
            for i in range(n):
                if not (np.isfinite(lo[i]) and np.isfinite(hi[i])):
                    raise ConfigError(
                        f"state box: {kind} bounds of joint '{names[i]}' must be finite, got "
                        f"[{lo[i]}, {hi[i]}]; pass explicit {kind} bounds"
                    )
                if lo[i] > hi[i]:
                    raise ConfigError(
                        f"state box: {kind} bounds of joint '{names[i]}' are inverted "
                        f"({lo_name}={lo[i]} > {hi_name}={hi[i]})"
                    )
                if lo[i] == hi[i]:
                    raise ConfigError(
                        f"state box: {kind} interval of joint '{names[i]}' is empty "
                        f"([{lo[i]}, {hi[i]}]); give it a positive width"
                    )
        for field, a in arrays.items():
            object.__setattr__(self, field, readonly(a))
        object.__setattr__(self, "joint_names", names)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_arrays(
        cls,
        q_lower: Any,
        q_upper: Any,
        v_lower: Any,
        v_upper: Any,
        joint_names: Sequence[str] | None = None,
    ) -> StateBox:
        """A box from explicit bounds (each (n,) or a scalar broadcast to the others' n)."""
        n = max(np.size(q_lower), np.size(q_upper), np.size(v_lower), np.size(v_upper))
        return cls(
            as_vector(q_lower, n, "q_lower"), as_vector(q_upper, n, "q_upper"),
            as_vector(v_lower, n, "v_lower"), as_vector(v_upper, n, "v_upper"),
            tuple(joint_names) if joint_names is not None else (),
        )

    @classmethod
    def from_robot(cls, robot: Robot, *, velocity: Any = None, position: Any = None) -> StateBox:
        """The box of the robot's URDF limits.

        Args:
            robot: an ``nfdi.Robot``.
            velocity: optional velocity bounds overriding the URDF: a scalar or (n,) array v̄
                (box [−v̄, v̄]) or a pair (v_lower, v_upper).
            position: optional position bounds: a pair (q_lower, q_upper).

        Raises:
            MissingLimitError: a joint has no URDF velocity limit (or no finite position
                limit) and no bound was passed.
        """
        n = int(robot.n)
        names = tuple(robot.joint_names)
        if position is None:
            q_lo = np.asarray(robot.position_lower, dtype=float)
            q_hi = np.asarray(robot.position_upper, dtype=float)
            finite = np.isfinite(q_lo) & np.isfinite(q_hi)
            bad = [names[i] for i in range(n) if not finite[i]]
            if bad:
                raise MissingLimitError(
                    f"robot '{robot.name}': joint(s) {', '.join(bad)} have no finite position "
                    "limits in the URDF; pass position=(q_lower, q_upper) or use "
                    "StateBox.from_arrays"
                )
        else:
            if not (isinstance(position, tuple | list) and len(position) == 2):
                raise ConfigError("position must be a pair (q_lower, q_upper)")
            q_lo = as_vector(position[0], n, "position[0]")
            q_hi = as_vector(position[1], n, "position[1]")
        if velocity is None:
            v = np.asarray(robot.velocity_limit, dtype=float)
            bad = [names[i] for i in range(n) if not (np.isfinite(v[i]) and v[i] > 0)]
            if bad:
                raise MissingLimitError(
                    f"robot '{robot.name}': joint(s) {', '.join(bad)} have no velocity limit in "
                    "the URDF; pass velocity bounds, e.g. StateBox.from_robot(robot, "
                    "velocity=3.0) or velocity=(v_lower, v_upper)"
                )
            v_lo, v_hi = -v, v.copy()
        else:
            v_lo, v_hi = _pair(velocity, n, "velocity")
        return cls(q_lo, q_hi, v_lo, v_hi, names)

    @classmethod
    def from_trajectory(
        cls,
        q: Any,
        qd: Any,
        *,
        margin: float = 0.1,
        min_width: float = 0.1,
        joint_names: Sequence[str] | None = None,
    ) -> StateBox:
        """The bounding box of a reference trajectory, widened.

        Each interval [lo, hi] of the samples becomes [lo − w, hi + w] with
        w = max(margin·(hi − lo), min_width/2).

        Args:
            q: (T, n) positions of the trajectory.
            qd: (T, n) velocities of the trajectory.
            margin: fraction of each sampled range added on both sides.
            min_width: smallest width of an interval (a joint that does not move).
            joint_names: optional names.
        """
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        if q.ndim != 2 or q.shape[0] == 0 or qd.shape != q.shape:
            raise ShapeError(
                f"q and qd must be non-empty (T, n) arrays of equal shape, got {q.shape} and "
                f"{qd.shape}"
            )
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            raise ConfigError("trajectory contains non-finite values")
        if margin < 0 or min_width <= 0:
            raise ConfigError(f"margin must be ≥ 0 and min_width > 0, got {margin}, {min_width}")

        def widen(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            lo, hi = a.min(axis=0), a.max(axis=0)
            w = np.maximum(margin * (hi - lo), 0.5 * min_width)
            return lo - w, hi + w

        q_lo, q_hi = widen(q)
        v_lo, v_hi = widen(qd)
        return cls(q_lo, q_hi, v_lo, v_hi, tuple(joint_names) if joint_names else ())

    # ------------------------------------------------------------------ queries
    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.q_lower.shape[0])

    @property
    def lower(self) -> np.ndarray:
        """(2n,) lower corner of x = [q; q̇]."""
        return np.concatenate([self.q_lower, self.v_lower])

    @property
    def upper(self) -> np.ndarray:
        """(2n,) upper corner of x = [q; q̇]."""
        return np.concatenate([self.q_upper, self.v_upper])

    @property
    def velocity_bound(self) -> np.ndarray:
        """(n,) v̄ = max(|v_lower|, |v_upper|)."""
        return np.maximum(np.abs(self.v_lower), np.abs(self.v_upper))

    def contains(self, x: Any, *, tol: float = 0.0) -> np.ndarray | bool:
        """Whether x (2n,) — or each row of (N, 2n) — lies in the box (± tol)."""
        x = np.asarray(x, dtype=float)
        inside = np.all((x >= self.lower - tol) & (x <= self.upper + tol), axis=-1)
        return bool(inside) if inside.ndim == 0 else inside

    def sample(self, count: int, seed: int = 0) -> np.ndarray:
        """(count, 2n) quasi-random states (scrambled Halton, seeded) filling the box."""
        if count < 1:
            raise ConfigError(f"count must be ≥ 1, got {count}")
        unit = qmc.Halton(d=2 * self.n, scramble=True, seed=check_seed(seed)).random(count)
        return qmc.scale(unit, self.lower, self.upper)

    def velocity_corners(self, q: np.ndarray, seed: int = 0) -> np.ndarray:
        """States [q_i; v_i] with each v_i a random corner of the velocity box (seeded).

        Args:
            q: (N, n) positions.
            seed: seed of the corner choice.

        Returns:
            (N, 2n) states.
        """
        q = np.asarray(q, dtype=float)
        rng = np.random.default_rng(seed)
        pick = rng.integers(0, 2, size=q.shape).astype(bool)
        v = np.where(pick, self.v_upper, self.v_lower)
        return np.concatenate([q, v], axis=1)

    # ------------------------------------------------------------------ serialization
    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable description (exact floats via repr)."""
        return {
            "q_lower": self.q_lower.tolist(),
            "q_upper": self.q_upper.tolist(),
            "v_lower": self.v_lower.tolist(),
            "v_upper": self.v_upper.tolist(),
            "joint_names": list(self.joint_names),
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> StateBox:
        """Inverse of :meth:`to_json`."""
        try:
            return cls.from_arrays(
                data["q_lower"], data["q_upper"], data["v_lower"], data["v_upper"],
                data.get("joint_names"),
            )
        except KeyError as exc:
            raise ConfigError(f"state box description lacks key {exc}") from exc

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, StateBox):
            return NotImplemented
        return (
            self.joint_names == other.joint_names
            and all(
                np.array_equal(getattr(self, f), getattr(other, f))
                for f in ("q_lower", "q_upper", "v_lower", "v_upper")
            )
        )

    __hash__ = None  # type: ignore[assignment]

    def __str__(self) -> str:
        rows = [
            f"  {name:>16}: q ∈ [{ql:+.4g}, {qh:+.4g}]  q̇ ∈ [{vl:+.4g}, {vh:+.4g}]"
            for name, ql, qh, vl, vh in zip(
                self.joint_names, self.q_lower, self.q_upper, self.v_lower, self.v_upper,
                strict=True,
            )
        ]
        return "StateBox(\n" + "\n".join(rows) + "\n)"
