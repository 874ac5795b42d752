"""Parity of nfdi's C++ DNF step with the Python law, over the issue's whole matrix.

    python benchmarks/cpp_parity.py [--quick] [--seeds 0 1 2 3 4]

two_link: the paper's experiment 1, 20 s; ur5 and panda: the suite's nominal,
initial-error and encoder runs (2¹⁶ counts/rev, velocity by difference: the DNF runs its
velocity estimate, theory.md §9.9, and the C library its port) and the latency-2ms and
latency-5ms runs of ``dnf+pred`` (the measurement 2 or 5 ms old, δ = 5 ms: the DNF told it
runs its latency predictor on the perturbed robot, theory.md §9.10, and the C library its
port), 10 s; seeds 0–4
(``--only ur5:encoder panda:encoder`` runs a part). Per run (nfdi.deploy.parity):

(a) replay — the C library and the Python DNF stepped on the Python closed loop's recorded
    x(k), x_d(k), x_d(k+1) and applied torque (with the latency predictor both are told the
    torque the C library's loop applies, so that the predictors hold the same torque history:
    ``replay_parity(shared_torque=True)``; beside it the replay on each side's own torques
    and the Python law's own drift told its own torque × (1 + 1e-14)): the worst per-step
    |Δu| / max|u|, |ΔŴ| / max|Ŵ|, |Δx̂| / (1 + |x̂|) (with the estimate |Δq̌̇| / (1 + |q̌̇|), with the
    predictor the predicted state's |Δx̌| / (1 + |x̌|), both held to the x̂ bound), the
    flag counts (sector hit, saturated, learning frozen,
    realigned) and the flags that differ (away from / near a switch);
(b) closed loop — the C library in nfdi's loop: max|Δq| against the bound
    max(1e-9 rad, 10 × the Python loop's drift from x(0) + 1e-13 on joint 1), both printed
    (with an encoder: the first step whose measurement differs between the two loops, the
    bound on |Δq| up to it, and |Δq| over the run beside the Python loop's own drift with its
    torque × (1 + 1e-14) at every step: nfdi.deploy.parity's module docstring);
(c) the Python law's own round-off floor on the same replay: its fast step (DNFController)
    against its plain form (nfdi.control.dnf_reference.ReferenceDNF), the same worst
    |Δu| / max|u| and |Δx̂| / (1 + |x̂|) — what two correct implementations of the law differ
    by on that run (the realignment after a clip, M̂⁻¹ (u − u_c), passes a torque's round-off
    into x̂, and the clipped raw-start steps compound it).

Writes benchmarks/results/cpp_parity.json (tests/deploy/test_deploy_parity.py runs a subset).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from nfdi.control.dnf_reference import ReferenceDNF
from nfdi.deploy import BuildUnavailable, CppDNFController, build_library
from nfdi.deploy.parity import (
    TOLERANCES,
    closed_loop_parity,
    loop_effort_limit,
    parity_run,
    record_run,
    replay_parity,
)
from nfdi.sim.closed_loop import blas_thread_limit

RESULTS = Path(__file__).resolve().parent / "results" / "cpp_parity.json"
MATRIX = (("two_link", "paper", 20.0), ("ur5", "nominal", 10.0), ("ur5", "initial-error", 10.0),
          ("panda", "nominal", 10.0), ("panda", "initial-error", 10.0),
          ("ur5", "encoder", 10.0), ("panda", "encoder", 10.0),
          ("ur5", "latency-2ms", 10.0), ("panda", "latency-2ms", 10.0),
          ("ur5", "latency-5ms", 10.0), ("panda", "latency-5ms", 10.0))


def controller_of(scenario: str) -> str:
    """The DNF the row runs: told the scenario's latency (``dnf+pred``) on the latency rows."""
    return "dnf+pred" if scenario.startswith("latency-") else "dnf"


