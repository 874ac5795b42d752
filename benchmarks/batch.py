"""Batched Monte Carlo: runs/s of ``simulate_many`` beside the one-at-a-time loop of ``simulate``.

    OMP_NUM_THREADS=1 python benchmarks/batch.py [--quick] [--repeats R] [--out FILE]
        [--controller-order]

For K = 1, 16, 64 runs of DNF with K different prior seeds (``ArmSetup.controller("dnf",
seed=s)``) on

* the paper's experiment 1 (``ArmSetup.paper()``, δ = 20 ms, RK4 at 1 ms), shortened to the
  first 30 s (the disturbance at [20, 25) s included; ``--quick``: 5 s), and
* Panda-7 (``ArmSetup("panda")``: the sine reference, δ = 5 ms, RK4 at 1 ms), 2 s
  (``--quick``: 0.5 s),

it times K separate ``simulate`` calls and one ``simulate_many`` call side by side in one
process on one core (``OMP_NUM_THREADS=1``, ``num_threads=1`` for ``abaInParallel``), the two
in alternating order over the repeats, each on fresh controllers (built outside the timing),
and reports runs/s (K / the best wall time of the repeats), the speed-up, CPU times beside
wall times, where the time goes (the controllers' ``step`` from the Results' ``step_time``;
the plant: time inside ``PinocchioPlant.advance`` / ``BatchedRK4.advance``; the rest: the
loop's own work — measuring, saturation, recording, diagnostics), and the agreement of the two
(max |Δq| over the K runs and how many are within 1e-9; the largest relative difference of
any metric but the step times), whether ``simulate`` on a ``WorldConventionPlant`` (the ABA in
the WORLD convention ``abaInParallel`` uses) gives the batch's runs bit for bit, and, as the
closed loops' own conditioning, how far runs from x(0) + 1e-13 (joint 1) drift from the loop's.
Writes ``benchmarks/results/batch.json``.

``--controller-order`` measures instead the DNF step alone on Panda (100 steps from the
reference's states) for K = 1, 4, 16, 64 controllers stepped in lock-step (each once per
period, as in the batch) and one after the other (each for all its steps), and writes
``benchmarks/results/batch_controller_order.json``: the cost of the lock-step order when the K
weight matrices Ŵ (200 KB each on Panda) do not fit in the cache together.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy loads its BLAS

import argparse
import json
import math
import platform
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.sim import simulate, simulate_many
from nfdi.sim.batch import BatchedRK4, WorldConventionPlant
from nfdi.sim.pinocchio_plant import PinocchioPlant
from nfdi.study import ArmSetup

RESULTS = Path(__file__).resolve().parent / "results" / "batch.json"
ORDER_RESULTS = RESULTS.with_name("batch_controller_order.json")
SIZES = (1, 16, 64)
GOAL = 2.0  # throughput at K = 64 on the paper arm, batch ÷ loop


class PlantClock:
    """Seconds spent inside the plants' ``advance`` (both kinds), by wrapping the methods."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._originals = {}

    def __enter__(self) -> PlantClock:
        for cls in (PinocchioPlant, BatchedRK4):
            original = self._originals[cls] = cls.advance

            def timed(*args: Any, _original=original, **kwargs: Any) -> Any:
                t0 = time.perf_counter()
                try:
                    return _original(*args, **kwargs)
                finally:
                    self.seconds += time.perf_counter() - t0

            cls.advance = timed
        return self

    def __exit__(self, *exc: Any) -> None:
        for cls, original in self._originals.items():
            cls.advance = original


def timed_runs(mode: str, arm: ArmSetup, scenario: Any, K: int) -> dict[str, Any]:
    """K runs by ``mode`` ("loop" or "batch") on fresh controllers: times, split, Results."""
    controllers = [arm.controller("dnf", seed=s) for s in range(K)]
    with PlantClock() as clock:
        t0, c0 = time.perf_counter(), time.process_time()
        if mode == "batch":
            results = simulate_many(arm.robot, controllers, scenario, progress=False,
                                    num_threads=1)
        else:
            results = [simulate(arm.robot, c, scenario, progress=False) for c in controllers]
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    step = float(sum(r.step_time.sum() for r in results))
    return {"wall": wall, "cpu": cpu, "controller_step": step, "plant": clock.seconds,
            "rest": wall - step - clock.seconds, "results": results,
            "status": sorted({r.meta["status"] for r in results})}


def _numbers(tree: Any, path: str = "") -> dict[str, Any]:
    if isinstance(tree, dict):
        return {k: v for key, value in tree.items() if key != "step_time"
                for k, v in _numbers(value, f"{path}.{key}").items()}
    if isinstance(tree, list):
        return {k: v for i, value in enumerate(tree)
                for k, v in _numbers(value, f"{path}[{i}]").items()}
    return {path: tree}


