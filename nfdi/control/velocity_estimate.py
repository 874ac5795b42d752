"""A model-based velocity estimate for a controller whose encoders give positions only.

See docs/src/theory.md §9.9 (an extension beyond the paper). With ``Scenario.encoder``'s
differenced velocity (:mod:`nfdi.sim.sensor`) a controller sees q̇ late by half a period and
quantization noise divided by δ. :class:`VelocityObserver` estimates q̇ instead from the
measured positions q_m(k), the torque u(k−1) actually applied over the last period
(``notify_applied``) and the controller's own model f̂ (:mod:`nfdi.control.own_model`) —
never the plant. Per joint it keeps x̌ = [q̌; q̌̇; ď], ď an acceleration the model misses
(an extended-state observer), and at each step

    predict:  a = f̂(q̌, q̌̇, u(k−1)) + ď
              q̄ = q̌ + δ q̌̇ + ½ δ² a,   v̄ = q̌̇ + δ a,   d̄ = ď
    correct:  ε = q_m(k) − q̄
              q̌ = q̄ + l₁ ε,   q̌̇ = v̄ + l₂ ε,   ď = d̄ + l₃ ε

with the gains that put the error dynamics' three poles at p = exp(−ω_o δ) (bandwidth ω_o):

    l₁ = 1 − p³,   l₂ = 3 (1 − p)² (1 + p) / (2 δ),   l₃ = (1 − p)³ / δ²

At k = 0 the estimate is the measurement (q̌ = q_m(0), q̌̇ = the sensor's velocity — 0 for a
differenced one —, ď = 0). The controller is handed [q_m(k); q̌̇(k)]: the measured position and
the estimated velocity.

:class:`VelocityEstimating` puts the estimate in front of any controller (its step sees the
estimate instead of the measurement; ``notify_applied`` feeds the observer); the registry's
model-based controllers take it with ``velocity_estimate=`` (:mod:`nfdi.study.registry`).

A controller told a loop latency L = d δ + ρ (``latency=``, theory.md §9.10) measures the state
of t_k − L: its observer is fed the torque held over the period that measurement closes,
[t_k−1 − L, t_k − L] — u(k−1−d), blended (ρ u(k−2−d) + (δ − ρ) u(k−1−d)) / δ for a
sub-period ρ, none while t_k − L ≤ 0 — and estimates the state of t_k − L, from which the
latency predictor starts. With L = 0 that is u(k−1), as above.
"""

from __future__ import annotations

import collections
import math
from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.own_model import OwnModel
from nfdi.errors import ConfigError, ShapeError

__all__ = ["BANDWIDTH_BASE", "ESTIMATE_DIAGNOSTIC_KEYS", "VelocityEstimating",
           "VelocityObserver", "bandwidth_of_scale", "observer_gains"]

#: ω_o δ at the bandwidth scale s_o = 1: ω_o = s_o · BANDWIDTH_BASE / δ (100 rad/s at 5 ms).
BANDWIDTH_BASE = 0.5
#: Diagnostics the estimate adds to its controller's.
ESTIMATE_DIAGNOSTIC_KEYS = ("velocity_estimate", "disturbance_estimate")


def bandwidth_of_scale(scale: float, delta: float) -> float:
    """ω_o = s_o · :data:`BANDWIDTH_BASE` / δ (rad/s), the bandwidth of the scale s_o."""
    return float(scale) * BANDWIDTH_BASE / float(delta)


def observer_gains(bandwidth: float, delta: float) -> tuple[float, float, float]:
    """(l₁, l₂, l₃) placing the three error poles at p = exp(−ω_o δ) (module docstring).

    Raises:
        ConfigError: ω_o not a finite number > 0.
    """
    if isinstance(bandwidth, bool) or not isinstance(bandwidth, (int, float, np.floating)) \
            or not (math.isfinite(bandwidth) and bandwidth > 0):
        raise ConfigError(f"velocity estimate bandwidth (ω_o) must be a number > 0 in rad/s, "
                          f"got {bandwidth!r}")
    p = math.exp(-float(bandwidth) * delta)
    return 1.0 - p**3, 3.0 * (1.0 - p) ** 2 * (1.0 + p) / (2.0 * delta), (1.0 - p) ** 3 / delta**2


class VelocityObserver:
    """The extended-state observer of the module docstring.

    Args:
        model: the controller's own model (:class:`~nfdi.control.own_model.OwnModel`).
        bandwidth: ω_o (rad/s), the error poles at exp(−ω_o δ).
        delta: the control period δ (s).
    """

    def __init__(self, model: OwnModel, bandwidth: float, delta: float) -> None:
        if not isinstance(model, OwnModel):
            raise ConfigError(f"a velocity estimate needs an nfdi.control.own_model.OwnModel, "
                              f"got {type(model).__name__}")
        self.model, self.n = model, int(model.n)
        self.delta = positive_period(delta, "delta (δ)")
        self.bandwidth = float(bandwidth)
        self.gains = observer_gains(bandwidth, self.delta)
        zero = np.zeros(self.n)
        self.q, self.v, self.d = zero, zero.copy(), zero.copy()  # q̌, q̌̇, ď
        self.u: np.ndarray | None = None

    def reset(self, y0: np.ndarray) -> None:
        """x̌(0): q̌ = q_m(0), q̌̇ = the measured velocity, ď = 0; no torque applied yet."""
        n = self.n
        y0 = np.asarray(y0, dtype=float)
        if y0.shape != (2 * n,):
            raise ShapeError(f"velocity estimate: y0 has shape {y0.shape}; expected ({2 * n},)")
        self.q, self.v, self.d = y0[:n].copy(), y0[n:].copy(), np.zeros(n)
        self.u = None

    def applied(self, u: np.ndarray) -> None:
        """The torque u(k) applied over the period that follows (after the actuator clip)."""
        self.u = np.array(u, dtype=float)

    def update(self, y: np.ndarray) -> np.ndarray:
        """Predict over the last period and correct with q_m(k) = y[:n]; returns
        [q_m(k); q̌̇(k)] (a fresh array). Before any torque was applied it returns y."""
        n, dl = self.n, self.delta
        q_m = np.asarray(y[:n], dtype=float)
        if self.u is None:
            self.q = q_m.copy()
            return np.concatenate([q_m, self.v])
        a = self.model.acceleration(self.q, self.v, self.u) + self.d
        eps = q_m - (self.q + dl * self.v + (0.5 * dl * dl) * a)
        l1, l2, l3 = self.gains
        self.q = q_m - (1.0 - l1) * eps  # q̄ + l₁ ε
        self.v = self.v + dl * a + l2 * eps
        self.d = self.d + l3 * eps
        return np.concatenate([q_m, self.v])

    def config(self) -> dict[str, Any]:
        """Bandwidth, poles, gains and the model."""
        l1, l2, l3 = self.gains
        return {"kind": "extended-state observer", "bandwidth": self.bandwidth,
                "pole": math.exp(-self.bandwidth * self.delta), "gains": [l1, l2, l3],
                "handed": "measured position, estimated velocity", "model": self.model.config()}


