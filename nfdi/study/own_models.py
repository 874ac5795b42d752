"""The controllers' own models as the registry builds them, for the velocity estimate
(``velocity_estimate=``, :mod:`nfdi.study.velocity_estimates`, docs/src/theory.md §9.9) and the
latency predictor (``latency=``, :mod:`nfdi.study.predictors`, theory.md §9.10).

Both run a model the controller knows (:mod:`nfdi.control.own_model`), never the plant:

- the DNF: ``"robot"`` — the robot its physical priors were fitted to,
  ``robot.perturbed(fraction, seed)`` (the default with physical priors; with exact priors the
  nominal robot, an oracle), ``"rule"`` — its rule model, the priors alone (the default and
  the only kind with the paper's ``priors="rule"``), or ``"rule+learned"`` — priors + Ŵ;
- computed torque, discrete computed torque, PD+g and Slotine–Li: the robot they know
  (``model=``), or another of :data:`~nfdi.study.registry.MODEL_KINDS` by name.

A model on the nominal or exact robot (the plant's rigid-body model in every suite scenario)
is an oracle: its label says so. Running either extension, the DNF's sector (24) uses the
margin ``alpha_M_margin`` = :data:`DNF_ALPHA_MARGIN` (theory.md §9.8, §9.10).
"""

from __future__ import annotations

from typing import Any

from nfdi.errors import ConfigError

__all__ = ["DNF_ALPHA_MARGIN", "DNF_MODELS", "ORACLE", "dnf_margin_gains", "dnf_own_model",
           "robot_own_model"]

#: The DNF's sector margin c (DNFGains.alpha_M_margin) when it runs the velocity estimate or
#: the latency predictor.
DNF_ALPHA_MARGIN = 2.0
#: The DNF's own models, by name.
DNF_MODELS = ("robot", "rule", "rule+learned")
#: The label's suffix of a model on the plant's rigid-body model.
ORACLE = " (the plant's rigid-body model: an oracle)"


def dnf_margin_gains(gains: Any) -> Any:
    """The DNF's gains (``None``: the defaults) with the sector margin
    ``alpha_M_margin`` = :data:`DNF_ALPHA_MARGIN`."""
    from nfdi.control.gains import DNFGains

    return (DNFGains() if gains is None else gains).replace(alpha_M_margin=DNF_ALPHA_MARGIN)


def dnf_own_model(ctx: Any, choice: str | None, priors_kind: str, fraction: float | None,
                  controller: Any, option: str, rule_hint: str) -> Any:
    """The DNF's own model ``choice`` (``None``: the default of its priors; module docstring).

    Args:
        ctx: the registry's BuildContext.
        choice: a :data:`DNF_MODELS` name, or ``None``.
        priors_kind: the DNF's priors (``"physical"``, ``"rule"``, ``"exact"``).
        fraction: the physical priors' fraction (``None``: the arm's).
        controller: the DNFController (its rule model).
        option: the option that chose, for the error (``"latency_model"``, ...).
        rule_hint: what to use instead of ``"robot"`` with rule priors, for the error.

    Raises:
        ConfigError: an unknown choice, or ``"robot"`` with rule priors (no robot there).
    """
    from nfdi.control.own_model import RobotModel, RuleModel

    kind = choice or ("rule" if priors_kind == "rule" else "robot")
    if kind not in DNF_MODELS:
        raise ConfigError(f"the DNF's {option} must be one of {', '.join(DNF_MODELS)}; "
                          f"got {kind!r}")
    if kind != "robot":
        return RuleModel(controller, learned=kind == "rule+learned")
    if priors_kind == "rule":
        raise ConfigError(f"the DNF with priors='rule' has no robot model (its priors are "
                          f"perturbed consequents): use {rule_hint}")
    if priors_kind == "exact":
        return RobotModel(ctx.arm.robot, "nominal" + ORACLE)
    frac = ctx.arm.fraction if fraction is None else float(fraction)
    seed = ctx.prior_seed
    return RobotModel(ctx.arm.perturbed_robot(seed, frac),
                      f"perturbed({frac:g}, {seed}): the robot of the physical priors")


def robot_own_model(ctx: Any, choice: str | None, robot: Any, label: str) -> Any:
    """A baseline's own model: the robot it knows (``robot``, ``label``), or the
    :data:`~nfdi.study.registry.MODEL_KINDS` robot named by ``choice``."""
    from nfdi.control.own_model import RobotModel

    if choice is not None:
        robot, label = ctx.known_robot(choice)
    oracle = ORACLE if label.split("(")[0] in ("exact", "nominal") else ""
    return RobotModel(robot, label + oracle)
