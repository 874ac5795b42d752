"""How the DNF controller's arrays are laid out (docs/src/theory.md §5, eq. (22)).

- The paper's order: Ŵ = [ΔM̂_1 … ΔM̂_m, ΔÂ_1 … ΔÂ_m, Δb̂_1 … Δb̂_m] (n, (3n+1) m) and
  Y = [θ ⊗ h̄; θ ⊗ x; θ] (:func:`regressor_vector`), what users read and write
  (``DNFController.weights``, ``set_weights``, ``W0``).
- The internal order of :class:`~nfdi.control.dnf.DNFController`: per rule i the block
  [ΔM̂_i | ΔÂ_i | Δb̂_i] (n, 3n+1), stacked as (n (3n+1), m) so that one matvec with θ blends
  every rule (:func:`internal_weights`).
- The law's linear part: one constant matrix L (:func:`linear_map`) gives, from
  ξ = [x; x̂; x_d(k); x_d(k+1); 1], every vector of a step that is linear in ξ, and
  :func:`step_buffers` are the views of L ξ the step reads.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "internal_weights",
    "linear_map",
    "per_rule_from_paper_layout",
    "regressor_vector",
    "step_buffers",
    "weights_to_paper_layout",
]


def regressor_vector(theta: np.ndarray, h_bar: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Y = [θ ⊗ h̄; θ ⊗ x; θ] ∈ R^{(3n+1) m} in the paper's order.

    docs/src/theory.md §5, eq. (22).
    """
    theta = np.asarray(theta, dtype=float)
    return np.concatenate([np.outer(theta, h_bar).ravel(), np.outer(theta, x).ravel(), theta])


def weights_to_paper_layout(per_rule: np.ndarray) -> np.ndarray:
    """(m, n, 3n+1) per-rule blocks [ΔM_i | ΔA_i | Δb_i] → Ŵ (n, (3n+1) m) of eq. (22)."""
    m, n, _ = per_rule.shape
    wm = per_rule[:, :, :n].transpose(1, 0, 2).reshape(n, m * n)
    wa = per_rule[:, :, n : 3 * n].transpose(1, 0, 2).reshape(n, 2 * n * m)
    wb = per_rule[:, :, 3 * n].T
    return np.concatenate([wm, wa, wb], axis=1)


def per_rule_from_paper_layout(w: np.ndarray, m: int, n: int) -> np.ndarray:
    """Ŵ (n, (3n+1) m) of eq. (22) → (m, n, 3n+1) per-rule blocks [ΔM_i | ΔA_i | Δb_i]."""
    out = np.empty((m, n, 3 * n + 1))
    out[:, :, :n] = w[:, : m * n].reshape(n, m, n).transpose(1, 0, 2)
    out[:, :, n : 3 * n] = w[:, m * n : 3 * m * n].reshape(n, m, 2 * n).transpose(1, 0, 2)
    out[:, :, 3 * n] = w[:, 3 * m * n :].T
    return out


def internal_weights(w: np.ndarray, m: int, n: int) -> np.ndarray:
    """Ŵ in the paper's layout (n, (3n+1) m) → the controller's (n (3n+1), m) stack."""
    per_rule = per_rule_from_paper_layout(w, m, n)
    return per_rule.transpose(1, 2, 0).reshape(n * (3 * n + 1), m)


def linear_map(n: int, lam, r, r0, a, eta, delta) -> np.ndarray:
    """L ξ = [φ̂; ψ; φ; S_e; S_0; S; x̂(k+1); q̂ − q_d; η r S_e; r S_e], ξ = [x; x̂; x_d; x_d⁺; 1]."""
    two, width = 2 * n, 8 * n + 1
    eye = np.eye(two)

    def sel(block: int) -> np.ndarray:  # 2n × width selector of x, x̂, x_d(k), x_d(k+1)
        out = np.zeros((two, width))
        out[:, block * two : (block + 1) * two] = eye
        return out

    X, Xh, Xd, Xd1 = sel(0), sel(1), sel(2), sel(3)
    one = np.zeros((1, width))
    one[0, -1] = 1.0
    zero = np.zeros((1, width))
    Cm = np.hstack([np.diag(lam), np.eye(n)])  # metric C = [Λ, I]
    Q, V = np.hstack([np.eye(n), np.zeros((n, n))]), np.hstack([np.zeros((n, n)), np.eye(n)])
    ald = np.diag(a * lam * delta - 1.0)  # a Λ δ − I
    Se, S0, S = Cm @ (X - Xh), Cm @ (Xh - Xd), Cm @ (X - Xd)
    Cdd = Cm @ (Xd - Xd1)
    h_hat = ald @ V @ Xh + np.diag(1.0 - r0) @ S0 + Cdd
    v = ald @ V @ (X - Xh) + np.diag(1.0 - r) @ Se
    h_bar = ald @ V @ X + np.diag(1.0 - r) @ S + Cdd + np.diag(r - r0) @ S0
    q_next = Q @ Xh + np.diag(a * delta) @ V @ Xh
    qd_next = np.diag(r0) @ S0 - np.diag(lam) @ (q_next - Q @ Xd1) + V @ Xd1
    blocks = [h_hat, Xh, one, v, X - Xh, zero, h_bar, X, one, Se, S0, S, q_next, qd_next]
    blocks += [Q @ (Xh - Xd), np.diag(eta * r) @ Se, np.diag(r) @ Se]
    return np.vstack(blocks)


def step_buffers(n: int, rows: int) -> tuple[np.ndarray, ...]:
    """Output arrays of one step and their views, for L with ``rows`` rows (a controller holds
    three sets: a step reads the last one's).

    (lin, Φ₃ᵀ, φ, φ as a row, η r S_e, r S_e, x̂(k+1), B, B as (2n, K), R, R[:, 2]).
    """
    K = 3 * n + 1
    lin = np.empty(rows)
    o = 3 * K + 6 * n
    phi = lin[2 * K : 3 * K]
    B = np.empty(2 * n * K)
    R = np.empty((2 * n, 3))
    return (
        lin, lin[: 3 * K].reshape(3, K).T, phi, phi.reshape(1, K), lin[o : o + n],
        lin[o + n : o + 2 * n], lin[3 * K + 3 * n : 3 * K + 5 * n], B,
        B.reshape(2 * n, K), R, R[:, 2],
    )  # fmt: skip
