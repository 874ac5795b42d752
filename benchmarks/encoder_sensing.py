"""The suite's arms and controllers sensed by encoders: one plan, run at two commits.

    python benchmarks/encoder_sensing.py run --out DIR [--mode scenario|wrapper]
    python benchmarks/encoder_sensing.py report BEFORE AFTER [--json FILE]

``run``: every (arm, controller, sensor, seed) of the plan, 10 s, the suite's nominal
scenario (:func:`nfdi.bench.suite.scenario_fields`: the test reference, 0.1 rad initial error,
saturated at the URDF efforts) and its cached sector models, through the study layer's
``run_many`` (``--workers``, default 2; resumable) into ``DIR``. Sensors: ``ideal`` (the
plant's q and q̇), ``2^16`` and ``2^12`` counts per revolution with the velocity differenced
over δ (0 at k = 0). ``--mode scenario`` senses in the simulator (``Scenario.encoder``, this
commit on); ``--mode wrapper`` senses on the controller's side by a wrapper with the same
arithmetic (q_m = Δ rint(q / Δ), v_m = (q_m(k) − q_m(k−1)) / δ, v_m(0) = 0), for a commit
that has no sensor model — the two agree bit for bit where both run (checked by ``report``
when both folders hold the same run). The score is the bench's (mean over joints of the RMS
error of the plant's true q after 1 s).

``report``: per sensor, a table over the arms of the DNF's score before and after (95 %
bootstrap interval over the seeds), its ratio to its ideal-sensor score, PD+g's score and the
best other non-oracle controller (each counted at the better of its rows with and without the
velocity estimate where both ran), and W/T/L against PD+g as the suite counts it.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

SENSORS = {"ideal": None, "2^16": 2.0**16, "2^12": 2.0**12}
ARMS = ("two_link", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100")
#: controllers on the encoders (X+obs: with the velocity estimate, this commit on)
CONTROLLERS = ("dnf", "dnf-raw", "dnn", "ct-perturbed", "ct-perturbed+obs", "dct-perturbed",
               "dct-perturbed+obs", "pd-g", "pd-g+obs", "slotine-li", "slotine-li+obs")
#: on the ideal sensor (the reference of the ratio)
IDEAL_CONTROLLERS = ("dnf", "pd-g")
#: what exists at a commit without a sensor model (wrapper mode)
BEFORE_CONTROLLERS = ("dnf", "dnn", "ct-perturbed", "dct-perturbed", "pd-g", "slotine-li")
DURATION = 10.0


# ---------------------------------------------------------------------- the wrapper sensor
def _wrapper_class() -> Any:
    from nfdi.control.base import Controller

    class SensedByWrapper(Controller):
        """The controller fed [q_m; (q_m(k) − q_m(k−1)) / δ] of the true state it is given."""

        def __init__(self, inner: Any, counts: float) -> None:
            self.inner, self.n, self.delta, self.name = inner, inner.n, inner.delta, inner.name
            self.step_q = 2.0 * math.pi / counts
            self.inv_step = 1.0 / self.step_q
            self.last: np.ndarray | None = None

        def __getattr__(self, name: str) -> Any:
            if name == "inner" or name.startswith("__"):
                raise AttributeError(name)
            return getattr(self.inner, name)

        @property
        def law_version(self) -> Any:
            return self.inner.law_version

        def _sense(self, x: np.ndarray) -> np.ndarray:
            n = self.n
            q_m = self.step_q * np.rint(x[:n] * self.inv_step)
            v_m = np.zeros(n) if self.last is None else (q_m - self.last) / self.delta
            self.last = q_m
            return np.concatenate([q_m, v_m])

        def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
            self.last = None
            self.y0 = self._sense(np.asarray(x0, dtype=float))
            self.inner.reset(self.y0.copy(), xd0)

        def step(self, k: int, x: Any, xd_k: Any, xd_k1: Any, qdd_k: Any = None) -> Any:
            y = self.y0 if k == 0 else self._sense(np.asarray(x, dtype=float))
            return self.inner.step(k, y.copy(), xd_k, xd_k1, qdd_k)

        def notify_saturation(self, saturated: bool) -> None:
            self.inner.notify_saturation(saturated)

        def notify_applied(self, u: Any, saturated: bool) -> None:
            # the inner controller's hook where it has one (a commit without it: the older one)
            hook = getattr(self.inner, "notify_applied", None)
            if hook is None:
                self.inner.notify_saturation(saturated)
            else:
                hook(u, saturated)

        def diagnostics(self) -> dict[str, Any]:
            return self.inner.diagnostics()

        def config(self) -> dict[str, Any]:
            return {**self.inner.config(), "sensed_by_wrapper": {"counts_per_rev": 2 * math.pi
                                                                 / self.step_q}}

    return SensedByWrapper


def register_wrappers() -> None:
    """Register ``sensed-2^16/<name>`` and ``sensed-2^12/<name>`` (idempotent)."""
    from nfdi.study.registry import available_controllers, build_controller, is_seeded
    from nfdi.study.registry import register_controller as register

    known = available_controllers()
    wrapper = _wrapper_class()
    for label, counts in SENSORS.items():
        if counts is None:
            continue
        for name in BEFORE_CONTROLLERS:
            key = f"sensed-{label}/{name}"
            if key in known:
                continue

            def factory(ctx: Any, _name: str = name, _counts: float = counts, **kw: Any) -> Any:
                inner = build_controller(_name, ctx.arm, seed=ctx.seed, scenario=ctx.scenario,
                                         **kw)
                return wrapper(inner, _counts)

            register(key, seeded=is_seeded(name))(factory)


def _init_worker(parent: int) -> None:
    from nfdi.study.runner import _exit_with_parent

    register_wrappers()
    _exit_with_parent(parent)


# ---------------------------------------------------------------------- the plan
def plan(mode: str, arms: list[str], controllers: list[str], seeds: int,
         duration: float, cache: Path) -> list[Any]:
    """The RunSpecs of the plan (``mode``: where the sensor is)."""
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.study.registry import is_seeded
    from nfdi.study.runner import RunSpec

    specs = []
    for sensor, counts in SENSORS.items():
        names = IDEAL_CONTROLLERS if counts is None else controllers
        if mode == "wrapper":
            names = [c for c in names if c in BEFORE_CONTROLLERS]
        for arm in arms:
            for name in names:
                for seed in (range(seeds) if is_seeded(name) else [None]):
                    base = BenchSpec(arm, name, "nominal", seed, default_delta_of(arm),
                                     duration).run_spec(cache)
                    scenario, run_name = dict(base.scenario), name
                    if counts is not None and mode == "scenario":
                        scenario["encoder"] = {"counts_per_rev": counts,
                                               "velocity": "difference"}
                    elif counts is not None:
                        run_name = f"sensed-{sensor}/{name}"
                    s = "" if seed is None else f"-s{seed}"
                    labels = {**base.labels, "scenario": f"encoder-{sensor}", "sensor": sensor,
                              "display": name}
                    specs.append(RunSpec(arm, run_name, seed=seed, scenario=scenario,
                                         arm=base.arm, plant=base.plant, labels=labels,
                                         key=f"{arm}-{sensor}-{name}{s}"))
    return specs


def run(args: argparse.Namespace) -> int:
    """Run the plan into --out (resumable)."""
    from nfdi.bench.runs import bench_record, prepare_models, run_metrics
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.study.runner import run_many

    out = Path(args.out)
    cache = out / "models"
    if args.mode == "wrapper":
        register_wrappers()
    specs = plan(args.mode, args.arms, args.controllers, args.seeds, args.duration, cache)
    print(f"{len(specs)} runs ({args.mode} mode) into {out}", file=sys.stderr)
    pool = cf.ProcessPoolExecutor(max_workers=args.workers, initializer=_init_worker,
                                  initargs=(os.getpid(),))
    try:
        prepare_models([BenchSpec(a, "dnf", "nominal", 0, default_delta_of(a))
                        for a in args.arms], cache, pool)
        records = run_many(specs, executor=pool, out=out, summarize=run_metrics,
                           desc="encoder sensing")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    errors = [r for r in records if r.get("status") == "error"]
    for r in errors[:5]:
        print(f"error: {r['key']}: {str(r.get('error'))[:300]}", file=sys.stderr)
    rows = [{**bench_record(r), "controller": r.get("display", r["controller"])}
            for r in records]
    (out / "records.json").write_text(json.dumps(rows, default=str))
    print(f"{len(rows)} records, {len(errors)} errors: {out / 'records.json'}", file=sys.stderr)
    return 1 if errors else 0


# ---------------------------------------------------------------------- the report
def _cells(folder: Path) -> dict[tuple[str, str, str], Any]:
    from nfdi.bench.leaderboard import cells_of

    rows = json.loads((folder / "records.json").read_text())
    return {(c.arm, c.scenario, c.controller): c for c in cells_of(rows)}


def _text(cell: Any) -> str:
    if cell is None:
        return "—"
    sat = "" if cell.max_saturation is None or cell.max_saturation < 0.005 else \
        f" ({100 * cell.max_saturation:.0f} % sat.)"
    return cell.score_text() + sat


def _better(cells: dict, arm: str, scen: str, name: str) -> Any:
    """The better (lower mean, completed first) of ``name`` and ``name+obs``."""
    pair = [c for c in (cells.get((arm, scen, name)), cells.get((arm, scen, name + "+obs")))
            if c is not None]
    if not pair:
        return None
    return min(pair, key=lambda c: (bool(c.failed), c.score.mean if c.score.mean is not None
                                    else math.inf))


def _all_cells(cells: dict, arms: list[str]) -> None:
    """Every controller's score per arm and sensor (the after folder)."""
    for sensor in ("2^16", "2^12"):
        print(f"\n### every controller, {sensor} counts/rev (after)\n")
        print("| arm | " + " | ".join(CONTROLLERS) + " |")
        print("|---" * (1 + len(CONTROLLERS)) + "|")
        for arm in arms:
            row = [cells.get((arm, f"encoder-{sensor}", c)) for c in CONTROLLERS]
            print(f"| {arm} | " + " | ".join("—" if c is None else (
                f"{c.score.mean:.3g}" if not c.failed and c.score.mean is not None
                else f"failed {c.failed}/{c.runs}") + ("" if c is None or c.max_saturation
                                                       is None or c.max_saturation < 0.2
                                                       else " (sat.)") for c in row) + " |")


