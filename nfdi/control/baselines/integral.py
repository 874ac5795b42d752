"""Integral action with anti-windup: PD + gravity + integral (PID+g) and computed torque + integral.

With e = q − q_d and the integral z(k) of e (docs/src/theory.md §9.12):

**PID + gravity** (:class:`PIDGravityController`, the industrial default):

    τ = ĝ(q) − K_p e − K_d ė − K_i z

**Computed torque + integral** (:class:`ComputedTorqueIntegralController`):

    τ = rnea(q, q̇, q̈_d − K_v ė − K_p e − K_i z)

The integral, :class:`ClampedIntegral`: z(k+1) = clip(z(k) + δ e(k), −z_max, z_max), frozen
on a joint the actuators clipped at the step before (conditional integration); z_max bounds
the integral term K_i z at what a proportional term of e_ref does (K_i z_max = K_p e_ref,
:data:`nfdi.study.gain_rule.E_REF`) unless given.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.baselines._params import per_joint, robot_argument

__all__ = [
    "INTEGRAL_DIAGNOSTIC_KEYS",
    "LAW_VERSION",
    "ClampedIntegral",
    "ComputedTorqueIntegralController",
    "PIDGravityController",
]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 1

INTEGRAL_DIAGNOSTIC_KEYS = ("integral", "error")
#: e_ref (rad) of the default clamp K_i z_max = K_p e_ref (the gain rule's E_REF).
_E_REF = 0.1


class ClampedIntegral:
    """z(k+1) = clip(z(k) + δ e(k), −z_max, z_max), held on joints clipped at the last step.

    Args:
        n: joints.
        delta: δ (s).
        z_max: the clamp (rad·s), (n,).
    """

    def __init__(self, n: int, delta: float, z_max: np.ndarray) -> None:
        self.delta = float(delta)
        self.z_max = np.asarray(z_max, dtype=float)
        self.z = np.zeros(n)
        self.frozen = np.zeros(n, dtype=bool)

    def reset(self) -> None:
        """z = 0, nothing frozen."""
        self.z = np.zeros_like(self.z)
        self.frozen = np.zeros_like(self.frozen)

    def value_and_advance(self, e: np.ndarray) -> np.ndarray:
        """z(k) for this step's law, then z(k+1) from e(k) (the frozen joints keep z(k))."""
        z = self.z.copy()
        step = np.where(self.frozen, 0.0, self.delta * e)
        self.z = np.clip(z + step, -self.z_max, self.z_max)
        return z

    def notify_applied(self, u_asked: np.ndarray, u: np.ndarray) -> None:
        """Freeze the joints whose torque the actuators clipped (u ≠ u_asked)."""
        self.frozen = np.abs(np.asarray(u) - u_asked) > 1e-12 * (1.0 + np.abs(u_asked))


class _Integrating(Controller):
    """Shared state of the integral laws: the gains, the integral and the last torque asked."""

    def __init__(self, robot: Any, delta: float | None, kp: Any, kd: Any, ki: Any,
                 z_max: Any, name: str, model_label: str) -> None:
        self.robot = robot
        self.n = int(robot.n)
        self.delta = positive_period(delta, "delta (δ)")
        self.kp = per_joint("kp (K_p)", kp, self.n)
        self.kd = per_joint("kd (K_d)", kd, self.n)
        self.ki = per_joint("ki (K_i)", ki, self.n)
        z_max = _E_REF * self.kp / self.ki if z_max is None else z_max
        self.z_max = per_joint("z_max", z_max, self.n)
        self.name = name
        self.model_label = model_label
        self.integral = ClampedIntegral(self.n, self.delta, self.z_max)
        self._u = np.zeros(self.n)
        self._diag = {"integral": np.zeros(self.n), "error": np.zeros(self.n)}

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """z = 0."""
        self.integral.reset()
        self._u = np.zeros(self.n)

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """Conditional integration: freeze the clipped joints' integral for the next step."""
        self.integral.notify_applied(self._u, u)

    def diagnostics(self) -> dict[str, Any]:
        """z(k) and e = q − q_d."""
        return dict(self._diag)

    def _errors(self, x: np.ndarray, xd_k: np.ndarray) -> tuple[np.ndarray, ...]:
        n = self.n
        e, ed = x[:n] - xd_k[:n], x[n:] - xd_k[n:]
        z = self.integral.value_and_advance(e)
        self._diag = {"integral": z, "error": e}
        return e, ed, z

    def _config(self, kind: str, kd_name: str) -> dict[str, Any]:
        return {"name": self.name, "kind": kind, "delta": self.delta,
                "model": self.model_label, "model_source": self.robot.source,
                "kp": self.kp.tolist(), kd_name: self.kd.tolist(), "ki": self.ki.tolist(),
                "z_max": self.z_max.tolist()}


