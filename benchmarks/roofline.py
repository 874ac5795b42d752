"""The DNF step's memory roofline: bytes per step per run against this machine's bandwidth.

    OMP_NUM_THREADS=1 python benchmarks/roofline.py [--out FILE]

A DNF step (docs/src/theory.md §4–§6) streams its per-run arrays once or twice: the blend
Σθ_i [M_i^0 | A_i^0 | b_i^0 ; V_i] reads the stacked priors and weights (2 n(3n+1) m doubles),
the learning update's rank-one ``dger`` reads and writes V (n(3n+1) m doubles, twice), and the
diagnostics' ‖Ŵ‖_F (recorded every step) reads V once more; the rest (the constant map L, the
vectors) is small. K runs batched into one vectorized step stream K times those bytes, so the
batched step can take no less than K × bytes ÷ bandwidth, where the bandwidth is that of the
cache level the K working sets fit in.

This script measures the bandwidth of a NumPy copy (``np.copyto``, read + write counted) at
working sets from 256 KB to 256 MB on one core, prints the DNF's bytes per step per run for the
paper's two-link arm and Panda-7 (``ArmSetup``), and for K = 1, 16, 64 the floor per run-step
(K × bytes ÷ the bandwidth at K × bytes, ÷ K) beside the unbatched step time measured here
(``DNFController.step`` on Panda's reference states). The ratio of the two bounds what a
batched step could gain. Writes ``benchmarks/results/roofline.json``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy loads its BLAS

import argparse
import json
import platform
import statistics
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.study import ArmSetup

RESULTS = Path(__file__).resolve().parent / "results" / "roofline.json"
SIZES_KB = (256, 1024, 4096, 16384, 65536, 262144)  # working set: source + destination


def copy_bandwidth(total_bytes: int, seconds: float = 0.3) -> float:
    """Bytes per second moved by ``np.copyto`` (read + write) with ``total_bytes`` in play;
    the median of 5 timings of repeated copies lasting about ``seconds`` each."""
    n = max(total_bytes // 16, 1)
    src, dst = np.random.default_rng(0).random(n), np.empty(n)
    np.copyto(dst, src)
    reps = max(int(seconds / max(n * 16 / 10e9, 1e-7)), 3)
    rates = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(reps):
            np.copyto(dst, src)
        rates.append(reps * 16 * n / (time.perf_counter() - t0))
    return statistics.median(rates)


def dnf_bytes(controller: Any) -> dict[str, int]:
    """Bytes one DNF step streams, by part (module docstring)."""
    weights = controller._W.nbytes  # V: n (3n+1) × m doubles
    return {"blend (priors + weights, read)": controller._PW.nbytes,
            "learning dger (V, read + write)": 2 * weights,
            "diagnostics ‖Ŵ‖_F (V, read)": weights,
            "linear map L (read)": controller._L.nbytes}


def step_time(arm: ArmSetup, steps: int = 200) -> float:
    """Median seconds of ``DNFController.step`` on the reference's states (one controller)."""
    scenario = arm.scenario(steps * arm.delta)
    t = np.arange(steps + 1) * scenario.delta
    q_d, qd_d, _ = scenario.reference.sample(t)
    xd = np.concatenate([q_d, qd_d], axis=1)
    ctrl = arm.controller("dnf", seed=0)
    ctrl.reset(xd[0] + 1e-3, xd[0].copy())
    times = []
    for k in range(steps):
        x = xd[k] + 1e-3
        t0 = time.perf_counter()
        ctrl.step(k, x, xd[k], xd[k + 1])
        times.append(time.perf_counter() - t0)
    return statistics.median(times[steps // 4:])


def bandwidth_at(table: list[tuple[int, float]], nbytes: float) -> float:
    """The measured bandwidth of the smallest working set ≥ nbytes (the largest if none)."""
    for size, rate in table:
        if size >= nbytes:
            return rate
    return table[-1][1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"JSON file ({RESULTS})")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    load = os.getloadavg()[0]
    table = [(kb * 1024, copy_bandwidth(kb * 1024)) for kb in SIZES_KB]
    print(f"np.copyto bandwidth, one core (load {load:.2f}):")
    for size, rate in table:
        print(f"  {size / 2**20:8.2f} MiB in play: {rate / 1e9:6.2f} GB/s")
    report: dict[str, Any] = {
        "benchmark": "roofline", "load_average_1min_start": load,
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "copy_bandwidth_bytes_per_s": {str(size): rate for size, rate in table}, "arms": {}}
    for label, arm in (("paper", ArmSetup.paper()), ("panda", ArmSetup("panda"))):
        parts = dnf_bytes(arm.controller("dnf", seed=0))
        per_run = sum(parts.values())
        measured = step_time(arm)
        print(f"{label}: {per_run / 1024:.0f} KiB per step per run "
              f"({', '.join(f'{k} {v / 1024:.0f}' for k, v in parts.items())}); "
              f"unbatched step {measured * 1e6:.1f} µs")
        rows = []
        for K in (1, 16, 64):
            rate = bandwidth_at(table, K * per_run)
            floor = per_run / rate  # per run-step: K × bytes ÷ bandwidth ÷ K
            rows.append({"K": K, "bytes_per_batched_step": K * per_run,
                         "bandwidth_bytes_per_s": rate, "floor_seconds_per_run_step": floor,
                         "ceiling_speedup_over_unbatched_step": measured / floor})
            print(f"  K = {K:>2}: {K * per_run / 2**20:7.2f} MiB per batched step at "
                  f"{rate / 1e9:5.2f} GB/s: ≥ {floor * 1e6:6.1f} µs per run-step "
                  f"(unbatched step ÷ floor = {measured / floor:5.2f})")
        report["arms"][label] = {"bytes_per_step_per_run": parts, "total": per_run,
                                 "unbatched_step_seconds": measured, "rows": rows}
    report["load_average_1min_end"] = os.getloadavg()[0]
    report["python"], report["numpy"] = platform.python_version(), np.__version__
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
