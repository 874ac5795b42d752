"""Time the shared input check of ``Controller.step`` and the baselines' whole step.

    python benchmarks/step_check.py [--quick] [--out FILE]

Every baseline controller checks its inputs x(k), x_d(k), x_d(k+1) — finite (2n,) vectors —
with ``Controller.check_step_inputs`` before its law runs (``Controller.step``). Timed, in one
interleaved loop with one BLAS thread (as ``simulate`` runs the step), on the shipped two-link
arm (δ = 20 ms) and Panda (δ = 5 ms), at the same states:

* ``check (1fc8a32)``: the check as nfdi 1fc8a32 wrote it (``np.shape`` and
  ``np.isfinite(...).all()`` on each vector), which is the entry-by-entry path of today's
  check (:data:`check_1fc8a32`);
* ``check``: ``Controller.check_step_inputs`` of the nfdi this script imports;
* each baseline's ``step`` (pd-g, ct-perturbed, dct-perturbed, slotine-li, dnn) built by the
  registry with the arm's presets.

Reported: the median per call (µs) over all samples, the median of the block medians and
their spread, and the ratio old check ÷ check (median of the per-block ratios). Run it with
another commit's nfdi (its venv's python) to compare the baselines' steps across commits.
Writes benchmarks/results/step_check.json.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

import nfdi
from nfdi.control import Controller
from nfdi.sim.closed_loop import blas_thread_limit
from nfdi.study import ArmSetup

RESULTS = Path(__file__).resolve().parent / "results" / "step_check.json"
BASELINES = ("pd-g", "ct-perturbed", "dct-perturbed", "slotine-li", "dnn")


#: ``Controller.check_step_inputs`` as nfdi 1fc8a32 wrote it (``np.shape`` and
#: ``np.isfinite(...).all()`` on each vector): today's entry-by-entry path, verbatim (at
#: 1fc8a32 itself, ``check_step_inputs``).
check_1fc8a32 = getattr(Controller, "_check_step_inputs_entrywise", Controller.check_step_inputs)


def _interleaved_us(fns: dict, states: list, blocks: int, repeats: int) -> dict:
    """Per-call times (µs) of each fn over ``states``, interleaved call by call (every other
    state in reverse order), in ``blocks`` blocks, the garbage collector paused."""
    names = list(fns)
    times = {name: np.empty((blocks, repeats * len(states))) for name in names}
    orders = (names, names[::-1])
    pc = time.perf_counter
    gc.disable()
    try:
        for b in range(blocks):
            i = 0
            for _ in range(repeats):
                for j, args in enumerate(states):
                    for name in orders[j & 1]:
                        t0 = pc()
                        fns[name](*args)
                        times[name][b, i] = pc() - t0
                    i += 1
            gc.collect()
    finally:
        gc.enable()
    return {name: 1e6 * t for name, t in times.items()}


def _stats(t: np.ndarray) -> dict:
    blk = np.median(t, axis=1)
    return {"median": float(np.median(t)), "block_median": float(np.median(blk)),
            "spread": float(blk.max() - blk.min())}


def _states(arm: ArmSetup, count: int, seed: int = 0) -> list[tuple]:
    """(k, x, x_d(k), x_d(k+1), None) near the arm's reference, as the loop hands them."""
    rng = np.random.default_rng(seed)
    scenario = arm.scenario(1.0)
    t = np.arange(count + 1) * arm.delta
    q_d, qd_d, _ = scenario.reference.sample(t)
    xd = np.concatenate([q_d, qd_d], axis=1)
    n = arm.robot.n
    out = []
    for k in range(count):
        x = xd[k] + np.concatenate([0.05 * rng.standard_normal(n), 0.2 * rng.standard_normal(n)])
        out.append((k, x, xd[k].copy(), xd[k + 1].copy(), None))
    return out


def time_arm(name: str, blocks: int, repeats: int, count: int) -> dict:
    """The table of one arm: both checks and each baseline's step, µs."""
    arm = ArmSetup.paper() if name == "two_link" else ArmSetup(name)
    states = _states(arm, count)
    controllers = {c: arm.controller(c, seed=0) for c in BASELINES}
    for ctrl in controllers.values():
        ctrl.reset(states[0][1], states[0][2])
    probe = controllers["pd-g"]
    fns = {"check (1fc8a32)": lambda k, x, a, b, q: check_1fc8a32(probe, x, a, b),
           "check": lambda k, x, a, b, q: probe.check_step_inputs(x, a, b)}
    fns.update({f"step {c}": ctrl.step for c, ctrl in controllers.items()})
    with blas_thread_limit(1):
        times = _interleaved_us(fns, states, blocks, repeats)
    old, new = times["check (1fc8a32)"], times["check"]
    ratio = float(np.median(np.median(old, axis=1) / np.median(new, axis=1)))
    return {"n": arm.robot.n, "delta": arm.delta, "us": {k: _stats(v) for k, v in times.items()},
            "check_ratio_old_over_new": ratio}


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, cwd=Path(nfdi.__file__).parent, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def main() -> int:
    """Time, print the table, write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer blocks and states")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--arms", nargs="+", default=["two_link", "panda"])
    args = parser.parse_args()
    blocks, repeats, count = (3, 3, 50) if args.quick else (7, 10, 100)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    table = {arm: time_arm(arm, blocks, repeats, count) for arm in args.arms}
    print(f"nfdi {nfdi.__version__} at {_commit()} ({Path(nfdi.__file__).parent}); load "
          f"average {load}; µs per call, median [median of {blocks} block medians ± spread]")
    for arm, row in table.items():
        print(f"\n{arm} (n = {row['n']}, δ = {row['delta']} s)")
        for name, s in row["us"].items():
            print(f"  {name:<20} {s['median']:8.2f}   [{s['block_median']:.2f} ± "
                  f"{s['spread']:.2f}]")
        print(f"  check (1fc8a32) ÷ check: {row['check_ratio_old_over_new']:.1f}")
    doc = {"command": "python benchmarks/step_check.py" + (" --quick" if args.quick else ""),
           "commit": _commit(),
           "load_average": load, "machine": platform.machine(),
           "python": platform.python_version(), "numpy": np.__version__,
           "blocks": blocks, "repeats": repeats, "states": count, "arms": table}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
