"""Numbers from a :class:`~nfdi.sim.result.Result`: tracking, recovery, effort, compute time.

One API: :func:`compute_metrics` (and ``result.metrics()``, the same) returns a typed
:class:`~nfdi.sim.run_metrics.Metrics` with named fields (per-joint arrays, NaN where a figure
does not exist); :func:`metrics_record` is its JSON form (``Metrics.to_dict()``, what run
records and ``metrics.json`` files store): floats, lists, and ``None`` where a quantity does
not exist (an empty window, a recovery that never happens).

Windows (closed intervals [t0, t1] of controller instants, clipped to the recorded run, so a
diverged run gives shorter or missing windows):

- ``all``: the whole run; ``first_40s``: [0, 40]; ``last_10s``: [T − 10, T] with T the last
  recorded instant;
- for each disturbance i: ``disturbance`` [start, end] and ``after_disturbance`` [end, next
  disturbance start or T] (i = 0), ``disturbance_{i}`` / ``after_disturbance_{i}`` (i ≥ 1).

Tracking error is e = q − q_d per joint (rad). Non-finite figures (a diverged run's last
state) are reported as ``None`` (NaN in Metrics) so that the record is strict JSON.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._checks import jsonable
from nfdi.control.conditions import summarize_margins
from nfdi.errors import ConfigError, ShapeError
from nfdi.sim.run_metrics import Metrics

if TYPE_CHECKING:  # Result.metrics() imports this module: annotations only
    from nfdi.robot import Robot
    from nfdi.sim.result import Result
    from nfdi.sim.scenario import Scenario

__all__ = [
    "RECOVERY_BASELINE",
    "RECOVERY_FACTOR",
    "RECOVERY_WINDOW",
    "compute_metrics",
    "metrics_record",
    "moving_rms",
    "one_step_prediction_error",
    "recovery_time",
    "window_stats",
]

#: Length (s) of the moving-RMS window used for recovery.
RECOVERY_WINDOW = 1.0
#: Length (s) of the undisturbed baseline before a disturbance.
RECOVERY_BASELINE = 10.0
#: Recovered when the moving RMS is below this multiple of the baseline RMS.
RECOVERY_FACTOR = 2.0


def window_stats(t: np.ndarray, e: np.ndarray, t0: float, t1: float) -> dict[str, Any]:
    """RMS and max |e| per joint over the samples with t0 ≤ t ≤ t1 (clipped to t).

    Returns:
        ``{"window": [t0, t1] clipped, "samples": N, "rms": [n] | None, "max": [n] | None}``.
    """
    lo, hi = max(float(t0), float(t[0])), min(float(t1), float(t[-1]))
    tol = 1e-9 * max(1.0, abs(hi))
    mask = (t >= lo - tol) & (t <= hi + tol)
    count = int(mask.sum())
    if hi < lo or count == 0:
        return {"window": [float(t0), float(t1)], "samples": 0, "rms": None, "max": None}
    sel = e[mask]
    return {
        "window": [lo, hi],
        "samples": count,
        "rms": np.sqrt(np.mean(sel**2, axis=0)).tolist(),
        "max": np.max(np.abs(sel), axis=0).tolist(),
    }


def moving_rms(e: np.ndarray, width: int) -> np.ndarray:
    """Trailing moving RMS over ``width`` samples: out[i] = RMS(e[i−width+1 .. i]) per column.

    The first ``width − 1`` entries (incomplete windows) are NaN.
    """
    e = np.asarray(e, dtype=float)
    if width < 1:
        raise ConfigError(f"moving RMS width must be >= 1 sample, got {width}")
    sq = np.concatenate([np.zeros((1, *e.shape[1:])), np.cumsum(e**2, axis=0)])
    out = np.full(e.shape, np.nan)
    if e.shape[0] >= width:
        out[width - 1:] = np.sqrt(np.maximum(sq[width:] - sq[:-width], 0.0) / width)
    return out


def recovery_time(
    t: np.ndarray,
    e: np.ndarray,
    start: float,
    end: float,
    *,
    window: float = RECOVERY_WINDOW,
    baseline: float = RECOVERY_BASELINE,
    factor: float = RECOVERY_FACTOR,
) -> list[float | None]:
    """Per joint: time after ``end`` until the trailing ``window``-s RMS error is back under
    ``factor`` × the RMS error over the ``baseline`` s before ``start``.

    The moving RMS at instant τ covers the samples in (τ − window, τ]; the recovery time is
    τ* − end for the first τ* ≥ end where it is below the threshold (0 if the disturbance never
    raised it). ``None`` for a joint that never recovers in the record, or when there is no
    baseline sample before ``start``.
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    dt = float(np.median(np.diff(t))) if t.shape[0] > 1 else 0.0
    n = e.shape[1]
    if dt <= 0:
        return [None] * n
    tol = 1e-9 * max(1.0, abs(end))
    base_mask = (t >= start - baseline - tol) & (t < start - tol)
    if not base_mask.any():
        return [None] * n
    threshold = factor * np.sqrt(np.mean(e[base_mask] ** 2, axis=0))
    mrms = moving_rms(e, max(1, round(window / dt)))
    after = t >= end - tol
    out: list[float | None] = []
    for j in range(n):
        ok = np.flatnonzero(after & (mrms[:, j] < threshold[j]))
        out.append(float(t[ok[0]] - end) if ok.size else None)
    return out


