"""The benchmark suite's definition: arms, controllers, stresses, seeds — its plan of runs.

    from nfdi.bench import plan, run_bench
    records = run_bench(plan(tier="quick"), out="bench-quick", workers=2)

Every run is a :class:`~nfdi.study.runner.RunSpec` of the study layer: the arm is an
:class:`~nfdi.study.setup.ArmSetup` at the cell's δ (one sector model per arm, extracted once
into ``out/models`` and re-timed for every δ), the controller comes from the registry with
the arm's gain presets (:mod:`nfdi.study.presets`), and :func:`~nfdi.study.runner.run_many`
runs, resumes and writes them.

Scenarios: :data:`~nfdi.bench.stresses.SCENARIO_TABLE` (:mod:`nfdi.bench.stresses`), each the
same physical stress for every controller — name, definition in physical units, parameters —
rendered by :func:`~nfdi.bench.stresses.scenario_table_markdown` into the leaderboard. A
registered ``X+pred`` alias (X told the scenario's latency: the state predictor on its own
model) runs only in the latency scenarios, an ``X+obs`` alias (X with the velocity estimate)
and ``dnf-raw`` (the DNF without the estimate its default runs on an encoder) only in
``encoder``; the plan adds every such alias of a listed X (``variants=False``: exactly the
listed rows), and the leaderboard counts the better of X and its variant
(:mod:`nfdi.bench.leaderboard`).

Seeds: the model perturbation (priors, perturbed models: 50 %) and the noise draw; a
controller that depends on neither (``ct-exact``, ``pd-g``, ``dnn``, ...) runs once per
cell outside the ``noise`` scenario. :mod:`nfdi.bench.runs` runs a plan (each record holds
:func:`~nfdi.bench.runs.run_metrics` as ``summary``), :mod:`nfdi.bench.step_times` times the
controllers, :mod:`nfdi.bench.leaderboard` and :mod:`nfdi.bench.report` write the tables.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nfdi.bench.stresses import (
    LATENCIES,
    SCENARIOS,
    canonical_scenario,
    moving_mass,
    plant_options,
    scenario_fields,
)
from nfdi.errors import ConfigError

__all__ = [
    "ARMS",
    "CONTROLLERS",
    "DELTAS",
    "QUICK",
    "SCENARIOS",
    "BenchSpec",
    "default_delta_of",
    "moving_mass",
    "plan",
    "scenario_fields",
    "suite_robot",
    "variant_of",
    "with_variants",
]

ARMS: tuple[str, ...] = ("two_link", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100")
CONTROLLERS: tuple[str, ...] = (
    "dnf", "dnn", "dnn-1ms", "ct-exact", "ct-nominal", "ct-perturbed", "dct-exact",
    "dct-perturbed", "pd-g", "slotine-li", "slotine-li-1ms",
    "pid-g", "ct-i", "ct-dob", "tdc", "smc", "dnf-hand",
)
#: Rows of the arms with hand-tuned gains only (two_link: the suite's other rows take the
#: rule's tuned gains there, ``ArmSetup(hand_tuned=False)``).
HAND_ROWS = {"dnf-hand": ("two_link",)}
#: δ of the sweep (s).
DELTAS: tuple[float, ...] = (0.001, 0.002, 0.005, 0.01, 0.02)
DURATION = 10.0
#: Variant suffixes and the scenarios their rows run in (any registered ``X+pred`` / ``X+obs`` /
#: ``X-raw``; ``dnf-raw``, the DNF without the velocity estimate its default runs on an
#: encoder, is the encoder scenario's "without" for the DNF).
VARIANT_SCENARIOS: dict[str, tuple[str, ...]] = {"+pred": tuple(LATENCIES), "+obs": ("encoder",),
                                                 "-raw": ("encoder",)}
QUICK = {"arms": ("two_link", "ur5", "panda"), "controllers": ("dnf", "ct-perturbed", "pd-g"),
         "scenarios": ("nominal", "payload"), "seeds": 2, "duration": 3.0}


@functools.lru_cache(maxsize=32)
def suite_robot(name: str) -> Any:
    """The Robot of a suite arm name (``load_robot``, loaded once per process)."""
    from nfdi.study.setup import load_robot

    return load_robot(name)


def default_delta_of(arm: str) -> float:
    """The default δ of a suite arm (:func:`nfdi.study.setup.default_delta`)."""
    from nfdi.study.setup import default_delta

    return default_delta(suite_robot(arm))


@dataclass(frozen=True)
class BenchSpec:
    """One run of the suite (δ is the cell's: the controller's own, except for ``-1ms``)."""

    arm: str
    controller: str
    scenario: str
    seed: int | None
    delta: float
    duration: float = DURATION
    polish: bool = True  # False: DNF sector models without the bound polish (quick tier)

    @property
    def key(self) -> str:
        """File-name key, e.g. ``ur5-nominal-dnf-d5ms-T10-s3``."""
        s = "" if self.seed is None else f"-s{self.seed}"
        p = "" if self.polish else "-unpolished"
        return (f"{self.arm}-{self.scenario}-{self.controller}-d{self.delta * 1e3:g}ms"
                f"-T{self.duration:g}{s}{p}")

    def run_spec(self, model_cache: str | Path | None = None) -> Any:
        """The study layer's :class:`~nfdi.study.runner.RunSpec` of this run."""
        from nfdi.study.runner import RunSpec

        arm: dict[str, Any] = {"delta": self.delta, "polish": self.polish}
        if self.arm in HAND_ROWS["dnf-hand"]:  # the rule's gains beside the dnf-hand row
            arm["hand_tuned"] = False
        if model_cache is not None:
            arm["model_cache"] = str(model_cache)
        plant = plant_options(suite_robot(self.arm), self.scenario)
        labels = {"arm": self.arm, "scenario": self.scenario, "bench_delta": self.delta,
                  "duration": self.duration, "polish": self.polish,
                  "default_delta": default_delta_of(self.arm)}
        fields = scenario_fields(suite_robot(self.arm), self.scenario, self.delta, self.duration,
                                 arm=self.arm)
        return RunSpec(self.arm, self.controller, seed=self.seed,
                       scenario={"duration": self.duration, **fields}, arm=arm, plant=plant,
                       labels=labels, key=self.key)


