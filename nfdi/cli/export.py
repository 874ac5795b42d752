"""``nfdi export RUN.npz --format csv|mat`` — a saved Result as CSV or MATLAB ``.mat``.

    nfdi export nfdi-simulate/result.npz --format mat        # → nfdi-simulate/result.mat

CSV: one row per control instant (t, q, q̇, q_d, q̇_d, e = q − q_d, u, τ_dist, saturation,
step time; ``--diagnostics`` adds the controller's scalar and per-joint diagnostics). MATLAB:
the same arrays plus structs ``diagnostics`` and ``meta`` (``load('result.mat')``). Columns
and units: :mod:`nfdi.sim.export`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``export`` sub-command."""
    from nfdi.cli._help import plain_text

    p = sub.add_parser("export", help="write a saved result (.npz) as CSV or MATLAB .mat",
                       description=plain_text(__doc__),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("result", help="a Result file written by simulate, reproduce or compare")
    p.add_argument("--format", choices=("csv", "mat"), default="csv", help="csv (default) or mat")
    p.add_argument("--out", default=None,
                   help="output file (default: the result's path with .csv / .mat)")
    p.add_argument("--diagnostics", action="store_true",
                   help="CSV only: add the controller's diagnostics as columns")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load the Result and write it in the chosen format."""
    from nfdi.sim.result import Result

    result = Result.load(args.result)
    out = Path(args.out) if args.out else Path(args.result).with_suffix(f".{args.format}")
    if args.format == "csv":
        result.to_csv(out, diagnostics=args.diagnostics)
    else:
        result.to_mat(out)
    print(f"wrote {out} ({result.n_steps} steps, {result.n} joints)")
    return 0
