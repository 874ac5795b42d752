"""Parity of nfdi's C++ DNF step with the Python law, over the issue's whole matrix.

    python benchmarks/cpp_parity.py [--quick] [--seeds 0 1 2 3 4]

two_link: the paper's experiment 1, 20 s; ur5 and panda: the suite's nominal and
initial-error runs, 10 s; seeds 0–4. Per run (nfdi.deploy.parity):

(a) replay — the C library and the Python DNF stepped on the Python closed loop's recorded
    x(k), x_d(k), x_d(k+1) and applied torque: the worst per-step |Δu| / max|u|,
    |ΔŴ| / max|Ŵ|, |Δx̂| / (1 + |x̂|), the flag counts (sector hit, saturated, learning frozen,
    realigned) and the flags that differ (away from / near a switch);
(b) closed loop — the C library in nfdi's loop: max|Δq| against the bound
    max(1e-9 rad, 10 × the Python loop's drift from x(0) + 1e-13 on joint 1), both printed.

Writes benchmarks/results/cpp_parity.json (tests/deploy/test_deploy_parity.py runs a subset).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

from deploy_runs import make_run  # benchmarks/deploy_runs.py (the script's folder is on sys.path)

from nfdi.deploy import CppDNFController, build_library
from nfdi.deploy.parity import (
    TOLERANCES,
    closed_loop_parity,
    loop_effort_limit,
    record_run,
    replay_parity,
)

RESULTS = Path(__file__).resolve().parent / "results" / "cpp_parity.json"
MATRIX = (("two_link", "paper", 20.0), ("ur5", "nominal", 10.0), ("ur5", "initial-error", 10.0),
          ("panda", "nominal", 10.0), ("panda", "initial-error", 10.0))


def one(library: Path, arm: str, scenario: str, seed: int, duration: float) -> dict:
    """Replay and closed-loop parity of one run."""
    arm_setup, sc, ctrl, plant = make_run(arm, scenario, seed, duration)
    run = record_run(ctrl, plant, sc)
    effort = loop_effort_limit(arm_setup.robot, sc)
    with tempfile.TemporaryDirectory(prefix="nfdi-parity-") as tmp:
        _, _, python, _ = make_run(arm, scenario, seed, duration)
        cpp = CppDNFController.from_controller(python, Path(tmp) / "a", library=library,
                                               effort_limit=effort)
        rp = replay_parity(python, cpp, run)
        _, _, python, _ = make_run(arm, scenario, seed, duration)
        cpp = CppDNFController.from_controller(python, Path(tmp) / "b", library=library,
                                               effort_limit=effort)
        cl = closed_loop_parity(python, cpp, plant, sc)
    return {"arm": arm, "scenario": scenario, "seed": seed, "duration": duration,
            "steps": rp.steps, "du": rp.du, "dW": rp.dW, "dx_hat": rp.dx_hat,
            "counts": rp.counts, "mismatches": rp.mismatches, "near_switch": rp.near_switch,
            "replay_exact": rp.replay_exact, "replay_ok": rp.ok, "dq": cl.dq,
            "drift": cl.drift, "bound": cl.bound, "closed_loop_ok": cl.ok}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="seed 0 only")
    parser.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2, 3, 4])
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    seeds = [0] if args.quick else args.seeds
    build = build_library(jobs=2)
    rows, start = [], time.perf_counter()
    print(f"{'arm':<9}{'scenario':<15}{'seed':>4}{'|Δu|':>10}{'|ΔŴ|':>10}{'|Δx̂|':>10}"
          f"{'hit':>5}{'sat':>5}{'real':>5}{'flags≠':>7}{'|Δq|':>10}{'drift':>10}  ok")
    warnings.simplefilter("ignore")  # the out-of-box notices of the raw starts
    for arm, scenario, duration in MATRIX:
        for seed in seeds:
            r = one(build.library, arm, scenario, seed, duration)
            rows.append(r)
            c = r["counts"]
            bad = sum(len(v) for v in r["mismatches"].values())
            near = sum(len(v) for v in r["near_switch"].values())
            ok = "yes" if r["replay_ok"] and r["closed_loop_ok"] else "NO"
            print(f"{arm:<9}{scenario:<15}{seed:>4}{r['du']:>10.1e}{r['dW']:>10.1e}"
                  f"{r['dx_hat']:>10.1e}{c['sector_hit']:>5}{c['saturated']:>5}"
                  f"{c['realigned']:>5}{f'{bad}/{near}':>7}{r['dq']:>10.1e}{r['drift']:>10.1e}"
                  f"  {ok}", flush=True)
    doc = {"tolerances": TOLERANCES, "rows": rows, "library_flags": build.flags,
           "seconds": time.perf_counter() - start}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    failed = [r for r in rows if not (r["replay_ok"] and r["closed_loop_ok"])]
    print(f"{len(rows) - len(failed)} of {len(rows)} runs within the bounds; wrote {args.out}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