def report(args: argparse.Namespace) -> int:
    """Print the tables of the closing note (and --json)."""
    from nfdi.bench.leaderboard import compare

    before, after = _cells(Path(args.before)), _cells(Path(args.after))
    arms = [a for a in ARMS if any(k[0] == a for k in after)]
    out: dict[str, Any] = {}
    for sensor in ("2^16", "2^12"):
        scen = f"encoder-{sensor}"
        print(f"\n### {sensor} counts/rev, velocity by difference (10 s, seeds 0–4)\n")
        print("| arm | DNF ideal sensor | DNF before | DNF after | after / ideal | PD+g | "
              "DNF vs PD+g | best other non-oracle (better of X, X+obs) | DNF vs it |")
        print("|---|---|---|---|---:|---|:-:|---|:-:|")
        for arm in arms:
            ideal = after.get((arm, "encoder-ideal", "dnf"))
            b, a = before.get((arm, scen, "dnf")), after.get((arm, scen, "dnf"))
            pd = after.get((arm, scen, "pd-g"))
            ratio = (a.score.mean / ideal.score.mean if a and ideal and a.score.mean
                     and ideal.score.mean and not a.failed else None)
            others = [_better(after, arm, scen, n) for n in
                      ("dnn", "ct-perturbed", "dct-perturbed", "pd-g", "slotine-li")]
            others = [c for c in others if c is not None and not c.failed]
            best = min(others, key=lambda c: c.score.mean) if others else None
            wtl = compare(a, pd) if a and pd else "—"
            vs_best = compare(a, best) if a and best else "—"
            print(f"| {arm} | {_text(ideal)} | {_text(b)} | {_text(a)} | "
                  f"{'—' if ratio is None else f'{ratio:.2f}'} | {_text(pd)} | {wtl} | "
                  f"{'—' if best is None else best.controller + ' ' + _text(best)} | "
                  f"{vs_best} |")
            out.setdefault(sensor, {})[arm] = {
                "dnf_ideal": None if ideal is None else ideal.score.to_dict(),
                "dnf_before": None if b is None else b.score.to_dict(),
                "dnf_before_failed": None if b is None else b.failed,
                "dnf_after": None if a is None else a.score.to_dict(),
                "dnf_after_failed": None if a is None else a.failed,
                "ratio": ratio, "pd_g": None if pd is None else pd.score.to_dict(),
                "vs_pd_g": wtl, "best_other": None if best is None else best.controller,
                "best_other_score": None if best is None else best.score.to_dict(),
                "vs_best_other": vs_best,
                "cells": {c: _text(after.get((arm, scen, c))) for c in CONTROLLERS}}
    _all_cells(after, arms)
    same = [k for k in after if k[1] == "encoder-ideal" and k in before
            and after[k].score.mean != before[k].score.mean]
    print(f"\nideal-sensor cells that differ between the folders: {same or 'none'}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the plan into --out")
    r.add_argument("--out", required=True)
    r.add_argument("--mode", choices=("scenario", "wrapper"), default="scenario")
    r.add_argument("--arms", nargs="+", default=list(ARMS))
    r.add_argument("--controllers", nargs="+", default=list(CONTROLLERS))
    r.add_argument("--seeds", type=int, default=5)
    r.add_argument("--duration", type=float, default=DURATION)
    r.add_argument("--workers", type=int, default=2)
    p = sub.add_parser("report", help="the tables of two folders (before, after)")
    p.add_argument("before")
    p.add_argument("after")
    p.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    return run(args) if args.command == "run" else report(args)


if __name__ == "__main__":
    raise SystemExit(main())
