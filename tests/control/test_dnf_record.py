"""The DNF's own record of its diagnostics equals ``diagnostics()`` stacked after every step."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.control.dnf import DIAGNOSTIC_KEYS, DNFController
from nfdi.control.gains import DNFGains
from nfdi.fuzzy import extract_sector_model
from nfdi.sim import paper_experiment, simulate, simulate_many
from nfdi.sim.recording import Recording

# one machine, one run: the record derives each array with the same elementwise operations as
# diagnostics(), so the two agree bit for bit (no tolerance)
pytestmark = pytest.mark.roundoff

DELTA = 0.02


@pytest.fixture(scope="module")
def model(two_link):
    return extract_sector_model(two_link, delta=DELTA, premises="paper")


def stacked_diagnostics_run(monkeypatch, run):
    """``run()`` with the record made of ``diagnostics()`` after every step (the plain path)."""
    with monkeypatch.context() as patch:
        patch.setattr(Recording, "_controller_record", lambda self, rows: False)
        return run()


def assert_same_record(fast, plain):
    assert list(fast.diagnostics) == list(plain.diagnostics) == list(DIAGNOSTIC_KEYS)
    for key, value in plain.diagnostics.items():
        assert fast.diagnostics[key].dtype == value.dtype, key
        assert fast.diagnostics[key].shape == value.shape, key
        assert np.array_equal(fast.diagnostics[key], value), key
    for name in ("q", "qd", "u", "saturated"):
        assert np.array_equal(getattr(fast, name), getattr(plain, name)), name


CASES = {
    # the default law: learning with Y(k−1), anti-windup, realignment after a clip
    "default": (DNFGains(), dict(saturate=True, effort_limit=40.0)),
    # learning with Y(k) (‖Ŵ‖ taken inside the step), W_0 ≠ 0, the adaptive VSC
    "current": (DNFGains(learning_regressor="current", vsc_adaptation="adaptive"), {}),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_record_equals_stacked_diagnostics(model, monkeypatch, case):
    gains, fields = CASES[case]
    scenario = paper_experiment(1).replace(duration=1.0, disturbances=(), **fields)
    priors = model.rule_priors(0.5, seed=0)
    w0 = None
    if case == "current":
        w0 = 0.01 * np.random.default_rng(3).standard_normal((2, DNFController(
            model, priors).nr))

    def run():
        return simulate(model.robot, DNFController(model, priors, gains, W0=w0), scenario,
                        progress=False)

    fast = run()
    plain = stacked_diagnostics_run(monkeypatch, run)
    assert_same_record(fast, plain)
    if case == "default":
        assert fast.saturated.any()  # the clip and the frozen learning are exercised
        assert fast.diagnostics["learning_frozen"].any()


def test_record_of_a_state_outside_the_box(model, monkeypatch):
    """Premises clipped at their bounds and steps outside the box are counted as before."""
    scenario = paper_experiment(1).replace(duration=0.4, x0=(3.3, 3.3, 30.0, -30.0),
                                           disturbances=())
    priors = model.rule_priors(0.5, seed=1)

    def run():
        with pytest.warns(UserWarning):
            return simulate(model.robot, DNFController(model, priors), scenario,
                            progress=False)

    fast = run()
    plain = stacked_diagnostics_run(monkeypatch, run)
    assert_same_record(fast, plain)
    assert fast.diagnostics["outside_box"][-1] > 0 and fast.diagnostics["premise_clipped"].any()


def test_batched_runs_keep_the_record(model, monkeypatch):
    scenario = paper_experiment(1).replace(duration=0.4, disturbances=())

    def run():
        return simulate_many(model.robot, [DNFController(model, model.rule_priors(0.5, seed=s))
                                           for s in range(2)], scenario, progress=False)

    for fast, plain in zip(run(), stacked_diagnostics_run(monkeypatch, run), strict=True):
        assert_same_record(fast, plain)


class ReportsMore(DNFController):
    """A DNF that reports one more key: its own diagnostics() is what the loop records."""

    def diagnostics(self):
        return {**super().diagnostics(), "extra": 1.0}


def test_a_subclass_reporting_more_is_recorded_by_its_diagnostics(model):
    """(A wrapper's keys: tests/control/test_latency_predictor.py, predicted_state.)"""
    scenario = paper_experiment(1).replace(duration=0.2, disturbances=())
    priors = model.rule_priors(0.5, seed=0)
    ctrl = ReportsMore(model, priors)
    assert ctrl.diagnostics_record(4) is None
    result = simulate(model.robot, ctrl, scenario, progress=False)
    assert set(result.diagnostics) == {*DIAGNOSTIC_KEYS, "extra"}
    assert DNFController(model, priors).diagnostics_record(4) is not None
