"""``nfdi simulate`` options for a researcher's own runs: references, stresses, diagnostics.

- ``--reference traj.csv`` (:class:`~nfdi.sim.tabulated.TabulatedReference`, checked against
  the robot's joints and limits) or ``--reference minjerk --goal q1,…,qn --move-time T``
  (:class:`~nfdi.sim.reference.MinimumJerkReference` from ``--start``, default the middle
  of each joint's range);
- stresses mapped onto :class:`~nfdi.sim.scenario.Scenario` fields, each flag named as its
  field (docs/src/cli.md, "Scenario field ↔ CLI flag", and the convention there):
  ``--sensor-noise S[,S…]`` with its shorthands ``--noise-q S`` and ``--noise-v S``
  (sensor_noise, rad and rad/s), ``--measurement-latency L`` (alias ``--latency``; in s, a
  multiple of the plant step) or ``--measurement-delay K`` (alias ``--delay-steps``; in
  control periods, L = K δ), ``--payload KG[@T]`` (payload_changes: a point mass on the end-effector
  frame from T s, default 0), ``--joint-friction [urdf|VISCOUS,COULOMB]`` (joint friction in
  the plant: the URDF's ``<dynamics>`` damping and friction, also when given bare, or values
  for every joint) and ``--record-every K``. The shorthands are those Python takes too
  (:mod:`nfdi.study.shorthands`: ``arm.simulate(..., noise_q=S, payload="2@10")``);
- the start and the actuators (beyond the paper): ``--soft-start T_S`` (soft_start: the
  reference starts at the measured state and blends into the task's over T_S s; default the
  ArmSetup's 0.5 s, 0 the raw start) and ``--effort-limit TAU[,TAU…]`` (effort_limit: the
  actuators' limit in N·m, one value or one per joint, in place of the URDF efforts — the
  clip and the gain rule use it);
- the sensor (``Scenario.encoder``, :mod:`nfdi.sim.sensor`): ``--encoder-counts N`` (revolute
  joints quantized to N counts per revolution), ``--encoder-pitch M`` (prismatic joints, M
  metres per count), ``--encoder-velocity difference|measured`` (the velocity differenced from
  the quantized positions, the default with an encoder, or the plant's) and
  ``--encoder-velocity-cutoff HZ`` (a first-order low-pass on the differenced velocity);
- ``--diagnostics basic|full`` (``full``: the learning conditions' margins per step).

:func:`stress_record` is what ``metrics.json`` echoes under ``"stresses"``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.cli._plant_args import joint_friction_arg
from nfdi.cli._types import nonnegative_float, nonnegative_int, positive_float, positive_int
from nfdi.errors import ConfigError

__all__ = ["add_stress_arguments", "custom_reference", "effort_limit_arg", "encoder_arg",
           "parse_payload", "scenario_fields", "stress_record"]

#: named references of ``--reference`` besides a CSV path
NAMED_REFERENCES = ("sine", "paper", "minjerk")


def add_stress_arguments(p: argparse.ArgumentParser) -> None:
    """Add the min-jerk, stress and diagnostics options (module docstring)."""
    g = p.add_argument_group("own references, stresses and diagnostics")
    g.add_argument("--goal", default=None, metavar="Q1,...,QN",
                   help="--reference minjerk: goal positions [rad], one per joint")
    g.add_argument("--start", default=None, metavar="Q1,...,QN",
                   help="--reference minjerk: start positions [rad] (default: mid-range)")
    g.add_argument("--move-time", type=positive_float, default=2.0, metavar="T",
                   help="--reference minjerk: duration of the move [s] (default 2)")
    g.add_argument("--spline-order", type=int, default=5, metavar="K",
                   help="--reference FILE.csv: spline order of missing derivatives (default 5)")
    g.add_argument("--sensor-noise", type=_noise_values, default=None, metavar="S[,S...]",
                   help="std of white noise on the measured state: one value for every "
                   "entry, or 2n (positions [rad], then velocities [rad/s])")
    g.add_argument("--noise-q", type=nonnegative_float, default=0.0, metavar="S",
                   help="std of white noise on the measured positions [rad]")
    g.add_argument("--noise-v", type=nonnegative_float, default=0.0, metavar="S",
                   help="std of white noise on the measured velocities [rad/s]")
    g.add_argument("--measurement-latency", "--latency", dest="measurement_latency",
                   type=nonnegative_float, default=None, metavar="L",
                   help="the controller sees the plant state of L s ago (a multiple of the "
                   "plant step; shorter than a control period allowed)")
    g.add_argument("--measurement-delay", "--delay-steps", dest="measurement_delay",
                   type=nonnegative_int, default=0, metavar="K",
                   help="the latency in control periods: L = K δ")
    g.add_argument("--payload", default=None, metavar="KG[@T]",
                   help="point mass KG on the end-effector frame from T s (default 0)")
    g.add_argument("--record-every", type=positive_int, default=1, metavar="K",
                   help="keep every K-th step in result.npz (metrics use every step)")
    g.add_argument("--joint-friction", type=joint_friction_arg, nargs="?", const="urdf",
                   default=None, metavar="urdf|VISCOUS,COULOMB",
                   help="joint friction in the plant: the URDF's <dynamics> damping and "
                   "friction (urdf, the default when given bare) or viscous [N·m·s/rad] and "
                   "Coulomb [N·m] values for every joint")
    g.add_argument("--soft-start", type=nonnegative_float, default=None, metavar="T_S",
                   help="the reference starts at the measured state and blends into the task "
                   "reference over T_S s (default 0.5; 0: the raw start)")
    g.add_argument("--effort-limit", default=None, metavar="TAU[,TAU...]",
                   help="actuator limit [N·m], one value or one per joint, in place of the "
                   "URDF efforts (the clip and the gain rule use it)")
    g.add_argument("--encoder-counts", type=positive_float, default=None, metavar="N",
                   help="quantize revolute joints to N encoder counts per revolution")
    g.add_argument("--encoder-pitch", type=positive_float, default=None, metavar="M",
                   help="quantize prismatic joints to M metres per count")
    g.add_argument("--encoder-velocity", choices=("difference", "measured"), default=None,
                   help="velocity the sensor reports: the backward difference of the "
                   "(quantized) positions over δ, 0 at the first step (default with an "
                   "encoder), or the plant's")
    g.add_argument("--encoder-velocity-cutoff", type=positive_float, default=None, metavar="HZ",
                   help="first-order low-pass of the differenced velocity at HZ")
    g.add_argument("--diagnostics", choices=("basic", "full"), default="basic",
                   help="full: record the learning conditions' margins per step (dnf)")


def _numbers(text: str, option: str, n: int) -> np.ndarray:
    try:
        values = np.array([float(v) for v in text.split(",") if v.strip()])
    except ValueError:
        raise ConfigError(f"{option} must be {n} comma-separated numbers, got {text!r}") from None
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise ConfigError(f"{option} needs {n} finite values (one per joint), got {text!r}")
    return values


def custom_reference(args: argparse.Namespace, robot: Any) -> Any:
    """The Reference of ``--reference minjerk`` or ``--reference FILE.csv``; None otherwise.

    Raises:
        ConfigError: a missing ``--goal``, a file that is not there, bad values (the CSV
            errors name file, row and column).
    """
    from nfdi.sim.reference import MinimumJerkReference
    from nfdi.sim.tabulated import TabulatedReference

    kind = args.reference
    if kind in ("sine", "paper"):
        return None
    if kind == "minjerk":
        if args.goal is None:
            raise ConfigError("--reference minjerk needs --goal q1,...,qn")
        goal = _numbers(args.goal, "--goal", robot.n)
        if args.start is None:
            lo, hi = robot.position_lower, robot.position_upper
            start = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
        else:
            start = _numbers(args.start, "--start", robot.n)
        for name, q in (("--start", start), ("--goal", goal)):
            bad = (q < robot.position_lower) | (q > robot.position_upper)
            if bad.any():
                l = int(np.argmax(bad))
                raise ConfigError(f"{name}: joint {robot.joint_names[l]!r} at {q[l]:.4g} is "
                                  f"outside [{robot.position_lower[l]:.4g}, "
                                  f"{robot.position_upper[l]:.4g}]")
        return MinimumJerkReference(start, goal, args.move_time)
    path = Path(kind)
    if path.suffix.lower() != ".csv" or not path.is_file():
        raise ConfigError(f"--reference must be one of {', '.join(NAMED_REFERENCES)} or an "
                          f"existing .csv file; got {kind!r}")
    return TabulatedReference.from_csv(path, robot=robot, order=args.spline_order)


def _noise_values(text: str) -> float | tuple[float, ...]:
    """``--sensor-noise``: one number ≥ 0, or comma-separated numbers ≥ 0."""
    try:
        values = tuple(nonnegative_float(v) for v in text.split(","))
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected numbers ≥ 0 (one, or 2n separated by "
                                         f"commas), got {text!r}") from None
    return values[0] if len(values) == 1 else values


def parse_payload(text: str | None) -> tuple[float, float] | None:
    """``"KG[@T]"`` → (mass in kg, switch time in s); None for no payload."""
    from nfdi.study.shorthands import payload_arg

    if text is None:
        return None
    try:
        return payload_arg(text)
    except ConfigError:
        raise ConfigError(f"--payload must be KG or KG@T (a mass > 0 kg from a time ≥ 0 s, e.g. "
                          f"2.5@10), got {text!r}") from None


def scenario_fields(args: argparse.Namespace, robot: Any) -> dict[str, Any]:
    """The Scenario fields of the stress options, through the shorthands Python takes too
    (:func:`nfdi.study.shorthands.expand_shorthands`)."""
    from nfdi.study.shorthands import expand_shorthands

    given = {"sensor_noise": args.sensor_noise, "noise_q": args.noise_q or None,
             "noise_v": args.noise_v or None, "measurement_delay": args.measurement_delay or None,
             "measurement_latency": args.measurement_latency,
             "payload": parse_payload(args.payload), "joint_friction": args.joint_friction,
             "record_every": args.record_every if args.record_every != 1 else None,
             "soft_start": args.soft_start,
             "effort_limit": effort_limit_arg(args.effort_limit, robot.n)}
    fields = expand_shorthands({k: v for k, v in given.items() if v is not None}, robot)
    encoder = encoder_arg(args)
    if encoder is not None:
        fields["encoder"] = encoder
    return fields


def encoder_arg(args: argparse.Namespace) -> Any:
    """The :class:`~nfdi.sim.sensor.Encoder` of the sensor options; None when none is given."""
    from nfdi.sim.sensor import Encoder

    given = (args.encoder_counts, args.encoder_pitch, args.encoder_velocity,
             args.encoder_velocity_cutoff)
    if all(v is None for v in given):
        return None
    return Encoder(counts_per_rev=args.encoder_counts, metres_per_count=args.encoder_pitch,
                   velocity=args.encoder_velocity or "difference",
                   velocity_cutoff=args.encoder_velocity_cutoff)


def effort_limit_arg(text: str | None, n: int) -> float | tuple[float, ...] | None:
    """``--effort-limit TAU`` or ``TAU1,…,TAUn`` (N·m, > 0) → a float or n floats."""
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ConfigError(f"--effort-limit must be one number or {n} comma-separated numbers "
                          f"[N·m], got {text!r}") from None
    if len(values) not in (1, n) or not all(v > 0 for v in values):
        raise ConfigError(f"--effort-limit needs one value or {n} (one per joint), each > 0 "
                          f"N·m, got {text!r}")
    return values[0] if len(values) == 1 else tuple(values)


def stress_record(args: argparse.Namespace, robot: Any) -> dict[str, Any]:
    """What ``metrics.json`` echoes: the stress options as given and what they became."""
    payload = parse_payload(args.payload)
    return {
        "sensor_noise": args.sensor_noise, "noise_q": args.noise_q, "noise_v": args.noise_v,
        "measurement_latency": args.measurement_latency,
        "measurement_delay": args.measurement_delay, "record_every": args.record_every,
        "payload": None if payload is None else {
            "mass": payload[0], "time": payload[1], "link": robot.end_effector_frame,
            "kind": "point mass at the end-effector frame"},
        "joint_friction": _friction_record(args.joint_friction),
        "soft_start": args.soft_start,
        "effort_limit": args.effort_limit,
        "encoder": None if encoder_arg(args) is None else encoder_arg(args).to_dict(),
        "diagnostics": args.diagnostics,
        "reference": args.reference,
    }


def _friction_record(setting: Any) -> Any:
    """``--joint-friction`` as JSON: None, "urdf" or {"viscous": [...], "coulomb": [...]}."""
    return setting.to_dict() if hasattr(setting, "to_dict") else setting
