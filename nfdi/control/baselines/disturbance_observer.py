"""Computed torque with a momentum disturbance observer (docs/src/theory.md §9.12).

The observer (:class:`MomentumObserver`) estimates the torque τ_dis the known model misses
in D q̈ + C q̇ + g = τ + τ_dis from the generalized momentum p = D̂(q) q̇, without an
acceleration: with u(k−1) the torque applied over the last period,

    σ(k) = σ(k−1) + δ (u(k−1) + Ĉᵀ(q, q̇) q̇ − ĝ(q) + r(k−1))     (q, q̇ at k−1)
    r(k) = K_O (D̂(q_k) q̇_k − D̂(q_0) q̇_0 − σ(k)),   r(0) = σ(0) = 0

On a constant-inertia model that matches the plant, r(k) = (1 − ω_Q δ) r(k−1) + ω_Q δ τ_dis:
a first-order filter of bandwidth ω_Q = K_O. The control (:class:`ComputedTorqueDOBController`):

    τ = rnea(q, q̇, q̈_d − K_v ė − K_p e) − r(k)

With the model's inertia D̂ ≠ D the observer's own loop is r(k+1) ≈ (I − δ K_O D̂ D⁻¹) r(k) +
…: it diverges where δ K_O D̂ D⁻¹ has an eigenvalue outside (0, 2), on light distal joints
whose coupling makes D̂ D⁻¹ large. :func:`observer_radius` is that spectral radius; the gain
rule lowers K_O until :func:`observer_admits` it along the reference.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from nfdi.control.baselines._params import per_joint
from nfdi.control.baselines.computed_torque import ComputedTorqueController

__all__ = [
    "DOB_DIAGNOSTIC_KEYS",
    "LAW_VERSION",
    "RADIUS_MAX",
    "ComputedTorqueDOBController",
    "MomentumObserver",
    "observer_admits",
    "observer_radius",
]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 1

DOB_DIAGNOSTIC_KEYS = ("a_cmd", "error", "disturbance")
#: The spectral radius of I − δ K_O D̂ D̄⁻¹ the gain rule always admits (a slower observer is
#: admitted while it keeps half its slowest designed rate, :func:`observer_admits`).
RADIUS_MAX = 0.9


class MomentumObserver:
    """r ≈ τ_dis from the momentum D̂ q̇ (module docstring), on the known ``robot``.

    Args:
        robot: the known Robot (D̂, Ĉ, ĝ).
        delta: δ (s).
        k_o: K_O = ω_Q (rad/s), (n,).
    """

    def __init__(self, robot: Any, delta: float, k_o: np.ndarray) -> None:
        self.robot = robot
        self.delta = float(delta)
        self.k_o = np.asarray(k_o, dtype=float)
        self.r = np.zeros(robot.n)

    def reset(self, q0: np.ndarray, v0: np.ndarray) -> None:
        """σ = 0, r = 0, p(0) = D̂(q_0) q̇_0."""
        n = self.robot.n
        self.p0 = self.robot.inertia(q0) @ v0
        self.sigma = np.zeros(n)
        self.r = np.zeros(n)
        self._last: tuple[np.ndarray, np.ndarray] | None = None
        self._u = np.zeros(n)

    def update(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """r(k) from the state at k (the state and torque of k−1 were recorded)."""
        if self._last is not None:
            q1, v1 = self._last
            beta = self.robot.coriolis(q1, v1).T @ v1 - self.robot.gravity(q1)
            self.sigma = self.sigma + self.delta * (self._u + beta + self.r)
            self.r = self.k_o * (self.robot.inertia(q) @ v - self.p0 - self.sigma)
        self._last = (q.copy(), v.copy())
        return self.r

    def record(self, u: np.ndarray) -> None:
        """The torque applied over the period that starts now."""
        self._u = np.array(u, dtype=float)


def observer_radius(known: Any, nominal: Any, delta: float, k_o: np.ndarray,
                    positions: Iterable[np.ndarray]) -> float:
    """max over ``positions`` of the spectral radius of I − δ K_O D̂(q) D̄(q)⁻¹ (D̂ of the
    ``known`` robot, D̄ of the ``nominal`` one): < 1 is the observer loop's stability."""
    k_o = np.asarray(k_o, dtype=float)
    worst = 0.0
    for q in positions:
        loop = np.eye(known.n) - delta * k_o[:, None] * np.linalg.solve(
            nominal.inertia(q).T, known.inertia(q).T).T
        worst = max(worst, float(np.max(np.abs(np.linalg.eigvals(loop)))))
    return worst


def observer_admits(radius: float, delta: float, k_o: np.ndarray) -> bool:
    """Whether an observer loop of spectral ``radius`` contracts enough: radius ≤
    max(RADIUS_MAX, 1 − ½ δ min K_O) (on the exact model the radius is 1 − δ min K_O)."""
    return radius <= max(RADIUS_MAX, 1.0 - 0.5 * delta * float(np.min(k_o)))


class ComputedTorqueDOBController(ComputedTorqueController):
    """τ = rnea(q, q̇, q̈_d − K_v ė − K_p e) − r, r the momentum observer's τ_dis estimate.

    Args:
        robot: the known Robot (rnea and the observer's D̂, Ĉ, ĝ).
        delta: control period δ (s).
        kp: K_p (s⁻²); kv: K_v (s⁻¹), scalars or (n,).
        omega_q: ω_Q = K_O (rad/s), the observer's bandwidth, scalar or (n,), with
            ω_Q δ < 2.
        name, model_label: as :class:`ComputedTorqueController`.
    """

    def __init__(self, robot: Any = None, delta: float | None = None, *, kp: Any = 100.0,
                 kv: Any = 20.0, omega_q: Any = 20.0, name: str = "ct-dob",
                 model_label: str = "", model: Any = None) -> None:
        super().__init__(robot, delta, kp=kp, kv=kv, name=name, model_label=model_label,
                         model=model)
        self.omega_q = per_joint("omega_q (ω_Q)", omega_q, self.n, 0.0, 2.0 / self.delta)
        self.observer = MomentumObserver(self.robot, self.delta, self.omega_q)
        self._diag = {**self._diag, "disturbance": np.zeros(self.n)}

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """The observer starts at r = 0 from the measured x(0)."""
        super().reset(x0, xd0)
        self.observer.reset(np.asarray(x0[:self.n], float), np.asarray(x0[self.n:], float))

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = rnea(q, q̇, q̈_d − K_v ė − K_p e) − r(k)."""
        r = self.observer.update(x[:self.n], x[self.n:])
        tau = super().law(k, x, xd_k, xd_k1, qdd_k) - r
        self._diag = {**self._diag, "disturbance": r.copy()}
        self.observer.record(tau)
        return tau

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """The observer integrates the torque applied (after the actuators' clip)."""
        self.observer.record(u)

    def config(self) -> dict[str, Any]:
        """Gains, observer bandwidth and model."""
        return {**super().config(), "kind": "computed_torque_dob",
                "omega_q": self.omega_q.tolist()}
