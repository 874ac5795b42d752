"""Premise bounds z^min, z^max that hold over the whole state box (docs/src/theory.md §2).

* position premises (D, g entries): the sampled range, then each extreme polished by a bounded
  local search over q (L-BFGS-B from the best sample) — samples alone miss the true extremes
  by a few % of the range on 7-DOF arms;
* velocity-linear premises (C entries, z = w(q)·q̇): per q the exact extremes over the
  velocity box, Σ_k max/min(w_k v_k^lo, w_k v_k^hi) (asymmetric boxes included), streamed over
  chunks of samples and maximised over the sampled q, then polished over q with the velocity
  at that sample's extreme corner (exact gradients from RNEA derivatives);
* other premises (user callables): sampled range including velocity-corner states.

Finally every interval is widened on both sides by ``margin`` × its width.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import minimize

from nfdi.errors import ExtractionError
from nfdi.fuzzy._terms import entry_value_and_gradient
from nfdi.fuzzy.box import StateBox
from nfdi.fuzzy.premises import POSITION, STATE, VELOCITY_LINEAR, EntryPremises, PremiseSet

__all__ = ["min_inertia_eigenvalue", "premise_bounds", "velocity_extremes"]


def velocity_extremes(w: np.ndarray, box: StateBox) -> tuple[np.ndarray, np.ndarray]:
    """min and max of w·q̇ over the velocity box for w (N, n, k) -> ((N, k), (N, k)).

    Σ_k max/min(w_k v_k^lo, w_k v_k^hi) = w·v^mid ± |w|·v^rad (v^mid, v^rad the centre and
    half-width of the box): exact for a linear function on a box, two matrix products.
    """
    mid = 0.5 * (box.v_lower + box.v_upper)
    rad = 0.5 * (box.v_upper - box.v_lower)
    centre, spread = mid @ w, rad @ np.abs(w)
    return centre - spread, centre + spread


def _polish(fun: Any, q0: np.ndarray, box: StateBox, maxiter: int, jac: bool) -> float:
    """max of fun over the position box by L-BFGS-B from q0 (returns the best value seen).

    With ``jac``, fun returns (value, gradient); otherwise the gradient is by differences.
    """
    def value(q: np.ndarray) -> float:
        return fun(q)[0] if jac else fun(q)

    def neg(q: np.ndarray) -> Any:
        if jac:
            v, g = fun(q)
            return -v, -g
        return -fun(q)

    best = value(q0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(neg, q0, method="L-BFGS-B", jac=jac,
                       bounds=list(zip(box.q_lower, box.q_upper, strict=True)),
                       options={"maxiter": maxiter})
    if np.all(np.isfinite(res.x)):
        best = max(best, value(np.clip(res.x, box.q_lower, box.q_upper)))
    return best


def _polish_velocity_entry(robot: Any, box: StateBox, a: int, b: int, q0: np.ndarray,
                           sign: float, maxiter: int) -> float:
    """max over the box of sign · C_ab(q, q̇), by local search from the sample q0.

    The velocity is held at the corner v* that maximizes sign · C_ab(q0, ·) (exact at q0: C is
    linear in q̇, and C_ab(q0, e_k) = C(q0, e_b)_ak by the Christoffel symmetry); the search
    moves q only, on the smooth C_ab(q, v*), with its exact gradient from two RNEA
    derivatives (:meth:`Robot.coriolis_column_jacobian`). Every value seen is C_ab at a state
    of the box, so the result never overstates the true maximum.
    """
    q0 = np.ascontiguousarray(q0, dtype=float)
    e_b = np.zeros(box.n)
    e_b[b] = 1.0
    w = sign * robot.terms_unchecked(q0, e_b, False, True, False)[1][a]  # C_ab(q0, e_k), k
    v = np.where(w >= 0, box.v_upper, box.v_lower)

    def fun(q: np.ndarray) -> tuple[float, np.ndarray]:
        column, jacobian = robot.coriolis_column_jacobian(np.ascontiguousarray(q), v, b)
        return sign * float(column[a]), sign * jacobian[a]

    return sign * _polish(fun, q0, box, maxiter, True)


def _sampled_ranges(premises: PremiseSet, X: np.ndarray, Z: np.ndarray, box: StateBox,
                    seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(lo, hi, arg_lo, arg_hi) of every premise over the samples (velocity box included)."""
    kinds = np.array(premises.kinds)
    lo, hi = Z.min(axis=0), Z.max(axis=0)
    arg_lo, arg_hi = Z.argmin(axis=0), Z.argmax(axis=0)
    vel = np.flatnonzero(kinds == VELOCITY_LINEAR)
    if vel.size:
        vmin, vmax = _velocity_ranges(premises, X[:, :box.n], box, vel)
        lo[vel], hi[vel] = vmin.min(axis=0), vmax.max(axis=0)
        arg_lo[vel], arg_hi[vel] = vmin.argmin(axis=0), vmax.argmax(axis=0)
    state = kinds == STATE
    if state.any():
        corners = box.velocity_corners(X[:, :box.n], seed=seed + 1)
        Zc = premises.values_batch(corners)
        lo[state] = np.minimum(lo[state], Zc[:, state].min(axis=0))
        hi[state] = np.maximum(hi[state], Zc[:, state].max(axis=0))
    return lo, hi, arg_lo, arg_hi


