"""``nfdi extract ROBOT`` — build the exact T-S sector model of an arm and print its summary."""

from __future__ import annotations

import argparse

from nfdi.cli._types import nonnegative_int, positive_float, positive_int

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``extract`` sub-command."""
    p = sub.add_parser(
        "extract", help="extract the exact Takagi–Sugeno sector model of an arm",
        description="Sample the state box, choose premise variables, bound them and build "
        "the rule base (theory §2 of the docs); print premises, bounds, rule count and "
        "exactness, at the δ nfdi simulate uses on the arm. ROBOT is two_link, an "
        "example-robot-data name or a URDF file.")
    p.add_argument("robot", nargs="?", default="two_link",
                   help="two_link (default), an example-robot-data name, or a URDF path")
    p.add_argument("--structure", choices=("auto", "product", "additive"), default="auto",
                   help="rule base: product (2^p rules), additive (2p), auto (product while "
                   "p ≤ 10; default)")
    p.add_argument("--premises", choices=("auto", "paper"), default="auto",
                   help="auto: entries of D, C, g chosen by QR (default); paper: the paper's "
                   "z1..z5 (two-link arms)")
    p.add_argument("--samples", type=positive_int, default=2048,
                   help="sample states (default 2048, as nfdi simulate)")
    p.add_argument("--delta", type=positive_float, default=None,
                   help="control period δ in s (default as nfdi simulate: 0.02 for two-joint "
                   "arms, 0.005 otherwise)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="sampling seed (default 0)")
    p.add_argument("--velocity-limit", "--velocity", dest="velocity", type=positive_float,
                   default=None,
                   help="velocity bound v̄ (rad/s) for every joint, overriding the URDF "
                   "(needed when the URDF has no velocity limits)")
    p.add_argument("--package-dir", action="append", default=None,
                   help="a directory where package:// mesh paths resolve (repeatable)")
    p.add_argument("--out", default=None, help="save the model to this .npz file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Extract, print the summary, optionally save; exit code 1 if the certificate fails."""
    from nfdi.cli._robot_arg import resolve_robot
    from nfdi.fuzzy import StateBox, extract_sector_model
    from nfdi.study.setup import default_delta

    robot = resolve_robot(args.robot, package_dirs=args.package_dir)
    delta = default_delta(robot) if args.delta is None else args.delta
    box = StateBox.from_robot(robot, velocity=args.velocity) if args.velocity is not None \
        else None
    model = extract_sector_model(robot, box, delta=delta, samples=args.samples,
                                 seed=args.seed, structure=args.structure,
                                 premises=args.premises)
    print(model)
    if args.out:
        path = model.save(args.out)
        print(f"saved to {path}")
    return 0 if model.certificate is not None and model.certificate.passed else 1
