"""The benchmark suite's definition: arms, controllers, stresses, seeds — its plan of runs.

    from nfdi.bench import plan, run_bench
    records = run_bench(plan(tier="quick"), out="bench-quick", workers=2)

Every run is a :class:`~nfdi.study.runner.RunSpec` of the study layer: the arm is an
:class:`~nfdi.study.setup.ArmSetup` at the cell's δ (one sector model per arm, extracted once
into ``out/models`` and re-timed for every δ), the controller comes from the registry with
the arm's gain presets (:mod:`nfdi.study.presets`), and :func:`~nfdi.study.runner.run_many`
runs, resumes and writes them.

Scenarios (functions of the arm; T = 10 s unless the tier says otherwise; torque saturation at
the URDF efforts in every scenario; the reference is the test reference below, never the
tuning one of :mod:`nfdi.bench.tuning`; every scenario but ``initial-error`` has the ArmSetup's
soft start — the controllers' reference starts at the measured state and blends into q_d over
T_s = 0.5 s, :mod:`nfdi.sim.soft_start` —, the scores are against q_d):

==============  ===========================================================================
``nominal``     q_d,l(t) = q_c,l + a_l sin(t + φ_l), a_l = min(0.3 rad, 0.8 × half range),
                φ_l from 0 up to π/2, q_c the middle of the joint range; the arm starts
                0.1 rad away from q_d(0) on every joint, at the reference's velocity
``initial-error`` nominal with the raw start: the controllers track q_d from t = 0, so the
                0.1-rad initial error's transient is measured
``payload``     nominal, plus a point mass of 20 % of the arm's moving mass at the tool frame
                (``robot.end_effector_frame``) from T/2 on; no controller is told (the
                ``-exact`` models are the arm *without* the payload)
``friction``    nominal, plus unmodelled joint friction on the plant: viscous 0.5 % of
                τ_max,l per rad/s and Coulomb 1 % of τ_max,l (smoothed tanh, ε = 0.01 rad/s)
``noise``       nominal with measurement noise σ_q = 1e-4 rad, σ_q̇ = 1e-3 rad/s (seeded)
``delay``       nominal with one control period of measurement delay
``delta-sweep`` nominal at δ ∈ {1, 2, 5, 10, 20} ms, gains re-derived by the rule at each δ
``mujoco``      nominal on MuJoCo (``MuJoCoPlant``, RK4 at 1 ms) with armature 0.01 kg·m² and
                damping 0.1 N·m·s/rad on every joint, which no controller knows (xarm7's
                joint 7 has D₇₇ ≈ 10⁻⁴ kg·m²: the armature is 100 × its inertia, and
                0.1 / 0.0101 · 1 ms = 0.01 keeps the damping well inside RK4's stable range)
==============  ===========================================================================

Seeds: the model perturbation (priors, perturbed models: 50 %) and the noise draw; a
controller that depends on neither (``ct-exact``, ``pd-g``, ``dnn``, ...) runs once per
cell outside the ``noise`` scenario. :mod:`nfdi.bench.runs` runs a plan (each record holds
:func:`~nfdi.bench.runs.run_metrics` as ``summary``), :mod:`nfdi.bench.step_times` times the
controllers, :mod:`nfdi.bench.leaderboard` and :mod:`nfdi.bench.report` write the tables.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.errors import ConfigError

__all__ = [
    "ARMS",
    "CONTROLLERS",
    "DELTAS",
    "QUICK",
    "SCENARIOS",
    "BenchSpec",
    "default_delta_of",
    "moving_mass",
    "plan",
    "scenario_fields",
    "suite_robot",
]

ARMS: tuple[str, ...] = ("two_link", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100")
CONTROLLERS: tuple[str, ...] = (
    "dnf", "dnn", "dnn-1ms", "ct-exact", "ct-nominal", "ct-perturbed", "dct-exact",
    "dct-perturbed", "pd-g", "slotine-li", "slotine-li-1ms",
)
SCENARIOS: tuple[str, ...] = ("nominal", "initial-error", "payload", "friction", "noise",
                              "delay", "delta-sweep", "mujoco")
#: δ of the sweep (s).
DELTAS: tuple[float, ...] = (0.001, 0.002, 0.005, 0.01, 0.02)
DURATION = 10.0
PAYLOAD_FRACTION = 0.2
FRICTION_VISCOUS, FRICTION_COULOMB = 0.005, 0.01
NOISE_Q, NOISE_QD = 1e-4, 1e-3
MUJOCO_ARMATURE, MUJOCO_DAMPING = 0.01, 0.1
QUICK = {"arms": ("two_link", "ur5", "panda"), "controllers": ("dnf", "ct-perturbed", "pd-g"),
         "scenarios": ("nominal", "payload"), "seeds": 2, "duration": 3.0}


@functools.lru_cache(maxsize=32)
def suite_robot(name: str) -> Any:
    """The Robot of a suite arm name (``load_robot``, loaded once per process)."""
    from nfdi.study.setup import load_robot

    return load_robot(name)


def default_delta_of(arm: str) -> float:
    """The default δ of a suite arm (:func:`nfdi.study.setup.default_delta`)."""
    from nfdi.study.setup import default_delta

    return default_delta(suite_robot(arm))


@dataclass(frozen=True)
class BenchSpec:
    """One run of the suite (δ is the cell's: the controller's own, except for ``-1ms``)."""

    arm: str
    controller: str
    scenario: str
    seed: int | None
    delta: float
    duration: float = DURATION
    polish: bool = True  # False: DNF sector models without the bound polish (quick tier)

    @property
    def key(self) -> str:
        """File-name key, e.g. ``ur5-nominal-dnf-d5ms-T10-s3``."""
        s = "" if self.seed is None else f"-s{self.seed}"
        p = "" if self.polish else "-unpolished"
        return (f"{self.arm}-{self.scenario}-{self.controller}-d{self.delta * 1e3:g}ms"
                f"-T{self.duration:g}{s}{p}")

    def run_spec(self, model_cache: str | Path | None = None) -> Any:
        """The study layer's :class:`~nfdi.study.runner.RunSpec` of this run."""
        from nfdi.study.runner import RunSpec

        arm: dict[str, Any] = {"delta": self.delta, "polish": self.polish}
        if model_cache is not None:
            arm["model_cache"] = str(model_cache)
        plant = {"kind": "pinocchio"}
        if self.scenario == "mujoco":
            plant = {"kind": "mujoco", "armature": [MUJOCO_ARMATURE],
                     "joint_damping": [MUJOCO_DAMPING]}
        labels = {"arm": self.arm, "scenario": self.scenario, "bench_delta": self.delta,
                  "duration": self.duration, "polish": self.polish,
                  "default_delta": default_delta_of(self.arm)}
        fields = scenario_fields(suite_robot(self.arm), self.scenario, self.delta, self.duration)
        return RunSpec(self.arm, self.controller, seed=self.seed,
                       scenario={"duration": self.duration, **fields}, arm=arm, plant=plant,
                       labels=labels, key=self.key)


