"""Tests of nfdi.sim.metrics on synthetic signals with known values and on simulated runs."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sim_testing import ConstantController

from nfdi import Robot
from nfdi.sim import Disturbance, Result, Scenario, simulate
from nfdi.sim.metrics import (
    compute_metrics,
    metrics_record,
    moving_rms,
    one_step_prediction_error,
    recovery_time,
    window_stats,
)
from nfdi.sim.reference import SinusoidReference

DELTA = 0.02


def synthetic(e, u=None, step_time=None, diagnostics=None, disturbances=()):
    """A Result with q_d = 0 and q = e (K+1, n), on t = k δ."""
    e = np.asarray(e, dtype=float)
    K = e.shape[0] - 1
    n = e.shape[1]
    sc = Scenario(K * DELTA, disturbances=disturbances,
                  reference=SinusoidReference(np.zeros(n), np.ones(n)))
    return Result(
        t=np.arange(K + 1) * DELTA, q=e, qd=np.zeros_like(e), q_d=np.zeros_like(e),
        qd_d=np.zeros_like(e), u=np.zeros((K, n)) if u is None else u,
        tau_dist=np.zeros((K, n)), saturated=np.zeros(K, dtype=bool),
        step_time=np.full(K, 1e-4) if step_time is None else step_time,
        diagnostics=diagnostics or {}, meta={"scenario": sc.to_dict(), "status": "completed"},
    ), sc


def test_window_rms_and_max_of_a_sine():
    """RMS of A sin(ωt) over whole periods is A/√2, max A; windows clip to the run."""
    t = np.arange(3001) * DELTA
    w = 2 * np.pi / 0.8  # period 0.8 s: the peaks fall on the 20-ms grid
    e = np.stack([2.0 * np.sin(w * t), 0.5 * np.cos(w * t)], axis=1)
    stats = window_stats(t, e, 8.0, 16.0)
    np.testing.assert_allclose(stats["rms"], [2.0 / np.sqrt(2), 0.5 / np.sqrt(2)], rtol=2e-3)
    np.testing.assert_allclose(stats["max"], [2.0, 0.5], rtol=1e-12)
    assert stats["samples"] == 401
    clipped = window_stats(t, e, 50.0, 100.0)
    assert clipped["window"] == [50.0, 60.0] and clipped["samples"] == 501
    empty = window_stats(t, e, 70.0, 80.0)
    assert empty["samples"] == 0 and empty["rms"] is None


def test_moving_rms_equals_brute_force():
    """The cumulative-sum moving RMS equals the RMS of each trailing window."""
    rng = np.random.default_rng(0)
    e = rng.normal(size=(40, 2))
    out = moving_rms(e, 7)
    assert np.all(np.isnan(out[:6]))
    for i in range(6, 40):
        np.testing.assert_allclose(out[i], np.sqrt(np.mean(e[i - 6 : i + 1] ** 2, axis=0)))


def test_recovery_time_of_a_step_error():
    """Error 1 rad until t = 27 s, 1 mrad otherwise, disturbance [20, 25]: recovery 3.0 s."""
    t = np.arange(3001) * DELTA
    e = np.full((3001, 2), 1e-3)
    e[(t >= 20.0 - 1e-9) & (t <= 27.0 + 1e-9), 0] = 1.0
    e[(t >= 20.0 - 1e-9) & (t <= 25.0 + 1e-9), 1] = 1.0
    rec = recovery_time(t, e, 20.0, 25.0)
    assert rec[0] == pytest.approx(3.0, abs=1e-9)
    assert rec[1] == pytest.approx(1.0, abs=1e-9)  # the 1-s window must clear [.., 25]


def test_recovery_never_happens_gives_none():
    """An error that stays high after the disturbance has recovery time None."""
    t = np.arange(1501) * DELTA
    e = np.full((1501, 1), 1e-3)
    e[t >= 20.0, 0] = 0.5
    assert recovery_time(t, e, 20.0, 25.0) == [None]
    assert recovery_time(t, e, 0.0, 5.0) == [None]  # no baseline before t = 0


def test_metrics_record_on_synthetic_signals():
    """Torque RMS/peak, chattering, step-time percentiles and windows take known values."""
    K = 3000
    e = np.full((K + 1, 2), 1e-3)
    t = np.arange(K + 1) * DELTA
    e[(t >= 20.0) & (t <= 22.0), :] = 0.1
    u = np.tile([[1.0, 3.0], [-1.0, -3.0]], (K // 2, 1))  # alternating: |Δu| = 2, 6
    step_time = np.arange(1, K + 1) * 1e-6
    res, sc = synthetic(e, u=u, step_time=step_time,
                        disturbances=(Disturbance(20.0, 25.0, (1.0, 1.0)),))
    m = metrics_record(res, sc)
    json.dumps(m, allow_nan=False)
    np.testing.assert_allclose(m["torque"]["rms"], [1.0, 3.0])
    np.testing.assert_allclose(m["torque"]["peak"], [1.0, 3.0])
    np.testing.assert_allclose(m["chattering"]["all"], [2.0, 6.0])
    np.testing.assert_allclose(m["chattering"]["last_10s"], [2.0, 6.0])
    assert m["step_time"]["median"] == pytest.approx(np.median(step_time))
    assert m["step_time"]["p99"] == pytest.approx(0.99 * (K - 1) * 1e-6 + 1e-6)
    np.testing.assert_allclose(m["windows"]["last_10s"]["rms"], [1e-3, 1e-3])
    assert m["windows"]["after_disturbance"]["window"] == [25.0, 60.0]
    np.testing.assert_allclose(m["windows"]["disturbance"]["max"], [0.1, 0.1])
    assert m["disturbances"][0]["recovery_time"] == [0.0, 0.0]
    assert m["saturation_fraction"] == 0.0 and "dnf_state" not in m
    assert metrics_record(res)["windows"] == m["windows"]  # scenario from the metadata


def test_compute_metrics_is_result_metrics_typed():
    """compute_metrics and Result.metrics are one API: the same typed Metrics, not a dict."""
    e = np.full((1501, 2), 1e-3)
    e[1000:1100] = 0.1  # t ∈ [20, 22) s: inside the disturbance
    res, sc = synthetic(e, disturbances=(Disturbance(20.0, 25.0, (1.0, 1.0)),))
    m = compute_metrics(res, sc)
    assert m == res.metrics(sc) and m.to_dict() == metrics_record(res, sc)
    np.testing.assert_allclose(m.window("disturbance").max, [0.1, 0.1])
    np.testing.assert_allclose(m.recovery_time, [0.0, 0.0])
    with pytest.raises(TypeError, match=r"use m\.rms instead of m\['rms'\].*to_dict"):
        m["rms"]
    never = compute_metrics(synthetic(np.full((101, 2), 0.5))[0])  # |e| > 0.02 rad throughout
    assert np.isnan(never.settling_time).all()
    assert "settling [s]      [—, —]" in str(never)  # a missing figure reads —, not nan


def test_dnf_state_error_from_x_hat_diagnostics():
    """With diagnostics x_hat the DNF state's own error q̂ − q_d is reported per window."""
    K = 500
    e = np.zeros((K + 1, 2))
    x_hat = np.zeros((K, 4))
    x_hat[:, 0] = 0.02
    res, sc = synthetic(e, diagnostics={"x_hat": x_hat})
    m = metrics_record(res, sc)
    np.testing.assert_allclose(m["dnf_state"]["all"]["rms"], [0.02, 0.0])


