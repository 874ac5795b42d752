"""The tuning budget: one equal 2-D search per (arm, controller), 8 scales × 4 second knobs.

Every controller gets the same budget on every arm: the rule's gains
(:mod:`nfdi.study.gain_rule`) at each of the :data:`CANDIDATES` scales s_c times each of the
four values of its second knob (:data:`SECOND_VALUES`: ζ of the computed torque, PD+g and
time-delay control, the rate of r (dct) and of r₀ (dnf), a factor on Γ (Slotine–Li) and on
the learning rates (DNN), κ of the integral terms, N_Q of the observer, φ_r of the sliding
mode) — 32 distinct candidates each (:func:`candidate_grid`) —, at the arm's default δ, on a
*tuning* scenario the benchmark's test scenarios do not use, mildly stressed so that an
integral, an observer or a predictor has something to be chosen on, with stress values no
test scenario uses (:data:`TUNING_STRESS`: joint friction at 0.125 % / 0.25 % of τ_max,l
viscous / Coulomb — the ``friction`` scenario's are 0.5 % / 1 % —, 3 ms of measurement
latency, an encoder of 2¹⁴ counts/rev with the velocity differenced — the ``encoder``
scenario's has 2¹⁶):

- reference: q_d,l(t) = q_c,l + a_l sin(1.7 t + φ_l), a_l = min(0.2 rad, 0.4 × half range),
  φ_l from π/2 down to 0 (the test reference: 0.3 rad, 1 rad/s, phases 0 up to π/2);
- start 0.1 rad away from the reference, at rest on the reference's velocity, with the
  ArmSetup's soft start (the test scenarios' initial-error policy);
- T = :data:`TUNING_DURATION` s, saturated at the URDF efforts, the nominal plant with the
  stresses above;
- scored on seeds :data:`SCORE_SEEDS` (priors / perturbed models; the test seeds are 0..K−1)
  for the seeded controllers, one run for the others;
- and, for admissibility only, the same runs from the *raw* start (no soft start, as the
  suite's ``initial-error`` scenario) over the first :data:`RAW_START_DURATION` s on seeds
  :data:`TUNING_SEEDS`: a candidate the raw start makes diverge is not admissible, whatever
  its score.

Score of a candidate: mean over seeds of the mean over joints of the RMS error after the first
second (rad). A candidate is *admissible* when no run (soft or raw start) diverged and no run
saturated more than :data:`MAX_SATURATION` of its steps after the first second; the search
keeps the admissible candidate of lowest score whose next larger scale (at the same second
knob) is admissible too (:func:`choose`: a one-step stability margin — on xarm7 the computed
torque's largest admissible scale 2.83 diverged within 0.06 s on the test scenario), or the
lowest admissible, or the lowest score.
It *meets* the tracking criterion when it is admissible and every joint's RMS error after
1 s is ≤ :data:`TRACK_BAND` (the leaderboard's "tracks"); one that does not is reported
with ``meets = False`` and its best gains, never dropped.
"""

from __future__ import annotations

import concurrent.futures as cf
import datetime as _dt
import functools
import itertools
import json
import math
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.errors import DivergenceError
from nfdi.study.gain_rule import SECOND_AXIS, family_of

__all__ = [
    "CANDIDATES",
    "MAX_SATURATION",
    "RAW_START_DURATION",
    "SCORE_SEEDS",
    "SECOND_VALUES",
    "TUNED_CONTROLLERS",
    "TUNING_DURATION",
    "TUNING_SEEDS",
    "TUNING_STRESS",
    "candidate_grid",
    "choose",
    "meets_criterion",
    "run_metrics",
    "run_searches",
    "search_source",
    "source_checkout",
    "tune",
    "tune_one",
    "tuned_entries",
    "tuning_scenario",
]

#: The bandwidth scales tried, 2^(k/2) for k = −4..3.
CANDIDATES: tuple[float, ...] = (0.25, 0.354, 0.5, 0.707, 1.0, 1.414, 2.0, 2.828)
#: Prior / perturbation seeds of the raw-start admissibility runs (disjoint from the test
#: seeds 0..K−1). Five: with two (100, 101) the search kept scales at which so100's raw start
#: diverged at the first step (and, scored on two, kinova's DNF diverged on 3 of 8 other prior
#: seeds after 2–3 s).
TUNING_SEEDS: tuple[int, ...] = (100, 101, 102, 103, 104)
#: The seeds of the scored runs: two, so that 32 candidates cost what 13 did on five.
SCORE_SEEDS: tuple[int, ...] = (100, 101)
#: The second knob's four values per controller (:data:`nfdi.study.gain_rule.SECOND_AXIS`;
#: each holds the rule's default).
SECOND_VALUES: dict[str, tuple[float, ...]] = {
    "ct": (0.7, 1.0, 1.4, 2.0), "pd-g": (0.7, 1.0, 1.4, 2.0), "tdc": (0.7, 1.0, 1.4, 2.0),
    "dct": (0.5, 1.0, 1.5, 2.0), "dnf": (0.5, 1.0, 1.5, 2.0),
    "slotine-li": (0.1, 1.0, 10.0, 100.0), "dnn": (0.1, 1.0, 10.0, 100.0),
    "pid-g": (0.1, 0.3, 0.6, 1.0), "ct-i": (0.1, 0.3, 0.6, 1.0),
    "ct-dob": (0.5, 1.0, 2.0, 4.0), "smc": (0.03, 0.1, 0.3, 1.0),
}
#: The tuning plant's stresses (module docstring): friction per τ_max,l (viscous per rad/s,
#: Coulomb), the measurement latency (s) and the encoder's counts per revolution.
TUNING_STRESS = {"viscous": 0.00125, "coulomb": 0.0025, "latency": 0.003,
                 "counts_per_rev": 2**14}
