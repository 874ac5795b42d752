"""Result.plot() and nfdi.viz.compare: a run's figure, and several runs overlaid, by name."""

from __future__ import annotations

import pytest
from matplotlib.figure import Figure
from viz_helpers import synthetic_result

from nfdi.errors import ConfigError
from nfdi.viz import compare
from nfdi.viz.compare import run_labels


def test_result_plot_draws_every_kind(two_link):
    """result.plot(kind) gives the errors, positions and torques figures of the run."""
    r = synthetic_result(two_link, 2.0)
    titles = {kind: r.plot(kind)._suptitle.get_text()
              for kind in ("errors", "positions", "torques")}
    assert titles["errors"].startswith("synthetic — tracking errors")
    assert "joint positions" in titles["positions"] and "joint torques" in titles["torques"]
    assert isinstance(r.plot(window="all", zoom=False), Figure)
    with pytest.raises(ConfigError, match="errors, positions, torques, diagnostics"):
        r.plot("bode")


def test_compare_labels_runs_by_controller_and_delta(two_link):
    """compare([r1, r2]) overlays the runs, labelled by controller (δ where names repeat)."""
    a, b = synthetic_result(two_link, 2.0), synthetic_result(two_link, 2.0)
    a.meta.update(controller_name="dnf", scenario={"delta": 0.02, "duration": 2.0})
    b.meta.update(controller_name="pd-g", scenario={"delta": 0.02, "duration": 2.0})
    fig = compare([a, b])
    assert [ln.get_label() for ln in fig.axes[0].get_lines()[:2]] == ["dnf", "pd-g"]
    assert "dnf vs pd-g · δ = 20 ms" in fig._suptitle.get_text()
    c = synthetic_result(two_link, 2.0)
    c.meta.update(controller_name="dnf", scenario={"delta": 0.005})
    assert run_labels([a, c]) == ["dnf (δ = 20 ms)", "dnf (δ = 5 ms)"]
    assert run_labels([a, a]) == ["dnf (δ = 20 ms) #1", "dnf (δ = 20 ms) #2"]
    with pytest.raises(ConfigError, match="2 results and 1 labels"):
        compare([a, b], labels=["x"])