#: |e| threshold (rad) of the settling time in :func:`compute_metrics`.
SETTLING_THRESHOLD = 0.02


def settling_time(t: np.ndarray, e: np.ndarray, threshold: float, until: float) -> list:
    """Per joint, the first time after which |e| stays ≤ ``threshold`` up to ``until``.

    The time just after the last sample in [0, until] with |e| > threshold (0.0 if there is
    none); None when |e| exceeds the threshold at the last sample before ``until`` (never
    settled in the window).
    """
    mask = t <= until + 1e-9
    tt, ee = t[mask], np.abs(e[mask])
    out: list = []
    for j in range(e.shape[1]):
        above = np.flatnonzero(ee[:, j] > threshold)
        if above.size == 0:
            out.append(0.0)
        elif above[-1] == tt.size - 1:
            out.append(None)
        else:
            out.append(float(tt[above[-1] + 1]))
    return out


def compute_metrics(result: Result, scenario: Scenario | None = None, *,
                    windows: dict[str, tuple[float, float]] | None = None) -> Metrics:
    """Tracking, recovery, effort, chattering and compute-time figures of a run, typed.

    ``result.metrics(scenario)`` is the same call. The fields are those of
    :func:`metrics_record` (its JSON form, ``.to_dict()``), by name:

        m = compute_metrics(result, scenario)
        m.window("last_10s").rms     # (n,) RMS error per joint over the last 10 s [rad]
        m.recovery_time              # (n,) s after the first disturbance, NaN: not recovered

    Args:
        result: the run.
        scenario: its scenario (for the disturbance windows); default: rebuilt from
            ``result.meta["scenario"]`` (only its disturbances are read).
        windows: more windows {name: (t0, t1)} (s).

    Returns:
        A :class:`~nfdi.sim.run_metrics.Metrics`.
    """
    return Metrics.from_dict(metrics_record(result, scenario, windows=windows))


def metrics_record(result: Result, scenario: Scenario | None = None, *,
                   windows: dict[str, tuple[float, float]] | None = None) -> dict[str, Any]:
    """The JSON form of :func:`compute_metrics` (what run records and metrics.json store).

    Args:
        result: the run.
        scenario: its scenario (for the disturbance windows); default: rebuilt from
            ``result.meta["scenario"]`` (only its disturbances are read).
        windows: more windows {name: (t0, t1)} (s) for ``windows`` (and ``dnf_state``).

    Returns:
        A JSON-serialisable dict:
        ``status``, ``duration`` (recorded), ``windows`` {name: window_stats},
        ``disturbances`` [{start, end, recovery_time (per joint), recovery_time_max}],
        ``settling`` {threshold, until, time (per joint)}: :func:`settling_time` with
        |e| ≤ :data:`SETTLING_THRESHOLD` before the first disturbance (or the run's end) —
        how fast the initial error is removed ("converges faster"),
        ``torque`` {rms, peak} per joint, ``chattering`` mean |u(k+1) − u(k)| per joint (whole
        run and last 10 s), ``saturation_fraction``, ``step_time`` {median, p99, mean} s,
        ``dnf_state`` (when diagnostics has ``x_hat``: the DNF state's own error q̂ − q_d in
        the same windows; ``x_hat`` at step k is taken as x̂(k)), ``conditions`` (runs with
        ``diagnostics="full"``: fraction of steps each learning condition held and its worst
        margin, :func:`nfdi.control.conditions.summarize_margins`).
    """
    if result.meta.get("record_every", 1) > 1 and "metrics" in result.meta:
        return result.meta["metrics"]  # a sparse record: the metrics streamed over every step
    t, e = result.t, result.error
    if scenario is not None:
        disturbances = [(d.start, d.end) for d in scenario.disturbances]
    else:
        disturbances = [
            (float(d["start"]), float(d["end"]))
            for d in result.meta.get("scenario", {}).get("disturbances", [])
        ]
    disturbances.sort()
    spans = _windows(float(t[-1]), disturbances)
    for name, (a, b) in (windows or {}).items():
        spans[str(name)] = (float(a), float(b))
    metrics: dict[str, Any] = {
        "status": result.meta.get("status"),
        "duration": float(t[-1]),
        "windows": {name: window_stats(t, e, a, b) for name, (a, b) in spans.items()},
        "disturbances": [],
    }
    until = disturbances[0][0] if disturbances else float(t[-1])
    metrics["settling"] = {"threshold": SETTLING_THRESHOLD, "until": until,
                           "time": settling_time(t, e, SETTLING_THRESHOLD, until)}
    for start, end in disturbances:
        rec = recovery_time(t, e, start, end) if end <= t[-1] else [None] * result.n
        metrics["disturbances"].append({
            "start": start,
            "end": end,
            "recovery_time": rec,
            "recovery_time_max": None if any(r is None for r in rec) else max(rec),
        })
    u = result.u
    if u.shape[0]:
        du = np.abs(np.diff(u, axis=0))
        last = result.t[:-1] >= t[-1] - 10.0 - 1e-9
        du_last = np.abs(np.diff(u[last], axis=0))
        metrics["torque"] = {
            "rms": np.sqrt(np.mean(u**2, axis=0)).tolist(),
            "peak": np.max(np.abs(u), axis=0).tolist(),
        }
        metrics["chattering"] = {
            "all": du.mean(axis=0).tolist() if du.shape[0] else None,
            "last_10s": du_last.mean(axis=0).tolist() if du_last.shape[0] else None,
        }
        metrics["saturation_fraction"] = float(np.mean(result.saturated))
        metrics["step_time"] = {
            "median": float(np.median(result.step_time)),
            "p99": float(np.percentile(result.step_time, 99)),
            "mean": float(np.mean(result.step_time)),
        }
    else:
        metrics["torque"] = {"rms": None, "peak": None}
        metrics["chattering"] = {"all": None, "last_10s": None}
        metrics["saturation_fraction"] = None
        metrics["step_time"] = {"median": None, "p99": None, "mean": None}
    x_hat = result.diagnostics.get("x_hat")
    if x_hat is not None and x_hat.ndim == 2 and x_hat.shape[1] == 2 * result.n:
        e_hat = x_hat[:, : result.n] - result.q_d[:-1]
        metrics["dnf_state"] = {
            name: window_stats(t[:-1], e_hat, a, b) for name, (a, b) in spans.items()
        } if e_hat.shape[0] else None
    conditions = summarize_margins(result.diagnostics)
    if conditions is not None:
        metrics["conditions"] = conditions
    return jsonable(metrics, "metrics", nan_to_none=True)