def python_floor(python, run) -> tuple[float, float]:
    """(|Δu| / max|u|, |Δx̂| / (1 + |x̂|)) of the fast Python step against the plain law on
    the replay (both told the recorded applied torque; with the velocity estimate both are
    handed its [q_m; q̌̇], with the latency predictor its x̌(k), computed once)."""
    observer = getattr(python, "observer", None)
    predictor = getattr(python, "predictor", None)
    python = getattr(python, "inner", python)
    n, rp = python.n, run.replay
    blocks = python.prior_blocks
    priors = python.model.rules.with_consequents(blocks[:, :, :n], blocks[:, :, n:3 * n],
                                                 blocks[:, :, 3 * n])
    if observer is not None:
        observer.reset(rp.x[0])
    if predictor is not None:
        predictor.reset()
    python.reset(rp.x[0] if observer is None else observer.update(rp.x[0]), rp.xd[0])
    plain = ReferenceDNF(python.model, priors, python.gains, W_start=python.weights,
                         W0=python.prior_weight)
    plain.reset(rp.x[0])
    du = u_max = dx = 0.0
    with blas_thread_limit(1):
        for k in range(rp.steps):
            x = rp.x[k] if observer is None else observer.update(rp.x[k])
            x = x if predictor is None else predictor.predict(x)
            u = python.step(k, x, rp.xd[k], rp.xd1[k])
            u_plain = plain.step(x, rp.xd[k], rp.xd1[k])
            if observer is not None:
                observer.applied(rp.applied[k])
            if predictor is not None:
                predictor.record(rp.applied[k])
            du, u_max = max(du, float(np.abs(u - u_plain).max())), max(u_max,
                                                                      float(np.abs(u).max()))
            python.notify_applied(rp.applied[k], bool(run.saturated[k]))
            plain.notify_applied(rp.applied[k], bool(run.saturated[k]))
            x_hat = plain.x_hat
            dx = max(dx, float(np.max(np.abs(python.dnf_state - x_hat) / (1 + np.abs(x_hat)))))
    return du / u_max, dx


def python_torque_drift(make, run) -> float:
    """max_k |Δu(k)| / max|u| of the Python controller replayed on ``run`` told its own
    torque × (1 + 1e-14), clipped, at every step (as the C library is told its own in the
    replay on each side's own torques) against the recorded commands: the law's own
    sensitivity to a round-off change of the torque history its latency predictor holds."""
    python = make()
    rp, effort = run.replay, run.effort_limit
    python.reset(rp.x[0], rp.xd[0])
    du = 0.0
    with blas_thread_limit(1):
        for k in range(rp.steps):
            u = python.step(k, rp.x[k], rp.xd[k], rp.xd1[k])
            du = max(du, float(np.abs(u - run.commanded[k]).max()))
            nudged = u * (1.0 + 1e-14)
            told = np.minimum(np.maximum(nudged, -effort), effort)
            python.notify_applied(told, not np.array_equal(told, nudged))  # clipped or not
    return du / float(np.abs(run.commanded).max())


