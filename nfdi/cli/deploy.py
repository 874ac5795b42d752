"""``nfdi deploy ARM --out DIR`` — a CMake project of the arm's DNF controller for a real loop.

    nfdi deploy ur5 --out ur5-dnf
    cmake -S ur5-dnf -B ur5-dnf/build -DCMAKE_PREFIX_PATH=<a Pinocchio 4.x prefix>
    cmake --build ur5-dnf/build -j 2
    ur5-dnf/build/nfdi_dnf/nfdi_dnf_mujoco_loop ur5-dnf/example/loop.cfg

The project (its README says how to build it against the venv's Pinocchio or another one):
the C++ library of nfdi.deploy, the controller's data directory, and an example closed loop
against MuJoCo's C API (the arm's MuJoCo model, the task reference, x(0), the soft start).
The controller is the arm's preset DNF (``nfdi simulate ARM --controller dnf``), or with
``--controller dnf+obs`` the DNF behind its velocity estimate (for encoders whose velocity is a
difference of counts), or with ``--controller dnf+pred --latency L`` the DNF told that its
measurement is L seconds old, behind its latency predictor (the example's loop then delays its
measurement by L); another controller is refused by name, and so is a non-empty --out without
--force.
"""

from __future__ import annotations

import argparse

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``deploy`` sub-command."""
    from nfdi.cli._help import plain_text

    p = sub.add_parser("deploy", help="write a CMake project of an arm's DNF controller",
                       description=plain_text(__doc__),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("robot", help="two_link, an example-robot-data name, or a URDF path")
    p.add_argument("--out", required=True, help="the project folder (absent or empty)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty --out (the project's files are replaced)")
    p.add_argument("--controller", default="dnf", help="the controller: dnf, dnf+obs (the "
                   "DNF behind its velocity estimate) or dnf+pred (the DNF told --latency, "
                   "behind its latency predictor); the only ones implemented in C++")
    p.add_argument("--latency", type=float, default=0.0,
                   help="the loop's measurement latency L in s (a multiple of the plant step; "
                        "dnf+pred is told it; default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the priors (default 0)")
    p.add_argument("--delta", type=float, default=None,
                   help="control period δ in s (default the arm's)")
    p.add_argument("--duration", type=float, default=10.0,
                   help="the example's run length in s (default 10)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the project and print how to build it."""
    from pathlib import Path

    from nfdi.cli._robot_arg import resolve_robot
    from nfdi.deploy.build import pinocchio_prefix
    from nfdi.deploy.project import check_controller_name, check_out
    from nfdi.study.setup import ArmSetup

    check_controller_name(args.controller, args.latency)  # before the arm's extraction
    check_out(Path(args.out), args.force)
    arm = ArmSetup(resolve_robot(args.robot), delta=args.delta, seed=args.seed)
    out = arm.deploy(args.out, controller=args.controller, seed=args.seed,
                     duration=args.duration, latency=args.latency, force=args.force)
    print(f"wrote {out}: the DNF of '{arm.robot.name}' at δ = {arm.delta:g} s; build it with\n"
          f"  cmake -S {out} -B {out}/build -DCMAKE_PREFIX_PATH={pinocchio_prefix()}\n"
          f"  cmake --build {out}/build -j 2")
    return 0