def one_step_prediction_error(result: Result, robot: Robot, *,
                              include_disturbance: bool = True) -> dict[str, Any]:
    """How well the discrete model of docs/src/theory.md §1 predicts the plant, one step ahead.

    For every step k the residual of M(q(k)) q̇(k+1) = A(x(k)) x(k) + b(q(k)) + τ(k), with
    M = D/δ, A x = (M − C) q̇, b = −g from the nominal ``robot``, is

        r(k) = D(q)(q̇(k+1) − q̇(k))/δ + C(q, q̇) q̇ + g(q) − τ(k)         (N·m)

    and the velocity prediction error is δ D⁻¹ r (rad/s), the position error
    q(k+1) − q(k) − δ q̇(k) (rad, a ≡ 1). τ is u + τ_dist (``include_disturbance``) or u.

    Returns:
        JSON dict: ``torque_rms``/``torque_max`` (per joint), ``velocity_rms``/
        ``velocity_max``, ``position_rms``/``position_max``, ``relative`` = ‖r‖ / ‖τ‖ over the
        run (Frobenius), ``steps``.
    """
    n, K = result.n, result.n_steps
    if robot.n != n:
        raise ShapeError(f"robot '{robot.name}' has n = {robot.n}; the result has n = {n}")
    if K == 0:
        return {"steps": 0}
    delta = float(result.meta.get("scenario", {}).get("delta", result.t[1] - result.t[0]))
    tau = result.u + result.tau_dist if include_disturbance else result.u
    r = np.empty((K, n))
    dv = np.empty((K, n))
    for k in range(K):
        q, v, v1 = result.q[k], result.qd[k], result.qd[k + 1]
        D = robot.inertia(q)
        r[k] = D @ (v1 - v) / delta + robot.bias(q, v) - tau[k]
        dv[k] = delta * np.linalg.solve(D, r[k])
    dq = result.q[1:] - result.q[:-1] - delta * result.qd[:-1]
    norm_tau = float(np.linalg.norm(tau))
    return jsonable({
        "steps": K,
        "torque_rms": np.sqrt(np.mean(r**2, axis=0)).tolist(),
        "torque_max": np.max(np.abs(r), axis=0).tolist(),
        "velocity_rms": np.sqrt(np.mean(dv**2, axis=0)).tolist(),
        "velocity_max": np.max(np.abs(dv), axis=0).tolist(),
        "position_rms": np.sqrt(np.mean(dq**2, axis=0)).tolist(),
        "position_max": np.max(np.abs(dq), axis=0).tolist(),
        "relative": float(np.linalg.norm(r) / norm_tau) if norm_tau > 0 else None,
    }, "prediction error", nan_to_none=True)


def _windows(t_end: float, disturbances: list[tuple[float, float]]) -> dict[str, tuple]:
    spans: dict[str, tuple[float, float]] = {
        "all": (0.0, t_end),
        "first_40s": (0.0, 40.0),
        "last_10s": (max(0.0, t_end - 10.0), t_end),
    }
    for i, (start, end) in enumerate(disturbances):
        nxt = disturbances[i + 1][0] if i + 1 < len(disturbances) else t_end
        suffix = "" if i == 0 else f"_{i}"
        spans["disturbance" + suffix] = (start, end)
        spans["after_disturbance" + suffix] = (end, max(end, nxt))
    return spans
