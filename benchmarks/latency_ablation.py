"""Which part of the DNF law latency hurts, with and without the state predictor.

    python benchmarks/latency_ablation.py run --out DIR
    python benchmarks/latency_ablation.py report DIR [--json FILE]

UR5 and Panda, the suite's nominal scenario (10 s, the soft start, saturated at the URDF
efforts) with one control period of measurement latency (5 ms), seeds 0–4: the DNF as the
presets give it, without u_n (``use_un=False``), without learning (``learning_law="off"``)
and without both, each without the predictor and told the latency (``latency="scenario"``:
the predictor on the perturbed robot of its physical priors, the sector margin 2). No
setting here is chosen on these cells. Prints the bench's score (mean over joints of the
RMS error after 1 s, 95 % bootstrap interval over the seeds), failed runs and the largest
saturated share after 1 s.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

ARMS = ("ur5", "panda")
#: label → gains overrides
PARTS = {"full law": {}, "no u_n": {"use_un": False}, "no learning": {"learning_law": "off"},
         "no u_n, no learning": {"use_un": False, "learning_law": "off"}}
DURATION = 10.0


def plan(seeds: int, cache: Path) -> list[Any]:
    """The RunSpecs: arm × part × (without, with the predictor) × seed."""
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.study.runner import RunSpec

    specs = []
    for arm in ARMS:
        delta = default_delta_of(arm)
        for label, gains in PARTS.items():
            for pred in (False, True):
                name = "dnf+pred" if pred else "dnf"
                for seed in range(seeds):
                    base = BenchSpec(arm, name, "nominal", seed, delta, DURATION).run_spec(cache)
                    scenario = {**base.scenario, "measurement_latency": delta}
                    overrides = {"gains": gains} if gains else {}
                    tag = label.replace(" ", "").replace(",", "-")
                    specs.append(RunSpec(arm, name, seed=seed, scenario=scenario,
                                         overrides=overrides, arm=base.arm, plant=base.plant,
                                         labels={**base.labels, "scenario": label,
                                                 "display": name},
                                         key=f"{arm}-{tag}-{name}-s{seed}"))
    return specs


def run(args: argparse.Namespace) -> int:
    """Run the plan into --out (resumable)."""
    from nfdi.bench.runs import bench_record, prepare_models, run_metrics
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.study.runner import default_executor, run_many

    out = Path(args.out)
    specs = plan(args.seeds, out / "models")
    pool = default_executor(args.workers)
    try:
        prepare_models([BenchSpec(a, "dnf", "nominal", 0, default_delta_of(a)) for a in ARMS],
                       out / "models", pool)
        records = run_many(specs, executor=pool, out=out, summarize=run_metrics,
                           desc="latency ablation")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    rows = [bench_record(r) for r in records]
    (out / "records.json").write_text(json.dumps(rows, default=str))
    return 1 if any(r.get("status") == "error" for r in records) else 0


def report(args: argparse.Namespace) -> int:
    """The table: per arm and part, the DNF without and with the predictor."""
    from nfdi.bench.leaderboard import cells_of

    rows = json.loads((Path(args.folder) / "records.json").read_text())
    cells = {(c.arm, c.scenario, c.controller): c for c in cells_of(rows)}
    out: dict[str, Any] = {}
    print("| arm | part of the law | DNF, no predictor | sat. | DNF+pred | sat. |")
    print("|---|---|---|---:|---|---:|")
    for arm in ARMS:
        for label in PARTS:
            pair = [cells.get((arm, label, n)) for n in ("dnf", "dnf+pred")]
            texts = [("—", "—") if c is None else (
                c.score_text(), "—" if c.max_saturation is None
                else f"{100 * c.max_saturation:.0f} %") for c in pair]
            print(f"| {arm} | {label} | {texts[0][0]} | {texts[0][1]} | {texts[1][0]} | "
                  f"{texts[1][1]} |")
            out.setdefault(arm, {})[label] = {
                n: None if c is None else {"score": c.score.to_dict(), "failed": c.failed,
                                           "max_saturation": c.max_saturation}
                for n, c in zip(("dnf", "dnf+pred"), pair, strict=True)}
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1, default=str))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the plan into --out")
    r.add_argument("--out", required=True)
    r.add_argument("--seeds", type=int, default=5)
    r.add_argument("--workers", type=int, default=2)
    p = sub.add_parser("report", help="the table of a folder")
    p.add_argument("folder")
    p.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    return run(args) if args.command == "run" else report(args)


if __name__ == "__main__":
    sys.exit(main())
