"""Why the DNF amplifies a differenced velocity, and what each part of the fix is worth.

    python benchmarks/encoder_ablation.py [--quick]

Part 1 (docs/src/theory.md §9.8): UR5, δ = 5 ms, seed 0, 10 s, the suite's nominal scenario
(its test reference, 0.1 rad initial error, saturated), the DNF with its tuned gains, sensed by
an encoder of 2¹⁶ counts/rev with the velocity differenced over δ (``Scenario.encoder``); one
part of the law off at a time, the sector margin c (``alpha_M_margin``), the velocity
estimate (theory.md §9.9, its bandwidth the tuned one), a 50 Hz low-pass on the differenced
velocity instead; the ideal sensor for reference. Score: the bench's (mean over joints of the
RMS error after 1 s, rad), % of saturated steps after 1 s, mean torque total variation
Σ_l |Δu_l| / δ (N·m/s).
Part 2 (the linear reading): per joint of UR5 at the reference's centre, the one-step
inversion's velocity-loop gain 1 − r_l + λ_l δ and what u_n adds inside its sector,
2 r_l g² / (c α_M (p + g)²) · δ (D⁻¹)_ll, for c = 1 and 2.
Part 3: the margin c = 1 against c = 2 with the estimate on the *tuning* scenario (seeds
100–101, T = 3 s, 2¹⁶ counts/rev) of every suite arm — where c was checked, never a test
cell. Writes ``benchmarks/results/encoder_ablation.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ENCODER = {"counts_per_rev": 2.0**16, "velocity": "difference"}
#: (label, sensor, controller, DNFGains overrides, velocity_estimate)
VARIANTS: tuple[tuple[str, dict | None, str, dict, object], ...] = (
    ("ideal sensor: the paper's law", None, "dnf", {}, None),
    ("encoder: the paper's law", ENCODER, "dnf-raw", {}, None),
    ("encoder: u_n off", ENCODER, "dnf-raw", {"use_un": False}, None),
    ("encoder: learning off", ENCODER, "dnf-raw", {"learning_law": "off"}, None),
    ("encoder: u_n and learning off", ENCODER, "dnf-raw",
     {"use_un": False, "learning_law": "off"}, None),
    ("encoder: r = r_0", ENCODER, "dnf-raw", {"r": "r0"}, None),
    ("encoder: margin c = 2", ENCODER, "dnf-raw", {"alpha_M_margin": 2.0}, None),
    ("encoder: margin c = 2, learning off", ENCODER, "dnf-raw",
     {"alpha_M_margin": 2.0, "learning_law": "off"}, None),
    ("encoder: margin c = 4", ENCODER, "dnf-raw", {"alpha_M_margin": 4.0}, None),
    ("encoder + 50 Hz low-pass: the paper's law", {**ENCODER, "velocity_cutoff": 50.0},
     "dnf-raw", {}, None),
    ("encoder: estimate, margin c = 1", ENCODER, "dnf", {"alpha_M_margin": 1.0}, "force"),
    ("encoder: estimate, c = 2 (dnf's default when told its encoder)", ENCODER, "dnf", {},
     "scenario"),
    ("encoder 2^12: the paper's law", {**ENCODER, "counts_per_rev": 2.0**12}, "dnf-raw", {},
     None),
    ("encoder 2^12: estimate, c = 2 (default)", {**ENCODER, "counts_per_rev": 2.0**12}, "dnf",
     {}, "scenario"),
    ("ideal sensor: estimate, c = 2 (what it costs there)", None, "dnf+obs", {}, "on"),
)


def score_of(result, delta: float) -> dict:
    """The bench's score, saturation and torque total variation after 1 s."""
    t = result.t[:-1]
    after = t >= 1.0 - 1e-9
    if not after.any():
        return {"status": "diverged", "t_diverged": float(result.t[-1])}
    e = (result.q - result.q_d)[:-1][after]
    u = result.u[after]
    return {"status": result.meta["status"], "score": float(np.mean(np.sqrt(np.mean(e * e, 0)))),
            "saturation": float(np.mean(result.saturated[after])),
            "torque_tv": float(np.mean(np.abs(np.diff(u, axis=0)).sum(axis=1)) / delta),
            "t_end": float(result.t[-1])}


