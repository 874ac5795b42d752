"""A state predictor for a controller told its loop latency (an extension beyond the paper).

See docs/src/theory.md §9.10. With ``Scenario.measurement_latency`` L the measurement a
controller receives at t_k is of the state at t_k − L (and y(0) while t_k < L), while the
torques it sent since then already act on the arm. :class:`LatencyPredictor` runs the
controller's own model f̂ (:mod:`nfdi.control.own_model`) forward from that measurement, over
the time since it was taken, τ_k = min(t_k, L), under the torques actually applied over
[t_k − τ_k, t_k) (after the actuators' clip, as ``notify_applied`` reports them):

    x̌(k) = Φ_{u(k−1)}^{δ} ∘ … ∘ Φ_{u(k−d)}^{δ} ∘ Φ_{u(k−d−1)}^{ρ} (y),     L = d δ + ρ, 0 ≤ ρ < δ

with Φ_u^t the model's step over t under u held (``own_model.advance``: constant acceleration,
q⁺ = q + t q̇ + ½ t² f̂, q̇⁺ = q̇ + t f̂), one step per held torque; while t_k < L the pieces are
u(0), …, u(k−1) from y(0). The controller is handed x̌(k) in place of the measurement: its law
is unchanged (x̂ stays the DNF's own state; x̌ is the predicted plant state).

The model is the controller's own — the DNF's rule model (priors + learned Ŵ), or a robot it
knows (the perturbed robot its physical priors were fitted to, a baseline's model) — never the
plant; a predictor on the plant's rigid-body model is an oracle and its label says so.
:class:`Predicting` puts the predictor in front of any controller.
"""

from __future__ import annotations

import collections
import math
from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.own_model import OwnModel, advance
from nfdi.errors import ConfigError, ShapeError

__all__ = ["PREDICTION_DIAGNOSTIC_KEYS", "LatencyPredictor", "Predicting", "split_latency"]

#: Diagnostics the predictor adds to its controller's.
PREDICTION_DIAGNOSTIC_KEYS = ("predicted_state",)
_ROUND = 1e-9  # relative tolerance of L = d δ + ρ (ρ this close to 0 or δ is a whole period)


class LatencyPredictor:
    """x̌(k) of the module docstring: ``model`` run over min(t_k, L) from the measurement.

    Args:
        model: the controller's own model (:class:`~nfdi.control.own_model.OwnModel`).
        latency: L (s) ≥ 0, the latency the controller is told.
        delta: the control period δ (s).

    Raises:
        ConfigError: a model that is not an OwnModel, or L not a finite number ≥ 0.
    """

    def __init__(self, model: OwnModel, latency: float, delta: float) -> None:
        if not isinstance(model, OwnModel):
            raise ConfigError(f"a latency predictor needs an nfdi.control.own_model.OwnModel, "
                              f"got {type(model).__name__}")
        if isinstance(latency, bool) or not isinstance(latency, (int, float, np.floating)) \
                or not (math.isfinite(latency) and latency >= 0):
            raise ConfigError(f"latency (L) must be a finite number of seconds ≥ 0, got "
                              f"{latency!r}")
        self.model, self.n = model, int(model.n)
        self.delta = positive_period(delta, "delta (δ)")
        self.latency = float(latency)
        self.periods, self.remainder = split_latency(self.latency, self.delta)  # d, ρ
        self.applied: collections.deque[np.ndarray] = collections.deque(
            maxlen=self.periods + 1)  # u(k−d−1) .. u(k−1)
        self.k = 0

    def reset(self) -> None:
        """No torque applied yet (t_0 = 0)."""
        self.applied.clear()
        self.k = 0

    def record(self, u: np.ndarray) -> None:
        """The torque u(k) applied over [t_k, t_k+1) (after the actuator clip)."""
        self.applied.append(np.array(u, dtype=float))
        self.k += 1

    def pieces(self) -> list[tuple[np.ndarray, float]]:
        """[(u, t)]: the held torques over [t_k − τ_k, t_k) in time order, τ_k = min(t_k, L)."""
        torques = list(self.applied)
        if self.k * self.delta <= self.latency * (1 + _ROUND):  # t_k ≤ L: from y(0)
            return [(u, self.delta) for u in torques]
        out = [(u, self.delta) for u in torques[-self.periods:]] if self.periods else []
        if self.remainder > 0:
            out.insert(0, (torques[-self.periods - 1], self.remainder))
        return out

    def predict(self, y: np.ndarray) -> np.ndarray:
        """x̌(k) from the measurement y (a fresh (2n,) array)."""
        n = self.n
        y = np.asarray(y, dtype=float)
        if y.shape != (2 * n,):
            raise ShapeError(f"latency predictor: the measurement has shape {y.shape}; "
                             f"expected ({2 * n},)")
        q, v = y[:n].copy(), y[n:].copy()
        for u, t in self.pieces():
            q, v, _ = advance(self.model, q, v, u, t)
        return np.concatenate([q, v])

    def config(self) -> dict[str, Any]:
        """L, its split into periods, the horizon and the model."""
        return {"kind": "state predictor", "latency": self.latency, "periods": self.periods,
                "remainder": self.remainder, "horizon": "min(t_k, L)",
                "torques": "applied (after the clip)", "model": self.model.config()}


