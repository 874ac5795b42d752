"""The latency predictor as the registry's controllers take it: ``latency=``.

See docs/src/theory.md §9.10. A model-based factory of :mod:`nfdi.study.registry` (``dnf``,
``ct``, ``dct``, ``pd-g``, ``slotine-li``) takes

- ``latency=0`` (the default) — no predictor: the law as it is, bit for bit;
- ``latency=L`` — told L seconds (≥ 0; it may differ from the scenario's, and both are
  recorded in the controller's config);
- ``latency="scenario"`` — told the run's own ``Scenario.measurement_latency`` (0 without a
  scenario): what the ``X+pred`` aliases pass;

and ``latency_model=`` the model the predictor runs (:mod:`nfdi.control.latency_predictor`):

- the DNF: ``"robot"`` — the robot its physical priors were fitted to,
  ``robot.perturbed(fraction, seed)`` (the default with physical priors), ``"rule"`` — its
  rule model, the priors alone (the default with the paper's ``priors="rule"``, where the
  rule model is the only kind), or ``"rule+learned"`` — priors + Ŵ; with exact priors
  ``"robot"`` is the nominal robot, an oracle. The defaults were chosen on the tuning
  scenario (seeds 100–101, ``benchmarks/latency_model_choice.py``): ``"robot"`` is the one
  model that diverged on no arm there; ``"rule+learned"`` diverged on six of the eight.
  Told a latency, the DNF's sector (24) uses the margin ``alpha_M_margin`` =
  :data:`~nfdi.study.own_models.DNF_ALPHA_MARGIN` (theory.md §9.10: the prediction error
  otherwise excites the lightest joint's deflection at the Nyquist frequency; the same margin
  as the velocity estimate's, §9.8);
- computed torque, discrete computed torque, PD+g and Slotine–Li: the robot they know
  (``model=``), or another of :data:`~nfdi.study.registry.MODEL_KINDS` by name — PD+g's
  default is the perturbed robot, as its ``nominal`` one is the plant's rigid-body model in
  the suite.

A predictor on the nominal or exact robot (the plant's rigid-body model in every suite
scenario) is an oracle: its model's label says so (the models: :mod:`nfdi.study.own_models`,
shared with the velocity estimate). With both ``velocity_estimate=`` and ``latency=`` the
estimate is outermost: the measurement → the estimate → the predictor, from the estimated
state → the law.
"""

from __future__ import annotations

import math
from typing import Any

from nfdi.errors import ConfigError
from nfdi.study.own_models import DNF_ALPHA_MARGIN, DNF_MODELS, dnf_own_model, robot_own_model

__all__ = ["DNF_ALPHA_MARGIN", "DNF_MODELS", "dnf_prediction_model", "robot_prediction_model",
           "told_latency", "with_predictor"]


def told_latency(setting: Any, scenario: Any) -> float:
    """L (s) that ``latency=setting`` tells the controller in ``scenario`` (module docstring).

    Raises:
        ConfigError: a setting other than a number ≥ 0 or ``"scenario"``.
    """
    if setting is None:
        return 0.0
    if isinstance(setting, str):
        if setting != "scenario":
            raise ConfigError(f"latency must be a number of seconds ≥ 0 or 'scenario' (the "
                              f"run's measurement_latency), got {setting!r}")
        return float(getattr(scenario, "measurement_latency", 0.0))
    if isinstance(setting, bool) or not isinstance(setting, (int, float)) \
            or not (math.isfinite(setting) and setting >= 0):
        raise ConfigError(f"latency must be a number of seconds ≥ 0 or 'scenario', got "
                          f"{setting!r}")
    return float(setting)


def with_predictor(controller: Any, ctx: Any, setting: Any, model: Any) -> Any:
    """``controller`` behind a :class:`~nfdi.control.latency_predictor.Predicting` on
    ``model`` (an OwnModel, or a callable returning one) when told a latency L > 0; else
    itself."""
    latency = told_latency(setting, ctx.scenario)
    if latency == 0.0:
        return controller
    from nfdi.control.latency_predictor import LatencyPredictor, Predicting

    own = model() if callable(model) else model
    scenario_latency = getattr(ctx.scenario, "measurement_latency", None)
    return Predicting(controller, LatencyPredictor(own, latency, ctx.delta),
                      scenario_latency=scenario_latency)


def dnf_prediction_model(ctx: Any, choice: str | None, priors_kind: str,
                         fraction: float | None, controller: Any) -> Any:
    """The DNF's own model for the predictor (``latency_model=``, or its priors' default:
    :func:`nfdi.study.own_models.dnf_own_model`)."""
    return dnf_own_model(ctx, choice, priors_kind, fraction, controller, "latency_model",
                         "latency_model='rule' or 'rule+learned'")


def robot_prediction_model(ctx: Any, choice: str | None, robot: Any, label: str) -> Any:
    """A baseline's own model for the predictor (:func:`nfdi.study.own_models.robot_own_model`)."""
    return robot_own_model(ctx, choice, robot, label)