def simulate_cell(arm, controller: str, scenario, seed, gains_changes: dict, estimate) -> dict:
    """One run of ``controller`` (with ``gains_changes`` on its DNFGains), scored."""
    from nfdi.errors import DivergenceError
    from nfdi.sim.closed_loop import simulate

    overrides: dict = {}
    if gains_changes:
        overrides["gains"] = dict(gains_changes)
    if estimate == "force":  # the estimate with the margin given (not the default's c = 2)
        ctrl = with_own_estimate(arm, seed, arm.controller(
            "dnf", seed=seed, scenario=scenario, velocity_estimate=None, **overrides))
    else:
        ctrl = arm.controller(controller, seed=seed, scenario=scenario, **overrides)
    try:
        result = simulate(arm.robot, ctrl, scenario, progress=False)
    except DivergenceError as exc:
        result = exc.partial_result
    return score_of(result, scenario.delta)


def with_own_estimate(arm, seed, ctrl):
    """``ctrl`` behind the estimate the registry gives the DNF (its priors' perturbed robot,
    the tuned bandwidth), whatever its margin."""
    from nfdi.control.own_model import RobotModel
    from nfdi.control.velocity_estimate import (
        VelocityEstimating,
        VelocityObserver,
        bandwidth_of_scale,
    )
    from nfdi.study.presets import arm_key
    from nfdi.study.velocity_estimates import estimate_scale

    omega = bandwidth_of_scale(estimate_scale(arm_key(arm.robot), "dnf"), arm.delta)
    own = RobotModel(arm.perturbed_robot(arm.seed if seed is None else seed))
    return VelocityEstimating(ctrl, VelocityObserver(own, omega, arm.delta))


def part1(duration: float) -> list[dict]:
    from nfdi.bench.suite import scenario_fields
    from nfdi.study.setup import ArmSetup

    arm = ArmSetup("ur5")
    rows = []
    for label, sensor, controller, changes, estimate in VARIANTS:
        fields = scenario_fields(arm.robot, "nominal", arm.delta, duration)
        scenario = arm.scenario(duration, seed=0, encoder=sensor, **fields)
        row = {"variant": label, "controller": controller, "encoder": sensor,
               "gains": changes, **simulate_cell(arm, controller, scenario, 0, changes,
                                                 estimate)}
        rows.append(row)
        print(f"  {label}: {_cell(row)}", file=sys.stderr, flush=True)
    return rows


def part2() -> list[dict]:
    """The velocity-loop gains of the linear reading, per joint of UR5 at q_c."""
    from nfdi.study.setup import ArmSetup

    arm = ArmSetup("ur5")
    ctrl = arm.controller("dnf", seed=0)
    res, g = ctrl.resolved, ctrl.gains
    lo, hi = arm.robot.position_lower, arm.robot.position_upper
    q_c = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
    d_inv = np.diag(np.linalg.inv(arm.robot.inertia(q_c)))
    p, h = g.p_start, g.h_start
    inversion = 1.0 - res.r + res.lam * res.delta
    rows = []
    for c in (1.0, 2.0):
        vsc = 2 * res.r * h**2 / (c * res.alpha_M * (p + h) ** 2) * res.delta * d_inv
        rows.append({"margin": c, "joints": list(arm.robot.joint_names),
                     "inversion": inversion.tolist(), "u_n": vsc.tolist(),
                     "sum": (inversion + vsc).tolist()})
    return rows


