"""A sector model and its physical priors at another control period δ, without re-extracting.

Premises, their bounds and the affine maps z ↦ (D, C, g) do not depend on δ; only the
consequents do (docs/src/theory.md §1–§2): M_i = D_i/δ, A_i = [0, M_i − C_i], b_i = −g_i, and
α_M = δ / λ_min(D) scales with δ. So the model at δ is the model at δ₀ with its rules rebuilt,
and physical priors fitted at δ₀ become the priors at δ by M_i ← M_i δ₀/δ with C_i and b_i kept.
Both equal a fresh extraction (or fit) at δ to round-off.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.fuzzy.rules import RuleBase

if TYPE_CHECKING:  # annotations only
    from nfdi.fuzzy.model import SectorModel

__all__ = ["model_at_delta", "priors_at_delta"]


def _same(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)


def model_at_delta(model: SectorModel, delta: float) -> SectorModel:
    """``model`` (a SectorModel at δ₀) with its rules rebuilt for δ (itself when δ = δ₀)."""
    delta = positive_period(delta)
    if _same(delta, model.delta):
        return model
    ratio = delta / model.delta
    rules = RuleBase.from_affine(model.premises, model.rules.lower, model.rules.upper,
                                 model.structure, model.affine, delta,
                                 meta=dict(model.rules.meta))
    joints = None if model.alpha_M_joints is None else model.alpha_M_joints * ratio
    return dataclasses.replace(model, delta=delta, rules=rules,
                               alpha_M_estimate=model.alpha_M_estimate * ratio,
                               alpha_M_joints=joints)


def priors_at_delta(priors: RuleBase, owner: Any) -> RuleBase:
    """Physical (or exact) priors fitted at δ₀ = ``priors.meta["delta"]``, re-timed for the
    model ``owner`` at δ: M_i ← M_i δ₀/δ, A_i = [0, M_i − C_i] with the prior's own C_i, b_i kept.
    """
    delta0 = float(priors.meta["delta"])
    if _same(owner.delta, delta0):
        return priors
    n = priors.M.shape[1]
    C = priors.M - priors.A[:, :, n:]
    M = priors.M * (delta0 / owner.delta)
    A = np.concatenate([np.zeros_like(M), M - C], axis=2)
    meta = {**priors.meta, "delta": owner.delta, "model_fingerprint": owner.fingerprint}
    return priors.with_consequents(M, A, priors.b, meta=meta)
