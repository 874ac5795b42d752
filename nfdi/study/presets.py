"""Per-arm gain presets: the rule's tuned bandwidth scales, and the paper arm's hand tuning.

    from nfdi.study.presets import gains_for, rule_gains
    rule_gains(robot, box, "slotine-li", delta=0.005)   # {"lam": (...), "kd": (...), ...}
    gains_for(arm, "ct")                                # the same, for an ArmSetup-like arm

Every controller's gains come from :mod:`nfdi.study.gain_rule`; a preset only says *which*
input the rule gets:

- :data:`TUNED` — for each suite arm and controller the bandwidth scale s_c the tuning search
  chose (:mod:`nfdi.bench.tuning`, re-run with ``nfdi bench --retune``), with its score, δ
  and whether the controller met the tracking criterion: package data
  (``nfdi/study/tuned_gains.json``, :mod:`nfdi.study.tuned_table`) that names the command,
  commit and date of the search. The rule turns s_c into gains at any δ.
- :data:`HAND_TUNED` — the shipped two-link arm's gains (docs/src/theory.md §8 and the baselines'
  docstrings) at δ₀ = 0.02 s. The rule returns them unchanged at δ₀ (so ``nfdi reproduce`` and
  ``nfdi compare`` keep their numbers) and rescales them at other δ. The rule's own inertia scaling
  would *not* give them: it makes K ∝ D̂_ll = (15.9, 1.33) kg·m² where the paper's K = diag(60, 30),
  and the paper's Λ = diag(23, 25) has no per-joint reason in the arm; they are the hand tuning the
  two-link results were obtained with.
- Any other arm or controller falls back to s_c = 1 (the rule's base bandwidth).

The ``-1ms`` controllers (``dnn-1ms``, ``slotine-li-1ms``) are the same controller sampled
at 1 ms: they get the gains of the arm's default δ.
"""

from __future__ import annotations

from typing import Any

from nfdi.errors import ConfigError
from nfdi.study import tuned_table
from nfdi.study.dnn_rule import reference_range
from nfdi.study.gain_rule import (
    FAMILIES,
    ArmScales,
    derive_gains,
    family_of,
    reference_positions,
    rescale_gains,
)

__all__ = [
    "HAND_TUNED",
    "HAND_TUNED_DELTA",
    "TUNED",
    "TUNED_TABLE",
    "arm_key",
    "gains_for",
    "is_paper_arm",
    "preset_axis",
    "preset_scale",
    "presets_digest",
    "rule_gains",
]

#: δ₀ (s) of the hand-tuned two-link gains.
HAND_TUNED_DELTA = 0.02

#: The shipped two-link arm's gains at δ₀ = 0.02 s (``dnf``: the fields of DNFGains.tuned()).
HAND_TUNED: dict[str, dict[str, dict[str, Any]]] = {
    "two_link": {
        "dnf": {"preset": "DNFGains.tuned()"},
        "dnn": {"lam": 5.0, "K": (60.0, 30.0), "k_s": 5.0, "eps": 0.05, "gamma_D": 13.0,
                "gamma_C": 12.0, "gamma_G": 25.0,
                "box": ((-1.5, -1.5), (1.5, 1.5), (-4.0, -4.0), (4.0, 4.0)),
                "grid_q": 7, "grid_qv": 5},
        "ct": {"kp": 100.0, "kv": 20.0},
        "dct": {"lam": (23.0, 25.0), "r": 0.091},
        "pd-g": {"kp": (60.0 * 23.0, 30.0 * 25.0), "kd": (60.0, 30.0)},
        "slotine-li": {"lam": 10.0, "kd": (60.0, 30.0), "gamma": 0.01},
    },
}

#: Tuned bandwidth scales: TUNED[arm][controller] = {"scale": s_c, "score": tuning score
#: (rad), "meets": the tracking criterion, "delta": δ (s) of the search}: the package data
#: nfdi/study/tuned_gains.json (:mod:`nfdi.study.tuned_table`), written by the tuning search
#: (nfdi.bench.tuning, ``nfdi bench --retune``), with the command, commit and date of each
#: search in its ``sources`` (:data:`TUNED_TABLE`).
TUNED_TABLE: dict[str, Any] = tuned_table.load()
TUNED: dict[str, dict[str, dict[str, Any]]] = tuned_table.tuned_entries(TUNED_TABLE)


