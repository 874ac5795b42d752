"""``nfdi bench`` — the benchmark suite: every controller on every arm under the same stresses.

    nfdi bench --tier quick --out bench-quick          # CI: 3 arms, 3 controllers, 2 scenarios
    nfdi bench --workers 2 --out bench                 # the full default suite (resumable)
    nfdi bench --arms ur5 panda my_arm.urdf --controllers dnf ct-perturbed --seeds 3
    nfdi bench --controllers dnf --scenarios latency-2ms --no-variants   # dnf only, no dnf+pred
    nfdi bench --retune --arms ur5 --out tuning        # re-run the gain tuning search
    nfdi bench --retune --arms ur5 --out tuning --write-package-data   # ... and ship it
    nfdi bench --retune --controllers dnf+obs slotine-li+obs --out tuning   # estimate bandwidths

Runs (record + Result) are written to OUT/runs/ as they finish, through the study layer's
run_many; run the same command again to resume after an interrupt. Writes OUT/runs.csv,
summary.csv, leaderboard.md, leaderboard.tex, report.html and step_times.json (median
controller step time from a separate single-process pass).

Each controller, named or by default, brings its registered variants into the scenarios
they belong to: X+pred (told the latency) in latency-1ms/2ms/5ms, X+obs (velocity estimate)
and X-raw (without it) in encoder; --no-variants runs exactly the named rows.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from nfdi.bench.stresses import SCENARIOS
from nfdi.cli._types import NameList, positive_float

__all__ = ["plan_of", "register", "run"]


def suite_controllers() -> tuple[str, ...]:
    """The suite's default controllers (:data:`nfdi.bench.suite.CONTROLLERS`)."""
    from nfdi.bench.suite import CONTROLLERS

    return CONTROLLERS


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``bench`` sub-command."""
    from nfdi.cli._help import plain_text

    p = sub.add_parser("bench", help="the benchmark suite (arms × controllers × stresses)",
                       description=plain_text(__doc__),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--arms", nargs="+", action=NameList, default=None, metavar="ARM",
                   help="two_link, example-robot-data names or URDF files, separated by spaces "
                   "or commas (default: the 8 suite arms; quick tier: two_link ur5 panda)")
    p.add_argument("--controllers", nargs="+", action=NameList, default=None, metavar="NAME",
                   help="registry names, separated by spaces or commas (default: all "
                   f"{len(suite_controllers())}; quick tier: dnf ct-perturbed pd-g); each "
                   "brings its registered variants (X+pred, X+obs, X-raw) into their "
                   "scenarios unless --no-variants")
    p.add_argument("--scenarios", nargs="+", action=NameList, default=None, metavar="NAME",
                   help=f"{' '.join(SCENARIOS)}, separated by spaces or commas (default: "
                   "all; quick tier: nominal payload; X+pred rows run in the latency "
                   "scenarios only, X+obs and X-raw rows in encoder only)")
    p.add_argument("--no-variants", action="store_true",
                   help="run exactly the controllers named (or the default list) without "
                   "their X+pred / X+obs / X-raw rows; a variant named in --controllers "
                   "still runs")
    p.add_argument("--seeds", type=int, default=None, help="seeds per cell (5; quick: 2)")
    p.add_argument("--tier", choices=("quick", "full"), default="full",
                   help="full (default) or quick (CI: short runs)")
    p.add_argument("--duration", type=positive_float, default=None,
                   help="run length T [s] (10; quick: 3)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, default=2, help="local worker processes (2)")
    group.add_argument("--scheduler", default=None,
                       help="address of a Dask scheduler (runs on its cluster)")
    p.add_argument("--out", default="nfdi-bench", help="output folder (default ./nfdi-bench)")
    p.add_argument("--retune", action="store_true",
                   help="re-run the gain tuning search instead of the suite; writes "
                   "OUT/tuning.jsonl (every candidate) and OUT/tuned_gains.json (the shipped "
                   "tuned-gains table with the new searches in place of theirs); controllers "
                   "named X+obs search their velocity estimate's bandwidth instead "
                   "(OUT/tuning_estimates.jsonl, OUT/tuned_estimates.json)")
    p.add_argument("--write-package-data", action="store_true",
                   help="with --retune, from a source checkout: also write the table into "
                   "the package (nfdi/study/tuned_gains.json), as the presets read it")
    p.add_argument("--no-resume", action="store_true", help="re-run runs already in OUT/runs")
    p.add_argument("--no-timing", action="store_true", help="skip the step-time pass")
    p.add_argument("--no-figures", action="store_true", help="report.html without plots")
    p.add_argument("--snapshots", action="store_true",
                   help="also write 3-D snapshots (DNF and the best baseline per arm)")
    p.add_argument("--report-only", action="store_true",
                   help="only rebuild the outputs from the runs already in OUT/runs (or, "
                   "where there are none, from OUT/runs.csv[.gz]: tables without the "
                   "over-time figures)")
    p.set_defaults(func=run)


def _executor(args: argparse.Namespace) -> Any:
    if args.scheduler is None:
        return None
    from distributed import Client

    return Client(args.scheduler).get_executor()


def plan_of(args: argparse.Namespace) -> list[Any]:
    """The suite's runs (:func:`nfdi.bench.suite.plan`) for the parsed arguments: the named
    controllers with their variants unless ``--no-variants``."""
    from nfdi import bench

    return bench.plan(args.arms, args.controllers, args.scenarios, args.seeds, tier=args.tier,
                      duration=args.duration, variants=not args.no_variants)


def run(args: argparse.Namespace) -> int:
    """Plan, run (or resume), then write the leaderboard and report."""
    from nfdi import bench

    out = Path(args.out)
    if args.retune:
        return _retune(args, out)
    specs = plan_of(args)
    t0 = time.perf_counter()
    if args.report_only:
        records = bench.load_records(specs, out)
        if not records:
            records = _records_from_csv(out)
    else:
        records = bench.run_bench(specs, out, workers=args.workers, executor=_executor(args),
                                  resume=not args.no_resume)
    wall = time.perf_counter() - t0
    from_csv = args.report_only and any("trace" not in r for r in records) and \
        not (out / "runs").is_dir()
    header = _csv_header(records, out) if from_csv else _header(records, len(specs), wall,
                                                                 args)
    errors = [r for r in records if r.get("status") == "error"]
    if errors:
        header += (f"\n{len(errors)} runs errored (left out of the tables): "
                   + "; ".join(f"{r['key']}: {r.get('error', '')[:120]}" for r in errors[:5])
                   + ("; …" if len(errors) > 5 else "") + "\n")
    if not args.no_timing and not args.report_only:
        arms = sorted({s.arm for s in specs}, key=[s.arm for s in specs].index)
        ctrls = sorted({s.controller for s in specs}, key=[s.controller for s in specs].index)
        table = bench.step_times(arms, ctrls, cache=out / "models",
                                 polish=all(s.polish for s in specs))
        (out / "step_times.json").write_text(json.dumps(table, indent=1))
    if (out / "step_times.json").exists():
        table = json.loads((out / "step_times.json").read_text())
        header += ("\n## Controller step time (µs, median, single process, 1 s nominal run)\n\n"
                   + bench.step_time_markdown(table))
    from nfdi.bench.report import write_outputs

    paths = write_outputs(records, out, header=header, figures=not args.no_figures,
                          snapshots=args.snapshots)
    failed = sum(r.get("status") == "error" for r in records)
    print(f"nfdi bench: {len(records)}/{len(specs)} runs in {out}/ ({wall:.0f} s); "
          f"{failed} errors; leaderboard: {paths['leaderboard.md']}", file=sys.stderr)
    return 1 if failed else 0


def _records_from_csv(out: Path) -> list[dict[str, Any]]:
    """A committed suite's records from OUT/runs.csv(.gz) when OUT/runs has none (the tables,
    without the over-time figures: runs.csv keeps no trace)."""
    from nfdi.bench.runs_csv import read_runs_csv, runs_csv_of

    path = runs_csv_of(out)
    if path is None:
        return []
    print(f"nfdi bench: no runs in {out}/runs; rebuilding from {path}", file=sys.stderr)
    return read_runs_csv(path)


def _csv_header(records: list[dict[str, Any]], out: Path) -> str:
    """The header of tables rebuilt from OUT/runs.csv(.gz): what they come from (the suite's
    own command, wall time and commit are not in runs.csv: OUT/README.md says them)."""
    work = sum(r.get("wall_time") or 0.0 for r in records)
    per_run = work / max(len(records), 1)
    return (f"Tables rebuilt from this folder's runs.csv.gz ({len(records)} runs; sum of "
            f"per-run wall times {work:.0f} s, {per_run:.2f} s per run per worker) by `nfdi "
            "bench --report-only`; the suite's command, wall time and commit are in the "
            "folder's README.md." + _run_line(out / "leaderboard.md") + "\n")


def _run_line(previous: Path) -> str:
    """The "Runs: …" line of the suite's own leaderboard.md, quoted (or nothing)."""
    import re

    try:
        found = re.search(r"(?m)(Runs: \d+ of .*)$", previous.read_text())
    except OSError:
        return ""
    return " The suite's own record: " + found.group(1) if found else ""


