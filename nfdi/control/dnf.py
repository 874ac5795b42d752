"""The DNF dynamic-inversion adaptive controller (docs/src/theory.md §3–§6, paper eqs. (5)–(25)).

Per control step k, with θ = θ(z(x(k))) the firing strengths of the model's antecedents and
M̂_i = M_i^0 + ΔM̂_i, Â_i = A_i^0 + ΔÂ_i, b̂_i = b_i^0 + Δb̂_i the rule estimates:

    S = C (x − x_d),  S_0 = C (x̂ − x_d),  S_e = C x̃,  x̃ = x − x̂,  C = [Λ, I]   (5),(12),(18)
    h  = (a Λ δ − I) q̇ + r̄ S + C (x_d(k) − x_d(k+1)),  r̄ = I − r                (8)
    ĥ  = (a Λ δ − I) q̂̇ + r̄_0 S_0 + C (x_d(k) − x_d(k+1)),  r̄_0 = I − r_0      (14)
    h̄  = h + (r − r_0) S_0
    u_Ic = −Σ θ_i (M_i^0 ĥ + A_i^0 x̂ + b_i^0),  u_Ia = −Σ θ_i (ΔM̂_i ĥ + ΔÂ_i x̂ + Δb̂_i)  (16)
    u_p  = −Σ θ_i (M̂_i ((a Λ δ − I) q̇_e + r̄ S_e) + Â_i x̃)                     (20)
    Y    = [θ ⊗ h̄; θ ⊗ x; θ],  Ŵ = [ΔM̂_1 … ΔM̂_m, ΔÂ_1 … ΔÂ_m, Δb̂_1 … Δb̂_m]     (22)
    u_n  = −p_a G sat(S_e / A),  p_a = Σ |y_j|,  A_l = α_M (p + g_l)² p_a / (2 r_l g_l)   (23)
    u    = u_Ic + u_Ia + u_p + u_n                                                (17)
    Ŵ   ← Ŵ + η r S_e(k) Y(k−1)ᵀ [/ (1 + ‖Y(k−1)‖²)] + σ (W_0 − Ŵ)               (25)

and the DNF state moves along q̂(k+1) = q̂ + a δ q̂̇, q̂̇(k+1) = r_0 S_0 − Λ (q̂(k+1) − q_d(k+1))
+ q̇_d(k+1), so that S_0(k+1) = r_0 S_0(k) (15). After a step whose torque the actuators
clipped it moves by its model's response to the torque it did not get instead (beyond the
paper: :mod:`nfdi.control.dnf_realign`).

Hot path. Everything above except θ, p_a and the sector is linear in
ξ = [x; x̂; x_d(k); x_d(k+1); 1], so one constant matrix L gives the three vectors
φ̂ = [ĥ; x̂; 1], ψ = [(aΛδ − I) q̇_e + r̄ S_e; x̃; 0], φ = [h̄; x; 1] (Y = θ ⊗ φ), S_e, S_0, S
and x̂(k+1) in one product. Priors and weights live in one stacked array (2 n (3n+1), m) (per
rule [M_i^0 | A_i^0 | b_i^0] over [ΔM̂_i | ΔÂ_i | Δb̂_i]); one matvec with θ blends all of
them, one (2n × (3n+1)) · ((3n+1) × 3) product gives u_Ic, u_Ia, u_p and u_I + u_p, and the
learning law is one in-place rank-one BLAS update (η r S_e ⊗ φ) θᵀ. The weights are held as
Ŵ = W_0 + s V, so the leak σ (W_0 − Ŵ) only scales the number s: per step Ŵ's storage is read
once (the blend) and read and written once (the update), with no temporary of its size.
No Python loop over rules. The products write into preallocated arrays (three sets, in turn,
so the previous step's φ, x̂ and diagnostics stay valid, also while a refused step has
written into the third), ``ndarray.dot`` is used instead of ``np.dot`` (no dispatch overhead)
and the n-vector tail (p_a, the sector, sat, u) runs in Python floats. The plain form of the
law, term by term, is :class:`nfdi.control.dnf_reference.ReferenceDNF`; the two agree to
round-off (tests/control/test_dnf_reference.py).
The controller reads the model's antecedents and the priors only, never the true consequents.

Kept apart from the law: the arrays' layouts (the paper's order of Ŵ and Y, the internal
stack, L and the views of L ξ: :mod:`nfdi.control.dnf_layout`), what the controller refuses
(:mod:`nfdi.control.dnf_checks`) and what it reports (:mod:`nfdi.control.dnf_diagnostics`).
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.linalg import get_blas_funcs

from nfdi.control.base import Controller
from nfdi.control.dnf_checks import (
    check_certificate,
    check_priors_owner,
    checked_priors,
    checked_state,
    checked_weights,
    model_box,
    outside_box_warning,
    premise_bounds,
    refused_step,
)
from nfdi.control.dnf_diagnostics import DIAGNOSTIC_KEYS, DNFReadouts
from nfdi.control.dnf_layout import (
    internal_weights,
    linear_map,
    regressor_vector,
    step_buffers,
    weights_to_paper_layout,
)
from nfdi.control.dnf_realign import realigned_state
from nfdi.control.gains import DNFGains
from nfdi.errors import ConfigError, ShapeError
from nfdi.fuzzy.rules import RuleBase

if TYPE_CHECKING:  # annotations only
    from nfdi.fuzzy.model import SectorModel

__all__ = ["DIAGNOSTIC_KEYS", "LAW_VERSION", "DNFController", "regressor_vector",
           "weights_to_paper_layout"]

#: Version of this law: bump it when a change can alter a run (the equations, a default, the
#: numerics, what it records); saved runs of another version are re-run on resume.
#: tests/test_law_versions.py fails when this module's sources change and it does not.
#: 2: memberships by a true division (exact at the premise bounds), round-off floors.
#: 3: the realignment after a clip (DNFGains.after_clip), the gain rule's r0 = exp(−δΛ); or,
#:    made alongside, the sector margin alpha_M_margin and the velocity estimate when told its
#:    encoder.
#: 4: both of 3's changes together.
LAW_VERSION = 4

_NEXT_SET = (1, 2, 0)  # the step buffer set after set i
_add_reduce = np.add.reduce
_dger = get_blas_funcs("ger", dtype=np.float64)  # BLAS rank-one update, in place on F-order
_multiply, _concatenate, _array = np.multiply, np.concatenate, np.array
# (ndarray.dot(b, out) is used in the hot path: the method skips np.dot's dispatch, ~0.3 µs)


class DNFController(DNFReadouts, Controller):
    r"""Neuro-fuzzy dynamic-inversion adaptive controller (docs/src/theory.md §3–§6).

    Each step returns $u(k) = u_I(k) + u_p(k) + u_n(k)$ (theory.md §5): the dynamic
    inversion of the DNF system $u_I = -\sum_i \theta_i (\hat M_i \hat h + \hat A_i \hat x
    + \hat b_i)$ (§4), the deflection term $u_p$ (20) and the neuro-fuzzy variable-structure
    term $u_n$ (23); then it updates the weights $\hat W$ by the learning law (25) (§6).

    Args:
        model: the sector model (antecedents: ``premise_values``, ``rules.firing_strengths``,
            ``delta``, ``n``, ``n_rules``; ``alpha_M_estimate`` when α_M is estimated, and
            ``alpha_M_joints`` for ``eta="auto"``).
        priors: RuleBase whose ``M`` (m,n,n), ``A`` (m,n,2n), ``b`` (m,n) are the priors
            M_i^0, A_i^0, b_i^0 (the only consequents the controller reads).
        gains: :class:`~nfdi.control.gains.DNFGains` (default ``DNFGains()``).
        W0: prior weight W_0 (n, (3n+1) m) in the paper's column order (eq. (22)); 0 if None.
        name: label for tables and figures.
        allow_uncertified: accept a model whose exactness certificate failed.

    Raises:
        ModelMismatchError: priors of another shape than the model, priors built from another
            model (their ``meta`` δ or ``model_fingerprint``), or δ ≠ model.delta.
        ExtractionError: the model's certificate failed and ``allow_uncertified`` is False.
        ConfigError: invalid gains (see :class:`DNFGains`), non-finite priors or W0.

    Examples:
        The controller reads the model's antecedents and the priors, never the true rules:

        >>> import numpy as np
        >>> from nfdi import Robot
        >>> from nfdi.control import DNFController, DNFGains
        >>> from nfdi.fuzzy import extract_sector_model
        >>> model = extract_sector_model(Robot.two_link(), delta=0.02, samples=512)
        >>> ctrl = DNFController(model, model.rule_priors(0.5, seed=0), DNFGains.tuned())
        >>> ctrl.nr  # (3n + 1) m adaptive weights per joint, eq. (22)
        224
        >>> x0, xd0 = np.array([1.0, 1.0, -0.5, -2.0]), np.zeros(4)
        >>> ctrl.reset(x0, xd0)
        >>> u = ctrl.step(0, x0, xd0, xd0)  # u(k) for x(k), x_d(k), x_d(k+1)
        >>> u.shape, bool(np.all(np.isfinite(u)))
        ((2,), True)
    """

    def __init__(
        self,
        model: SectorModel,
        priors: RuleBase,
        gains: DNFGains | None = None,
        *,
        W0: np.ndarray | None = None,
        name: str = "dnf",
        allow_uncertified: bool = False,
    ) -> None:
        g = DNFGains() if gains is None else gains
        if not isinstance(g, DNFGains):
            raise ConfigError(f"gains must be a DNFGains, got {type(g).__name__}")
        check_certificate(model, allow_uncertified)
        check_priors_owner(model, priors)
        self.gains, self.model, self.name = g, model, name
        n, m = int(model.n), int(model.n_rules)
        self.n, self.m = n, m
        self.delta = float(model.delta)
        alpha_est = model.alpha_M_estimate if isinstance(g.alpha_M, str) else None
        self.resolved = res = g.resolve(n, self.delta, alpha_est,
                                        alpha_M_joints=getattr(model, "alpha_M_joints", None))
        self.K = K = 3 * n + 1
        self.nr = K * m  # nr = (3n+1) m
        nk = n * K
        self._nk = nk

        per_rule = checked_priors(priors, n, m)  # per-rule blocks [M0 | A0 | b0]
        self._PW = np.zeros((2 * nk, m))  # rows: blended-prior then blended-weight entries
        self._PW[:nk] = per_rule.transpose(1, 2, 0).reshape(nk, m)
        self._W = self._PW[nk:]  # (n K, m) contiguous view: Ŵ, per joint row a, column c

        self._W0 = None if W0 is None else internal_weights(
            checked_weights("W0", W0, n, self.nr, "W0"), m, n)

        bounds = premise_bounds(model)
        self._zlo, self._zhi = (None, None) if bounds is None else bounds
        self._box = model_box(model)
        self._outside = 0  # steps of this run whose x lay outside the model's box
        self._L = linear_map(n, res.lam, res.r, res.r0, res.a, res.eta, self.delta)
        self._xi_shape = (8 * n + 1,)
        self._one = np.ones(1)
        self._bufs = tuple(step_buffers(n, self._L.shape[0]) for _ in range(3))  # steps take turns
        self._parity = 0
        self._U = np.empty(nk)  # learning scratch: η r S_e ⊗ φ
        self._U2 = self._U.reshape(n, K)
        self._WT = self._W.T  # (m, n K), Fortran-ordered: BLAS dger updates it in place
        pa_python = K < 8  # Σ|φ| in Python floats, in NumPy's order (see step)
        self._inv_r = 1.0 / res.r
        self._alpha_M = res.alpha_M
        self._sigma = float(g.sigma)
        self._leak = 1.0 - self._sigma  # s ← (1 − σ) s per update
        self._learn = g.learning_law != "off"
        self._normalized = g.learning_law == "normalized"
        self._prev_regressor = g.learning_regressor == "previous"
        self._theta_measured = g.theta_source == "measured"
        self._adaptive = g.vsc_adaptation == "adaptive"
        self._derived = g.sector_denominator == "derived"
        self._use_un, self._anti_windup = bool(g.use_un), bool(g.anti_windup)
        self._realign = g.after_clip == "realign"
        self._u_cmd: np.ndarray | None = None  # u_c(k), the torque the last step asked for
        self._zero_n = np.zeros(n)
        self._hot = (  # constants of the hot path, unpacked once per step
            n, 2 * n, self._L, self._PW, self._one, self._xi_shape, self._theta_measured,
            self._learn and self._prev_regressor, self._learn and not self._prev_regressor,
            self._anti_windup, self._normalized, pa_python, self._use_un,
        )  # fmt: skip
        self._x_hat = np.zeros(2 * n)
        self._last: dict[str, Any] | None = None
        self._reset_adaptive_state()
        self._started = False

    # ------------------------------------------------------------------ state handling
    def _reset_adaptive_state(self) -> None:
        g = self.gains
        self._W[...] = 0.0  # Ŵ = W_0 + s V (internal layout): V in self._W, s below
        self._wscale = 1.0
        if g.weight_init == "random" and g.weight_init_scale > 0:
            rng = np.random.default_rng(g.seed)
            self._W += g.weight_init_scale * rng.standard_normal(self._W.shape)
        self._p, self._h = g.p_start, g.h_start
        self._theta_prev: np.ndarray | None = None
        self._phi_prev: np.ndarray | None = None
        self._Y2_prev = 0.0
        self._saturated = False

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """Start a run: x̂(0) = x(0), Ŵ(0) (= W_0, or W_0 + seeded noise), p = p_0, h = h_0.

        Raises:
            ShapeError: x0 or xd0 not of shape (2n,).
            NonFiniteStateError: x0 or xd0 holds NaN or inf.
        """
        x0 = self._check_state("x0", x0)
        self._check_state("xd0", xd0)
        self._x_hat = x0.copy()
        self._reset_adaptive_state()
        self._started = True
        self._last = None
        self._u_cmd = None
        self._outside = 0

    def _check_state(self, name: str, x: Any) -> np.ndarray:
        return checked_state(self.name, self.n, name, x)

    def _note_outside(self, k: int, x: np.ndarray) -> None:
        """Count a state outside the model's box; warn at the first one of a run."""
        self._outside += 1
        if self._outside > 1:
            return
        names = getattr(getattr(self.model, "robot", None), "joint_names", None)
        warnings.warn(outside_box_warning(k, x, self._box, names), stacklevel=3)

    def notify_saturation(self, saturated: bool) -> None:
        """Record whether u(k) was clipped; with anti-windup the next update is skipped."""
        self._saturated = bool(saturated)

    def notify_applied(self, u: np.ndarray, saturated: bool) -> None:
        """The torque u applied over the last period and whether it was clipped: records the
        clip; after a clipped step with ``after_clip="realign"`` moves x̂(k+1) by the DNF
        model's response to u − u_c (:mod:`nfdi.control.dnf_realign`)."""
        self.notify_saturation(saturated)
        if saturated and self._realign and self._u_cmd is not None:
            self._realign_state(np.asarray(u, dtype=float) - self._u_cmd)

    def _realign_state(self, missing: np.ndarray) -> None:
        """x̂(k+1) ← x̂(k+1) + [0; M̂⁻¹ (u − u_c)] (:mod:`nfdi.control.dnf_realign`)."""
        n = self.n
        B2 = self._bufs[self._parity][8]  # step k's blend, rows [M0|A0|b0] over [V]
        M_hat = B2[:n, :n] + self._last[11] * B2[n:, :n]  # Σθ_i (M_i^0 + ΔM̂_i)
        moved = realigned_state(self._x_hat, M_hat, missing)
        if moved is not None:
            self._x_hat = moved

    def set_weights(self, W: np.ndarray) -> None:
        """Overwrite Ŵ (paper's layout, (n, (3n+1) m)); for tests and warm starts."""
        w = checked_weights("W", W, self.n, self.nr, "W (Ŵ)")
        self._W[...] = internal_weights(w, self.m, self.n)
        if self._W0 is not None:
            self._W -= self._W0
        self._wscale = 1.0

    # ------------------------------------------------------------------ the law
    def step(
        self,
        k: int,
        x: np.ndarray,
        xd_k: np.ndarray,
        xd_k1: np.ndarray,
        qdd_k: np.ndarray | None = None,
    ) -> np.ndarray:
        """Return u(k) = u_Ic + u_Ia + u_p + u_n (docs/src/theory.md §4–§5) and advance Ŵ and x̂.

        Raises:
            ShapeError: x, xd_k or xd_k1 not of shape (2n,).
            NonFiniteStateError: a NaN/inf input, or one so large that L·ξ overflows; the
                controller's state is left as it was (the step can be retried).
        """
        if not self._started:
            self.reset(x, xd_k)
        (n, two, L, PW, one, xi_shape, theta_measured, learn_prev, learn_cur, anti_windup,
         normalized, pa_python, use_un) = self._hot  # fmt: skip
        x_hat = self._x_hat
        try:
            xi = _concatenate((x, x_hat, xd_k, xd_k1, one))
        except ValueError as exc:
            raise ShapeError(f"step expects x, xd_k, xd_k1 of shape ({two},): {exc}") from exc
        if xi.shape != xi_shape:
            raise ShapeError(
                f"step expects x, xd_k, xd_k1 of shape ({two},), got {np.shape(x)}, "
                f"{np.shape(xd_k)}, {np.shape(xd_k1)}"
            )
        # this step's outputs go to one buffer set; the last two steps' (φ(k−1), x̂(k), x̂(k−1)
        # of the diagnostics) stay intact
        parity = _NEXT_SET[self._parity]
        lin, Phi3T, phi, _, eta_rSe, rSe, x_next, B, B2, R, R2 = self._bufs[parity]
        L.dot(xi, lin)  # rows φ̂, ψ, φ, S_e, S_0, S, x̂(k+1), …
        # one finiteness check before any state changes: ‖L ξ‖² is not finite iff some entry is
        # NaN/inf or so large (≳ 1e154) that the law's products of two entries overflow
        if not lin.dot(lin) < math.inf:
            raise refused_step(k, {"x": x, "xd_k": xd_k, "xd_k1": xd_k1})
        self._parity = parity
        if self._box is not None:
            for v, (lo, hi) in zip(xi[:two].tolist(), self._box, strict=True):
                if not lo <= v <= hi:
                    self._note_outside(k, xi[:two])
                    break

        model = self.model
        z = model.premise_values(xi[:two] if theta_measured else x_hat)
        rules = model.rules
        theta = rules.firing_strengths(z)
        if type(rules) is not RuleBase:  # RuleBase returns a fresh float array; others: copy
            theta = np.array(theta, dtype=float)

        frozen = self._saturated and anti_windup
        if learn_prev and not frozen and self._theta_prev is not None:
            self._learning_update(eta_rSe, self._theta_prev, self._phi_prev, self._Y2_prev)

        PW.dot(theta, B)  # [M0 | A0 | b0] over [V_ΔM̂ | V_ΔÂ | V_Δb̂], blended
        ws = self._wscale  # Ŵθ = s Vθ (+ W_0 θ)
        if self._W0 is not None:
            Bw = B[self._nk :]
            Bw *= ws
            Bw += self._W0.dot(theta)
            ws = 1.0
        B2.dot(Phi3T, R)  # (2n, 3): columns against φ̂, ψ, φ (weight rows still times ws)
        if pa_python:  # Σ|y_j| = Σθ · ‖φ‖₁ with Σθ = 1 (left to right, as NumPy for K < 8)
            p_a = sum([abs(v) for v in phi.tolist()])
        else:
            p_a = float(_add_reduce(np.abs(phi)))
        Y2 = float(theta.dot(theta)) * float(phi.dot(phi)) if normalized else 0.0

        # NF variable-structure term (23)–(24), in Python floats (n values)
        p, h = self._p, self._h
        kappa = self._alpha_M * (p + h) ** 2 / (2.0 * ((h - p) if self._derived else h))
        scale = kappa * p_a  # A_l = scale / r_l
        inv = 1.0 / scale
        r2 = R2.tolist()  # u_I + u_p = −Σθ(M̂_i h̄ + Â_i x + b̂_i) = −(R[:n, 2] + ws R[n:, 2])
        c = -p_a * h
        u, u_n, hit, nan = [], [], False, False
        for v, rp, rw in zip(rSe.tolist(), r2[:n], r2[n:], strict=True):
            s_l = v * inv  # s_e,l / A_l
            a_l = abs(s_l)
            if a_l > 1.0:  # sat(s) = s / max(|s|, 1)
                hit = True
                s_l = s_l / a_l
            elif a_l != a_l:
                nan = True
            un_l = c * s_l
            u_n.append(un_l)
            u.append(-(rp + ws * rw) + un_l)
        if nan and hit:  # NaN: no hit and no saturation (as np.max propagates NaN)
            hit = False
            u_n = [c * (v * inv) for v in rSe.tolist()]
            u = [-(rp + ws * rw) + un_l
                 for rp, rw, un_l in zip(r2[:n], r2[n:], u_n, strict=True)]
        if use_un:
            u = _array(u)
        else:
            u_n = self._zero_n
            u = _array([-(rp + ws * rw) for rp, rw in zip(r2[:n], r2[n:], strict=True)])
        if self._adaptive:
            g = self.gains
            if hit:
                self._p = min(p / g.alpha0, g.weight_bound_max)
                self._h = min(h / g.alpha0, g.vsc_gain_max)
            else:
                self._p = max(p * g.alpha0, g.weight_bound_min)
                self._h = max(h * g.alpha0, g.vsc_gain_min)

        W_norm = None
        if learn_cur and not frozen:
            W_norm = self._weight_norm()
            self._learning_update(eta_rSe, theta, phi, Y2)

        self._x_hat = x_next  # DNF state: S_0(k+1) = r_0 S_0(k) by construction
        self._u_cmd = u
        self._theta_prev, self._phi_prev, self._Y2_prev = theta, phi, Y2
        self._last = (R, lin, z, x_hat, u_n, p, h, hit, scale, frozen and self._learn,
                      W_norm, ws)  # fmt: skip
        return u

    def _learning_update(
        self, eta_rSe: np.ndarray, theta: np.ndarray, phi: np.ndarray, Y2: float
    ) -> None:
        """Ŵ ← Ŵ + η r S_e Yᵀ [/(1 + ‖Y‖²)] + σ (W_0 − Ŵ) with Y = θ ⊗ φ (docs/src/theory.md §6).

        Ŵ is held as W_0 + s V: the leak σ (W_0 − Ŵ) scales s by 1 − σ (no pass over V), the
        rank-one term enters V as (η r S_e ⊗ φ) θᵀ / s in one in-place BLAS ``dger`` (one read
        and one write of V, no temporary of its size). When s falls below 1e-3, s is folded
        back into V (one pass every ln(1000)/σ steps).
        """
        _multiply(eta_rSe.reshape(self.n, 1), phi, self._U2)  # U = η r S_e ⊗ φ
        s = self._wscale * self._leak
        alpha = 1.0 / (1.0 + Y2) if self._normalized else 1.0
        _dger(alpha / s, theta, self._U, a=self._WT, overwrite_a=True)
        if s < 1e-3:
            self._W *= s
            s = 1.0
        self._wscale = s

    def _weight_norm(self) -> float:
        """‖Ŵ‖_F of the current weights (W_0 + s V)."""
        if self._W0 is None:
            return self._wscale * math.sqrt(float(np.vdot(self._W, self._W)))
        W = self._W0 + self._wscale * self._W
        return math.sqrt(float(np.vdot(W, W)))
