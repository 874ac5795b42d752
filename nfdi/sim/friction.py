"""Joint friction of the plant: viscous damping and Coulomb friction per joint.

The friction torque τ_f = −B q̇ − F_c ∂|q̇| (B = diag(viscous), F_c = diag(coulomb), the
Coulomb term set-valued at q̇ = 0: anything in [−F_c, F_c], so a joint can stick) comes from
an implicit velocity step over each plant step h: with D = D(q), v* the velocity the
rigid-body dynamics alone would reach after h,

    D (v⁺ − v*) = −h B v⁺ − h f,    f_l ∈ F_c,l ∂|v⁺_l|,

i.e. v⁺ = argmin_v ½ (v − v*)ᵀ D (v − v*) + ½ h vᵀ B v + h Σ_l F_c,l |v_l|, a strictly convex
problem solved exactly (:func:`friction_step`). Backward Euler in the friction: stable at any
h however large B is (a stiff damper only slows the joint), a stuck joint stays at
q̇ = 0 while the torque it needs is within ±F_c, and the energy never grows. The plant turns
v⁺ into the friction torque D (v⁺ − v*) / h held over the step
(:func:`nfdi.sim.pinocchio_plant.friction_torque`). The method is first order in h for the
friction (the rigid-body part keeps RK4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._checks import nonnegative_values
from nfdi.errors import ConfigError, ShapeError

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot

__all__ = ["JointFriction", "friction_from_dict", "friction_step", "resolve_friction",
           "unapplied_friction_notice"]


def _nonnegative(name: str, value: Any) -> tuple[float, ...]:
    return nonnegative_values(value, f"joint friction {name}")


@dataclass(frozen=True)
class JointFriction:
    """Joint friction given explicitly (not read from the URDF).

    Attributes:
        viscous: viscous damping B in N·m·s/rad (N·s/m), one value or one per joint.
        coulomb: Coulomb friction F_c in N·m (N), one value or one per joint.
    """

    viscous: tuple[float, ...] = (0.0,)
    coulomb: tuple[float, ...] = (0.0,)

    def __post_init__(self) -> None:
        object.__setattr__(self, "viscous", _nonnegative("viscous", self.viscous))
        object.__setattr__(self, "coulomb", _nonnegative("coulomb", self.coulomb))

    def arrays(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(B, F_c) as (n,) arrays (a single value applies to every joint)."""
        out = []
        for name, values in (("viscous", self.viscous), ("coulomb", self.coulomb)):
            if len(values) not in (1, n):
                raise ShapeError(f"joint friction {name} has {len(values)} entries; expected 1 "
                                 f"or n = {n}")
            out.append(np.broadcast_to(np.array(values), (n,)).copy())
        return out[0], out[1]

    def to_dict(self) -> dict[str, Any]:
        """JSON description."""
        return {"viscous": list(self.viscous), "coulomb": list(self.coulomb)}


def friction_from_dict(value: Any) -> str | JointFriction | None:
    """A ``Scenario.joint_friction`` value from its JSON form.

    Results saved before the field took friction models held a bool: ``True`` meant the
    URDF's values (``"urdf"``), ``False`` none.
    """
    if value is None or value is False:
        return None
    if value is True or value == "urdf":
        return "urdf"
    if isinstance(value, dict):
        return JointFriction(**value)
    if isinstance(value, JointFriction):
        return value
    raise ConfigError(f"joint_friction must be None, 'urdf' or a JointFriction, got {value!r}")


def resolve_friction(setting: str | JointFriction | None,
                     robot: Robot) -> tuple[np.ndarray, np.ndarray] | None:
    """(B, F_c) (n,) for a plant, or None when no friction applies.

    ``"urdf"`` takes the plant's ``damping`` and ``friction`` (URDF ``<dynamics>``).
    """
    if setting is None:
        return None
    if setting == "urdf":
        viscous = np.asarray(robot.damping, dtype=float).copy()
        coulomb = np.asarray(robot.friction, dtype=float).copy()
    else:
        viscous, coulomb = setting.arrays(robot.n)
    if not (viscous.any() or coulomb.any()):
        return None
    return viscous, coulomb


