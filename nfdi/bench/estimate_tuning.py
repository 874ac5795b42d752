"""The velocity estimate's bandwidth: the tuning search's budget, on the encoder.

For each (arm, ``X+obs``) — a model-based controller with the velocity estimate of
:mod:`nfdi.control.velocity_estimate` on its own model — one 1-D search over the estimate's
bandwidth scale s_o, ω_o = s_o · 0.5 / δ, at the :data:`~nfdi.bench.tuning.CANDIDATES` scales
(the same 8 candidates as every gain search), with the controller's own tuned gains, on the
tuning scenario of :mod:`nfdi.bench.tuning` (its reference, T = 3 s, the seeds
:data:`~nfdi.bench.tuning.TUNING_SEEDS` for the seeded controllers; no raw-start runs) sensed
by :data:`TUNING_ENCODER` (2¹⁶ counts per revolution, velocity by backward difference: the
suite's ``encoder`` sensor). Score, admissibility and the choice are those of the gain search
(:func:`~nfdi.bench.tuning.choose`). Never a test cell.

``nfdi bench --retune --controllers dnf+obs ct-perturbed+obs ...`` runs it and writes
``OUT/tuned_estimates.json`` (``--write-package-data``: also the package's
``nfdi/study/tuned_estimates.json``, which :mod:`nfdi.study.velocity_estimates` reads). The
estimate's bandwidth depends on the controller's gains: re-run it after a gain re-tune.
"""

from __future__ import annotations

import concurrent.futures as cf
import datetime as _dt
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from nfdi.bench import tuning
from nfdi.errors import ConfigError, DivergenceError
from nfdi.study.registry import is_seeded

__all__ = ["ESTIMATED_CONTROLLERS", "TUNING_ENCODER", "tune_estimate_one", "tune_estimates"]

#: The X+obs controllers whose estimate bandwidth the search tunes (the realistic ones).
ESTIMATED_CONTROLLERS: tuple[str, ...] = ("dnf+obs", "ct-perturbed+obs", "dct-perturbed+obs",
                                          "pd-g+obs", "slotine-li+obs")
#: The sensor of the search (Scenario.encoder): 2¹⁶ counts/rev, velocity by difference.
TUNING_ENCODER: dict[str, Any] = {"counts_per_rev": 2.0**16, "velocity": "difference"}


def _wrapped(controller: str) -> str:
    if not controller.endswith("+obs"):
        raise ConfigError(f"the estimate search tunes X+obs controllers; got {controller!r}")
    return controller[: -len("+obs")]


def _candidate_runs(arm: Any, controller: str, scale: float) -> list[dict[str, Any]]:
    from nfdi.sim.closed_loop import simulate

    seeded = is_seeded(controller)
    runs = []
    for seed in tuning.TUNING_SEEDS if seeded else (None,):
        scenario = tuning.tuning_scenario(arm, seed or 0, stressed=False).replace(
            encoder=TUNING_ENCODER)
        ctrl = arm.controller(controller, seed=seed, scenario=scenario,
                              velocity_estimate={"scale": scale})
        try:
            result, diverged = simulate(arm.robot, ctrl, scenario, progress=False), False
        except DivergenceError as exc:
            result, diverged = exc.partial_result, True
        runs.append({"seed": seed, **tuning.run_metrics(result, diverged)})
    return runs


def tune_estimate_one(arm_name: str, controller: str) -> dict[str, Any]:
    """The search for one (arm, X+obs): every candidate, the chosen s_o, provenance."""
    t0 = time.perf_counter()
    arm = tuning._tuning_arm(arm_name)
    seeded = is_seeded(controller)
    table = [tuning._candidate_summary(s, _candidate_runs(arm, controller, s))
             for s in tuning.CANDIDATES]
    best = tuning.choose(table)
    score = best["score"]
    return {
        "arm": arm_name, "controller": controller, "scale": best["scale"],
        "score": None if score == float("inf") else score, "meets": bool(best["tracks"]),
        "delta": arm.delta, "candidates": table, "encoder": dict(TUNING_ENCODER),
        "seeds": list(tuning.TUNING_SEEDS) if seeded else [],
        "duration": tuning.TUNING_DURATION, "wall_time": time.perf_counter() - t0,
        "date": _dt.date.today().isoformat(),
    }


def tune_estimates(arms: Sequence[str], controllers: Iterable[str] = ESTIMATED_CONTROLLERS, *,
                   executor: cf.Executor | None = None, out: str | Path | None = None,
                   progress: bool = True) -> list[dict[str, Any]]:
    """:func:`tune_estimate_one` for every (arm, controller) on ``executor`` (default 2
    processes); each finished search is appended to ``out/tuning_estimates.jsonl``."""
    controllers = list(controllers)
    for name in controllers:
        _wrapped(name)
    return tuning.run_searches(tune_estimate_one, arms, controllers, executor=executor,
                               path=None if out is None else Path(out) / "tuning_estimates.jsonl",
                               progress=progress)
