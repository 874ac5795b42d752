"""A plant with flexible joints: a motor inertia and a damped spring between every motor and
its link.

docs/src/theory.md §9.11. Each joint l has a motor of inertia B_l (kg·m², reflected through
the gear) joined to its link by a torsional spring of stiffness K_l (N·m/rad) with a damper
c_l (N·m·s/rad) in parallel (the structural damping of the gear), the reduced model of an
elastic (e.g. harmonic-drive) joint:

    D(q) q̈ + C(q, q̇) q̇ + g(q) = σ                 (link side, Pinocchio's ABA)
    B θ̈ + σ = τ                                   (motor side)
    σ = K (θ − q) + c (θ̇ − q̇)                      (the spring's torque)

with θ the motor positions (link units). The command τ is the **motor** torque. The record
and the score are the **link** side (q, q̇); the sensors read the motor side (θ, θ̇: an
encoder before the gear, collocated with τ) or, with ``measured_side="link"``, the link side
(:meth:`FlexibleJointPlant.sensed`). One joint alone with D_ll frozen at q_c resonates at

    f_l = √(K_l / B_l + K_l / D_ll(q_c)) / 2π = √(K_l / μ_l) / 2π,   μ_l = B_l D_ll / (B_l + D_ll),

and c_l = 2 ζ_l √(K_l μ_l) gives that mode the damping ratio ζ_l (``spring_damping``), μ_l
taken at the run's q(0). A rigid arm is the limit K → ∞ with B → 0. No controller knows B, K
or c. The state [q; q̇; θ; θ̇] is integrated with classical RK4 at the plant step h, τ held; a
run starts with the springs holding gravity, θ(0) = q(0) + K⁻¹ g(q(0)), θ̇(0) = q̇(0). Joint
friction and batched runs (``simulate_many``) are refused by name.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nfdi.errors import ConfigError, ShapeError
from nfdi.sim.plant_spec import PlantSpec

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot
    from nfdi.sim.scenario import Scenario

__all__ = ["FlexibleJointPlant", "resonance_hz", "stiffness_for"]


class FlexibleJointPlant:
    """RK4 over the flexible-joint model of the module docstring.

    Args:
        robot: the arm's link side (a :class:`~nfdi.Robot`).
        motor_inertia: B_l in kg·m² (> 0), one value or one per joint.
        joint_stiffness: K_l in N·m/rad (> 0), one value or one per joint.
        spring_damping: ζ_l ≥ 0 of every spring's two-mass mode (default 0.05).
        measured_side: ``"motor"`` (θ, θ̇; the default) or ``"link"`` (q, q̇): what
            :meth:`sensed` gives the controller.
    """

    def __init__(self, robot: Robot, motor_inertia: tuple[float, ...],
                 joint_stiffness: tuple[float, ...], spring_damping: float = 0.05,
                 measured_side: str = "motor") -> None:
        n = robot.n
        self.robot = robot
        self.B = _per_joint("motor_inertia (B)", motor_inertia, n)  # B
        self.K = _per_joint("joint_stiffness (K)", joint_stiffness, n)  # K
        self.spec = PlantSpec("pinocchio", motor_inertia=tuple(self.B),
                              joint_stiffness=tuple(self.K), spring_damping=spring_damping,
                              measured_side=measured_side)
        self.zeta = self.spec.spring_damping  # ζ
        self.c = np.zeros(n)  # c, set at reset from D(q(0))
        self.applied_friction = np.zeros(n)
        self._h = 0.0
        self._x = np.zeros(4 * n)

    @property
    def motor_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(θ, θ̇), the motors' positions and velocities (link units)."""
        n = self.robot.n
        return self._x[2 * n:3 * n].copy(), self._x[3 * n:].copy()

    def reset(self, x0: np.ndarray, scenario: Scenario) -> None:
        """Link state x0 = [q; q̇]; the springs hold gravity: θ = q + K⁻¹ g(q), θ̇ = q̇."""
        if scenario.joint_friction is not None:
            raise ConfigError("the flexible-joint plant (PlantSpec motor_inertia, "
                              "joint_stiffness) has no joint friction; got "
                              f"Scenario.joint_friction = {scenario.joint_friction!r}")
        n = self.robot.n
        q, v = np.array(x0[:n], dtype=float), np.array(x0[n:], dtype=float)
        self._x = np.concatenate([q, v, q + self.robot.gravity(q) / self.K, v])
        self._h = scenario.plant_step
        D = np.diag(self.robot.inertia(q))
        self.c = 2.0 * self.zeta * np.sqrt(self.K * self.B * D / (self.B + D))  # c = 2ζ√(Kμ)

    def sensed(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """What the joint sensors read now: the motor's (θ, θ̇) (``measured_side="motor"``)
        or the link's (q, q̇) given (``"link"``)."""
        if self.spec.measured_side == "link":
            return q, v
        return self.motor_state

    def advance(self, tau: np.ndarray, steps: int, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
        """``steps`` RK4 steps under the motor torque τ held; returns the link's (q, q̇)."""
        x, h = self._x, self._h
        for _ in range(steps):
            k1 = self._rate(robot, x, tau)
            k2 = self._rate(robot, x + 0.5 * h * k1, tau)
            k3 = self._rate(robot, x + 0.5 * h * k2, tau)
            k4 = self._rate(robot, x + h * k3, tau)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        self._x = x
        n = robot.n
        return x[:n].copy(), x[n:2 * n].copy()

    def _rate(self, robot: Robot, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """ẋ = [q̇; q̈; θ̇; θ̈] with q̈ = ABA(q, q̇, σ), θ̈ = B⁻¹(τ − σ),
        σ = K(θ − q) + c(θ̇ − q̇)."""
        n = robot.n
        q, v, theta, omega = x[:n], x[n:2 * n], x[2 * n:3 * n], x[3 * n:]
        spring = self.K * (theta - q) + self.c * (omega - v)  # σ
        return np.concatenate([v, robot.aba(q, v, spring), omega, (tau - spring) / self.B])


def _per_joint(name: str, values: tuple[float, ...], n: int) -> np.ndarray:
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.size != n:
        raise ShapeError(f"plant option {name} has {arr.size} entries; expected 1 or n = {n}")
    if not np.all(np.isfinite(arr) & (arr > 0)):
        raise ConfigError(f"plant option {name} must be finite and > 0 on every joint of a "
                          f"flexible-joint plant, got {values!r}")
    return arr


def resonance_hz(motor_inertia: np.ndarray, joint_stiffness: np.ndarray,
                 link_inertia: np.ndarray) -> np.ndarray:
    """f_l = √(K_l / B_l + K_l / D_ll) / 2π (Hz), one joint alone with D_ll frozen."""
    B, K, D = (np.asarray(a, dtype=float) for a in (motor_inertia, joint_stiffness,
                                                    link_inertia))
    return np.sqrt(K / B + K / D) / (2.0 * np.pi)


def stiffness_for(frequency_hz: float | np.ndarray, motor_inertia: np.ndarray,
                  link_inertia: np.ndarray) -> np.ndarray:
    """K_l that puts one joint's resonance at f_l: K = (2π f)² B D / (B + D)."""
    B, D = np.asarray(motor_inertia, dtype=float), np.asarray(link_inertia, dtype=float)
    w = 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)
    return w * w * B * D / (B + D)
