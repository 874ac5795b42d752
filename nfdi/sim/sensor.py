"""Encoder sensing: quantized joint positions and a velocity differenced from them.

See docs/src/theory.md §9.7. ``Scenario.encoder`` (an :class:`Encoder`, or ``None`` for the
ideal sensor: the plant's q and q̇) describes what the joint sensors report. At every
controller instant t_k = k δ, in this order:

1. **quantize**: q_m,l(k) = Δ_l · round(q_l(k) / Δ_l), rounded to the nearest count (ties to
   the even count, numpy's ``rint``) on a grid anchored at q_l = 0; Δ_l = 2π / N_l for a
   revolute joint of N_l counts per revolution (``counts_per_rev``), Δ_l the pitch in metres
   per count for a prismatic one (``metres_per_count``); a joint with no resolution is not
   quantized;
2. **difference** (``velocity="difference"``): v_m(k) = (q_m(k) − q_m(k−1)) / δ for k ≥ 1 and
   v_m(0) = 0 — there is no earlier sample, and the sensor never reports the plant's q̇ —,
   optionally low-passed at ``velocity_cutoff`` f_c (Hz), first order:
   v_f(k) = v_f(k−1) + β (v_m(k) − v_f(k−1)), β = 1 − exp(−2π f_c δ), v_f(0) = 0;
   ``velocity="measured"`` reports the plant's q̇ (a tachometer);
3. **noise**: ``Scenario.sensor_noise`` is added to [q_m; v_m] (:mod:`nfdi.sim.closed_loop`);
4. **latency**: the controller sees that measurement ``Scenario.measurement_latency`` L late
   (:mod:`nfdi.sim.closed_loop`; a latency shorter than δ reads the plant inside the period,
   still once per period).

The score of a run stays on the plant's true q (the Result records the plant's state); only
the controller sees the sensor.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from nfdi._checks import as_vector
from nfdi.errors import ConfigError, InvalidChoiceError, ShapeError

__all__ = ["VELOCITY_SOURCES", "Encoder", "EncoderSensor", "encoder_from_dict", "joint_kinds"]

#: Where the reported velocity comes from.
VELOCITY_SOURCES = ("difference", "measured")


def _resolution(name: str, value: Any) -> float | tuple[float, ...] | None:
    """A resolution field: None, or finite numbers > 0 (one, or one per joint)."""
    if value is None:
        return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"Encoder.{name} must be a number > 0 or one per joint, "
                          f"got {value!r}") from None
    if arr.ndim > 1 or arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ConfigError(f"Encoder.{name} must be finite and > 0 (one value or one per "
                          f"joint), got {value!r}")
    return float(arr) if arr.ndim == 0 else tuple(arr.tolist())


@dataclass(frozen=True)
class Encoder:
    """What the joint sensors report (module docstring: quantize → difference → noise →
    latency).

    Attributes:
        counts_per_rev: N_l, counts per revolution of the revolute joints' encoders (one value
            or one per joint; the entries of prismatic joints are not read); ``None``: the
            revolute joints' positions are not quantized.
        metres_per_count: Δ_l in m of the prismatic joints' encoders (one value or one per
            joint; the entries of revolute joints are not read); ``None``: not quantized.
        velocity: ``"difference"`` (the backward difference of the quantized positions over
            the control period δ, 0 at k = 0) or ``"measured"`` (the plant's q̇).
        velocity_cutoff: f_c in Hz of a first-order low-pass on the differenced velocity;
            ``None``: no filter.

    Examples:
        >>> Encoder(counts_per_rev=2**16).to_dict()
        {'counts_per_rev': 65536.0, 'metres_per_count': None, 'velocity': 'difference', \
'velocity_cutoff': None}
    """

    counts_per_rev: float | tuple[float, ...] | None = None  # N_l
    metres_per_count: float | tuple[float, ...] | None = None  # Δ_l (prismatic)
    velocity: str = "difference"
    velocity_cutoff: float | None = None  # f_c (Hz)

    def __post_init__(self) -> None:
        object.__setattr__(self, "counts_per_rev",
                           _resolution("counts_per_rev", self.counts_per_rev))
        object.__setattr__(self, "metres_per_count",
                           _resolution("metres_per_count", self.metres_per_count))
        if self.velocity not in VELOCITY_SOURCES:
            raise InvalidChoiceError("Encoder.velocity", self.velocity, VELOCITY_SOURCES)
        cutoff = self.velocity_cutoff
        if cutoff is not None:
            if isinstance(cutoff, bool) or not isinstance(cutoff, (int, float, np.floating)) \
                    or not (math.isfinite(cutoff) and cutoff > 0):
                raise ConfigError(f"Encoder.velocity_cutoff must be a frequency > 0 in Hz or "
                                  f"None, got {cutoff!r}")
            if self.velocity != "difference":
                raise ConfigError("Encoder.velocity_cutoff filters the differenced velocity; "
                                  "it needs velocity='difference'")
            object.__setattr__(self, "velocity_cutoff", float(cutoff))

    def check_size(self, n: int) -> None:
        """ShapeError unless each per-joint field has n entries."""
        for field_name in ("counts_per_rev", "metres_per_count"):
            value = getattr(self, field_name)
            if isinstance(value, tuple) and len(value) != n:
                raise ShapeError(f"Encoder.{field_name} has {len(value)} entries; expected 1 "
                                 f"or n = {n} (one per joint)")

    def resolutions(self, robot: Any) -> np.ndarray:
        """Δ (n,) per joint of ``robot``: 2π / N_l (revolute), the pitch (prismatic), or 0 (not
        quantized).

        Raises:
            ShapeError: a per-joint field without n entries.
        """
        kinds = joint_kinds(robot)
        n = len(kinds)
        self.check_size(n)
        step = np.zeros(n)
        for field_name, kind in (("counts_per_rev", "revolute"),
                                 ("metres_per_count", "prismatic")):
            value = getattr(self, field_name)
            if value is None:
                continue
            per_joint = as_vector(value, n, f"Encoder.{field_name}")
            mine = np.array([k == kind for k in kinds])
            step[mine] = (2.0 * math.pi / per_joint[mine] if kind == "revolute"
                          else per_joint[mine])
        return step

    def to_dict(self) -> dict[str, Any]:
        """JSON description."""
        def listed(value: Any) -> Any:
            return list(value) if isinstance(value, tuple) else value

        return {"counts_per_rev": listed(self.counts_per_rev),
                "metres_per_count": listed(self.metres_per_count),
                "velocity": self.velocity, "velocity_cutoff": self.velocity_cutoff}


def encoder_from_dict(value: Any) -> Encoder | None:
    """A ``Scenario.encoder`` value: None, an :class:`Encoder` or its JSON dict.

    Raises:
        ConfigError: anything else, or a dict with unknown keys (named).
    """
    if value is None or isinstance(value, Encoder):
        return value
    if isinstance(value, Mapping):
        known = {"counts_per_rev", "metres_per_count", "velocity", "velocity_cutoff"}
        unknown = sorted(set(value) - known)
        if unknown:
            raise ConfigError(f"encoder has unknown keys {unknown}; valid: {sorted(known)}")
        return Encoder(**value)
    raise ConfigError(f"encoder must be None, an nfdi.sim.sensor.Encoder or its dict, "
                      f"got {value!r}")


def joint_kinds(robot: Any) -> list[str]:
    """``"revolute"`` or ``"prismatic"`` per joint of ``robot`` (its Pinocchio joint models).

    Raises:
        ConfigError: a joint of another kind (nfdi loads only revolute, continuous-as-revolute
            and prismatic joints).
    """
    kinds = []
    for j in range(1, robot.model.njoints):
        short = robot.model.joints[j].shortname()
        if "Prismatic" in short or short.startswith("JointModelP"):
            kinds.append("prismatic")
        elif "Revolute" in short or short.startswith("JointModelR"):
            kinds.append("revolute")
        else:
            raise ConfigError(f"robot '{robot.name}': joint {robot.model.names[j]!r} is a "
                              f"{short}; an encoder models revolute and prismatic joints only")
    return kinds


class EncoderSensor:
    """The state of one run's encoders: steps 1–2 of the module docstring, once per instant.

    Args:
        encoder: the :class:`Encoder`.
        robot: the plant's Robot (its joint kinds give Δ per joint).
        delta: the control period δ (s): the differencing interval.
    """

    def __init__(self, encoder: Encoder, robot: Any, delta: float) -> None:
        self.encoder, self.delta = encoder, float(delta)
        self.step = encoder.resolutions(robot)  # Δ (n,), 0: not quantized
        self.quantized = self.step > 0
        self.inv_step = np.where(self.quantized, 1.0 / np.where(self.quantized, self.step, 1.0),
                                 0.0)
        cutoff = encoder.velocity_cutoff
        self.beta = None if cutoff is None else 1.0 - math.exp(-2.0 * math.pi * cutoff * delta)
        self.q_last: np.ndarray | None = None  # q_m(k − 1)
        self.v_filtered = np.zeros(len(self.step))

    def quantize(self, q: np.ndarray) -> np.ndarray:
        """q_m = Δ · rint(q / Δ) on the quantized joints, q elsewhere (a fresh array)."""
        return np.where(self.quantized, self.step * np.rint(q * self.inv_step), q)

    def read(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q_m(k), v_m(k)) for the plant's q(k), q̇(k); call once per control instant, in
        order from k = 0 (the differenced velocity never uses ``v``)."""
        q_m = self.quantize(q)
        if self.encoder.velocity == "measured":
            v_m = np.array(v, dtype=float)
        else:
            v_m = (np.zeros_like(q_m) if self.q_last is None
                   else (q_m - self.q_last) / self.delta)
            if self.beta is not None:
                self.v_filtered = self.v_filtered + self.beta * (v_m - self.v_filtered)
                v_m = self.v_filtered.copy()
        self.q_last = q_m
        return q_m, v_m
