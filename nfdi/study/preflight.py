"""The pre-flight check: does a set-up (a robot and a scenario) ask for what the arm can give?

    from nfdi.study.preflight import preflight
    report = preflight(robot, scenario)          # warns once per problem (PreflightWarning)
    report = preflight(robot, scenario, strict=True)   # PreflightError listing them instead

Beyond the paper (docs/src/theory.md §9.6). Any reference,
a user's too, is checked from the robot's own dynamics — no sector model is extracted:

- **effort**: the reference's inverse dynamics τ_d(t) = D(q_d) q̈_d + C(q_d, q̇_d) q̇_d + g(q_d)
  (Pinocchio's rnea) over the whole run, against the effort limits (the scenario's
  ``effort_limit``, else the URDF's) with :data:`FEEDBACK_MARGIN` of each limit left for
  feedback: |τ_d,l(t)| ≤ (1 − 0.2) τ_max,l;
- **speed**: |q̇_d,l(t)| ≤ the URDF velocity limit (where the URDF gives one); URDFs give no
  acceleration limits, so accelerations are checked only through the torque they need;
- **position**: q_d,l(t) within the joint's position limits;
- **grippers**: moving joints that look like a gripper left unlocked — by name (``gripper``,
  ``finger``, ``jaw``, ``hand``) or structure (a prismatic joint after the last revolute one,
  a ``<mimic>`` joint), not by inertia (wrists are 10⁻⁵–10⁻³ of the base inertia on the
  suite arms).

The reference is sampled on the controller grid t_k = k δ (at most :data:`MAX_SAMPLES`
instants, evenly spread over the run when there are more). Each problem is one
:class:`Finding` and one :class:`~nfdi.errors.PreflightWarning` line naming the joint and the
numbers; ``strict=True`` raises :class:`~nfdi.errors.PreflightError` with all of them.
:func:`feasible_centre` finds a centre for a sine reference where the middle of the joint
range needs more torque than the margin leaves (:class:`~nfdi.study.setup.ArmSetup` uses it).
"""

from __future__ import annotations

import re
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from nfdi.errors import PreflightError, PreflightWarning

__all__ = [
    "FEEDBACK_MARGIN",
    "GRIPPER_WORDS",
    "MAX_SAMPLES",
    "Finding",
    "PreflightReport",
    "default_centre",
    "feasible_centre",
    "gripper_like_joints",
    "preflight",
    "reference_torques",
]

#: Fraction of each effort limit left for feedback: the reference may use 1 − 0.2 = 80 %.
FEEDBACK_MARGIN = 0.2
#: Words in a joint's name that mark a gripper (case-insensitive).
GRIPPER_WORDS = ("gripper", "finger", "jaw", "hand")
#: Most reference instants the check evaluates (spread evenly over the run beyond that).
MAX_SAMPLES = 2001


@dataclass(frozen=True)
class Finding:
    """One problem of a set-up.

    Attributes:
        kind: ``"effort"``, ``"speed"``, ``"position"`` or ``"gripper"``.
        joint: the joint's name.
        message: one line naming the joint and the numbers.
        value: the offending value (N·m, rad/s, rad; NaN for a gripper).
        limit: what it is compared with (NaN for a gripper).
    """

    kind: str
    joint: str
    message: str
    value: float = float("nan")
    limit: float = float("nan")


@dataclass(frozen=True)
class PreflightReport:
    """The findings of :func:`preflight` (empty: nothing found)."""

    findings: tuple[Finding, ...]

    @property
    def ok(self) -> bool:
        """True when nothing was found."""
        return not self.findings

    def of_kind(self, kind: str) -> tuple[Finding, ...]:
        """The findings of one kind (``"effort"``, ``"speed"``, ``"position"``, ``"gripper"``)."""
        return tuple(f for f in self.findings if f.kind == kind)

    def __str__(self) -> str:
        if self.ok:
            return "pre-flight check: nothing found"
        return "\n".join(f.message for f in self.findings)


