"""What the DNF controller reports: the last step's terms, its weights and its settings.

:class:`DNFReadouts` holds the read-outs of :class:`~nfdi.control.dnf.DNFController` (its
base class): ``diagnostics()`` — the terms of the last step (docs/src/theory.md §4–§6),
recomputed from what the step kept (its buffers, θ's premises, the adaptive state) only when
asked, so that the step stores nothing extra —, the DNF state, Ŵ and Y in the paper's layout,
p, h and ``config()``. They read the law's state and never change it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.control.dnf_layout import regressor_vector, weights_to_paper_layout

if TYPE_CHECKING:  # annotations only
    from nfdi.control.dnf_record import DNFRecord

__all__ = ["DIAGNOSTIC_KEYS", "DNFReadouts"]

DIAGNOSTIC_KEYS = (
    "u_I",
    "u_Ic",
    "u_Ia",
    "u_p",
    "u_n",
    "W_norm",
    "p",
    "h",
    "sector_hit",
    "premise_clipped",
    "S",
    "S0",
    "Se",
    "x_hat",
    "learning_frozen",
    "sector",
    "dnf_error",
    "outside_box",
)


class DNFReadouts:
    """The read-outs of the DNF controller (a base class of
    :class:`~nfdi.control.dnf.DNFController`, whose state they read)."""

    def diagnostics(self) -> dict[str, Any]:
        """Last step's terms (fixed keys, :data:`DIAGNOSTIC_KEYS`; shapes constant).

        u_I, u_Ic, u_Ia, u_p, u_n, S, S0, Se, sector (A_l), dnf_error (q̂ − q_d): (n,);
        x_hat (x̂(k), 2n); W_norm (‖Ŵ(k)‖_F, the weights u(k) used), p (weight bound),
        h (VSC gain): float; sector_hit (any |s_e,l| > A_l), learning_frozen: bool;
        premise_clipped (premises outside [z_min, z_max]): int; outside_box (steps of this run
        whose x lay outside the model's state box; the first one is warned about): int.
        """
        n, K = self.n, self.K
        last = self._last
        if last is None:
            zeros = np.zeros(n)
            out = {key: zeros.copy() for key in DIAGNOSTIC_KEYS}
            out.update(
                W_norm=self._weight_norm(), p=self._p, h=self._h,
                sector_hit=False, premise_clipped=0, x_hat=self._x_hat.copy(),
                learning_frozen=False, outside_box=self._outside,
            )  # fmt: skip
            return out
        R, lin, z, x_hat, u_n, p, h, hit, scale, frozen, W_norm, ws = last
        neg = -R  # columns against φ̂, ψ, φ; rows prior part, weight part (times ws)
        neg[n:] *= ws
        u_Ic, u_Ia = neg[:n, 0], neg[n:, 0]
        o = 3 * K
        block = lin[o : o + 6 * n].copy()  # S_e, S_0, S, x̂(k+1), q̂ − q_d
        if W_norm is None:
            W_norm = self._weight_norm()
        clipped = 0
        if self._zlo is not None:
            clipped = int(np.count_nonzero((z < self._zlo) | (z > self._zhi)))
        return {
            "u_I": u_Ic + u_Ia,
            "u_Ic": u_Ic,
            "u_Ia": u_Ia,
            "u_p": neg[:n, 1] + neg[n:, 1],
            "u_n": np.array(u_n, dtype=float),
            "W_norm": W_norm,
            "p": p,
            "h": h,
            "sector_hit": hit,
            "premise_clipped": clipped,
            "S": block[2 * n : 3 * n],
            "S0": block[n : 2 * n],
            "Se": block[:n],
            "x_hat": np.array(x_hat),
            "learning_frozen": frozen,
            "sector": self._inv_r * scale,
            "dnf_error": block[5 * n : 6 * n],
            "outside_box": self._outside,
        }

    def diagnostics_record(self, rows: int) -> DNFRecord | None:
        """A record of the diagnostics of ``rows`` steps, kept from the values each step
        already holds (:mod:`nfdi.control.dnf_record`: the same arrays as stacking
        ``diagnostics()`` after every step, at a fraction of its cost); None for a subclass
        whose ``diagnostics()`` is its own (the loop then stacks that)."""
        if type(self).diagnostics is not DNFReadouts.diagnostics:
            return None
        from nfdi.control.dnf_record import DNFRecord

        return DNFRecord(self, rows)

    @property
    def dnf_state(self) -> np.ndarray:
        """x̂ = [q̂; q̂̇] for the next step (a copy)."""
        return np.array(self._x_hat)

    @property
    def dnf_error(self) -> np.ndarray:
        """q̂(k) − q_d(k) of the last step: the DNF state's own tracking error.

        docs/src/theory.md §4.
        """
        return self.diagnostics()["dnf_error"]

    @property
    def weights(self) -> np.ndarray:
        """Ŵ (n, (3n+1) m) in the paper's column order (eq. (22)), a copy."""
        W = self._wscale * self._W
        if self._W0 is not None:
            W += self._W0
        return weights_to_paper_layout(W.reshape(self.n, self.K, self.m).transpose(2, 0, 1))

    @property
    def prior_blocks(self) -> np.ndarray:
        """The priors as per-rule blocks [M_i^0 | A_i^0 | b_i^0] (m, n, 3n+1) (a copy)."""
        return self._PW[: self._nk].reshape(self.n, self.K, self.m).transpose(2, 0, 1).copy()

    @property
    def prior_weight(self) -> np.ndarray | None:
        """W_0 (n, (3n+1) m) in the paper's column order (eq. (22)), None when 0 (a copy)."""
        if self._W0 is None:
            return None
        return weights_to_paper_layout(self._W0.reshape(self.n, self.K, self.m).transpose(2, 0, 1))

    @property
    def regressor(self) -> np.ndarray:
        """Y(k) of the last step in the paper's order (eq. (22))."""
        if self._phi_prev is None:
            return np.zeros(self.nr)
        n, phi = self.n, self._phi_prev
        return regressor_vector(self._theta_prev, phi[:n], phi[n : 3 * n])

    def blended_model(self, x: np.ndarray, *, learned: bool = True
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M̂, Â, b̂) = Σ_i θ_i(z(x)) (M_i^0 + ΔM̂_i, A_i^0 + ΔÂ_i, b_i^0 + Δb̂_i) at x = [q; q̇]:
        the controller's rule model (docs/src/theory.md §1–§2; the premises on its nominal
        robot); the priors alone when ``learned`` is False. Fresh (n, n), (n, 2n), (n,)."""
        n, K, nk = self.n, self.K, self._nk
        model = self.model
        theta = np.asarray(model.rules.firing_strengths(model.premise_values(x)), dtype=float)
        B = self._PW.dot(theta)
        P = B[:nk].reshape(n, K)
        if learned:
            Wb = self._wscale * B[nk:]
            if self._W0 is not None:
                Wb = Wb + self._W0.dot(theta)
            P = P + Wb.reshape(n, K)
        return P[:, :n].copy(), P[:, n:3 * n].copy(), P[:, 3 * n].copy()

    @property
    def weight_bound(self) -> float:
        """Current p (weight bound of eq. (24))."""
        return self._p

    @property
    def vsc_gain(self) -> float:
        """Current h (G = h I of eq. (23))."""
        return self._h

    def config(self) -> dict[str, Any]:
        """All gains, choices and resolved per-joint values (JSON-serialisable)."""
        res = self.resolved
        w0 = None if self._W0 is None else float(math.sqrt(np.vdot(self._W0, self._W0)))
        return {
            "name": self.name,
            "kind": "dnf",
            "delta": self.delta,
            "n": self.n,
            "n_rules": self.m,
            "n_premises": int(getattr(self.model, "n_premises", -1)),
            "n_weights": self.n * self.nr,
            "gains": self.gains.to_dict(),
            "resolved": {
                "lam": res.lam.tolist(),
                "r0": res.r0.tolist(),
                "r": res.r.tolist(),
                "eta": res.eta.tolist(),
                "a": res.a.tolist(),
                "alpha_M": res.alpha_M,
            },
            "W0_norm": w0,
        }
