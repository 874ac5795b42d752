"""One arm, set up once: every per-arm default of nfdi in one object.

    import nfdi
    arm = nfdi.ArmSetup(nfdi.Robot.from_example("ur5"))
    result = arm.simulate("dnf", duration=3.0)
    print(result.metrics())

An :class:`ArmSetup` derives from the Robot what a closed-loop run needs — the control period
δ, the state box, the sector model (extracted once, on first use), the DNF priors, each
controller's gains (:func:`nfdi.study.presets.gains_for`), the reference and the initial
state — and builds controllers by name (:mod:`nfdi.study.registry`), scenarios and runs.
Every default can be overridden by a keyword. The paper's arm and experiments are
:meth:`ArmSetup.paper` (docs/src/theory.md §8).
"""

from __future__ import annotations

import copy
import hashlib
import json
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._checks import positive_period
from nfdi._checks import seed as check_seed
from nfdi.errors import (
    ConfigError,
    DivergenceError,
    DivergenceWarning,
    InvalidChoiceError,
    MissingLimitError,
)
from nfdi.study.shorthands import named_plant, named_reference

if TYPE_CHECKING:  # annotations only
    from nfdi.control.base import Controller
    from nfdi.fuzzy.box import StateBox
    from nfdi.fuzzy.model import SectorModel
    from nfdi.fuzzy.rules import RuleBase
    from nfdi.robot import Robot
    from nfdi.sim.result import Result
    from nfdi.sim.scenario import Scenario

__all__ = ["ON_DIVERGENCE", "PRIOR_KINDS", "SOFT_START", "ArmSetup", "default_delta",
           "load_robot"]

#: Priors of the DNF controller by name: the perturbed robot's consequents, the paper's
#: 0–``fraction`` perturbation of every consequent, or the exact consequents.
PRIOR_KINDS = ("physical", "rule", "exact")
#: ``ArmSetup.simulate(on_divergence=...)``: return the partial Result (default) or raise.
ON_DIVERGENCE = ("return", "raise")
#: T_s (s) of an ArmSetup scenario's soft start (Scenario.soft_start; the paper's experiments
#: keep the raw start).
SOFT_START = 0.5


def default_delta(robot: Any) -> float:
    """δ (s): 0.02 for a two-joint arm (the paper's), 0.005 for any other."""
    return 0.02 if robot.n == 2 else 0.005


def load_robot(
    name: str,
    package_dirs: Sequence[str] | None = None,
    locked_joints: Sequence[str] | None = None,
) -> Robot:
    """The robot a name means, resolved in this order:

    1. ``"two_link"`` → the paper's arm shipped with nfdi;
    2. a name ending in ``.urdf`` or ``.xml``, or an existing **file** → that URDF;
    3. an example-robot-data name → that robot (one nfdi cannot use — a floating base, a
       hand: :data:`~nfdi.robot.source.UNUSABLE_EXAMPLES` — refused saying what it is);
    4. anything else → RobotNotFoundError with "did you mean" among the usable arms (a
       folder named like a robot is not a URDF and does not shadow it).
    """
    from nfdi.robot import Robot
    from nfdi.robot.source import example_names, not_found

    if name == "two_link":
        if locked_joints:
            raise ConfigError(f"the shipped two_link arm has no joints to lock (asked to lock "
                              f"{list(locked_joints)}); its joints are joint1, joint2")
        return Robot.two_link()
    if name.lower().endswith((".urdf", ".xml")) or Path(name).is_file():
        return Robot.from_urdf(name, package_dirs=package_dirs, locked_joints=locked_joints)
    if name in example_names():
        return Robot.from_example(name, locked_joints=locked_joints)
    raise not_found(name, shipped=True)


