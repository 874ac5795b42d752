"""Computed-torque control with a model Robot, sampled at δ with zero-order hold.

Two designs, each with any model (the exact plant — the oracle —, the nominal robot, or
``robot.perturbed(0.5, seed)``); τ always comes from Pinocchio's rnea through
``model.inverse_dynamics``:

**Continuous design** (:class:`ComputedTorqueController`), e = q − q_d:

    τ = rnea(q, q̇, q̈_d − K_v ė − K_p e) = D̂ (q̈_d − K_v ė − K_p e) + Ĉ q̇ + ĝ

With the exact model and continuous feedback ë + K_v ė + K_p e = 0. Defaults: ω = 10 rad/s,
ζ = 1 → K_p = ω² = 100 s⁻², K_v = 2ζω = 20 s⁻¹ (ω δ = 0.2 at δ = 20 ms).

**Discrete design** (:class:`DiscreteComputedTorqueController`) on the discrete model of
docs/src/theory.md §1, M(q) q̇(k+1) = [0, M − C] x(k) − g + u, q(k+1) = q + a δ q̇(k), M = D/δ: with
S = Λ (q − q_d) + (q̇ − q̇_d) and h of §3,

    h = (a Λ δ − I) q̇ + (I − r) S + [Λ, I](x_d(k) − x_d(k+1))
    u = −(M h + A x + b) = rnea(q, q̇, −(h + q̇) / δ)

gives S(k+1) = r S(k) exactly on that model (§3: M (S(k+1) − r S(k)) = M h + A x + b + u).
Defaults Λ = diag(23, 25), r = diag(0.091, 0.091) (the DNF controller's Λ and r_0): with the
exact model this is the DNF controller's inversion without learning or u_n.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.baselines._params import per_joint, robot_argument, two_link_default
from nfdi.errors import ConfigError, ModelMismatchError

__all__ = [
    "CT_DIAGNOSTIC_KEYS",
    "LAW_VERSION",
    "ComputedTorqueController",
    "DiscreteComputedTorqueController",
]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 2

CT_DIAGNOSTIC_KEYS = ("a_cmd", "error")


class _ModelBased(Controller):
    def __init__(self, robot: Any, delta: float | None, name: str, model_label: str) -> None:
        self.robot = robot
        self.n = int(robot.n)
        self.delta = positive_period(delta, "delta (δ)")
        self.name = name
        self.model_label = model_label
        z = np.zeros(self.n)
        self._diag = {"a_cmd": z, "error": z}

    @property
    def model(self) -> Any:
        """The Robot (the attribute's former name; :attr:`robot`)."""
        return self.robot

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """No internal state."""
        if np.asarray(x0).shape != (2 * self.n,):
            raise ModelMismatchError(f"x0 has shape {np.asarray(x0).shape}; the robot "
                                     f"'{self.robot.name}' has n = {self.n}")

    def diagnostics(self) -> dict[str, Any]:
        """a_cmd (the acceleration handed to rnea) and e = q − q_d."""
        return dict(self._diag)

    def _base_config(self) -> dict[str, Any]:
        return {"name": self.name, "delta": self.delta, "model": self.model_label,
                "model_source": self.robot.source}


class ComputedTorqueController(_ModelBased):
    """τ = rnea_model(q, q̇, q̈_d − K_v ė − K_p e), e = q − q_d (continuous design, ZOH).

    Args:
        robot: the Robot whose rnea computes τ (exact plant, nominal, or perturbed).
        delta: control period δ (s).
        kp: K_p (s⁻²), scalar or (n,).
        kv: K_v (s⁻¹), scalar or (n,).
        name: label (e.g. ``"ct-exact"``).
        model_label: what the model is (``"exact"``, ``"nominal"``, ``"perturbed(0.5, 3)"``).
        model: the former name of ``robot`` (still accepted as a keyword).
    """

    def __init__(
        self,
        robot: Any = None,
        delta: float | None = None,
        *,
        kp: Any = 100.0,
        kv: Any = 20.0,
        name: str = "ct",
        model_label: str = "",
        model: Any = None,
    ) -> None:
        super().__init__(robot_argument("ComputedTorqueController", robot, model), delta, name,
                         model_label)
        self.kp = per_joint("kp (K_p)", kp, self.n)
        self.kv = per_joint("kv (K_v)", kv, self.n)

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) = rnea(q, q̇, q̈_d − K_v ė − K_p e)."""
        n = self.n
        q, v = x[:n], x[n:]
        e, ed = q - xd_k[:n], v - xd_k[n:]
        a = self.reference_acceleration(xd_k, xd_k1, qdd_k) - self.kv * ed - self.kp * e
        self._diag = {"a_cmd": a, "error": e}
        return self.robot.inverse_dynamics(q, v, a)

    def config(self) -> dict[str, Any]:
        """Gains and model."""
        return {**self._base_config(), "kind": "computed_torque", "kp": self.kp.tolist(),
                "kv": self.kv.tolist()}


class DiscreteComputedTorqueController(_ModelBased):
    """Computed torque on the discrete model of docs/src/theory.md §1: S(k+1) = r S(k) by design.

    Args:
        robot: the Robot whose rnea computes τ.
        delta: control period δ (s).
        lam: Λ > 0 with 0 < a δ λ_l < 2, scalar or (n,); None: diag(23, 25) on a two-link arm.
        r: r ∈ (0, 1), designed dynamics of S, scalar or (n,).
        a: a of q(k+1) = q + a δ q̇ (docs/src/theory.md §1, 1 by default).
        name, model_label, model: as :class:`ComputedTorqueController`.
    """

    def __init__(
        self,
        robot: Any = None,
        delta: float | None = None,
        *,
        lam: Any = None,
        r: Any = 0.091,
        a: float = 1.0,
        name: str = "dct",
        model_label: str = "",
        model: Any = None,
    ) -> None:
        super().__init__(robot_argument("DiscreteComputedTorqueController", robot, model), delta,
                         name, model_label)
        lam = two_link_default("lam (Λ)", lam, self.n, (23.0, 25.0))
        self.lam = per_joint("lam (Λ)", lam, self.n)
        self.r = per_joint("r", r, self.n, 0.0, 1.0)
        if not (np.isfinite(a) and a > 0):
            raise ConfigError(f"a (a(k)) must be > 0, got {a}")
        self.a = float(a)
        if np.any(self.a * self.delta * self.lam >= 2):
            raise ConfigError(f"need 0 < a δ λ_l < 2; got a δ Λ = "
                              f"{(self.a * self.delta * self.lam).tolist()}")

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """u(k) = rnea(q, q̇, −(h + q̇)/δ), h of docs/src/theory.md §3."""
        n, lam, d = self.n, self.lam, self.delta
        q, v = x[:n], x[n:]
        e = q - xd_k[:n]
        S = lam * e + (v - xd_k[n:])
        cx = lam * (xd_k[:n] - xd_k1[:n]) + (xd_k[n:] - xd_k1[n:])
        h = (self.a * d * lam - 1.0) * v + (1.0 - self.r) * S + cx
        a_cmd = -(h + v) / d
        self._diag = {"a_cmd": a_cmd, "error": e}
        return self.robot.inverse_dynamics(q, v, a_cmd)

    def config(self) -> dict[str, Any]:
        """Gains and model."""
        return {**self._base_config(), "kind": "discrete_computed_torque",
                "lam": self.lam.tolist(), "r": self.r.tolist(), "a": self.a}