def split_latency(latency: float, delta: float) -> tuple[int, float]:
    """(d, ρ) with L = d δ + ρ, 0 ≤ ρ < δ (ρ within 1e-9 δ of 0 or δ snapped to a period)."""
    ratio = latency / delta
    whole = round(ratio)
    if abs(ratio - whole) <= _ROUND * max(1.0, ratio):
        return int(whole), 0.0
    d = math.floor(ratio)
    return int(d), latency - d * delta


class Predicting(Controller):
    """A controller handed the predicted state x̌(k) instead of the delayed measurement.

    Its ``step`` hands ``controller`` :meth:`LatencyPredictor.predict` of the measurement;
    ``notify_applied`` records the applied torque, then passes the notice on. Everything else
    (``name``, ``law_version``, the controller's attributes) is the controller's; the
    diagnostics add :data:`PREDICTION_DIAGNOSTIC_KEYS` and the config ``latency`` (the
    predictor's, with ``scenario_latency``: the run's own L when the registry built it).

    Args:
        controller: the controller to feed.
        predictor: its :class:`LatencyPredictor` (the controller's own model, its δ).
        scenario_latency: the scenario's L (s), recorded beside the told one (None: unknown).

    Raises:
        ConfigError: a predictor of another n or δ than the controller.
    """

    def __init__(self, controller: Controller, predictor: LatencyPredictor,
                 scenario_latency: float | None = None) -> None:
        if predictor.n != controller.n or not math.isclose(predictor.delta, controller.delta,
                                                           rel_tol=1e-9):
            raise ConfigError(f"latency predictor of n = {predictor.n}, δ = {predictor.delta} "
                              f"for controller {controller.name!r} of n = {controller.n}, "
                              f"δ = {controller.delta}")
        self.inner, self.predictor = controller, predictor
        self.scenario_latency = scenario_latency
        self.n, self.delta, self.name = controller.n, controller.delta, controller.name
        self.predicted = np.zeros(2 * controller.n)

    def __getattr__(self, name: str) -> Any:  # the inner controller's attributes
        if name in ("inner", "predictor") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    @property
    def law_version(self) -> int | None:
        """The controller's law version (the predictor's sources are part of each law that
        can run it: tests/law_sources.py)."""
        return self.inner.law_version

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """Start the controller at y(0) (τ_0 = 0: nothing to predict) with no torque applied."""
        self.predictor.reset()
        self.predicted = np.array(x0, dtype=float)
        self.inner.reset(x0, xd0)

    def step(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
             qdd_k: np.ndarray | None = None) -> np.ndarray:
        """u(k) of the controller for x̌(k) (NaN torques when the prediction is not finite, so
        that the loop stops as diverged)."""
        self.predicted = self.predictor.predict(x)
        if not np.isfinite(self.predicted).all():
            return np.full(self.n, np.nan)
        return self.inner.step(k, self.predicted.copy(), xd_k, xd_k1, qdd_k)

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """Record u(k) for the predictor, then pass the notice on."""
        self.predictor.record(u)
        self.inner.notify_applied(u, saturated)

    def notify_saturation(self, saturated: bool) -> None:
        """Passed on to the controller."""
        self.inner.notify_saturation(saturated)

    def diagnostics(self) -> dict[str, Any]:
        """The controller's, plus x̌(k)."""
        return {**self.inner.diagnostics(), "predicted_state": self.predicted.copy()}

    def config(self) -> dict[str, Any]:
        """The controller's config with ``latency`` (the predictor's and the scenario's L)."""
        return {**self.inner.config(), "latency": {**self.predictor.config(),
                                                   "scenario_latency": self.scenario_latency}}
