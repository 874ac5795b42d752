"""nfdi's own plant: classical RK4 over Pinocchio's articulated-body algorithm.

Between two controller instants the arm follows D(q) q̈ + C(q, q̇) q̇ + g(q) = τ with τ held,
integrated by RK4 at the plant step h through ``robot.aba``. Joint friction
(``Scenario.joint_friction``) is a torque held over each RK4 step, from the implicit friction
step of :mod:`nfdi.sim.friction` at the step's start (:func:`friction_torque`); without it,
the run is pure RK4.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.sim.friction import friction_step, resolve_friction
from nfdi.sim.plant_spec import PlantSpec

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot
    from nfdi.sim.scenario import Scenario

__all__ = ["PinocchioPlant", "rk4"]


class PinocchioPlant:
    """RK4 over Pinocchio's ABA (see the module docstring).

    Args:
        robot: the simulated arm (a :class:`~nfdi.Robot`, or any object with its ``aba``,
            ``inertia``, limits and names).
    """

    spec = PlantSpec("pinocchio")

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.applied_friction = np.zeros(robot.n)
        self._scratch = np.empty((2, 6, robot.n))
        self._h = 0.0
        self._friction: tuple[np.ndarray, np.ndarray] | None = None
        self._q = self._v = np.zeros(robot.n)

    def reset(self, x0: np.ndarray, scenario: Scenario) -> None:
        """State x0 = [q; q̇]; plant step and joint friction of ``scenario``."""
        n = self.robot.n
        self._q, self._v = np.array(x0[:n], dtype=float), np.array(x0[n:], dtype=float)
        self._h = scenario.plant_step
        self._friction = resolve_friction(scenario.joint_friction, self.robot)
        self.applied_friction = np.zeros(n)

    def advance(self, tau: np.ndarray, steps: int, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
        """``steps`` RK4 steps of ``robot``'s dynamics under τ held; returns (q, q̇)."""
        if self._friction is None:
            self._q, self._v = rk4(robot.aba, self._q, self._v, tau, self._h, steps,
                                   self._scratch)
            return self._q, self._v
        viscous, coulomb = self._friction
        h, q, v = self._h, self._q, self._v
        applied = np.zeros_like(v)
        for _ in range(steps):
            tau_f = friction_torque(robot, q, v, tau, h, viscous, coulomb)
            q, v = rk4(robot.aba, q, v, tau + tau_f, h, 1, self._scratch)
            applied += tau_f
        self.applied_friction = applied / steps
        self._q, self._v = q, v
        return q, v


def friction_torque(robot: Robot, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float,
                    viscous: np.ndarray, coulomb: np.ndarray) -> np.ndarray:
    """τ_f held over the next plant step: the implicit friction step's impulse over h.

    With v_pred = v + h q̈(q, v, τ) (no friction), v⁺ = friction_step(D(q), v_pred, …) and
    τ_f = D (v⁺ − v_pred) / h; RK4 under τ + τ_f then ends the step at v⁺ to first order, so
    the friction is as stable as the implicit step, and a joint the friction holds gets zero
    acceleration (it stays put, to round-off).
    """
    v_pred = v + h * robot.aba(q, v, tau)
    D = robot.inertia(q)
    return D @ (friction_step(D, v_pred, h, viscous, coulomb) - v_pred) / h


def rk4(aba: Any, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float, steps: int,
        scratch: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``steps`` classical RK4 steps of q̈ = aba(q, q̇, τ) with τ held; returns (q, q̇).

    ``scratch`` (2, 6, n) is working memory whose contents do not matter (allocated when
    None).

    Written in Runge–Kutta–Nyström form (identical to RK4 on [q; q̇]) as a matrix product: with
    Z = [q; q̇; a1; a2; a3; a4] (6, n), every stage argument [q_s; q̇_s] and the update are one
    constant matrix times the rows of Z written so far (:func:`_rk4_matrices`), so a step costs
    4 ``aba`` calls and 4 small products, and no product reads a row not yet written this step
    (whatever the scratch held cannot reach the state: 0 · NaN is NaN). This loop is the
    simulator's cost. Same method as the elementwise form; the sums run in another order
    (results agree to round-off, ~1e-16 relative per step).
    """
    c2, c3, c4, c5 = _rk4_matrices(float(h))
    n = q.shape[0]
    if scratch is None:
        scratch = np.empty((2, 6, n))
    Z, Z_next = scratch[0], scratch[1]
    Z[0], Z[1] = q, v
    stage = np.empty((2, n))
    q_s, v_s = stage[0], stage[1]
    d2, d3, d4, d5 = c2.dot, c3.dot, c4.dot, c5.dot
    for _ in range(steps):
        Z[2] = aba(Z[0], Z[1], tau)
        d2(Z[:3], stage)  # q + h/2 q̇, q̇ + h/2 a1
        Z[3] = aba(q_s, v_s, tau)
        d3(Z[:4], stage)  # q + h/2 q̇ + h²/4 a1, q̇ + h/2 a2
        Z[4] = aba(q_s, v_s, tau)
        d4(Z[:5], stage)  # q + h q̇ + h²/2 a2, q̇ + h a3
        Z[5] = aba(q_s, v_s, tau)
        d5(Z, Z_next[:2])  # q + h q̇ + h²/6 (a1 + a2 + a3), q̇ + h/6 (a1 + 2 a2 + 2 a3 + a4)
        Z, Z_next = Z_next, Z
    return Z[0].copy(), Z[1].copy()


@functools.lru_cache(maxsize=16)
def _rk4_matrices(h: float) -> tuple[np.ndarray, ...]:
    """The stage matrices of :func:`rk4` for step h (rows: q_s, q̇_s; columns: the rows of Z
    they combine — 3, 4, 5 and 6 of them)."""
    h2, h6, hh2, hh4, hh6 = 0.5 * h, h / 6.0, 0.5 * h * h, 0.25 * h * h, h * h / 6.0
    mats = (
        [[1.0, h2, 0.0], [0.0, 1.0, h2]],
        [[1.0, h2, hh4, 0.0], [0.0, 1.0, 0.0, h2]],
        [[1.0, h, 0.0, hh2, 0.0], [0.0, 1.0, 0.0, 0.0, h]],
        [[1.0, h, hh6, hh6, hh6, 0.0], [0.0, 1.0, h6, 2.0 * h6, 2.0 * h6, h6]],
    )
    out = []
    for m in mats:
        a = np.array(m)
        a.setflags(write=False)
        out.append(a)
    return tuple(out)