#: Tuning run length (s).
TUNING_DURATION = 3.0
#: Length of the raw-start admissibility runs (s): the raw start's blow-up comes in the
#: first steps.
RAW_START_DURATION = 1.0
#: A candidate is admissible when it saturates at most this fraction of the steps after 1 s.
MAX_SATURATION = 0.2
#: ... and the chosen one *meets* the criterion when every joint's RMS is within this (rad).
TRACK_BAND = 0.05
#: Controllers the search tunes (ct-nominal and dct-nominal reuse the exact model's scale:
#: on the tuning scenario's nominal plant the two are the same controller).
TUNED_CONTROLLERS: tuple[str, ...] = (
    "dnf", "dnn", "ct-exact", "ct-perturbed", "dct-exact", "dct-perturbed", "pd-g",
    "slotine-li", "pid-g", "ct-i", "ct-dob", "tdc", "smc",
)
#: The practitioners' baselines (docs/src/theory.md §9.12).
NEW_BASELINES: tuple[str, ...] = ("pid-g", "ct-i", "ct-dob", "tdc", "smc")
SEEDED = frozenset({"dnf", "ct-perturbed", "dct-perturbed", "slotine-li", "pid-g", "ct-i",
                    "ct-dob", "smc"})
_SETTLE = 1.0  # s: metrics after the first second


def tuning_reference(arm: Any) -> Any:
    """The tuning reference of an :class:`~nfdi.study.setup.ArmSetup` (module docstring)."""
    from nfdi.sim.reference import SinusoidReference

    robot = arm.robot
    lo, hi = robot.position_lower, robot.position_upper
    half = np.where(np.isfinite(hi - lo), 0.5 * (hi - lo), np.inf)
    amp = np.minimum(0.2, 0.4 * half)
    phases = np.linspace(np.pi / 2, 0.0, robot.n)
    centre = getattr(arm, "centre", None)  # the ArmSetup's (the middle of the joint range)
    if centre is None:
        centre = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
    return SinusoidReference(amp, np.full(robot.n, 1.7), phases=phases, offsets=centre)


def tuning_scenario(arm: Any, seed: int, *, raw_start: bool = False,
                    stressed: bool = True) -> Any:
    """The tuning scenario of an ArmSetup at its δ with the :data:`TUNING_STRESS` (``seed``
    recorded; ``stressed=False``: without them, the estimate search's plant); with
    ``raw_start`` the admissibility run: no soft start, :data:`RAW_START_DURATION` s."""
    stress = tuning_stress(arm.robot) if stressed else {}
    if raw_start:
        return arm.scenario(RAW_START_DURATION, reference=tuning_reference(arm),
                            saturate=True, seed=seed, soft_start=0.0,
                            name=f"tuning-raw-start-{arm.robot.name}", **stress)
    return arm.scenario(TUNING_DURATION, reference=tuning_reference(arm), saturate=True,
                        seed=seed, name=f"tuning-{arm.robot.name}", **stress)


def tuning_stress(robot: Any) -> dict[str, Any]:
    """The Scenario fields of :data:`TUNING_STRESS` on ``robot``."""
    from nfdi.sim.friction import JointFriction
    from nfdi.sim.sensor import Encoder

    effort = np.where(np.isfinite(robot.effort_limit), robot.effort_limit, 0.0)
    friction = JointFriction(viscous=tuple(TUNING_STRESS["viscous"] * effort),
                             coulomb=tuple(TUNING_STRESS["coulomb"] * effort))
    return {"joint_friction": friction, "measurement_latency": TUNING_STRESS["latency"],
            "encoder": Encoder(counts_per_rev=TUNING_STRESS["counts_per_rev"])}


