"""What a real arm's loop sees of the DNF: a 1 kHz torque callback (docs/src/real-arm.md).

    python benchmarks/real_loop.py [--arms ur5 panda] [--duration 5] [--seeds 0 1 2]

For each arm and seed, the DNF of ``ArmSetup(arm)`` on the Pinocchio plant, the README's
reference (the sine, x(0) 0.1 rad away, the URDF's effort clip), run two ways a 1 kHz
callback can call it: at δ = 1 ms with the gain rule's gains there, and at δ = 5 ms on every
5th callback with the torque held in between; each from the soft start (T_s = 0.5 s) and from
the raw start. Per run: the rule's Λ range, the score (max |e| over the last second), the
clipped steps, max |u(0)| (what the first callback asks on top of the torque held before the
start), and the torque rate a 1 kHz callback would command — max_{k≥1} |u(k) − u(k−1)| / 1 ms
over the joints (the whole step of a held torque lands in one callback) — in the first second
and after it (and the 99th percentile over the steps after it), against a 1000 N·m/s
per-joint limit (libfranka's rate limit). Then, at the arm's default δ, the stresses of
:data:`STRESSES` (a latency, a differenced encoder velocity) with what the C library runs and
what it refuses. Prints the table and writes ``benchmarks/results/real_loop.json``. No
timing: any machine load.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results" / "real_loop.json"
CALLBACK = 1e-3  # s
RATE_LIMIT = 1000.0  # N·m/s


def _run(arm, delta: float, soft: bool, duration: float, seed: int) -> dict:
    setup = arm.at_delta(delta)
    result = setup.simulate("dnf", duration=duration, seed=seed,
                            **({} if soft else {"soft_start": 0.0}))
    ctrl_lam = setup.controller("dnf", seed=seed).resolved.lam
    u = result.u
    jumps = np.abs(np.diff(u, axis=0)) / CALLBACK  # |u(k) − u(k−1)| / 1 ms, k ≥ 1
    first = result.t[1:-1] < 1.0
    e = np.abs(result.q - result.q_d)
    last = result.t >= result.t[-1] - 1.0
    return {"arm": arm.robot.name, "delta": delta, "soft_start": soft, "seed": seed,
            "status": result.meta["status"],
            "lam_min": float(ctrl_lam.min()), "lam_max": float(ctrl_lam.max()),
            "score": float(e[last].max()), "clipped": int(result.saturated.sum()),
            "steps": int(u.shape[0]), "u0": float(np.abs(u[0]).max()),
            "rate_first_s": float(jumps[first].max()),
            "rate_after": float(jumps[~first].max()) if (~first).any() else 0.0,
            "rate_after_p99": float(np.quantile(jumps[~first].max(axis=1), 0.99))}


#: (label, controller, scenario fields) of the stress part, at the arm's default δ: what the
#: C library can run (dnf, dnf-raw) beside what it refuses (the estimate, the predictor).
STRESSES = (
    ("nominal", "dnf", {}),
    ("latency 1 ms", "dnf", {"measurement_latency": 0.001}),
    ("latency 1 ms", "dnf+pred", {"measurement_latency": 0.001}),
    ("latency 1 period", "dnf", {"measurement_delay": 1}),
    ("latency 1 period", "dnf+pred", {"measurement_delay": 1}),
    ("encoder 2^16, differenced q̇", "dnf-raw", {"encoder": "2^16"}),
    ("encoder 2^16, differenced q̇", "dnf", {"encoder": "2^16"}),
)


def _stress(arm, label: str, controller: str, fields: dict, duration: float, seed: int) -> dict:
    from nfdi.sim.sensor import Encoder

    if fields.get("encoder") == "2^16":
        fields = {**fields, "encoder": Encoder(counts_per_rev=2**16)}
    result = arm.simulate(controller, duration=duration, seed=seed, **fields)
    e = np.abs(result.q - result.q_d)
    last = result.t >= result.t[-1] - 1.0
    return {"arm": arm.robot.name, "stress": label, "controller": controller, "seed": seed,
            "status": result.meta["status"],
            "score": float(e[last].max()) if result.meta["status"] == "completed" else None}


def main(argv: list[str] | None = None) -> int:
    """Run, print and write the table; returns an exit code."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arms", nargs="+", default=["ur5", "panda"])
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--no-stresses", action="store_true", help="the 1 kHz part only")
    args = ap.parse_args(argv)
    from nfdi.study.setup import ArmSetup

    rows, stresses = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in args.arms:
            arm = ArmSetup(name)
            for delta in (0.001, 0.005):
                for soft in (True, False):
                    for seed in args.seeds:
                        rows.append(_run(arm, delta, soft, args.duration, seed))
            stresses += [] if args.no_stresses else [
                _stress(arm, label, ctrl, fields, args.duration, seed)
                for label, ctrl, fields in STRESSES for seed in args.seeds]
    print(f"{'arm':>6} {'δ ms':>4} {'start':>5} {'seed':>4} {'status':>9} {'Λ rad/s':>11} "
          f"{'score rad':>9} {'clipped':>8} {'|u(0)|':>6} {'rate 1st s':>10} {'rate after':>10} "
          f"{'p99 after':>9}  (N·m/s per 1-ms callback; limit {RATE_LIMIT:g})")
    for r in rows:
        print(f"{r['arm']:>6} {r['delta'] * 1e3:>4g} {'soft' if r['soft_start'] else 'raw':>5} "
              f"{r['seed']:>4} {r['status']:>9} {r['lam_min']:>5.0f}–{r['lam_max']:<5.0f} "
              f"{r['score']:>9.2e} {r['clipped']:>8d} {r['u0']:>6.1f} {r['rate_first_s']:>10.0f} "
              f"{r['rate_after']:>10.0f} {r['rate_after_p99']:>9.0f}")
    print(f"\n{'arm':>6} {'stress':>30} {'controller':>9} {'seed':>4} {'status':>9} "
          f"{'score rad':>9}   (δ = the arm's default; C library: dnf, dnf-raw only)")
    for r in stresses:
        score = "—" if r["score"] is None else f"{r['score']:.2e}"
        print(f"{r['arm']:>6} {r['stress']:>30} {r['controller']:>9} {r['seed']:>4} "
              f"{r['status']:>9} {score:>9}")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps({"rows": rows, "stresses": stresses, "callback": CALLBACK,
                                   "limit": RATE_LIMIT,
                                   "command": "python benchmarks/real_loop.py "
                                   + " ".join(argv or sys.argv[1:])}, indent=1) + "\n")
    print(f"wrote {RESULTS}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
