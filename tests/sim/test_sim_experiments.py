"""Tests of nfdi.sim.experiments (the paper's experiments with the DNF controller)."""

from __future__ import annotations

import json

import pytest

from nfdi.errors import ConfigError
from nfdi.sim.experiments import run_paper_experiment


def test_experiment_one_runs_and_tracks():
    """Experiment 1 completes, its metrics are JSON, and the error shrinks after the start."""
    result, metrics = run_paper_experiment(1, seed=0, progress=False)
    json.dumps(metrics, allow_nan=False)
    assert result.meta["status"] == "completed" and result.t[-1] == pytest.approx(60.0)
    assert result.meta["controller"]["type"] == "DNFController"
    assert result.meta["nominal_robot"]["modifications"] == []
    assert "x_hat" in result.diagnostics and "dnf_state" in metrics
    first, last = metrics["windows"]["first_40s"]["rms"], metrics["windows"]["last_10s"]["rms"]
    assert all(b < 0.5 * a for a, b in zip(first, last, strict=True))  # converges (issue 4)
    # the tuned DNF law tracks to ~1 mrad (1.34, 1.06 mrad measured); 3 mrad leaves room for
    # platform round-off while still failing for a controller without learning (~25-70 mrad)
    assert max(last) < 3e-3
    assert all(t is not None for t in metrics["disturbances"][0]["recovery_time"])
    assert metrics["prediction_error"]["steps"] == 3000


def test_learning_is_what_makes_experiment_one_precise():
    """With learning off (Ŵ ≡ 0) the last-10-s error is over 5× that of the default law."""
    from nfdi.control.gains import DNFGains

    _, learned = run_paper_experiment(1, seed=0, progress=False)
    _, frozen = run_paper_experiment(1, seed=0, progress=False,
                                     gains=DNFGains.tuned(learning_law="off"))
    a, b = learned["windows"]["last_10s"]["rms"], frozen["windows"]["last_10s"]["rms"]
    assert all(y > 5 * x for x, y in zip(a, b, strict=True))


def test_experiment_two_switching_variant_changes_the_plant_at_30_s():
    """Experiment 2's switching variant records the nominal and the 10.25-kg plant."""
    result, _ = run_paper_experiment(2, variant="payload_switch", progress=False)
    plants = result.meta["plants"]
    assert len(plants) == 2 and plants[0]["modifications"] == []
    assert plants[1]["modifications"][0]["args"]["mass"] == 10.25
    assert result.meta["scenario"]["payload_changes"][0]["time"] == 30.0


def test_bad_variants_raise_config_error():
    """An unknown variant, or a payload variant for experiment 1, raises ConfigError."""
    with pytest.raises(ConfigError, match="variant must be one of"):
        run_paper_experiment(2, variant="heavy")
    with pytest.raises(ConfigError, match="experiment 2 only"):
        run_paper_experiment(1, variant="payload_switch")