class PIDGravityController(_Integrating):
    """τ = ĝ(q) − K_p e − K_d ė − K_i z, ĝ of the known robot, z the clamped integral of e.

    Args:
        robot: the Robot whose gravity ĝ(q) is compensated (perturbed, nominal or exact).
        delta: control period δ (s).
        kp: K_p (N·m/rad), scalar or (n,).
        kd: K_d (N·m·s/rad), scalar or (n,).
        ki: K_i (N·m/(rad·s)), scalar or (n,).
        z_max: the integral's clamp (rad·s); None: e_ref K_p / K_i (e_ref = 0.1 rad).
        name: label.
        model_label: which robot ĝ is of.
    """

    def __init__(self, robot: Any = None, delta: float | None = None, *, kp: Any = 100.0,
                 kd: Any = 20.0, ki: Any = 30.0, z_max: Any = None, name: str = "pid-g",
                 model_label: str = "", model: Any = None) -> None:
        super().__init__(robot_argument("PIDGravityController", robot, model), delta, kp, kd,
                         ki, z_max, name, model_label)

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = ĝ(q) − K_p e − K_d ė − K_i z(k)."""
        e, ed, z = self._errors(x, xd_k)
        self._u = self.robot.gravity(x[:self.n]) - self.kp * e - self.kd * ed - self.ki * z
        return self._u.copy()

    def config(self) -> dict[str, Any]:
        """Gains and model."""
        return self._config("pid_gravity", "kd")


class ComputedTorqueIntegralController(_Integrating):
    """τ = rnea(q, q̇, q̈_d − K_v ė − K_p e − K_i z) on the known robot, z the clamped ∫e.

    With the exact model the error obeys d³z + K_v z̈ + K_p ż + K_i z = 0: with K_p = ω²,
    K_v = 2ω, K_i = κ ω³ it is stable for κ < 2 (Routh).

    Args:
        robot: the Robot whose rnea computes τ.
        delta: control period δ (s).
        kp: K_p (s⁻²), scalar or (n,).
        kv: K_v (s⁻¹), scalar or (n,).
        ki: K_i (s⁻³), scalar or (n,).
        z_max: the integral's clamp (rad·s); None: e_ref K_p / K_i (e_ref = 0.1 rad).
        name: label.
        model_label: what the model is.
    """

    def __init__(self, robot: Any = None, delta: float | None = None, *, kp: Any = 100.0,
                 kv: Any = 20.0, ki: Any = 300.0, z_max: Any = None, name: str = "ct-i",
                 model_label: str = "", model: Any = None) -> None:
        super().__init__(robot_argument("ComputedTorqueIntegralController", robot, model),
                         delta, kp, kv, ki, z_max, name, model_label)

    @property
    def kv(self) -> np.ndarray:
        """K_v (s⁻¹)."""
        return self.kd

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = rnea(q, q̇, q̈_d − K_v ė − K_p e − K_i z(k))."""
        e, ed, z = self._errors(x, xd_k)
        a = (self.reference_acceleration(xd_k, xd_k1, qdd_k) - self.kd * ed - self.kp * e
             - self.ki * z)
        self._u = self.robot.inverse_dynamics(x[:self.n], x[self.n:], a)
        return self._u.copy()

    def config(self) -> dict[str, Any]:
        """Gains and model."""
        return self._config("computed_torque_integral", "kv")
