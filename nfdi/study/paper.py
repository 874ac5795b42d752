"""The paper's experiments 1 and 2 with the DNF controller, end to end (theory.md §8).

    from nfdi.study.paper import run_paper_experiment
    result, metrics = run_paper_experiment(1, seed=0)

The arm is :meth:`ArmSetup.paper` (plant ``Robot.two_link()``, with experiment 2's payload
through the scenario); the controller is its ``"dnf"``: ``DNFController(model,
model.rule_priors(0.5, seed), gains)`` on the sector model of the nominal arm (m2 = 6.25 kg)
at δ = 0.02 s with the paper's premises, whatever the plant carries.
"""

from __future__ import annotations

from typing import Any

from nfdi.errors import ConfigError, InvalidChoiceError
from nfdi.sim.closed_loop import simulate
from nfdi.sim.metrics import metrics_record, one_step_prediction_error
from nfdi.sim.result import Result

__all__ = ["PAYLOAD_SWITCH_TIME", "VARIANTS", "outside_box_steps", "run_paper_experiment"]

#: Experiment 2's switching variant changes the payload at this time (s).
PAYLOAD_SWITCH_TIME = 30.0
#: ``variant`` values: payload in the plant from t = 0, or switched at 30 s (experiment 2).
VARIANTS = ("payload_from_start", "payload_switch")


def run_paper_experiment(
    experiment: int,
    *,
    seed: int = 0,
    premises: str = "paper",
    variant: str = "payload_from_start",
    gains: Any = None,
    saturate: bool = False,
    progress: bool | None = None,
) -> tuple[Result, dict[str, Any]]:
    """Run experiment 1 or 2 with the DNF controller and compute its metrics.

    Args:
        experiment: 1 or 2.
        seed: seed of the 0–50 % rule priors (and recorded in the Result).
        premises: ``"paper"`` (the five premises (30)) or ``"auto"`` (extracted).
        variant: experiment 2's payload timing, one of :data:`VARIANTS`; experiment 1 accepts
            only the default.
        gains: a :class:`~nfdi.control.gains.DNFGains`; ``None`` → ``DNFGains.tuned()`` (the
            paper's gains with α_M estimated and r = exp(−δΛ); ``DNFGains.paper()`` gives the
            paper's gains as printed, ``DNFGains()`` nfdi's generic-arm defaults).
        saturate: clip at the URDF effort limits (the paper's scenarios run unsaturated).
        progress: tqdm bar (``None``: when stderr is a terminal).

    Returns:
        (result, metrics): metrics is :func:`~nfdi.sim.metrics.metrics_record` (the JSON form of
        ``result.metrics()``) plus
        ``"prediction_error"`` (:func:`~nfdi.sim.metrics.one_step_prediction_error` against
        the controller's nominal robot).

    Raises:
        ConfigError: an unknown experiment or variant.
        DivergenceError: the closed loop diverged (with the partial Result).
    """
    from nfdi.study.setup import ArmSetup

    if variant not in VARIANTS:
        raise InvalidChoiceError("variant", variant, VARIANTS)
    if experiment == 1 and variant != VARIANTS[0]:
        raise ConfigError(f"variant {variant!r} applies to experiment 2 only")
    switch = PAYLOAD_SWITCH_TIME if variant == "payload_switch" else 0.0
    arm = ArmSetup.paper(premises=premises)
    scenario = arm.scenario(experiment=experiment, payload_switch_time=switch,
                            saturate=saturate, seed=seed)
    options = {} if gains is None else {"gains": gains}
    controller = arm.controller("dnf", seed=seed, scenario=scenario, **options)
    result = simulate(arm.robot, controller, scenario, progress=progress)
    metrics = metrics_record(result, scenario)
    metrics["prediction_error"] = one_step_prediction_error(result, arm.model.robot)
    metrics["outside_box"] = outside_box_steps(result)
    return result, metrics


def outside_box_steps(result: Result) -> int:
    """How many controller steps of a DNF run saw a state outside the sector model's box
    (the last ``diagnostics()['outside_box']`` recorded; 0 for a run without it)."""
    counts = result.diagnostics.get("outside_box")
    return int(counts[-1]) if counts is not None and len(counts) else 0