def _header(records: list[dict[str, Any]], planned: int, wall: float,
            args: argparse.Namespace) -> str:
    done = len(records)
    work = sum(r.get("wall_time", 0.0) for r in records)
    times = sorted((Path(args.out) / "runs" / f"{r['key']}.json").stat().st_mtime
                   for r in records if (Path(args.out) / "runs" / f"{r['key']}.json").exists())
    span = (times[-1] - times[0]) if len(times) > 1 else wall
    per_run = work / max(done, 1)
    estimate = ", ".join(f"{planned * per_run / w / 60:.0f} min on {w}" for w in (2, 8, 32))
    return (f"Runs: {done} of {planned} planned (tier {args.tier}); first to last finished run "
            f"{span:.0f} s of wall clock. Sum of per-run wall times {work:.0f} s, "
            f"{per_run:.2f} s per run per worker ({done / max(work, 1e-9):.3f} runs/s per "
            f"worker); at that cost the plan takes about {estimate} workers (e.g. a Dask "
            f"cluster, `--scheduler`).\n")


def _retune(args: argparse.Namespace, out: Path) -> int:
    from nfdi import bench
    from nfdi.bench import tuning
    from nfdi.errors import ConfigError
    from nfdi.study import tuned_table

    package = tuning.source_checkout()
    if args.write_package_data and package is None:
        raise ConfigError("--write-package-data writes nfdi/study/tuned_gains.json of a source "
                          "checkout; this nfdi is installed (not run from a git checkout): "
                          "run it from a clone, or copy OUT/tuned_gains.json by hand")
    arms = args.arms or list(bench.ARMS)
    requested = args.controllers or tuning.TUNED_CONTROLLERS
    ctrls = [c for c in requested if c in tuning.TUNED_CONTROLLERS]
    estimated = [c for c in requested if c.endswith("+obs")]
    written: list[Path] = []
    results: list[dict[str, Any]] = []
    if ctrls:
        results += _retune_table(args, out, arms, ctrls, package, tuning.tune, "tuning.jsonl",
                                 tuned_table.PACKAGE_FILE, written)
    if estimated:
        from nfdi.bench.estimate_tuning import tune_estimates
        from nfdi.study.velocity_estimates import ESTIMATES_FILE

        results += _retune_table(args, out, arms, estimated, package, tune_estimates,
                                 "tuning_estimates.jsonl", ESTIMATES_FILE, written)
    for rec in results:
        score = "—" if rec["score"] is None else f"{rec['score']:.3g}"
        verdict = "meets" if rec["meets"] else "DOES NOT MEET"
        print(f"{rec['arm']:>10} {rec['controller']:>14}: s = {rec['scale']:<6g} "
              f"score {score} rad, {verdict} the criterion")
    print(f"nfdi bench --retune: {len(results)} searches; the tuned tables with them: "
          f"{', '.join(map(str, written))}", file=sys.stderr)
    return 0


