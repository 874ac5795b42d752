"""A long Panda-7 run with Scenario(record_every=k): memory, time, and exact streamed metrics.

    python benchmarks/long_run.py [--duration 3600] [--every 1000] [--compare 600]
                                  [--part all|long|compare]

Panda-7 at δ = 1 ms (RK4 at 1 ms, saturated at the URDF limits), a sinusoid reference about the
middle of the joint range, x(0) 0.3 rad off it, the DNF controller with default gains and
physical priors. Three runs, each in a fresh subprocess (peak RSS = its ``ru_maxrss``):

1. ``--duration`` s recording every ``--every``-th step (metrics streamed over every step);
2. the first ``--compare`` s recorded in full (every step), metrics from the recording;
3. the same ``--compare`` s with ``record_every``, to compare its streamed metrics with 2.

``--part long`` runs 1 only, ``--part compare`` runs 2 and 3 only (so the two halves can run at
the same time on two cores); each part writes its own JSON. The ``first_40s`` window of run 1 is
compared with that of run 2 when both are at hand (the trajectories are the same up to 40 s).

Writes benchmarks/results/long_run.json (``--part all``), long_run_long.json or
long_run_compare.json.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"
OUT_NAMES = {"all": "long_run.json", "long": "long_run_long.json",
             "compare": "long_run_compare.json"}


def one(duration: float, every: int) -> dict:
    """Run Panda for ``duration`` s recording every ``every``-th step; figures as a dict."""
    import numpy as np

    from nfdi.control.dnf import DNFController
    from nfdi.control.gains import DNFGains
    from nfdi.fuzzy import extract_sector_model
    from nfdi.robot import Robot
    from nfdi.sim import Scenario, SinusoidReference, simulate
    from nfdi.sim.metrics import metrics_record

    delta = 0.001
    robot = Robot.from_example("panda")
    model = extract_sector_model(robot, delta=delta, samples=1024, seed=0, certify=False)
    mid = 0.5 * (robot.position_lower + robot.position_upper)
    ref = SinusoidReference(amplitudes=0.2 * np.ones(7), frequencies=np.linspace(0.8, 1.4, 7),
                            offsets=mid)
    qd0, vd0, _ = ref(0.0)
    ctrl = DNFController(model, model.physical_priors(0.5, seed=0), DNFGains(delta=delta))
    scenario = Scenario(duration=duration, delta=delta, plant_step=0.001, reference=ref,
                        x0=tuple(np.concatenate([qd0 + 0.3, vd0])), saturate=True,
                        record_every=every, name=f"panda-{duration:g}s-every{every}")
    t0 = time.perf_counter()
    result = simulate(robot, ctrl, scenario, progress=False)
    wall = time.perf_counter() - t0
    metrics = metrics_record(result)
    return {"duration": duration, "record_every": every, "steps": scenario.n_steps,
            "recorded_rows": result.n_steps, "wall_s": wall,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "metrics": metrics}


def _run(duration: float, every: int) -> dict:
    cmd = [sys.executable, __file__, "--one", str(duration), str(every)]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    sys.stderr.write(proc.stderr[-2000:])
    if proc.returncode:
        return {"duration": duration, "record_every": every, "error": proc.stderr[-500:]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _differences(a, b, path=""):
    """Largest relative difference of the numeric leaves of two metric dicts (step times out)."""
    if isinstance(a, dict):
        return max([_differences(a[k], b[k], f"{path}.{k}") for k in a
                    if not f"{path}.{k}".startswith(".step_time")] or [0.0])
    if isinstance(a, list):
        return max([_differences(x, y, path) for x, y in zip(a, b, strict=True)] or [0.0])
    if isinstance(a, float) and isinstance(b, float):
        return abs(a - b) / max(abs(a), 1e-300) if a != b else 0.0
    return 0.0 if a == b else float("inf")


def _print_run(r: dict) -> None:
    if "error" in r:
        print(f"{r['duration']:g} s every {r['record_every']}: FAILED {r['error']}")
        return
    m = r["metrics"]
    print(f"{r['duration']:g} s, record_every={r['record_every']}: {r['steps']} steps, "
          f"{r['recorded_rows']} rows, {r['wall_s']:.0f} s wall, peak RSS "
          f"{r['peak_rss_mb']:.0f} MB; RMS e last 10 s "
          f"{m['windows']['last_10s']['rms']}; step time median "
          f"{1e6 * m['step_time']['median']:.1f} µs, p99 "
          f"{1e6 * m['step_time']['p99']:.1f} µs")


def _first_40s_difference(long: dict | None, full: dict | None) -> float | None:
    """Largest relative difference of the first-40-s window of the long run and the full one."""
    if not long or not full or "error" in long or "error" in full:
        return None
    return _differences(long["metrics"]["windows"]["first_40s"],
                        full["metrics"]["windows"]["first_40s"])


def _load_run(path: Path, index: int) -> dict | None:
    if not path.exists():
        return None
    return json.loads(path.read_text())["runs"][index]


def main(argv: list[str] | None = None) -> int:
    """Run the chosen runs, print the figures, write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3600.0)
    parser.add_argument("--every", type=int, default=1000)
    parser.add_argument("--compare", type=float, default=600.0)
    parser.add_argument("--part", choices=sorted(OUT_NAMES), default="all")
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--one", nargs=2, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one is not None:
        print(json.dumps(one(float(args.one[0]), int(args.one[1]))))
        return 0
    out = args.out or RESULTS / OUT_NAMES[args.part]
    runs = []
    if args.part in ("all", "long"):
        runs.append(_run(args.duration, args.every))
    if args.part in ("all", "compare"):
        runs += [_run(args.compare, 1), _run(args.compare, args.every)]
    for r in runs:
        _print_run(r)
    diff = None
    if args.part != "long" and "error" not in runs[-2] and "error" not in runs[-1]:
        diff = _differences(runs[-2]["metrics"], runs[-1]["metrics"])
        print(f"streamed vs full recording, first {args.compare:g} s: largest relative "
              f"difference of any metric (step times aside) {diff:.2e}")
    long = runs[0] if args.part != "compare" else _load_run(RESULTS / OUT_NAMES["long"], 0)
    full = runs[-2] if args.part != "long" else _load_run(RESULTS / OUT_NAMES["compare"], 0)
    diff_40 = _first_40s_difference(long, full)
    if diff_40 is not None:
        print(f"first 40 s of the {long['duration']:g}-s run vs the full {full['duration']:g}-s "
              f"recording: largest relative difference {diff_40:.2e}")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({
        "benchmark": "long_run", "part": args.part, "runs": runs,
        "max_relative_difference": diff, "first_40s_long_vs_full": diff_40,
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                    "load_average": list(os.getloadavg())}}, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
