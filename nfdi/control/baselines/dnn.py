"""The paper's DNN baseline: Ge–Lee–Harris RBF-network adaptive control (docs/src/theory.md §7).

Continuous-time design (Ge, Lee, Harris 1998), sampled at δ with zero-order hold:

    e = q_d − q,  r_f = ė + Λ e,  q̇_r = q̇_d + Λ e,  q̈_r = q̈_d + Λ ė
    D̂_kj(q) = θ̂_kjᵀ ξ(q),  Ĉ_kj(q, q̇) = α̂_kjᵀ ξ_c(q, q̇),  Ĝ_k(q) = β̂_kᵀ η(q)
    τ = D̂ q̈_r + Ĉ q̇_r + Ĝ + K r_f + k_s tanh(r_f / ε)            (smooth sign)
    θ̂̇_kj = Γ_D,k ξ q̈_r,j r_f,k,  α̂̇_kj = Γ_C,k ξ_c q̇_r,j r_f,k,  β̂̇_k = Γ_G,k η r_f,k

Γ_D, Γ_C, Γ_G are one scalar each in the paper; a rate per row k (per joint) is accepted too —
the gain rule's suite arms take Γ_k ∝ m_k (docs/src/theory.md §7) — and keeps the design's
Lyapunov function ½ r_fᵀ D r_f + ½ Σ_k θ̃_kᵀ Γ_k⁻¹ θ̃_k (and likewise for α̂, β̂).

The weight updates are discretized with forward Euler at δ: the torque u(k) uses the weights
Ŵ(k), then Ŵ(k+1) = Ŵ(k) + δ Ŵ̇(k). Weights start at zero (the paper: "totally unknown").
ξ and η are the same Gaussian layer over q (:class:`~nfdi.control.baselines._rbf.RBFLayer`),
ξ_c a layer over (q, q̇). No Python loop runs over elements or centres in :meth:`step`.

Defaults (:meth:`DNNController.two_link`, the shipped arm, docs/src/theory.md §8): Λ = diag(5, 5),
K = diag(60, 30) N·m·s/rad, k_s = 5 N·m, ε = 0.05 rad/s,
Γ_D = 13, Γ_C = 12, Γ_G = 25; ξ = η: 7 × 7 grid over q ∈ [−1.5, 1.5]² rad (49 centres,
width 0.5 rad); ξ_c: 5⁴ grid over q ∈ [−1.5, 1.5]², q̇ ∈ [−4, 4]² rad/s (625 centres,
widths 0.75 rad, 2 rad/s) — the range the paper's reference and initial state visit.
For larger arms :meth:`DNNController.for_box` places Latin-hypercube centres (stated count) over
the box it is given (the suite's: the reference tube of :mod:`nfdi.study.dnn_rule`).

Λ is not the DNF controller's diag(23, 25): with it this law diverges within 0.3 s on the
paper's start at δ = 20 ms *and* at 1 ms (the adaptation gain grows with ‖q̈_r‖² = ‖q̈_d + Λ ė‖²).
At δ = 20 ms the paper's Γ diverge for every Λ ∈ {5, 10, 23}, K ∈ {10, 30, 60, 120} tried
(within 0.1 s): the continuous-time design does not survive 20 ms sampling on this arm.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.control.base import Controller
from nfdi.control.baselines._params import per_joint
from nfdi.control.baselines._rbf import RBFLayer
from nfdi.errors import ConfigError, ShapeError

__all__ = ["DNN_DIAGNOSTIC_KEYS", "LAW_VERSION", "DNNController"]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
LAW_VERSION = 2

DNN_DIAGNOSTIC_KEYS = ("r_f", "u_nn", "u_fb", "u_robust", "D_hat_norm", "C_hat_norm",
                       "G_hat_norm")


class DNNController(Controller):
    """Ge–Lee–Harris RBF-network adaptive controller at period δ (docs/src/theory.md §7).

    Args:
        n: number of joints.
        delta: control period δ (s).
        layer_q: ξ = η, the Gaussian layer over q (input dimension n).
        layer_qv: ξ_c, the Gaussian layer over x = [q; q̇] (input dimension 2n).
        lam: Λ (filtered-error slope), scalar or (n,).
        K: K, feedback gain on r_f (N·m·s/rad), scalar or (n,).
        k_s: k_s, robust gain (N·m), ≥ 0, scalar or (n,).
        eps: ε of the smooth sign tanh(r_f / ε) (rad/s).
        gamma_D, gamma_C, gamma_G: Γ_D, Γ_C, Γ_G ≥ 0 (the paper: 13, 12, 25), each a scalar
            or one rate per joint (n,) (the row k of D̂, Ĉ, Ĝ it updates).
        name: label.
    """

    def __init__(
        self,
        n: int,
        delta: float,
        layer_q: RBFLayer,
        layer_qv: RBFLayer,
        *,
        lam: Any = 5.0,
        K: Any = 30.0,
        k_s: Any = 5.0,
        eps: float = 0.05,
        gamma_D: Any = 13.0,
        gamma_C: Any = 12.0,
        gamma_G: Any = 25.0,
        name: str = "dnn",
    ) -> None:
        self.n = int(n)
        self.delta = positive_period(delta, "delta (δ)")
        if layer_q.dim != self.n or layer_qv.dim != 2 * self.n:
            raise ShapeError(f"layer_q must take q ({self.n}) and layer_qv x ({2 * self.n}); "
                             f"got dims {layer_q.dim}, {layer_qv.dim}")
        self.layer_q, self.layer_qv = layer_q, layer_qv
        self.lam = per_joint("lam (Λ)", lam, self.n)
        self.K = per_joint("K", K, self.n)
        self.k_s = per_joint("k_s", k_s, self.n, lo=-np.inf)
        if np.any(self.k_s < 0):
            raise ConfigError(f"k_s must be ≥ 0, got {self.k_s.tolist()}")
        if not (np.isfinite(eps) and eps > 0):
            raise ConfigError(f"eps (ε of the smooth sign) must be > 0, got {eps}")
        self.eps = float(eps)
        self.gamma_D = _rate("gamma_D", gamma_D, self.n)  # Γ_D
        self.gamma_C = _rate("gamma_C", gamma_C, self.n)  # Γ_C
        self.gamma_G = _rate("gamma_G", gamma_G, self.n)  # Γ_G
        self.name = name
        self.reset(np.zeros(2 * self.n), np.zeros(2 * self.n))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def for_box(
        cls,
        delta: float,
        q_lower: Any,
        q_upper: Any,
        v_lower: Any,
        v_upper: Any,
        *,
        grid_q: int = 7,
        grid_qv: int = 5,
        lhs_count: int = 512,
        lhs_seed: int = 0,
        max_grid: int = 5000,
        lhs_widths: str = "spacing",
        **kwargs: Any,
    ) -> DNNController:
        """Centres over the state box: a grid when it has ≤ ``max_grid`` centres, else LHS.

        ξ(q) gets ``grid_q``ⁿ grid centres (or ``lhs_count`` Latin-hypercube ones), ξ_c(q, q̇)
        ``grid_qv``²ⁿ (or ``lhs_count``). For the two-link arm: 49 and 625 grid centres; for a
        6- or 7-joint arm both layers are Latin-hypercube samples of ``lhs_count`` centres,
        their widths the spacing side / N^{1/d} (``lhs_widths="spacing"``) or that spacing
        stretched until every point of the box lies within one width of a centre
        (``"cover"``: :meth:`RBFLayer.covering`, the gain rule's).
        """
        if lhs_widths not in ("spacing", "cover"):
            raise ConfigError(f"lhs_widths must be 'spacing' or 'cover', got {lhs_widths!r}")
        lhs = RBFLayer.covering if lhs_widths == "cover" else RBFLayer.latin_hypercube
        ql, qu = np.asarray(q_lower, float), np.asarray(q_upper, float)
        vl, vu = np.asarray(v_lower, float), np.asarray(v_upper, float)
        n = ql.size
        xl, xu = np.concatenate([ql, vl]), np.concatenate([qu, vu])
        lq = (RBFLayer.grid(ql, qu, grid_q) if grid_q**n <= max_grid
              else lhs(ql, qu, lhs_count, lhs_seed))
        lqv = (RBFLayer.grid(xl, xu, grid_qv) if grid_qv ** (2 * n) <= max_grid
               else lhs(xl, xu, lhs_count, lhs_seed + 1))
        return cls(n, delta, lq, lqv, **kwargs)

    @classmethod
    def two_link(cls, delta: float = 0.02, **kwargs: Any) -> DNNController:
        """The defaults for the shipped arm on the paper's experiments (module docstring)."""
        kwargs.setdefault("K", (60.0, 30.0))
        return cls.for_box(delta, [-1.5, -1.5], [1.5, 1.5], [-4.0, -4.0], [4.0, 4.0],
                           grid_q=7, grid_qv=5, **kwargs)

    # ------------------------------------------------------------------ interface
    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """Zero weights (θ̂ = α̂ = β̂ = 0)."""
        n = self.n
        self.theta = np.zeros((n, n, self.layer_q.size))  # θ̂_kj
        self.alpha = np.zeros((n, n, self.layer_qv.size))  # α̂_kj
        self.beta = np.zeros((n, self.layer_q.size))  # β̂_k
        z = np.zeros(n)
        self._diag = {"r_f": z, "u_nn": z, "u_fb": z, "u_robust": z, "D_hat_norm": 0.0,
                      "C_hat_norm": 0.0, "G_hat_norm": 0.0}

    def law(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
            qdd_k: np.ndarray | None) -> np.ndarray:
        """τ(k) with the weights Ŵ(k), then the forward-Euler update Ŵ(k+1).

        docs/src/theory.md §7.
        """
        n, lam = self.n, self.lam
        x = np.asarray(x, dtype=float)
        q, v = x[:n], x[n:]
        qdd = self.reference_acceleration(xd_k, xd_k1, qdd_k)
        e = xd_k[:n] - q  # e = q_d − q
        ed = xd_k[n:] - v
        r = ed + lam * e  # r_f
        v_r = xd_k[n:] + lam * e  # q̇_r
        a_r = qdd + lam * ed  # q̈_r
        xi = self.layer_q(q)  # ξ(q) = η(q)
        xc = self.layer_qv(x)  # ξ_c(q, q̇)
        D_hat = self.theta @ xi
        C_hat = self.alpha @ xc
        G_hat = self.beta @ xi
        u_nn = D_hat @ a_r + C_hat @ v_r + G_hat
        u_fb = self.K * r
        u_rob = self.k_s * np.tanh(r / self.eps)
        u = u_nn + u_fb + u_rob
        d = self.delta
        self.theta += _by_row(d * self.gamma_D, 3) * np.multiply.outer(np.outer(r, a_r), xi)
        self.alpha += _by_row(d * self.gamma_C, 3) * np.multiply.outer(np.outer(r, v_r), xc)
        self.beta += _by_row(d * self.gamma_G, 2) * np.outer(r, xi)
        self._diag = {"r_f": r, "u_nn": u_nn, "u_fb": u_fb, "u_robust": u_rob,
                      "D_hat_norm": float(np.sqrt(np.sum(D_hat * D_hat))),
                      "C_hat_norm": float(np.sqrt(np.sum(C_hat * C_hat))),
                      "G_hat_norm": float(np.sqrt(G_hat @ G_hat))}
        return u

    def diagnostics(self) -> dict[str, Any]:
        """r_f, u_nn = D̂ q̈_r + Ĉ q̇_r + Ĝ, u_fb = K r_f, u_robust, ‖D̂‖_F, ‖Ĉ‖_F, ‖Ĝ‖."""
        return dict(self._diag)

    def config(self) -> dict[str, Any]:
        """Gains, learning rates and RBF layers."""
        return {
            "name": self.name, "kind": "dnn", "delta": self.delta,
            "lam": self.lam.tolist(), "K": self.K.tolist(), "k_s": self.k_s.tolist(),
            "eps": self.eps, "gamma_D": _json_rate(self.gamma_D),
            "gamma_C": _json_rate(self.gamma_C), "gamma_G": _json_rate(self.gamma_G),
            "layer_q": self.layer_q.to_json(),
            "layer_qv": self.layer_qv.to_json(), "weight_init": "zero",
            "discretization": "forward Euler at delta, ZOH torque",
        }


def _rate(label: str, value: Any, n: int) -> float | np.ndarray:
    """A learning rate ≥ 0: a float when scalar (the paper's), else one per joint (n,)."""
    if np.ndim(value) == 0:
        g = float(value)
        if not (np.isfinite(g) and g >= 0):
            raise ConfigError(f"{label} must be finite and ≥ 0, got {value}")
        return g
    g = per_joint(label, value, n, lo=-np.inf)
    if np.any(g < 0):
        raise ConfigError(f"{label} must be ≥ 0 on every joint, got {g.tolist()}")
    return g


def _by_row(rate: float | np.ndarray, ndim: int) -> float | np.ndarray:
    """δ Γ shaped to scale row k of a weight array of ``ndim`` axes (a scalar stays one)."""
    if np.ndim(rate) == 0:
        return rate
    return np.reshape(rate, (-1,) + (1,) * (ndim - 1))


def _json_rate(rate: float | np.ndarray) -> float | list[float]:
    return rate if np.ndim(rate) == 0 else rate.tolist()
