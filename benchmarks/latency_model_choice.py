"""Which model the DNF's latency predictor runs by default, chosen on the tuning scenario.

    python benchmarks/latency_model_choice.py [--arms ...] [--json FILE]

The DNF told one period of latency (``dnf`` with ``latency="scenario"``), its predictor on each
of its own models (:mod:`nfdi.study.predictors`: ``robot`` — the perturbed robot its physical
priors were fitted to —, ``rule`` — its priors —, ``rule+learned`` — priors + Ŵ), on the
tuning scenario of :mod:`nfdi.bench.tuning` (its reference, 3 s, seeds 100–101, never a test
cell), and without the predictor. Prints per arm the score (mean over seeds of the mean over
joints of the RMS error after 1 s), the saturated share after 1 s and the divergences, and the
choice: the model of lowest mean rank over the arms among those that diverge nowhere.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

ARMS = ("two_link", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100")
MODELS = ("robot", "rule", "rule+learned")


def one(arm: Any, model: str | None, seed: int) -> dict[str, Any]:
    """One tuning run of the DNF told one period of latency (model None: no predictor)."""
    from nfdi.bench.tuning import run_metrics, tuning_scenario
    from nfdi.errors import DivergenceError
    from nfdi.sim.closed_loop import simulate

    scenario = tuning_scenario(arm, seed).replace(measurement_latency=arm.delta)
    options = {} if model is None else {"latency": "scenario", "latency_model": model}
    ctrl = arm.controller("dnf", seed=seed, scenario=scenario, **options)
    try:
        result, diverged = simulate(arm.robot, ctrl, scenario, progress=False), False
    except DivergenceError as exc:
        result, diverged = exc.partial_result, True
    return run_metrics(result, diverged)


def main(argv: list[str] | None = None) -> int:
    from nfdi.bench.tuning import TUNING_SEEDS
    from nfdi.study.setup import ArmSetup

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arms", nargs="+", default=list(ARMS))
    ap.add_argument("--json", default=None)
    ap.add_argument("--cache", default=str(Path.home() / ".cache" / "nfdi-models"),
                    help="folder of the extracted sector models (shared with other runs)")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    table: dict[str, dict[str, Any]] = {}
    print("| arm | " + " | ".join(["no predictor", *MODELS]) + " |")
    print("|---" * (2 + len(MODELS)) + "|")
    for name in args.arms:
        arm = ArmSetup(name, model_cache=args.cache)
        row = {}
        for model in (None, *MODELS):
            runs = [one(arm, model, s) for s in TUNING_SEEDS]
            bad = sum(r["diverged"] for r in runs)
            score = None if bad else float(np.mean([np.mean(r["rms"]) for r in runs]))
            sat = None if bad else max(r["saturation"] for r in runs)
            row[model or "none"] = {"score": score, "diverged": bad, "saturation": sat}
        table[name] = row
        print(f"| {name} | " + " | ".join(
            f"diverged {c['diverged']}/2" if c["diverged"] else
            f"{c['score']:.3g} ({100 * c['saturation']:.0f} %)" for c in row.values()) + " |",
            flush=True)
    fine = [m for m in MODELS if all(table[a][m]["diverged"] == 0 for a in table)]
    ranks = {m: np.mean([sorted(fine, key=lambda x, a=a: table[a][x]["score"]).index(m)
                         for a in table]) for m in fine}
    choice = min(ranks, key=ranks.get) if ranks else None
    print(f"\nmean rank over the arms (no divergence anywhere): {ranks}; choice: {choice}")
    if args.json:
        Path(args.json).write_text(json.dumps({"table": table, "ranks": ranks,
                                               "choice": choice}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