def reference_torques(robot: Any, reference: Any, times: np.ndarray) -> tuple[np.ndarray, ...]:
    """q_d, q̇_d and τ_d = rnea(q_d, q̇_d, q̈_d) at ``times`` (N, n) each (q̈_d by differencing
    q̇_d where the reference does not know it)."""
    q_d, qd_d, qdd_d = reference.sample(times)
    if qdd_d is None:
        qdd_d = np.gradient(qd_d, times, axis=0) if len(times) > 1 else np.zeros_like(qd_d)
    tau = np.array([robot.inverse_dynamics(q, v, a) for q, v, a in zip(q_d, qd_d, qdd_d,
                                                                      strict=True)])
    return q_d, qd_d, tau


def _times(scenario: Any) -> np.ndarray:
    K = scenario.n_steps
    if K + 1 <= MAX_SAMPLES:
        return np.arange(K + 1) * scenario.delta
    return np.linspace(0.0, scenario.duration, MAX_SAMPLES)


def preflight(robot: Any, scenario: Any, *, margin: float = FEEDBACK_MARGIN,
              strict: bool = False, warn: bool = True) -> PreflightReport:
    """Check ``scenario``'s reference on ``robot`` (module docstring): effort with ``margin``
    left for feedback, speed, position limits, and gripper-like joints left unlocked.

    Args:
        robot: the arm (an :class:`nfdi.Robot`).
        scenario: the :class:`~nfdi.sim.scenario.Scenario` (its reference, duration, δ and
            ``effort_limit``).
        margin: fraction of each effort limit left for feedback (default 0.2).
        strict: raise :class:`~nfdi.errors.PreflightError` instead of warning.
        warn: issue one :class:`~nfdi.errors.PreflightWarning` per finding (when not strict).

    Returns:
        The :class:`PreflightReport`.
    """
    times = _times(scenario)
    q_d, qd_d, tau = reference_torques(robot, scenario.reference, times)
    effort = scenario.effort_limits(robot.effort_limit)
    label = (f"{robot.name}, scenario {scenario.name!r}"
             if scenario.name and scenario.name != robot.name else robot.name)
    findings = [*_effort_findings(robot, label, times, q_d, tau, effort, margin),
                *_speed_findings(robot, label, times, qd_d),
                *_position_findings(robot, label, times, q_d),
                *(Finding("gripper", j, f"{robot.name}: joint {j!r} looks like a gripper "
                          f"({why}) and is not locked; lock it (locked_joints=[{j!r}]) or it "
                          "moves as an arm joint", np.nan, np.nan)
                  for j, why in gripper_like_joints(robot))]
    report = PreflightReport(tuple(findings))
    if strict and findings:
        raise PreflightError(f"pre-flight check of {label}: {len(findings)} problem(s):\n"
                             + str(report), findings)
    if warn:
        for f in findings:
            warnings.warn(f.message, PreflightWarning, stacklevel=2)
    return report


def _effort_findings(robot: Any, label: str, times: np.ndarray, q_d: np.ndarray,
                     tau: np.ndarray, effort: np.ndarray, margin: float) -> list[Finding]:
    out = []
    usable = (1.0 - margin) * effort
    peak = np.abs(tau).max(axis=0)
    for l, name in enumerate(robot.joint_names):
        if not (np.isfinite(effort[l]) and peak[l] > usable[l]):
            continue
        i = int(np.argmax(np.abs(tau[:, l])))
        gravity = abs(float(robot.gravity(q_d[i])[l]))
        verdict = ("exceeds the limit" if peak[l] > effort[l]
                   else f"leaves less than the {margin:.0%} margin for feedback")
        out.append(Finding("effort", name, (
            f"{label}: the reference needs up to {peak[l]:.3g} N·m on {name!r} (t = "
            f"{times[i]:.3g} s, gravity {gravity:.3g} N·m of it) against its "
            f"{effort[l]:.3g} N·m limit: it {verdict} (usable {usable[l]:.3g} N·m); "
            "every controller will saturate"), float(peak[l]), float(effort[l])))
    return out