def test_metrics_of_a_short_diverged_run_are_clipped():
    """A 5-s record of a 60-s scenario gives clipped windows and None where nothing exists."""
    e = np.full((251, 2), 0.01)
    res, _ = synthetic(e)
    sc = Scenario(60.0, disturbances=(Disturbance(20.0, 25.0, (1.0, 1.0)),))
    m = metrics_record(res, sc)
    json.dumps(m, allow_nan=False)
    assert m["windows"]["first_40s"]["window"] == [0.0, 5.0]
    assert m["windows"]["disturbance"]["rms"] is None
    assert m["disturbances"][0]["recovery_time"] == [None, None]


def test_metrics_of_a_diverged_run_are_strict_json():
    """A record whose last state is NaN (a divergence) gives None, not NaN, in the metrics."""
    e = np.full((101, 2), 0.01)
    e[-1, 0] = np.nan
    res, sc = synthetic(e)
    m = metrics_record(res, sc)
    json.dumps(m, allow_nan=False)
    assert m["windows"]["all"]["rms"] == [None, pytest.approx(0.01)]


@pytest.fixture(scope="module")
def arm():
    return Robot.two_link()


def test_one_step_prediction_error_orders_in_delta(arm):
    """Halving δ halves the §1 torque residual (first order) and quarters the q̇ error."""
    figures = []
    for delta in (0.02, 0.01):
        sc = Scenario(2.0, delta=delta, x0=(1.0, 1.0, -0.5, -2.0))
        res = simulate(arm, ConstantController(2, delta=delta), sc)
        figures.append(one_step_prediction_error(res, arm))
    torque = np.divide(figures[0]["torque_rms"], figures[1]["torque_rms"])
    velocity = np.divide(figures[0]["velocity_rms"], figures[1]["velocity_rms"])
    assert np.all((torque > 1.8) & (torque < 2.2)), torque
    assert np.all((velocity > 3.6) & (velocity < 4.4)), velocity


def test_one_step_prediction_error_sees_a_payload_mismatch(arm):
    """The nominal model predicts a 10.25-kg-link plant worse than the true plant's model."""
    heavy = arm.with_payload("link2", mass=10.25)
    res = simulate(heavy, ConstantController(2, delta=0.001, torque=[50.0, 20.0]),
                   Scenario(1.0, delta=0.001, x0=(1.0, 1.0, -0.5, -2.0)))
    true = one_step_prediction_error(res, heavy)
    nominal = one_step_prediction_error(res, arm)
    assert np.all(np.array(nominal["torque_rms"]) > 3 * np.array(true["torque_rms"]))
    json.dumps(nominal, allow_nan=False)


def test_settling_time_on_known_signals():
    """Settling: 0 if always inside, the first sample after the last excursion, None if never."""
    import numpy as np

    from nfdi.sim.metrics import settling_time

    t = np.linspace(0.0, 10.0, 101)
    e = np.zeros((101, 3))
    e[:, 1] = np.where(t < 2.05, 1.0, 0.0)  # inside from t = 2.1 on
    e[:, 2] = np.where(t > 9.0, 1.0, 0.0)  # leaves the band before `until`
    assert settling_time(t, e, 0.02, until=10.0) == [0.0, pytest.approx(2.1), None]
    assert settling_time(t, e, 0.02, until=5.0)[2] == 0.0  # the excursion is after `until`
