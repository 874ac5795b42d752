"""D(q), C(q, q̇), g(q) of a Robot at one state (hot path) and at many states (THEORY.md §0).

Thin delegations to the Robot's unchecked fast paths (``Robot.terms_unchecked``,
``Robot.coriolis_basis``, ``Robot.sample_terms``; nfdi.robot stays the only module that calls
Pinocchio): the checked ``Robot.inertia/coriolis/gravity`` cost ~15 µs for ``inertia`` alone
(it symmetrises a copy), too much for a premise evaluation at every control step. Callers
validate shapes first.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["coriolis_basis", "entry_value_and_gradient", "sample_terms", "terms_at"]


def terms_at(robot: Any, q: np.ndarray, v: np.ndarray, need_d: bool, need_c: bool,
             need_g: bool) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    """(D upper triangle valid, C, g) at one state; entries not needed are None.

    The returned arrays are Pinocchio's buffers (valid until the next call on the same data).
    """
    return robot.terms_unchecked(q, v, need_d, need_c, need_g)


def coriolis_basis(robot: Any, q: np.ndarray) -> np.ndarray:
    """(n, n, n) array B with B[k] = C(q, e_k), so C(q, q̇) = Σ_k q̇_k B[k] (C is linear in q̇)."""
    return robot.coriolis_basis(q)


def sample_terms(robot: Any, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                       np.ndarray]:
    """D, C, g and the Coriolis basis at every row of X = [q; q̇] (N, 2n) (Robot.sample_terms)."""
    return robot.sample_terms(X)


def entry_value_and_gradient(robot: Any, group: str, a: int, b: int, q: np.ndarray
                             ) -> tuple[float, np.ndarray]:
    """A position entry D_ab(q) or g_a(q) and its exact gradient ∂/∂q (n,).

    ∂D/∂q_k = C(q, e_k) + C(q, e_k)ᵀ (Ḋ = C + Cᵀ for Pinocchio's C); ∂g/∂q from Pinocchio's
    gravity derivatives.
    """
    q = np.ascontiguousarray(q, dtype=float)
    if group == "D":
        D, _, _ = robot.terms_unchecked(q, q, True, False, False)
        value = float(D[min(a, b), max(a, b)])
        B = robot.coriolis_basis(q)
        return value, B[:, a, b] + B[:, b, a]
    if group == "g":
        _, _, g = robot.terms_unchecked(q, q, False, False, True)
        return float(g[a]), robot.gravity_jacobian(q)[a]
    raise ValueError(f"group {group!r} has no position gradient")
