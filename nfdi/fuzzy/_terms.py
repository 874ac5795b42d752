"""Entries of D(q) and g(q) with their exact position gradients, for the bound search.

Built on the Robot's unchecked fast paths (``Robot.terms_unchecked``, ``Robot.coriolis_basis``,
``Robot.gravity_jacobian``); nfdi.robot stays the only module that calls Pinocchio. Callers
validate shapes first.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["entry_value_and_gradient"]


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
