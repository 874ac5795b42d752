"""Time-delay control: the classical discrete one-step inverse with the last acceleration.

The torque the plant needed at the last period, read off its response, stands in for the
model (docs/src/theory.md §9.12): with M̄ a constant diagonal inertia gain, e = q − q_d,
a_cmd = q̈_d − K_v ė − K_p e and the last acceleration q̈(k−1) ≈ (q̇(k) − q̇(k−1)) / δ,

    ĥ(k) = u(k−1) − M̄ (q̇(k) − q̇(k−1)) / δ               (the time-delay estimate)
    ĥ_f(k) = ĥ_f(k−1) + α (ĥ(k) − ĥ_f(k−1)),  α = 1 − exp(−ω_f δ),  ĥ_f(−1) = 0
    τ(k) = ĥ_f(k) + M̄ a_cmd(k)

u(k−1) the torque applied over the last period; τ(0) = M̄ a_cmd(0) from rest. On a plant
D q̈ + h = τ the estimate ĥ is exact when D = M̄ and h does not change over a period; its
error obeys e_h(k) ≈ (I − D⁻¹ M̄) e_h(k−1) + …, stable while M̄ stays below 2 D (the gain
rule: M̄ = μ m_l, μ < 1, with the apparent inertia m_l of the nominal arm). M̄ is a gain, not
a model: no robot is needed.

**The low-pass** (ω_f, ``lowpass``; None or 0: ĥ_f = ĥ, the unfiltered law). On an encoder
the velocity is already a difference of quantized positions, and q̈(k−1) differences it
again: on a 2¹⁴-count encoder at δ = 5 ms q̈ moves in steps of 2π / (2¹⁴ δ²) ≈ 15 rad/s²,
M̄ times that in the torque. The filter acts on the estimate ĥ, not on q̈(k−1) alone (the
common choice): u(k−1) and M̄ q̈(k−1) stay one synchronous pair (filtering q̈ alone would
subtract a lagged acceleration from an unlagged torque, so the M̄-part of the torque no
longer cancels near ω_f), ĥ_f is unchanged at steady state, and the law becomes a
disturbance observer with the nominal inertia M̄ and a first-order Q filter — the structure
of ``ct-dob`` (theory.md §9.12). Its own loop tightens too: e_h(k) ≈ (I − α M̄ D⁻¹) e_h(k−1)
+ …, stable while α M̄ < 2 D. The discretisation is the exact (zero-order-hold) one of
dĥ_f/dt = ω_f (ĥ − ĥ_f) over one period with ĥ(k) held across it, used at once (no added
period of delay: ĥ(k) is already one period old): a unit step of ĥ from k = 0 gives
ĥ_f(k) = 1 − (1 − α)^(k+1) = 1 − e^(−ω_f δ (k+1)).

**The rule** (:func:`lowpass_bandwidth`, the registry's default): ω_f,l = min(N_f ω_c,l,
α_f / δ) with ω_c,l = sqrt(K_p,l) the closed-loop bandwidth of the gain rule (K_p = ω_c²),
N_f = 2 and α_f = 0.5 — the rule ``ct-dob``'s observer bandwidth ω_Q follows, since the
filtered law is that observer on M̄: disturbances are rejected twice as fast as the error
closes, and the cap keeps ω_f δ ≤ 0.5 (α ≤ 0.39) well inside the sampled band. It is not a
tuned knob: tdc's search stays 8 scales × 4 values of ζ.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.baselines._params import per_joint
from nfdi.errors import ConfigError, ShapeError

__all__ = ["DEFAULT_KP", "LAW_VERSION", "LOWPASS_ALPHA", "LOWPASS_RATIO", "TDC_DIAGNOSTIC_KEYS",
           "TimeDelayController", "lowpass_bandwidth"]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 2

TDC_DIAGNOSTIC_KEYS = ("a_cmd", "error", "estimate")

#: K_p (s⁻²) when none is given.
DEFAULT_KP = 100.0
#: N_f, α_f of the rule ω_f = min(N_f ω_c, α_f / δ) (ct-dob's N_Q, α_Q).
LOWPASS_RATIO, LOWPASS_ALPHA = 2.0, 0.5


def lowpass_bandwidth(kp: Any, delta: float) -> np.ndarray:
    """The rule's ω_f,l = min(N_f sqrt(K_p,l), α_f / δ) (rad/s): N_f = 2, α_f = 0.5.

    Args:
        kp: K_p (s⁻²), scalar or (n,): ω_c = sqrt(K_p) is the gain rule's bandwidth.
        delta: control period δ (s).
    """
    delta = positive_period(delta, "delta (δ)")
    kp = np.atleast_1d(np.asarray(kp, dtype=float))
    if not np.all(np.isfinite(kp)) or np.any(kp <= 0):
        raise ConfigError(f"kp (K_p) must be finite and > 0, got {kp.tolist()}")
    return np.minimum(LOWPASS_RATIO * np.sqrt(kp), LOWPASS_ALPHA / delta)


def _lowpass(value: Any, n: int) -> np.ndarray | None:
    """ω_f as (n,) rad/s (None or all 0: no filter), every entry finite and ≥ 0."""
    if value is None:
        return None
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.ndim != 1 or arr.size not in (1, n):
        raise ShapeError(f"lowpass (ω_f) must be a scalar or {n} values, got shape "
                         f"{arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ConfigError(f"lowpass (ω_f) must be finite and ≥ 0 rad/s (0: unfiltered), got "
                          f"{arr.tolist()}")
    arr = np.broadcast_to(arr, (n,)).astype(float)
    return None if not np.any(arr > 0) else arr


class TimeDelayController(Controller):
    """τ(k) = ĥ_f(k) + M̄ (q̈_d − K_v ė − K_p e), ĥ_f the low-passed u(k−1) − M̄ q̈(k−1).

    Args:
        n: number of joints.
        delta: control period δ (s).
        mbar: M̄ (kg·m²), the constant inertia gain, scalar or (n,).
        kp: K_p (s⁻²); kv: K_v (s⁻¹), scalars or (n,).
        lowpass: ω_f (rad/s) of the estimate's first-order low-pass, scalar or (n,), ≥ 0;
            None (the default) or 0 on a joint: that joint's estimate unfiltered (the
            classical law). The registry's ``tdc`` gives :func:`lowpass_bandwidth`.
        name: label.
    """

    def __init__(self, n: int, delta: float | None = None, *, mbar: Any = 1.0,
                 kp: Any = DEFAULT_KP, kv: Any = 20.0, lowpass: Any = None,
                 name: str = "tdc") -> None:
        self.n = int(n)
        self.delta = positive_period(delta, "delta (δ)")
        self.mbar = per_joint("mbar (M̄)", mbar, self.n)
        self.kp = per_joint("kp (K_p)", kp, self.n)
        self.kv = per_joint("kv (K_v)", kv, self.n)
        self.lowpass = _lowpass(lowpass, self.n)  # ω_f
        self._alpha = (None if self.lowpass is None else
                       np.where(self.lowpass > 0, -np.expm1(-self.lowpass * self.delta), 1.0))
        self.name = name
        z = np.zeros(self.n)
        self._diag = {"a_cmd": z, "error": z, "estimate": z}
        self._u = z
        self._v_last: np.ndarray | None = None
        self._h_f = z

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """From rest: no last torque, no last velocity, ĥ_f(−1) = 0."""
        self._u = np.zeros(self.n)
        self._v_last = None
        self._h_f = np.zeros(self.n)

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = ĥ_f(k) + M̄ a_cmd, ĥ = u(k−1) − M̄ q̈(k−1)."""
        n = self.n
        v = x[n:]
        e, ed = x[:n] - xd_k[:n], v - xd_k[n:]
        a = self.reference_acceleration(xd_k, xd_k1, qdd_k) - self.kv * ed - self.kp * e
        last = np.zeros(n) if self._v_last is None else (v - self._v_last) / self.delta
        estimate = self._u - self.mbar * last  # ĥ = u(k−1) − M̄ q̈(k−1)
        if self._alpha is not None:  # ĥ_f(k) = ĥ_f(k−1) + α (ĥ(k) − ĥ_f(k−1))
            estimate = np.where(self.lowpass > 0,
                                self._h_f + self._alpha * (estimate - self._h_f), estimate)
        tau = estimate + self.mbar * a
        self._diag = {"a_cmd": a, "error": e, "estimate": estimate}
        self._v_last = v.copy()
        self._h_f = estimate
        self._u = tau.copy()
        return tau

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """u(k−1) is the torque applied (after the actuators' clip)."""
        self._u = np.array(u, dtype=float)

    def diagnostics(self) -> dict[str, Any]:
        """a_cmd, e = q − q_d and the time-delay estimate the law used (ĥ_f; ĥ unfiltered)."""
        return dict(self._diag)

    def config(self) -> dict[str, Any]:
        """Gains and ω_f (None: unfiltered)."""
        return {"name": self.name, "kind": "time_delay", "delta": self.delta,
                "model": "none (M̄ a gain)", "mbar": self.mbar.tolist(),
                "kp": self.kp.tolist(), "kv": self.kv.tolist(),
                "lowpass": None if self.lowpass is None else self.lowpass.tolist()}
