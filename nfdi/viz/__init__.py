"""Seeing runs: offline 3-D HTML snapshots (meshcat) and the paper's figures (matplotlib).

- :func:`snapshot` — one self-contained HTML file replaying a Result (no server, no network);
- :func:`paper_figure`, :func:`torque_figure`, :func:`diagnostics_figure`,
  :func:`comparison_figure` — matplotlib Figures of Results; :func:`save_figure` writes them.
"""

from __future__ import annotations

import warnings

with warnings.catch_warnings():
    # meshcat imports its zmq server module (never started here), which warns on pyzmq ≥ 17
    warnings.filterwarnings("ignore", category=DeprecationWarning, module="meshcat")
    import meshcat  # noqa: F401

from nfdi.viz.meshcat_html import Snapshot, robot_from_result, snapshot, snapshot_html
from nfdi.viz.plots import (
    comparison_figure,
    diagnostics_figure,
    paper_figure,
    save_figure,
    torque_figure,
)

__all__ = [
    "Snapshot",
    "comparison_figure",
    "diagnostics_figure",
    "paper_figure",
    "robot_from_result",
    "save_figure",
    "snapshot",
    "snapshot_html",
    "torque_figure",
]
