"""The DNF state after a clipped step: its model's response to the torque it did not get.

Beyond the paper (docs/src/theory.md §9.3). The
paper's DNF state moves by its assigned dynamics, S_0(k+1) = r_0 S_0(k) (§4, eq. (15)),
whatever torque reached the arm; after a step whose torque u_c the actuators clipped to u,
the deflection S_e = C (x − x̂) then measures the clip, not model error. With
``DNFGains.after_clip = "realign"`` the DNF state instead moves by its own model's one-step
response to the torque actually applied: the DNF system's inversion (§4) with the missing
torque u − u_c gives M̂ (S_0(k+1) − r_0 S_0(k)) = u − u_c, and since q̂(k+1) = q̂ + a δ q̂̇
does not depend on u,

    q̂̇(k+1) ← q̂̇(k+1) + M̂⁻¹ (u − u_c),   M̂ = Σ_i θ_i M̂_i = Σ_i θ_i (M_i^0 + ΔM̂_i).

It reads the controller's priors and learned weights only — never the plant — and neither
resets x̂ ← x (that zeroes S_e and stops learning) nor moves q̂.
"""

from __future__ import annotations

import numpy as np

__all__ = ["realigned_state"]


def realigned_state(x_next: np.ndarray, M_hat: np.ndarray,
                    missing: np.ndarray) -> np.ndarray | None:
    """x̂(k+1) + [0; M̂⁻¹ (u − u_c)] (a new array), or None where M̂'s symmetric part is not
    positive definite (indefinite blended priors) or the solve is not finite.

    Args:
        x_next: the assigned x̂(k+1) = [q̂; q̂̇] (2n,).
        M_hat: the blended M̂ = Σθ_i M̂_i of step k (n, n), M = D / δ of theory.md §1.
        missing: u − u_c, the applied minus the commanded torque (n,).
    """
    n = M_hat.shape[0]
    try:
        np.linalg.cholesky(0.5 * (M_hat + M_hat.T))
        dv = np.linalg.solve(M_hat, missing)
    except np.linalg.LinAlgError:
        return None
    if not np.isfinite(dv).all():
        return None
    out = np.array(x_next, dtype=float)
    out[n:] += dv
    return out
