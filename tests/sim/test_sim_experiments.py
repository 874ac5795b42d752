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
    assert all(b < a for a, b in zip(first, last, strict=True))
    assert metrics["prediction_error"]["steps"] == 3000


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
