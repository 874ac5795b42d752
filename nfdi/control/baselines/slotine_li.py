"""Slotine–Li adaptive control with Pinocchio's regressor, sampled at δ with ZOH.

    e = q − q_d,  q̇_r = q̇_d − Λ e,  q̈_r = q̈_d − Λ ė,  s = q̇ − q̇_r = ė + Λ e
    τ = Y_SL(q, q̇, q̇_r, q̈_r) π̂ − K_D s,   Y_SL π = D q̈_r + C(q, q̇) q̇_r + g
    π̂(k+1) = π̂(k) − δ Γ Y_SLᵀ s                 (forward Euler of π̂̇ = −Γ Y_SLᵀ s)

Y_SL comes from ``Robot.slotine_li_regressor`` of the controller's nominal robot (its
kinematics; its inertial parameters are not used). π̂(0) is the inertial parameter vector
(10 per body, Pinocchio's order m, m c, I) of ``robot.perturbed(0.5, seed)`` — the same seeds
as the DNF priors — or of the exact robot. Defaults on the shipped arm: Λ = diag(10, 10),
K_D = diag(60, 30) N·m·s/rad, Γ = γ I with γ = 0.01. The DNF controller's Λ = diag(23, 25)
does not make sense here at δ = 20 ms: the discrete gradient law then needs γ ≤ 10⁻³ and still
diverged for one of two prior seeds; γ = 1 with Λ = 5 diverged in the 250 N·m disturbance.
π̂ is *not* projected onto physically consistent parameters (pseudo-inertia PD): the plain
gradient law is used.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.baselines._params import per_joint, two_link_default
from nfdi.errors import ConfigError, ShapeError, WrongShapeError

__all__ = ["LAW_VERSION", "SL_DIAGNOSTIC_KEYS", "SlotineLiController"]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 2

SL_DIAGNOSTIC_KEYS = ("s", "u_model", "u_fb", "pi_change_norm")


class SlotineLiController(Controller):
    """Slotine–Li adaptive controller (parameter-regressor adaptation, passivity based).

    Args:
        robot: the nominal Robot (kinematics and the regressor Y_SL).
        delta: control period δ (s).
        pi0: π̂(0) (10n,), e.g. ``robot.perturbed(0.5, seed).inertial_parameters()``.
        lam: Λ > 0, scalar or (n,).
        kd: K_D > 0 (N·m·s/rad), scalar or (n,); None: diag(60, 30) on a two-link arm.
        gamma: Γ: a scalar γ (Γ = γ I) or a (10n,) diagonal, ≥ 0.
        name: label.
        prior_label: what π̂(0) is (``"exact"``, ``"perturbed(0.5, 3)"``), for the config.
    """

    def __init__(
        self,
        robot: Any,
        delta: float,
        pi0: np.ndarray,
        *,
        lam: Any = 10.0,
        kd: Any = None,
        gamma: Any = 0.01,
        name: str = "slotine-li",
        prior_label: str = "",
    ) -> None:
        self.robot = robot
        self.n = int(robot.n)
        self.delta = positive_period(delta, "delta (δ)")
        p = np.asarray(pi0, dtype=float)
        if p.shape != (10 * self.n,):
            raise WrongShapeError("pi0 (π̂(0))", (10 * self.n,), p.shape)
        if not np.all(np.isfinite(p)):
            raise ConfigError("pi0 (π̂(0)) must be finite")
        self.pi0 = p.copy()
        self.lam = per_joint("lam (Λ)", lam, self.n)
        kd = two_link_default("kd (K_D)", kd, self.n, (60.0, 30.0))
        self.kd = per_joint("kd (K_D)", kd, self.n)
        g = np.atleast_1d(np.asarray(gamma, dtype=float))
        if g.ndim != 1 or g.size not in (1, 10 * self.n):
            raise ShapeError(f"gamma (Γ) must be a scalar or {10 * self.n} values, got {g.shape}")
        if not np.all(np.isfinite(g)) or np.any(g < 0):
            raise ConfigError(f"gamma (Γ) must be finite and ≥ 0, got {g.tolist()}")
        self.gamma = np.broadcast_to(g, (10 * self.n,)).astype(float)
        self.name = name
        self.prior_label = prior_label
        self.reset(np.zeros(2 * self.n), np.zeros(2 * self.n))

    @classmethod
    def with_perturbed_prior(
        cls, robot: Any, delta: float, seed: int, fraction: float = 0.5, **kwargs: Any
    ) -> SlotineLiController:
        """π̂(0) from ``robot.perturbed(fraction, seed)`` (the DNF priors' seed)."""
        pi0 = robot.perturbed(fraction, seed).inertial_parameters()
        kwargs.setdefault("prior_label", f"perturbed({fraction}, {seed})")
        return cls(robot, delta, pi0, **kwargs)

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """π̂ = π̂(0)."""
        self.pi_hat = self.pi0.copy()
        z = np.zeros(self.n)
        self._diag = {"s": z, "u_model": z, "u_fb": z, "pi_change_norm": 0.0}

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = Y_SL π̂(k) − K_D s, then π̂(k+1) = π̂(k) − δ Γ Y_SLᵀ s."""
        n, lam = self.n, self.lam
        q, v = x[:n], x[n:]
        e, ed = q - xd_k[:n], v - xd_k[n:]
        v_r = xd_k[n:] - lam * e  # q̇_r
        a_r = self.reference_acceleration(xd_k, xd_k1, qdd_k) - lam * ed  # q̈_r
        s = v - v_r
        Y = self.robot.slotine_li_regressor(q, v, v_r, a_r)
        u_model = Y @ self.pi_hat
        u_fb = -self.kd * s
        self.pi_hat -= self.delta * self.gamma * (Y.T @ s)
        d = self.pi_hat - self.pi0
        self._diag = {"s": s, "u_model": u_model, "u_fb": u_fb,
                      "pi_change_norm": float(np.sqrt(d @ d))}
        return u_model + u_fb

    def diagnostics(self) -> dict[str, Any]:
        """s, u_model = Y_SL π̂, u_fb = −K_D s, ‖π̂ − π̂(0)‖."""
        return dict(self._diag)

    def config(self) -> dict[str, Any]:
        """Gains and prior."""
        g = self.gamma
        return {"name": self.name, "kind": "slotine_li", "delta": self.delta,
                "lam": self.lam.tolist(), "kd": self.kd.tolist(),
                "gamma": float(g[0]) if np.all(g == g[0]) else g.tolist(),
                "prior": self.prior_label, "physically_consistent_projection": False}
