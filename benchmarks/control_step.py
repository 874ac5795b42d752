"""Time one DNF controller step (THEORY.md §4–§6) beside the robot's D + C + g evaluation.

    python benchmarks/control_step.py [--quick]

For the shipped two-link arm (paper premises, 32 product rules, δ = 20 ms) and Panda-7
(automatic premises, additive rules, δ = 5 ms): the median wall time of
``DNFController.step`` (the full law: θ(z(x)), u_Ic, u_Ia, u_p, u_n, the p/h adaptation, the
normalized learning update and the DNF state), of its θ part alone (``premise_values`` +
``firing_strengths``, owned by nfdi.fuzzy), and of ``robot.inertia + robot.coriolis +
robot.gravity`` at the same states, all measured in the same run. Writes
benchmarks/results/control_step.json.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from nfdi.control.dnf import DNFController
from nfdi.control.gains import DNFGains
from nfdi.fuzzy import extract_sector_model
from nfdi.robot import Robot

TARGETS_US = {"two_link": 25.0, "panda": 100.0}


def _median_us(fn, args_list, repeats: int) -> float:
    """Median over calls of fn(*args) in µs (each call timed on its own)."""
    times = np.empty(repeats * len(args_list))
    i = 0
    for _ in range(repeats):
        for args in args_list:
            t0 = time.perf_counter()
            fn(*args)
            times[i] = time.perf_counter() - t0
            i += 1
    return float(np.median(times) * 1e6)


def bench_robot(name: str, robot: Robot, delta: float, premises: str, states: int, repeats: int):
    """Timings (µs) for one robot."""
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
    step_args = [(k, X[k], Xd[k], Xd[k + 1]) for k in range(states - 1)]
    t_step = _median_us(ctrl.step, step_args, repeats)
    learning_on = not ctrl.diagnostics()["learning_frozen"] and gains.learning_law != "off"

    def theta(x):
        return model.rules.firing_strengths(model.premise_values(x))

    t_theta = _median_us(theta, [(x,) for x in X], repeats)
    n = robot.n

    def dcg(x):
        q, v = x[:n], x[n:]
        return robot.inertia(q), robot.coriolis(q, v), robot.gravity(q)

    t_dcg = _median_us(dcg, [(x,) for x in X], repeats)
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
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, print the table, write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer states and repeats")
    args = parser.parse_args(argv)
    states, repeats = (200, 3) if args.quick else (1000, 5)
    rows = [
        bench_robot("two_link", Robot.two_link(), 0.02, "paper", states, repeats),
        bench_robot("panda", Robot.from_example("panda"), 0.005, "auto", states, repeats),
    ]
    head = (
        f"{'robot':9s} {'n':>2s} {'struct':>8s} {'p':>3s} {'m':>4s} {'weights':>7s} "
        f"{'step µs':>8s} {'θ µs':>6s} {'step−θ':>7s} {'D+C+g µs':>9s} {'target':>7s} ok"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r['robot']:9s} {r['n']:2d} {r['structure']:>8s} {r['n_premises']:3d} "
            f"{r['n_rules']:4d} {r['n_weights']:7d} {r['dnf_step_us']:8.1f} {r['theta_us']:6.1f} "
            f"{r['dnf_step_minus_theta_us']:7.1f} {r['dcg_us']:9.1f} {r['target_us']:7.0f} "
            f"{'yes' if r['meets_target'] else 'NO'}"
        )
    out = Path(__file__).resolve().parent / "results" / "control_step.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {
        "quick": args.quick,
        "states": states,
        "repeats": repeats,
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