#: floats of w(q) (rows × n × p) held at once while streaming the velocity extremes
_CHUNK_FLOATS = 1 << 20


def _velocity_ranges(premises: PremiseSet, Q: np.ndarray, box: StateBox, vel: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample min and max (N, p_vel) over the velocity box of the premises ``vel``.

    Streamed over chunks of samples: w(q) (rows, n, p) is computed for a few rows at a time
    (8 MiB), never for all N at once.
    """
    N = Q.shape[0]
    vmin, vmax = np.empty((N, vel.size)), np.empty((N, vel.size))
    rows = max(1, _CHUNK_FLOATS // (premises.p * box.n))
    for s in range(0, N, rows):
        w = np.swapaxes(premises.velocity_gradient(Q[s:s + rows])[:, vel, :], 1, 2)
        vmin[s:s + rows], vmax[s:s + rows] = velocity_extremes(w, box)
    return vmin, vmax


def _position_objective(premises: PremiseSet, j: int, n: int) -> tuple[Any, bool]:
    """(fun(q, sign) -> sign·z_j or (sign·z_j, gradient), has_gradient) of a position premise."""
    if isinstance(premises, EntryPremises):
        robot, entry = premises.robot, premises.entries[j]

        def exact(q: np.ndarray, sign: float = 1.0) -> tuple[float, np.ndarray]:
            v, g = entry_value_and_gradient(robot, *entry, q)
            return sign * v, sign * g
        return exact, True
    zeros = np.zeros(n)

    def value(q: np.ndarray, sign: float = 1.0) -> float:
        return sign * premises.values(np.concatenate([q, zeros]))[j]
    return value, False


def _velocity_objective(premises: PremiseSet, j: int, box: StateBox) -> Any:
    """fun(q, sign): sign × the velocity-box extreme of a velocity-linear premise at q."""
    def fun(q: np.ndarray, sign: float = 1.0) -> float:
        wj = premises.velocity_gradient(q[None, :])[0, j][None, :, None]
        vmin, vmax = velocity_extremes(wj, box)
        return float(vmax[0, 0]) if sign > 0 else -float(vmin[0, 0])
    return fun


def _symmetric_velocities(box: StateBox) -> bool:
    """Whether the velocity box is [−v̄, v̄] exactly."""
    return bool(np.array_equal(box.v_lower, -box.v_upper))


def _polished_range(premises: PremiseSet, j: int, box: StateBox, q_hi: np.ndarray,
                    q_lo: np.ndarray, maxiter: int) -> tuple[float, float] | None:
    """(new_lo, new_hi) of premise j by local searches from its extreme samples, or None."""
    kind = premises.kinds[j]
    if kind == VELOCITY_LINEAR and isinstance(premises, EntryPremises):
        _, a, b = premises.entries[j]
        robot = premises.robot
        new_hi = _polish_velocity_entry(robot, box, a, b, q_hi, 1.0, maxiter)
        if _symmetric_velocities(box):  # C(q, −v) = −C(q, v): min is −max, the same search
            return -new_hi, new_hi
        return _polish_velocity_entry(robot, box, a, b, q_lo, -1.0, maxiter), new_hi
    if kind == POSITION:
        fun, jac = _position_objective(premises, j, box.n)
    elif kind == VELOCITY_LINEAR:
        fun, jac = _velocity_objective(premises, j, box), False
    else:
        return None
    new_hi = _polish(fun, q_hi.copy(), box, maxiter, jac)
    new_lo = -_polish(lambda q: fun(q, sign=-1.0), q_lo.copy(), box, maxiter, jac)
    return new_lo, new_hi


#: Relative gap of the Christoffel symmetry that passes (against max |C(q, e_k)|) …
CHRISTOFFEL_RTOL = 1e-9
#: … and its absolute floor, against max |D(q)| (the basis is C at unit velocities, so D's
#: scale with no velocity factor): round-off when C ≡ 0 (a constant-inertia arm).
CHRISTOFFEL_FLOOR = 1e-12


def _check_christoffel(robot: Any, q: np.ndarray) -> None:
    """ExtractionError unless C(q, e_k)_ab = C(q, e_b)_ak, which the C-premise polish uses.

    Pinocchio's C is Christoffel-consistent, so this holds for every robot it builds; the
    check guards the polished C bounds (their values come through the polarization of
    :meth:`Robot.coriolis_column_jacobian`) against a model where it would not. The gap
    passes up to max(1e-9 · max|C(q, e_k)|, 1e-12 · max|D(q)|): round-off of a basis ≈ 0 is
    not a broken symmetry.
    """
    q = np.ascontiguousarray(q, dtype=float)
    basis = robot.coriolis_basis(q)  # [k, a, b]
    gap = float(np.abs(basis - basis.transpose(2, 1, 0)).max())
    scale = float(np.abs(basis).max())
    tol = max(CHRISTOFFEL_RTOL * scale, CHRISTOFFEL_FLOOR * float(np.abs(robot.inertia(q)).max()))
    if gap > tol:
        raise ExtractionError(
            f"robot '{robot.name}': its Coriolis matrix is not Christoffel-consistent "
            f"(max |C(q, e_k)_ab − C(q, e_b)_ak| = {gap:.2e} > {tol:.2e}, from max "
            f"|C(q, e_k)| = {scale:.2e}), which the C-premise bound search needs; extract "
            "with polish=False")


def premise_bounds(premises: PremiseSet, X: np.ndarray, Z: np.ndarray, box: StateBox, *,
                   margin: float, seed: int, polish: bool = True, maxiter: int = 30,
                   floor: np.ndarray | None = None,
                   on_premise: Callable[[int], Any] | None = None
                   ) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """Bounds of every premise over ``box``.

    Args:
        premises: the premise set.
        X: (N, 2n) sample states; Z: (N, p) premise values there.
        box: the state box.
        margin: widening of each interval on both sides, as a fraction of its width.
        seed: seed of the velocity corners used for ``state`` premises.
        polish: refine the sampled extremes by local search.
        maxiter: iterations of each local search.
        floor: (p,) the smallest sampled range of a varying premise (default 0): a premise
            whose range is not above it is constant (round-off), and refused.
        on_premise: called with 1 after each premise's polish (a progress bar's update).

    Returns:
        (lower, upper, info) with info["polish_gain"] the largest relative widening the
        local search found (fraction of the sampled range).
    """
    n = box.n
    if premises.p == 0:  # the one-rule model of a constant arm
        return np.zeros(0), np.zeros(0), {"polish_gain": 0.0, "margin": float(margin)}
    lo, hi, arg_lo, arg_hi = _sampled_ranges(premises, X, Z, box, seed)
    width = hi - lo
    floor = np.zeros(premises.p) if floor is None else np.asarray(floor, dtype=float)
    flat = np.flatnonzero(~(width > floor))
    if flat.size:
        raise ExtractionError(
            "premise(s) " + ", ".join(f"{premises.names[j]} (range {width[j]:.2e} ≤ "
                                      f"{floor[j]:.2e})" for j in flat)
            + " are constant over the state box (round-off only); drop them")
    if polish and isinstance(premises, EntryPremises) and "C" in premises.groups:
        _check_christoffel(premises.robot, X[0, :n])
    gain = 0.0
    for j in range(premises.p) if polish else ():
        found = _polished_range(premises, j, box, X[arg_hi[j], :n], X[arg_lo[j], :n], maxiter)
        if found is not None:
            new_lo, new_hi = found
            gain = max(gain, (new_hi - hi[j]) / width[j], (lo[j] - new_lo) / width[j])
            lo[j], hi[j] = min(lo[j], new_lo), max(hi[j], new_hi)
        if on_premise is not None:
            on_premise(1)
    width = hi - lo
    info = {"polish_gain": float(gain), "margin": float(margin)}
    return lo - margin * width, hi + margin * width, info


def min_inertia_eigenvalue(robot: Any, box: StateBox, lam_samples: np.ndarray, Q: np.ndarray,
                           *, polish: bool = True, maxiter: int = 30) -> float:
    """min over the position box of λ_min(D(q)), from samples polished by local search.

    Args:
        robot: the robot.
        box: the state box.
        lam_samples: (N,) λ_min(D(q_i)) at the sample positions Q (N, n).
        Q: the sample positions.
        polish: refine the smallest sample by L-BFGS-B (differences gradient).
        maxiter: iterations of the local search.
    """
    j = int(np.argmin(lam_samples))
    best = float(lam_samples[j])
    if not polish:
        return best
    zero = np.zeros(box.n)

    def lam(q: np.ndarray) -> float:
        D, _, _ = robot.terms_unchecked(np.ascontiguousarray(q), zero, True, False, False)
        return float(np.linalg.eigvalsh(D, UPLO="U")[0])

    return -_polish(lambda q: -lam(q), Q[j].copy(), box, maxiter, False) if best > 0 else best
