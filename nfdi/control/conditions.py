"""The learning law's step-size condition and condition (25b), checked (docs/src/theory.md §6).

Norms: ‖·‖ of a matrix is the spectral norm (largest singular value), of a vector the
Euclidean norm; M = D(q)/δ is the nominal model's discrete inertia (docs/src/theory.md §1), so
‖M⁻¹‖ = δ / λ_min(D) and (M⁻¹)_ll = δ (D⁻¹)_ll.

**Step size.** One update of the learning law changes joint l's next deflection by about
ν η_l r_l ‖Y‖² (M⁻¹)_ll S_e,l (docs/src/theory.md §6), with ν = 1 for the printed law and
ν = 1/(1 + ‖Y‖²) for the normalized one. The factor

    f_l = η_l r_l ν ‖Y‖² (M⁻¹)_ll        (per joint)
    F_l = η_l r_l ν ‖Y‖² ‖M⁻¹‖           (with the global ‖M⁻¹‖, as the paper bounds it by α_M)

must stay below 1. Statically (:func:`check_conditions`, before a run) ν ‖Y‖² is replaced by
its supremum: 1 for the normalized law (‖Y‖²/(1 + ‖Y‖²) < 1 for every state), ‖Y‖² itself for
the printed law (no bound: the report gives the largest admissible ‖Y‖² and, given x(0), the
value at the start); (M⁻¹)_ll and ‖M⁻¹‖ by their maxima over the box (α_M,l, α_M).

**Condition (25b)**, as docs/src/theory.md §6 reads it: ‖ΔM(k)‖ ≤ (1 − r_M²)/α_M + r_m² η_m ‖Y(k)‖²
with ΔM(k) = M(q(k)) − M(q(k−1)) the change of the blended (= nominal) M between steps,
r_M = max_l r_l, r_m = min_l r_l, η_m = min_l η_l. Statically, the left side's sup is
estimated over box samples as max ‖D(q + a δ q̇) − D(q)‖ / δ and compared with the right side
at ‖Y‖ = 0 (where it is smallest).

Online (:class:`ConditionMonitor`, ``simulate(..., diagnostics="full")``) the same quantities
are evaluated at every step at the measured q with the nominal robot's D(q) and the step's
Y(k). What this is and is not: the step-size factor is a first-order, frozen-state estimate
(Y(k + 1) ≈ Y(k), M constant over a step); f_l < 1 is what keeps one update from
over-correcting the deflection, it is not a proof of closed-loop stability, and f_l ≥ 1 for a
few steps need not make the loop diverge. Neither condition is enforced (no gate).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # annotations only
    from nfdi.control.gains import DNFGains
    from nfdi.fuzzy.model import SectorModel

__all__ = ["ConditionMonitor", "ConditionReport", "check_conditions", "summarize_margins"]

#: per-step diagnostic keys added by :class:`ConditionMonitor`
MARGIN_KEYS = ("lr_factor", "lr_factor_global", "Y2", "c25b_lhs", "c25b_rhs")


@dataclass(frozen=True)
class ConditionReport:
    """Static check of the step-size condition and (25b) for one set of gains and one model.

    Attributes:
        law: the learning law (``normalized``, ``printed``, ``off``).
        eta, r: η_l, r_l (n,).
        alpha_joints: α_M,l = max over the box of (M⁻¹)_ll (n,).
        alpha_M: the α_M the gains use (given or estimated).
        alpha_M_box: max over the box of ‖M⁻¹‖ (the model's estimate).
        per_joint: η_l r_l α_M,l (n,): the per-joint factor at ν ‖Y‖² = 1.
        global_: η_l r_l α_M (n,): the factor with the global α_M.
        y2_at_start: ‖Y(0)‖² at the given x(0) (None if not given).
        y2_max: printed law: the largest ‖Y‖² with f_l < 1, i.e. 1 / max_l η_l r_l α_M,l.
        dM_max: estimated max over the box of ‖ΔM‖ between steps (25b's left side).
        c25b_rhs_min: (1 − r_M²)/α_M, the right side of (25b) at ‖Y‖ = 0.
        advice: which gain to change, one line per failed condition.
    """

    law: str
    eta: np.ndarray
    r: np.ndarray
    alpha_joints: np.ndarray
    alpha_M: float
    alpha_M_box: float
    per_joint: np.ndarray
    global_: np.ndarray
    y2_at_start: float | None
    y2_max: float
    dM_max: float
    c25b_rhs_min: float
    advice: tuple[str, ...] = field(default=())

    @property
    def step_size_ok(self) -> bool:
        """The per-joint step-size condition holds for every state (normalized law), or at
        the start (printed law, when x(0) was given)."""
        if self.law == "off":
            return True
        if self.law == "normalized":
            return bool(np.all(self.per_joint < 1))
        return self.y2_at_start is not None and self.y2_at_start < self.y2_max

    @property
    def c25b_ok(self) -> bool:
        """(25b) holds for every box state even at ‖Y‖ = 0."""
        return self.dM_max <= self.c25b_rhs_min

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable summary."""
        return {
            "law": self.law, "norm": "spectral (matrices), Euclidean (vectors)",
            "eta": self.eta.tolist(), "r": self.r.tolist(),
            "alpha_M_joints": self.alpha_joints.tolist(), "alpha_M": self.alpha_M,
            "alpha_M_box": self.alpha_M_box, "per_joint_factor": self.per_joint.tolist(),
            "global_factor": self.global_.tolist(), "Y2_at_start": self.y2_at_start,
            "Y2_max_printed": self.y2_max, "dM_max": self.dM_max,
            "c25b_rhs_min": self.c25b_rhs_min, "step_size_ok": self.step_size_ok,
            "c25b_ok": self.c25b_ok, "advice": list(self.advice),
        }

    def __str__(self) -> str:
        nu = "ν‖Y‖² < 1 (normalized)" if self.law == "normalized" else "ν‖Y‖² = ‖Y‖² (printed)"
        lines = [f"learning law {self.law!r}: factor η_l r_l ν‖Y‖² ‖M⁻¹‖ must be < 1, "
                 f"with {nu}; spectral norms",
                 "  joint   η_l        r_l      α_M,l      η r α_M,l   η r α_M (global)"]
        for l in range(self.eta.size):
            lines.append(f"  {l + 1:>5}   {self.eta[l]:<9.4g}  {self.r[l]:<7.4g}  "
                         f"{self.alpha_joints[l]:<9.4g}  {self.per_joint[l]:<10.4g}  "
                         f"{self.global_[l]:.4g}")
        lines.append(f"  α_M used {self.alpha_M:.4g}, box max ‖M⁻¹‖ {self.alpha_M_box:.4g}")
        if self.law == "printed":
            start = "—" if self.y2_at_start is None else f"{self.y2_at_start:.4g}"
            lines.append(f"  printed law needs ‖Y‖² < {self.y2_max:.4g}; ‖Y(0)‖² = {start}")
        lines.append(f"  (25b): max ‖ΔM‖ over the box ≈ {self.dM_max:.4g} vs (1 − r_M²)/α_M = "
                     f"{self.c25b_rhs_min:.4g} (+ r_m² η_m ‖Y‖²) → "
                     f"{'holds' if self.c25b_ok else 'depends on ‖Y‖'}")
        lines += [f"  → {a}" for a in self.advice]
        return "\n".join(lines)


def check_conditions(gains: DNFGains, model: SectorModel, *, x0: Any = None, xd0: Any = None,
                     xd1: Any = None, samples: int = 256, seed: int = 0) -> ConditionReport:
    """Evaluate the step-size condition and (25b) for ``gains`` on ``model`` (module doc).

    Args:
        gains: :class:`~nfdi.control.gains.DNFGains`.
        model: the sector model (``robot``, ``box``, ``delta``, ``alpha_M_estimate``,
            ``alpha_M_joints``, ``firing_strengths``).
        x0, xd0, xd1: x(0), x_d(0), x_d(1) (2n each) for ‖Y(0)‖² (optional; xd default x0).
        samples: box samples for the (25b) estimate.
        seed: seed of those samples.
    """
    res = gains.resolve(model.n, model.delta, model.alpha_M_estimate,
                        alpha_M_joints=model.alpha_M_joints)
    alpha_box = float(model.alpha_M_estimate)
    alpha_l = (np.full(model.n, alpha_box) if model.alpha_M_joints is None
               else np.asarray(model.alpha_M_joints, dtype=float))
    eta_r = res.eta * res.r
    per_joint, global_ = eta_r * alpha_l, eta_r * alpha_box
    y2_start = None if x0 is None else _regressor_norm2(model, res, x0, xd0, xd1)
    dM_max = _max_inertia_change(model, res.a, samples, seed)
    rhs = (1.0 - float(res.r.max()) ** 2) / res.alpha_M
    report = ConditionReport(
        law=gains.learning_law, eta=res.eta, r=res.r, alpha_joints=alpha_l, alpha_M=res.alpha_M,
        alpha_M_box=alpha_box, per_joint=per_joint, global_=global_, y2_at_start=y2_start,
        y2_max=float(1.0 / per_joint.max()), dM_max=dM_max, c25b_rhs_min=rhs)
    return _with_advice(report, res)


def _with_advice(rep: ConditionReport, res: Any) -> ConditionReport:
    advice = []
    if rep.law == "printed":
        advice.append("printed law: the step size scales with ‖Y‖², which is large while the "
                      "error is; use learning_law='normalized'" + (
                          f" (‖Y(0)‖² = {rep.y2_at_start:.3g} > {rep.y2_max:.3g})"
                          if rep.y2_at_start is not None and not rep.step_size_ok else ""))
    if rep.law != "off":
        for l in np.flatnonzero(rep.per_joint >= 1):
            advice.append(f"joint {l + 1}: η r α_M,l = {rep.per_joint[l]:.3g} ≥ 1; lower eta[{l}] "
                          f"below {1.0 / (res.r[l] * rep.alpha_joints[l]):.4g} (or eta='auto')")
        for l in np.flatnonzero((rep.global_ >= 1) & (rep.per_joint < 1)):
            advice.append(f"joint {l + 1}: holds per joint but not with the global α_M "
                          f"({rep.global_[l]:.3g} ≥ 1; would need eta[{l}] < "
                          f"{1.0 / (res.r[l] * rep.alpha_M_box):.4g})")
    if not rep.c25b_ok:
        advice.append(f"(25b) needs r_m² η_m ‖Y‖² ≥ {rep.dM_max - rep.c25b_rhs_min:.3g} in the "
                      "fastest states; lower r_M = max r (r closer to 0) or raise min η")
    return ConditionReport(**{**rep.__dict__, "advice": tuple(advice)})


def _regressor_norm2(model: Any, res: Any, x0: Any, xd0: Any, xd1: Any) -> float:
    """‖Y(0)‖² = ‖θ‖² (‖h̄‖² + ‖x‖² + 1) at x̂ = x (S_0 = S) (docs/src/theory.md §5, eq. (22))."""
    n = model.n
    x = np.asarray(x0, dtype=float)
    xd0 = x if xd0 is None else np.asarray(xd0, dtype=float)
    xd1 = xd0 if xd1 is None else np.asarray(xd1, dtype=float)
    lam, r = res.lam, res.r
    S = lam * (x[:n] - xd0[:n]) + (x[n:] - xd0[n:])
    cdd = lam * (xd0[:n] - xd1[:n]) + (xd0[n:] - xd1[n:])
    h_bar = (res.a * lam * res.delta - 1.0) * x[n:] + (1.0 - r) * S + cdd + (r - res.r0) * S
    theta = np.asarray(model.firing_strengths(x), dtype=float)
    return float(theta @ theta) * (float(h_bar @ h_bar) + float(x @ x) + 1.0)


def _max_inertia_change(model: Any, a: np.ndarray, samples: int, seed: int) -> float:
    """max over box samples of ‖D(q + a δ q̇) − D(q)‖ / δ (the change of M = D/δ per step)."""
    n, delta, robot = model.n, model.delta, model.robot
    best = 0.0
    for x in model.box.sample(samples, seed):
        q, v = x[:n], x[n:]
        change = robot.inertia(q + a * delta * v) - robot.inertia(q)
        best = max(best, float(np.linalg.norm(change, 2)) / delta)
    return best


class ConditionMonitor:
    """Per-step margins of a :class:`~nfdi.control.dnf.DNFController` (module docstring).

    ``update(x)`` after each ``controller.step(k, x, …)`` returns the diagnostics
    lr_factor (f_l, n), lr_factor_global (F_l, n), Y2 (‖Y(k)‖²), c25b_lhs (‖ΔM(k)‖, 0 at
    k = 0) and c25b_rhs ((1 − r_M²)/α_M + r_m² η_m ‖Y(k)‖²), evaluated with the nominal
    robot's D at the measured q, and W_norm_joints (‖Ŵ_l‖, the Euclidean norm of row l of Ŵ,
    n) to show which joint learns.
    """

    def __init__(self, controller: Any) -> None:
        res = controller.resolved
        self.controller = controller
        self.robot = controller.model.robot
        self.n, self.delta = controller.n, controller.delta
        self.eta_r = res.eta * res.r
        self.normalized = controller.gains.learning_law == "normalized"
        self.learning = controller.gains.learning_law != "off"
        self.rhs0 = (1.0 - float(res.r.max()) ** 2) / res.alpha_M
        self.rhs_y = float(res.r.min()) ** 2 * float(res.eta.min())
        self._M_prev: np.ndarray | None = None

    def update(self, x: np.ndarray) -> dict[str, Any]:
        """The margins of the step just taken (controller's Y(k)) at the measured x."""
        Y = self.controller.regressor
        y2 = float(Y @ Y)
        M = self.robot.inertia(np.asarray(x[: self.n], dtype=float)) / self.delta
        M_inv = np.linalg.inv(M)
        nu = 1.0 / (1.0 + y2) if self.normalized else 1.0
        scale = self.eta_r * (nu * y2) if self.learning else np.zeros(self.n)
        dM = 0.0 if self._M_prev is None else float(np.linalg.norm(M - self._M_prev, 2))
        self._M_prev = M
        return {
            "lr_factor": scale * np.diag(M_inv),
            "lr_factor_global": scale * float(np.linalg.norm(M_inv, 2)),
            "Y2": y2,
            "c25b_lhs": dM,
            "c25b_rhs": self.rhs0 + self.rhs_y * y2,
            "W_norm_joints": np.linalg.norm(self.controller.weights, axis=1),
        }


def summarize_margins(diagnostics: dict[str, np.ndarray]) -> dict[str, Any] | None:
    """Fraction of steps each condition held and its worst margin (None without the keys).

    Margins: 1 − max_l f_l (step size, per joint), 1 − max_l F_l (global), and
    rhs − lhs of (25b); a condition holds at a step when its margin is > 0 (≥ 0 for (25b)).
    """
    if not all(key in diagnostics for key in MARGIN_KEYS):
        return None
    f = np.asarray(diagnostics["lr_factor"], dtype=float)
    F = np.asarray(diagnostics["lr_factor_global"], dtype=float)
    c = np.asarray(diagnostics["c25b_rhs"]) - np.asarray(diagnostics["c25b_lhs"])
    if f.shape[0] == 0:
        return None
    out = {}
    for name, margin, strict in (("step_size_per_joint", 1.0 - f.max(axis=1), True),
                                 ("step_size_global", 1.0 - F.max(axis=1), True),
                                 ("condition_25b", c, False)):
        held = margin > 0 if strict else margin >= 0
        worst = int(np.argmin(margin))
        out[name] = {"fraction_held": float(held.mean()), "worst_margin": float(margin[worst]),
                     "worst_step": worst}
    out["per_joint_worst_factor"] = f.max(axis=0).tolist()
    out["Y2_max"] = float(np.max(diagnostics["Y2"]))
    out["note"] = ("step size: margin 1 − max_l η_l r_l ν‖Y‖² (M⁻¹)_ll (global: ‖M⁻¹‖); "
                   "(25b): rhs − lhs; nominal D(q) at the measured q (docs/src/theory.md §6)")
    return out
