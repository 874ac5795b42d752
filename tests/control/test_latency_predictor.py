"""The latency predictor (nfdi.control.latency_predictor, nfdi.study.predictors): what it
integrates, from what, over which torques — and never the plant's rigid-body model unless it
is labelled an oracle."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.control.baselines import PDGravityController
from nfdi.control.dnf import DNFController
from nfdi.control.latency_predictor import LatencyPredictor, Predicting
from nfdi.control.own_model import OwnModel, RobotModel, RuleModel
from nfdi.errors import ConfigError
from nfdi.robot import Robot
from nfdi.sim import Scenario, simulate
from nfdi.study import ArmSetup

pytestmark = pytest.mark.filterwarnings("ignore:DNFController.step")

X0 = (1.0, 1.0, -0.5, -2.0)
NON_ORACLES = ("dnf+pred", "ct-perturbed+pred", "dct-perturbed+pred", "pd-g+pred",
               "slotine-li+pred")
ORACLES = ("ct-exact+pred", "dct-exact+pred")


class Linear(OwnModel):
    """f̂ = a (a constant acceleration): the predictor's arithmetic by hand."""

    n, label = 1, "constant acceleration"

    def __init__(self, a: float) -> None:
        self.a = a

    def acceleration(self, q, v, u):
        return np.full(1, self.a) + u


@pytest.fixture(scope="module")
def arm(two_link):
    return ArmSetup(two_link)


def test_pieces_cover_min_tk_L_with_the_applied_torques():
    """L = 2.4 δ: from t_k > L the pieces are u(k−3) over 0.4 δ, u(k−2), u(k−1) over δ; while
    t_k ≤ L every torque since t = 0 over δ; the state advances at constant acceleration."""
    delta = 0.01
    pred = LatencyPredictor(Linear(0.0), 0.024, delta)
    assert (pred.periods, pred.remainder) == (2, pytest.approx(0.004))
    for k in range(2):
        pred.record(np.array([float(k)]))
    assert [(float(u[0]), t) for u, t in pred.pieces()] == [(0.0, delta), (1.0, delta)]
    for k in range(2, 6):
        pred.record(np.array([float(k)]))
    got = [(float(u[0]), t) for u, t in pred.pieces()]
    assert got == [(3.0, pytest.approx(0.004)), (4.0, delta), (5.0, delta)]
    # q̇ gains Σ u t, q gains Σ (t q̇ + ½ t² u) piece by piece
    x = pred.predict(np.array([0.0, 1.0]))
    v1 = 1.0 + 3.0 * 0.004
    q1 = 0.004 * 1.0 + 0.5 * 0.004**2 * 3.0
    v2, q2 = v1 + 4.0 * delta, q1 + delta * v1 + 0.5 * delta**2 * 4.0
    v3, q3 = v2 + 5.0 * delta, q2 + delta * v2 + 0.5 * delta**2 * 5.0
    np.testing.assert_allclose(x, [q3, v3], rtol=1e-12)


def test_an_oracle_predictor_recovers_the_plant_state(two_link):
    """With the plant's own model (an oracle) and one period of latency, x̌(k) is x(t_k) up to
    the one-step model's error: under 2 % of what the latency hides, at δ = 5 ms."""

    seen = []

    class Seeing(Predicting):
        def step(self, k, x, xd_k, xd_k1, qdd_k=None):
            u = super().step(k, x, xd_k, xd_k1, qdd_k)
            seen.append((x.copy(), self.predicted.copy()))
            return u

    delta = 0.005
    sc = Scenario(0.3, delta=delta, x0=X0, measurement_latency=delta)
    inner = PDGravityController(two_link, delta, kp=100.0, kd=20.0)
    ctrl = Seeing(inner, LatencyPredictor(RobotModel(two_link), delta, delta))
    res = simulate(two_link, ctrl, sc, progress=False)
    x = np.hstack([res.q, res.qd])[:-1]
    y, pred = (np.array(a) for a in zip(*seen, strict=True))
    hidden, left = np.abs(x[1:] - y[1:]).max(), np.abs(x[1:] - pred[1:]).max()
    assert hidden > 0.05 and left < 0.02 * hidden, (hidden, left)