def _retune_table(args: argparse.Namespace, out: Path, arms: list[str], ctrls: list[str],
                  package: Path | None, search: Any, log: str, table_file: str,
                  written: list[Path]) -> list[dict[str, Any]]:
    """One search (gains or velocity-estimate bandwidths) and its table, merged into the
    shipped one; appends the files written to ``written``."""
    from nfdi.bench import tuning
    from nfdi.study import tuned_table

    if out.joinpath(log).exists():
        out.joinpath(log).unlink()
    results = search(arms, ctrls, executor=_executor(args), out=out)
    source = tuning.search_source(_retune_command(args, arms, ctrls))
    shipped = Path(__file__).resolve().parents[1] / "study" / table_file
    text = tuned_table.dumps(tuned_table.merge(tuned_table.load(shipped),
                                               tuning.tuned_entries(results), source))
    (out / table_file).write_text(text, encoding="utf-8")
    written.append(out / table_file)
    if args.write_package_data:
        written.append(package / "nfdi" / "study" / table_file)
        written[-1].write_text(text, encoding="utf-8")
    return results


def _retune_command(args: argparse.Namespace, arms: list[str], ctrls: list[str]) -> str:
    """The command line of this search, as the table records it."""
    return " ".join(["nfdi bench --retune", "--arms", *arms, "--controllers", *ctrls])