def arm_key(robot: Any) -> str:
    """The preset key of a robot: the shipped or example-robot-data name, else its name."""
    source = getattr(robot, "source", {}) or {}
    return str(source.get("shipped") or source.get("example") or robot.name)


#: Controllers that take another one's tuned scale: the -1ms variants are the same controller
#: sampled faster; ct-nominal is ct-exact on the tuning scenario's nominal plant.
SCALE_OF = {"dnn-1ms": "dnn", "slotine-li-1ms": "slotine-li", "ct-nominal": "ct-exact"}
#: Names that always take the hand-tuned gains (the benchmark's two-link ``dnf (hand)`` row).
HAND_NAMES = frozenset({"dnf-hand"})


def preset_scale(arm: str, controller: str) -> float:
    """s_c of (arm, controller) from :data:`TUNED` (1.0 when the arm was not tuned)."""
    entry = TUNED.get(arm, {}).get(SCALE_OF.get(controller, controller))
    if entry is None:
        return 1.0
    return float(entry["scale"])


def preset_axis(arm: str, controller: str) -> float | None:
    """The second knob of (arm, controller) from :data:`TUNED`
    (:data:`~nfdi.study.gain_rule.SECOND_AXIS`; None: not tuned, the rule's default)."""
    entry = TUNED.get(arm, {}).get(SCALE_OF.get(controller, controller)) or {}
    axis = entry.get("axis")
    return None if axis is None else float(axis)


def rule_gains(robot: Any, box: Any, controller: str, delta: float, *,
               default_delta: float | None = None, q_centre: Any = None,
               scale: float | None = None, reference: Any = None, effort: Any = None,
               axis: float | None = None, hand: bool = True) -> Any:
    """The gains of ``controller`` on ``robot`` at period δ, by the rule and the presets.

    Args:
        robot: the nominal Robot.
        box: its StateBox (the DNN's RBF box).
        controller: a registry name (``dnf``, ``ct-perturbed``, ``slotine-li-1ms``, ...).
        delta: the controller's δ (s).
        default_delta: the arm's default δ, used instead of δ by the ``-1ms`` controllers
            (None: δ).
        q_centre: q_c of the rule (None: the middle of the joint range).
        scale: override the preset's s_c (the tuning search uses this).
        reference: the reference whose positions the effort bound is checked along (None:
            q_c alone).
        effort: the actuators' τ_max in place of the URDF efforts (a scenario's
            ``effort_limit``; None: the URDF's).
        axis: override the preset's second knob (the tuning search; None: the tuned one,
            else the rule's default).
        hand: the hand-tuned gains where the arm has them (:data:`HAND_TUNED`); False: the
            rule's (``dnf-hand`` takes the hand-tuned ones whatever ``hand`` says).

    Returns:
        ``DNFGains`` for ``dnf``; otherwise a dict of the controller's keyword arguments (the
        DNN's also has ``tube``, the box of its RBF centres, by the rule; ``box`` and
        ``grid_q``/``grid_qv`` where hand-tuned).
    """
    family = family_of(controller)
    if controller.endswith("-1ms") and default_delta is not None:
        delta = default_delta
    path = None if reference is None else reference_positions(reference)
    ranges = None if reference is None else reference_range(reference)
    arm = ArmScales.from_robot(robot, box, q_centre, reference_q=path, effort=effort,
                               reference_range=ranges)
    key = arm_key(robot)
    hand_gains = HAND_TUNED.get(key, {}).get(family)
    if controller in HAND_NAMES and (hand_gains is None or scale is not None):
        raise ConfigError(f"{controller!r} is the hand-tuned {family} of "
                          f"{', '.join(HAND_TUNED)}; {key!r} has no hand-tuned gains")
    if hand_gains is not None and scale is None and (hand or controller in HAND_NAMES):
        if arm.n != 2:
            raise ConfigError(f"hand-tuned presets of {key!r} are for 2 joints; the robot has "
                              f"{arm.n}")
        return _hand_tuned(family, hand_gains, arm, delta)
    s = preset_scale(key, controller) if scale is None else float(scale)
    knob = preset_axis(key, controller) if axis is None else axis
    gains = derive_gains(family, arm, delta, s, knob)
    return _dnf_gains(gains, delta) if family == "dnf" else gains