def test_latency_zero_is_the_bare_controller(arm):
    """latency=0 (the default) builds the controller itself, and X+pred in a scenario without
    latency too: the law bit for bit."""
    sc = arm.scenario(0.2)
    assert isinstance(arm.controller("dnf", latency=0), DNFController)
    assert isinstance(arm.controller("dnf+pred", scenario=sc), DNFController)
    a = simulate(arm.robot, arm.controller("dnf"), sc, progress=False)
    b = simulate(arm.robot, arm.controller("dnf+pred", scenario=sc), sc, progress=False)
    assert np.array_equal(a.u, b.u) and np.array_equal(a.q, b.q)


def test_told_latency_and_model_are_in_the_config(arm):
    """X+pred is told the scenario's L; latency= another L is allowed and both are recorded,
    with the model's label; the run's meta holds them."""
    sc = arm.scenario(0.1, measurement_latency=0.02)
    ctrl = arm.controller("dnf+pred", scenario=sc, seed=3)
    assert isinstance(ctrl, Predicting)
    cfg = ctrl.config()["latency"]
    assert cfg["latency"] == 0.02 and cfg["scenario_latency"] == 0.02
    assert cfg["model"]["label"] == "perturbed(0.5, 3): the robot of the physical priors"
    assert ctrl.gains.alpha_M_margin == 2.0  # the sector margin when told a latency
    other = arm.controller("dnf", scenario=sc, latency=0.04).config()["latency"]
    assert other["latency"] == 0.04 and other["scenario_latency"] == 0.02
    res = simulate(arm.robot, ctrl, sc, progress=False)
    assert res.meta["controller"]["latency"]["model"]["kind"] == "RobotModel"
    assert res.diagnostics["predicted_state"].shape == (res.u.shape[0], 4)
    with pytest.raises(ConfigError, match="latency must be a number of seconds"):
        arm.controller("dnf", scenario=sc, latency="yes")
    with pytest.raises(ConfigError, match="latency_model must be one of"):
        arm.controller("dnf", scenario=sc, latency=0.02, latency_model="plant")


def test_rule_priors_have_only_the_rule_model():
    """The paper's priors='rule': the predictor runs the rule model (its priors by default,
    priors + Ŵ when asked); 'robot' is refused by name."""
    paper = ArmSetup.paper()
    sc = paper.scenario(0.1, measurement_latency=0.02)
    ctrl = paper.controller("dnf+pred", scenario=sc)
    assert isinstance(ctrl.predictor.model, RuleModel) and not ctrl.predictor.model.learned
    learned = paper.controller("dnf+pred", scenario=sc, latency_model="rule+learned")
    assert learned.predictor.model.learned
    with pytest.raises(ConfigError, match="no robot model"):
        paper.controller("dnf+pred", scenario=sc, latency_model="robot")


@pytest.mark.parametrize("name", NON_ORACLES + ORACLES)
def test_no_non_oracle_predictor_integrates_the_plants_rigid_body_model(arm, name,
                                                                        monkeypatch):
    """What each X+pred integrates: the DNF's consequents, or a robot whose fingerprint is not
    the plant's — checked by its model and by every forward-dynamics call made while it
    predicts in a run (the premises z(x̌) on the nominal robot are allowed: no ABA there). The
    -exact ones integrate the plant's model and are labelled oracles."""
    plant = arm.robot
    sc = arm.scenario(0.1, measurement_latency=arm.delta)
    ctrl = arm.controller(name, scenario=sc, seed=1)
    model = ctrl.predictor.model
    calls: list[str] = []
    predicting = [False]
    for method in ("aba", "forward_dynamics"):
        original = getattr(Robot, method)

        def spy(self, *args, _original=original, **kwargs):
            if predicting[0]:
                calls.append(self.fingerprint)
            return _original(self, *args, **kwargs)

        monkeypatch.setattr(Robot, method, spy)
    predict = ctrl.predictor.predict

    def flagged(y):
        predicting[0] = True
        try:
            return predict(y)
        finally:
            predicting[0] = False

    monkeypatch.setattr(ctrl.predictor, "predict", flagged)
    simulate(plant, ctrl, sc, progress=False)
    if name in ORACLES:
        assert model.robot.fingerprint == plant.fingerprint and "oracle" in model.label
        assert calls and set(calls) == {plant.fingerprint}
        return
    assert "oracle" not in model.label
    if isinstance(model, RobotModel):
        assert model.robot.fingerprint != plant.fingerprint
        assert calls and plant.fingerprint not in calls
    else:
        assert isinstance(model, RuleModel) and not calls


