"""Sliding-mode control with a boundary layer, on the known model (docs/src/theory.md §9.12).

With e = q − q_d, the sliding variable s = ė + Λ e, q̇_r = q̇_d − Λ e, q̈_r = q̈_d − Λ ė:

    τ = rnea(q, q̇, q̈_r) − k ⊙ sat(s / φ),   sat(y) = clip(y, −1, 1)

rnea of the known robot (D̂ q̈_r + Ĉ q̇ + ĝ); k (N·m) the switching gain, φ (rad/s) the
boundary layer: outside it the full k pushes s towards 0, inside the law is the linear
−(k / φ) s, whose gain the layer sets.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.baselines._params import per_joint, robot_argument

__all__ = ["LAW_VERSION", "SMC_DIAGNOSTIC_KEYS", "SlidingModeController"]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 1

SMC_DIAGNOSTIC_KEYS = ("s", "error")


class SlidingModeController(Controller):
    """τ = rnea(q, q̇, q̈_d − Λ ė) − k sat((ė + Λ e) / φ) on the known robot.

    Args:
        robot: the known Robot (perturbed, nominal or exact).
        delta: control period δ (s).
        lam: Λ (s⁻¹), scalar or (n,).
        k: the switching gain (N·m), scalar or (n,).
        phi: φ, the boundary layer (rad/s), scalar or (n,).
        name: label.
        model_label: what the model is.
    """

    def __init__(self, robot: Any = None, delta: float | None = None, *, lam: Any = 10.0,
                 k: Any = 10.0, phi: Any = 0.1, name: str = "smc", model_label: str = "",
                 model: Any = None) -> None:
        self.robot = robot_argument("SlidingModeController", robot, model)
        self.n = int(self.robot.n)
        self.delta = positive_period(delta, "delta (δ)")
        self.lam = per_joint("lam (Λ)", lam, self.n)
        self.k = per_joint("k", k, self.n)
        self.phi = per_joint("phi (φ)", phi, self.n)
        self.name = name
        self.model_label = model_label
        z = np.zeros(self.n)
        self._diag = {"s": z, "error": z}

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """No internal state."""

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = rnea(q, q̇, q̈_r) − k sat(s / φ)."""
        n = self.n
        q, v = x[:n], x[n:]
        e, ed = q - xd_k[:n], v - xd_k[n:]
        s = ed + self.lam * e
        a_r = self.reference_acceleration(xd_k, xd_k1, qdd_k) - self.lam * ed
        self._diag = {"s": s, "error": e}
        return self.robot.inverse_dynamics(q, v, a_r) - self.k * np.clip(s / self.phi, -1, 1)

    def diagnostics(self) -> dict[str, Any]:
        """s and e = q − q_d."""
        return dict(self._diag)

    def config(self) -> dict[str, Any]:
        """Gains and model."""
        return {"name": self.name, "kind": "sliding_mode", "delta": self.delta,
                "model": self.model_label, "model_source": self.robot.source,
                "lam": self.lam.tolist(), "k": self.k.tolist(), "phi": self.phi.tolist()}
