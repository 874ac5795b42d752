"""Scenario(record_every=k): a sparse Result, metrics streamed over every step (exact)."""

from __future__ import annotations

import numpy as np
import pytest
from sim_testing import ConstantController

from nfdi.control.dnf import DNFController
from nfdi.control.gains import DNFGains
from nfdi.errors import ConfigError
from nfdi.fuzzy import extract_sector_model
from nfdi.sim import recording
from nfdi.sim.closed_loop import simulate
from nfdi.sim.metrics import metrics_record
from nfdi.sim.scenario import paper_experiment


def _leaves(tree, path=""):
    """(path, value) of every leaf of a nested dict/list."""
    if isinstance(tree, dict):
        for key, value in tree.items():
            yield from _leaves(value, f"{path}.{key}")
    elif isinstance(tree, list):
        for i, value in enumerate(tree):
            yield from _leaves(value, f"{path}[{i}]")
    else:
        yield path, tree


@pytest.fixture(scope="module")
def runs(two_link):
    model = extract_sector_model(two_link, delta=0.02, premises="paper", samples=512)
    priors = model.rule_priors(0.5, seed=0)
    scenario = paper_experiment(1).replace(duration=45.0)  # disturbance [20, 25] s

    def run(every):
        ctrl = DNFController(model, priors, DNFGains.paper(alpha_M="estimate"))
        return simulate(two_link, ctrl, scenario.replace(record_every=every), progress=False)

    return run(1), run(7)


def test_sparse_record_keeps_every_kth_step_of_the_same_run(runs):
    """States, torques and diagnostics at k = 0, 7, 14, … and the last state, bit for bit."""
    full, sparse = runs
    K = full.n_steps
    idx = np.append(np.arange(0, K, 7), K)
    np.testing.assert_array_equal(sparse.t, full.t[idx])
    np.testing.assert_array_equal(sparse.q, full.q[idx])
    np.testing.assert_array_equal(sparse.qd_d, full.qd_d[idx])
    np.testing.assert_array_equal(sparse.u, full.u[idx[:-1]])
    np.testing.assert_array_equal(sparse.tau_dist, full.tau_dist[idx[:-1]])
    np.testing.assert_array_equal(sparse.diagnostics["x_hat"], full.diagnostics["x_hat"][idx[:-1]])
    assert sparse.meta["record_every"] == 7 and sparse.n_steps == len(idx) - 1


def test_streamed_metrics_equal_the_full_recordings(runs):
    """Every metric but the (wall-clock) step times equals metrics_record of the full run."""
    full, sparse = runs
    expected, got = metrics_record(full), metrics_record(sparse)
    assert got is sparse.meta["metrics"]
    exp_leaves, got_leaves = dict(_leaves(expected)), dict(_leaves(got))
    assert exp_leaves.keys() == got_leaves.keys()
    assert expected["disturbances"][0]["recovery_time_max"] is not None  # recovery exercised
    assert any(v is not None for v in expected["settling"]["time"])
    for path, value in exp_leaves.items():
        if path.startswith(".step_time"):
            continue
        if isinstance(value, float):
            assert got_leaves[path] == pytest.approx(value, rel=1e-9, abs=1e-15), path
        else:
            assert got_leaves[path] == value, path


def test_record_every_is_validated_and_long_runs_print_an_estimate(two_link, monkeypatch,
                                                                   capsys, runs):
    with pytest.raises(ConfigError, match="record_every must be an integer ≥ 1"):
        paper_experiment(1).replace(record_every=0)
    monkeypatch.setattr(recording, "LONG_RUN_STEPS", 10)
    simulate(two_link, ConstantController(2),
             paper_experiment(1).replace(duration=1.0, disturbances=(), record_every=5),
             progress=False)
    assert "recording every 5th step: about" in capsys.readouterr().err