class ArmSetup:
    """An arm with its defaults for control and simulation.

    Args:
        robot: an ``nfdi.Robot``, or a name for :func:`load_robot` (``"two_link"``, an
            example-robot-data name, a URDF path).
        delta: control period δ (s); default :func:`default_delta`.
        box: the sector model's state box; default ``StateBox.from_robot(robot,
            velocity=velocity_limit)``.
        velocity_limit: velocity bound (rad/s) for arms whose URDF gives none.
        seed: seed of the sample states, the perturbed priors and the scenario's noise.
        priors: default DNF priors, one of :data:`PRIOR_KINDS`.
        fraction: perturbation of the priors and of the model-based baselines' robot.
        premises: the sector model's premises (``"auto"``, or ``"paper"`` on the two-link arm).
        samples: sample states of the extraction.
        polish: refine the premise bounds by a local search (``False``: bounds from the
            samples plus the margin — seconds instead of minutes on a 7-joint arm, for quick
            checks; the model is still certified on held-out states).
        reference: default reference: a Reference, ``"sine"`` (:meth:`sine` with
            ``amplitude`` and ``frequency``, the default) or ``"paper"`` (two-joint arms).
        amplitude, frequency: of the default sine (rad, rad/s).
        x0: default initial state [q; q̇] (``None``: ``initial_offset`` rad away from the
            reference's start, at its velocity, clipped to the position limits).
        initial_offset: initial position error on every joint (rad).
        plant_step: RK4 step of the plant (s).
        model_cache: a folder to keep extracted sector models in, keyed by the robot's
            fingerprint, the extraction settings and the extractor's version
            (:data:`nfdi.fuzzy.extract.EXTRACTION_VERSION`) but not δ (``None``: memory only).
        soft_start: T_s (s) of the scenarios' soft start (``Scenario.soft_start``: the
            controllers' reference starts at the measured y(0) and blends into the task's over
            T_s; 0: the raw start); default :data:`SOFT_START`; the paper's experiments keep
            the raw start.
        centre: the default sine's centre q_c (n,): ``None`` (default) the middle of each
            joint's range, or — where the sine about it needs more than 80 % of an effort
            limit — the centre :func:`~nfdi.study.preflight.feasible_centre` finds (warned
            with its numbers, as is its absence).
        strict: the pre-flight check of every scenario built (:mod:`nfdi.study.preflight`)
            raises :class:`~nfdi.errors.PreflightError` instead of warning.
        hand_tuned: the shipped two-link arm's hand-tuned gains (docs/src/theory.md §8) where
            they exist (the default: ``nfdi reproduce``, ``nfdi compare``); False: the gain
            rule's tuned gains there too (the benchmark suite, beside its ``dnf-hand`` row).

    One extraction serves every δ: the model and the physical priors at another period are
    the first ones re-timed (:mod:`nfdi.fuzzy.retime`; equal to a fresh extraction).

    Examples:
        >>> import nfdi
        >>> arm = nfdi.ArmSetup("two_link")
        >>> arm.delta, arm.robot.n
        (0.02, 2)
        >>> metrics = arm.simulate("pd-g", duration=0.5).metrics()
        >>> metrics.status, metrics.n
        ('completed', 2)
        >>> bool(metrics.max_error.max() < 0.2)
        True
    """

    def __init__(
        self,
        robot: Robot | str | Path,
        *,
        delta: float | None = None,
        box: Any = None,
        velocity_limit: Any = None,
        seed: int = 0,
        priors: str = "physical",
        fraction: float = 0.5,
        premises: Any = "auto",
        samples: int = 2048,
        polish: bool = True,
        reference: Any = "sine",
        amplitude: float = 0.3,
        frequency: float = 1.0,
        x0: Sequence[float] | None = None,
        initial_offset: float = 0.1,
        plant_step: float = 0.001,
        model_cache: str | Path | None = None,
        soft_start: float = SOFT_START,
        centre: Sequence[float] | None = None,
        strict: bool = False,
        hand_tuned: bool = True,
    ) -> None:
        self.robot = load_robot(robot) if isinstance(robot, str) else robot
        self.delta = positive_period(default_delta(self.robot) if delta is None else delta,
                                     "ArmSetup delta (δ, the control period in s)")  # δ
        if priors not in PRIOR_KINDS:
            raise ConfigError(f"ArmSetup priors must be one of {', '.join(PRIOR_KINDS)}; "
                              f"got {priors!r}")
        self.velocity_limit = velocity_limit
        self.seed = check_seed(seed, "ArmSetup seed")
        self.prior_kind = priors
        self.fraction = float(fraction)
        self.premises = premises
        self.samples = int(samples)
        self.polish = bool(polish)
        self.initial_offset = float(initial_offset)
        self.plant_step = float(plant_step)
        self.model_cache = None if model_cache is None else Path(model_cache)
        self._box = box
        self.amplitude, self.frequency = float(amplitude), float(frequency)
        self._reference = named_reference(reference, self.robot)
        self._x0 = None if x0 is None else tuple(float(v) for v in x0)
        self.soft_start = float(soft_start)  # T_s
        if not (np.isfinite(self.soft_start) and self.soft_start >= 0):
            raise ConfigError(f"ArmSetup soft_start (T_s) must be ≥ 0 s, got {soft_start!r}")
        self.strict = bool(strict)
        self.hand_tuned = bool(hand_tuned)
        self._centre = None if centre is None else np.array(centre, dtype=float)
        if self._centre is not None and self._centre.shape != (self.robot.n,):
            raise ConfigError(f"ArmSetup centre must have one value per joint ({self.robot.n}), "
                              f"got {np.shape(centre)}")
        self._checked: dict[str, Any] = {}  # pre-flight reports by scenario
        self._models: dict[float, Any] = {}
        self._physical: dict[tuple[float, int], Any] = {}  # priors of the first model
        self._perturbed: dict[tuple[float, int], Any] = {}

    @classmethod
    def paper(cls, **overrides: Any) -> ArmSetup:
        """The paper's arm (docs/src/theory.md §8): the shipped two-link arm at δ = 0.02 s,
        the five paper premises, the paper's 0–50 % rule priors, its reference and x(0)."""
        from nfdi.robot import Robot
        from nfdi.sim.reference import PaperReference
        from nfdi.sim.scenario import PAPER_X0

        values: dict[str, Any] = {"delta": 0.02, "priors": "rule", "premises": "paper",
                                  "samples": 4096, "reference": PaperReference(), "x0": PAPER_X0,
                                  "soft_start": 0.0}
        values.update(overrides)
        return cls(Robot.two_link(), **values)

    def __repr__(self) -> str:
        return (f"ArmSetup({self.robot.name!r}, n={self.robot.n}, delta={self.delta:g}, "
                f"priors={self.prior_kind!r}, premises={self.premises!r})")

    # ------------------------------------------------------------------ model
    @property
    def box(self) -> StateBox:
        """The state box of the sector model (``StateBox.from_robot`` unless given)."""
        if self._box is None:
            from nfdi.fuzzy import StateBox

            try:
                self._box = StateBox.from_robot(self.robot, velocity=self.velocity_limit)
            except MissingLimitError as exc:
                raise MissingLimitError(_box_advice(str(exc))) from None
        return self._box

    @property
    def model(self) -> SectorModel:
        """The sector model at δ (extracted on first use, then cached)."""
        return self.model_at(self.delta)

    def model_at(self, delta: float) -> SectorModel:
        """The sector model at another period δ (for controllers that run faster): the first
        model extracted (or loaded), re-timed."""
        key = round(float(delta), 12)
        if key not in self._models:
            first = next(iter(self._models.values()), None)
            if first is None:
                first = self._load_or_extract(key)
            self._models[key] = first.at_delta(key)
        return self._models[key]

    def _extraction_settings(self) -> dict[str, Any]:
        from nfdi.fuzzy import extract

        premises = self.premises if isinstance(self.premises, str) else repr(self.premises)
        return {"samples": self.samples, "seed": self.seed, "premises": premises,
                "box": self.box.to_json(), "polish": self.polish,
                "extraction_version": extract.EXTRACTION_VERSION}  # no model of older code

    def _cache_path(self) -> Path | None:
        if self.model_cache is None:
            return None
        text = json.dumps(self._extraction_settings(), sort_keys=True)
        key = hashlib.sha256(text.encode()).hexdigest()[:16]
        return self.model_cache / f"{self.robot.name}-{self.robot.fingerprint}-{key}.npz"

    def _load_or_extract(self, delta: float) -> Any:
        from nfdi.fuzzy import SectorModel, extract_sector_model
        from nfdi.study.files import atomic_save

        path = self._cache_path()
        if path is not None and path.exists():
            return SectorModel.load(path, self.robot)
        model = extract_sector_model(self.robot, self.box, delta=delta, samples=self.samples,
                                     seed=self.seed, premises=self.premises,
                                     polish=self.polish)
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_save(path, model.save)  # workers extracting the same arm never clash
        return model

    def priors(self, kind: str | None = None, *, fraction: float | None = None,
               seed: int | None = None, delta: float | None = None) -> RuleBase:
        """DNF priors (:data:`PRIOR_KINDS`; default the setup's) of the model at δ.

        Physical priors are fitted once per (fraction, seed) on the first model and re-timed.
        """
        from nfdi.fuzzy.retime import priors_at_delta

        kind = self.prior_kind if kind is None else kind
        fraction = self.fraction if fraction is None else float(fraction)
        seed = self.seed if seed is None else int(seed)
        model = self.model_at(self.delta if delta is None else delta)
        if kind == "exact":
            return model.exact_priors()
        if kind == "rule":
            return model.rule_priors(fraction, seed)
        if kind == "physical":
            return priors_at_delta(self._physical_priors(fraction, seed), model)
        raise ConfigError(f"priors must be one of {', '.join(PRIOR_KINDS)}; got {kind!r}")

    def _physical_priors(self, fraction: float, seed: int) -> Any:
        if (fraction, seed) not in self._physical:
            first = self.model_at(self.delta)
            self._physical[(fraction, seed)] = first.physical_priors(fraction, seed)
        return self._physical[(fraction, seed)]

    def perturbed_robot(self, seed: int | None = None, fraction: float | None = None
                        ) -> Robot:
        """``robot.perturbed(fraction, seed)`` (cached): what an imprecise model knows."""
        key = (self.fraction if fraction is None else float(fraction),
               self.seed if seed is None else int(seed))
        if key not in self._perturbed:
            self._perturbed[key] = self.robot.perturbed(*key)
        return self._perturbed[key]

    def gains(self, controller: str, *, effort: Any = None) -> dict[str, Any]:
        """The preset gain keywords of a registered controller on this arm (designed for the
        actuators' ``effort`` limits, e.g. a scenario's ``effort_limit``; None: the URDF's)."""
        from nfdi.study.presets import gains_for

        options: dict[str, Any] = {} if effort is None else {"effort": effort}
        if not self.hand_tuned:
            options["hand"] = False
        return gains_for(self, controller, **options)

    # ------------------------------------------------------------------ scenario
    def sine(self, amplitude: float = 0.3, frequency: float = 1.0) -> Any:
        """A sinusoid about :attr:`centre` (amplitude ≤ 80 % of the half range), phases
        spread over [0, π/2] so the joints do not move in lockstep."""
        from nfdi.sim.reference import SinusoidReference

        amp, freq, phases = self._sine_shape(amplitude, frequency)
        return SinusoidReference(amp, freq, phases=phases, offsets=self.centre)

    def _sine_shape(self, amplitude: float, frequency: float) -> tuple[np.ndarray, ...]:
        lo, hi = self.robot.position_lower, self.robot.position_upper
        half = np.where(np.isfinite(hi - lo), 0.5 * (hi - lo), np.inf)
        amp = np.minimum(float(amplitude), 0.8 * half)
        return (amp, np.full(self.robot.n, float(frequency)),
                np.linspace(0.0, np.pi / 2, self.robot.n))

    @property
    def centre(self) -> np.ndarray:
        """q_c, the default sine's centre: given, else the middle of each joint's range (0
        where unlimited) unless the sine about it needs more than 80 % of an effort limit —
        then the centre :func:`~nfdi.study.preflight.feasible_centre` finds (a
        PreflightWarning says which, or that none exists and the middle is kept)."""
        if self._centre is None:
            from nfdi.study.preflight import default_centre

            lo, hi = self.robot.position_lower, self.robot.position_upper
            mid = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
            if self._reference is None:  # the default sine: about a feasible centre
                mid = default_centre(self.robot, *self._sine_shape(self.amplitude,
                                                                   self.frequency),
                                     start=mid, strict=self.strict)
            self._centre = mid
        return self._centre.copy()

    @property
    def reference(self) -> Any:
        """The default reference (the setup's, else :meth:`sine`)."""
        if self._reference is None:
            return self.sine(self.amplitude, self.frequency)
        return self._reference

    def initial_state(self, reference: Any = None, offset: float | None = None) -> np.ndarray:
        """x(0) = [q_d(0) + offset, q̇_d(0)], q clipped to the position limits."""
        if self._x0 is not None and reference is None and offset is None:
            return np.array(self._x0)
        reference = self.reference if reference is None else reference
        offset = self.initial_offset if offset is None else float(offset)
        q0, v0, _ = reference(0.0)
        q0 = np.clip(np.asarray(q0) + offset, self.robot.position_lower,
                     self.robot.position_upper)
        return np.concatenate([q0, np.asarray(v0)])

    def scenario(self, duration: float | None = None, *, reference: Any = None,
                 experiment: int | None = None, **fields: Any) -> Scenario:
        """A :class:`~nfdi.sim.Scenario` on this arm.

        Args:
            duration: T (s); default 5 s (60 s for the paper's experiments).
            reference: the reference (default :attr:`reference`), or a name as
                ``nfdi simulate --reference`` takes it: ``"sine"``, ``"paper"``, a ``.csv``
                file.
            experiment: 1 or 2 for the paper's experiment (two-link arm only; ``duration``
                shorter than 60 s drops the disturbances past it).
            **fields: any other Scenario field (``saturate``, ``sensor_noise``, ...), by its
                name or the command line's (docs/src/cli.md: ``latency``, ``delay_steps`` — in
                periods of this arm's δ —, and the shorthands ``noise_q``, ``noise_v``,
                ``payload``).

        Raises:
            ConfigError: a keyword that is no Scenario field (the message lists them), or a
                bad value.
        """
        from nfdi.sim.scenario import Scenario
        from nfdi.sim.scenario_keywords import ARM_SHORTHANDS, checked_keywords
        from nfdi.study.shorthands import expand_shorthands

        accepted = (*ARM_SHORTHANDS, *(("payload_switch_time",) if experiment else ()))
        fields = checked_keywords(Scenario, fields, accepted=accepted, delta=self.delta)
        fields = expand_shorthands(fields, self.robot)
        if experiment is not None:
            return self.checked(self._paper_scenario(experiment, duration, fields))
        if isinstance(reference, str):
            reference = named_reference(reference, self.robot)
            reference = self.sine(self.amplitude, self.frequency) if reference is None \
                else reference
        reference = self.reference if reference is None else reference
        values: dict[str, Any] = {
            "delta": self.delta, "plant_step": self.plant_step, "seed": self.seed,
            "x0": tuple(self.initial_state(reference if "x0" not in fields else None)),
            "name": f"{self.robot.name}", "soft_start": self.soft_start,
        }
        values.update(fields)
        return self.checked(Scenario(duration=5.0 if duration is None else duration,
                                     reference=reference, **values))

    def checked(self, scenario: Any) -> Any:
        """``scenario`` after its pre-flight check on this arm
        (:func:`~nfdi.study.preflight.preflight`: warnings, or PreflightError with
        ``strict``), once per reference, run length, δ and effort limits."""
        import json

        from nfdi.study.preflight import preflight

        try:
            key = json.dumps([scenario.reference.to_dict(), scenario.duration, scenario.delta,
                              scenario.effort_limit, scenario.name], sort_keys=True,
                             default=str)
        except Exception:  # a reference without a JSON description: check it every time
            key = None
        if key is None or key not in self._checked:
            report = preflight(self.robot, scenario, strict=self.strict)
            if key is not None:
                self._checked[key] = report
        return scenario

    def _paper_scenario(self, experiment: int, duration: float | None,
                        fields: dict[str, Any]) -> Any:
        from nfdi.sim.scenario import paper_experiment

        if self.robot.n != 2:
            raise ConfigError(f"the paper's experiments are for two-joint arms; "
                              f"'{self.robot.name}' has {self.robot.n} joints")
        switch = fields.pop("payload_switch_time", 0.0)
        saturate = fields.pop("saturate", False)
        scenario = paper_experiment(experiment, payload_switch_time=switch, saturate=saturate)
        if duration is not None and duration != scenario.duration:
            dist = tuple(d for d in scenario.disturbances if d.end <= duration)
            scenario = scenario.replace(duration=duration, disturbances=dist)
        return scenario.replace(**fields) if fields else scenario

    # ------------------------------------------------------------------ runs
    def controller(self, name: str = "dnf", *, seed: int | None = None,
                   scenario: Scenario | None = None, **overrides: Any) -> Controller:
        """A controller by registered name (:func:`nfdi.study.registry.available_controllers`)
        with this arm's presets; ``overrides`` replace any factory keyword."""
        from nfdi.study.registry import build_controller

        return build_controller(name, self, seed=seed, scenario=scenario, **overrides)

    def deploy(self, out: str | Path, *, controller: str = "dnf", seed: int | None = None,
               duration: float = 10.0, latency: float = 0.0, force: bool = False) -> Path:
        """Write a CMake project of this arm's DNF controller into ``out`` (``nfdi deploy``):
        the C library, its data directory, an example closed loop against MuJoCo's C API
        (docs/src/real-arm.md). Arguments and errors:
        :func:`nfdi.deploy.project.write_project`."""
        from nfdi.deploy.project import write_project

        return write_project(self, out, controller=controller, seed=seed, duration=duration,
                             latency=latency, force=force)

    def simulate(
        self,
        controller: str | Controller = "dnf",
        duration: float = 5.0,
        reference: Any = None,
        *,
        seed: int | None = None,
        options: dict[str, Any] | None = None,
        plant: Any = None,
        progress: bool = False,
        on_divergence: str = "return",
        **scenario_fields: Any,
    ) -> Result:
        """Simulate a controller (a registered name or a Controller) on this arm.

        Args:
            controller: a name of :func:`~nfdi.study.registry.available_controllers` or a
                :class:`~nfdi.control.base.Controller` instance.
            duration: simulated seconds.
            reference: the reference (default :attr:`reference`), or ``"sine"``,
                ``"paper"``, a ``.csv`` file (as :meth:`scenario`).
            seed: seed of the controller's priors / perturbed model (default the setup's).
            options: keyword overrides of the controller's factory (e.g. ``{"kp": 200.0}``;
                for dnf ``{"gains": {"lam": 5.0}}`` changes fields of the preset DNFGains).
            plant: the simulated plant: ``None`` (Pinocchio), ``"pinocchio"`` or
                ``"mujoco"`` (``nfdi simulate --plant``), a
                :class:`~nfdi.sim.plant_spec.PlantSpec` or its dict, or a plant.
            progress: a tqdm bar.
            on_divergence: ``"return"`` (default, as ``run_many`` and ``nfdi simulate`` do:
                the partial Result, ``meta["status"] == "diverged"``, with one
                :class:`~nfdi.errors.DivergenceWarning`; a loop over controllers goes on)
                or ``"raise"`` (:class:`~nfdi.errors.DivergenceError` holding it).
            **scenario_fields: fields of :meth:`scenario` (``experiment=1``, ``saturate``,
                ``delay_steps``...); ``delta=`` runs the controller at that period too (its
                sector model re-timed: one extraction serves every δ).

        Returns:
            The :class:`~nfdi.sim.Result`.

        Raises:
            ConfigError: a bad argument, before anything slow (the scenario and the plant
                are checked before the controller is built).
            DivergenceError: a diverged run with ``on_divergence="raise"``.
        """
        from nfdi.sim.closed_loop import simulate

        if on_divergence not in ON_DIVERGENCE:
            raise InvalidChoiceError("on_divergence", on_divergence, ON_DIVERGENCE)
        seed = None if seed is None else check_seed(seed, "simulate seed")
        overrides = dict(options or {})
        given = scenario_fields.pop("delta", None)
        delta = self._run_delta(controller, overrides, given)
        arm = self.at_delta(delta) if given is not None else self
        scenario = arm.scenario(duration, reference=reference, delta=delta, **scenario_fields)
        plant = named_plant(plant, self.robot)
        if isinstance(controller, str):
            controller = arm.controller(controller, seed=seed, scenario=scenario, **overrides)
        try:
            return simulate(plant, controller, scenario, progress=progress)
        except DivergenceError as exc:
            if on_divergence == "raise":
                raise
            warnings.warn(f"{controller.name} on '{self.robot.name}': {exc}; the Result holds "
                          "the run up to there (on_divergence='raise' raises instead)",
                          DivergenceWarning, stacklevel=2)
            return exc.partial_result

    def at_delta(self, delta: float) -> ArmSetup:
        """This arm at another control period δ: its presets, priors and scenarios at δ,
        the extraction shared (the model at δ is the first one re-timed, as
        :meth:`model_at`)."""
        delta = positive_period(delta, "delta (δ, the control period in s)")
        if delta == self.delta:
            return self
        other = copy.copy(self)  # shares the extracted models and fitted priors
        other.delta = delta
        return other

    def _run_delta(self, controller: Any, overrides: dict[str, Any], delta: Any) -> float:
        """The run's δ: ``delta=`` (given to a named controller as its period too), else the
        controller's."""
        from nfdi.sim.scenario import GRID_TOL
        from nfdi.study.registry import controller_delta

        if delta is not None:
            delta = positive_period(delta)
        if not isinstance(controller, str):
            if delta is not None and abs(delta - controller.delta) > GRID_TOL * delta:
                raise ConfigError(
                    f"controller {controller.name!r} runs at δ = {controller.delta:g} s; "
                    f"delta={delta:g} asks for another: build it at that period "
                    f"(arm.controller(name, delta={delta:g})) or pass the name")
            return float(controller.delta)
        if delta is not None:
            if overrides.setdefault("delta", delta) != delta:
                raise ConfigError(f"delta={delta:g} and options={{'delta': "
                                  f"{overrides['delta']!r}}} disagree; give one")
        return controller_delta(controller, self, overrides)


def _box_advice(message: str) -> str:
    """StateBox's missing-limit message, told in ArmSetup's and nfdi simulate's terms."""
    if "velocity limit" in message:
        return (message.split("; pass")[0] + "; pass a velocity bound [rad/s]: "
                "nfdi.ArmSetup(robot, velocity_limit=3.0) (nfdi simulate --velocity-limit 3)")
    return (message.split("; pass")[0] + "; pass the state box: nfdi.ArmSetup(robot, "
            "box=StateBox.from_robot(robot, position=(q_lower, q_upper)))")
