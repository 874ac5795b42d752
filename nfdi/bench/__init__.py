"""The benchmark suite (``nfdi bench``): every controller on every arm under the same stresses.

    from nfdi.bench import plan, run_bench
    records = run_bench(plan(tier="quick"), out="bench-quick", workers=2)

Built on the study layer (each run is a :class:`~nfdi.study.runner.RunSpec` run by
:func:`~nfdi.study.runner.run_many`, with the arm's gain presets of
:mod:`nfdi.study.presets`), below the command line (docs/src/architecture.md):

- :mod:`nfdi.bench.suite` — the suite's arms, controllers, stresses and seeds: its plan;
- :mod:`nfdi.bench.runs` — running a plan, each run's figures, the saved records;
- :mod:`nfdi.bench.step_times` — the single-process step-time pass;
- :mod:`nfdi.bench.tuning` — the equal-budget gain tuning search (``nfdi bench --retune``),
  which writes the tuned table :mod:`nfdi.study.presets` reads;
- :mod:`nfdi.bench.leaderboard` — runs.csv, summary.csv, the leaderboard (Markdown, LaTeX);
- :mod:`nfdi.bench.report` — every output of a suite, with the self-contained report.html.

The suite's committed results (the full default run) are in ``docs/data/bench/``.
"""

from nfdi.bench.runs import bench_record, load_records, run_bench, run_metrics
from nfdi.bench.step_times import step_time_markdown, step_times
from nfdi.bench.suite import (
    ARMS,
    CONTROLLERS,
    DELTAS,
    QUICK,
    SCENARIOS,
    BenchSpec,
    plan,
    scenario_fields,
    suite_robot,
)

__all__ = [
    "ARMS",
    "CONTROLLERS",
    "DELTAS",
    "QUICK",
    "SCENARIOS",
    "BenchSpec",
    "bench_record",
    "load_records",
    "plan",
    "run_bench",
    "run_metrics",
    "scenario_fields",
    "step_time_markdown",
    "step_times",
    "suite_robot",
]
