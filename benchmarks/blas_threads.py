"""BLAS threads inside the control loop: the DNF step with BLAS limited to 1 thread (nfdi's
default, ``simulate(blas_threads=1)``) against BLAS left as it is (``blas_threads=None``).

    python benchmarks/blas_threads.py [--arms two_link ur5 panda] [--duration 0.5]

Alternates the two settings per arm in one process (same load), prints the median DNF step
time of each, the ratio and the machine's load average, and writes
``benchmarks/results/blas_threads.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def median_step_us(arm, blas_threads, duration):
    from nfdi.sim.closed_loop import simulate

    scenario = arm.scenario(duration, saturate=True)
    ctrl = arm.controller("dnf", scenario=scenario)
    result = simulate(arm.robot, ctrl, scenario, progress=False, blas_threads=blas_threads)
    return float(np.median(result.step_time) * 1e6)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arms", nargs="+", default=["two_link", "ur5", "panda"])
    parser.add_argument("--duration", type=float, default=0.5)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    from threadpoolctl import threadpool_info

    from nfdi.study.setup import ArmSetup

    blas = [(i["internal_api"], i["num_threads"]) for i in threadpool_info()]
    rows = []
    print(f"BLAS: {blas}; load average {os.getloadavg()}")
    print(f"{'arm':>9} {'weights':>8} {'1 thread µs':>12} {'as is µs':>10} {'ratio':>7}")
    for name in args.arms:
        arm = ArmSetup(name)
        weights = arm.controller("dnf")._W.size
        one, free = [], []
        for _ in range(args.repeats):  # alternated: both see the same load
            one.append(median_step_us(arm, 1, args.duration))
            free.append(median_step_us(arm, None, args.duration))
        row = {"arm": name, "weights": int(weights), "one_thread_us": float(np.median(one)),
               "as_is_us": float(np.median(free))}
        row["ratio"] = row["as_is_us"] / row["one_thread_us"]
        rows.append(row)
        print(f"{name:>9} {weights:>8} {row['one_thread_us']:>12.1f} {row['as_is_us']:>10.1f} "
              f"{row['ratio']:>7.1f}")
    out = Path(__file__).resolve().parent / "results" / "blas_threads.json"
    out.write_text(json.dumps({"blas": blas, "load_average": os.getloadavg(), "rows": rows},
                              indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
