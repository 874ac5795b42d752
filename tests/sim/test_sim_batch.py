"""simulate_many (nfdi.sim.batch): K runs in lock-step agree with K separate simulate calls."""

from __future__ import annotations

import math

import numpy as np
import pytest
from sim_testing import ConstantController, PDController

from nfdi.errors import ConfigError, DivergenceError
from nfdi.sim import (
    Disturbance,
    JointFriction,
    SimulationInterrupted,
    simulate,
    simulate_many,
)
from nfdi.sim.batch import BatchedRK4, WorldConventionPlant
from nfdi.sim.pinocchio_plant import rk4
from nfdi.study import ArmSetup

pytestmark = [pytest.mark.filterwarnings("ignore:DNFController.step"),
              pytest.mark.roundoff]  # batched = simulate bit for bit, or to 1e-9


@pytest.fixture(scope="module")
def paper_arm():
    return ArmSetup.paper()


@pytest.fixture(scope="module")
def panda_arm():
    return ArmSetup("panda")


def _numbers(tree, path=""):
    """Flatten a metrics dict into {path: number or None}, without the step-time figures."""
    if isinstance(tree, dict):
        out = {}
        for key, value in tree.items():
            if key != "step_time":
                out.update(_numbers(value, f"{path}.{key}"))
        return out
    if isinstance(tree, list):
        out = {}
        for i, value in enumerate(tree):
            out.update(_numbers(value, f"{path}[{i}]"))
        return out
    return {path: tree}


def _assert_agree(batched, separate, scenario):
    """max |Δq| ≤ 1e-9, and every metric equal to 3 significant digits."""
    assert batched.meta["status"] == separate.meta["status"]
    assert batched.q.shape == separate.q.shape
    assert np.max(np.abs(batched.q - separate.q)) <= 1e-9
    assert np.array_equal(batched.t, separate.t)
    assert np.array_equal(batched.tau_dist, separate.tau_dist)
    mine = _numbers(batched.metrics(scenario).to_dict())
    theirs = _numbers(separate.metrics(scenario).to_dict())
    assert mine.keys() == theirs.keys()
    for key, value in theirs.items():
        if isinstance(value, float) and not isinstance(value, bool):
            assert math.isclose(mine[key], value, rel_tol=5e-4, abs_tol=1e-12), key
        else:
            assert mine[key] == value, key


def _both(robot, make_controllers, scenario):
    """(simulate_many's Results, K separate simulate calls' Results) on fresh controllers."""
    batched = simulate_many(robot, make_controllers(), scenario, progress=False)
    separate = [simulate(robot, c, scenario, progress=False) for c in make_controllers()]
    return batched, separate


def test_paper_experiment_batched_equals_separate_runs(paper_arm):
    """Paper experiment 2 (payload switch at 0.4 s, the paper's disturbance moved to
    [0.2, 0.6) s): 3 DNF prior seeds and the gravity PD baseline."""
    scenario = paper_arm.scenario(1.0, experiment=2, payload_switch_time=0.4).replace(
        disturbances=(Disturbance(0.2, 0.6, (250.0, 125.0)),))
    batched, separate = _both(
        paper_arm.robot,
        lambda: [paper_arm.controller("dnf", seed=s) for s in (0, 1, 2)]
        + [paper_arm.controller("pd-g")],
        scenario)
    for b, s in zip(batched, separate, strict=True):
        _assert_agree(b, s, scenario)
        assert b.meta["status"] == "completed"
    assert [r.meta["batch"]["index"] for r in batched] == [0, 1, 2, 3]
    assert np.abs(batched[0].tau_dist).max() > 0  # the disturbance acted
    assert not np.array_equal(batched[0].u, batched[1].u)  # the seeds differ


def test_batch_is_simulate_on_the_world_convention_plant_bit_for_bit(paper_arm):
    """The batch's arithmetic is simulate's, the ABA in Pinocchio's WORLD convention: every
    array equal, with a payload switch and a disturbance inside the run."""
    scenario = paper_arm.scenario(0.6, experiment=2, payload_switch_time=0.3).replace(
        disturbances=(Disturbance(0.1, 0.4, (250.0, 125.0)),))
    seeds = (0, 31)
    batched = simulate_many(paper_arm.robot, [paper_arm.controller("dnf", seed=s)
                                              for s in seeds], scenario, progress=False)
    for seed, b in zip(seeds, batched, strict=True):
        alone = simulate(WorldConventionPlant(paper_arm.robot),
                         paper_arm.controller("dnf", seed=seed), scenario, progress=False)
        for name in ("q", "qd", "u", "tau_dist", "saturated"):
            assert np.array_equal(getattr(b, name), getattr(alone, name)), name
        assert all(np.array_equal(v, alone.diagnostics[k]) for k, v in b.diagnostics.items())