def _hand_tuned(family: str, hand: dict[str, Any], arm: ArmScales, delta: float) -> Any:
    if family != "dnf":
        return rescale_gains(family, hand, arm, HAND_TUNED_DELTA, delta)
    from nfdi.control.gains import DNFGains

    tuned = DNFGains.tuned()
    if abs(delta - HAND_TUNED_DELTA) <= 1e-12 * HAND_TUNED_DELTA:
        return tuned
    moved = rescale_gains("dnf", {"lam": tuned.lam, "r0": tuned.r0}, arm, HAND_TUNED_DELTA,
                          delta)
    return tuned.replace(lam=moved["lam"], r0=moved["r0"], delta=delta)


def _dnf_gains(gains: dict[str, Any], delta: float) -> Any:
    from nfdi.control.gains import DNFGains

    return DNFGains(lam=gains["lam"], r0=gains["r0"], delta=delta)


def is_paper_arm(arm: Any) -> bool:
    """The shipped two-link arm at δ₀ = 0.02 s (where the hand-tuned gains apply as they are)."""
    return arm_key(arm.robot) == "two_link" and abs(arm.delta - HAND_TUNED_DELTA) < 1e-12


def gains_for(arm: Any, controller: str, scale: float | None = None, *,
              effort: Any = None, axis: float | None = None,
              hand: bool = True) -> dict[str, Any]:
    """Factory keywords of ``controller`` on ``arm`` (anything with ``robot``, ``box``,
    ``delta``; and ``reference`` and ``centre``, which an ArmSetup has): ``{"gains":
    DNFGains}`` for ``dnf``; the DNN's with the rule's ``tube`` of its RBF centres and without a
    hand-tuned ``box`` (its factory then places them as the paper did).

    ``controller`` is a name of :data:`~nfdi.study.gain_rule.FAMILIES` (its own tuned scale,
    e.g. ``ct-exact``) or a family (``ct``: the scale of its realistic variant,
    ``ct-perturbed``); ``scale`` overrides the preset's s_c (the tuning search); ``effort``
    the actuators' τ_max the rule designs for (a scenario's ``effort_limit``; None: the URDF's);
    ``axis`` the second knob (:data:`~nfdi.study.gain_rule.SECOND_AXIS`, the tuning search);
    ``hand`` whether hand-tuned gains (:data:`HAND_TUNED`) apply where they exist.
    """
    name = controller if controller in FAMILIES else _FAMILY_NAME.get(controller)
    if name is None:
        raise ConfigError(f"no gain preset for controller {controller!r}; known: "
                          f"{', '.join([*_FAMILY_NAME, *FAMILIES])}")
    family = family_of(name)
    gains = rule_gains(arm.robot, arm.box, name, arm.delta, scale=scale,
                       reference=getattr(arm, "reference", None),
                       q_centre=getattr(arm, "centre", None), effort=effort, axis=axis,
                       hand=hand)
    if family == "dnf":
        return {"gains": gains}
    return {k: v for k, v in gains.items() if k not in ("box", "grid_q", "grid_qv")}


#: The registry name whose tuned scale a family's factory gets (the realistic variant).
_FAMILY_NAME = {"dnf": "dnf", "dnn": "dnn", "ct": "ct-perturbed", "dct": "dct-perturbed",
                "pd-g": "pd-g", "slotine-li": "slotine-li", "pid-g": "pid-g", "ct-i": "ct-i",
                "ct-dob": "ct-dob", "tdc": "tdc", "smc": "smc"}


def presets_digest(arm: Any, controller: str) -> str:
    """SHA-256 (16 hex digits) of :func:`gains_for`'s answer, for a study's run hash."""
    import hashlib
    import json

    from nfdi.sim.result import jsonable

    gains = gains_for(arm, controller)
    doc = {k: (v.to_dict() if hasattr(v, "to_dict") else v) for k, v in gains.items()}
    text = json.dumps(jsonable(doc, "gain presets", nan_to_none=True), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]
