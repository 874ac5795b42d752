"""Simulation speed: the paper's experiment 1 against the cost of its forward dynamics.

    python benchmarks/simulate.py [--quick]

The plant needs 4 ``Robot.aba`` calls per RK4 step, 60 000 steps for experiment 1 (60 s at
1 ms): the floor is 4 × t_aba × 60 000. This script measures t_aba (median of tight loops,
taken between the runs) and the wall time of ``simulate`` on experiment 1 with a cheap
controller (PD + gravity) and with the DNF controller, side by side, and reports the ratio
wall / floor (target ≤ 3 with the cheap controller). The same ratios in CPU time
(``time.process_time``) are printed beside them: on a shared machine they are the steadier
figure. It also times the RK4 loop alone (no controller) and the controllers' own step time
(from the Result). Against VM noise each run also gets its own floor, from the t_aba
measured just before and after it; the median and spread (max − min) of those per-run ratios
are printed beside the pooled ratios.

The loop's own cost: per controller step, the CPU time of ``simulate`` minus that of the RK4
loop alone minus that of the controller's steps alone (the same controller stepped, outside
the loop, on the run's recorded states and references: ``step alone``) — what measuring,
checking, saturating, recording and the diagnostics cost. Measured on experiment 1 with the
DNF and on Panda-7 (``ArmSetup("panda")``, the DNF, 2 s at δ = 5 ms, RK4 at 1 ms), the
median of the repeats (each repeat gives one difference). Beside it, the steadier figure: the
same run replayed (``ReplayPlant``: the recorded states instead of the RK4, so the controller
sees the same states and the record comes out the same) minus the steps alone. Writes
``benchmarks/results/simulate.json`` (``--out``: elsewhere).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from nfdi import Robot
from nfdi.control.baselines.pd import PDGravityController
from nfdi.sim import paper_experiment, simulate
from nfdi.sim.pinocchio_plant import PinocchioPlant, rk4

RESULTS = Path(__file__).resolve().parent / "results" / "simulate.json"
TARGET = 3.0


def time_aba(robot: Robot, calls: int = 20000) -> tuple[float, float]:
    """Median (wall, CPU) seconds per ``robot.aba`` call over 5 loops of ``calls`` calls."""
    q, v, tau = np.array([1.0, 1.0]), np.array([-0.5, -2.0]), np.array([10.0, -5.0])
    aba = robot.aba
    wall, cpu = [], []
    for _ in range(5):
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(calls):
            aba(q, v, tau)
        wall.append((time.perf_counter() - t0) / calls)
        cpu.append((time.process_time() - c0) / calls)
    return statistics.median(wall), statistics.median(cpu)


def time_rk4_only(robot: Robot, steps: int) -> tuple[float, float]:
    """(wall, CPU) time of the bare RK4 loop for ``steps`` plant steps (20 per period)."""
    q, v, tau = np.array([1.0, 1.0]), np.array([-0.5, -2.0]), np.zeros(2)
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps // 20):
        q, v = rk4(robot.aba, q, v, tau, 1e-3, 20)
    return time.perf_counter() - t0, time.process_time() - c0


def make_dnf():
    """DNF controller on the paper premises with rule priors (seed 0), or None if unavailable."""
    try:
        from nfdi.control.dnf import DNFController
        from nfdi.fuzzy import extract_sector_model
    except ImportError:
        return None
    model = extract_sector_model(Robot.two_link(), delta=0.02, premises="paper")
    priors = model.rule_priors(0.5, 0)
    return lambda: DNFController(model, priors)


def time_rk4_periods(robot: Robot, x0: np.ndarray, periods: int, substeps: int,
                     h: float) -> float:
    """CPU seconds of the bare RK4 loop: ``periods`` calls of ``substeps`` steps at ``h``."""
    n = robot.n
    q, v, tau = x0[:n].copy(), x0[n:].copy(), np.zeros(n)
    c0 = time.process_time()
    for _ in range(periods):
        q, v = rk4(robot.aba, q, v, tau, h, substeps)
    return time.process_time() - c0


def time_steps_alone(controller, result) -> float:
    """CPU seconds of ``controller``'s steps alone on the recorded states and references of
    ``result`` (the reference it was given: the soft start's blend where there is one)."""
    x = np.concatenate([result.q, result.qd], axis=1)
    q_r = result.q_d if result.q_blend is None else result.q_blend
    qd_r = result.qd_d if result.qd_blend is None else result.qd_blend
    xd = np.concatenate([q_r, qd_r], axis=1)
    u, sat = result.u, result.saturated
    controller.reset(x[0].copy(), xd[0].copy())
    step, applied = controller.step, controller.notify_applied
    c0 = time.process_time()
    for k in range(u.shape[0]):
        step(k, x[k].copy(), xd[k].copy(), xd[k + 1].copy(), None)
        applied(u[k], bool(sat[k]))
    return time.process_time() - c0


class ReplayPlant(PinocchioPlant):
    """A plant that replays a finished run's states (x(k+1) at the end of period k) instead
    of integrating: ``simulate`` on it repeats that run's loop, controller and record (the
    same states reach the controller) without the RK4, so the loop's own cost is measured
    without the plant's noise."""

    def __init__(self, robot: Robot, result) -> None:
        super().__init__(robot)
        self._states = list(zip(result.q[1:], result.qd[1:], strict=True))
        self._done = 0  # plant steps so far

    def reset(self, x0: np.ndarray, scenario) -> None:
        super().reset(x0, scenario)
        self._substeps, self._done = scenario.substeps, 0

    def advance(self, tau: np.ndarray, steps: int, robot: Robot):
        self._done += steps
        if self._done % self._substeps == 0:
            self._q, self._v = self._states[self._done // self._substeps - 1]
        return self._q, self._v


def loop_rest_setups():
    """(label, plant, scenario, controller factory) of the loop-cost measurement."""
    from nfdi.study import ArmSetup

    setups = []
    dnf = make_dnf()
    if dnf is not None:
        setups.append(("two_link exp1 [dnf]", Robot.two_link(), paper_experiment(1), dnf))
    panda = ArmSetup("panda")
    panda.controller("dnf", seed=0)  # extraction outside the timing
    setups.append(("panda 2 s [dnf]", panda.robot, panda.scenario(2.0),
                   lambda: panda.controller("dnf", seed=0)))
    return setups


def time_loop_rest(label, plant, scenario, make) -> dict[str, float]:
    """One repeat: CPU seconds of simulate, the RK4 loop alone, the steps alone; the rest per
    controller step (µs)."""
    x0 = np.array(scenario.x0 if scenario.x0 is not None
                  else np.concatenate([a[0] for a in scenario.reference.sample(np.zeros(1))[:2]]))
    rk = time_rk4_periods(plant, x0, scenario.n_steps, scenario.substeps, scenario.plant_step)
    c0 = time.process_time()
    result = simulate(plant, make(), scenario, progress=False)
    sim = time.process_time() - c0
    alone = time_steps_alone(make(), result)
    replay_plant = ReplayPlant(plant, result)
    c0 = time.process_time()
    replayed = simulate(replay_plant, make(), scenario, progress=False)
    replay = time.process_time() - c0
    if not (np.array_equal(replayed.u, result.u) and np.array_equal(replayed.q, result.q)):
        raise RuntimeError(f"{label}: the replayed run differs from the run")
    steps = scenario.n_steps
    return {"simulate": sim, "rk4 loop only": rk, "step alone": alone, "replay": replay,
            "step_time_sum_wall": float(result.step_time.sum()),
            "rest_us_per_step": (sim - rk - alone) / steps * 1e6,
            "replay_rest_us_per_step": (replay - alone) / steps * 1e6,
            "rest_us_per_step_issue": (sim - rk - float(result.step_time.sum())) / steps * 1e6}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 run per controller (default 5)")
    parser.add_argument("--repeats", type=int, default=5, help="repeats (default 5)")
    parser.add_argument("--out", type=Path, default=RESULTS, help="the JSON file to write")
    args = parser.parse_args()
    repeats = 1 if args.quick else args.repeats
    plant = Robot.two_link()
    scenario = paper_experiment(1)
    plant_steps = scenario.n_steps * scenario.substeps
    controllers = {"pd-g": lambda: PDGravityController(Robot.two_link(), scenario.delta)}
    dnf = make_dnf()
    if dnf is not None:
        controllers["dnf"] = dnf

    aba_times = [time_aba(plant)]
    rk4_times: list[tuple[float, float]] = []
    runs: dict[str, list[tuple[float, float]]] = {name: [] for name in controllers}
    step_medians: dict[str, list[float]] = {name: [] for name in controllers}
    # each run's own floor: 4 · steps · the mean of the t_aba measured just before and after it
    local: dict[str, list[tuple[float, float]]] = {"rk4 loop only": []}
    local.update({f"simulate exp1 [{name}]": [] for name in controllers})

    def record(label: str, pair: tuple[float, float]) -> None:
        before = aba_times[-1]
        aba_times.append(time_aba(plant))
        after = aba_times[-1]
        local[label].append(tuple(pair[i] / (2 * (before[i] + after[i]) * plant_steps)
                                  for i in (0, 1)))

    rest_setups = loop_rest_setups()
    rest: dict[str, list[dict[str, float]]] = {setup[0]: [] for setup in rest_setups}
    for _ in range(repeats):
        for setup in rest_setups:
            rest[setup[0]].append(time_loop_rest(*setup))
        rk4_times.append(time_rk4_only(plant, plant_steps))
        record("rk4 loop only", rk4_times[-1])
        for name, make in controllers.items():
            controller = make()
            t0, c0 = time.perf_counter(), time.process_time()
            result = simulate(plant, controller, scenario, progress=False)
            runs[name].append((time.perf_counter() - t0, time.process_time() - c0))
            step_medians[name].append(float(np.median(result.step_time)))
            record(f"simulate exp1 [{name}]", runs[name][-1])

    def med(pairs: list[tuple[float, float]], i: int) -> float:
        return statistics.median(p[i] for p in pairs)

    floor = [4 * med(aba_times, i) * plant_steps for i in (0, 1)]  # wall, CPU
    rows = [("rk4 loop only", rk4_times, None)]
    rows += [(f"simulate exp1 [{name}]", runs[name], statistics.median(step_medians[name]))
             for name in controllers]
    ratio = {label: [med(pairs, i) / floor[i] for i in (0, 1)] for label, pairs, _ in rows}

    print(f"plant: two_link, experiment 1: {plant_steps} RK4 steps, {scenario.n_steps} "
          f"controller steps; repeats: {repeats}; load average {os.getloadavg()[0]:.2f}")
    print(f"Robot.aba: {med(aba_times, 0) * 1e6:.3f} µs wall, {med(aba_times, 1) * 1e6:.3f} µs "
          f"CPU (medians); floor 4·t_aba·steps = {floor[0]:.3f} s wall, {floor[1]:.3f} s CPU")
    spread = {label: [max(r[i] for r in local[label]) - min(r[i] for r in local[label])
                      for i in (0, 1)] for label in local}
    local_med = {label: [statistics.median(r[i] for r in local[label]) for i in (0, 1)]
                 for label in local}
    print(f"{'run':24s} {'wall [s]':>9s} {'÷ floor':>8s} {'CPU [s]':>8s} {'÷ floor':>8s} "
          f"{'ctrl step [µs]':>15s} {'÷ own floor':>11s} {'spread':>6s}")
    for label, pairs, step in rows:
        step_s = "" if step is None else f"{step * 1e6:.1f}"
        print(f"{label:24s} {med(pairs, 0):9.3f} {ratio[label][0]:8.2f} {med(pairs, 1):8.3f} "
              f"{ratio[label][1]:8.2f} {step_s:>15s} {local_med[label][0]:11.2f} "
              f"{spread[label][0]:6.2f}")
    print("÷ own floor: median over repeats of wall ÷ (4 · steps · t_aba measured around that "
          "run); spread: max − min of those ratios")
    pd_ratio = ratio["simulate exp1 [pd-g]"][0]
    print(f"target: wall ÷ floor ≤ {TARGET:g} with the cheap controller: "
          f"{'met' if pd_ratio <= TARGET else 'NOT met'} ({pd_ratio:.2f}; CPU-time ratio "
          f"{ratio['simulate exp1 [pd-g]'][1]:.2f})")

    print("the loop beyond the controller's step, CPU time per controller step (median of "
          f"{repeats}): simulate − RK4 loop alone − steps alone [− Σ step_time, wall]; "
          "the replayed loop (ReplayPlant: no RK4) − steps alone")
    rest_summary = {}
    for label, reps in rest.items():
        summary = {key: statistics.median(r[key] for r in reps) for key in reps[0]}
        rest_summary[label] = {**summary, "repeats": reps}
        print(f"{label:24s} simulate {summary['simulate']:.3f} s, RK4 alone "
              f"{summary['rk4 loop only']:.3f} s, steps alone {summary['step alone']:.3f} s: "
              f"rest {summary['rest_us_per_step']:.1f} µs/step "
              f"[{summary['rest_us_per_step_issue']:.1f}]; replayed loop {summary['replay']:.3f}"
              f" s: rest {summary['replay_rest_us_per_step']:.1f} µs/step")

    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({
        "benchmark": "simulate",
        "quick": args.quick,
        "repeats": repeats,
        "load_average_1min": os.getloadavg()[0],
        "plant_steps": plant_steps,
        "controller_steps": scenario.n_steps,
        "aba_seconds": {"wall": med(aba_times, 0), "cpu": med(aba_times, 1)},
        "floor_seconds": {"wall": floor[0], "cpu": floor[1]},
        "runs_seconds": {label: [{"wall": w, "cpu": c} for w, c in pairs]
                         for label, pairs, _ in rows},
        "ratio_to_floor": {label: {"wall": r[0], "cpu": r[1]} for label, r in ratio.items()},
        "ratio_to_own_floor": {label: {"wall": r[0], "cpu": r[1],
                                       "spread_wall": spread[label][0],
                                       "spread_cpu": spread[label][1],
                                       "runs": [{"wall": w, "cpu": c} for w, c in local[label]]}
                               for label, r in local_med.items()},
        "controller_step_median_seconds": {k: statistics.median(v)
                                           for k, v in step_medians.items()},
        "loop_rest_cpu": rest_summary,
        "target_ratio": TARGET,
        "target_met_wall": pd_ratio <= TARGET,
        "python": platform.python_version(),
        "numpy": np.__version__,
    }, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