def unapplied_friction_notice(setting: str | JointFriction | None, robot: Robot) -> str | None:
    """One line saying that the URDF declares joint damping/friction the run does not apply
    (``setting`` is not ``"urdf"``), or None."""
    if setting == "urdf":
        return None
    damping = np.asarray(robot.damping, dtype=float)
    coulomb = np.asarray(robot.friction, dtype=float)
    if not (damping.any() or coulomb.any()):
        return None
    return (f"note: the URDF of '{robot.name}' declares joint damping up to {damping.max():g} "
            f"N·m·s/rad and friction up to {coulomb.max():g} N·m, which this run does not "
            "apply (--joint-friction urdf applies them)")


def friction_step(D: np.ndarray, v_star: np.ndarray, h: float, viscous: np.ndarray,
                  coulomb: np.ndarray) -> np.ndarray:
    """v⁺ of the implicit friction step (module docstring): exact, by active sets.

    Args:
        D: joint-space inertia D(q) (n, n), symmetric positive definite.
        v_star: the velocity before friction (n,).
        h: the plant step in s.
        viscous: B (n,) ≥ 0.
        coulomb: F_c (n,) ≥ 0.

    Returns:
        v⁺ (n,): exactly 0 at the joints the friction holds.
    """
    A = D + np.diag(h * viscous)  # D + h B
    b = D @ v_star
    v = np.linalg.solve(A, b)
    if not coulomb.any():
        return v
    hc = h * coulomb
    n = v.shape[0]
    stuck = (coulomb > 0) & (np.abs(np.diag(A) * v) <= hc)  # first guess: friction holds them
    sign = np.where(stuck, 0.0, np.sign(v))
    for _ in range(4 * n + 4):
        v, f = _solve_active(A, b, hc, stuck, sign)
        slip_reversed = ~stuck & (coulomb > 0) & (v * sign < 0)
        stick_broken = stuck & (np.abs(f) > hc * (1 + 1e-12))
        if not (slip_reversed.any() or stick_broken.any()):
            return v
        # fix the worst violation only (one change per pass cannot cycle in practice)
        score = np.where(slip_reversed, np.abs(v) * np.diag(A), 0.0)
        score = np.maximum(score, np.where(stick_broken, np.abs(f) - hc, 0.0))
        i = int(np.argmax(score))
        if stuck[i]:
            stuck[i], sign[i] = False, np.sign(f[i])
        else:
            stuck[i], sign[i] = True, 0.0
    return _coordinate_descent(A, b, hc, v)


def _solve_active(A: np.ndarray, b: np.ndarray, hc: np.ndarray, stuck: np.ndarray,
                  sign: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """v with v_S = 0 and f_F = F_c σ on the sliding joints F; h f_S needed to hold S."""
    free = ~stuck
    v = np.zeros_like(b)
    rhs = b - hc * sign
    if free.any():
        v[free] = np.linalg.solve(A[np.ix_(free, free)], rhs[free])
    hf = np.where(stuck, b - A @ v, hc * sign)
    return v, hf


def _coordinate_descent(A: np.ndarray, b: np.ndarray, hc: np.ndarray,
                        v: np.ndarray) -> np.ndarray:
    """The same problem by exact coordinate minimisation (a fallback; converges for A ≻ 0)."""
    v = v.copy()
    diag = np.diag(A)
    for _ in range(1000):
        change = 0.0
        for i in range(v.shape[0]):
            r = b[i] - A[i] @ v + diag[i] * v[i]
            new = math.copysign(max(abs(r) - hc[i], 0.0), r) / diag[i]
            change = max(change, abs(new - v[i]))
            v[i] = new
        if change <= 1e-15 * (1.0 + float(np.max(np.abs(v)))):
            break
    return v
