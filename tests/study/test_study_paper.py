"""Tests of nfdi.study.paper (the paper's experiments with the DNF controller)."""

from __future__ import annotations

import json
import math

import pytest

from nfdi.errors import ConfigError
from nfdi.study.paper import run_paper_experiment

pytestmark = pytest.mark.roundoff  # three digits of RMS after 60-s closed loops (golden)

#: ``nfdi reproduce``'s last-10-s RMS tracking error [rad] (joint 1, joint 2), to 3 digits,
#: with its defaults (seed 0, the paper's premises, DNFGains.tuned(), unsaturated).
GOLDEN_LAST_10S_RMS = {1: (1.34e-3, 1.06e-3), 2: (9.53e-4, 6.89e-4)}


@pytest.fixture(scope="module")
def experiment_one():
    """(result, metrics) of experiment 1 with ``nfdi reproduce``'s defaults, run once."""
    return run_paper_experiment(1, seed=0, progress=False)


def assert_three_digits(values, golden):
    """Each value rounds to its golden figure: off by under half a unit of the 3rd digit."""
    assert len(values) == len(golden)
    for v, g in zip(values, golden, strict=True):
        half_unit = 0.5e-2 * 10 ** math.floor(math.log10(g))
        assert v == pytest.approx(g, rel=half_unit / g, abs=0), (values, golden)


def test_reproduce_figures_are_pinned_to_three_digits(experiment_one):
    """Experiments 1 and 2 reproduce nfdi's published last-10-s RMS to 3 significant digits."""
    assert_three_digits(experiment_one[1]["windows"]["last_10s"]["rms"],
                        GOLDEN_LAST_10S_RMS[1])
    _, metrics = run_paper_experiment(2, seed=0, progress=False)
    assert_three_digits(metrics["windows"]["last_10s"]["rms"], GOLDEN_LAST_10S_RMS[2])


def test_experiment_one_runs_and_tracks(experiment_one):
    """Experiment 1 completes, its metrics are JSON, and the error shrinks after the start."""
    result, metrics = experiment_one
    json.dumps(metrics, allow_nan=False)
    assert result.meta["status"] == "completed" and result.t[-1] == pytest.approx(60.0)
    assert result.meta["controller"]["kind"] == "dnf"
    assert result.meta["nominal_robot"]["modifications"] == []
    assert "x_hat" in result.diagnostics and "dnf_state" in metrics
    first, last = metrics["windows"]["first_40s"]["rms"], metrics["windows"]["last_10s"]["rms"]
    assert all(b < 0.5 * a for a, b in zip(first, last, strict=True))  # converges
    # the tuned DNF law tracks to ~1 mrad (1.34, 1.06 mrad measured); 3 mrad leaves room for
    # platform round-off while still failing for a controller without learning (~25-70 mrad)
    assert max(last) < 3e-3
    assert all(t is not None for t in metrics["disturbances"][0]["recovery_time"])
    assert metrics["prediction_error"]["steps"] == 3000


def test_learning_is_what_makes_experiment_one_precise(experiment_one):
    """With learning off (Ŵ ≡ 0) the last-10-s error is over 5× that of the default law."""
    from nfdi.control.gains import DNFGains

    _, learned = experiment_one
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