def one(library: Path, arm: str, scenario: str, seed: int, duration: float) -> dict:
    """Replay and closed-loop parity of one run (with the latency predictor: the replay with
    the torque history shared, and on each side's own torques beside it)."""
    name = controller_of(scenario)
    arm_setup, sc, ctrl, plant = parity_run(arm, scenario, seed, duration, name)
    run = record_run(ctrl, plant, sc)
    effort = loop_effort_limit(arm_setup.robot, sc)
    shared = name == "dnf+pred"
    own_torques = torque_drift = None
    with tempfile.TemporaryDirectory(prefix="nfdi-parity-") as tmp:
        _, _, python, _ = parity_run(arm, scenario, seed, duration, name)
        cpp = CppDNFController.from_controller(python, Path(tmp) / "a", library=library,
                                               effort_limit=effort)
        rp = replay_parity(python, cpp, run, shared_torque=shared)
        if shared:
            _, _, python, _ = parity_run(arm, scenario, seed, duration, name)
            cpp = CppDNFController.from_controller(python, Path(tmp) / "c", library=library,
                                                   effort_limit=effort)
            own_torques = replay_parity(python, cpp, run).du
            torque_drift = python_torque_drift(
                lambda: parity_run(arm, scenario, seed, duration, name)[2], run)
        _, _, python, _ = parity_run(arm, scenario, seed, duration, name)
        cpp = CppDNFController.from_controller(python, Path(tmp) / "b", library=library,
                                               effort_limit=effort)
        cl = closed_loop_parity(python, cpp, plant, sc)
    _, _, python, _ = parity_run(arm, scenario, seed, duration, name)
    floor_du, floor_dx = python_floor(python, run)
    return {"arm": arm, "scenario": scenario, "controller": name, "seed": seed,
            "duration": duration,
            "steps": rp.steps, "du": rp.du, "dW": rp.dW, "dx_hat": rp.dx_hat,
            "dv_estimate": rp.dv_estimate, "dx_predicted": rp.dx_predicted,
            "counts": rp.counts, "mismatches": rp.mismatches, "near_switch": rp.near_switch,
            "replay_exact": rp.replay_exact, "replay_ok": rp.ok, "dq": cl.dq,
            "drift": cl.drift, "torque_drift": cl.torque_drift, "bound": cl.bound,
            "first_difference": cl.first_difference, "dq_before": cl.dq_before,
            "closed_loop_ok": cl.ok,
            "python_floor_du": floor_du, "python_floor_dx_hat": floor_dx,
            "shared_torque": shared, "du_own_torques": own_torques,
            "python_torque_drift_du": torque_drift}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="seed 0 only")
    parser.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2, 3, 4])
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--only", nargs="*", default=None, metavar="ARM:SCENARIO",
                        help="run these rows of the matrix only (e.g. ur5:encoder)")
    args = parser.parse_args()
    seeds = [0] if args.quick else args.seeds
    try:
        build = build_library(jobs=2)
    except BuildUnavailable as exc:
        print(f"skipped: the C++ library cannot be built here: {exc}")
        return 0
    rows, start = [], time.perf_counter()
    print(f"{'arm':<9}{'scenario':<15}{'seed':>4}{'|Δu|':>10}{'|ΔŴ|':>10}{'|Δx̂|':>10}"
          f"{'|Δq̌̇|':>10}{'|Δx̌|':>10}{'hit':>5}{'sat':>5}{'real':>5}{'flags≠':>7}{'|Δq|':>10}{'drift':>10}"
          f"{'py |Δu|':>10}{'py |Δx̂|':>10}  ok")
    warnings.simplefilter("ignore")  # the out-of-box notices of the raw starts
    matrix = [row for row in MATRIX
              if args.only is None or f"{row[0]}:{row[1]}" in args.only]
    for arm, scenario, duration in matrix:
        for seed in seeds:
            r = one(build.library, arm, scenario, seed, duration)
            rows.append(r)
            c = r["counts"]
            bad = sum(len(v) for v in r["mismatches"].values())
            near = sum(len(v) for v in r["near_switch"].values())
            ok = "yes" if r["replay_ok"] and r["closed_loop_ok"] else "NO"
            print(f"{arm:<9}{scenario:<15}{seed:>4}{r['du']:>10.1e}{r['dW']:>10.1e}"
                  f"{r['dx_hat']:>10.1e}{r['dv_estimate']:>10.1e}{r['dx_predicted']:>10.1e}"
                  f"{c['sector_hit']:>5}{c['saturated']:>5}"
                  f"{c['realigned']:>5}{f'{bad}/{near}':>7}{r['dq']:>10.1e}"
                  f"{r['drift']:>10.1e}"
                  f"{r['python_floor_du']:>10.1e}{r['python_floor_dx_hat']:>10.1e}  {ok}",
                  flush=True)
            if r["shared_torque"]:
                print(f"{'':<28}predictor: replay with the torque history shared; on each "
                      f"side's own torques |Δu| {r['du_own_torques']:.1e}, the Python law told "
                      f"its own torque x (1 + 1e-14): |Δu| {r['python_torque_drift_du']:.1e}",
                      flush=True)
            if r["dq_before"] is not None:
                print(f"{'':<28}encoder: first differing measurement at step "
                      f"{r['first_difference']}, |Δq| up to it {r['dq_before']:.1e}; the "
                      f"Python loop's drift with its torque x (1 + 1e-14): "
                      f"{r['torque_drift']:.1e}", flush=True)
    doc = {"tolerances": TOLERANCES, "rows": rows, "library_flags": build.flags,
           "seconds": time.perf_counter() - start}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    failed = [r for r in rows if not (r["replay_ok"] and r["closed_loop_ok"])]
    print(f"{len(rows) - len(failed)} of {len(rows)} runs within the bounds; wrote {args.out}")
    for r in failed:
        print(f"  outside: {r['arm']} {r['scenario']} seed {r['seed']}: |Δu| {r['du']:.2e}, "
              f"|ΔŴ| {r['dW']:.2e}, |Δx̂| {r['dx_hat']:.2e}, |Δq| {r['dq']:.2e} (bound "
              f"{r['bound']:.1e}); the Python law's own floor there: |Δu| "
              f"{r['python_floor_du']:.2e}, |Δx̂| {r['python_floor_dx_hat']:.2e}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
