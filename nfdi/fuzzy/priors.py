"""The controller's priors M_i^0, A_i^0, b_i^0 (docs/src/theory.md §2; paper Section IV-A).

* rule priors — every consequent entry times a random factor in [1, 1 + fraction]
  (``RuleBase.perturbed``; the paper's 0–50 %);
* physical priors — the consequents of ``robot.perturbed(fraction, seed)`` (inertial
  parameters perturbed, physically consistent) over the *same* antecedents: the perturbed
  robot's D, C, g are evaluated on the extraction's sample states and fitted, by least squares,
  as affine maps of the *nominal* premises z. For entry premises the perturbed entries are in
  general only approximately affine in the nominal ones: the fit residual is reported in
  ``priors.meta["fit_residual"]`` — a prior, not the truth.

``indefinite_fraction`` reports how often the blended M⁰ = Σ θ_i M_i^0 is not positive
definite over the box (rule priors on large arms often are).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nfdi.errors import ConfigError
from nfdi.fuzzy.fitting import GROUPS, affine_from_groups, fit_affine, group_matrices
from nfdi.fuzzy.premises import EntryPremises
from nfdi.fuzzy.rules import RuleBase

if TYPE_CHECKING:  # annotations only
    from nfdi.fuzzy.model import SectorModel

__all__ = ["indefinite_fraction", "physical_priors", "rule_priors"]


def rule_priors(model: SectorModel, fraction: float = 0.5, seed: int = 0) -> RuleBase:
    """The paper's priors: ``model.rules.perturbed(fraction, seed)``."""
    return model.rules.perturbed(fraction=fraction, seed=seed)


def physical_priors(model: SectorModel, fraction: float = 0.5, seed: int = 0, *,
                    samples: int | None = None) -> RuleBase:
    """Consequents of the perturbed robot over the nominal antecedents (docs/src/theory.md §2).

    Args:
        model: the nominal SectorModel.
        fraction: inertial parameters perturbed by up to ± fraction (``Robot.perturbed``).
        seed: seed of the perturbation.
        samples: states to fit on (default: the extraction's own sample states, regenerated
            from its seed).

    Returns:
        A RuleBase with ``meta = {"kind": "physical", "fraction", "seed", "fit_residual":
        {group: ‖Y − fit‖_F / ‖Y‖_F}, "robot_fingerprint", "delta", "model_fingerprint"}``
        (δ and fingerprint of ``model``, checked by the controller).
    """
    fraction = float(fraction)
    if not (np.isfinite(fraction) and fraction >= 0):
        raise ConfigError(f"fraction must be a finite number ≥ 0, got {fraction}")
    perturbed = model.robot.perturbed(fraction, seed)
    count = int(samples if samples is not None else model.settings.get("samples", 4096))
    X = model.box.sample(count, seed=model.settings.get("seed", 0))
    prem = model.premises
    if isinstance(prem, EntryPremises):
        Dn, Cn, gn = model.robot.sample_terms(X)
        Z = prem.from_terms(Dn, Cn, gn)
    else:
        Z = prem.values_batch(X)
    Dp, Cp, gp = perturbed.sample_terms(X)
    Y = group_matrices(Dp, Cp, gp)
    groups = np.array(prem.groups)
    coef = {}
    residual = {}
    for grp in GROUPS:
        cols = np.flatnonzero((groups == grp) | (groups == "user"))
        c, G, _ = fit_affine(Z[:, cols], Y[grp])
        err = Y[grp] - c - Z[:, cols] @ G
        norm = float(np.linalg.norm(Y[grp]))
        residual[grp] = float(np.linalg.norm(err) / norm) if norm > 0 else 0.0
        Gfull = np.zeros((prem.p, Y[grp].shape[1]))
        Gfull[cols] = G
        coef[grp] = (c, Gfull)
    affine = affine_from_groups(coef, model.n, prem.p)
    meta = {"kind": "physical", "fraction": fraction, "seed": int(seed),
            "fit_residual": residual, "robot_fingerprint": perturbed.fingerprint,
            "delta": model.delta, "model_fingerprint": model.fingerprint}
    return RuleBase.from_affine(prem, model.rules.lower, model.rules.upper, model.structure,
                                affine, model.delta, meta=meta)


def indefinite_fraction(model: SectorModel, priors: RuleBase, samples: int = 2000, seed: int = 0
                        ) -> float:
    """Fraction of box states where the blended prior M⁰(x) = Σ θ_i M_i^0 is not PD.

    Uses the symmetric part ½(M⁰ + M⁰ᵀ); states are drawn with ``model.box.sample``.
    """
    if samples < 1:
        raise ConfigError(f"samples must be ≥ 1, got {samples}")
    X = model.box.sample(int(samples), seed=seed)
    theta = priors.firing_strengths(model.premises.values_batch(X))
    M, _, _ = priors.blend_theta(theta)
    lam = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2)))[:, 0]
    return float(np.mean(lam <= 0.0))