def part3(arms: list[str]) -> list[dict]:
    """c = 1 against c = 2 with the estimate on the tuning scenario (seeds 100–101)."""
    from nfdi.bench import tuning

    rows = []
    for name in arms:
        arm = tuning._tuning_arm(name)
        for c in (1.0, 2.0):
            cells = []
            for seed in tuning.TUNING_SEEDS:
                scenario = tuning.tuning_scenario(arm, seed).replace(encoder=ENCODER)
                cells.append(simulate_cell(arm, "dnf", scenario, seed,
                                           {"alpha_M_margin": c}, "force"))
            row = {"arm": name, "margin": c, "runs": cells}
            rows.append(row)
            print(f"  tuning {name} c = {c:g}: " + "; ".join(_cell(r) for r in cells),
                  file=sys.stderr, flush=True)
    return rows


def _cell(r: dict) -> str:
    if r.get("score") is None:
        return f"diverged at {r['t_diverged']:.2f} s"
    status = "" if r["status"] == "completed" else f", diverged at {r['t_end']:.2f} s"
    return (f"{r['score']:.3g} rad, {100 * r['saturation']:.0f} % sat., TV "
            f"{r['torque_tv']:.3g} N·m/s{status}")


def main(argv: list[str] | None = None) -> int:
    """Run the three parts; print the tables and write JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3-s runs, part 3 on ur5 only")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)  # box notices of diverging variants
    from nfdi.bench.suite import ARMS

    t0 = time.perf_counter()
    duration = 3.0 if args.quick else 10.0
    rows1 = part1(duration)
    rows2 = part2()
    rows3 = part3(["ur5"] if args.quick else list(ARMS))
    wall = time.perf_counter() - t0
    print(f"\nUR5, seed 0, {duration:g} s, nominal scenario (score: mean RMS after 1 s)\n")
    print("| variant | score [rad] | saturated | torque TV [N·m/s] |\n|---|---:|---:|---:|")
    for r in rows1:
        if r.get("score") is None:
            print(f"| {r['variant']} | diverged at {r['t_diverged']:.2f} s | | |")
            continue
        end = "" if r["status"] == "completed" else f" (diverged at {r['t_end']:.2f} s)"
        print(f"| {r['variant']} | {r['score']:.3g}{end} | {100 * r['saturation']:.0f} % | "
              f"{r['torque_tv']:.3g} |")
    print("\nvelocity-loop gains per joint (UR5 at q_c): inversion 1 − r + λδ, u_n's in-sector "
          "share 2 r g²/(c α_M (p+g)²) δ (D⁻¹)_ll\n")
    print("| gain | " + " | ".join(rows2[0]["joints"]) + " |")
    print("|---" * (1 + len(rows2[0]["joints"])) + "|")
    print("| inversion | " + " | ".join(f"{v:.2f}" for v in rows2[0]["inversion"]) + " |")
    for r in rows2:
        print(f"| u_n, c = {r['margin']:g} | " + " | ".join(f"{v:.2f}" for v in r["u_n"]) + " |")
        print(f"| sum, c = {r['margin']:g} | " + " | ".join(f"{v:.2f}" for v in r["sum"]) + " |")
    print("\nmargin c with the estimate on the tuning scenario (seeds 100, 101; 2^16 counts)\n")
    print("| arm | c = 1 | c = 2 |\n|---|---|---|")
    for name in dict.fromkeys(r["arm"] for r in rows3):
        cells = [r for r in rows3 if r["arm"] == name]
        print(f"| {name} | " + " | ".join("; ".join(_cell(x) for x in r["runs"]) for r in cells)
              + " |")
    print(f"\n{len(rows1) + 2 * len(rows3)} runs in {wall:.0f} s")
    out = Path(__file__).resolve().parent / "results" / "encoder_ablation.json"
    out.write_text(json.dumps({"quick": args.quick, "duration": duration, "wall_s": wall,
                               "ablation": rows1, "linear_reading": rows2, "margin_tuning": rows3},
                              indent=1, default=lambda v: None if isinstance(v, float)
                              and not math.isfinite(v) else v))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
