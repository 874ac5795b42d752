"""The gain rule's DNN: its gains, the reference tube its RBF centres cover, Γ per joint.

    tube = reference_tube(arm)      # (q_lower, q_upper, v_lower, v_upper), each (n,)
    gains = dnn_gains(arm, w)       # {"lam", "K", "k_s", "eps", "gamma_D", ..., "tube"}

The part of :mod:`nfdi.study.gain_rule` (its step 4, the ``dnn`` row) that only the DNN
baseline (:class:`~nfdi.control.baselines.dnn.DNNController`, docs/src/theory.md §7) reads.
The paper's two-link DNN does not come from here: its hand-tuned preset
(:data:`nfdi.study.presets.HAND_TUNED`) keeps the 7 × 7 / 5⁴ grids over the paper's box and the
paper's scalar Γ.

**Tube.** The RBF centres cover the states the reference visits, not the whole state box (over
UR5's 4π-rad joint ranges, 512 Latin-hypercube centres are 4.4 rad wide and every feature
changes by about 13 % along its 0.6-rad path):

    q ∈ [min q_d − μ_q, max q_d + μ_q],   q̇ ∈ [min q̇_d − μ_v, max q̇_d + μ_v]

per joint, the ranges over the reference's first :data:`TUBE_SPAN` s
(:data:`TUBE_SAMPLES` samples of q_d(t), q̇_d(t) — of the reference, never of a run), clipped
to the state box. μ_q = :data:`TUBE_MARGIN_Q` = 0.1 rad is the suite's initial position error
(``ArmSetup.initial_offset``); μ_v = :data:`TUBE_MARGIN_V` = 15/8 · μ_q / T_s = 0.375 rad/s is
the peak velocity of the soft start's quintic blend of that error over T_s = 0.5 s
(``nfdi.study.setup.SOFT_START``). On the suite's sine (q_c ± a, a ≤ 0.3 rad at 1 rad/s) the
tube is q_c ± (a + 0.1) rad, ±(a + 0.375) rad/s; the tuning reference (a ≤ 0.2 rad at
1.7 rad/s, :func:`nfdi.bench.tuning.tuning_reference`, the same centre) lies inside it. Without
a reference the tube is the state box (the former rule). Widths: the grid spacing on a
two-joint arm (7 × 7, 5⁴ grids as the paper's); on 6–7 joints (512 Latin-hypercube centres per
layer) the spacing side / 512^{1/d} stretched until every point of the tube lies within one
width of a centre (``lhs_widths="cover"``, :meth:`~nfdi.control.baselines.RBFLayer.covering`:
×1.4–1.7 — at the bare spacing a point of the 12-D (q, q̇) tube is up to 1.7 widths from every
centre and its features are at most e^{-2.9}).

**Γ per joint.** Γ_X,l = Γ_X⁰ m_l (ω₀/ω̄)^p (Γ⁰ = the paper's 13, 12, 25; p = 4, 4, 1;
ω₀ = 5 rad/s its Λ; ω̄ the mean scaled bandwidth): the rate of row l of D̂, Ĉ and of Ĝ_l, in
proportion to joint l's apparent inertia m_l (the one the rule's K = 2 m ω uses), so every row
learns the same acceleration per unit of r_f. The lightest joint keeps the former scalar rule's
Γ (which set one Γ for every row from m₀ = min_l m_l); the heaviest gets max m / min m times it
(UR5: ≈ 10³). A Γ per row keeps Ge–Lee–Harris' Lyapunov function
½ r_fᵀ D r_f + ½ Σ_k θ̃_kᵀ Γ_k⁻¹ θ̃_k, so the design's stability argument stands.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.errors import ConfigError

if TYPE_CHECKING:  # annotations only
    from nfdi.study.gain_rule import ArmScales

__all__ = [
    "DNN_EPS",
    "DNN_KS_PER_EFFORT",
    "DNN_OMEGA0",
    "DNN_RATES",
    "TUBE_MARGIN_Q",
    "TUBE_MARGIN_V",
    "TUBE_SAMPLES",
    "TUBE_SPAN",
    "dnn_gains",
    "reference_range",
    "reference_tube",
]

#: DNN learning rates per unit of inertia (the paper's Γ_D, Γ_C, Γ_G).
DNN_RATES = (13.0, 12.0, 25.0)
#: ω₀ (rad/s): the paper's DNN Λ, at which its rates DNN_RATES were set.
DNN_OMEGA0 = 5.0
#: DNN robust gain per unit of effort limit (k_s = 0.005 τ_max).
DNN_KS_PER_EFFORT = 0.005
#: ε (rad/s) of the DNN's smooth sign tanh(r_f / ε).
DNN_EPS = 0.05
#: μ_q (rad): the tube's position margin, the suite's initial error (ArmSetup.initial_offset).
TUBE_MARGIN_Q = 0.1
#: μ_v (rad/s): the tube's velocity margin, the peak velocity 15/8 μ_q / T_s of the soft
#: start's quintic blend of μ_q over T_s = 0.5 s.
TUBE_MARGIN_V = 15.0 / 8.0 * TUBE_MARGIN_Q / 0.5
#: The reference's span (s) and samples over which the tube's ranges are taken.
TUBE_SPAN, TUBE_SAMPLES = 10.0, 1001


def reference_range(reference: Any, span: float = TUBE_SPAN,
                    samples: int = TUBE_SAMPLES) -> np.ndarray:
    """[min q_d; max q_d; min q̇_d; max q̇_d] (4, n) over the reference's first ``span`` s
    (its duration where shorter), at ``samples`` instants."""
    end = span if reference.duration is None else min(span, float(reference.duration))
    q_d, v_d, _ = reference.sample(np.linspace(0.0, end, samples))
    return np.stack([q_d.min(axis=0), q_d.max(axis=0), v_d.min(axis=0), v_d.max(axis=0)])


def reference_tube(arm: ArmScales) -> tuple[np.ndarray, ...]:
    """(q_lower, q_upper, v_lower, v_upper) of the RBF centres: the reference's ranges widened
    by μ_q, μ_v and clipped to the state box (the box itself without a reference).

    Raises:
        ConfigError: a joint whose tube is empty or a point once clipped (the reference lies
            outside the state box there), naming the joint and both ranges.
    """
    box = (arm.q_lower, arm.q_upper, arm.v_lower, arm.v_upper)
    if arm.reference_range is None:
        return tuple(np.array(b, dtype=float) for b in box)
    lo_q, hi_q, lo_v, hi_v = arm.reference_range
    tube = (np.maximum(lo_q - TUBE_MARGIN_Q, box[0]), np.minimum(hi_q + TUBE_MARGIN_Q, box[1]),
            np.maximum(lo_v - TUBE_MARGIN_V, box[2]), np.minimum(hi_v + TUBE_MARGIN_V, box[3]))
    for kind, (lo, hi), (b_lo, b_hi), (r_lo, r_hi) in (
            ("q", tube[:2], box[:2], (lo_q, hi_q)), ("q̇", tube[2:], box[2:], (lo_v, hi_v))):
        for l in np.flatnonzero(~(hi > lo)):
            raise ConfigError(
                f"{arm.name}: the DNN's reference tube is empty on joint {l} ({kind}): the "
                f"reference spans [{r_lo[l]:.4g}, {r_hi[l]:.4g}], the state box "
                f"[{b_lo[l]:.4g}, {b_hi[l]:.4g}]; give a reference inside the box")
    return tube


def dnn_gains(arm: ArmScales, w: np.ndarray, rates: float | None = None) -> dict[str, Any]:
    """The DNN's gains at the scaled bandwidth ω_c = ``w`` (n,) (module docstring;
    :mod:`nfdi.study.gain_rule`, step 4): Λ = ω, K = 2 m ω, k_s, ε, Γ_D, Γ_C, Γ_G per joint
    (times ``rates``, the second knob; None: 1) and the tube of the centres."""
    effort = np.where(np.isfinite(arm.effort), arm.effort, 1000.0)
    m = arm.inertia
    ratio = DNN_OMEGA0 / float(np.mean(w))
    knob = 1.0 if rates is None else float(rates)
    g_d, g_c, g_g = (knob * rate * m * ratio**p
                     for rate, p in zip(DNN_RATES, (4, 4, 1), strict=True))
    K = 2 * m * w
    k_s = np.minimum(DNN_KS_PER_EFFORT * effort, 0.5 * DNN_EPS * K)
    tube = tuple(tuple(float(f"{v:.4g}") for v in side) for side in reference_tube(arm))
    return {"lam": w, "K": K, "k_s": k_s, "eps": DNN_EPS,
            "gamma_D": g_d, "gamma_C": g_c, "gamma_G": g_g, "tube": tube, "lhs_widths": "cover"}