def agreement(batch: list[Any], loop: list[Any], arm: ArmSetup,
              scenario: Any) -> dict[str, Any]:
    """The batch against the loop: max |Δq|, how many runs are within 1e-9, the largest
    relative metric difference (step times left out); whether ``simulate`` on a
    WorldConventionPlant gives the batch's runs bit for bit; and, as the closed loops' own
    conditioning, max |Δq| between the loop's runs and runs from x(0) + 1e-13 on joint 1."""
    dq = [float(np.max(np.abs(b.q - s.q))) for b, s in zip(batch, loop, strict=True)]
    rel = 0.0
    for b, s in zip(batch, loop, strict=True):
        mine = _numbers(b.metrics(scenario).to_dict())
        theirs = _numbers(s.metrics(scenario).to_dict())
        for key, value in theirs.items():
            if isinstance(value, float) and math.isfinite(value) and abs(value) > 1e-12:
                rel = max(rel, abs(mine[key] - value) / abs(value))
    K = len(batch)
    world = [simulate(WorldConventionPlant(arm.robot), arm.controller("dnf", seed=s), scenario,
                      progress=False) for s in range(K)]
    bitwise = all(np.array_equal(b.q, w.q) and np.array_equal(b.u, w.u)
                  for b, w in zip(batch, world, strict=True))
    x0 = np.array(scenario.x0)
    x0[0] += 1e-13
    nudged = scenario.replace(x0=tuple(x0))
    cond = [float(np.max(np.abs(simulate(arm.robot, arm.controller("dnf", seed=s), nudged,
                                         progress=False).q - loop[s].q))) for s in range(K)]
    return {"max_abs_dq": max(dq), "runs_within_1e-9": sum(d <= 1e-9 for d in dq),
            "max_rel_metric": rel, "bitwise_equal_to_world_convention_simulate": bitwise,
            "x0_nudge_1e-13_max_abs_dq": max(cond),
            "x0_nudge_runs_within_1e-9": sum(d <= 1e-9 for d in cond)}


def bench_arm(label: str, arm: ArmSetup, scenario: Any, repeats: int) -> list[dict[str, Any]]:
    rows = []
    for K in SIZES:
        runs: dict[str, list[dict[str, Any]]] = {"loop": [], "batch": []}
        for r in range(repeats):
            for mode in (("loop", "batch") if r % 2 == 0 else ("batch", "loop")):
                runs[mode].append(timed_runs(mode, arm, scenario, K))
        best = {m: min(v, key=lambda x: x["wall"]) for m, v in runs.items()}
        agree = agreement(best["batch"]["results"], best["loop"]["results"], arm, scenario)
        row = {"arm": label, "K": K, "duration": scenario.duration,
               "controller_steps": scenario.n_steps, "agreement": agree}
        for mode, rec in best.items():
            row[mode] = {
                "runs_per_s": K / rec["wall"], "runs_per_cpu_s": K / rec["cpu"],
                "wall_per_run": rec["wall"] / K, "status": rec["status"],
                "split_per_run": {key: rec[key] / K
                                  for key in ("controller_step", "plant", "rest")},
                "walls": [x["wall"] for x in runs[mode]], "cpus": [x["cpu"] for x in runs[mode]],
            }
        row["speedup"] = row["batch"]["runs_per_s"] / row["loop"]["runs_per_s"]
        row["speedup_cpu"] = row["batch"]["runs_per_cpu_s"] / row["loop"]["runs_per_cpu_s"]
        rows.append(row)
        print_row(row)
    return rows


def print_row(row: dict[str, Any]) -> None:
    lo, ba, a = row["loop"], row["batch"], row["agreement"]
    split = "  ".join(f"{m} {1e3 * x['split_per_run']['controller_step']:.1f}/"
                      f"{1e3 * x['split_per_run']['plant']:.1f}/"
                      f"{1e3 * x['split_per_run']['rest']:.1f}"
                      for m, x in (("loop", lo), ("batch", ba)))
    print(f"{row['arm']:<7} {row['K']:>3}  {lo['runs_per_s']:>9.2f}  {ba['runs_per_s']:>9.2f}  "
          f"{row['speedup']:>5.2f}x  {row['speedup_cpu']:>5.2f}x  "
          f"{a['max_abs_dq']:>8.1e} {a['runs_within_1e-9']:>3}/{row['K']:<3} "
          f"{a['max_rel_metric']:>8.1e}  {a['bitwise_equal_to_world_convention_simulate']!s:>5}"
          f"  {a['x0_nudge_1e-13_max_abs_dq']:>8.1e} {a['x0_nudge_runs_within_1e-9']:>3}/"
          f"{row['K']:<3}  {split}", flush=True)


