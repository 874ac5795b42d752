"""Gains and design choices of the DNF controller (paper eqs. (5)–(25)).

See docs/src/theory.md §3–§6. :class:`DNFGains` is a frozen dataclass: the paper's numbers
(``DNFGains.paper()``), the gains we ship for the shipped two-link arm (``DNFGains.tuned()``),
and every **[choice]** docs/src/theory.md leaves open, each with its default. Scalars broadcast
to all joints; per-joint values are sequences of length n. Range checks that do not need n run
on construction; those that do (lengths, 0 < a δ λ_l < 2, δ equal to the model's) run in
:meth:`DNFGains.resolve`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._checks import as_vector, jsonable, positive_period
from nfdi._checks import seed as check_seed
from nfdi.errors import ConfigError, InvalidChoiceError, ModelMismatchError

if TYPE_CHECKING:  # annotations only
    from nfdi.control.conditions import ConditionReport
    from nfdi.fuzzy.model import SectorModel

__all__ = ["DNFGains", "ResolvedGains"]

PerJoint = float | Sequence[float]

LEARNING_LAWS = ("normalized", "printed", "off")
LEARNING_REGRESSORS = ("previous", "current")
SECTOR_DENOMINATORS = ("printed", "derived")
VSC_ADAPTATIONS = ("adaptive", "constant")
R_CHOICES = ("r0", "exp")
THETA_SOURCES = ("measured", "dnf")
WEIGHT_INITS = ("w0", "random")
AFTER_CLIP = ("realign", "assigned")


def _choice(name: str, value: Any, valid: tuple[str, ...]) -> None:
    if value not in valid:
        raise InvalidChoiceError(f"DNFGains.{name}", value, valid)


def _fmt(value: Any) -> str:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    return repr(float(arr[0])) if arr.size == 1 else np.array2string(arr, precision=6)


@dataclass(frozen=True)
class ResolvedGains:
    """Per-joint arrays of a :class:`DNFGains` checked against one model (n joints, δ).

    Attributes:
        lam: Λ diagonal (n,).
        r0: r_0 diagonal (n,).
        r: r diagonal (n,) (r_0 or exp(−δ λ_l), or given).
        eta: η diagonal (n,).
        a: a(k) ≡ a, per joint (n,).
        alpha_M: α_M (given or the model's estimate) times ``alpha_M_margin``.
        delta: δ.
    """

    lam: np.ndarray
    r0: np.ndarray
    r: np.ndarray
    eta: np.ndarray
    a: np.ndarray
    alpha_M: float
    delta: float


@dataclass(frozen=True)
class DNFGains:
    """Gains and **[choice]** options of the DNF controller (docs/src/theory.md §3–§6).

    Attributes:
        lam: Λ = diag(λ_l) > 0 of the metric C = [Λ, I] (§3, eq. (5)).
        r0: r_0 = diag, 0 < r_0,l < 1: assigned dynamics S_0(k+1) = r_0 S_0(k) (§4, eq. (15)).
        r: r of the tracking metric's dynamics (§3, eq. (7)) **[choice]**: ``"exp"`` (r =
            diag(exp(−δ λ_l)), default: best tracking in the paper's experiments), ``"r0"``
            (r = r_0: then h̄ = h and the DNF state acts only through S_e) or values in (0, 1).
        eta: η = diag(η_l) > 0, learning rate (§6, eq. (25)), or ``"auto"`` (the default):
            η_l = ``eta_scale`` / (r_l α_M,l) with α_M,l = max over the box of (M⁻¹)_ll
            (``model.alpha_M_joints``; the global α_M when the model has none). One update of
            the normalized law changes joint l's next deflection by about
            η_l r_l (M⁻¹)_ll S_e,l (docs/src/theory.md §6), so this keeps that factor at
            ``eta_scale`` on any arm. A fixed η tuned on a heavy arm makes the loop of an arm
            with light distal links diverge within a few steps (xArm7, Kinova, UR10 at η = 15),
            and one η for all joints learns needlessly slowly on the heavy ones.
        eta_scale: κ of ``eta="auto"`` (0 < κ < 1).
        sigma: σ ≥ 0, leakage toward W_0 (§6).
        alpha_M: α_M, bound of ‖M⁻¹‖ (§5, eq. (24)): a number > 0 or ``"estimate"`` for
            ``model.alpha_M_estimate`` = max over the box of δ / λ_min(D).
        alpha_M_margin: c ≥ 1, the sector (24) uses the looser bound c α_M of ‖M⁻¹‖ (1, the
            default: α_M itself). Inside the sector u_n is the linear feedback
            −2 r_l g_l² / (c α_M (p + g_l)²) S_e, which with c = 1 puts the deflection of the
            lightest direction near −r_l (an alternation at the Nyquist frequency); c = 2 keeps
            every deflection pole in [0, r] (docs/src/theory.md §9.8; what the velocity
            estimate of :mod:`nfdi.control.velocity_estimate` runs with). η = ``"auto"`` is not
            affected.
        weight_bound: p of eq. (24) (bound of |w̃_ij|): the start value (adaptive) or the value
            (constant). ``None`` → ``weight_bound_min``.
        weight_bound_min, weight_bound_max: p ∈ [p_min, p_max].
        vsc_gain: h, G = h·I of eq. (23) **[choice]**: start/constant value; ``None`` → h_min.
        vsc_gain_min, vsc_gain_max: h ∈ [h_min, h_max].
        alpha0: α_0 ∈ (0, 1) of the p/h adaptation.
        vsc_adaptation: ``"adaptive"`` (our rule, docs/src/theory.md §5: outside the sector p,
            h grow by 1/α_0, inside they shrink by α_0, clipped to their ranges) or
            ``"constant"``.
        sector_denominator: A_l's denominator **[choice]**: ``"printed"`` 2 r_l g_l or
            ``"derived"`` 2 r_l (g_l − p) (then h must stay above p: see validation).
        learning_law: ``"normalized"`` (default; ΔŴ = η r S_e Yᵀ / (1 + ‖Y‖²) + σ (W_0 − Ŵ),
            docs/src/theory.md §6), ``"printed"`` (eq. (25a) without the normalization:
            diverges within 0.2 s in the paper's experiment 1 on the shipped arm) or ``"off"``
            (Ŵ frozen).
        learning_regressor: ``"previous"`` (S_e(k) with Y(k−1), docs/src/theory.md §6
            **[choice]**) or ``"current"`` (S_e(k) with Y(k), as printed).
        anti_windup: freeze learning for the step after a saturated torque (notify_applied).
        after_clip: the DNF state after a step whose torque the actuators clipped (beyond the
            paper, docs/src/theory.md §9.3): ``"realign"`` (default) moves x̂(k+1) by the DNF
            model's one-step response to the torque it did not get, q̂̇(k+1) += M̂⁻¹ (u − u_c)
            with M̂ = Σθ_i M̂_i (so S_e keeps measuring model error, not the clip);
            ``"assigned"`` keeps the paper's S_0(k+1) = r_0 S_0(k) whatever torque was
            applied (``DNFGains.paper()`` and ``tuned()``).
        use_un: include the NF-VSC term u_n (eq. (23)); ``False`` switches it off.
        a: a(k) ≡ a of q(k+1) = q(k) + a δ q̇(k) (§1 **[choice]**, 1 by default).
        theta_source: firing strengths θ(z) from the measured x (``"measured"``, §4
            **[choice]**) or from the DNF state x̂ (``"dnf"``).
        weight_init: Ŵ(0) = W_0 (``"w0"``) or W_0 + ``weight_init_scale``·N(0, 1) seeded by
            ``seed`` (``"random"``).
        weight_init_scale: standard deviation of the random initial ΔŴ.
        seed: seed of the random initial ΔŴ.
        delta: δ in seconds, must equal the model's δ; ``None`` → take the model's.
    """

    lam: PerJoint = 10.0  # Λ
    r0: PerJoint = 0.5  # r_0
    r: str | PerJoint = "exp"  # r
    eta: str | PerJoint = "auto"  # η
    eta_scale: float = 0.5  # κ of eta="auto"
    sigma: float = 2.5e-6  # σ
    alpha_M: str | float = "estimate"  # α_M
    alpha_M_margin: float = 1.0  # c: the sector's bound c α_M
    weight_bound: float | None = None  # p
    weight_bound_min: float = 0.02  # p_min
    weight_bound_max: float = 2.5  # p_max
    vsc_gain: float | None = None  # h (G = h I)
    vsc_gain_min: float = 2.5  # h_min
    vsc_gain_max: float = 16.5  # h_max
    alpha0: float = 0.999  # α_0
    vsc_adaptation: str = "adaptive"
    sector_denominator: str = "printed"
    learning_law: str = "normalized"
    learning_regressor: str = "previous"
    anti_windup: bool = True
    after_clip: str = "realign"
    use_un: bool = True
    a: PerJoint = 1.0  # a(k)
    theta_source: str = "measured"
    weight_init: str = "w0"
    weight_init_scale: float = 1e-3
    seed: int = 0
    delta: float | None = None  # δ

    # ------------------------------------------------------------------ constructors
    @classmethod
    def paper(cls, **overrides: Any) -> DNFGains:
        """The paper's gains for the two-link arm (Section IV, eqs. (32)–(33)).

        See docs/src/theory.md §8.

        These values were chosen (by the paper) for δ = 20 ms on that arm; at another δ they
        are not the paper's design (a δ λ_l and r = exp(−δΛ) change with δ), so a δ sweep that
        keeps them changes two things at once. ``delta=0.02`` is set: pass ``delta=...`` to use
        them at another period anyway.

        Λ = diag(23, 25), α_M = 0.01, η = diag(15, 40), σ = 2.5e−6, r_0 = diag(0.091, 0.091),
        α_0 = 0.999, p ∈ [0.02, 2.5], h ∈ [2.5, 16.5], δ = 0.02 s, and r = r_0 (the paper does
        not give r; with its α_M = 0.01 the choice r = exp(−δΛ) makes the sector so thin that
        u_n chatters on the shipped arm), and ``after_clip="assigned"`` (the paper's DNF state
        whatever torque was applied). The other choices keep the class defaults (normalized
        learning); ``overrides`` replace any field.
        """
        values: dict[str, Any] = {
            "r": "r0",
            "lam": (23.0, 25.0),
            "r0": (0.091, 0.091),
            "eta": (15.0, 40.0),
            "sigma": 2.5e-6,
            "alpha_M": 0.01,
            "weight_bound_min": 0.02,
            "weight_bound_max": 2.5,
            "vsc_gain_min": 2.5,
            "vsc_gain_max": 16.5,
            "alpha0": 0.999,
            "delta": 0.02,
            "after_clip": "assigned",
        }
        values.update(overrides)
        return cls(**values)

    @classmethod
    def tuned(cls, **overrides: Any) -> DNFGains:
        """Gains tuned on the shipped two-link arm (docs/src/theory.md §8).

        The paper's Λ, η, σ, r_0 and p/h ranges with α_M estimated from the model (the
        paper's 0.01 is below the shipped arm's max ‖M⁻¹‖ = 0.052), r = diag(exp(−δ λ_l)) and
        the normalized learning law: on the paper's experiments this cuts the last-10-s RMS
        error about 2.5-fold against r = r_0 (``benchmarks/ablation.py``; docs/src/results.md).
        """
        values: dict[str, Any] = {"alpha_M": "estimate", "r": "exp", "learning_law": "normalized"}
        values.update(overrides)
        return cls.paper(**values)

    def replace(self, **changes: Any) -> DNFGains:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ validation
    def __post_init__(self) -> None:
        self._check_types()
        lam = as_vector(self.lam, None, "DNFGains.lam", finite=True)
        if np.any(lam <= 0):
            raise ConfigError(f"DNFGains.lam (Λ) must be > 0, got {_fmt(lam)}")
        r0 = as_vector(self.r0, None, "DNFGains.r0", finite=True)
        if np.any((r0 <= 0) | (r0 >= 1)):
            raise ConfigError(f"DNFGains.r0 (r_0) must lie in (0, 1), got {_fmt(r0)}")
        if isinstance(self.r, str):
            _choice("r", self.r, R_CHOICES)
        else:
            r = as_vector(self.r, None, "DNFGains.r", finite=True)
            if np.any((r <= 0) | (r >= 1)):
                raise ConfigError(f"DNFGains.r (r) must lie in (0, 1), got {_fmt(r)}")
        if isinstance(self.eta, str):
            _choice("eta", self.eta, ("auto",))
        else:
            eta = as_vector(self.eta, None, "DNFGains.eta", finite=True)
            if np.any(eta <= 0):
                raise ConfigError(f"DNFGains.eta (η) must be > 0 or 'auto', got {_fmt(eta)}")
        if not 0 < self.eta_scale < 1:
            raise ConfigError(f"DNFGains.eta_scale (κ) must lie in (0, 1), got "
                              f"{self.eta_scale!r}")
        if not (math.isfinite(self.sigma) and self.sigma >= 0):
            raise ConfigError(f"DNFGains.sigma (σ) must be ≥ 0, got {self.sigma!r}")
        if self.sigma >= 1:
            raise ConfigError(
                f"DNFGains.sigma (σ) must be < 1 (a leak per step), got {self.sigma!r}"
            )
        if isinstance(self.alpha_M, str):
            _choice("alpha_M", self.alpha_M, ("estimate",))
        elif not (math.isfinite(self.alpha_M) and self.alpha_M > 0):
            raise ConfigError(
                f"DNFGains.alpha_M (α_M) must be > 0 or 'estimate', got {self.alpha_M!r}"
            )
        if not (math.isfinite(self.alpha_M_margin) and self.alpha_M_margin >= 1):
            raise ConfigError(f"DNFGains.alpha_M_margin (c) must be ≥ 1, got "
                              f"{self.alpha_M_margin!r}")
        self._check_vsc()
        _choice("vsc_adaptation", self.vsc_adaptation, VSC_ADAPTATIONS)
        _choice("sector_denominator", self.sector_denominator, SECTOR_DENOMINATORS)
        _choice("learning_law", self.learning_law, LEARNING_LAWS)
        _choice("learning_regressor", self.learning_regressor, LEARNING_REGRESSORS)
        _choice("theta_source", self.theta_source, THETA_SOURCES)
        _choice("weight_init", self.weight_init, WEIGHT_INITS)
        _choice("after_clip", self.after_clip, AFTER_CLIP)
        a = as_vector(self.a, None, "DNFGains.a", finite=True)
        if np.any(a <= 0):
            raise ConfigError(f"DNFGains.a (a(k)) must be > 0, got {_fmt(a)}")
        if not (math.isfinite(self.weight_init_scale) and self.weight_init_scale >= 0):
            raise ConfigError(
                f"DNFGains.weight_init_scale must be ≥ 0, got {self.weight_init_scale!r}"
            )
        if self.delta is not None:
            positive_period(self.delta, "DNFGains.delta (δ)")

    def _check_types(self) -> None:
        """Scalars are real numbers, switches booleans, the seed an integer ≥ 0."""
        def real(value: Any) -> bool:
            return isinstance(value, numbers.Real) and not isinstance(value, bool)

        for name in ("sigma", "weight_bound_min", "weight_bound_max", "vsc_gain_min",
                     "vsc_gain_max", "alpha0", "weight_init_scale", "eta_scale",
                     "alpha_M_margin"):
            if not real(getattr(self, name)):
                raise ConfigError(f"DNFGains.{name} must be a number, got "
                                  f"{getattr(self, name)!r}")
        for name in ("weight_bound", "vsc_gain", "delta"):
            value = getattr(self, name)
            if value is not None and not real(value):
                raise ConfigError(f"DNFGains.{name} must be a number or None, got {value!r}")
        if not (isinstance(self.alpha_M, str) or real(self.alpha_M)):
            raise ConfigError(f"DNFGains.alpha_M (α_M) must be a number > 0 or 'estimate', "
                              f"got {self.alpha_M!r}")
        for name in ("anti_windup", "use_un"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"DNFGains.{name} must be True or False, got "
                                  f"{getattr(self, name)!r}")
        check_seed(self.seed, "DNFGains.seed")

    def _check_vsc(self) -> None:
        p_min, p_max = self.weight_bound_min, self.weight_bound_max
        h_min, h_max = self.vsc_gain_min, self.vsc_gain_max
        for name, value in (
            ("weight_bound_min", p_min),
            ("weight_bound_max", p_max),
            ("vsc_gain_min", h_min),
            ("vsc_gain_max", h_max),
        ):
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"DNFGains.{name} must be > 0, got {value!r}")
        if p_min > p_max:
            raise ConfigError(
                f"DNFGains.weight_bound_min (p_min={p_min!r}) exceeds weight_bound_max ({p_max!r})"
            )
        if h_min > h_max:
            raise ConfigError(
                f"DNFGains.vsc_gain_min (h_min={h_min!r}) exceeds vsc_gain_max ({h_max!r})"
            )
        p0, h0 = self.p_start, self.h_start
        if not p_min <= p0 <= p_max:
            raise ConfigError(
                f"DNFGains.weight_bound (p={p0!r}) must lie in [{p_min!r}, {p_max!r}]"
            )
        if not h_min <= h0 <= h_max:
            raise ConfigError(f"DNFGains.vsc_gain (h={h0!r}) must lie in [{h_min!r}, {h_max!r}]")
        if not 0 < self.alpha0 < 1:
            raise ConfigError(f"DNFGains.alpha0 (α_0) must lie in (0, 1), got {self.alpha0!r}")
        if self.sector_denominator == "derived":
            # h/p changes only where one of them is clipped, so its minimum over any run of
            # the adaptation is min(h0/p0, h_max/p_max, h_min/p_min) (constant: h0/p0).
            ratios = [h0 / p0]
            if self.vsc_adaptation == "adaptive":
                ratios += [h_max / p_max, h_min / p_min]
            if min(ratios) <= 1:
                raise ConfigError(
                    "DNFGains.sector_denominator='derived' needs g_l = h > p at every step "
                    f"(A_l ∝ 1/(g_l − p)); with p0={p0!r}, h0={h0!r}, p ∈ [{p_min!r}, {p_max!r}], "
                    f"h ∈ [{h_min!r}, {h_max!r}] the ratio h/p can reach {min(ratios):.4g} ≤ 1"
                )

    @property
    def p_start(self) -> float:
        """p at k = 0 (``weight_bound`` or p_min)."""
        return float(self.weight_bound_min if self.weight_bound is None else self.weight_bound)

    @property
    def h_start(self) -> float:
        """h at k = 0 (``vsc_gain`` or h_min)."""
        return float(self.vsc_gain_min if self.vsc_gain is None else self.vsc_gain)

    def resolve(self, n: int, delta: float, alpha_M_estimate: float | None = None, *,
                alpha_M_joints: Any = None) -> ResolvedGains:
        """Per-joint arrays for a model with n joints and period δ (checks what needs n, δ).

        Args:
            n: number of joints.
            delta: the model's δ (ModelMismatchError when ``self.delta`` differs).
            alpha_M_estimate: the model's α_M estimate (needed when ``alpha_M='estimate'``).
            alpha_M_joints: the model's per-joint max (M⁻¹)_ll (n,), for ``eta="auto"``;
                None: the global α_M stands in for every joint.

        Raises:
            ShapeError: a per-joint gain with neither 1 nor n entries.
            ModelMismatchError: δ differs from the model's.
            ConfigError: a δ λ_l outside (0, 2), or a missing α_M estimate.
        """
        if self.delta is not None and not math.isclose(self.delta, delta, rel_tol=1e-9):
            raise ModelMismatchError(
                f"DNFGains.delta (δ={self.delta!r} s) differs from the model's δ={delta!r} s; "
                "extract the model at the controller's δ or set delta=None"
            )
        lam = as_vector(self.lam, n, "DNFGains.lam", finite=True)
        r0 = as_vector(self.r0, n, "DNFGains.r0", finite=True)
        a = as_vector(self.a, n, "DNFGains.a", finite=True)
        adl = a * delta * lam
        if np.any((adl <= 0) | (adl >= 2)):
            bad = int(np.argmax((adl <= 0) | (adl >= 2)))
            raise ConfigError(
                f"DNFGains.lam (Λ): a δ λ_l must lie in (0, 2) for the DNF state to converge; "
                f"joint {bad}: a={a[bad]:.6g}, δ={delta:.6g}, λ={lam[bad]:.6g} → a δ λ="
                f"{adl[bad]:.6g}"
            )
        if isinstance(self.r, str):
            r = r0.copy() if self.r == "r0" else np.exp(-delta * lam)
        else:
            r = as_vector(self.r, n, "DNFGains.r", finite=True)
        if isinstance(self.alpha_M, str):
            if alpha_M_estimate is None or not (
                math.isfinite(alpha_M_estimate) and alpha_M_estimate > 0
            ):
                raise ConfigError(
                    "DNFGains.alpha_M='estimate' needs the model's alpha_M_estimate (> 0), got "
                    f"{alpha_M_estimate!r}"
                )
            alpha_M = float(alpha_M_estimate)
        else:
            alpha_M = float(self.alpha_M)
        if isinstance(self.eta, str):  # "auto": η_l = κ / (r_l α_M,l)
            scale = np.full(n, alpha_M)
            if alpha_M_joints is not None:
                scale = as_vector(alpha_M_joints, n, "DNFGains.alpha_M_joints", finite=True)
                if np.any(scale <= 0):
                    raise ConfigError(f"alpha_M_joints must be > 0, got {_fmt(scale)}")
            eta = self.eta_scale / (r * scale)
        else:
            eta = as_vector(self.eta, n, "DNFGains.eta", finite=True)
        return ResolvedGains(lam=lam, r0=r0, r=r, eta=eta, a=a,
                             alpha_M=alpha_M * float(self.alpha_M_margin), delta=delta)

    def check(self, model: SectorModel, *, x0: Any = None, xd0: Any = None, xd1: Any = None
              ) -> ConditionReport:
        """Check the learning law's step-size condition and (25b) on ``model`` before a run.

        Per joint (η_l r_l α_M,l) and with the global α_M, spectral norms; the printed law
        also at x(0) when given; says which gain to change
        (:func:`nfdi.control.conditions.check_conditions`, docs/src/theory.md §6).

        Returns:
            A :class:`~nfdi.control.conditions.ConditionReport` (``print`` it).
        """
        from nfdi.control.conditions import check_conditions

        return check_conditions(self, model, x0=x0, xd0=xd0, xd1=xd1)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable dict of every field (sequences as lists)."""
        return {f.name: jsonable(getattr(self, f.name), f"DNFGains.{f.name}")
                for f in dataclasses.fields(self)}
