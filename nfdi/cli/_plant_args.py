"""The plant options of the commands that simulate: ``--plant``, ``--integrator``,
``--joint-damping``, ``--armature``, ``--frictionloss``, ``--motor-inertia``,
``--joint-stiffness``; and the value type of
``--joint-friction`` (``urdf``, ``none`` or ``VISCOUS,COULOMB``)."""

from __future__ import annotations

import argparse
import math
from typing import Any

__all__ = ["add_plant_arguments", "joint_friction_arg", "plant_spec"]


def _per_joint(text: str) -> tuple[float, ...]:
    """One number ≥ 0, or comma-separated numbers (one per joint)."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers ≥ 0 (one, or one per joint "
                                         f"separated by commas), got {text!r}") from None
    if not all(math.isfinite(v) and v >= 0 for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers ≥ 0, got {text!r}")
    return values


def joint_friction_arg(text: str) -> Any:
    """``urdf``, ``none`` or ``VISCOUS,COULOMB`` (two numbers for every joint)."""
    from nfdi.sim.friction import JointFriction

    if text in ("urdf", "none"):
        return None if text == "none" else "urdf"
    values = _per_joint(text)
    if len(values) != 2:
        raise argparse.ArgumentTypeError(
            f"--joint-friction takes 'urdf', 'none' or VISCOUS,COULOMB (e.g. 0.5,0.2), got "
            f"{text!r}")
    return JointFriction(viscous=values[0], coulomb=values[1])


def add_plant_arguments(p: argparse.ArgumentParser) -> None:
    """Add the plant options to a sub-command's parser."""
    from nfdi.sim.plant_spec import PLANT_KINDS

    g = p.add_argument_group("plant")
    g.add_argument("--plant", choices=tuple(PLANT_KINDS), default="pinocchio",
                   help="pinocchio: nfdi's RK4 over Pinocchio's ABA (default); mujoco: the "
                   'MuJoCo engine (pip install "nfdi[mujoco]")')
    g.add_argument("--integrator", choices=("rk4", "euler", "implicitfast"), default=None,
                   help="the plant's integrator (default rk4; euler and implicitfast are "
                   "MuJoCo's)")
    for name, unit in (("joint-damping", "N·m·s/rad"), ("armature", "kg·m²"),
                       ("frictionloss", "N·m")):
        g.add_argument(f"--{name}", type=_per_joint, default=(0.0,), metavar="X[,X...]",
                       help=f"MuJoCo plant: extra {name.replace('-', ' ')} [{unit}] unknown "
                       "to the controller (one value, or one per joint)")
    for name, unit in (("motor-inertia", "B, kg·m²"), ("joint-stiffness", "K, N·m/rad")):
        g.add_argument(f"--{name}", type=_per_joint, default=(), metavar="X[,X...]",
                       help=f"Pinocchio plant: flexible joints, {name.replace('-', ' ')} "
                       f"[{unit}] unknown to the controller (give both; one value, or one "
                       "per joint)")
    g.add_argument("--spring-damping", type=float, default=0.05, metavar="ZETA",
                   help="flexible joints: ζ of each spring's structural damping, a fraction of "
                   "critical damping of its two-mass mode (default 0.05)")
    g.add_argument("--measured-side", choices=("motor", "link"), default="motor",
                   help="flexible joints: the sensors read the motor side θ, θ̇ (default: "
                   "encoders before the gear) or the link side q, q̇")


def plant_spec(args: argparse.Namespace) -> Any:
    """The :class:`~nfdi.sim.plant.PlantSpec` of the parsed options (ConfigError if bad)."""
    from nfdi.sim.plant_spec import PlantSpec

    return PlantSpec(args.plant, args.integrator or "", joint_damping=args.joint_damping,
                     armature=args.armature, frictionloss=args.frictionloss,
                     motor_inertia=args.motor_inertia, joint_stiffness=args.joint_stiffness,
                     spring_damping=args.spring_damping, measured_side=args.measured_side)
