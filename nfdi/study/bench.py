"""Former location of the benchmark suite, now the package :mod:`nfdi.bench` (deprecated:
kept until nfdi 0.2.0).

``from nfdi.study.bench import plan`` still works, with a DeprecationWarning: every name of
the former module (private ones included) is found in :mod:`nfdi.bench.suite`,
:mod:`nfdi.bench.runs` or :mod:`nfdi.bench.step_times`.
"""

import warnings
from typing import Any

from nfdi.bench import runs as _runs
from nfdi.bench import step_times as _step_times
from nfdi.bench import suite as _suite
from nfdi.bench.runs import bench_record, load_records, run_bench, run_metrics
from nfdi.bench.step_times import step_times
from nfdi.bench.suite import (
    ARMS,
    CONTROLLERS,
    DELTAS,
    SCENARIOS,
    BenchSpec,
    plan,
    scenario_fields,
    suite_robot,
)

warnings.warn("nfdi.study.bench is deprecated (kept until nfdi 0.2.0): import from nfdi.bench "
              "(nfdi.bench.suite, nfdi.bench.runs, nfdi.bench.step_times)",
              DeprecationWarning, stacklevel=2)

__all__ = ["ARMS", "CONTROLLERS", "DELTAS", "SCENARIOS", "BenchSpec", "bench_record",
           "load_records", "plan", "run_bench", "run_metrics", "scenario_fields", "step_times",
           "suite_robot"]


def __getattr__(name: str) -> Any:
    for module in (_suite, _runs, _step_times):
        if hasattr(module, name):
            return getattr(module, name)
    raise AttributeError(f"module 'nfdi.study.bench' has no attribute {name!r}")
