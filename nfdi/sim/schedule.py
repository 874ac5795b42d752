"""The plant input of a run: disturbance torques and payload changes as a piecewise-constant
schedule over the plant steps (docs/src/architecture.md, nfdi.sim).

The loop (:mod:`nfdi.sim.closed_loop`) holds the controller's torque over each period and
adds the schedule's τ_dist; a payload change swaps the plant's Robot from its first plant step.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from nfdi.sim.scenario import GRID_TOL, Scenario

__all__ = ["plant_schedule", "unique_plants"]


def plant_schedule(plant: Any, scenario: Scenario
                   ) -> list[tuple[int, int, np.ndarray | None, Any]]:
    """Piecewise-constant plant input: [(j_start, j_end, τ_dist or None, robot)] over plant steps.

    Plant step j covers [j h, (j+1) h); a window [start, end) holds the steps whose start time
    is in it; a payload change at t applies from the first step starting at or after t.
    """
    h, total = scenario.plant_step, scenario.n_steps * scenario.substeps

    def index(time_s: float) -> int:
        return min(total, int(np.ceil(time_s / h - GRID_TOL)))

    windows = [(index(d.start), index(d.end), np.array(d.torque)) for d in scenario.disturbances]
    plants, robot = [], plant
    for change in scenario.payload_changes:
        robot = change.apply(robot)
        plants.append((index(change.time), robot))
    cuts = sorted({0, total, *[w[0] for w in windows], *[w[1] for w in windows],
                   *[p[0] for p in plants]})
    schedule = []
    for a, b in itertools.pairwise(cuts):
        if a == b:
            continue
        active = [w[2] for w in windows if w[0] <= a < w[1]]
        tau_d = np.sum(active, axis=0) if active else None
        robot = plant
        for j, r in plants:
            if j <= a:
                robot = r
        schedule.append((a, b, tau_d, robot))
    return schedule


def unique_plants(schedule: list) -> list[Any]:
    """The distinct plant Robots of a schedule, in the order they first apply."""
    seen: list[Any] = []
    for *_, robot in schedule:
        if all(robot is not r for r in seen):
            seen.append(robot)
    return seen
