"""Scenario.measurement_latency: the controller at t_k sees x(t_k − L), on both plants and in
simulate_many; measurement_delay = d is L = d δ; files written before load."""

from __future__ import annotations

import numpy as np
import pytest
from sim_testing import ConstantController, StepIndexController

from nfdi.errors import ConfigError
from nfdi.sim import Scenario, simulate
from nfdi.sim.batch import WorldConventionPlant, simulate_many

X0 = (1.0, 1.0, -0.5, -2.0)
DELTA, H = 0.005, 0.001  # S = 5 plant steps per period


class SeeingStepIndex(StepIndexController):
    """StepIndexController (a torque set by k alone: the run does not depend on what it sees)
    that records what it is given."""

    def step(self, k, x, xd_k, xd_k1, qdd_k=None):
        self.seen.append(x.copy())
        return super().step(k, x, xd_k, xd_k1, qdd_k)


class FineReplay(ConstantController):
    """At δ = h: the torque SeeingStepIndex holds over the period containing fine step i."""

    def __init__(self, n, substeps):
        super().__init__(n, delta=H)
        self.substeps = substeps

    def step(self, k, x, xd_k, xd_k1, qdd_k=None):
        return (k // self.substeps + 1.0) * np.arange(1.0, self.n + 1.0)


def plant_grid(plant, scenario):
    """x on the plant grid (every h) of SeeingStepIndex's run, by a replay at δ = h."""
    fine = scenario.replace(delta=H, measurement_latency=0.0)
    res = simulate(plant, FineReplay(2, scenario.substeps), fine, progress=False)
    return np.hstack([res.q, res.qd])


@pytest.mark.parametrize("latency", [0.001, 0.002, 0.005, 0.007, 0.01])
def test_the_controller_sees_the_state_of_t_minus_L(two_link, latency):
    """At t_k it is handed x(t_k − L) of the plant grid (one period, sub-period, 1.4 periods,
    two periods), and x(0) while t_k < L; the same RK4 steps, so equal to round-off."""
    sc = Scenario(0.1, delta=DELTA, plant_step=H, x0=X0, saturate=False,
                  measurement_latency=latency)
    ctrl = SeeingStepIndex(2, delta=DELTA)
    simulate(two_link, ctrl, sc, progress=False)
    grid, lag = plant_grid(two_link, sc), round(latency / H)
    seen = np.array(ctrl.seen)
    for k, y in enumerate(seen):
        i = max(k * sc.substeps - lag, 0)
        np.testing.assert_allclose(y, grid[i], rtol=1e-12, atol=1e-12, err_msg=f"step {k}")
    assert not np.allclose(seen[-1], grid[len(seen) * sc.substeps - sc.substeps])  # it lags


def test_whole_periods_are_measurement_delay(two_link):
    """measurement_latency = 2 δ is measurement_delay = 2 (and delay_steps = 2): every array
    of the runs equal; the scenario reads measurement_delay = 2 back."""
    base = Scenario(0.2, x0=X0, sensor_noise=1e-3, seed=4)
    runs = []
    for sc in (base.replace(measurement_latency=0.04), base.replace(measurement_delay=2),
               Scenario(0.2, x0=X0, sensor_noise=1e-3, seed=4, delay_steps=2)):
        assert sc.measurement_delay == 2 and sc.measurement_latency == pytest.approx(0.04)
        ctrl = SeeingStepIndex(2)
        runs.append((simulate(two_link, ctrl, sc, progress=False), np.array(ctrl.seen)))
    for res, seen in runs[1:]:
        assert np.array_equal(res.q, runs[0][0].q) and np.array_equal(seen, runs[0][1])


def test_simulate_many_samples_inside_the_period_as_simulate(two_link):
    """A 2-ms latency at δ = 5 ms with noise: the batch is simulate on the WORLD-convention
    plant bit for bit (what each run saw, and its record)."""
    sc = Scenario(0.1, delta=DELTA, plant_step=H, x0=X0, sensor_noise=1e-3, seed=2,
                  measurement_latency=0.002)
    batch_ctrls = [SeeingStepIndex(2, delta=DELTA) for _ in range(2)]
    batched = simulate_many(two_link, batch_ctrls, sc, progress=False)
    alone_ctrl = SeeingStepIndex(2, delta=DELTA)
    alone = simulate(WorldConventionPlant(two_link), alone_ctrl, sc, progress=False)
    assert np.array_equal(np.array(batch_ctrls[0].seen), np.array(alone_ctrl.seen))
    assert np.array_equal(batched[1].q, alone.q)


def test_mujoco_plant_is_sampled_inside_the_period(two_link):
    """The MuJoCo plant under a 3-ms latency at δ = 5 ms: x(t_k − L) of its own grid."""
    pytest.importorskip("mujoco")
    from nfdi.sim.mujoco_plant import MuJoCoPlant

    sc = Scenario(0.05, delta=DELTA, plant_step=H, x0=X0, saturate=False,
                  measurement_latency=0.003)
    ctrl = SeeingStepIndex(2, delta=DELTA)
    simulate(MuJoCoPlant(two_link), ctrl, sc, progress=False)
    grid = plant_grid(MuJoCoPlant(two_link), sc)
    for k, y in enumerate(ctrl.seen):
        np.testing.assert_allclose(y, grid[max(k * 5 - 3, 0)], rtol=1e-12, atol=1e-12)


def test_latency_values_and_old_files():
    """L ≥ 0 on the plant grid, named in the error; a file with measurement_delay (a count or
    the old switch) loads as L = d δ; to_dict round-trips with L / δ beside it."""
    with pytest.raises(ConfigError, match=r"measurement_latency = 0\.0015 s must be a "
                                          r"multiple of plant_step"):
        Scenario(0.2, measurement_latency=0.0015)
    with pytest.raises(ConfigError, match="measurement_latency"):
        Scenario(0.2, measurement_latency=-0.001)
    with pytest.raises(ConfigError, match="measurement_delay must be an integer"):
        Scenario(0.2, measurement_delay=1.5)
    with pytest.raises(ConfigError, match="given twice"):
        Scenario(0.2, measurement_delay=1, measurement_latency=0.02)
    sc = Scenario(0.2, delta=DELTA, measurement_latency=0.002)
    assert sc.measurement_delay == pytest.approx(0.4) and sc.latency_steps == (0, 2)
    assert Scenario.from_dict(sc.to_dict()) == sc
    assert sc.to_dict()["measurement_delay"] == pytest.approx(0.4)
    old = {k: v for k, v in sc.to_dict().items() if k != "measurement_latency"}
    for written, seconds in ((True, DELTA), (3, 3 * DELTA), (0, 0.0)):
        loaded = Scenario.from_dict({**old, "measurement_delay": written})
        assert loaded.measurement_latency == pytest.approx(seconds)
    assert sc.replace(delta=0.01, measurement_delay=1).measurement_latency == 0.01
    assert sc.replace(delta=0.01).measurement_latency == 0.002  # seconds stay seconds


def test_arm_scenarios_count_periods_of_the_arms_delta(ur5):
    """ArmSetup(ur5) runs at δ = 5 ms: its scenario's measurement_delay=1 is L = 5 ms (not the
    Scenario default's 20 ms), and delta= given with it counts that δ."""
    from nfdi.study import ArmSetup

    arm = ArmSetup(ur5)
    assert arm.scenario(1.0, measurement_delay=1).measurement_latency == pytest.approx(0.005)
    assert arm.scenario(1.0, delay_steps=2, delta=0.01).measurement_latency == pytest.approx(0.02)
    assert arm.scenario(1.0, latency=0.002).measurement_delay == pytest.approx(0.4)
