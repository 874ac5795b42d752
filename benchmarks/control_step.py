"""Time one DNF controller step (THEORY.md §4–§6) beside the robot's D + C + g evaluation.

    python benchmarks/control_step.py [--quick]

For the shipped two-link arm (paper premises, 32 product rules, δ = 20 ms) and Panda-7
(automatic premises, additive rules, δ = 5 ms): the median wall time of
``DNFController.step`` (the full law: θ(z(x)), u_Ic, u_Ia, u_p, u_n, the p/h adaptation, the
normalized learning update and the DNF state), of its θ part alone (``premise_values`` +
``firing_strengths``, owned by nfdi.fuzzy), and of ``robot.inertia + robot.coriolis +
robot.gravity`` at the same states, all measured in the same run. Writes
benchmarks/results/control_step.json.

VM noise: the three are timed interleaved (step, θ, D + C + g for each state in turn) in
several blocks, with the garbage collector paused, so a slow stretch of the machine hits all
three alike. Reported per quantity: the median over all samples, the median of the block
medians and their spread (max − min of the block medians); and the step ÷ D + C + g ratio (the
median of the per-block ratios), the steadiest figure on a shared machine.
"""

from __future__ import annotations

import argparse
import gc
import json
import platform
import time
from pathlib import Path

import numpy as np

from nfdi.control.dnf import DNFController
from nfdi.control.gains import DNFGains
from nfdi.fuzzy import extract_sector_model
from nfdi.robot import Robot

TARGETS_US = {"two_link": 25.0, "ur5": 100.0, "panda": 100.0}  # UR5: no target given; Panda's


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
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for b in range(blocks):
            i = 0
            for _ in range(repeats):
                for j in range(count):
                    for fn, fargs, out in plan:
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


def bench_robot(name: str, robot: Robot, delta: float, premises: str, states: int, blocks: int):
    """Timings (µs) for one robot: ``blocks`` interleaved passes over ``states`` states."""
    model = extract_sector_model(robot, delta=delta, premises=premises, samples=1024, seed=0)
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

    def dcg(x):
        q, v = x[:n], x[n:]
        return robot.inertia(q), robot.coriolis(q, v), robot.gravity(q)

    step_args = [(k, X[k], Xd[k], Xd[k + 1]) for k in range(states - 1)]
    x_args = [(x,) for x in X[: states - 1]]
    t = _interleaved_us({"step": ctrl.step, "theta": theta, "dcg": dcg},
                        {"step": step_args, "theta": x_args, "dcg": x_args}, blocks, 1)
    learning_on = not ctrl.diagnostics()["learning_frozen"] and gains.learning_law != "off"
    st = {key: _stats(v) for key, v in t.items()}
    ratio_blocks = np.median(t["step"], axis=1) / np.median(t["dcg"], axis=1)
    t_step, t_theta, t_dcg = st["step"]["median"], st["theta"]["median"], st["dcg"]["median"]
    return {
        "robot": name,
        "n": n,
        "structure": model.structure,
        "n_premises": model.n_premises,
        "n_rules": model.n_rules,
        "n_weights": n * ctrl.nr,
        "delta": delta,
        "learning_on": bool(learning_on),
        "dnf_step_us": t_step,
        "theta_us": t_theta,
        "dnf_step_minus_theta_us": t_step - t_theta,
        "dcg_us": t_dcg,
        "target_us": TARGETS_US[name],
        "meets_target": t_step <= TARGETS_US[name],
        "blocks": blocks,
        "samples_per_block": int(t["step"].shape[1]),
        "dnf_step_block_median_us": st["step"]["block_median"],
        "dnf_step_spread_us": st["step"]["spread"],
        "theta_block_median_us": st["theta"]["block_median"],
        "theta_spread_us": st["theta"]["spread"],
        "dcg_block_median_us": st["dcg"]["block_median"],
        "dcg_spread_us": st["dcg"]["spread"],
        "dnf_step_over_dcg": float(np.median(ratio_blocks)),
        "block_medians_us": {key: v["block_medians"] for key, v in st.items()},
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, print the table, write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer states and repeats")
    args = parser.parse_args(argv)
    states, blocks = (200, 5) if args.quick else (1000, 7)
    rows = [
        bench_robot("two_link", Robot.two_link(), 0.02, "paper", states, blocks),
        bench_robot("ur5", Robot.from_example("ur5"), 0.005, "auto", states, blocks),
        bench_robot("panda", Robot.from_example("panda"), 0.005, "auto", states, blocks),
    ]
    head = (
        f"{'robot':9s} {'n':>2s} {'struct':>8s} {'p':>3s} {'m':>4s} {'weights':>7s} "
        f"{'step µs':>8s} {'θ µs':>6s} {'step−θ':>7s} {'D+C+g µs':>9s} {'target':>7s} ok  "
        f"{'blk-med':>7s} {'spread':>6s} {'÷DCG':>5s}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r['robot']:9s} {r['n']:2d} {r['structure']:>8s} {r['n_premises']:3d} "
            f"{r['n_rules']:4d} {r['n_weights']:7d} {r['dnf_step_us']:8.1f} {r['theta_us']:6.1f} "
            f"{r['dnf_step_minus_theta_us']:7.1f} {r['dcg_us']:9.1f} {r['target_us']:7.0f} "
            f"{'yes' if r['meets_target'] else 'NO ':3s} {r['dnf_step_block_median_us']:7.1f} "
            f"{r['dnf_step_spread_us']:6.1f} {r['dnf_step_over_dcg']:5.2f}"
        )
    print("step µs, θ µs, D+C+g µs: medians over all samples (interleaved); blk-med: median of "
          "the block medians of the step; spread: max − min of those; ÷DCG: step ÷ D+C+g "
          "(median of per-block ratios)")
    out = Path(__file__).resolve().parent / "results" / "control_step.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {
        "quick": args.quick,
        "states": states,
        "repeats": blocks,  # passes over the states (one per block)
        "blocks": blocks,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
        "processor": platform.processor(),
    }
    out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
