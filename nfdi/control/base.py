"""The controller interface every nfdi controller implements.

See docs/src/architecture.md, nfdi.control.

A controller is sampled every δ seconds by the simulator, which holds its torque constant over
the period (zero-order hold). It sees what a real controller sees: the measured state, the
reference, and its own (nominal, perturbed) model — never the plant.

A subclass writes its control law either as :meth:`Controller.law` — the base class's
:meth:`~Controller.step` checks the inputs first (:meth:`~Controller.check_step_inputs`), as
every baseline does — or as ``step`` itself, checking what it needs (the DNF controller, whose
checks are fused into its fast step, and any controller written before ``law`` existed).
"""

from __future__ import annotations

import math
import sys
from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from nfdi.errors import ShapeError, WrongShapeError

__all__ = ["Controller"]

_isfinite = math.isfinite


class Controller(ABC):
    """Discrete-time controller u(k) = κ(k, x(k), x_d(k), x_d(k+1)).

    Attributes:
        n: number of joints.
        delta: control period δ in seconds.
        name: short label used in tables and figures (e.g. ``"dnf"``, ``"ct-exact"``).

    Contract:
        - ``reset(x0, xd0)`` is called once before the first step with the measured initial
          state x(0) = [q; q̇] and the initial reference x_d(0) = [q_d; q̇_d] (both 2n vectors).
        - ``step(k, x, xd_k, xd_k1, qdd_k)`` returns the torque u(k) ∈ Rⁿ (a fresh array) held
          over [kδ, (k+1)δ). ``xd_k1`` is x_d(k+1), the reference one period ahead. ``qdd_k`` is
          q̈_d(k) when the reference knows it; controllers that need it and get ``None`` use
          (q̇_d(k+1) − q̇_d(k)) / δ.
        - ``diagnostics()`` returns a dict of the scalars/arrays of the last step (e.g. u_I,
          u_p, u_n, ‖Ŵ‖) that the simulator stacks into the Result; keys and shapes must stay
          the same at every step.
        - ``notify_applied(u, saturated)`` tells the controller, after each step, the torque u
          actually applied over the period (after the actuators' clip; do not modify it) and
          whether it was clipped; optional. Its default calls ``notify_saturation(saturated)``,
          the older hook (whether the torque asked for was clipped, for anti-windup), so a
          controller written against either keeps working.
        - ``config()`` returns a JSON-serialisable dict of the controller's settings (gains,
          seeds) for the Result's metadata.
        - ``law_version``: the integer ``LAW_VERSION`` of the module that defines the
          controller's class (None when it defines none). Bump it when a change of the code
          can change a run: saved runs of another version are re-run on resume
          (docs/src/controller.md).
    """

    n: int
    delta: float
    name: str = "controller"

    @property
    def law_version(self) -> int | None:
        """``LAW_VERSION`` of the module defining this controller's class (None if unset)."""
        return getattr(sys.modules.get(type(self).__module__), "LAW_VERSION", None)

    @abstractmethod
    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """Start a new run from the measured state x0 and the reference x_d(0)."""

    def __new__(cls, *args: Any, **kwargs: Any) -> Controller:
        if cls.step is Controller.step and cls.law is Controller.law:
            raise TypeError(f"Can't instantiate controller class {cls.__name__}: it defines "
                            "neither law(k, x, xd_k, xd_k1, qdd_k) (called by the checked "
                            "Controller.step) nor step(k, x, xd_k, xd_k1, qdd_k=None)")
        return super().__new__(cls)

    def step(
        self,
        k: int,
        x: np.ndarray,
        xd_k: np.ndarray,
        xd_k1: np.ndarray,
        qdd_k: np.ndarray | None = None,
    ) -> np.ndarray:
        """Return the torque u(k) for the measured state x(k): :meth:`check_step_inputs`, then
        :meth:`law` (a subclass overrides either ``law`` or this whole method).

        Raises:
            ShapeError: x, x_d(k) or x_d(k+1) is not a finite (2n,) vector.
        """
        self.check_step_inputs(x, xd_k, xd_k1)
        return self.law(k, x, xd_k, xd_k1, qdd_k)

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """The control law u(k) = κ(k, x(k), x_d(k), x_d(k+1), q̈_d(k)), for inputs
        :meth:`step` has checked (finite (2n,) vectors; ``qdd_k`` may be None)."""
        raise NotImplementedError(f"{type(self).__name__} defines neither law nor step")

    def diagnostics(self) -> dict[str, Any]:
        """Per-step diagnostics of the last ``step`` (same keys and shapes every step)."""
        return {}

    def notify_saturation(self, saturated: bool) -> None:  # noqa: B027 - optional hook
        """Called after each step with whether the actuators clipped the torque."""

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """Called after each step with the torque u actually applied over the period (after the
        actuator clip) and whether it was clipped; the default calls
        notify_saturation(saturated)."""
        self.notify_saturation(saturated)

    def config(self) -> dict[str, Any]:
        """JSON-serialisable settings of this controller, for the Result's metadata."""
        return {"name": self.name, "delta": self.delta}

    def check_step_inputs(self, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray) -> None:
        """Raise ShapeError unless x, x_d(k), x_d(k+1) are finite (2n,) vectors.

        The usual case is cheap (benchmarks/step_check.py): three (2n,) arrays whose entries
        add up to a finite number (a NaN or an infinity never does) pass; anything else —
        lists, a NaN, a wrong shape, entries so large that their sum overflows — takes the
        entry-by-entry check, which names the bad input.
        """
        shape = (2 * self.n,)
        try:
            if (x.shape == shape and xd_k.shape == shape and xd_k1.shape == shape
                    and _isfinite(sum(x.tolist()) + sum(xd_k.tolist()) + sum(xd_k1.tolist()))):
                return
        except (AttributeError, TypeError, ValueError, OverflowError):  # not float arrays
            pass
        self._check_step_inputs_entrywise(x, xd_k, xd_k1)

    def _check_step_inputs_entrywise(self, x: Any, xd_k: Any, xd_k1: Any) -> None:
        two = 2 * self.n
        for name, arr in (("x", x), ("xd_k", xd_k), ("xd_k1", xd_k1)):
            if np.shape(arr) != (two,):
                raise WrongShapeError(name, (two,), np.shape(arr),
                                      owner=f"controller '{self.name}' (x = [q; q̇])")
        if not (np.isfinite(x).all() and np.isfinite(xd_k).all() and np.isfinite(xd_k1).all()):
            raise ShapeError(f"{self.name}: the state or reference is not finite (NaN/inf)")

    def reference_acceleration(
        self, xd_k: np.ndarray, xd_k1: np.ndarray, qdd_k: np.ndarray | None
    ) -> np.ndarray:
        """q̈_d(k): ``qdd_k`` when given, else the forward difference of q̇_d over δ."""
        if qdd_k is not None:
            return np.asarray(qdd_k, dtype=float)
        n = self.n
        return (np.asarray(xd_k1[n:], dtype=float) - np.asarray(xd_k[n:], dtype=float)) / self.delta
