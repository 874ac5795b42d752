"""Controllers by name, for every study: one factory per controller, and aliases.

    from nfdi.study import available_controllers, register_controller
    print(available_controllers())            # {name: one-line description}

    @register_controller("pd-soft")
    def pd_soft(ctx, kp=50.0, kd=5.0):
        \"\"\"PD + gravity with soft gains.\"\"\"
        from nfdi.control.baselines import PDGravityController
        return PDGravityController(ctx.arm.robot, ctx.delta, kp=kp, kd=kd, name=ctx.name)

A factory takes a :class:`BuildContext` (the :class:`~nfdi.study.setup.ArmSetup`, the control
period, the prior seed, the scenario, the name asked for) and keyword overrides, and returns
a :class:`~nfdi.control.base.Controller`. The arm's gain presets
(:func:`nfdi.study.presets.gains_for`) come first, then an alias's overrides, then the
caller's. An alias is a name for (registered name, explicit overrides): ``dnn-1ms`` is
``dnn`` with ``delta=0.001``; the command line's ``ct`` and ``pd`` are ``ct-perturbed`` and
``pd-g`` with ``model="perturbed"``.
"""

from __future__ import annotations

import difflib
import importlib
import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from nfdi._checks import seed as check_seed
from nfdi.errors import ConfigError, InvalidChoiceError

if TYPE_CHECKING:  # annotations only
    from nfdi.sim.scenario import Scenario
    from nfdi.study.setup import ArmSetup

__all__ = [
    "BuildContext",
    "accepts",
    "available_controllers",
    "base_name",
    "build_controller",
    "controller_delta",
    "is_seeded",
    "law_version",
    "options",
    "register_alias",
    "register_controller",
]

#: What a model-based controller knows: the plant at t = 0, with the scenario's payloads present
#: from the start ("exact"; a payload added later is unknown to every controller), the nominal
#: arm, or the arm with perturbed inertial parameters.
MODEL_KINDS = ("exact", "nominal", "perturbed")


@dataclass(frozen=True)
class BuildContext:
    """What a factory builds a controller from.

    Attributes:
        arm: the :class:`~nfdi.study.setup.ArmSetup`.
        delta: the controller's period δ (s).
        seed: the prior / perturbation seed of this run (``None``: the arm's).
        scenario: the run's scenario (``None`` when built outside a run).
        name: the name asked for (the controller's label).
    """

    arm: ArmSetup
    delta: float  # δ
    seed: int | None
    scenario: Scenario | None
    name: str

    @property
    def prior_seed(self) -> int:
        """The seed of the priors / perturbed model: the run's, else the arm's."""
        return self.arm.seed if self.seed is None else int(self.seed)

    def known_robot(self, kind: str) -> tuple[Any, str]:
        """(robot, label) a model-based controller knows, :data:`MODEL_KINDS`."""
        if kind == "nominal":
            return self.arm.robot, "nominal"
        if kind == "exact":  # the plant at t = 0: a later payload change is unknown
            robot = self.arm.robot
            for change in getattr(self.scenario, "payload_changes", ()):
                if change.time <= 0.0:
                    robot = change.apply(robot)
            return robot, "exact"
        if kind == "perturbed":
            seed = self.prior_seed
            return (self.arm.perturbed_robot(seed),
                    f"perturbed({self.arm.fraction:g}, {seed})")
        raise ConfigError(f"model must be one of {', '.join(MODEL_KINDS)}; got {kind!r}")


@dataclass(frozen=True)
class _Entry:
    name: str
    factory: Callable[..., Any]
    summary: str
    seeded: bool
    presets: bool = False
    base: str | None = None
    overrides: dict[str, Any] = field(default_factory=dict)
    law_module: str | None = None
    gains_of: tuple[str, ...] = ()


_REGISTRY: dict[str, _Entry] = {}
#: Aliases that take the gain presets of another name (``ct-exact+obs``, ``ct-exact+pred``:
#: ``ct-exact``'s).
_GAINS_OF: dict[str, str] = {}


