"""The gain rule: every controller's gains from the arm, the period δ and one bandwidth scale.

One design rule for every arm (docs/src/architecture.md, nfdi.study), read from the nominal
model only — never typed per robot:

1. **Inertia the family's torque sees**, floored at 10⁻⁶ of its largest entry:

   - the *model-based inversions* (``ct``, ``dct``, ``dnf``: their feedback torque is
     D̂(q) times a commanded acceleration) use m_l = max_q ‖row_l D̂(q)‖₁ (kg·m²) over the
     reference (:func:`reference_positions`; q_c alone where no reference is given): on an
     error e_ref on every joint they command at most ‖row_l D̂‖₁ ω² e_ref on joint l;
   - the *PD-type* laws (``pd-g``, ``slotine-li``, ``dnn``: a torque gain K = m ω per joint)
     keep the apparent inertia m_l = 1 / (D̂(q_c)⁻¹)_ll, the inverse of the per-step velocity
     response δ (D̂⁻¹)_ll to a torque on joint l, which is what bounds a sampled loop's gain
     (D̂_ll overstates it wherever joints couple: Panda's coaxial joints 1 and 3 at mid-range,
     D̂_11 = 1.46, m_1 = 0.037 kg·m²; PD+g with m = D̂_ll saturates Panda on 100 % of steps).

2. **Base bandwidth** per joint, the smaller of a sampling bound and an effort bound:

       ω_l(δ) = min( 1 / (5 δ),  sqrt( max(τ_max,l − ḡ_l, 0.1 τ_max,l) / (m_l e_ref) ) )

   with e_ref = 0.1 rad and ḡ_l = max |ĝ_l(q)| over the reference: ω δ ≤ 0.2 (the
   computed-torque design's ω = 10 rad/s at δ = 20 ms), and a stiffness m_l ω² that spends
   the torque left after gravity on an e_ref error. The effort bound does not depend on δ, so
   below the δ where it binds, a faster sampling keeps the same gains.
3. **One scale per (arm, controller)**, ω_c,l = s_c ω_l, tuned once at the arm's default δ
   (:mod:`nfdi.bench.tuning`); at another δ the rule re-derives the gains from the same s_c.
4. **Gains** from ω = ω_c (ζ = 1):

   ==============  ==========================================================================
   ``ct``          K_p = ω², K_v = 2ζω (s⁻², s⁻¹: the inertia is in the model's rnea)
   ``dct``         Λ = ω, r = exp(−δ ω): S contracts per period as e^(−Λt) would
   ``pd-g``        K_p = m ω², K_d = 2ζ m ω
   ``slotine-li``  Λ = ω, K_D = 2 m ω, Γ_ii = π̄_i² / (T_a Σ_l m_l ω_l³ e_a²): parameter i
                   moves by its own magnitude π̄_i in T_a = 1 s when the error is e_a = 0.01 rad
                   (π̄_i = |π_i| of the nominal model floored at 10⁻⁶ max_i |π_i|)
   ``dnn``         Λ = ω, K = 2 m ω, ε = 0.05, k_s = min(0.005 τ_max, ε K / 2) (5 N·m at
                   1000 N·m; the smooth sign's slope k_s/ε at most K/2 — 0.005 τ_max alone
                   makes UR10's 5·10⁻⁴ kg·m² wrist chatter and diverge at δ = 5 ms);
                   Γ_D,l, Γ_C,l = (13, 12) · m_l (ω₀/ω̄)⁴, Γ_G,l = 25 m_l (ω₀/ω̄) per joint
                   (row l of D̂, Ĉ, Ĝ): the paper's rates per unit of inertia at its
                   Λ = ω₀ = 5 rad/s, carried to the mean bandwidth ω̄ (the D̂ update grows
                   with q̈_r² ∝ ω⁴) and ∝ m_l, so Γ_heaviest / Γ_lightest = max m / min m;
                   RBF centres over the reference tube q_d ± 0.1 rad, q̇_d ± 0.375 rad/s
                   (:mod:`nfdi.study.dnn_rule`)
   ``dnf``         Λ = ω, r₀ = exp(−δ ω) (the DNF state contracts as the metric does); every
                   other field the DNFGains default
   ``pid-g``       K_p = m ω², K_d = 2ζ m ω, K_i = κ m ω³ (κ = 0.3; the integral's clamp
                   K_i z_max = K_p e_ref)
   ``ct-i``        K_p = ω², K_v = 2ζω, K_i = κ ω³ (κ = 0.3 < 2, Routh's bound at ζ = 1)
   ``ct-dob``      K_p = ω², K_v = 2ζω, ω_Q,l = min(N_Q ω_c,l, α_Q / δ) (N_Q = 2, α_Q = 0.5),
                   then lowered by the factory's stability check of the observer loop
                   (:func:`nfdi.control.baselines.disturbance_observer.observer_radius`)
   ``tdc``         M̄ = μ m (μ = 0.5 < 2: the time-delay estimate's stability), K_p = ω²,
                   K_v = 2ζω
   ``smc``         Λ = ω, k = ½ m ω² e_ref (half the effort bound's torque), φ = φ_r ω e_ref
                   (φ_r = 0.1: the s of a 0.01-rad error), so the layer's gain is k/φ = 5 m ω
   ==============  ==========================================================================

   Each family has a second knob (:data:`SECOND_AXIS`), given to :func:`derive_gains` as
   ``axis`` (None: the default above, the gains unchanged); the tuning search tries four
   values of it beside the scales: ζ (``ct``, ``pd-g``, ``tdc``: K_v or K_d = 2ζ…), the rate
   ρ of r = exp(−ρ δ ω) (``dct``) and of r₀ (``dnf``), a factor on Γ (``slotine-li``) and on
   the three learning rates (``dnn``), κ (``pid-g``, ``ct-i``), N_Q (``ct-dob``), φ_r
   (``smc``).

   r and r₀ use the scaled ω_c = Λ (not the base ω_l): with s_c the discrete designs keep
   their continuous reading S(t) ∝ e^(−Λt). (Until nfdi 0.1's rule: r = r₀ = exp(−12 δ ω_l),
   0.091 at the sampling bound — on a pure position error a one-step inversion with that r
   commands (1 − r) Λ / δ ≈ 4.5 Λ² of acceleration there, against (1 − e^(−Λδ)) Λ / δ < Λ²
   now, and it diverged at the first step on so100.)

Gains are rounded to 4 significant digits. Hand-tuned gains (the shipped two-link arm's,
docs/src/theory.md §8 and the baselines' docstrings) enter as *explicit* presets
(:mod:`nfdi.study.presets`): at their own δ they are returned unchanged; at another δ the rule
rescales them by the ratio ρ_l = ω_l(δ) / ω_l(δ₀) of the family's base bandwidths —
bandwidths and torque gains × ρ, stiffnesses × ρ², per-step contractions r → r^(ρ δ / δ₀),
learning rates unchanged.

:func:`nfdi.study.delay_margin.one_step_margin` reports, for the one-step inversions (``dct``,
``dnf``), the spectral radius of their sampled loop with one period of delay and the priors'
worst inertia error (a check reported beside the gains, not a constraint on them).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from nfdi.errors import ConfigError, InvalidChoiceError
from nfdi.study.dnn_rule import dnn_gains

__all__ = [
    "E_REF",
    "FAMILIES",
    "INVERSION_FAMILIES",
    "SECOND_AXIS",
    "ArmScales",
    "base_bandwidth",
    "derive_gains",
    "family_of",
    "reference_positions",
    "rescale_gains",
]

#: e_ref (rad): the error on which the effort bound of ω spends the torque left after gravity.
E_REF = 0.1
#: ω δ at the sampling bound of ω (1 / (5 δ)).
OMEGA_DELTA = 0.2
#: Families whose feedback torque is D̂(q) times a commanded acceleration: their effort bound
#: uses max ‖row_l D̂(q)‖₁ along the reference (the others the apparent inertia).
INVERSION_FAMILIES = frozenset({"ct", "dct", "dnf", "ct-i", "ct-dob"})
#: Reference samples of the effort bound: its first REFERENCE_SPAN s, REFERENCE_SAMPLES times.
REFERENCE_SPAN, REFERENCE_SAMPLES = 10.0, 101
#: ζ, the damping ratio of the PD-type designs.
ZETA = 1.0
#: Slotine–Li adaptation: T_a (s) and e_a (rad) of Γ.
SL_ADAPT_TIME, SL_ADAPT_ERROR = 1.0, 0.01
#: κ of the integral terms (K_i = κ ω³ per unit of inertia).
KAPPA = 0.3
#: N_Q, α_Q of the observer bandwidth ω_Q = min(N_Q ω, α_Q / δ).
OBSERVER_RATIO, OBSERVER_ALPHA = 2.0, 0.5
#: μ of the time-delay controller's M̄ = μ m.
TDC_MU = 0.5
#: SMC: k = SMC_K m ω² e_ref, φ = SMC_PHI ω e_ref.
SMC_K, SMC_PHI = 0.5, 0.1
#: The second knob of each family with its default: the tuning search's second axis.
SECOND_AXIS: dict[str, tuple[str, float]] = {
    "ct": ("zeta", ZETA), "pd-g": ("zeta", ZETA), "tdc": ("zeta", ZETA),
    "dct": ("r_rate", 1.0), "dnf": ("r0_rate", 1.0),
    "slotine-li": ("gamma_ratio", 1.0), "dnn": ("rate_ratio", 1.0),
    "pid-g": ("kappa", KAPPA), "ct-i": ("kappa", KAPPA),
    "ct-dob": ("observer_ratio", OBSERVER_RATIO), "smc": ("phi_ratio", SMC_PHI),
}
#: The families whose gains come from :func:`_practitioner_gains`.
_PRACTITIONERS = ("pid-g", "ct-i", "ct-dob", "tdc", "smc")
_DIGITS = 4

#: Controller family of each registry name (the ``-1ms`` variants share their gains).
FAMILIES: dict[str, str] = {
    "dnf": "dnf", "dnf-hand": "dnf",
    "dnn": "dnn", "dnn-1ms": "dnn",
    "ct-exact": "ct", "ct-nominal": "ct", "ct-perturbed": "ct",
    "dct-exact": "dct", "dct-perturbed": "dct",
    "pd-g": "pd-g",
    "slotine-li": "slotine-li", "slotine-li-1ms": "slotine-li",
    "pid-g": "pid-g", "ct-i": "ct-i", "ct-dob": "ct-dob", "tdc": "tdc", "smc": "smc",
}

# exponent of ρ for each gain of an explicit preset; "r" marks a per-step contraction
_DIMENSION: dict[str, dict[str, int | str]] = {
    "ct": {"kp": 2, "kv": 1},
    "dct": {"lam": 1, "r": "r"},
    "pd-g": {"kp": 2, "kd": 1},
    "slotine-li": {"lam": 1, "kd": 1},
    "dnn": {"lam": 1, "K": 1},
    "dnf": {"lam": 1, "r0": "r"},
    "pid-g": {"kp": 2, "kd": 1, "ki": 3},
    "ct-i": {"kp": 2, "kv": 1, "ki": 3},
    "ct-dob": {"kp": 2, "kv": 1, "omega_q": 1},
    "tdc": {"kp": 2, "kv": 1},
    "smc": {"lam": 1, "k": 2, "phi": 1},
}


def family_of(controller: str) -> str:
    """The gain family of a registry controller name (``ct-perturbed`` → ``ct``)."""
    try:
        return FAMILIES[controller]
    except KeyError:
        raise InvalidChoiceError("controller of the gain rule", controller, FAMILIES) from None


@dataclass(frozen=True)
class ArmScales:
    """What the rule reads from an arm's nominal model (all arrays read-only).

    Attributes:
        name: the arm's name.
        inertia: the apparent inertia m_l = 1 / (D̂(q_c)⁻¹)_ll (n,), floored.
        effort: τ_max,l (n,) (``inf`` where unlimited).
        gravity: ḡ_l = max |ĝ_l(q)| over the reference (n,) (at q_c without one).
        parameters: π̄ (10n,), |π_i| floored at 10⁻⁶ max_i |π_i|.
        q_lower, q_upper, v_lower, v_upper: the state box (n,) each (for the DNN's RBFs).
        row_inertia: max ‖row_l D̂(q)‖₁ over the reference (n,), floored (the inversion
            families' inertia); None: ``inertia`` stands in.
        reference_range: [min q_d; max q_d; min q̇_d; max q̇_d] (4, n) of the reference (the
            DNN's tube, :func:`nfdi.study.dnn_rule.reference_range`); None: no reference.
    """

    name: str
    inertia: np.ndarray
    effort: np.ndarray
    gravity: np.ndarray
    parameters: np.ndarray
    q_lower: np.ndarray
    q_upper: np.ndarray
    v_lower: np.ndarray
    v_upper: np.ndarray
    row_inertia: np.ndarray | None = None
    reference_range: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.inertia.size)

    @classmethod
    def from_robot(cls, robot: Any, box: Any, q_centre: Any = None, *,
                   reference_q: Any = None, effort: Any = None,
                   reference_range: Any = None) -> ArmScales:
        """Read m, τ_max, ḡ, π̄ from ``robot`` at ``q_centre`` (and along ``reference_q``) and
        the bounds of ``box``.

        Args:
            robot: the nominal :class:`nfdi.Robot`.
            box: a :class:`~nfdi.fuzzy.box.StateBox` (q and q̇ bounds).
            q_centre: q_c (n,); None: the middle of the position limits (0 where unlimited).
            reference_q: positions (N, n) along the reference (:func:`reference_positions`)
                for the row norms of D̂ and the gravity; None: q_c alone.
            effort: τ_max (n,) or a scalar in place of the URDF efforts (a scenario's
                ``effort_limit``); None: ``robot.effort_limit``.
            reference_range: the reference's ranges (4, n) for the DNN's tube; None: none.
        """
        lo, hi = np.asarray(robot.position_lower), np.asarray(robot.position_upper)
        if q_centre is None:
            q_centre = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
        q_c = np.asarray(q_centre, dtype=float)
        m = 1.0 / np.diag(np.linalg.inv(robot.inertia(q_c)))
        m = np.maximum(m, 1e-6 * m.max())
        path = q_c[None] if reference_q is None else np.asarray(reference_q, dtype=float)
        rows = np.max([np.abs(robot.inertia(q)).sum(axis=1) for q in path], axis=0)
        rows = np.maximum(rows, 1e-6 * rows.max())
        gravity = np.max([np.abs(robot.gravity(q)) for q in path], axis=0)
        pi = np.abs(robot.inertial_parameters())
        pi = np.maximum(pi, 1e-6 * pi.max())
        tau = robot.effort_limit if effort is None else effort
        arrays = {
            "inertia": m, "effort": np.broadcast_to(np.asarray(tau, dtype=float), m.shape),
            "gravity": gravity, "parameters": pi,
            "q_lower": box.q_lower, "q_upper": box.q_upper,
            "v_lower": box.v_lower, "v_upper": box.v_upper, "row_inertia": rows,
        }
        if reference_range is not None:
            arrays["reference_range"] = reference_range
        frozen = {}
        for key, value in arrays.items():
            arr = np.array(value, dtype=float)
            arr.setflags(write=False)
            frozen[key] = arr
        return cls(name=str(robot.name), **frozen)


def reference_positions(reference: Any, span: float = REFERENCE_SPAN,
                        samples: int = REFERENCE_SAMPLES) -> np.ndarray:
    """q_d at ``samples`` instants over the reference's first ``span`` s (its duration where
    shorter): the positions the effort bound is checked along (N, n)."""
    end = span if reference.duration is None else min(span, float(reference.duration))
    q_d, _, _ = reference.sample(np.linspace(0.0, end, samples))
    return q_d


def family_inertia(arm: ArmScales, family: str | None) -> np.ndarray:
    """The inertia of the family's effort bound: the row norms for the inversion families
    (:data:`INVERSION_FAMILIES`), the apparent inertia otherwise (module docstring, step 1)."""
    if family in INVERSION_FAMILIES and arm.row_inertia is not None:
        return arm.row_inertia
    return arm.inertia


def base_bandwidth(arm: ArmScales, delta: float, family: str | None = None) -> np.ndarray:
    """ω_l(δ) = min(1/(5δ), sqrt(max(τ_max − ḡ, 0.1 τ_max) / (m e_ref))) (n,), rad/s, with m
    the family's inertia (:func:`family_inertia`; None: the apparent inertia)."""
    _check_delta(delta)
    torque = np.maximum(arm.effort - arm.gravity, 0.1 * arm.effort)
    with np.errstate(invalid="ignore"):
        effort_bound = np.sqrt(torque / (family_inertia(arm, family) * E_REF))
    effort_bound = np.where(np.isnan(effort_bound), np.inf, effort_bound)
    return np.minimum(OMEGA_DELTA / delta, effort_bound)


def derive_gains(family: str, arm: ArmScales, delta: float, scale: float,
                 axis: float | None = None) -> dict[str, Any]:
    """The rule's gains of ``family`` (keyword arguments of its controller or DNFGains).

    Args:
        family: ``ct``, ``dct``, ``pd-g``, ``slotine-li``, ``dnn``, ``dnf``, ``pid-g``,
            ``ct-i``, ``ct-dob``, ``tdc`` or ``smc``.
        arm: the arm's :class:`ArmScales`.
        delta: control period δ (s).
        scale: s_c > 0, the bandwidth scale (ω_c = s_c ω).
        axis: the family's second knob (:data:`SECOND_AXIS`; None: its default).

    Returns:
        Per-joint gains as tuples (rounded to 4 significant digits), scalars as floats.
    """
    if not (math.isfinite(scale) and scale > 0):
        raise ConfigError(f"bandwidth scale must be > 0, got {scale!r}")
    if family not in _DIMENSION:
        raise ConfigError(f"unknown gain family {family!r}; known: {', '.join(_DIMENSION)}")
    w = scale * base_bandwidth(arm, delta, family)  # ω_c
    m = arm.inertia
    knob = _knob(family, axis)
    r0 = np.exp(-delta * w) if axis is None else np.exp(-knob * delta * w)  # r = r₀
    if family == "ct":
        out = {"kp": w**2, "kv": 2 * knob * w}
    elif family == "dct":
        out = {"lam": w, "r": r0}
    elif family == "pd-g":
        out = {"kp": m * w**2, "kd": 2 * knob * m * w}
    elif family == "slotine-li":
        load = SL_ADAPT_TIME * float(np.sum(m * w**3)) * SL_ADAPT_ERROR**2
        gamma = arm.parameters**2 / load
        out = {"lam": w, "kd": 2 * m * w, "gamma": gamma if axis is None else knob * gamma}
    elif family == "dnn":
        out = dnn_gains(arm, w, None if axis is None else knob)
    elif family in _PRACTITIONERS:
        out = _practitioner_gains(family, arm, delta, w, knob)
    else:  # dnf
        out = {"lam": w, "r0": r0}
    return {key: _rounded(value) for key, value in out.items()}


def _knob(family: str, axis: float | None) -> float:
    """The family's second knob: ``axis``, else its default (:data:`SECOND_AXIS`)."""
    knob = SECOND_AXIS[family][1] if axis is None else float(axis)
    if not (math.isfinite(knob) and knob > 0):
        raise ConfigError(f"{SECOND_AXIS[family][0]} of {family} must be > 0, got {axis!r}")
    return knob


def _practitioner_gains(family: str, arm: ArmScales, delta: float, w: np.ndarray,
                        knob: float) -> dict[str, Any]:
    """The gains of pid-g, ct-i, ct-dob, tdc and smc (module docstring, step 4)."""
    m = arm.inertia
    if family == "pid-g":
        return {"kp": m * w**2, "kd": 2 * ZETA * m * w, "ki": knob * m * w**3}
    if family == "ct-i":
        return {"kp": w**2, "kv": 2 * ZETA * w, "ki": knob * w**3}
    if family == "ct-dob":
        return {"kp": w**2, "kv": 2 * ZETA * w,
                "omega_q": np.minimum(knob * w, OBSERVER_ALPHA / delta)}
    if family == "tdc":
        return {"mbar": TDC_MU * m, "kp": w**2, "kv": 2 * knob * w}
    k = SMC_K * m * w**2 * E_REF  # smc
    return {"lam": w, "k": k, "phi": knob * w * E_REF}


def rescale_gains(family: str, gains: Mapping[str, Any], arm: ArmScales, delta0: float,
                  delta: float) -> dict[str, Any]:
    """Explicit (hand-tuned) gains set at δ₀, carried to δ by ρ_l = ω_l(δ) / ω_l(δ₀).

    At δ = δ₀ the gains come back unchanged (the same objects). Gains the rule does not scale
    (learning rates, k_s, ε, the box) are kept.
    """
    if math.isclose(delta, delta0, rel_tol=1e-12):
        return dict(gains)
    dims = _DIMENSION.get(family)
    if dims is None:
        raise ConfigError(f"unknown gain family {family!r}; known: {', '.join(_DIMENSION)}")
    rho = base_bandwidth(arm, delta, family) / base_bandwidth(arm, delta0, family)
    out = dict(gains)
    for key, power in dims.items():
        if key not in gains:
            continue
        value = np.broadcast_to(np.asarray(gains[key], dtype=float), (arm.n,))
        if power == "r":
            value = value ** (rho * delta / delta0)
        else:
            value = value * rho ** int(power)
        out[key] = _rounded(value)
    return out


def _rounded(value: Any) -> Any:
    """Round to 4 significant digits: floats stay floats, arrays become tuples."""
    if isinstance(value, (tuple, list)) and value and isinstance(value[0], (tuple, list)):
        return value
    if isinstance(value, str) or value is None:
        return value
    arr = np.asarray(value, dtype=float)
    flat = [float(f"{v:.{_DIGITS}g}") for v in arr.reshape(-1)]
    return flat[0] if arr.ndim == 0 else tuple(flat)


def _check_delta(delta: float) -> None:
    if not (isinstance(delta, (int, float)) and math.isfinite(delta) and delta > 0):
        raise ConfigError(f"delta (δ) must be > 0, got {delta!r}")
