"""Experiment definitions: initial state, reference, disturbances, payload changes.

The paper's experiments are those of docs/src/theory.md §8.

A :class:`Scenario` is a frozen, validated description of one closed-loop run; it holds no
robot and no controller, so one scenario runs against any plant of the right size. Every bad
value raises :class:`~nfdi.errors.ConfigError` (:class:`~nfdi.errors.ShapeError` for sizes)
naming the field.

Timing: the controller runs at t_k = k δ, k = 0..K with K = duration / δ; the plant is
integrated with RK4 at ``plant_step`` h, δ / h plant steps per period. Disturbance windows
[start, end) and payload switch times act on the plant steps whose start time is inside them
(times are rounded to the plant grid with a 1e-9 tolerance).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._checks import seed as check_seed
from nfdi.budget import check_memory
from nfdi.errors import ConfigError, ShapeError
from nfdi.sim.friction import JointFriction, friction_from_dict
from nfdi.sim.reference import PaperReference, Reference, reference_from_dict
from nfdi.sim.scenario_keywords import checked_keywords, keywords_checked
from nfdi.sim.sensor import Encoder, encoder_from_dict

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot

__all__ = [
    "GRID_TOL",
    "PAPER_DISTURBANCE",
    "PAPER_PAYLOAD_MASS",
    "PAPER_X0",
    "Disturbance",
    "PayloadChange",
    "Scenario",
    "paper_experiment",
]

#: relative tolerance of the time grid: δ a multiple of the fine step h, event times ≤ the
#: duration, controller and scenario δ equal (1e-9 of the value compared).
GRID_TOL = 1e-9


def _number(owner: str, name: str, value: Any) -> float:
    """``float(value)``, or ConfigError naming ``owner.name``."""
    if isinstance(value, bool):
        raise ConfigError(f"{owner} {name} must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{owner} {name} must be a number, got {value!r}") from None


def _numbers(owner: str, name: str, value: Any) -> tuple[float, ...]:
    """A flat tuple of floats from a scalar or sequence, or ConfigError naming the field."""
    try:
        return tuple(float(v) for v in np.asarray(value, dtype=float).reshape(-1))
    except (TypeError, ValueError):
        raise ConfigError(f"{owner} {name} must be numbers, got {value!r}") from None


@dataclass(frozen=True)
class Disturbance:
    """External joint torque τ_dist added to the plant input on t ∈ [start, end).

    It acts after saturation (it is not the actuators' torque).

    Attributes:
        start: window start in s (≥ 0).
        end: window end in s (> start, ≤ the scenario's duration).
        torque: τ_dist in N·m (or N), one value per joint.
    """

    start: float
    end: float
    torque: tuple[float, ...]

    def __post_init__(self) -> None:
        torque = _numbers("disturbance", "torque", self.torque)
        object.__setattr__(self, "torque", torque)
        object.__setattr__(self, "start", _number("disturbance", "start", self.start))
        object.__setattr__(self, "end", _number("disturbance", "end", self.end))
        if not (math.isfinite(self.start) and math.isfinite(self.end)):
            raise ConfigError(f"disturbance window [{self.start}, {self.end}) must be finite")
        if self.start < 0 or self.end <= self.start:
            raise ConfigError(
                f"disturbance window [{self.start}, {self.end}) needs 0 <= start < end"
            )
        if not torque or not all(math.isfinite(v) for v in torque):
            raise ConfigError(f"disturbance torque must be finite and non-empty, got {torque}")

    def to_dict(self) -> dict[str, Any]:
        """JSON description."""
        return {"start": self.start, "end": self.end, "torque": list(self.torque)}


@dataclass(frozen=True)
class PayloadChange:
    """Switch the plant to ``plant.with_payload(link, ...)`` at ``time`` (cumulative).

    The arguments are those of ``Robot.with_payload``: ``mass`` sets the link's mass (same COM,
    inertia scaled by mass); ``point_mass`` adds a point/sphere mass at ``offset`` in the link
    frame. Only the plant changes; the controller keeps its nominal model.
    """

    time: float
    link: str
    mass: float | None = None
    point_mass: float = 0.0
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _number("payload change", "time", self.time))
        offset = _numbers("payload change", "offset", self.offset)
        object.__setattr__(self, "offset", offset)
        if self.mass is not None:
            object.__setattr__(self, "mass", _number("payload change", "mass", self.mass))
        for name in ("point_mass", "radius"):
            object.__setattr__(self, name, _number("payload change", name, getattr(self, name)))
        if not (math.isfinite(self.radius) and self.radius >= 0):
            raise ConfigError(f"payload change radius must be >= 0, got {self.radius}")
        if not math.isfinite(self.time) or self.time < 0:
            raise ConfigError(f"payload change time must be finite and >= 0, got {self.time}")
        if not isinstance(self.link, str) or not self.link:
            raise ConfigError(f"payload change link must be a link name, got {self.link!r}")
        if self.mass is not None and not (math.isfinite(self.mass) and self.mass > 0):
            raise ConfigError(f"payload change mass must be > 0, got {self.mass}")
        if not (math.isfinite(self.point_mass) and self.point_mass >= 0):
            raise ConfigError(f"payload change point_mass must be >= 0, got {self.point_mass}")
        if len(offset) != 3:
            raise ShapeError(f"payload change offset must have 3 entries, got {offset}")
        if self.mass is None and self.point_mass == 0.0:
            raise ConfigError("payload change needs mass or point_mass; both are unset")

    def apply(self, robot: Robot) -> Robot:
        """The plant after this change: ``robot.with_payload(...)``."""
        return robot.with_payload(
            self.link,
            mass=self.mass,
            point_mass=self.point_mass,
            offset=self.offset,
            radius=self.radius,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON description."""
        return {
            "time": self.time,
            "link": self.link,
            "mass": self.mass,
            "point_mass": self.point_mass,
            "offset": list(self.offset),
            "radius": self.radius,
        }


@keywords_checked
@dataclass(frozen=True)
class Scenario:
    """One closed-loop experiment (docs/src/theory.md §8 for the paper's).

    Attributes:
        duration: run length T in s; a positive multiple of ``delta``.
        delta: control period δ in s.
        plant_step: RK4 step h in s; δ must be an integer multiple of it.
        x0: initial state x(0) = [q; q̇] (2n); ``None`` starts on the reference,
            x(0) = x_d(0).
        reference: the desired trajectory (default :class:`PaperReference`).
        disturbances: external torque windows (added after saturation).
        payload_changes: plant changes at given times (t = 0 allowed: "from the start"); a
            PayloadChange or its dict (``PayloadChange.to_dict``, the JSON of a study spec).
        saturate: clip the commanded torque at the plant's effort limits.
        sensor_noise: standard deviation of white Gaussian noise on the measured x (a scalar
            or one value per state entry, 2n); seeded by ``seed``.
        measurement_latency: L ≥ 0 (s), a multiple of ``plant_step``: the controller at
            t_k sees the measurement of the plant state at t_k − L (on the plant grid: a
            latency shorter than δ is allowed), and y(0) while t_k < L. Keywords in control
            periods set it too: ``measurement_delay=d`` (alias ``delay_steps``) is L = d δ
            (``True`` is 1; files written with ``measurement_delay`` load as such), and
            :attr:`measurement_delay` reads L / δ.
        joint_friction: joint friction of the plant, τ_f = −B q̇ − F_c ∂|q̇|
            (:mod:`nfdi.sim.friction`): ``None`` (none), ``"urdf"`` (B and F_c from the
            plant's URDF ``<dynamics damping friction>``: ``robot.damping``,
            ``robot.friction``) or a :class:`~nfdi.sim.friction.JointFriction`. Unknown to
            the controllers.
        encoder: what the joint sensors report (:mod:`nfdi.sim.sensor`, docs/src/theory.md
            §9.7): ``None`` (the plant's q and q̇, the default) or an
            :class:`~nfdi.sim.sensor.Encoder` (or its dict): positions quantized per joint and
            the velocity differenced from them over δ (0 at k = 0), before the noise and the
            latency. The score stays on the plant's true q.
        seed: seed of the sensor noise (and recorded in the Result).
        name: label.
        record_every: k ≥ 1: the Result keeps every k-th controller step (and the last
            state); the metrics are still computed over every step, as the run goes
            (``Result.meta["metrics"]``, :mod:`nfdi.sim.streaming`).
        soft_start: T_s ≥ 0 (s): the controllers' reference starts at the measured y(0) and
            blends into ``reference`` over T_s (:mod:`nfdi.sim.soft_start`; beyond the paper,
            docs/src/theory.md §9.1); 0 (the default) hands them ``reference`` from t = 0, the raw
            start. Metrics are against ``reference``.
        effort_limit: the actuators' limit τ_max (N·m or N), a scalar for every joint or one
            value per joint (``inf``: unlimited), in place of the URDF efforts: the torque
            saturation clips there and the gain rule designs for it; ``None`` (default): the
            plant's URDF efforts.
    """

    duration: float
    delta: float = 0.02
    plant_step: float = 0.001
    x0: tuple[float, ...] | None = None
    reference: Reference = field(default_factory=PaperReference)
    disturbances: tuple[Disturbance, ...] = ()
    payload_changes: tuple[PayloadChange, ...] = ()
    saturate: bool = True
    sensor_noise: float | tuple[float, ...] = 0.0
    measurement_latency: float = 0.0  # L (s)
    joint_friction: str | JointFriction | None = None
    # -- sensing (nfdi.sim.sensor): quantize → difference → noise → latency
    encoder: Encoder | None = None
    seed: int = 0
    name: str = ""
    record_every: int = 1
    # the start and the actuators' limits (beyond the paper: docs/src/theory.md §9.1, §9.4)
    soft_start: float = 0.0
    effort_limit: float | tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        for label in ("duration", "delta", "plant_step"):
            value = getattr(self, label)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
                raise ConfigError(f"{label} must be a number, got {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"{label} must be finite and > 0, got {value}")
            object.__setattr__(self, label, float(value))
        ratio = self.delta / self.plant_step
        if abs(ratio - round(ratio)) > GRID_TOL * max(1.0, ratio) or round(ratio) < 1:
            raise ConfigError(
                f"delta = {self.delta} must be an integer multiple of plant_step = "
                f"{self.plant_step} (ratio {ratio:.6g})"
            )
        steps = self.duration / self.delta
        if abs(steps - round(steps)) > GRID_TOL * max(1.0, steps) or round(steps) < 1:
            raise ConfigError(
                f"duration = {self.duration} must be a positive multiple of delta = {self.delta} "
                f"(nearest: {max(1, round(steps)) * self.delta:.6g})"
            )
        if not isinstance(self.reference, Reference):
            raise ConfigError(
                "reference must be an nfdi.sim.reference.Reference (wrap a function in "
                f"CallableReference), got {type(self.reference).__name__}"
            )
        ref_end = self.reference.duration
        if ref_end is not None and self.duration > ref_end * (1 + GRID_TOL) + GRID_TOL:
            raise ConfigError(
                f"the run lasts {self.duration:g} s but the reference "
                f"{getattr(self.reference, 'source', type(self.reference).__name__)} ends at "
                f"t = {ref_end:g} s; shorten the run or extend the trajectory"
            )
        object.__setattr__(self, "disturbances", tuple(self.disturbances))
        object.__setattr__(self, "payload_changes", tuple(
            PayloadChange(**p) if isinstance(p, Mapping) else p for p in self.payload_changes))
        for i, d in enumerate(self.disturbances):
            if not isinstance(d, Disturbance):
                raise ConfigError(f"disturbances[{i}] must be a Disturbance, got {d!r}")
            if d.end > self.duration * (1 + GRID_TOL):
                raise ConfigError(
                    f"disturbances[{i}] window [{d.start}, {d.end}) ends after the run "
                    f"(duration {self.duration})"
                )
        for i, p in enumerate(self.payload_changes):
            if not isinstance(p, PayloadChange):
                raise ConfigError(f"payload_changes[{i}] must be a PayloadChange, got {p!r}")
            if p.time > self.duration * (1 + GRID_TOL):
                raise ConfigError(
                    f"payload_changes[{i}] at t = {p.time} is after the run "
                    f"(duration {self.duration})"
                )
        times = [p.time for p in self.payload_changes]
        if times != sorted(times):
            raise ConfigError(f"payload_changes must be in time order, got times {times}")
        if self.x0 is not None:
            x0 = _numbers("scenario", "x0", self.x0)
            if not x0 or len(x0) % 2 or not all(math.isfinite(v) for v in x0):
                raise ConfigError(f"x0 must be a finite [q; q̇] vector of even length, got {x0}")
            object.__setattr__(self, "x0", x0)
        noise = np.asarray(_numbers("scenario", "sensor_noise", self.sensor_noise))
        if np.ndim(self.sensor_noise) == 0:
            noise = noise.reshape(())
        if noise.ndim > 1 or not np.all(np.isfinite(noise)) or np.any(noise < 0):
            raise ConfigError(f"sensor_noise must be >= 0 (scalar or 2n), got {self.sensor_noise}")
        object.__setattr__(
            self, "sensor_noise", float(noise) if noise.ndim == 0 else tuple(noise.tolist())
        )
        object.__setattr__(self, "seed", check_seed(self.seed))
        self._check_latency()
        every = self.record_every
        if isinstance(every, (bool, np.bool_)) or not isinstance(every, (int, np.integer)) \
                or every < 1:
            raise ConfigError(f"record_every must be an integer ≥ 1 (controller steps), "
                              f"got {every!r}")
        object.__setattr__(self, "record_every", int(every))
        self._check_record_memory()
        for label in ("saturate",):
            object.__setattr__(self, label, bool(getattr(self, label)))
        if isinstance(self.joint_friction, bool):
            raise ConfigError("joint_friction takes None, 'urdf' or a JointFriction (not a "
                              "bool): joint_friction='urdf' applies the URDF's <dynamics>")
        object.__setattr__(self, "joint_friction", friction_from_dict(self.joint_friction))
        object.__setattr__(self, "encoder", encoder_from_dict(self.encoder))
        self._check_start_and_limits()
        n = self.reference.n
        if n is not None:
            self.check_size(n)

    def _check_latency(self) -> None:
        """measurement_latency: a finite L ≥ 0 (s), a multiple of plant_step."""
        latency = _number("scenario", "measurement_latency (L, s)", self.measurement_latency)
        if not (math.isfinite(latency) and latency >= 0):
            raise ConfigError(f"measurement_latency (L) must be a finite number of seconds ≥ 0, "
                              f"got {self.measurement_latency!r}")
        steps = latency / self.plant_step
        if abs(steps - round(steps)) > GRID_TOL * max(1.0, steps):
            raise ConfigError(
                f"measurement_latency = {latency:g} s must be a multiple of plant_step = "
                f"{self.plant_step:g} s (the measurement is a plant state; nearest: "
                f"{round(steps) * self.plant_step:.6g} s)")
        object.__setattr__(self, "measurement_latency", latency)

    @property
    def measurement_delay(self) -> int | float:
        """L / δ, the latency in control periods (an int when L is a whole number of them)."""
        periods = self.measurement_latency / self.delta
        whole = round(periods)
        return whole if abs(periods - whole) <= GRID_TOL * max(1.0, periods) else periods

    @property
    def latency_steps(self) -> tuple[int, int]:
        """(d, j): L = d δ + j h with 0 ≤ j < δ / h (h the plant step)."""
        steps = round(self.measurement_latency / self.plant_step)
        return divmod(steps, self.substeps)

    def _check_start_and_limits(self) -> None:
        """soft_start: a finite T_s ≥ 0; effort_limit: None or positive values (inf allowed)."""
        ts = _number("scenario", "soft_start (T_s, s)", self.soft_start)
        if not (math.isfinite(ts) and ts >= 0):
            raise ConfigError(f"soft_start (T_s) must be a finite number of seconds ≥ 0 (0: the "
                              f"raw start), got {self.soft_start!r}")
        object.__setattr__(self, "soft_start", ts)
        if self.effort_limit is None:
            return
        limit = _numbers("scenario", "effort_limit", self.effort_limit)
        if not limit or any(not (v > 0) for v in limit):  # NaN fails too
            raise ConfigError(f"effort_limit must be > 0 (N·m or N; inf for unlimited), one "
                              f"value or one per joint, got {self.effort_limit!r}")
        scalar = np.ndim(self.effort_limit) == 0
        object.__setattr__(self, "effort_limit", limit[0] if scalar else limit)

    def effort_limits(self, robot_effort: Any) -> np.ndarray:
        """τ_max (n,): :attr:`effort_limit` broadcast to the joints, else ``robot_effort``."""
        robot_effort = np.asarray(robot_effort, dtype=float)
        if self.effort_limit is None:
            return robot_effort.copy()
        return np.broadcast_to(np.asarray(self.effort_limit, dtype=float),
                               robot_effort.shape).copy()

    @property
    def n_steps(self) -> int:
        """K, the number of controller steps (t_K = duration)."""
        return round(self.duration / self.delta)

    @property
    def substeps(self) -> int:
        """δ / h, the plant RK4 steps per control period."""
        return round(self.delta / self.plant_step)

    def _check_record_memory(self) -> None:
        """Refuse a run whose record exceeds the memory budget even for a 1-joint arm."""
        from nfdi.sim.result import RECORD_ADVICE, record_bytes

        K, every = self.n_steps, self.record_every
        rows = -(-K // every)  # recorded steps; a sparse run keeps 9 bytes of every step
        estimate = record_bytes(1, rows) + (9 * K if every > 1 else 0)
        check_memory(f"a run of {K:.6g} steps (duration {self.duration:g} s / delta "
                     f"{self.delta:g} s, record_every {every}), even of a 1-joint arm,",
                     estimate, RECORD_ADVICE)

    def check_size(self, n: int) -> None:
        """Check that every joint-sized field has n (or 2n) entries.

        Raises:
            ShapeError: naming the field and the expected size.
        """
        if self.x0 is not None and len(self.x0) != 2 * n:
            raise ShapeError(f"x0 has {len(self.x0)} entries; expected 2n = {2 * n}")
        for i, d in enumerate(self.disturbances):
            if len(d.torque) != n:
                raise ShapeError(
                    f"disturbances[{i}].torque has {len(d.torque)} entries; expected n = {n}"
                )
        if isinstance(self.sensor_noise, tuple) and len(self.sensor_noise) != 2 * n:
            raise ShapeError(
                f"sensor_noise has {len(self.sensor_noise)} entries; expected 1 or 2n = {2 * n}"
            )
        if self.reference.n is not None and self.reference.n != n:
            if isinstance(self.reference, PaperReference):
                raise ShapeError(
                    f"the scenario's reference is the paper's two-joint PaperReference (the "
                    f"default), but the arm has n = {n} joints: pass reference= (e.g. a "
                    f"SinusoidReference of {n} joints) or build the scenario with "
                    "nfdi.ArmSetup(robot).scenario(duration)")
            raise ShapeError(f"reference has n = {self.reference.n} joints; expected {n}")
        if isinstance(self.joint_friction, JointFriction):
            self.joint_friction.arrays(n)
        if isinstance(self.effort_limit, tuple) and len(self.effort_limit) != n:
            raise ShapeError(
                f"effort_limit has {len(self.effort_limit)} entries; expected 1 or n = {n}"
            )
        if self.encoder is not None:
            self.encoder.check_size(n)

    def replace(self, **changes: Any) -> Scenario:
        """A copy with some fields changed (validated again; aliases as in ``Scenario``)."""
        return dataclasses.replace(self, **checked_keywords(
            Scenario, changes, delta=changes.get("delta", self.delta)))

    def to_dict(self) -> dict[str, Any]:
        """JSON description (the reference through its own ``to_dict``)."""
        return {
            "duration": self.duration,
            "delta": self.delta,
            "plant_step": self.plant_step,
            "x0": None if self.x0 is None else list(self.x0),
            "reference": self.reference.to_dict(),
            "disturbances": [d.to_dict() for d in self.disturbances],
            "payload_changes": [p.to_dict() for p in self.payload_changes],
            "saturate": self.saturate,
            "sensor_noise": (
                list(self.sensor_noise)
                if isinstance(self.sensor_noise, tuple)
                else self.sensor_noise
            ),
            "measurement_latency": self.measurement_latency,
            "measurement_delay": self.measurement_delay,  # L / δ, for readers of the file
            "joint_friction": (self.joint_friction.to_dict()
                               if isinstance(self.joint_friction, JointFriction)
                               else self.joint_friction),
            "encoder": None if self.encoder is None else self.encoder.to_dict(),
            "seed": self.seed,
            "name": self.name,
            "record_every": self.record_every,
            "soft_start": self.soft_start,
            "effort_limit": (list(self.effort_limit) if isinstance(self.effort_limit, tuple)
                             else self.effort_limit),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scenario:
        """Rebuild from :meth:`to_dict` (not for callable references).

        Raises:
            SerializationError: for a callable reference.
            ConfigError: for invalid values.
        """
        data = dict(data)
        data["reference"] = reference_from_dict(data["reference"])
        data["disturbances"] = tuple(Disturbance(**d) for d in data.get("disturbances", ()))
        data["payload_changes"] = tuple(
            PayloadChange(**p) for p in data.get("payload_changes", ())
        )
        for key in ("sensor_noise", "effort_limit"):
            if isinstance(data.get(key), list):
                data[key] = tuple(data[key])
        # files written before joint friction models: a bool and the tanh model's ε
        data["joint_friction"] = friction_from_dict(data.get("joint_friction"))
        data.pop("friction_smoothing", None)
        if "measurement_latency" in data:  # measurement_delay is L / δ, written for readers
            data.pop("measurement_delay", None)
        return cls(**data)


#: The paper's initial state x(0) = [q1, q2, q̇1, q̇2] (docs/src/theory.md §8).
PAPER_X0 = (1.0, 1.0, -0.5, -2.0)
#: The paper's disturbance: 250 N·m on joint 1, 125 N·m on joint 2, t ∈ [20, 25] s.
PAPER_DISTURBANCE = Disturbance(20.0, 25.0, (250.0, 125.0))
#: Experiment 2's payload: link 2 weighs 10.25 kg instead of 6.25 kg.
PAPER_PAYLOAD_MASS = 10.25


def paper_experiment(
    experiment: int, *, payload_switch_time: float = 0.0, saturate: bool = False
) -> Scenario:
    """The paper's experiment 1 or 2 (docs/src/theory.md §8) on the shipped two-link arm.

    Both: paper reference, x(0) = [q1, q2, q̇1, q̇2] = [1.0, 1.0, −0.5, −2.0], 60 s,
    δ = 0.02 s, RK4 at 1 ms, disturbance 250 / 125 N·m on t ∈ [20, 25) s, unsaturated (as in
    the paper; ``saturate=True`` gives the variant at the URDF effort limits).
    Experiment 2 also sets the mass of ``link2`` to 10.25 kg in the plant from
    ``payload_switch_time`` (0 s: from the start **[choice]**; 30 s: the switching variant).

    Raises:
        ConfigError: for an experiment other than 1 or 2, or a switch time with experiment 1.
    """
    if experiment not in (1, 2) or isinstance(experiment, bool):
        raise ConfigError(f"experiment must be 1 or 2, got {experiment!r}")
    payload: tuple[PayloadChange, ...] = ()
    name = "paper-exp1"
    if experiment == 2:
        payload = (PayloadChange(payload_switch_time, "link2", mass=PAPER_PAYLOAD_MASS),)
        name = "paper-exp2" if payload_switch_time == 0.0 else (
            f"paper-exp2-switch{payload_switch_time:g}"
        )
    elif payload_switch_time != 0.0:
        raise ConfigError("payload_switch_time applies to experiment 2 only")
    if saturate:
        name += "-saturated"
    return Scenario(
        duration=60.0,
        delta=0.02,
        plant_step=0.001,
        x0=PAPER_X0,
        reference=PaperReference(),
        disturbances=(PAPER_DISTURBANCE,),
        payload_changes=payload,
        saturate=saturate,
        name=name,
    )