def _first_line(doc: str | None) -> str:
    return (doc or "").strip().splitlines()[0] if (doc or "").strip() else ""


def register_controller(
    name: str, *, summary: str | None = None, seeded: bool = False, presets: bool = False,
    law_module: str | None = None, gains_of: str | tuple[str, ...] = (),
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorator: register ``factory(ctx: BuildContext, **overrides) -> Controller``.

    Args:
        name: the controller's name in every study (``nfdi compare``, the benchmarks).
        summary: one line for :func:`available_controllers` (default: the docstring's first).
        seeded: the runs depend on the prior seed (a study runs them once per seed).
        presets: the factory takes the arm's gain presets
            (:func:`nfdi.study.presets.gains_for` knows ``name``); a user's controller
            gets only its own defaults and the caller's overrides.
        law_module: the module whose integer ``LAW_VERSION`` versions the controller's law
            (the module defining its class, e.g. ``"my_package.my_controller"``): a saved run
            of another version is re-run on resume (:func:`law_version`); None: unversioned.
        gains_of: for a factory that passes ``**gains`` on: the callables that take them
            (``"module:Class"`` or ``"module:Class.method"``), whose keyword-only parameters
            are the factory's options too — a wrong one is a ConfigError listing them all
            (without it, a ``**gains`` factory's keywords are not checked).
    """
    callables = (gains_of,) if isinstance(gains_of, str) else tuple(gains_of)

    def decorate(factory: Callable[..., Any]) -> Callable[..., Any]:
        _REGISTRY[name] = _Entry(name, factory, summary or _first_line(factory.__doc__),
                                 bool(seeded), bool(presets), law_module=law_module,
                                 gains_of=callables)
        return factory

    return decorate


def register_alias(name: str, base: str, summary: str, *, seeded: bool | None = None,
                   **overrides: Any) -> None:
    """Register ``name`` as (``base``, ``overrides``); ``seeded`` defaults to the base's."""
    entry = _entry(base)
    _REGISTRY[name] = _Entry(name, entry.factory, summary,
                             entry.seeded if seeded is None else bool(seeded), entry.presets,
                             entry.base or base, {**entry.overrides, **overrides},
                             entry.law_module, entry.gains_of)


def _entry(name: str) -> _Entry:
    try:
        return _REGISTRY[name]
    except KeyError:
        raise InvalidChoiceError("controller", name, _REGISTRY) from None


def available_controllers() -> dict[str, str]:
    """Every registered name with its one-line description, in registration order."""
    return {name: e.summary for name, e in _REGISTRY.items()}


def base_name(name: str) -> str:
    """The registered factory's name behind ``name`` (itself unless an alias)."""
    entry = _entry(name)
    return entry.base or entry.name


def is_seeded(name: str) -> bool:
    """Whether runs of ``name`` depend on the prior seed."""
    return _entry(name).seeded


def law_version(name: str) -> int | None:
    """The ``LAW_VERSION`` of the law behind ``name`` (its registered ``law_module``; None for
    a controller registered without one)."""
    law = _entry(name).law_module
    if law is None:
        return None
    return getattr(importlib.import_module(law), "LAW_VERSION", None)


def _merged(name: str, arm: Any, overrides: dict[str, Any],
            scenario: Any = None) -> tuple[_Entry, dict[str, Any]]:
    """The entry and its keywords: presets (for the scenario's effort limits, when it sets
    them), then the alias's overrides, then the caller's."""
    entry = _entry(name)
    effort = getattr(scenario, "effort_limit", None)
    merged = {**preset_keywords(name, arm, effort=effort), **entry.overrides}
    for key, value in overrides.items():  # a dict refines a preset object (e.g. DNFGains)
        old = merged.get(key)            # or a dict (velocity_estimate={"scale": ...})
        if isinstance(value, dict) and isinstance(old, dict):
            merged[key] = {**old, **value}
        else:
            merged[key] = (old.replace(**value) if isinstance(value, dict)
                           and hasattr(old, "replace") and not isinstance(old, str) else value)
    return entry, merged


def preset_keywords(name: str, arm: Any, *, effort: Any = None) -> dict[str, Any]:
    """The arm's gain presets for ``name`` (an alias gets its own tuned scale where the tuning
    search tuned it, e.g. ``ct-exact``; empty for a controller without presets), designed for
    the actuators' ``effort`` limits (None: the URDF's)."""
    from nfdi.study.gain_rule import FAMILIES

    entry = _entry(name)
    if not entry.presets:
        return {}
    name = _GAINS_OF.get(name, name)
    family = name if name in FAMILIES else entry.base or entry.name
    return arm.gains(family) if effort is None else arm.gains(family, effort=effort)


def controller_delta(name: str, arm: Any, overrides: dict[str, Any] | None = None) -> float:
    """The period δ the controller ``name`` runs at on ``arm`` (an override, else the arm's)."""
    _, kwargs = _merged(name, arm, dict(overrides or {}))
    return float(kwargs.get("delta", arm.delta))


def accepts(name: str, keyword: str) -> bool:
    """Whether the factory of ``name`` names the override ``keyword`` (e.g. ``model``)."""
    return keyword in inspect.signature(_entry(name).factory).parameters


def _takes_any(name: str) -> bool:
    params = inspect.signature(_entry(name).factory).parameters.values()
    return any(p.kind is p.VAR_KEYWORD for p in params)


#: keywords a ``**gains`` factory fills itself (not the caller's options)
_FACTORY_FILLED = ("name", "model_label", "prior_label")


def options(name: str) -> tuple[str, ...] | None:
    """The override keywords the controller ``name`` takes: its factory's named ones, the
    keyword-only parameters of its ``gains_of`` callables, and ``delta``; None when a
    ``**gains`` factory does not say where they go (its keywords are not checked)."""
    entry = _entry(name)
    params = list(inspect.signature(entry.factory).parameters.values())[1:]
    names = [p.name for p in params if p.kind is not p.VAR_KEYWORD]
    if _takes_any(name):
        if not entry.gains_of:
            return None
        for target in entry.gains_of:
            for p in inspect.signature(_resolve(target)).parameters.values():
                if p.kind is p.KEYWORD_ONLY and p.name not in (*names, *_FACTORY_FILLED):
                    names.append(p.name)
    return (*names, "delta")


def _resolve(target: str) -> Callable[..., Any]:
    module, _, qualname = target.partition(":")
    obj: Any = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


def build_controller(name: str, arm: Any, *, seed: int | None = None, scenario: Any = None,
                     **overrides: Any) -> Any:
    """The controller ``name`` for ``arm`` (presets, alias and ``overrides`` merged).

    Raises:
        ConfigError: an unknown name, an override the controller does not take (the message
            lists those it takes), or a seed that is not an integer ≥ 0.
    """
    entry, kwargs = _merged(name, arm, overrides, scenario)
    delta = float(kwargs.pop("delta", arm.delta))
    valid = options(name)
    bad = [] if valid is None else [k for k in kwargs if k not in valid]
    if bad:
        close = [v for v in valid if v.lower() == bad[0].lower()] or difflib.get_close_matches(
            bad[0], valid, n=1)
        guess = f" (did you mean {close[0]!r}?)" if close else ""
        raise ConfigError(f"controller {name!r} takes no option {bad}{guess}; its options: "
                          f"{', '.join(valid)}")
    ctx = BuildContext(arm, delta, None if seed is None else check_seed(seed), scenario, name)
    return entry.factory(ctx, **kwargs)


# ---------------------------------------------------------------------- nfdi's controllers
@register_controller("dnf", seeded=True, presets=True, law_module="nfdi.control.dnf")
def _dnf(ctx: BuildContext, gains: Any = None, priors: str | None = None,
         fraction: float | None = None, model: str | None = None,
         allow_uncertified: bool = False, velocity_estimate: Any = "scenario",
         latency: Any = 0, latency_model: str | None = None) -> Any:
    """DNF (neuro-fuzzy dynamic inversion) on the arm's sector model; priors by name.

    With the velocity estimate (theory.md §9.9) when told its encoder differences the velocity
    (``velocity_estimate="scenario"``, the default) or asked (``"on"``, a dict); told a latency
    (``latency=``, theory.md §9.10) it runs the state predictor on its own model
    (``latency_model=``: :mod:`nfdi.study.predictors`). With both, the estimate is outermost.
    """
    from nfdi.control.dnf import DNFController
    from nfdi.study.own_models import dnf_margin_gains
    from nfdi.study.predictors import dnf_prediction_model, told_latency, with_predictor
    from nfdi.study.velocity_estimates import dnf_estimate_model, estimating, with_estimate

    kind = "exact" if model == "exact" else priors
    rules = ctx.arm.priors(kind, fraction=fraction, seed=ctx.prior_seed, delta=ctx.delta)
    estimate = estimating(velocity_estimate, ctx.scenario)
    told = told_latency(latency, ctx.scenario)
    if estimate or told > 0:  # theory.md §9.8, §9.10
        gains = dnf_margin_gains(gains)
    ctrl = DNFController(ctx.arm.model_at(ctx.delta), rules, gains, name=ctx.name,
                         allow_uncertified=bool(allow_uncertified))
    priors_kind = kind or ctx.arm.prior_kind
    predicting = with_predictor(ctrl, ctx, latency, lambda: dnf_prediction_model(
        ctx, latency_model, priors_kind, fraction, ctrl))
    if not estimate:
        return predicting
    own = dnf_estimate_model(ctx, velocity_estimate, priors_kind, fraction, ctrl)
    return with_estimate(predicting, ctx, velocity_estimate, own, latency=told)


def _extended(ctx: BuildContext, ctrl: Any, velocity_estimate: Any, latency: Any,
              latency_model: str | None, robot: Any, label: str) -> Any:
    """``ctrl`` behind the latency predictor (``latency=``) and, outermost, the velocity
    estimate (``velocity_estimate=``), each when asked, each on the robot it knows or the
    :data:`MODEL_KINDS` robot its option names (``latency_model=``,
    ``velocity_estimate["model"]``): :mod:`nfdi.study.own_models`."""
    from nfdi.study.own_models import robot_own_model
    from nfdi.study.predictors import told_latency, with_predictor
    from nfdi.study.velocity_estimates import estimating, with_estimate

    ctrl = with_predictor(ctrl, ctx, latency,
                          lambda: robot_own_model(ctx, latency_model, robot, label))
    if not estimating(velocity_estimate, ctx.scenario):
        return ctrl
    kind = velocity_estimate.get("model") if isinstance(velocity_estimate, dict) else None
    return with_estimate(ctrl, ctx, velocity_estimate, robot_own_model(ctx, kind, robot, label),
                         latency=told_latency(latency, ctx.scenario))


@register_controller("dnn", presets=True, law_module="nfdi.control.baselines.dnn",
                     gains_of=("nfdi.control.baselines.dnn:DNNController.for_box",
                               "nfdi.control.baselines.dnn:DNNController"))
def _dnn(ctx: BuildContext, tube: Any = None, **gains: Any) -> Any:
    """Ge–Lee–Harris RBF adaptive control (no model), centres over the reference tube.

    ``tube`` = (q_lower, q_upper, v_lower, v_upper), the box of the RBF centres (the gain
    rule's reference tube, :mod:`nfdi.study.dnn_rule`); None: the paper's grids on a
    two-joint arm (``DNNController.two_link``), else the arm's state box.
    """
    from nfdi.control.baselines import DNNController

    if tube is not None:
        return DNNController.for_box(ctx.delta, *tube, name=ctx.name, **gains)
    if ctx.arm.robot.n == 2:
        return DNNController.two_link(ctx.delta, name=ctx.name, **gains)
    box = ctx.arm.box
    n = ctx.arm.robot.n
    return DNNController.for_box(ctx.delta, box.lower[:n], box.upper[:n], box.lower[n:],
                                 box.upper[n:], name=ctx.name, **gains)


def _on_known_robot(ctx: BuildContext, cls_name: str, model: str, velocity_estimate: Any,
                    latency: Any, latency_model: str | None, **gains: Any) -> Any:
    """``nfdi.control.baselines.<cls_name>(robot, δ, ...)`` on the robot ``model`` names, behind
    the predictor and the velocity estimate when asked (:func:`_extended`)."""
    from nfdi.control import baselines

    robot, label = ctx.known_robot(model)
    ctrl = getattr(baselines, cls_name)(robot, ctx.delta, name=ctx.name, model_label=label,
                                        **gains)
    return _extended(ctx, ctrl, velocity_estimate, latency, latency_model, robot, label)


@register_controller("ct", seeded=True, presets=True,
                     law_module="nfdi.control.baselines.computed_torque",
                     gains_of="nfdi.control.baselines:ComputedTorqueController")
def _ct(ctx: BuildContext, model: str = "perturbed", velocity_estimate: Any = None,
        latency: Any = 0, latency_model: str | None = None, **gains: Any) -> Any:
    """Computed torque (continuous design) on the robot it knows (model=)."""
    return _on_known_robot(ctx, "ComputedTorqueController", model, velocity_estimate, latency,
                           latency_model, **gains)


@register_controller("dct", seeded=True, presets=True,
                     law_module="nfdi.control.baselines.computed_torque",
                     gains_of="nfdi.control.baselines:DiscreteComputedTorqueController")
def _dct(ctx: BuildContext, model: str = "perturbed", velocity_estimate: Any = None,
         latency: Any = 0, latency_model: str | None = None, **gains: Any) -> Any:
    """Discrete computed torque, S(k+1) = r S(k), on the robot it knows (model=)."""
    return _on_known_robot(ctx, "DiscreteComputedTorqueController", model, velocity_estimate,
                           latency, latency_model, **gains)


@register_controller("pd-g", presets=True, law_module="nfdi.control.baselines.pd",
                     gains_of="nfdi.control.baselines:PDGravityController")
def _pd_g(ctx: BuildContext, model: str = "nominal", velocity_estimate: Any = None,
          latency: Any = 0, latency_model: str | None = "perturbed", **gains: Any) -> Any:
    """PD + gravity compensation from the known robot (default the nominal arm: in the suite the
    plant's rigid-body model, an oracle gravity; ``pd`` is the perturbed one)."""
    from nfdi.control.baselines import PDGravityController

    robot, label = ctx.known_robot(model)
    ctrl = PDGravityController(robot, ctx.delta, name=ctx.name, **gains)
    return _extended(ctx, ctrl, velocity_estimate, latency, latency_model, robot, label)


@register_controller("slotine-li", seeded=True, presets=True,
                     law_module="nfdi.control.baselines.slotine_li",
                     gains_of="nfdi.control.baselines:SlotineLiController")
def _slotine_li(ctx: BuildContext, model: str = "perturbed", velocity_estimate: Any = None,
                latency: Any = 0, latency_model: str | None = None,
                **gains: Any) -> Any:
    """Slotine–Li adaptive control, π̂(0) from the known robot (default perturbed)."""
    from nfdi.control.baselines import SlotineLiController

    robot, label = ctx.known_robot(model)
    ctrl = SlotineLiController(ctx.arm.robot, ctx.delta, robot.inertial_parameters(),
                               name=ctx.name, prior_label=label, **gains)
    return _extended(ctx, ctrl, velocity_estimate, latency, latency_model, robot, label)


# ---------------------------------------------------------------- practitioners' baselines
# (docs/src/theory.md §9.12): each on the perturbed robot unless model= says otherwise


@register_controller("pid-g", seeded=True, presets=True,
                     law_module="nfdi.control.baselines.integral",
                     gains_of="nfdi.control.baselines:PIDGravityController")
def _pid_g(ctx: BuildContext, model: str = "perturbed", velocity_estimate: Any = None,
           latency: Any = 0, latency_model: str | None = None, **gains: Any) -> Any:
    """PD + gravity + clamped integral (anti-windup), ĝ of the known robot (default perturbed)."""
    return _on_known_robot(ctx, "PIDGravityController", model, velocity_estimate, latency,
                           latency_model, **gains)


@register_controller("ct-i", seeded=True, presets=True,
                     law_module="nfdi.control.baselines.integral",
                     gains_of="nfdi.control.baselines:ComputedTorqueIntegralController")
def _ct_i(ctx: BuildContext, model: str = "perturbed", velocity_estimate: Any = None,
          latency: Any = 0, latency_model: str | None = None, **gains: Any) -> Any:
    """Computed torque + clamped integral of e on the known robot (default perturbed)."""
    return _on_known_robot(ctx, "ComputedTorqueIntegralController", model, velocity_estimate,
                           latency, latency_model, **gains)


@register_controller("ct-dob", seeded=True, presets=True,
                     law_module="nfdi.control.baselines.disturbance_observer",
                     gains_of="nfdi.control.baselines:ComputedTorqueDOBController")
def _ct_dob(ctx: BuildContext, model: str = "perturbed", velocity_estimate: Any = None,
            latency: Any = 0, latency_model: str | None = None, check: bool = True,
            **gains: Any) -> Any:
    """Computed torque + momentum disturbance observer on the known robot (default perturbed),
    ω_Q lowered until the observer loop is stable along the reference (``check=``)."""
    if check and "omega_q" in gains:
        robot, _ = ctx.known_robot(model)
        gains["omega_q"] = stable_observer_bandwidth(ctx, robot, gains["omega_q"])
    return _on_known_robot(ctx, "ComputedTorqueDOBController", model, velocity_estimate,
                           latency, latency_model, **gains)


def stable_observer_bandwidth(ctx: BuildContext, robot: Any, omega_q: Any) -> tuple:
    """ω_Q × 0.8^j for the first j = 0..19 whose observer loop I − δ K_O D̂ D̄⁻¹ contracts at the
    reference's positions (D̂ the known robot's, D̄ the nominal arm's, which the gain rule reads:
    docs/src/theory.md §9.12): spectral radius ≤ max(RADIUS_MAX, 1 − ½ δ min ω_Q) — at least
    half the slowest designed rate; where none does, the j of the smallest radius."""
    import numpy as np

    from nfdi.control.baselines.disturbance_observer import observer_admits, observer_radius
    from nfdi.study.gain_rule import reference_positions

    reference = getattr(ctx.arm, "reference", None)
    positions = ([ctx.arm.centre] if reference is None else
                 reference_positions(reference, samples=21))
    w0 = np.broadcast_to(np.asarray(omega_q, dtype=float), (robot.n,))
    tried = []
    for j in range(20):
        w = w0 * 0.8**j
        radius = observer_radius(robot, ctx.arm.robot, ctx.delta, w, positions)
        if observer_admits(radius, ctx.delta, w):
            break
        tried.append((radius, j))
    else:
        w = w0 * 0.8 ** min(tried)[1]
    return tuple(float(f"{v:.4g}") for v in w)


@register_controller("tdc", presets=True, law_module="nfdi.control.baselines.time_delay",
                     gains_of="nfdi.control.baselines:TimeDelayController")
def _tdc(ctx: BuildContext, lowpass: Any = "rule", **gains: Any) -> Any:
    """Time-delay control: M̄ a_cmd + low-passed u(k−1) − M̄ q̈(k−1), no model (M̄ a gain)

    ``lowpass="rule"``: ω_f = min(2 sqrt(K_p), 0.5/δ)
    (:func:`~nfdi.control.baselines.time_delay.lowpass_bandwidth`); None or 0: unfiltered.
    """
    from nfdi.control.baselines import TimeDelayController
    from nfdi.control.baselines.time_delay import DEFAULT_KP, lowpass_bandwidth

    if isinstance(lowpass, str) and lowpass == "rule":
        lowpass = lowpass_bandwidth(gains.get("kp", DEFAULT_KP), ctx.delta)
    return TimeDelayController(ctx.arm.robot.n, ctx.delta, name=ctx.name, lowpass=lowpass,
                               **gains)


@register_controller("smc", seeded=True, presets=True,
                     law_module="nfdi.control.baselines.sliding_mode",
                     gains_of="nfdi.control.baselines:SlidingModeController")
def _smc(ctx: BuildContext, model: str = "perturbed", velocity_estimate: Any = None,
         latency: Any = 0, latency_model: str | None = None, **gains: Any) -> Any:
    """Boundary-layer sliding mode on the known robot's rnea (default perturbed)."""
    return _on_known_robot(ctx, "SlidingModeController", model, velocity_estimate, latency,
                           latency_model, **gains)


register_alias("dnn-1ms", "dnn", "dnn at δ = 1 ms", delta=0.001)
register_alias("dnf-hand", "dnf", "dnf with the two-link arm's hand-tuned gains (theory.md §8), "
               "whatever the arm's presets")
register_alias("ct-exact", "ct", "ct with the exact plant model (payload included)",
               seeded=False, model="exact")
register_alias("ct-nominal", "ct", "ct with the nominal model", seeded=False, model="nominal")
register_alias("ct-perturbed", "ct", "ct with the perturbed model", model="perturbed")
register_alias("dct-exact", "dct", "dct with the exact plant model", seeded=False,
               model="exact")
register_alias("dct-perturbed", "dct", "dct with the perturbed model", model="perturbed")
register_alias("slotine-li-1ms", "slotine-li", "slotine-li at δ = 1 ms", delta=0.001)
register_alias("pd", "pd-g", "pd-g with the perturbed robot's gravity (nfdi simulate's pd)",
               seeded=True, model="perturbed")
# with the velocity estimate on the controller's own model (docs/src/theory.md §9.9)
register_alias("dnf+obs", "dnf", "dnf with the velocity estimate on its priors' robot",
               velocity_estimate="on")
register_alias("dnf-raw", "dnf", "dnf without the velocity estimate (the measurement as given)",
               velocity_estimate=None)
_GAINS_OF.update({"dnf+obs": "dnf", "dnf-raw": "dnf"})
for _name in ("ct-perturbed", "dct-perturbed", "slotine-li", "ct-exact", "dct-exact",
              "pid-g", "ct-i", "ct-dob", "smc"):
    register_alias(f"{_name}+obs", _name, f"{_name} with the velocity estimate on its own robot",
                   velocity_estimate="on")
    _GAINS_OF[f"{_name}+obs"] = _name
# PD+g compensates the nominal robot's gravity; its estimate runs on the perturbed robot (the
# nominal one is the plant's rigid-body model in the suite: an oracle estimate)
register_alias("pd-g+obs", "pd-g", "pd-g with the velocity estimate on the perturbed robot",
               seeded=True, velocity_estimate={"model": "perturbed"})
_GAINS_OF["pd-g+obs"] = "pd-g"
# told the scenario's latency: the state predictor on the controller's own model (theory.md
# §9.10; the -exact ones predict with the plant's rigid-body model: oracles)
for _name in ("dnf", "ct-perturbed", "dct-perturbed", "slotine-li", "ct-exact", "dct-exact",
              "pid-g", "ct-i", "ct-dob", "smc"):
    register_alias(f"{_name}+pred", _name, f"{_name} told the scenario's latency (the state "
                   "predictor on its own model)", latency="scenario")
    _GAINS_OF[f"{_name}+pred"] = _name
# PD+g compensates the nominal robot's gravity; its predictor runs on the perturbed robot (the
# nominal one is the plant's rigid-body model in the suite: an oracle predictor)
register_alias("pd-g+pred", "pd-g", "pd-g told the scenario's latency (the state predictor on "
               "the perturbed robot)", seeded=True, latency="scenario")
_GAINS_OF["pd-g+pred"] = "pd-g"
