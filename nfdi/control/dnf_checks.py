"""What the DNF controller refuses, and how it says so (docs/src/theory.md §3–§6).

At construction: a model whose exactness certificate failed, priors built from another model
(δ, fingerprint) or of another shape, non-finite priors or W_0. At reset: a state that is not
a finite (2n,) vector. At a step: the error of a refused step (its input, or L ξ, not finite)
and the warning text of a state outside the model's box.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nfdi.errors import (
    ConfigError,
    ExtractionError,
    ModelMismatchError,
    NonFiniteStateError,
    StateBoxWarning,
    WrongShapeError,
)

__all__ = [
    "check_certificate",
    "check_priors_owner",
    "checked_priors",
    "checked_state",
    "checked_weights",
    "model_box",
    "outside_box_message",
    "outside_box_warning",
    "premise_bounds",
    "refused_step",
]


def check_certificate(model: Any, allow_uncertified: bool) -> None:
    """Refuse a model whose exactness certificate failed (unless the caller allows it)."""
    cert = getattr(model, "certificate", None)
    if cert is None or allow_uncertified or getattr(cert, "passed", True):
        return
    raise ExtractionError(
        f"the sector model's certificate FAILED ({cert}): the model is not exact over its "
        "state box, so the controller's blend of rules is not the robot; re-extract it (more "
        "samples, a wider margin) or pass allow_uncertified=True (nfdi simulate "
        "--allow-uncertified) to use it anyway"
    )


def check_priors_owner(model: Any, priors: Any) -> None:
    """Priors that say which model they were built from must name this one (δ, fingerprint)."""
    meta = getattr(priors, "meta", None)
    if not isinstance(meta, dict):
        return
    built = meta.get("delta")
    if built is not None and not math.isclose(float(built), float(model.delta), rel_tol=1e-12):
        raise ModelMismatchError(
            f"the priors were built from a model at δ = {built} s (M⁰ = D/δ), but the "
            f"controller's model has δ = {model.delta} s; build them from this model "
            "(model.rule_priors(...), model.physical_priors(...))"
        )
    owner, mine = meta.get("model_fingerprint"), getattr(model, "fingerprint", None)
    if owner is not None and mine is not None and owner != mine:
        raise ModelMismatchError(
            f"the priors were built from another sector model (fingerprint {owner}; this "
            f"model's is {mine}: another robot, state box or premises); build them from this "
            "model (model.rule_priors(...), model.physical_priors(...))"
        )


def checked_priors(priors: Any, n: int, m: int) -> np.ndarray:
    """The priors M_i^0, A_i^0, b_i^0 as per-rule blocks [M0 | A0 | b0] (m, n, 3n+1)."""
    K = 3 * n + 1
    per_rule = np.zeros((m, n, K))
    for key, shape, cols in (
        ("M", (m, n, n), slice(0, n)),
        ("A", (m, n, 2 * n), slice(n, 3 * n)),
        ("b", (m, n), 3 * n),
    ):
        if not hasattr(priors, key):
            raise ConfigError(
                f"priors must be a RuleBase with consequents M, A, b (e.g. "
                f"model.rule_priors(0.5, seed)), got {type(priors).__name__}")
        arr = np.asarray(getattr(priors, key), dtype=float)
        if arr.shape != shape:
            raise ModelMismatchError(
                f"priors.{key} has shape {arr.shape}; the model ({n} joints, {m} rules) "
                f"needs {shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise ConfigError(f"priors.{key} contains non-finite values")
        per_rule[:, :, cols] = arr
    return per_rule


def checked_weights(name: str, W: Any, n: int, nr: int, what: str) -> np.ndarray:
    """Ŵ-shaped weights (n, (3n+1) m), finite (``what`` names them in the error)."""
    w = np.asarray(W, dtype=float)
    if w.shape != (n, nr):
        raise WrongShapeError(name, (n, nr), w.shape, owner="n × (3n+1) m weights")
    if not np.all(np.isfinite(w)):
        raise ConfigError(f"{what} contains non-finite values")
    return w


def premise_bounds(model: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """(z_min, z_max) of the model's antecedents (its rule base's lower, upper), if it has
    them."""
    for owner in (getattr(model, "rules", None), model):
        if owner is not None and hasattr(owner, "lower") and hasattr(owner, "upper"):
            return (np.asarray(owner.lower, dtype=float).ravel(),
                    np.asarray(owner.upper, dtype=float).ravel())
    return None


def model_box(model: Any) -> tuple[tuple[float, float], ...] | None:
    """((lo, hi) per state entry) of the model's state box, if it has one."""
    box = getattr(model, "box", None)
    return None if box is None else tuple(
        zip(np.asarray(box.lower, dtype=float).tolist(),
            np.asarray(box.upper, dtype=float).tolist(), strict=True))


def checked_state(owner: str, n: int, name: str, x: Any) -> np.ndarray:
    """x as a finite (2n,) float array (``owner``: the controller's name, for the error)."""
    arr = np.asarray(x, dtype=float)
    if arr.shape != (2 * n,):
        raise WrongShapeError(name, (2 * n,), arr.shape, owner=f"controller '{owner}'")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise NonFiniteStateError(
            f"{name}[{int(bad[0])}] = {arr[bad[0]]} is not finite ({name} = {arr.tolist()}); "
            "the controller was not reset — pass a finite state"
        )
    return arr


def refused_step(k: int, vectors: dict[str, Any]) -> NonFiniteStateError:
    """The error of a step whose input (or L·ξ) is not finite; nothing has been changed."""
    for name, v in vectors.items():
        arr = np.asarray(v, dtype=float)
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            return NonFiniteStateError(
                f"DNFController.step(k={k}): {name}[{int(bad[0])}] = {arr[bad[0]]} is not "
                f"finite ({name} = {arr.tolist()}); the step was refused and the "
                "controller's state (Ŵ, x̂, p, h) is unchanged — check the measurement"
            )
    return NonFiniteStateError(
        f"DNFController.step(k={k}): x = {np.asarray(vectors['x']).tolist()} is finite but "
        "so large that the law's products overflow (|L·ξ|² is not finite); the step was "
        "refused and the controller's state is unchanged — check the measurement"
    )


def outside_box_warning(k: int, x: np.ndarray, box: Any, joint_names: Any) -> StateBoxWarning:
    """The warning of the first state of a run outside the model's box (which entry, where)."""
    n = len(box) // 2
    i = next(i for i, (v, (lo, hi)) in enumerate(zip(x.tolist(), box, strict=True))
             if not lo <= v <= hi)
    j = i % n
    joint = joint_names[j] if joint_names is not None else j
    what = "position" if i < n else "velocity"
    lo, hi = box[i]
    label = f"joint '{joint}'" if joint_names is not None else f"joint {j}"
    return StateBoxWarning(
        f"DNFController.step(k={k}): the state is outside the model's state box "
        f"({label} {what} {x[i]:.6g} ∉ [{lo:.6g}, {hi:.6g}]); the sector model holds only "
        "inside it (θ is clipped there), so tracking may degrade. Counted in "
        "diagnostics()['outside_box']; warned once per run",
        step=k, joint=joint, quantity=what, value=float(x[i]), bounds=(float(lo), float(hi)))


def outside_box_message(k: int, x: np.ndarray, box: Any, joint_names: Any) -> str:
    """The text of :func:`outside_box_warning`."""
    return str(outside_box_warning(k, x, box, joint_names))
