"""When a closed-loop run has diverged (docs/src/architecture.md, nfdi.sim).

After each period the state must be finite and |q̇_l| ≤ :data:`DIVERGENCE_FACTOR` · v̄_l, with
v̄_l the URDF velocity limit where given and max(1, max_t |q̇_d,l(t)|) rad/s where not
(:func:`speed_bounds`); otherwise :mod:`nfdi.sim.closed_loop` stops the run with a
:class:`~nfdi.errors.DivergenceError` whose message :func:`divergence_message` writes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["DIVERGENCE_FACTOR", "divergence_message", "speed_bounds"]

#: Speeds above this multiple of the velocity bound count as divergence.
DIVERGENCE_FACTOR = 10.0


def speed_bounds(plant: Any, qd_d: np.ndarray) -> np.ndarray:
    """Divergence thresholds (n,): 10 × (URDF velocity limit, or max(1, max|q̇_d|) if none)."""
    ref_speed = np.maximum(1.0, np.max(np.abs(qd_d), axis=0))
    given = np.asarray(plant.velocity_given, dtype=bool) & np.isfinite(plant.velocity_limit)
    return DIVERGENCE_FACTOR * np.where(given, plant.velocity_limit, ref_speed)


def divergence_message(joint_names: Any, t: float, i: int, q: np.ndarray, v: np.ndarray,
                       vmax: np.ndarray) -> str:
    """Why state i (at time t) ended the run: a non-finite state, or the fastest joint
    relative to its bound."""
    names = list(joint_names)
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        return (f"closed loop diverged at t = {t:.3f} s (step {i}): "
                f"non-finite state q = {q.tolist()}, q̇ = {v.tolist()}")
    l = int(np.argmax(np.abs(v) / vmax))
    return (f"closed loop diverged at t = {t:.3f} s (step {i}): joint {names[l]!r} "
            f"speed |q̇| = {abs(v[l]):.4g} exceeds {vmax[l]:.4g} rad/s "
            f"({DIVERGENCE_FACTOR:g} × its velocity bound)")
