"""Running the suite: each run's figures, the suite's runs through the study layer, and the
saved records.

    from nfdi.bench import plan, run_bench
    records = run_bench(plan(tier="quick"), out="bench-quick", workers=2)

Each run's record holds :func:`run_metrics` (per-joint figures after the first second and a
decimated error/torque trace) as ``summary``; records and Results go to
``out/runs/<key>.json`` / ``.npz`` as they finish (atomic), so an interrupted suite resumes
where it stopped (:func:`~nfdi.study.runner.run_many`).
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.bench.stresses import LEGACY_SCENARIOS, canonical_scenario
from nfdi.bench.suite import BenchSpec, suite_robot

__all__ = ["SETTLE", "SETTLING_BAND", "TRACE_POINTS", "bench_record", "effort_metrics",
           "load_records", "prepare_models", "run_bench", "run_metrics"]

#: Metrics skip the first second (the initial 0.1 rad error).
SETTLE = 1.0
#: |e| band (rad) of the settling time.
SETTLING_BAND = 0.02
#: Points of the decimated trace kept per run (for the report's plots).
TRACE_POINTS = 200


def run_metrics(result: Any, record: dict[str, Any] | None = None) -> dict[str, Any]:
    """Per-joint figures after the first second, the score, and a decimated trace
    (``run_many``'s ``summarize``: kept as ``record["summary"]``)."""
    t, e, u = result.t, result.q - result.q_d, result.u
    tk = t[:-1]
    after = tk >= SETTLE - 1e-9
    T = float(t[-1])
    out: dict[str, Any] = {"recorded": T, "n": int(result.n),
                           "joints": list(result.meta.get("joint_names") or [])}
    if not after.any():
        out["score"] = None
        return out
    rms = np.sqrt(np.mean(e[:-1][after] ** 2, axis=0))
    out["metrics"] = _joint_metrics(t, e, u, result.saturated, after, rms)
    out["metrics"].update(effort_metrics(result, (record or {}).get("arm")))
    out["score"] = float(np.mean(rms)) if np.all(np.isfinite(rms)) else None
    idx = np.unique(np.linspace(0, len(tk) - 1, min(TRACE_POINTS, len(tk))).astype(int))
    out["trace"] = {"t": tk[idx].round(4).tolist(),
                    "e_norm": np.linalg.norm(e[:-1][idx], axis=1).tolist(),
                    "u_norm": np.linalg.norm(u[idx], axis=1).tolist()}
    return out


def _joint_metrics(t: np.ndarray, e: np.ndarray, u: np.ndarray, saturated: np.ndarray,
                   after: np.ndarray, rms: np.ndarray) -> dict[str, Any]:
    from nfdi.sim.metrics import settling_time

    T = float(t[-1])
    ea, ua = e[:-1][after], u[after]
    last = t[:-1] >= 0.8 * T - 1e-9
    return {
        "rms": rms.tolist(),
        "rms_last20": np.sqrt(np.mean(e[:-1][last] ** 2, axis=0)).tolist(),
        "max_error": np.max(np.abs(ea), axis=0).tolist(),
        "settling": settling_time(t, e, SETTLING_BAND, T),
        "torque_rms": np.sqrt(np.mean(ua * ua, axis=0)).tolist(),
        "torque_peak": np.max(np.abs(ua), axis=0).tolist(),
        "saturation": float(np.mean(saturated[after])),
        "chattering": (np.mean(np.abs(np.diff(ua, axis=0)), axis=0).tolist()
                       if ua.shape[0] > 1 else None),
    }


def effort_metrics(result: Any, arm: str | None) -> dict[str, Any]:
    """Effort and start-up figures of a run, from its Result (per joint unless said):

    - ``torque_variation``: Σ|u(k+1) − u(k)| after the first second per second, ÷ τ_max,l
      (1/s; τ_max the suite's effort limits of ``arm``,
      :func:`~nfdi.bench.stresses.effort_limit_of`);
    - ``sign_flips``: sign changes of Δu(k) = u(k+1) − u(k) after the first second, per second;
    - ``peak_speed``: max |q̇_l| over the first second ÷ v̄_l (v̄_l the URDF velocity limit, or
      max(1, max_t |q̇_d,l|) rad/s where none, as :func:`nfdi.sim.divergence.speed_bounds`);
    - ``saturation_first``: the share of the first second's steps that saturated (a number).

    ``arm`` None (a run outside the suite): τ_max and v̄ from none, those figures are None.
    """
    t, u = result.t[:-1], result.u
    after, first = t >= SETTLE - 1e-9, t < SETTLE - 1e-9
    span = max(float(result.t[-1]) - SETTLE, 1e-12)
    du = np.diff(u[after], axis=0)
    sign = np.sign(du)
    flips = [int(np.count_nonzero(np.diff(s[s != 0]))) for s in sign.T]
    out: dict[str, Any] = {"sign_flips": [f / span for f in flips],
                           "saturation_first": (float(np.mean(result.saturated[first]))
                                                if first.any() else None),
                           "torque_variation": None, "peak_speed": None}
    if arm is None:
        return out
    from nfdi.bench.stresses import effort_limit_of
    from nfdi.bench.suite import suite_robot

    robot = suite_robot(arm)
    tau_max = effort_limit_of(arm, robot)
    out["torque_variation"] = (np.sum(np.abs(du), axis=0) / span / tau_max).tolist()
    vmax = np.where(np.isfinite(robot.velocity_limit), robot.velocity_limit,
                    np.maximum(1.0, np.max(np.abs(result.qd_d), axis=0)))
    if first.any():
        out["peak_speed"] = (np.max(np.abs(result.qd[:-1][first]), axis=0) / vmax).tolist()
    return out


def bench_record(record: dict[str, Any]) -> dict[str, Any]:
    """The leaderboard's flat row of a ``run_many`` record (labels, status, gains, summary)."""
    labels = ("arm", "scenario", "duration", "polish", "default_delta")
    row = {k: record.get(k) for k in ("key", "controller", "seed", "status", "diverged_at",
                                      "error", "wall_time")}
    row.update({k: record.get(k) for k in labels})
    row["scenario"] = canonical_scenario(row["scenario"]) if row["scenario"] else None
    row["delta"], row["control_delta"] = record.get("bench_delta"), record.get("delta")
    row["config"] = _gains_of(record.get("config") or {})
    row.update(record.get("summary") or {"score": None})
    return row


def _gains_of(config: dict[str, Any]) -> dict[str, Any]:
    drop = {"model_source", "layer_q", "layer_qv"}
    return {k: v for k, v in config.items() if k not in drop and not isinstance(v, dict)}


# ---------------------------------------------------------------------- many runs
def run_bench(specs: Sequence[BenchSpec], out: str | Path, *, workers: int = 2,
              executor: cf.Executor | None = None, resume: bool = True,
              progress: bool = True) -> list[dict[str, Any]]:
    """Run ``specs`` through :func:`~nfdi.study.runner.run_many` into ``out``; the flat
    records (:func:`bench_record`) of every finished run.

    The sector models of the arms with a DNF run are extracted first, one per arm in
    parallel, into ``out/models`` (every run then loads and re-times its arm's model).
    """
    from nfdi.study.runner import default_executor, run_many

    out = Path(out)
    cache = out / "models"
    own = executor is None
    pool = default_executor(workers) if own else executor
    try:
        prepare_models(specs, cache, pool)
        records = run_many([s.run_spec(cache) for s in specs], executor=pool, out=out,
                           resume=resume, progress=progress, summarize=run_metrics,
                           desc="nfdi bench")
    finally:
        if own:
            pool.shutdown(wait=True, cancel_futures=True)
    return [bench_record(r) for r in records]


def prepare_models(specs: Sequence[BenchSpec], cache: Path, executor: cf.Executor) -> None:
    """Extract (or find in ``cache``) the sector model of every arm that has a DNF run."""
    from nfdi.study.registry import base_name

    arms = sorted({(s.arm, s.polish) for s in specs if base_name(s.controller) == "dnf"})
    futures = [executor.submit(_extract, arm, polish, str(cache)) for arm, polish in arms]
    for fut in futures:
        fut.result()


def _extract(arm: str, polish: bool, cache: str) -> str:
    from nfdi.study.setup import ArmSetup

    ArmSetup(suite_robot(arm), polish=polish, model_cache=cache).model  # noqa: B018 (extracts)
    return arm


def load_records(specs: Sequence[BenchSpec], out: str | Path) -> list[dict[str, Any]]:
    """The flat records of the planned runs already in ``out/runs`` (no re-run, no check); a
    run an earlier suite saved under its scenario's old name (``delay``) is found too."""
    rows = []
    for spec in specs:
        for key in _keys_of(spec):
            path = Path(out) / "runs" / f"{key}.json"
            try:
                rows.append(bench_record(json.loads(path.read_text())))
                break
            except (OSError, ValueError):
                continue
    return rows


def _keys_of(spec: BenchSpec) -> list[str]:
    """``spec.key``, then its keys under the earlier names of its scenario."""
    old = [name for name, now in LEGACY_SCENARIOS.items() if now == spec.scenario]
    return [spec.key] + [dataclasses.replace(spec, scenario=name).key for name in old]
