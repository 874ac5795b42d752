"""Time one DNF controller step (docs/src/theory.md §4–§6) against honest floors.

    python benchmarks/control_step.py [--quick] [--robots two_link panda ...] [--out FILE]

For the shipped two-link arm (paper premises, 32 product rules, δ = 20 ms), UR5 and Panda-7
(automatic premises, δ = 5 ms) and the synthetic chains of benchmarks/chain.py with n = 8, 12,
16 joints (automatic premises, additive rules, δ = 5 ms): the median wall time of
``DNFController.step`` (the full law: θ(z(x)), u_Ic, u_Ia, u_p, u_n, the p/h adaptation, the
normalized learning update and the DNF state), of its θ part alone (``premise_values`` +
``firing_strengths``, owned by nfdi.fuzzy), and the two floors at the same states, all timed
in the same loop:

* raw D + C + g: Pinocchio's ``crba + computeCoriolisMatrix + computeGeneralizedGravity``
  called directly (and ``aba``) — what any controller that needs the dynamics terms pays;
* wrapper D + C + g: nfdi's checked ``Robot.inertia + coriolis + gravity`` (and
  ``Robot.forward_dynamics``).

Everything is timed with one BLAS thread, as ``simulate`` runs the step (``blas_threads=1``).

Reported: step ÷ raw floor, wrapper ÷ raw, the cost per weight (step ÷ n(3n+1)m) and, over
the chains, the fitted exponent of step and floor in n. Writes
benchmarks/results/control_step.json.

VM noise: everything is timed interleaved (each state in turn, through all the callables, in
reverse order on every other state so that none always runs first on cold caches) in several
blocks, with the garbage collector paused, so a slow stretch of the machine hits all
alike. Reported per quantity: the median over all samples, the median of the block medians
and their spread; ratios are the median of the per-block ratios, the steadiest figures on a
shared machine.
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
import pinocchio as pin
from chain import chain_robot  # benchmarks/chain.py (the script's folder is on sys.path)

from nfdi.control.dnf import DNFController
from nfdi.control.gains import DNFGains
from nfdi.fuzzy import extract_sector_model
from nfdi.robot import Robot
from nfdi.sim.closed_loop import blas_thread_limit

TARGETS_US = {"two_link": 25.0, "panda": 100.0}  # absolute targets of the step (µs)
RESULTS = Path(__file__).resolve().parent / "results" / "control_step.json"


def _interleaved_us(fns: dict, args: dict, blocks: int, repeats: int) -> dict:
    """Per-call times (µs) of each fn, interleaved call by call, in ``blocks`` blocks.

    ``args[name]`` is the list of argument tuples of fn ``name`` (all of the same length); a
    block runs ``repeats`` passes over them. Returns name → (blocks, samples per block) array.
    """
    names = list(fns)
    count = len(args[names[0]])
    per_block = repeats * count
    times = {name: np.empty((blocks, per_block)) for name in names}
    pc = time.perf_counter
    plan = [(fns[name], args[name], times[name]) for name in names]
    plans = (plan, plan[::-1])  # odd states in reverse order: no callable is always first
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for b in range(blocks):
            i = 0
            for _ in range(repeats):
                for j in range(count):
                    for fn, fargs, out in plans[j & 1]:
                        a = fargs[j]
                        t0 = pc()
                        fn(*a)
                        out[b, i] = pc() - t0
                    i += 1
            gc.collect()
    finally:
        if gc_was_enabled:
            gc.enable()
    return {name: 1e6 * t for name, t in times.items()}


def _stats(t: np.ndarray) -> dict:
    """Median over all samples, median of block medians, spread (max − min of block medians)."""
    blk = np.median(t, axis=1)
    return {
        "median": float(np.median(t)),
        "block_median": float(np.median(blk)),
        "spread": float(blk.max() - blk.min()),
        "block_medians": [float(v) for v in blk],
    }


def _floors(robot: Robot):
    """(raw D+C+g, wrapper D+C+g, raw ABA, wrapper ABA) callables of x = [q; q̇].

    Raw: Pinocchio's crba + computeCoriolisMatrix + computeGeneralizedGravity (and aba) on the
    robot's own model and data (the same cache lines as the wrapper's) — the floor no wrapper
    can beat. Wrapper: nfdi's
    checked public ``Robot.inertia + coriolis + gravity`` (and ``forward_dynamics``).
    """
    model, data, n = robot.model, robot.data, robot.n
    crba, cor, grav, aba = (pin.crba, pin.computeCoriolisMatrix,
                            pin.computeGeneralizedGravity, pin.aba)
    tau = np.zeros(n)

    def raw_dcg(x):
        q, v = x[:n], x[n:]
        return crba(model, data, q), cor(model, data, q, v), grav(model, data, q)

    def dcg(x):
        q, v = x[:n], x[n:]
        return robot.inertia(q), robot.coriolis(q, v), robot.gravity(q)

    def raw_aba(x):
        return aba(model, data, x[:n], x[n:], tau)

    def fd(x):
        return robot.forward_dynamics(x[:n], x[n:], tau)

    return raw_dcg, dcg, raw_aba, fd


def bench_robot(name: str, robot: Robot, delta: float, premises: str, states: int, blocks: int,
                samples: int = 1024):
    """Timings (µs) for one robot: ``blocks`` interleaved passes over ``states`` states."""
    t0 = time.perf_counter()
    model = extract_sector_model(robot, delta=delta, premises=premises, samples=samples, seed=0,
                                 certify=False)
    extraction_s = time.perf_counter() - t0
    priors = model.rule_priors(0.5, seed=0)
    gains = DNFGains(lam=10.0, r0=0.5, r="exp", alpha_M="estimate", delta=delta)
    ctrl = DNFController(model, priors, gains)
    rng = np.random.default_rng(0)
    box = model.box
    lo = np.concatenate([box.q_lower, box.v_lower])
    hi = np.concatenate([box.q_upper, box.v_upper])
    X = lo + (hi - lo) * (0.25 + 0.5 * rng.random((states, lo.size)))
    Xd = X + 0.01 * rng.standard_normal(X.shape)
    ctrl.reset(X[0], Xd[0])
    for k in range(5):  # warm-up: learning active from step 1 on
        ctrl.step(k, X[k], Xd[k], Xd[k + 1])
    n = robot.n

    def theta(x):
        return model.rules.firing_strengths(model.premise_values(x))

    raw_dcg, dcg, raw_aba, fd = _floors(robot)
    step_args = [(k, X[k], Xd[k], Xd[k + 1]) for k in range(states - 1)]
    x_args = [(x,) for x in X[: states - 1]]
    fns = {"step": ctrl.step, "theta": theta, "raw_dcg": raw_dcg, "dcg": dcg,
           "raw_aba": raw_aba, "aba": fd}
    t = _interleaved_us(fns, {key: step_args if key == "step" else x_args for key in fns},
                        blocks, 1)
    learning_on = not ctrl.diagnostics()["learning_frozen"] and gains.learning_law != "off"
    st = {key: _stats(v) for key, v in t.items()}
    blk = {key: np.median(v, axis=1) for key, v in t.items()}

    def ratio(a: str, b: str) -> float:  # median of the per-block ratios
        return float(np.median(blk[a] / blk[b]))

    med = {key: v["median"] for key, v in st.items()}
    weights = n * ctrl.nr
    return {
        "robot": name,
        "n": n,
        "structure": model.structure,
        "n_premises": model.n_premises,
        "n_rules": model.n_rules,
        "n_weights": weights,
        "delta": delta,
        "samples": samples,
        "extraction_s": extraction_s,
        "learning_on": bool(learning_on),
        "dnf_step_us": med["step"],
        "theta_us": med["theta"],
        "dnf_step_minus_theta_us": med["step"] - med["theta"],
        "raw_dcg_us": med["raw_dcg"],
        "dcg_us": med["dcg"],
        "raw_aba_us": med["raw_aba"],
        "aba_us": med["aba"],
        "target_us": TARGETS_US.get(name),
        "step_over_raw_dcg": ratio("step", "raw_dcg"),
        "dcg_over_raw_dcg": ratio("dcg", "raw_dcg"),
        "aba_over_raw_aba": ratio("aba", "raw_aba"),
        "dnf_step_over_dcg": ratio("step", "dcg"),
        "ns_per_weight": 1e3 * med["step"] / weights,
        "blocks": blocks,
        "samples_per_block": int(t["step"].shape[1]),
        "block_median_us": {key: v["block_median"] for key, v in st.items()},
        "spread_us": {key: v["spread"] for key, v in st.items()},
        "block_medians_us": {key: v["block_medians"] for key, v in st.items()},
    }


def fitted_exponent(rows: list[dict], key: str) -> float | None:
    """Slope of log(row[key]) against log(n) over the chain rows (least squares)."""
    pts = [(r["n"], r[key]) for r in rows if r["robot"].startswith("chain")]
    if len(pts) < 2:
        return None
    n, v = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(n, v, 1)[0])


ROBOTS = {  # name → (constructor, δ, premises, extraction samples)
    "two_link": (Robot.two_link, 0.02, "paper", 1024),
    "ur5": (lambda: Robot.from_example("ur5"), 0.005, "auto", 1024),
    "panda": (lambda: Robot.from_example("panda"), 0.005, "auto", 1024),
    "chain8": (lambda: chain_robot(8), 0.005, "auto", 4096),
    "chain12": (lambda: chain_robot(12), 0.005, "auto", 4096),
    "chain16": (lambda: chain_robot(16), 0.005, "auto", 4096),
}


def print_table(rows: list[dict]) -> None:
    """The table: sizes, medians (µs), ratios and the per-weight cost."""
    head = (
        f"{'robot':8s} {'n':>2s} {'struct':>8s} {'p':>4s} {'m':>4s} {'weights':>7s} "
        f"{'step µs':>8s} {'θ µs':>7s} {'raw DCG':>7s} {'DCG':>6s} {'raw aba':>7s} "
        f"{'aba':>5s} {'÷raw':>6s} {'DCG÷raw':>7s} {'aba÷raw':>7s} {'÷DCG':>5s} {'ns/w':>5s}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r['robot']:8s} {r['n']:2d} {r['structure']:>8s} {r['n_premises']:4d} "
            f"{r['n_rules']:4d} {r['n_weights']:7d} {r['dnf_step_us']:8.1f} {r['theta_us']:7.1f} "
            f"{r['raw_dcg_us']:7.2f} {r['dcg_us']:6.2f} {r['raw_aba_us']:7.2f} "
            f"{r['aba_us']:5.2f} {r['step_over_raw_dcg']:6.1f} {r['dcg_over_raw_dcg']:7.2f} "
            f"{r['aba_over_raw_aba']:7.2f} {r['dnf_step_over_dcg']:5.2f} "
            f"{r['ns_per_weight']:5.2f}"
        )
    print("µs: medians over all samples, timed interleaved in one loop; raw DCG: Pinocchio's "
          "crba + computeCoriolisMatrix + computeGeneralizedGravity; DCG: Robot.inertia + "
          "coriolis + gravity; raw aba: pin.aba; aba: Robot.forward_dynamics; ratios: medians "
          "of per-block ratios (÷raw: step ÷ raw DCG); ns/w: step ÷ number of weights")


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, print the table, write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer states and repeats")
    parser.add_argument("--robots", nargs="+", choices=list(ROBOTS), default=list(ROBOTS),
                        help="robots to time (default: all)")
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"JSON file ({RESULTS})")
    args = parser.parse_args(argv)
    states, blocks = (200, 5) if args.quick else (1000, 7)
    rows = []
    for name in args.robots:
        make, delta, premises, samples = ROBOTS[name]
        with blas_thread_limit(1):  # as simulate runs the step (its default blas_threads=1)
            rows.append(bench_robot(name, make(), delta, premises, states, blocks, samples))
    print_table(rows)
    exponents = {key: fitted_exponent(rows, key) for key in ("dnf_step_us", "raw_dcg_us")}
    if exponents["dnf_step_us"] is not None:
        print(f"chains: step ∝ n^{exponents['dnf_step_us']:.2f}, raw D+C+g ∝ "
              f"n^{exponents['raw_dcg_us']:.2f} (least squares over the chain rows)")
    meta = {
        "quick": args.quick,
        "states": states,
        "blocks": blocks,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pinocchio": pin.__version__,
        "machine": platform.machine(),
        "processor": platform.processor(),
        "cpus": os.cpu_count(),
        "load_average": list(os.getloadavg()),
        "blas_threads": 1,
        "git_commit": _git_commit(),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"meta": meta, "fitted_exponents": exponents, "rows": rows},
                                   indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


def _git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, cwd=Path(__file__).resolve().parent, check=False)
    except OSError:
        return None
    return out.stdout.strip() or None


if __name__ == "__main__":
    raise SystemExit(main())