def candidate_grid(controller: str) -> list[tuple[float, float | None]]:
    """The (s_c, second knob) candidates of ``controller``: 8 × 4, scale-major within each
    knob value (None: a controller without a second knob, 8 scales)."""
    values = SECOND_VALUES.get(family_of(controller))
    if values is None:
        return [(s, None) for s in CANDIDATES]
    return [(s, v) for v in values for s in CANDIDATES]


def run_metrics(result: Any, diverged: bool) -> dict[str, Any]:
    """Score inputs of one run: RMS after 1 s per joint, saturation fraction after 1 s."""
    t = result.t[:-1]
    after = t >= _SETTLE - 1e-9
    if diverged or not after.any():
        return {"diverged": True, "rms": None, "saturation": None,
                "diverged_at": float(result.t[-1])}
    e = (result.q - result.q_d)[:-1][after]
    return {"diverged": False, "rms": np.sqrt(np.mean(e * e, axis=0)).tolist(),
            "saturation": float(np.mean(result.saturated[after])), "diverged_at": None}


def _candidate_runs(arm: Any, controller: str, scale: float,
                    axis: float | None = None) -> list[dict[str, Any]]:
    """The scored runs of one candidate, and its raw-start runs (``"raw_start": True``)."""
    seeded = controller in SEEDED
    runs = [_one_run(arm, controller, scale, seed, raw_start=False, axis=axis)
            for seed in (SCORE_SEEDS if seeded else (None,))]
    raw = [_one_run(arm, controller, scale, seed, raw_start=True, axis=axis)
           for seed in (TUNING_SEEDS if seeded else (None,))]
    return runs + raw


def _one_run(arm: Any, controller: str, scale: float, seed: int | None, *,
             raw_start: bool, axis: float | None = None) -> dict[str, Any]:
    from nfdi.sim.closed_loop import simulate
    from nfdi.study.presets import gains_for

    scenario = tuning_scenario(arm, seed or 0, raw_start=raw_start)
    ctrl = arm.controller(controller, seed=seed, scenario=scenario,
                          **gains_for(arm, controller, scale, axis=axis))
    try:
        result, diverged = simulate(arm.robot, ctrl, scenario, progress=False), False
    except DivergenceError as exc:
        result, diverged = exc.partial_result, True
    if raw_start:
        return {"seed": seed, "raw_start": True, "diverged": diverged,
                "diverged_at": float(result.t[-1]) if diverged else None}
    return {"seed": seed, **run_metrics(result, diverged)}


@functools.lru_cache(maxsize=16)
def _tuning_arm(name: str) -> Any:
    """The ArmSetup of a suite arm with its defaults (one per process)."""
    from nfdi.study.setup import ArmSetup

    return ArmSetup(name)


def _candidate_summary(scale: float, runs: list[dict[str, Any]],
                       axis: float | None = None) -> dict[str, Any]:
    scored = [r for r in runs if not r.get("raw_start")]
    diverged = any(r["diverged"] for r in runs)
    score = math.inf if diverged else float(np.mean([np.mean(r["rms"]) for r in scored]))
    sat = None if diverged else max(r["saturation"] for r in scored)
    admissible = (not diverged) and sat <= MAX_SATURATION
    worst = None if diverged else max(max(r["rms"]) for r in scored)
    return {"scale": scale, "axis": axis, "score": score, "max_saturation": sat,
            "diverged": diverged,
            "admissible": admissible, "worst_joint_rms": worst,
            "tracks": admissible and worst <= TRACK_BAND, "runs": runs}


def choose(table: list[dict[str, Any]]) -> dict[str, Any]:
    """The chosen candidate: lowest score among the admissible ones with a margin — the next
    larger scale at the same second knob is admissible too (the largest candidate has no such
    evidence) —, else the lowest admissible score, else the lowest score."""
    margin = []
    for knob in dict.fromkeys(c.get("axis") for c in table):
        row = sorted((c for c in table if c.get("axis") == knob), key=lambda c: c["scale"])
        margin += [c for c, up in itertools.pairwise(row)
                   if c["admissible"] and up["admissible"]]
    pool = margin or [c for c in table if c["admissible"]] or table
    return min(pool, key=lambda c: c["score"])


def tune_one(arm_name: str, controller: str) -> dict[str, Any]:
    """The search for one (arm, controller): every candidate, the chosen scale, provenance."""
    t0 = time.perf_counter()
    arm = _tuning_arm(arm_name)
    family_of(controller)
    grid = candidate_grid(controller)
    table = [_candidate_summary(s, _candidate_runs(arm, controller, s, v), v) for s, v in grid]
    best = choose(table)
    knob = SECOND_AXIS.get(family_of(controller), (None,))[0]
    return {
        "arm": arm_name, "controller": controller, "scale": best["scale"],
        "axis": best["axis"], "axis_name": knob,
        "score": None if math.isinf(best["score"]) else best["score"],
        "meets": bool(best["tracks"]), "delta": arm.delta, "candidates": table,
        "candidate_count": len(set(grid)),
        "candidate_values": {"scale": list(CANDIDATES),
                             **({knob: list(SECOND_VALUES[family_of(controller)])}
                                if knob else {})},
        "seeds": list(SCORE_SEEDS) if controller in SEEDED else [],
        "raw_start_seeds": list(TUNING_SEEDS) if controller in SEEDED else [],
        "stress": dict(TUNING_STRESS),
        "duration": TUNING_DURATION, "wall_time": time.perf_counter() - t0,
        "date": _dt.date.today().isoformat(),
    }


