"""``nfdi compare`` — every controller on the paper's experiments, one table (theory.md §7–§8)."""

from __future__ import annotations

import argparse
from typing import Any

from nfdi.cli._types import NameList, positive_float, positive_int

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``compare`` sub-command."""
    from nfdi.study.compare import CONTROLLERS

    p = sub.add_parser(
        "compare", help="run DNF and the baselines on the paper's experiments",
        description="Run every controller (DNF, DNN at 20 ms and 1 ms, computed torque "
        "exact/nominal/perturbed, discrete computed torque, PD+g, Slotine–Li) on the paper's "
        "experiments with the same prior seeds; write comparison.json, comparison.md, "
        "comparison.csv, comparison.tex (booktabs) and Figs. 1–4. Finished runs are kept on "
        "disk (Ctrl-C loses nothing finished; a rerun skips them); one study at a time writes "
        "a folder.")
    p.add_argument("--experiment", choices=("1", "2", "all"), default="all",
                   help="paper experiment 1, 2 or all (default)")
    p.add_argument("--seeds", type=positive_int, default=5,
                   help="prior seeds 0..K-1 for the seeded controllers (default 5)")
    p.add_argument("--out", default="comparison", help="output directory (default ./comparison)")
    p.add_argument("--workers", type=positive_int, default=None,
                   help="processes of the local pool (default: the number of CPUs)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="run on a Dask cluster (e.g. tcp://host:8786; needs nfdi[dask])")
    p.add_argument("--controllers", nargs="+", action=NameList, default=None, metavar="NAME",
                   help="a subset (separated by spaces or commas) of: " + ", ".join(CONTROLLERS))
    p.add_argument("--duration", type=positive_float, default=None,
                   help="shorten every run to this many seconds (smoke tests)")
    p.add_argument("--no-resume", action="store_true", help="rerun runs already on disk")
    p.add_argument("--no-figures", action="store_true", help="skip Figs. 1–4")
    p.set_defaults(func=run)


def dask_executor(address: str) -> Any:
    """``distributed.Client(address).get_executor()``, or a ConfigError saying what to install."""
    from nfdi.errors import ConfigError

    try:
        import distributed
    except ImportError:
        raise ConfigError("--scheduler needs Dask's distributed: pip install 'nfdi[dask]'") \
            from None
    try:
        return distributed.Client(address, timeout=10).get_executor()
    except OSError as exc:
        raise ConfigError(f"cannot reach the Dask scheduler {address}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    """Run the comparison and print the table."""
    from nfdi.study.compare import plan_runs, run_comparison
    from nfdi.study.files import prepare_out_dir

    experiments = (1, 2) if args.experiment == "all" else (int(args.experiment),)
    controllers = args.controllers
    plan_runs(experiments, args.seeds, controllers, args.duration)  # checked before --out
    prepare_out_dir(args.out)
    executor = dask_executor(args.scheduler) if args.scheduler else None
    try:
        report = run_comparison(experiments, args.seeds, args.out, controllers=controllers,
                                executor=executor, workers=args.workers,
                                duration=args.duration, resume=not args.no_resume,
                                figures=not args.no_figures)
    except KeyboardInterrupt:
        print(f"nfdi compare: interrupted; finished runs are in {args.out}/runs and "
              f"{args.out}/comparison.md")
        return 130
    print(report["table"])
    print(f"wrote {args.out}/comparison.{{json,md,csv,tex}}"
          + "".join(f", {f}" for f in report["figures"]))
    failed = [r["key"] for r in report["records"] if r.get("status") == "error"]
    if failed:
        print(f"nfdi compare: {len(failed)} runs failed: {', '.join(failed)}")
    return 1 if failed else 0
