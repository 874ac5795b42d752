"""PD control with gravity compensation from the nominal model, sampled at δ with ZOH.

    e = q − q_d,  τ = ĝ(q) − K_p e − K_d ė

Defaults: K_d = K = diag(60, 30) N·m·s/rad (the K of the DNN and Slotine–Li baselines) and
K_p = K Λ with Λ = diag(23, 25) (the DNF controller's Λ): the feedback K (ė + Λ e).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.baselines._params import per_joint, robot_argument, two_link_default

__all__ = ["LAW_VERSION", "PD_DIAGNOSTIC_KEYS", "PDGravityController"]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 2

PD_DIAGNOSTIC_KEYS = ("gravity", "error")


class PDGravityController(Controller):
    """τ = ĝ(q) − K_p (q − q_d) − K_d (q̇ − q̇_d) with ĝ of the given (nominal) model.

    Args:
        robot: the Robot whose gravity ĝ(q) is compensated.
        delta: control period δ (s).
        kp: K_p (N·m/rad), scalar or (n,); None: diag(1380, 750) on a two-link arm.
        kd: K_d (N·m·s/rad), scalar or (n,); None: diag(60, 30) on a two-link arm.
        name: label.
        model: the former name of ``robot`` (still accepted as a keyword).
    """

    def __init__(
        self,
        robot: Any = None,
        delta: float | None = None,
        *,
        kp: Any = None,
        kd: Any = None,
        name: str = "pd-g",
        model: Any = None,
    ) -> None:
        self.robot = robot_argument("PDGravityController", robot, model)
        self.n = int(self.robot.n)
        self.delta = positive_period(delta, "delta (δ)")
        kp = two_link_default("kp (K_p)", kp, self.n, (60.0 * 23.0, 30.0 * 25.0))
        kd = two_link_default("kd (K_d)", kd, self.n, (60.0, 30.0))
        self.kp = per_joint("kp (K_p)", kp, self.n)
        self.kd = per_joint("kd (K_d)", kd, self.n)
        self.name = name
        z = np.zeros(self.n)
        self._diag = {"gravity": z, "error": z}

    @property
    def model(self) -> Any:
        """The Robot (the attribute's former name; :attr:`robot`)."""
        return self.robot

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """No internal state."""

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = ĝ(q) − K_p e − K_d ė."""
        n = self.n
        q = x[:n]
        e, ed = q - xd_k[:n], x[n:] - xd_k[n:]
        g = self.robot.gravity(q)
        self._diag = {"gravity": g, "error": e}
        return g - self.kp * e - self.kd * ed

    def diagnostics(self) -> dict[str, Any]:
        """ĝ(q) and e = q − q_d."""
        return dict(self._diag)

    def config(self) -> dict[str, Any]:
        """Gains and model."""
        return {"name": self.name, "kind": "pd_gravity", "delta": self.delta,
                "kp": self.kp.tolist(), "kd": self.kd.tolist(), "model_source": self.robot.source}