# ---------------------------------------------------------------------- plan
def plan(arms: Sequence[str] | None = None, controllers: Sequence[str] | None = None,
         scenarios: Sequence[str] | None = None, seeds: int | None = None, *,
         tier: str = "full", duration: float | None = None) -> list[BenchSpec]:
    """The runs of a suite, ordered scenario-major (the δ sweep last), each once.

    ``tier="quick"`` fills every unset argument from :data:`QUICK` and builds the DNF's sector
    models without the bound polish (seconds, not minutes: its DNF numbers are not the full
    tier's); ``"full"`` from :data:`ARMS`, :data:`CONTROLLERS`, :data:`SCENARIOS`, 5 seeds,
    T = 10 s. A δ-sweep run at the arm's default δ is the nominal scenario's run (one key).
    """
    if tier not in ("quick", "full"):
        raise ConfigError(f"tier must be 'quick' or 'full', got {tier!r}")
    base = QUICK if tier == "quick" else {"arms": ARMS, "controllers": CONTROLLERS,
                                          "scenarios": SCENARIOS, "seeds": 5,
                                          "duration": DURATION}
    arms = tuple(base["arms"] if arms is None else arms)
    ctrls = tuple(base["controllers"] if controllers is None else controllers)
    scens = tuple(base["scenarios"] if scenarios is None else scenarios)
    k = int(base["seeds"] if seeds is None else seeds)
    T = float(base["duration"] if duration is None else duration)
    _check_plan(ctrls, scens, k)
    specs = [s for scen in scens for arm in arms for ctrl in ctrls
             for s in _cell(arm, ctrl, scen, k, T)]
    if tier == "quick":
        specs = [dataclasses.replace(s, polish=False) for s in specs]
    seen: set[str] = set()
    return [s for s in specs if not (s.key in seen or seen.add(s.key))]