def test_panda_batched_equals_separate_runs(panda_arm):
    """Panda-7: two DNF prior seeds and the computed-torque baseline, 0.2 s."""
    scenario = panda_arm.scenario(0.2)
    batched, separate = _both(
        panda_arm.robot,
        lambda: [panda_arm.controller("dnf", seed=s) for s in (0, 1)]
        + [panda_arm.controller("ct")],
        scenario)
    for b, s in zip(batched, separate, strict=True):
        _assert_agree(b, s, scenario)


def test_noise_delay_saturation_and_sparse_record_batch_like_separate_runs(two_link):
    scenario = ArmSetup(two_link).scenario(
        0.6, sensor_noise=1e-3, measurement_delay=1, saturate=True, record_every=4)
    batched, separate = _both(
        two_link, lambda: [PDController(two_link, kp=k) for k in (50.0, 400.0, 4000.0)],
        scenario)
    assert separate[2].saturated.any()  # the stiff gain hits the effort limits
    for b, s in zip(batched, separate, strict=True):
        assert np.max(np.abs(b.q - s.q)) <= 1e-9
        assert np.array_equal(b.saturated, s.saturated)
        assert b.meta["record_every"] == 4
        assert b.meta["metrics"]["windows"].keys() == s.meta["metrics"]["windows"].keys()


def test_one_diverging_run_stops_and_the_others_complete(two_link):
    """A run pushed past 10× the velocity bound, and one whose controller returns NaN, get
    simulate's partial Results; the runs beside them finish as if alone."""
    scenario = ArmSetup(two_link).scenario(1.0)

    def controllers():
        return [PDController(two_link), ConstantController(2, torque=[500.0, 500.0]),
                PDController(two_link, kp=100.0), ConstantController(2, torque=[np.nan, 0.0])]

    batched = simulate_many(two_link, controllers(), scenario, progress=False)
    expected = []
    for c in controllers():
        try:
            expected.append(simulate(two_link, c, scenario, progress=False))
        except DivergenceError as error:
            expected.append(error.partial_result)
    assert [r.meta["status"] for r in batched] == ["completed", "diverged", "completed",
                                                   "diverged"]
    for b, e in zip(batched, expected, strict=True):
        assert b.q.shape == e.q.shape
        assert np.max(np.abs(b.q - e.q)) <= 1e-9
    assert 1 < batched[1].n_steps < scenario.n_steps
    assert batched[1].meta["divergence"] == expected[1].meta["divergence"]
    assert batched[3].n_steps == 0 and "non-finite torque" in batched[3].meta["divergence"][
        "message"]


def test_ctrl_c_keeps_every_runs_finished_periods(two_link):
    """Ctrl-C in one controller's step 10: each run's Result so far, a diverged one as it
    stopped."""

    class CtrlC(ConstantController):
        def step(self, k, x, xd_k, xd_k1, qdd_k=None):
            if k == 10:
                raise KeyboardInterrupt
            return np.zeros(2)

    controllers = [PDController(two_link), ConstantController(2, torque=[np.nan, 0.0]),
                   CtrlC(2)]
    with pytest.raises(KeyboardInterrupt) as info:
        simulate_many(two_link, controllers, ArmSetup(two_link).scenario(1.0))
    assert isinstance(info.value, SimulationInterrupted)
    done, diverged, stopped = info.value.partial_results
    assert [r.meta["status"] for r in (done, diverged, stopped)] == ["interrupted", "diverged",
                                                                     "interrupted"]
    assert done.t.shape == stopped.t.shape == (11,) and done.u.shape == (10, 2)
    assert diverged.n_steps == 0


def test_batched_rk4_is_rk4_row_by_row(two_link):
    rng = np.random.default_rng(1)
    Q, V, TAU = rng.uniform(-1, 1, (3, 5, 2))
    Qb, Vb = BatchedRK4(1e-3).advance(Q, V, 10 * TAU, 7, two_link)
    for i in range(5):
        q, v = rk4(two_link.aba, Q[i], V[i], 10 * TAU[i], 1e-3, 7)
        np.testing.assert_allclose(Qb[i], q, rtol=0, atol=1e-13)
        np.testing.assert_allclose(Vb[i], v, rtol=0, atol=1e-12)


def test_unbatched_features_are_refused_by_name(two_link):
    scenario = ArmSetup(two_link).scenario(0.1)
    with pytest.raises(ConfigError, match="joint friction"):
        simulate_many(two_link, [PDController(two_link)],
                      scenario.replace(joint_friction=JointFriction(viscous=1.0)))
    with pytest.raises(ConfigError, match="twice"):
        ctrl = PDController(two_link)
        simulate_many(two_link, [ctrl, ctrl], scenario)
    with pytest.raises(ConfigError, match="at least one"):
        simulate_many(two_link, [], scenario)
    pytest.importorskip("mujoco")
    from nfdi.sim import MuJoCoPlant

    with pytest.raises(ConfigError, match="MuJoCoPlant"):
        simulate_many(MuJoCoPlant(two_link), [PDController(two_link)], scenario)