# ---------------------------------------------------------------------- plan
def plan(arms: Sequence[str] | None = None, controllers: Sequence[str] | None = None,
         scenarios: Sequence[str] | None = None, seeds: int | None = None, *,
         tier: str = "full", duration: float | None = None, variants: bool = True
         ) -> list[BenchSpec]:
    """The runs of a suite, ordered scenario-major (the δ sweep last), each once.

    ``tier="quick"`` fills every unset argument from :data:`QUICK` and builds the DNF's sector
    models without the bound polish (seconds, not minutes: its DNF numbers are not the full
    tier's); ``"full"`` from :data:`ARMS`, :data:`CONTROLLERS`, :data:`SCENARIOS`, 5 seeds,
    T = 10 s. The controllers, given or not, are followed by their registered variants
    (:func:`with_variants`; ``controllers=["dnf"]`` with a latency scenario also runs
    ``dnf+pred``) unless ``variants`` is False (exactly the listed rows; a variant named in
    ``controllers`` runs either way). A variant (``X+pred``, ``X+obs``, ``X-raw``) runs only
    in its scenarios (:data:`VARIANT_SCENARIOS`). A δ-sweep run at the
    arm's default δ is the nominal scenario's run (one key). An earlier suite's scenario name
    (``delay``) is taken as today's (``delay-1-period``).
    """
    if tier not in ("quick", "full"):
        raise ConfigError(f"tier must be 'quick' or 'full', got {tier!r}")
    base = QUICK if tier == "quick" else {"arms": ARMS, "controllers": CONTROLLERS,
                                          "scenarios": SCENARIOS, "seeds": 5,
                                          "duration": DURATION}
    arms = tuple(base["arms"] if arms is None else arms)
    listed = tuple(base["controllers"] if controllers is None else controllers)
    ctrls = with_variants(listed) if variants else listed
    scens = tuple(dict.fromkeys(canonical_scenario(s) for s in
                                (base["scenarios"] if scenarios is None else scenarios)))
    k = int(base["seeds"] if seeds is None else seeds)
    T = float(base["duration"] if duration is None else duration)
    _check_plan(ctrls, scens, k)
    specs = [s for scen in scens for arm in arms for ctrl in ctrls
             for s in _cell(arm, ctrl, scen, k, T)]
    if tier == "quick":
        specs = [dataclasses.replace(s, polish=False) for s in specs]
    seen: set[str] = set()
    return [s for s in specs if not (s.key in seen or seen.add(s.key))]


def _check_plan(controllers: Sequence[str], scenarios: Sequence[str], seeds: int) -> None:
    from nfdi.study.registry import base_name

    bad = [s for s in scenarios if s not in SCENARIOS]
    if bad:
        raise ConfigError(f"unknown scenarios {bad}; valid: {', '.join(SCENARIOS)}")
    if seeds < 1:
        raise ConfigError(f"seeds must be ≥ 1, got {seeds}")
    for name in controllers:
        base_name(name)  # unknown names: ConfigError listing the registered ones


def _cell(arm: str, ctrl: str, scen: str, k: int, T: float) -> list[BenchSpec]:
    from nfdi.study.registry import is_seeded

    if arm not in HAND_ROWS.get(ctrl, (arm,)):
        return []  # a hand-tuned row of another arm
    variant = variant_of(ctrl)
    if variant is not None and scen not in VARIANT_SCENARIOS[variant[1]]:
        return []  # X+pred in the latency scenarios only, X+obs and X-raw in encoder only
    seeds: Iterable[int | None] = range(k) if (is_seeded(ctrl) or scen == "noise") else [None]
    own = default_delta_of(arm)
    if scen != "delta-sweep":
        return [BenchSpec(arm, ctrl, scen, s, own, T) for s in seeds]
    if ctrl.endswith("-1ms"):
        return []  # its δ is fixed
    return [BenchSpec(arm, ctrl, "nominal", s, d, T) for d in DELTAS for s in seeds]


# ---------------------------------------------------------------------- variants
def variant_of(name: str) -> tuple[str, str] | None:
    """(X, suffix) of a variant name ``X+pred`` / ``X+obs`` / ``X-raw``
    (:data:`VARIANT_SCENARIOS`), else None."""
    for suffix in VARIANT_SCENARIOS:
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[:-len(suffix)], suffix
    return None


def with_variants(controllers: Sequence[str]) -> tuple[str, ...]:
    """``controllers`` followed by every registered variant (``X+pred``, ``X+obs``, ``X-raw``)
    of one of them, in registration order."""
    from nfdi.study.registry import available_controllers

    listed = tuple(controllers)
    extra = [name for name in available_controllers()
             if name not in listed and (v := variant_of(name)) is not None and v[0] in listed]
    return listed + tuple(extra)