def controller_order(arm: ArmSetup, steps: int = 100) -> list[dict[str, Any]]:
    """µs per DNF step, K controllers in lock-step and one after the other."""
    scenario = arm.scenario(steps * arm.delta)
    t = np.arange(steps + 1) * scenario.delta
    q_d, qd_d, qdd_d = scenario.reference.sample(t)
    xd = np.concatenate([q_d, qd_d], axis=1)
    x0 = np.array(scenario.x0)
    rows = []
    for K in (1, 4, 16, 64):
        times = {}
        for order in ("lock-step", "one after the other"):
            ctrls = [arm.controller("dnf", seed=s) for s in range(K)]
            for c in ctrls:
                c.reset(x0.copy(), xd[0].copy())
            pairs = ([(k, c) for k in range(steps) for c in ctrls] if order == "lock-step"
                     else [(k, c) for c in ctrls for k in range(steps)])
            t0 = time.perf_counter()
            for k, c in pairs:
                c.step(k, xd[k] + 1e-3, xd[k], xd[k + 1], qdd_d[k])
            times[order] = (time.perf_counter() - t0) / len(pairs)
        weights = getattr(ctrls[0], "_W", None)
        row = {"K": K, "us_per_step": {o: 1e6 * v for o, v in times.items()},
               "ratio": times["lock-step"] / times["one after the other"],
               "weight_bytes_each": None if weights is None else int(weights.nbytes)}
        rows.append(row)
        print(f"{K:>3}  lock-step {row['us_per_step']['lock-step']:7.1f} µs  one after the "
              f"other {row['us_per_step']['one after the other']:7.1f} µs  "
              f"ratio {row['ratio']:.2f}", flush=True)
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs, one repeat")
    parser.add_argument("--repeats", type=int, default=None, help="repeats (default 2)")
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"JSON file ({RESULTS})")
    parser.add_argument("--controller-order", action="store_true",
                        help="only the DNF step on Panda, lock-step against one at a time")
    args = parser.parse_args()
    repeats = args.repeats or (1 if args.quick else 2)
    warnings.simplefilter("ignore")  # the DNF's once-per-run box notice, K times
    if args.controller_order:
        load = os.getloadavg()[0]
        print(f"DNF step on Panda, µs per step (load {load:.2f})")
        order = {"benchmark": "batch --controller-order", "load_average_1min_start": load,
                 "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                 "rows": controller_order(ArmSetup("panda"))}
        ORDER_RESULTS.write_text(json.dumps(order, indent=2) + "\n")
        print(f"wrote {ORDER_RESULTS}")
        return 0
    paper = ArmSetup.paper()
    panda = ArmSetup("panda")
    setups = [("paper", paper, paper.scenario(5.0 if args.quick else 30.0, experiment=1)),
              ("panda", panda, panda.scenario(0.5 if args.quick else 2.0))]
    for _, arm, _ in setups:  # extraction and first-use costs outside the timing
        arm.controller("dnf", seed=0)
    report: dict[str, Any] = {
        "benchmark": "batch", "quick": args.quick, "repeats": repeats,
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"), "num_threads": 1,
        "load_average_1min_start": os.getloadavg()[0],
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "scenarios": {label: {"duration": sc.duration, "delta": sc.delta,
                              "plant_step": sc.plant_step, "name": sc.name}
                      for label, _, sc in setups},
    }
    print(f"runs/s, one core (load {report['load_average_1min_start']:.2f}); split per run in "
          "ms: controller step / plant / rest")
    print("max|dq|, ≤1e-9: batch vs loop; world: bitwise equal to simulate on "
          "WorldConventionPlant; nudge: loop vs loop from x0 + 1e-13")
    print(f"{'arm':<7} {'K':>3}  {'loop r/s':>9}  {'batch r/s':>9}  {'wall':>6}  {'cpu':>6}  "
          f"{'max|dq|':>8} {'≤1e-9':>7} {'max rel':>8}  {'world':>5}  {'nudge':>8} {'≤1e-9':>7}")
    report["rows"] = [row for label, arm, sc in setups for row in bench_arm(label, arm, sc,
                                                                             repeats)]
    paper64 = next(r for r in report["rows"] if r["arm"] == "paper" and r["K"] == 64)
    report["goal"] = {"speedup_at_64_paper": GOAL, "reached": paper64["speedup"] >= GOAL,
                      "speedup": paper64["speedup"]}
    report["load_average_1min_end"] = os.getloadavg()[0]
    report["python"] = platform.python_version()
    import pinocchio

    report["pinocchio"] = pinocchio.__version__
    print(f"paper K = 64: {paper64['speedup']:.2f}x (goal {GOAL:g}x: "
          f"{'reached' if report['goal']['reached'] else 'missed'}); load at the end "
          f"{report['load_average_1min_end']:.2f}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
