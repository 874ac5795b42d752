"""Seeing runs: figures (matplotlib) and offline 3-D HTML snapshots (meshcat).

- :func:`plot` (also ``Result.plot()``) and :func:`compare` — the figure of one run or of
  several overlaid: tracking errors, positions, torques with their limits, DNF diagnostics;
- :func:`paper_figure`, :func:`torque_figure`, :func:`diagnostics_figure`,
  :func:`comparison_figure` — the figure functions behind them; :func:`save_figure` writes
  PNG and PDF; :mod:`nfdi.viz.style` — the one style every figure uses;
- :func:`snapshot` — one self-contained HTML file replaying a Result (no server, no network).
"""

from __future__ import annotations

import warnings

with warnings.catch_warnings():
    # meshcat imports its zmq server module (never started here), which warns on pyzmq ≥ 17
    warnings.filterwarnings("ignore", category=DeprecationWarning, module="meshcat")
    import meshcat  # noqa: F401

from nfdi.viz.compare import compare, plot
from nfdi.viz.diagnostics import diagnostics_figure
from nfdi.viz.meshcat_html import Snapshot, robot_from_result, snapshot, snapshot_html
from nfdi.viz.plots import comparison_figure, paper_figure, save_figure, torque_figure
from nfdi.viz.style import controller_style

__all__ = [
    "Snapshot",
    "compare",
    "comparison_figure",
    "controller_style",
    "diagnostics_figure",
    "paper_figure",
    "plot",
    "robot_from_result",
    "save_figure",
    "snapshot",
    "snapshot_html",
    "torque_figure",
]