def _speed_findings(robot: Any, label: str, times: np.ndarray,
                    qd_d: np.ndarray) -> list[Finding]:
    out = []
    vmax = np.asarray(robot.velocity_limit, dtype=float)
    given = np.asarray(getattr(robot, "velocity_given", np.isfinite(vmax)), dtype=bool)
    peak = np.abs(qd_d).max(axis=0)
    for l, name in enumerate(robot.joint_names):
        if given[l] and peak[l] > vmax[l]:
            i = int(np.argmax(np.abs(qd_d[:, l])))
            out.append(Finding("speed", name, (
                f"{label}: the reference moves {name!r} at up to {peak[l]:.3g} rad/s (t = "
                f"{times[i]:.3g} s) against its {vmax[l]:.3g} rad/s velocity limit"),
                float(peak[l]), float(vmax[l])))
    return out


def _position_findings(robot: Any, label: str, times: np.ndarray,
                       q_d: np.ndarray) -> list[Finding]:
    out = []
    lo, hi = np.asarray(robot.position_lower), np.asarray(robot.position_upper)
    for l, name in enumerate(robot.joint_names):
        below, above = q_d[:, l].min() < lo[l] - 1e-9, q_d[:, l].max() > hi[l] + 1e-9
        if below or above:
            value = float(q_d[:, l].min() if below else q_d[:, l].max())
            out.append(Finding("position", name, (
                f"{label}: the reference takes {name!r} to {value:.4g} rad, outside its "
                f"limits [{lo[l]:.4g}, {hi[l]:.4g}] rad"), value,
                float(lo[l] if below else hi[l])))
    return out


def gripper_like_joints(robot: Any) -> list[tuple[str, str]]:
    """The moving joints that look like a gripper: [(joint, why)] (module docstring)."""
    types, mimics = _urdf_joints(getattr(robot, "urdf_xml", "") or "")
    names = list(robot.joint_names)
    out: dict[str, str] = {}
    for name in names:
        words = [w for w in GRIPPER_WORDS if re.search(w, name, re.IGNORECASE)]
        if words:
            out[name] = f"its name contains {words[0]!r}"
    kinds = [types.get(name, "revolute") for name in names]
    revolute = [i for i, k in enumerate(kinds) if k in ("revolute", "continuous")]
    last = revolute[-1] if revolute else -1
    for i, name in enumerate(names):
        if kinds[i] == "prismatic" and i > last and revolute:
            out.setdefault(name, "a prismatic joint after the last revolute one")
        if name in mimics:
            out.setdefault(name, f"it mimics {mimics[name]!r}")
    return [(name, out[name]) for name in names if name in out]


