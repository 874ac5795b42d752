"""The velocity estimate as the registry's controllers take it: ``velocity_estimate=``.

See docs/src/theory.md §9.9. A model-based factory of :mod:`nfdi.study.registry` (``dnf``,
``ct``, ``dct``, ``pd-g``, ``slotine-li``) takes

- ``velocity_estimate=None`` — the measurement as the sensor gives it (the baselines'
  default);
- ``"scenario"`` — the estimate when the run's scenario says the velocity is a difference of
  encoder counts (``Scenario.encoder.velocity == "difference"``), none otherwise: the
  controller is told its sensor, as it is told its period (the DNF's default; with the ideal
  sensor it runs the paper's law unchanged);
- ``"on"`` — always, or a dict ``{"scale": s_o}`` / ``{"bandwidth": ω_o}`` (rad/s) and
  ``"model"`` (below) to set them.

The estimate (:class:`~nfdi.control.velocity_estimate.VelocityObserver`) runs on the
controller's own model: computed torque, discrete computed torque, PD+g and Slotine–Li on the
robot they know (``model=``: the perturbed robot, or the nominal / exact one — an oracle in the
suite, labelled so; ``{"model": "perturbed"}`` picks another, as ``pd-g+obs`` does); the DNF
on the robot its physical priors were fitted to
(``"robot"``, ``robot.perturbed(fraction, seed)``), or on its rule model (``"rule"``: the
priors, ``"rule+learned"``: priors + Ŵ; the only one with ``priors="rule"``). Its bandwidth
ω_o = s_o · 0.5 / δ comes from the tuned table :data:`TUNED_ESTIMATES` (package data
``nfdi/study/tuned_estimates.json``, written by :mod:`nfdi.bench.estimate_tuning`: the search
on the tuning reference, seeds 100–101, 2¹⁶ counts/rev), keyed ``<controller>+obs``; s_o = 1
where the arm was not searched. With the estimate the DNF's sector uses the margin
``alpha_M_margin`` = :data:`~nfdi.study.own_models.DNF_ALPHA_MARGIN` (theory.md §9.8; the
models: :mod:`nfdi.study.own_models`).
"""

from __future__ import annotations

from collections.abc import Mapping
from importlib.resources import files
from typing import Any

from nfdi.errors import ConfigError
from nfdi.study.own_models import DNF_ALPHA_MARGIN, dnf_own_model

__all__ = ["DNF_ALPHA_MARGIN", "ESTIMATES_FILE", "TUNED_ESTIMATES", "dnf_estimate_model",
           "estimate_scale", "estimating", "with_estimate"]

#: Package data file of the tuned estimate bandwidths (the tuned-gains table's format).
ESTIMATES_FILE = "tuned_estimates.json"
_SETTINGS = (None, "scenario", "on")


def _load() -> dict[str, dict[str, dict[str, Any]]]:
    from nfdi.study import tuned_table

    path = files("nfdi.study").joinpath(ESTIMATES_FILE)
    return tuned_table.tuned_entries(tuned_table.load(str(path)))


#: TUNED_ESTIMATES[arm]["<controller>+obs"] = {"scale": s_o, "score", "meets", "delta"}.
TUNED_ESTIMATES: dict[str, dict[str, dict[str, Any]]] = _load()


def estimate_scale(arm: str, controller: str) -> float:
    """s_o of ``controller`` (a registry name, with or without ``+obs``; ``X+pred`` is X's) on
    the suite arm ``arm`` from :data:`TUNED_ESTIMATES`; 1.0 where it was not searched."""
    controller = controller.removesuffix("+pred")
    key = controller if controller.endswith("+obs") else f"{controller}+obs"
    entry = TUNED_ESTIMATES.get(arm, {}).get(key)
    return 1.0 if entry is None else float(entry["scale"])


def estimating(setting: Any, scenario: Any) -> bool:
    """Whether ``velocity_estimate=setting`` runs the estimate in ``scenario`` (module
    docstring).

    Raises:
        ConfigError: a setting other than None, ``"scenario"``, ``"on"`` or a dict.
    """
    if isinstance(setting, Mapping):
        return True
    if setting not in _SETTINGS:
        raise ConfigError(f"velocity_estimate must be one of None, 'scenario', 'on' or a dict "
                          f"{{'scale' | 'bandwidth', 'model'}}; got {setting!r}")
    if setting == "scenario":
        encoder = getattr(scenario, "encoder", None)
        return encoder is not None and encoder.velocity == "difference"
    return setting == "on"


def with_estimate(controller: Any, ctx: Any, setting: Any, model: Any,
                  latency: float = 0.0) -> Any:
    """``controller`` behind a :class:`~nfdi.control.velocity_estimate.VelocityEstimating`
    on ``model`` (an OwnModel) when ``setting`` asks for it in ``ctx.scenario``; else itself.
    ``latency``: the L (s) the controller is told (its observer's torques are aligned to the
    measurement's age; the latency predictor runs after it).

    Raises:
        ConfigError: unknown keys in a dict setting.
    """
    from nfdi.control.velocity_estimate import (
        VelocityEstimating,
        VelocityObserver,
        bandwidth_of_scale,
    )
    from nfdi.study.presets import arm_key

    if not estimating(setting, ctx.scenario):
        return controller
    options = dict(setting) if isinstance(setting, Mapping) else {}
    unknown = sorted(set(options) - {"scale", "bandwidth", "model"})
    if unknown:
        raise ConfigError(f"velocity_estimate takes the keys scale, bandwidth, model; got "
                          f"{unknown}")
    options.pop("model", None)  # the caller chose the model
    if "bandwidth" in options:
        bandwidth = options["bandwidth"]
    else:
        scale = options.get("scale", estimate_scale(arm_key(ctx.arm.robot), ctx.name))
        bandwidth = bandwidth_of_scale(scale, ctx.delta)
    return VelocityEstimating(controller, VelocityObserver(model, bandwidth, ctx.delta),
                              latency=latency)


def dnf_estimate_model(ctx: Any, setting: Any, priors_kind: str, fraction: float | None,
                       controller: Any) -> Any:
    """The DNF's own model for the estimate (``setting["model"]``, or its priors' default:
    :func:`nfdi.study.own_models.dnf_own_model`)."""
    chosen = setting.get("model") if isinstance(setting, Mapping) else None
    return dnf_own_model(ctx, chosen, priors_kind, fraction, controller,
                         "velocity_estimate model", "velocity_estimate={'model': 'rule'}")