def tune(arms: Sequence[str], controllers: Iterable[str] = TUNED_CONTROLLERS, *,
         executor: cf.Executor | None = None, out: str | Path | None = None,
         progress: bool = True) -> list[dict[str, Any]]:
    """Run :func:`tune_one` for every (arm, controller) on ``executor`` (default 2 processes).

    Each finished search is appended to ``out/tuning.jsonl`` (when ``out`` is given) at once.
    """
    return run_searches(tune_one, arms, controllers, executor=executor,
                        path=None if out is None else Path(out) / "tuning.jsonl",
                        progress=progress)


def run_searches(search: Any, arms: Sequence[str], controllers: Iterable[str], *,
                 executor: cf.Executor | None, path: Path | None,
                 progress: bool) -> list[dict[str, Any]]:
    """``search(arm, controller)`` for every pair on ``executor`` (default 2 processes), each
    record appended to ``path`` (JSON lines) as it finishes; the records in plan order."""
    jobs = [(a, c) for a in arms for c in controllers]
    own = executor is None
    pool = cf.ProcessPoolExecutor(max_workers=2) if own else executor
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
    results = []
    try:
        futures = {pool.submit(search, a, c): (a, c) for a, c in jobs}
        bar = _bar(len(futures), progress)
        for fut in cf.as_completed(futures):
            rec = fut.result()
            results.append(rec)
            if path is not None:
                with path.open("a") as fh:
                    fh.write(json.dumps(rec) + "\n")
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(f"{rec['arm']}/{rec['controller']} s={rec['scale']}")
        if bar is not None:
            bar.close()
    finally:
        if own:
            pool.shutdown()
    order = {(a, c): i for i, (a, c) in enumerate(jobs)}
    return sorted(results, key=lambda r: order[(r["arm"], r["controller"])])


def _bar(total: int, show: bool) -> Any:
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="tuning", unit="search")


def meets_criterion(rec: dict[str, Any]) -> bool:
    """Whether the chosen candidate of a search record meets the tracking criterion."""
    best = choose(rec["candidates"])
    if not best["admissible"]:
        return False
    return max(max(r["rms"]) for r in best["runs"] if not r.get("raw_start")) <= TRACK_BAND


def tuned_entries(results: Iterable[dict[str, Any]]) -> dict[str, dict[str, dict[str, Any]]]:
    """The tuned-table entries of these search records: {arm: {controller: {"scale", "score"
    (4 significant digits), "meets", "delta", and "axis" where the search had a second
    knob}}} (:mod:`nfdi.study.tuned_table`)."""
    table: dict[str, dict[str, Any]] = {}
    for rec in results:
        best = choose(rec["candidates"])
        score = None if math.isinf(best["score"]) else best["score"]
        entry = {"scale": best["scale"],
                 "score": None if score is None else float(f"{score:.4g}"),
                 "meets": meets_criterion(rec), "delta": rec["delta"]}
        if best.get("axis") is not None:
            entry["axis"] = best["axis"]
        table.setdefault(rec["arm"], {})[rec["controller"]] = entry
    return table


def source_checkout() -> Path | None:
    """The git checkout this nfdi runs from (its folder holds pyproject.toml and .git), or
    None for an installed nfdi."""
    root = Path(__file__).resolve().parents[2]
    if (root / "pyproject.toml").is_file() and (root / ".git").exists():
        return root
    return None


def code_commit() -> str | None:
    """The commit of the code that runs (``<hash>-dirty`` with uncommitted changes to tracked
    files), or None outside a git checkout."""
    import subprocess

    root = source_checkout()
    if root is None:
        return None
    try:
        head = subprocess.run(["git", "rev-parse", "--short=7", "HEAD"], cwd=root,
                              capture_output=True, text=True, timeout=30, check=True).stdout
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, capture_output=True, text=True, timeout=30,
                               check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return head.strip() + ("-dirty" if dirty.strip() else "")


def search_source(command: str) -> dict[str, Any]:
    """The provenance of a search run now by ``command``: commit, UTC date, nfdi's version."""
    from nfdi import __version__

    return {"command": command, "commit": code_commit(),
            "date": _dt.datetime.now(_dt.timezone.utc).date().isoformat(), "nfdi": __version__}
