"""Step time of nfdi's C++ DNF step (nfdi/deploy/cpp) beside the Python step, on replayed
closed-loop runs.

    python benchmarks/cpp_step.py [--quick] [--steps N] [--python-steps N] [--cpu K]

Per arm — two_link (the paper's experiment 1, 20 s), ur5 and panda (the suite's nominal run,
10 s, seed 0) — a Python closed-loop run is recorded (x(k), x_d(k), x_d(k+1), the applied
torque: not random states) and the C++ benchmark program (tools/step_bench.cpp) steps the
library over it N times (10⁶ by default; the run replayed from its start, after an untimed
reset, as often as needed), pinned to one core, timing in the same loop

* empty: two clock reads with nothing between (the noise floor of every figure),
* floor: Pinocchio's crba + computeCoriolisMatrix + computeGeneralizedGravity at x(k), called
  directly in the same binary (what any controller that needs D, C, g pays),
* step: nfdi_dnf_step (then nfdi_dnf_notify_applied, untimed, with the clipped torque).

Then, pinned to the same core in this process, with one BLAS thread as nfdi's loop runs it,
the Python ``DNFController.step`` on the same replay (``--python-steps`` steps), and the raw
Python D + C + g (pinocchio's bindings) at the same states. Reported: median, p99, p99.9, max
(µs), the step ÷ floor ratios, the compile flags and the machine's load (uptime). Writes
benchmarks/results/cpp_step.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from nfdi.deploy import BuildUnavailable, build_library, write_data_directory
from nfdi.deploy.parity import loop_effort_limit, parity_run, record_run
from nfdi.deploy.replay import write_replay
from nfdi.sim.closed_loop import blas_thread_limit

RESULTS = Path(__file__).resolve().parent / "results" / "cpp_step.json"
RUNS = {"two_link": ("paper", 20.0), "ur5": ("nominal", 10.0), "panda": ("nominal", 10.0)}
PANDA_RATIO_TARGET = 3.0  # C++ step ÷ raw C++ D + C + g (median) on Panda


def _stats(t_us: np.ndarray) -> dict[str, float]:
    q = np.quantile(t_us, [0.5, 0.99, 0.999])
    return {"median_us": float(q[0]), "p99_us": float(q[1]), "p999_us": float(q[2]),
            "max_us": float(t_us.max()), "mean_us": float(t_us.mean())}


def _python_times(arm: str, scenario: str, run, steps: int) -> dict[str, dict[str, float]]:
    """The Python DNF step and raw D + C + g on the replay (µs per call)."""
    python = parity_run(arm, scenario, 0, RUNS[arm][1])[2]
    rp, effort = run.replay, run.effort_limit
    robot = python.model.robot
    model, data = robot.model, robot.model.createData()
    step_t, floor_t = np.empty(steps), np.empty(steps)
    clock = time.perf_counter_ns
    with blas_thread_limit(1):
        for i in range(steps):
            k = i % rp.steps
            if k == 0:
                python.reset(rp.x[0], rp.xd[0])
            x = rp.x[k]
            q, v = x[: robot.n], x[robot.n :]
            t0 = clock()
            pin.crba(model, data, q)
            pin.computeCoriolisMatrix(model, data, q, v)
            pin.computeGeneralizedGravity(model, data, q)
            t1 = clock()
            u = python.step(k, x, rp.xd[k], rp.xd1[k])
            t2 = clock()
            applied = np.minimum(np.maximum(u, -effort), effort)
            python.notify_applied(applied, bool((applied != u).any()))
            floor_t[i], step_t[i] = (t1 - t0) * 1e-3, (t2 - t1) * 1e-3
    return {"step": _stats(step_t), "floor": _stats(floor_t)}


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="10⁵ C++ and 2000 Python steps")
    parser.add_argument("--steps", type=int, default=1_000_000, help="C++ steps per arm")
    parser.add_argument("--python-steps", type=int, default=20_000, help="Python steps per arm")
    parser.add_argument("--cpu", type=int, default=None, help="the core to pin to")
    parser.add_argument("--arms", nargs="*", default=list(RUNS))
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    steps, py_steps = (100_000, 2000) if args.quick else (args.steps, args.python_steps)
    cpu = args.cpu if args.cpu is not None else max(os.sched_getaffinity(0))
    try:
        build = build_library(jobs=2)
    except BuildUnavailable as exc:
        print(f"skipped: the C++ library cannot be built here: {exc}")
        return 0
    os.sched_setaffinity(0, {cpu})
    rows = {}
    load_before = _uptime()
    for arm in args.arms:
        scenario, duration = RUNS[arm]
        _, sc, ctrl, plant = parity_run(arm, scenario, 0, duration)
        run = record_run(ctrl, plant, sc)
        arm_setup, _, fresh, _ = parity_run(arm, scenario, 0, duration)
        with tempfile.TemporaryDirectory(prefix="nfdi-cpp-step-") as tmp:
            write_data_directory(fresh, tmp, effort_limit=loop_effort_limit(arm_setup.robot, sc))
            write_replay(run.replay, Path(tmp) / "replay.bin")
            proc = subprocess.run(
                [str(build.programs["nfdi_dnf_step_bench"]), tmp, str(Path(tmp) / "replay.bin"),
                 str(steps)], capture_output=True, text=True, check=True,
                preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))
        cpp = json.loads(proc.stdout)
        py = _python_times(arm, scenario, run, py_steps)
        rows[arm] = {"scenario": scenario, "n": cpp["n"], "replay_steps": cpp["replay_steps"],
                     "cpp": cpp, "python": py,
                     "cpp_step_over_floor": cpp["step"]["median_us"] / cpp["floor"]["median_us"],
                     "python_over_cpp_step": py["step"]["median_us"] / cpp["step"]["median_us"]}
        c, p = cpp, py
        print(f"{arm:<9} n={cpp['n']}  C++ step {c['step']['median_us']:.2f} µs (p99 "
              f"{c['step']['p99_us']:.2f}, p99.9 {c['step']['p999_us']:.2f}, max "
              f"{c['step']['max_us']:.1f})  C++ D+C+g {c['floor']['median_us']:.2f} (p99 "
              f"{c['floor']['p99_us']:.2f})  empty {c['empty']['median_us']:.3f} (p99 "
              f"{c['empty']['p99_us']:.3f}, p99.9 {c['empty']['p999_us']:.3f}, max "
              f"{c['empty']['max_us']:.1f})  step/floor {rows[arm]['cpp_step_over_floor']:.2f}"
              f"  | Python step {p['step']['median_us']:.1f} µs (p99 {p['step']['p99_us']:.1f})"
              f"  Python D+C+g {p['floor']['median_us']:.2f}  Python/C++ "
              f"{rows[arm]['python_over_cpp_step']:.1f}×", flush=True)
    doc = {"rows": rows, "cpu": cpu, "cpp_steps": steps, "python_steps": py_steps,
           "flags": build.flags, "machine": platform.machine(), "processor": platform.processor(),
           "uptime_before": load_before, "uptime_after": _uptime(),
           "panda_ratio_target": PANDA_RATIO_TARGET}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"flags: {build.flags}; pinned to cpu {cpu}; load {load_before} → {doc['uptime_after']}")
    if "panda" in rows:
        ratio = rows["panda"]["cpp_step_over_floor"]
        print(f"panda: C++ step / C++ D+C+g = {ratio:.2f} (target ≤ {PANDA_RATIO_TARGET})")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
