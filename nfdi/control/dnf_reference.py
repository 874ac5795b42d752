"""The DNF control law in its plain form, term by term as docs/src/theory.md §3–§6 writes it.

:class:`ReferenceDNF` is the readable statement of the law that the fast
:class:`~nfdi.control.dnf.DNFController` is tested against (to round-off): explicit sums over
the rules, Ŵ in the paper's layout (eq. (22)), the regressor Y built as the paper builds it.
It is slow (a Python loop over the m rules) and not meant for simulation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nfdi.control.dnf import regressor_vector
from nfdi.control.gains import DNFGains

if TYPE_CHECKING:  # annotations only
    from nfdi.fuzzy.model import SectorModel
    from nfdi.fuzzy.rules import RuleBase

__all__ = ["ReferenceDNF"]


class ReferenceDNF:
    """The DNF law of theory.md §3–§6 in plain numpy (the fast path's oracle).

    Args:
        model: the sector model (premise values, firing strengths, δ, α_M estimate).
        priors: RuleBase with the priors M_i^0, A_i^0, b_i^0.
        gains: the :class:`DNFGains`.
        W_start: Ŵ(0) (n, (3n+1) m) in the paper's layout; default W_0 (or 0).
        W0: the prior weight W_0 of the leak σ (W_0 − Ŵ); 0 if None.
    """

    def __init__(self, model: SectorModel, priors: RuleBase, gains: DNFGains, *,
                 W_start: np.ndarray | None = None, W0: np.ndarray | None = None) -> None:
        self.model, self.gains = model, gains
        self.n, self.m, self.delta = model.n, model.n_rules, model.delta
        self.res = gains.resolve(self.n, self.delta, model.alpha_M_estimate
                                 if isinstance(gains.alpha_M, str) else None,
                                 alpha_M_joints=getattr(model, "alpha_M_joints", None))
        self.M0, self.A0, self.b0 = np.array(priors.M), np.array(priors.A), np.array(priors.b)
        nr = (3 * self.n + 1) * self.m
        self.W0 = np.zeros((self.n, nr)) if W0 is None else np.array(W0, dtype=float)
        self.W = self.W0.copy() if W_start is None else np.array(W_start, dtype=float)
        self.p, self.h = gains.p_start, gains.h_start
        self.Y_prev: np.ndarray | None = None
        self.saturated = False
        self.x_hat: np.ndarray | None = None
        self._last: tuple[np.ndarray, np.ndarray] | None = None  # θ(k), u_c(k)

    def reset(self, x0: np.ndarray) -> None:
        """x̂(0) = x(0)."""
        self.x_hat = np.array(x0, dtype=float)

    def _rule_weights(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ΔM̂_i, ΔÂ_i, Δb̂_i) from Ŵ = [ΔM̂_1 … ΔM̂_m, ΔÂ_1 … ΔÂ_m, Δb̂_1 … Δb̂_m] (22)."""
        n, m, W = self.n, self.m, self.W
        return (W[:, i * n:(i + 1) * n], W[:, m * n + 2 * n * i: m * n + 2 * n * (i + 1)],
                W[:, 3 * m * n + i])

    def _learn(self, Se: np.ndarray, Y: np.ndarray) -> None:
        """Ŵ ← Ŵ + η r S_e Yᵀ [/(1 + ‖Y‖²)] + σ (W_0 − Ŵ) (25)."""
        g, res = self.gains, self.res
        step = np.outer(res.eta * res.r * Se, Y)
        if g.learning_law == "normalized":
            step /= 1.0 + Y @ Y
        self.W = self.W + step + g.sigma * (self.W0 - self.W)

    def step(self, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray) -> np.ndarray:
        """u(k) = u_Ic + u_Ia + u_p + u_n (17); then Ŵ and x̂ move on."""
        n, g, res, delta = self.n, self.gains, self.res, self.delta
        lam, r, r0, a = res.lam, res.r, res.r0, res.a
        x, x_hat = np.asarray(x, dtype=float), self.x_hat

        def metric(y: np.ndarray) -> np.ndarray:  # C y with C = [Λ, I]
            return lam * y[:n] + y[n:]

        S, S0 = metric(x - xd_k), metric(x_hat - xd_k)  # (5), (12)
        x_t = x - x_hat
        Se = metric(x_t)  # (18)
        Cdd = metric(xd_k - xd_k1)
        ald = a * lam * delta - 1.0  # a Λ δ − I (diagonal)
        h = ald * x[n:] + (1.0 - r) * S + Cdd  # (8)
        h_hat = ald * x_hat[n:] + (1.0 - r0) * S0 + Cdd  # (14)
        h_bar = h + (r - r0) * S0
        z = self.model.premise_values(x if g.theta_source == "measured" else x_hat)
        theta = self.model.rules.firing_strengths(z)
        frozen = self.saturated and g.anti_windup
        learning = g.learning_law != "off" and not frozen
        if learning and g.learning_regressor == "previous" and self.Y_prev is not None:
            self._learn(Se, self.Y_prev)

        u_Ic, u_Ia, u_p = np.zeros(n), np.zeros(n), np.zeros(n)  # (16), (20)
        v = ald * x_t[n:] + (1.0 - r) * Se
        for i in range(self.m):
            dM, dA, db = self._rule_weights(i)
            M0, A0, b0 = self.M0[i], self.A0[i], self.b0[i]
            u_Ic -= theta[i] * (M0 @ h_hat + A0 @ x_hat + b0)
            u_Ia -= theta[i] * (dM @ h_hat + dA @ x_hat + db)
            u_p -= theta[i] * ((M0 + dM) @ v + (A0 + dA) @ x_t)

        Y = regressor_vector(theta, h_bar, x)  # (22)
        p_a = float(np.abs(Y).sum())  # (23)
        gl = self.h  # G = h I
        den = 2.0 * r * ((gl - self.p) if g.sector_denominator == "derived" else gl)
        A_l = res.alpha_M * (self.p + gl) ** 2 * p_a / den  # (24)
        s = Se / A_l
        hit = bool(np.any(np.abs(s) > 1.0))
        u_n = -p_a * gl * np.clip(s, -1.0, 1.0) if g.use_un else np.zeros(n)
        u = u_Ic + u_Ia + u_p + u_n  # (17)

        if g.vsc_adaptation == "adaptive":
            if hit:
                self.p = min(self.p / g.alpha0, g.weight_bound_max)
                self.h = min(self.h / g.alpha0, g.vsc_gain_max)
            else:
                self.p = max(self.p * g.alpha0, g.weight_bound_min)
                self.h = max(self.h * g.alpha0, g.vsc_gain_min)
        if learning and g.learning_regressor == "current":
            self._learn(Se, Y)
        self.Y_prev = Y

        q_next = x_hat[:n] + a * delta * x_hat[n:]  # DNF state (§4)
        qd_next = r0 * S0 - lam * (q_next - xd_k1[:n]) + xd_k1[n:]
        self.x_hat = np.concatenate([q_next, qd_next])
        self._last = (theta, u, self.W.copy())
        return u

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """After a clipped step with ``after_clip="realign"``: q̂̇(k+1) += M̂⁻¹ (u − u_c) with
        M̂ = Σθ_i (M_i^0 + ΔM̂_i) of step k, skipped where M̂'s symmetric part is not positive
        definite (nfdi.control.dnf_realign)."""
        self.saturated = bool(saturated)
        if not (saturated and self.gains.after_clip == "realign" and self._last is not None):
            return
        theta, u_c, W = self._last
        n, W_now = self.n, self.W
        self.W = W  # the weights of step k
        M_hat = sum(theta[i] * (self.M0[i] + self._rule_weights(i)[0]) for i in range(self.m))
        self.W = W_now
        try:
            np.linalg.cholesky(0.5 * (M_hat + M_hat.T))
        except np.linalg.LinAlgError:
            return
        self.x_hat = self.x_hat.copy()
        self.x_hat[n:] += np.linalg.solve(M_hat, np.asarray(u, dtype=float) - u_c)