def _check_plan(controllers: Sequence[str], scenarios: Sequence[str], seeds: int) -> None:
    from nfdi.study.registry import base_name

    bad = [s for s in scenarios if s not in SCENARIOS]
    if bad:
        raise ConfigError(f"unknown scenarios {bad}; valid: {', '.join(SCENARIOS)}")
    if seeds < 1:
        raise ConfigError(f"seeds must be ≥ 1, got {seeds}")
    for name in controllers:
        base_name(name)  # unknown names: ConfigError listing the registered ones


def _cell(arm: str, ctrl: str, scen: str, k: int, T: float) -> list[BenchSpec]:
    from nfdi.study.registry import is_seeded

    seeds: Iterable[int | None] = range(k) if (is_seeded(ctrl) or scen == "noise") else [None]
    own = default_delta_of(arm)
    if scen != "delta-sweep":
        return [BenchSpec(arm, ctrl, scen, s, own, T) for s in seeds]
    if ctrl.endswith("-1ms"):
        return []  # its δ is fixed
    return [BenchSpec(arm, ctrl, "nominal", s, d, T) for d in DELTAS for s in seeds]


# ---------------------------------------------------------------------- scenarios
def moving_mass(robot: Any) -> float:
    """Total mass (kg) of the bodies moved by the arm's joints."""
    return float(sum(robot.model.inertias[j].mass for j in range(1, robot.model.njoints)))


def scenario_fields(robot: Any, name: str, delta: float, duration: float) -> dict[str, Any]:
    """The JSON Scenario fields of the stress ``name`` (module docstring) on ``robot``.

    The reference and x(0) are the ArmSetup's defaults (the sine about mid-range, 0.1 rad off).
    """
    from nfdi.sim.friction import JointFriction

    fields: dict[str, Any] = {"saturate": True}
    if name == "payload":
        fields["payload_changes"] = [{
            "time": round(0.5 * duration / delta) * delta, "link": robot.end_effector_frame,
            "point_mass": PAYLOAD_FRACTION * moving_mass(robot)}]
    elif name == "friction":
        effort = np.where(np.isfinite(robot.effort_limit), robot.effort_limit, 0.0)
        fields["joint_friction"] = JointFriction(
            viscous=tuple(FRICTION_VISCOUS * effort),
            coulomb=tuple(FRICTION_COULOMB * effort)).to_dict()
    elif name == "noise":
        fields["sensor_noise"] = [NOISE_Q] * robot.n + [NOISE_QD] * robot.n
    elif name == "delay":
        fields["measurement_delay"] = 1
    elif name == "initial-error":
        fields["soft_start"] = 0.0
    elif name not in ("nominal", "mujoco"):
        raise ConfigError(f"unknown scenario {name!r}; valid: {', '.join(SCENARIOS)}")
    return fields
