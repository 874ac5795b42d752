"""(helper) The closed-loop runs the C++ benchmarks replay: the paper's experiment 1 on the
two-link arm and the benchmark suite's runs on its arms (nfdi.bench.suite), each with a fresh
DNF controller per call."""

from __future__ import annotations

import warnings
from typing import Any


def paper_run(seed: int, duration: float = 20.0) -> tuple[Any, Any, Any, Any]:
    """(arm setup, scenario, a fresh DNF controller, plant) of experiment 1."""
    from nfdi.study.setup import ArmSetup

    arm = ArmSetup.paper()
    scenario = arm.scenario(duration, experiment=1, seed=seed)
    return arm, scenario, arm.controller("dnf", seed=seed, scenario=scenario), arm.robot


def suite_run(arm: str, scenario: str, seed: int, duration: float) -> tuple[Any, Any, Any, Any]:
    """(arm setup, scenario, a fresh DNF controller, plant) of a suite run."""
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.study.runner import build_run

    spec = BenchSpec(arm, "dnf", scenario, seed, default_delta_of(arm), duration).run_spec()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_run(spec)


def make_run(arm: str, scenario: str, seed: int, duration: float) -> tuple[Any, Any, Any, Any]:
    """:func:`paper_run` for ``("two_link", "paper")``, else :func:`suite_run`."""
    if arm == "two_link" and scenario == "paper":
        return paper_run(seed, duration)
    return suite_run(arm, scenario, seed, duration)
