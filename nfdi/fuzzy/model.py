"""The sector model: premises, affine maps z -> (D, C, g), the rule base and its certificate.

docs/src/theory.md §1–§2: with premises z(x) the model is affine in z with constant coefficients,

    D(q) = D^c + Σ_j z_j G_j^D,   C(q, q̇) = C^c + Σ_j z_j G_j^C,   g(q) = g^c + Σ_j z_j G_j^g,

and M = D/δ, A = [0, M − C], b = −g. A :class:`SectorModel` is what a controller receives
(it may read only the antecedent side: premise values, firing strengths, bounds, δ, α_M).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.errors import ModelMismatchError
from nfdi.fuzzy.box import StateBox
from nfdi.fuzzy.certificate import Certificate
from nfdi.fuzzy.fitting import AffineMaps
from nfdi.fuzzy.model_file import read_model, save_model
from nfdi.fuzzy.premises import PremiseSet
from nfdi.fuzzy.retime import model_at_delta
from nfdi.fuzzy.rules import RuleBase

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot

__all__ = ["AffineMaps", "SectorModel"]


@dataclass
class SectorModel:
    """An exact T-S model of a robot over a state box (docs/src/theory.md §1–§2).

    Attributes:
        robot: the nominal ``nfdi.Robot``.
        box: the :class:`StateBox`.
        delta: control period δ the consequents M = D/δ were built for.
        premises: the premise functions.
        rules: the rule base with the true consequents.
        affine: the affine maps z -> D, C, g.
        structure: ``"product"`` or ``"additive"``.
        alpha_M_estimate: α_M = max over the box of ‖M⁻¹‖ = δ / λ_min(D) (§5; sampled, then
            refined by a local search).
        alpha_M_joints: per joint, the max over the box samples of (M⁻¹)_ll = δ (D⁻¹)_ll (n,)
            (the step-size scale of ``DNFGains(eta="auto")``); None for models saved before.
        certificate: exactness figures (None until certified).
        settings: extraction settings (samples, seed, tolerances, margin).
        info: extraction diagnostics (per-group counts, fit residuals, timing).
    """

    robot: Robot
    box: StateBox
    delta: float
    premises: PremiseSet
    rules: RuleBase
    affine: AffineMaps
    structure: str
    alpha_M_estimate: float
    alpha_M_joints: np.ndarray | None = None
    certificate: Certificate | None = None
    settings: dict[str, Any] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        # the rule base (and the priors built from it) remembers the model it belongs to
        self.rules.meta.update(self._owner_meta())

    @property
    def fingerprint(self) -> str:
        """SHA-256 (16 hex digits) of the robot's fingerprint, δ, structure and premise sectors.

        Priors carry it (``priors.meta["model_fingerprint"]``): consequents built for other
        sectors or another δ do not belong to this model's antecedents.
        """
        h = hashlib.sha256()
        h.update(str(getattr(self.robot, "fingerprint", self.robot.name)).encode())
        h.update(f"{self.delta!r}|{self.structure}|{'|'.join(self.premise_names)}".encode())
        h.update(np.asarray(self.rules.lower, dtype=float).tobytes())
        h.update(np.asarray(self.rules.upper, dtype=float).tobytes())
        return h.hexdigest()[:16]

    def _owner_meta(self) -> dict[str, Any]:
        """The meta entries that tie priors to this model (δ and fingerprint)."""
        return {"delta": self.delta, "model_fingerprint": self.fingerprint}

    # ------------------------------------------------------------------ controller side
    @property
    def n(self) -> int:
        """Number of joints n."""
        return int(self.robot.n)

    @property
    def n_premises(self) -> int:
        """Number of premises p."""
        return self.premises.p

    @property
    def n_rules(self) -> int:
        """Number of rules m."""
        return self.rules.n_rules

    @property
    def premise_names(self) -> tuple[str, ...]:
        """Human-readable premise names, e.g. ``C[1,0](q, q̇)``."""
        return self.premises.names

    def premise_values(self, x: np.ndarray) -> np.ndarray:
        """z(x) (p,) from the nominal robot at x = [q; q̇] (2n,)."""
        return self.premises.values(x)

    def firing_strengths(self, x: np.ndarray) -> np.ndarray:
        """θ(z(x)) (m,) at x = [q; q̇] (docs/src/theory.md §2)."""
        return self.rules.firing_strengths(self.premises.values(x))

    def check_delta(self, delta: float) -> None:
        """Raise ModelMismatchError unless ``delta`` equals the model's δ."""
        if not math.isclose(float(delta), self.delta, rel_tol=1e-12, abs_tol=0.0):
            raise ModelMismatchError(
                f"the sector model of '{self.robot.name}' was built for δ = {self.delta} s "
                f"(M = D/δ), but is used with δ = {delta} s; re-extract with delta={delta}"
            )

    def at_delta(self, delta: float) -> SectorModel:
        """This model at another control period δ (the rules rebuilt, nothing re-extracted:
        :func:`nfdi.fuzzy.retime.model_at_delta`)."""
        return model_at_delta(self, delta)

    # ------------------------------------------------------------------ priors
    def exact_priors(self) -> RuleBase:
        """The true consequents (for checks and as an upper bound on prior quality)."""
        return self.rules.with_consequents(self.rules.M, self.rules.A, self.rules.b,
                                           meta={"kind": "exact", **self._owner_meta()})

    def rule_priors(self, fraction: float = 0.5, seed: int = 0) -> RuleBase:
        """The paper's priors: every consequent entry × U[1, 1+fraction] (docs/src/theory.md §2)."""
        priors = self.rules.perturbed(fraction=fraction, seed=seed)
        priors.meta.update(self._owner_meta())
        return priors

    def physical_priors(self, fraction: float = 0.5, seed: int = 0, *,
                        samples: int | None = None) -> RuleBase:
        """Consequents of ``robot.perturbed(fraction, seed)`` over these antecedents (§2)."""
        from nfdi.fuzzy.priors import physical_priors

        return physical_priors(self, fraction=fraction, seed=seed, samples=samples)

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | Path) -> Path:
        """Save to ``path`` (.npz with a JSON header); see :mod:`nfdi.fuzzy.model_file`."""
        return save_model(self, path)

    @classmethod
    def load(cls, path: str | Path, robot: Robot | None = None) -> SectorModel:
        """Load a saved model; see :func:`nfdi.fuzzy.io.load_model`."""
        return cls(**read_model(path, robot=robot))

    # ------------------------------------------------------------------ summary
    def __str__(self) -> str:
        lines = [
            f"SectorModel of '{self.robot.name}' (n = {self.n}), δ = {self.delta:g} s, "
            f"structure {self.structure}: p = {self.n_premises} premises, m = {self.n_rules} "
            f"rules, nr = (3n+1)m = {(3 * self.n + 1) * self.n_rules}",
        ]
        groups = self.info.get("groups")
        if groups:
            lines.append("  groups: " + "; ".join(
                f"{g}: {s['entries']} entries, "
                + (f"{s['constant']} constant, " if s.get("constant") is not None else "")
                + f"{s['premises']} premises, fit residual {s['residual']:.1e}"
                for g, s in groups.items()))
        width = max((len(nm) for nm in self.premise_names), default=0)
        lines.append("  premises:" if self.n_premises else
                     "  premises: none (D, C, g constant over the box: one rule, linear)")
        for nm, lo, hi in zip(self.premise_names, self.rules.lower, self.rules.upper,
                              strict=True):
            lines.append(f"    {nm:<{width}}  ∈ [{lo:+.6g}, {hi:+.6g}]")
        lines.append(f"  α_M estimate (max ‖M⁻¹‖ over the box): {self.alpha_M_estimate:.4g}")
        if self.certificate is not None:
            lines.append(f"  certificate: {self.certificate}")
        if "extraction_seconds" in self.info:
            lines.append(f"  extraction: {self.settings.get('samples')} samples in "
                         f"{self.info['extraction_seconds']:.2f} s")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (f"SectorModel(robot={self.robot.name!r}, delta={self.delta}, "
                f"structure={self.structure!r}, n_premises={self.n_premises}, "
                f"n_rules={self.n_rules})")