class VelocityEstimating(Controller):
    """A controller fed the velocity estimate instead of the measured velocity.

    Its ``step`` hands ``controller`` [q_m(k); q̌̇(k)] of :class:`VelocityObserver`;
    ``notify_applied`` gives the observer the applied torque, then the controller its notice.
    Everything else (``name``, ``law_version``, the controller's attributes) is the
    controller's; the diagnostics add :data:`ESTIMATE_DIAGNOSTIC_KEYS` and the config
    ``velocity_estimate``.

    Args:
        controller: the controller to feed.
        observer: its :class:`VelocityObserver` (the controller's own model, its δ).
        latency: L (s) ≥ 0 the controller is told: the observer is fed the torque held over
            the period its measurement closes (module docstring); 0: u(k−1).

    Raises:
        ConfigError: an observer of another n or δ than the controller.
    """

    def __init__(self, controller: Controller, observer: VelocityObserver,
                 latency: float = 0.0) -> None:
        from nfdi.control.latency_predictor import split_latency

        if observer.n != controller.n or not math.isclose(observer.delta, controller.delta,
                                                          rel_tol=1e-9):
            raise ConfigError(f"velocity estimate of n = {observer.n}, δ = {observer.delta} for "
                              f"controller {controller.name!r} of n = {controller.n}, "
                              f"δ = {controller.delta}")
        self.inner, self.observer = controller, observer
        self.n, self.delta, self.name = controller.n, controller.delta, controller.name
        self.latency = float(latency)
        self.periods, self.remainder = split_latency(self.latency, self.delta)  # d, ρ
        self.applied: collections.deque[np.ndarray] = collections.deque(
            maxlen=self.periods + 2)  # u(k−2−d) .. u(k−1)

    def __getattr__(self, name: str) -> Any:  # the inner controller's attributes
        if name in ("inner", "observer") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    @property
    def law_version(self) -> int | None:
        """The controller's law version (the estimate's sources are part of each law that
        can run it: tests/law_sources.py)."""
        return self.inner.law_version

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """Start the observer at the measurement y(0) and the controller at its estimate."""
        self.applied.clear()
        self.observer.reset(x0)
        self.inner.reset(self.observer.update(np.asarray(x0, dtype=float)), xd0)

    def step(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
             qdd_k: np.ndarray | None = None) -> np.ndarray:
        """u(k) of the controller for [q_m(k); q̌̇(k)] (NaN torques when the estimate is not
        finite, so that the loop stops as diverged)."""
        estimate = self.observer.update(x)
        if not np.isfinite(estimate).all():
            return np.full(self.n, np.nan)
        return self.inner.step(k, estimate, xd_k, xd_k1, qdd_k)

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """Feed the observer the torque over its next measured period (u(k) with no latency),
        then pass the notice on."""
        if self.latency == 0.0:
            self.observer.applied(u)
        else:
            self.applied.append(np.array(u, dtype=float))
            held = self._held_torque()
            if held is not None:
                self.observer.applied(held)
        self.inner.notify_applied(u, saturated)

    def _held_torque(self) -> np.ndarray | None:
        """The torque over [t_k − L − δ, t_k − L] after u(k−1) was applied (module docstring):
        u(k−1−d), blended with u(k−2−d) over ρ; None before any reached the measurement."""
        d, rho, torques = self.periods, self.remainder, self.applied
        if len(torques) < d + 1:
            return None
        last = torques[-(d + 1)]
        if rho == 0.0 or len(torques) < d + 2:
            return last
        return (rho * torques[-(d + 2)] + (self.delta - rho) * last) / self.delta

    def notify_saturation(self, saturated: bool) -> None:
        """Passed on to the controller."""
        self.inner.notify_saturation(saturated)

    def diagnostics(self) -> dict[str, Any]:
        """The controller's, plus q̌̇ and ď of the observer."""
        return {**self.inner.diagnostics(), "velocity_estimate": self.observer.v.copy(),
                "disturbance_estimate": self.observer.d.copy()}

    def config(self) -> dict[str, Any]:
        """The controller's config with ``velocity_estimate`` (the observer's; with the latency
        its torques are aligned to)."""
        estimate = self.observer.config()
        if self.latency:
            estimate["torque_latency"] = self.latency
        return {**self.inner.config(), "velocity_estimate": estimate}