@pytest.mark.parametrize("name", ["dnf+pred", "ct-perturbed+pred"])
def test_an_encoder_estimate_and_a_predictor_compose_estimate_outermost(arm, name):
    """Told an encoder's differenced velocity and one period of latency, the velocity estimate
    is outermost: it reads the measurement, the predictor starts from [q_m; q̌̇] (the
    estimate's own output at every step), the law gets x̌. A 0.2 s run completes, on the
    condition monitor for the DNF, and stays near the reference."""
    from nfdi.control.baselines import ComputedTorqueController
    from nfdi.control.velocity_estimate import VelocityEstimating
    from nfdi.sim import Encoder

    sc = arm.scenario(0.2, measurement_latency=arm.delta, encoder=Encoder(counts_per_rev=2**16))
    ctrl = arm.controller(name, scenario=sc, velocity_estimate="on", seed=1)
    assert isinstance(ctrl, VelocityEstimating) and isinstance(ctrl.inner, Predicting)
    law = ctrl.inner.inner
    assert isinstance(law, DNFController if name == "dnf+pred" else ComputedTorqueController)
    assert ctrl.observer.model.label == ctrl.inner.predictor.model.label  # the same own model
    if name == "dnf+pred":
        assert ctrl.gains.alpha_M_margin == 2.0
    cfg = ctrl.config()
    assert cfg["latency"]["latency"] == arm.delta and "bandwidth" in cfg["velocity_estimate"]
    handed: list[np.ndarray] = []
    predict = ctrl.inner.predictor.predict
    ctrl.inner.predictor.predict = lambda y: handed.append(np.array(y)) or predict(y)
    res = simulate(arm.robot, ctrl, sc, progress=False,
                   diagnostics="full" if name == "dnf+pred" else "basic")
    handed_v = np.array(handed)[:, ctrl.n:]
    np.testing.assert_array_equal(handed_v, res.diagnostics["velocity_estimate"])
    if name == "dnf+pred":
        assert "lr_factor" in res.diagnostics  # the monitor found the DNF behind both wrappers
    start = np.abs(res.error[0])  # 0.1 rad on each joint (the arm's x(0) offset)
    assert res.meta["status"] == "completed"
    assert np.all(np.abs(res.error).max(axis=0) < 1.1 * start)  # no growth on the way
    assert np.all(np.abs(res.error[-1]) < 0.8 * start)  # and converging after 0.2 s


@pytest.mark.parametrize(("latency", "fed"), [(0.0, [0, 1, 2, 3, 4]), (0.02, [0, 1, 2, 3]),
                                              (0.045, [0, 0.75, 1.75])])
def test_a_told_latency_feeds_the_observer_the_torque_of_the_measured_period(two_link, latency,
                                                                            fed):
    """Told L = d δ + ρ, the estimate's observer is fed the torque held over the period its
    measurement closes: u(k−1−d), blended (ρ u(k−2−d) + (δ − ρ) u(k−1−d)) / δ for ρ > 0, none
    before the first reached the measurement; L = 0 feeds u(k−1) as without a latency."""
    from nfdi.control.velocity_estimate import VelocityEstimating, VelocityObserver

    delta = 0.02
    observer = VelocityObserver(RobotModel(two_link), 50.0, delta)
    seen: list[float] = []
    observer.applied = lambda u: seen.append(float(u[0]))
    ctrl = VelocityEstimating(PDGravityController(two_link, delta, kp=10.0, kd=1.0), observer,
                              latency=latency)
    ctrl.reset(np.array(X0), np.array(X0))
    for k in range(5):  # u(k) = k on every joint
        ctrl.notify_applied(np.full(2, float(k)), False)
    np.testing.assert_allclose(seen, fed, rtol=1e-12)
