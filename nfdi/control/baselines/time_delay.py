"""Time-delay control: the classical discrete one-step inverse with the last acceleration.

The torque the plant needed at the last period, read off its response, stands in for the
model (docs/src/theory.md §9.12): with M̄ a constant diagonal inertia gain, e = q − q_d,
a_cmd = q̈_d − K_v ė − K_p e and the last acceleration q̈(k−1) ≈ (q̇(k) − q̇(k−1)) / δ,

    τ(k) = u(k−1) + M̄ (a_cmd(k) − (q̇(k) − q̇(k−1)) / δ)

u(k−1) the torque applied over the last period; τ(0) = M̄ a_cmd(0) from rest. On a plant
D q̈ + h = τ the time-delay estimate ĥ = u(k−1) − M̄ q̈(k−1) is exact when D = M̄ and h does
not change over a period; the estimate's error obeys e_h(k) ≈ (I − D⁻¹ M̄) e_h(k−1) + …,
stable while M̄ stays below 2 D (the gain rule: M̄ = μ m_l, μ < 1, with the apparent inertia
m_l of the nominal arm). M̄ is a gain, not a model: no robot is needed.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.baselines._params import per_joint

__all__ = ["LAW_VERSION", "TDC_DIAGNOSTIC_KEYS", "TimeDelayController"]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 1

TDC_DIAGNOSTIC_KEYS = ("a_cmd", "error", "estimate")


class TimeDelayController(Controller):
    """τ(k) = u(k−1) + M̄ (q̈_d − K_v ė − K_p e − (q̇(k) − q̇(k−1))/δ).

    Args:
        n: number of joints.
        delta: control period δ (s).
        mbar: M̄ (kg·m²), the constant inertia gain, scalar or (n,).
        kp: K_p (s⁻²); kv: K_v (s⁻¹), scalars or (n,).
        name: label.
    """

    def __init__(self, n: int, delta: float | None = None, *, mbar: Any = 1.0,
                 kp: Any = 100.0, kv: Any = 20.0, name: str = "tdc") -> None:
        self.n = int(n)
        self.delta = positive_period(delta, "delta (δ)")
        self.mbar = per_joint("mbar (M̄)", mbar, self.n)
        self.kp = per_joint("kp (K_p)", kp, self.n)
        self.kv = per_joint("kv (K_v)", kv, self.n)
        self.name = name
        z = np.zeros(self.n)
        self._diag = {"a_cmd": z, "error": z, "estimate": z}
        self._u = z
        self._v_last: np.ndarray | None = None

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """From rest: no last torque, no last velocity."""
        self._u = np.zeros(self.n)
        self._v_last = None

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = u(k−1) + M̄ (a_cmd − q̈(k−1))."""
        n = self.n
        v = x[n:]
        e, ed = x[:n] - xd_k[:n], v - xd_k[n:]
        a = self.reference_acceleration(xd_k, xd_k1, qdd_k) - self.kv * ed - self.kp * e
        last = np.zeros(n) if self._v_last is None else (v - self._v_last) / self.delta
        estimate = self._u - self.mbar * last  # ĥ = u(k−1) − M̄ q̈(k−1)
        tau = estimate + self.mbar * a
        self._diag = {"a_cmd": a, "error": e, "estimate": estimate}
        self._v_last = v.copy()
        self._u = tau.copy()
        return tau

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """u(k−1) is the torque applied (after the actuators' clip)."""
        self._u = np.array(u, dtype=float)

    def diagnostics(self) -> dict[str, Any]:
        """a_cmd, e = q − q_d and the time-delay estimate ĥ."""
        return dict(self._diag)

    def config(self) -> dict[str, Any]:
        """Gains."""
        return {"name": self.name, "kind": "time_delay", "delta": self.delta,
                "model": "none (M̄ a gain)", "mbar": self.mbar.tolist(),
                "kp": self.kp.tolist(), "kv": self.kv.tolist()}