def _urdf_joints(xml: str) -> tuple[dict[str, str], dict[str, str]]:
    """{joint: type} and {joint: mimicked joint} of a URDF text (empty when unreadable)."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError:
        return {}, {}
    types, mimics = {}, {}
    for joint in root.iter("joint"):
        name = joint.get("name")
        if name is None or joint.get("type") is None:
            continue
        types[name] = joint.get("type", "")
        mimic = joint.find("mimic")
        if mimic is not None:
            mimics[name] = mimic.get("joint", "?")
    return types, mimics


#: The centre search aims at this much more slack than the margin (its load ≤ 1 − margin −
#: CENTRE_SLACK), so that the reference about it passes the check with room to spare.
CENTRE_SLACK = 0.05


def feasible_centre(robot: Any, amplitude: np.ndarray, frequency: np.ndarray,
                    phases: np.ndarray, effort: Any = None, *,
                    margin: float = FEEDBACK_MARGIN,
                    start: Sequence[float] | None = None) -> tuple[np.ndarray | None, float]:
    """A centre q_c for the sine reference q_c + a sin(f t + φ) whose inverse dynamics stay
    within 1 − margin of the effort limits, or None when none is found.

    The load of a centre is ρ(q_c) = max over joints and one period (16 instants) of
    |τ_d,l| / τ_max,l. From ``start`` (default: the middle of the joint range; returned as it
    is when ρ ≤ 1 − margin) the least-load centre is searched inside the limits shrunk by the
    amplitude — Powell's method on ρ(q_c) + 10⁻³ ‖q_c − start‖² rad⁻², so that joints which
    do not change the load stay at ``start`` —; then, on the segment from ``start`` to it, the
    point nearest ``start`` whose load is ≤ 1 − margin − :data:`CENTRE_SLACK` (bisection).

    Returns:
        (q_c or None, its load ρ; for None the least load found).
    """
    from scipy.optimize import minimize

    from nfdi.sim.reference import SinusoidReference

    lo, hi = np.asarray(robot.position_lower), np.asarray(robot.position_upper)
    lo = np.where(np.isfinite(lo), lo, -np.pi) + amplitude
    hi = np.where(np.isfinite(hi), hi, np.pi) - amplitude
    hi = np.maximum(hi, lo)
    mid = 0.5 * (lo + hi) if start is None else np.asarray(start, dtype=float)
    tau_max = np.broadcast_to(np.asarray(robot.effort_limit if effort is None else effort,
                                         dtype=float), mid.shape)
    times = np.linspace(0.0, 2 * np.pi / float(np.min(frequency)), 16, endpoint=False)
    finite = np.isfinite(tau_max)

    def load(qc: np.ndarray) -> float:
        ref = SinusoidReference(amplitude, frequency, phases=phases, offsets=np.clip(qc, lo, hi))
        _, _, tau = reference_torques(robot, ref, times)
        return float(np.max(np.abs(tau[:, finite]) / tau_max[finite])) if finite.any() else 0.0

    start_load = load(mid)
    if start_load <= 1.0 - margin:
        return mid, start_load
    best = minimize(lambda q: load(q) + 1e-3 * float(np.sum((q - mid) ** 2)), np.clip(mid, lo, hi),
                    method="Powell", bounds=list(zip(lo, hi, strict=True)),
                    options={"xtol": 1e-3, "ftol": 1e-4, "maxfev": 2000})
    q_best = np.clip(best.x, lo, hi)
    target = 1.0 - margin - CENTRE_SLACK
    best_load = load(q_best)
    if best_load > target:
        return None, best_load
    a, b = 0.0, 1.0  # load(mid + a (q_best − mid)) > target ≥ load(mid + b (…))
    for _ in range(20):
        c = 0.5 * (a + b)
        if load(mid + c * (q_best - mid)) <= target:
            b = c
        else:
            a = c
    centre = mid + b * (q_best - mid)
    return centre, load(centre)


def default_centre(robot: Any, amplitude: np.ndarray, frequency: np.ndarray,
                   phases: np.ndarray, *, start: np.ndarray, strict: bool = False,
                   margin: float = FEEDBACK_MARGIN) -> np.ndarray:
    """The centre of a default sine reference: ``start`` (the middle of the joint range)
    where its load is within 1 − margin, else :func:`feasible_centre`'s, with a
    :class:`~nfdi.errors.PreflightWarning` naming it, or saying that none exists (``start``
    is kept; with ``strict`` a :class:`~nfdi.errors.PreflightError` instead)."""
    if not np.isfinite(np.asarray(robot.effort_limit, dtype=float)).any():
        return np.asarray(start, dtype=float)
    centre, load = feasible_centre(robot, amplitude, frequency, phases, start=start,
                                   margin=margin)
    if centre is not None and np.array_equal(centre, start):
        return centre
    usable = f"{1 - margin:.0%}"
    if centre is None:
        message = (f"{robot.name}: no centre of the default sine within the joint limits "
                   f"keeps its torque within {usable} of the effort limits (least load "
                   f"{load:.0%} of a limit); the middle of the joint range is kept")
        centre = np.asarray(start, dtype=float)
    else:
        moved = [robot.joint_names[i] for i in np.flatnonzero(np.abs(centre - start) > 5e-4)]
        message = (f"{robot.name}: the default sine about the middle of the joint range needs "
                   f"more than {usable} of an effort limit; its centre is moved to q_c = ["
                   f"{', '.join(f'{v:.3f}' for v in centre)}] rad (joints "
                   f"{', '.join(moved)}), where it needs {load:.0%} of a limit at most")
    if strict and "no centre" in message:
        raise PreflightError(message)
    warnings.warn(message, PreflightWarning, stacklevel=3)
    return centre
