"""The suite's arms and controllers under loop latency: one plan, run at two commits.

    python benchmarks/loop_latency.py run --out DIR [--mode latency|delay]
    python benchmarks/loop_latency.py report BEFORE AFTER [--json FILE]

``run``: every (arm, latency, controller, seed) of the plan, 10 s, the suite's nominal
scenario (:func:`nfdi.bench.suite.scenario_fields`: the test reference, the soft start, 0.1 rad
initial error, saturated at the URDF efforts) with a measurement latency, through the study
layer's ``run_many`` (``--workers``, default 2; resumable) into ``DIR``. Latencies: ``0``,
one and two control periods (``1p``, ``2p``: 5 ms and 10 ms at δ = 5 ms, 20 ms and 40 ms on
the two-link arm at δ = 20 ms) on every arm, and ``1ms``, ``2ms`` (sub-period, at δ = 5 ms)
on UR5 and Panda. ``--mode latency`` sets ``Scenario.measurement_latency`` (this commit on);
``--mode delay`` sets ``measurement_delay`` in periods, for a commit before it (whole periods
only: the sub-period rows and the ``+pred`` controllers are skipped). The score is the
bench's (mean over joints of the RMS error after 1 s).

``run --only-new`` skips what a run without the predictor at whole periods gives at the
commit before too (the same code path: ``report`` takes those cells from BEFORE, and checks
the cells both folders hold for equality).

``report``: per latency, a table over the arms: the DNF without and with the predictor
(before / after), its ratio to its no-latency score, the best non-oracle baseline given the
same latency (each counted at the better of its rows with and without the predictor on its
own model), W/T/L of the DNF+pred against it as the suite counts it, and the saturation.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

ARMS = ("two_link", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100")
SUB_PERIOD_ARMS = ("ur5", "panda")
#: latency name → (periods, or seconds for a sub-period one)
LATENCIES = {"0": (0, None), "1p": (1, None), "2p": (2, None), "1ms": (None, 0.001),
             "2ms": (None, 0.002)}
#: the controllers under latency (X+pred: told it, the state predictor on its own model)
CONTROLLERS = ("dnf", "dnf+pred", "dnn", "ct-perturbed", "ct-perturbed+pred", "dct-perturbed",
               "dct-perturbed+pred", "pd-g", "pd-g+pred", "slotine-li", "slotine-li+pred")
#: without latency (the reference of the ratio)
NO_LATENCY_CONTROLLERS = ("dnf", "pd-g")
#: the baselines of the comparison (non-oracle), each at the better of X and X+pred
BASELINES = ("dnn", "ct-perturbed", "dct-perturbed", "pd-g", "slotine-li")
DURATION = 10.0


def plan(mode: str, arms: list[str], controllers: list[str], latencies: list[str], seeds: int,
         duration: float, cache: Path, only_new: bool = False) -> list[Any]:
    """The RunSpecs of the plan (``mode``: which Scenario field carries the latency;
    ``only_new``: at whole periods only the ``+pred`` runs, and the DNF's and PD+g's on the
    sub-period arms to check that the others are the same at both commits)."""
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.study.registry import available_controllers, is_seeded
    from nfdi.study.runner import RunSpec

    known = available_controllers()
    specs = []
    for name_l in latencies:
        periods, seconds = LATENCIES[name_l]
        if seconds is not None and mode == "delay":
            continue
        names = NO_LATENCY_CONTROLLERS if name_l == "0" else controllers
        for arm in arms:
            if seconds is not None and arm not in SUB_PERIOD_ARMS:
                continue
            delta = default_delta_of(arm)
            for name in names:
                if name not in known:
                    continue  # a commit without it
                if only_new and seconds is None and not name.endswith("+pred") and not (
                        arm in SUB_PERIOD_ARMS and name in NO_LATENCY_CONTROLLERS):
                    continue
                for seed in (range(seeds) if is_seeded(name) else [None]):
                    base = BenchSpec(arm, name, "nominal", seed, delta, duration).run_spec(cache)
                    scenario = dict(base.scenario)
                    if periods and mode == "delay":
                        scenario["measurement_delay"] = periods
                    elif periods or seconds:
                        scenario["measurement_latency"] = (periods * delta if seconds is None
                                                           else seconds)
                    s = "" if seed is None else f"-s{seed}"
                    labels = {**base.labels, "scenario": f"latency-{name_l}",
                              "latency_ms": 1e3 * (seconds if seconds is not None
                                                   else periods * delta)}
                    specs.append(RunSpec(arm, name, seed=seed, scenario=scenario, arm=base.arm,
                                         plant=base.plant, labels=labels,
                                         key=f"{arm}-L{name_l}-{name}{s}"))
    return specs


def run(args: argparse.Namespace) -> int:
    """Run the plan into --out (resumable)."""
    from nfdi.bench.runs import bench_record, prepare_models, run_metrics
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.study.runner import default_executor, run_many

    out = Path(args.out)
    cache = out / "models"
    specs = plan(args.mode, args.arms, args.controllers, args.latencies, args.seeds,
                 args.duration, cache, args.only_new)
    print(f"{len(specs)} runs ({args.mode} mode) into {out}", file=sys.stderr)
    pool = default_executor(args.workers)
    try:
        prepare_models([BenchSpec(a, "dnf", "nominal", 0, default_delta_of(a))
                        for a in args.arms], cache, pool)
        records = run_many(specs, executor=pool, out=out, summarize=run_metrics,
                           desc="loop latency")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    errors = [r for r in records if r.get("status") == "error"]
    for r in errors[:5]:
        print(f"error: {r['key']}: {str(r.get('error'))[:300]}", file=sys.stderr)
    rows = [bench_record(r) for r in records]
    (out / "records.json").write_text(json.dumps(rows, default=str))
    print(f"{len(rows)} records, {len(errors)} errors: {out / 'records.json'}", file=sys.stderr)
    return 1 if errors else 0


# ---------------------------------------------------------------------- the report
def _cells(folder: Path) -> dict[tuple[str, str, str], Any]:
    from nfdi.bench.leaderboard import cells_of

    rows = json.loads((folder / "records.json").read_text())
    return {(c.arm, c.scenario, c.controller): c for c in cells_of(rows)}


def _sat(cell: Any) -> str:
    if cell is None or cell.max_saturation is None:
        return "—"
    return f"{100 * cell.max_saturation:.0f} %"


def _text(cell: Any) -> str:
    return "—" if cell is None else cell.score_text()


def _rank(cell: Any) -> tuple[bool, float]:
    return (bool(cell.failed), cell.score.mean if cell.score.mean is not None else math.inf)


def _better(cells: dict, arm: str, scen: str, name: str) -> Any:
    """The better (completed first, then the lower mean) of ``name`` and ``name+pred``."""
    pair = [c for c in (cells.get((arm, scen, name)), cells.get((arm, scen, name + "+pred")))
            if c is not None]
    return min(pair, key=_rank) if pair else None


def _row(before: dict, after: dict, arm: str, name_l: str) -> dict[str, Any]:
    """One arm's entry of a latency's table."""
    from nfdi.bench.leaderboard import compare

    scen = f"latency-{name_l}"
    ideal = after.get((arm, "latency-0", "dnf"))
    b, raw, a = (before.get((arm, scen, "dnf")), after.get((arm, scen, "dnf")),
                 after.get((arm, scen, "dnf+pred")))
    ratio = (a.score.mean / ideal.score.mean if a and ideal and a.score.mean
             and ideal.score.mean and not a.failed else None)
    others = [c for c in (_better(after, arm, scen, n) for n in BASELINES) if c is not None]
    best = min(others, key=_rank) if others else None
    return {"ideal": ideal, "before": b, "raw": raw, "after": a, "ratio": ratio, "best": best,
            "vs_best": compare(a, best) if a and best else "—", "has": a is not None}


def report(args: argparse.Namespace) -> int:
    """Print the tables of the closing note (and --json)."""
    from nfdi.bench.suite import default_delta_of

    before, after = _cells(Path(args.before)), _cells(Path(args.after))
    # a run without the predictor at whole periods is the same at both commits (checked on
    # the cells both folders hold): the after folder may leave them to the before one
    differ = [k for k in after if k in before and after[k].score.mean != before[k].score.mean]
    shared = [k for k in after if k in before]
    after = {**before, **after}
    arms = [a for a in ARMS if any(k[0] == a for k in after)]
    out: dict[str, Any] = {}
    for name_l in [n for n in LATENCIES if n != "0"]:
        rows = {arm: _row(before, after, arm, name_l) for arm in arms}
        rows = {arm: r for arm, r in rows.items() if r["has"]}
        if not rows:
            continue
        print(f"\n### latency {name_l} (10 s, seeds 0–4)\n")
        print("| arm | L (ms) | DNF no latency | DNF before | DNF after, no predictor | "
              "DNF+pred after | sat. | DNF+pred / no latency | best other non-oracle "
              "(better of X, X+pred) | DNF+pred vs it |")
        print("|---|---:|---|---|---|---|---:|---:|---|:-:|")
        for arm, r in rows.items():
            periods, seconds = LATENCIES[name_l]
            ms = 1e3 * (seconds if seconds is not None else periods * default_delta_of(arm))
            best, ratio = r["best"], r["ratio"]
            print(f"| {arm} | {ms:g} | {_text(r['ideal'])} | {_text(r['before'])} | "
                  f"{_text(r['raw'])} ({_sat(r['raw'])}) | {_text(r['after'])} | "
                  f"{_sat(r['after'])} | "
                  f"{'—' if ratio is None else f'{ratio:.2f}'} | "
                  f"{'—' if best is None else best.controller + ' ' + _text(best)} "
                  f"({_sat(best)}) | {r['vs_best']} |")
            out.setdefault(name_l, {})[arm] = {
                "latency_ms": ms, "ratio": r["ratio"], "vs_best": r["vs_best"],
                "best": None if best is None else best.controller,
                **{k: (None if r[k] is None else {"score": r[k].score.to_dict(),
                                                  "failed": r[k].failed, "runs": r[k].runs,
                                                  "max_saturation": r[k].max_saturation})
                   for k in ("ideal", "before", "raw", "after", "best")}}
    _every(after, arms)
    print(f"\ncells in both folders: {len(shared)}; with another mean score: {differ or 'none'}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1, default=str))
    return 0


def _every(cells: dict, arms: list[str]) -> None:
    """Every controller's mean score per arm and latency (the after folder)."""
    for name_l in [n for n in LATENCIES if n != "0"]:
        present = [a for a in arms if (a, f"latency-{name_l}", "dnf+pred") in cells]
        if not present:
            continue
        print(f"\n### every controller, latency {name_l} (after; mean score, "
              "failed runs, max saturated share after 1 s)\n")
        print("| arm | " + " | ".join(CONTROLLERS) + " |")
        print("|---" * (1 + len(CONTROLLERS)) + "|")
        for arm in present:
            row = [cells.get((arm, f"latency-{name_l}", c)) for c in CONTROLLERS]
            print(f"| {arm} | " + " | ".join(_short(c) for c in row) + " |")


def _short(c: Any) -> str:
    if c is None:
        return "—"
    if c.failed:
        return f"failed {c.failed}/{c.runs}"
    text = "—" if c.score.mean is None else f"{c.score.mean:.3g}"
    return text + ("" if c.max_saturation is None or c.max_saturation < 0.005
                   else f" ({_sat(c)})")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the plan into --out")
    r.add_argument("--out", required=True)
    r.add_argument("--mode", choices=("latency", "delay"), default="latency")
    r.add_argument("--arms", nargs="+", default=list(ARMS))
    r.add_argument("--controllers", nargs="+", default=list(CONTROLLERS))
    r.add_argument("--latencies", nargs="+", default=list(LATENCIES), choices=list(LATENCIES))
    r.add_argument("--seeds", type=int, default=5)
    r.add_argument("--duration", type=float, default=DURATION)
    r.add_argument("--workers", type=int, default=2)
    r.add_argument("--only-new", action="store_true",
                   help="skip the runs that are the same at the commit before (module docstring)")
    p = sub.add_parser("report", help="the tables of two folders (before, after)")
    p.add_argument("before")
    p.add_argument("after")
    p.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return run(args) if args.command == "run" else report(args)


if __name__ == "__main__":
    sys.exit(main())
