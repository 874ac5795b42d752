"""The velocity estimate (nfdi.control.velocity_estimate) and the own models it runs on."""

import math

import numpy as np
import pytest

from nfdi.control.own_model import OwnModel, RobotModel, RuleModel, advance
from nfdi.control.velocity_estimate import (
    ESTIMATE_DIAGNOSTIC_KEYS,
    VelocityEstimating,
    VelocityObserver,
    bandwidth_of_scale,
    observer_gains,
)
from nfdi.errors import ConfigError
from nfdi.sim.sensor import Encoder


@pytest.fixture(scope="module")
def paper_arm():
    from nfdi.study import ArmSetup

    return ArmSetup.paper()


class PointMasses(OwnModel):
    """q̈ = u / m + bias per joint (a double integrator: the ZOH step is exact for it)."""

    def __init__(self, mass, bias=0.0):
        self.mass, self.bias = np.asarray(mass, dtype=float), bias
        self.n, self.label = len(self.mass), "point masses"

    def acceleration(self, q, v, u):
        return u / self.mass + self.bias


def test_gains_place_the_three_error_poles_at_exp_of_minus_bandwidth_delta():
    """The a-posteriori error matrix (I − L H) F has the triple eigenvalue p = exp(−ω_o δ)."""
    delta, omega = 0.005, 80.0
    l1, l2, l3 = observer_gains(omega, delta)
    F = np.array([[1, delta, delta**2 / 2], [0, 1, delta], [0, 0, 1]])
    A = (np.eye(3) - np.outer([l1, l2, l3], [1, 0, 0])) @ F
    p = math.exp(-omega * delta)
    np.testing.assert_allclose(np.poly(A), np.poly([p, p, p]), atol=1e-12)
    assert bandwidth_of_scale(1.0, delta) == pytest.approx(100.0)
    with pytest.raises(ConfigError, match="bandwidth"):
        observer_gains(0.0, delta)


def run_observer(model, true_bias, steps, omega=60.0, delta=0.01, step=0.0):
    """The observer on a double integrator (q̈ = u/m + true_bias) measured by an encoder of
    quantum ``step``; returns the velocity errors per step."""
    obs = VelocityObserver(model, omega, delta)
    q, v = np.array([0.1, -0.2]), np.array([0.5, 1.0])
    obs.reset(np.concatenate([q, np.zeros(2)]))  # a differenced velocity starts at 0
    errors = []
    for k in range(steps):
        u = np.array([np.sin(0.3 * k), 2.0])
        obs.applied(u)
        a = u / model.mass + true_bias
        q, v = q + delta * v + 0.5 * delta**2 * a, v + delta * a
        q_m = q if step == 0 else step * np.rint(q / step)
        estimate = obs.update(np.concatenate([q_m, np.zeros(2)]))
        assert np.array_equal(estimate[:2], q_m)  # the measured position is handed on
        errors.append(estimate[2:] - v)
    return np.array(errors)


def test_the_estimate_converges_to_the_velocity_and_absorbs_a_constant_model_error():
    """From q̌̇(0) = 0: the error decays as the poles say (exact model), and a model that
    misses a constant 3 rad/s² converges too (the disturbance state takes it up)."""
    exact = run_observer(PointMasses([2.0, 0.5]), 0.0, 200)
    assert np.abs(exact[-1]).max() < 1e-9
    biased = run_observer(PointMasses([2.0, 0.5]), 3.0, 300)
    assert np.abs(biased[-1]).max() < 1e-6
    coarse = run_observer(PointMasses([2.0, 0.5]), 0.0, 300, step=2 * math.pi / 2**16)
    raw_noise = 2 * math.pi / 2**16 / 0.01  # what differencing one count over δ gives
    assert np.abs(coarse[100:]).max() < 0.5 * raw_noise


def test_robot_model_is_the_robots_forward_dynamics(two_link):
    """RobotModel's f̂ is Pinocchio's ABA of its robot; advance integrates it over t."""
    model = RobotModel(two_link.perturbed(0.5, 3), "perturbed(0.5, 3)")
    q, v, u = np.array([0.3, -0.4]), np.array([1.0, 0.5]), np.array([10.0, -3.0])
    a = model.acceleration(q, v, u)
    np.testing.assert_allclose(a, two_link.perturbed(0.5, 3).forward_dynamics(q, v, u))
    q1, v1, _ = advance(model, q, v, u, 0.01)
    np.testing.assert_allclose([q1, v1], [q + 0.01 * v + 0.5e-4 * a, v + 0.01 * a])
    assert model.config()["label"] == "perturbed(0.5, 3)"


def test_rule_model_with_exact_priors_is_the_arms_dynamics(paper_arm):
    """The DNF's rule model with the exact consequents is the discrete model of theory.md §1:
    f̂ = D⁻¹ (u − C q̇ − g) (the sector model is exact inside the box)."""
    from nfdi.control.dnf import DNFController

    arm = paper_arm
    model = arm.model_at(arm.delta)
    ctrl = DNFController(model, model.exact_priors(), arm.gains("dnf")["gains"])
    rule = RuleModel(ctrl, learned=True)
    q, v, u = np.array([0.3, -0.4]), np.array([1.0, 0.5]), np.array([10.0, -3.0])
    np.testing.assert_allclose(rule.acceleration(q, v, u),
                               arm.robot.forward_dynamics(q, v, u), rtol=1e-6, atol=1e-6)


class Recorder:
    """A controller stand-in that records what it is handed."""

    def __init__(self, n, delta):
        self.n, self.delta, self.name, self.law_version = n, delta, "rec", 7
        self.seen, self.applied = [], []
        self.extra = "the inner controller's attribute"

    def reset(self, x0, xd0):
        self.seen.append(np.array(x0))

    def step(self, k, x, xd_k, xd_k1, qdd_k=None):
        self.seen.append(np.array(x))
        return np.ones(self.n)

    def notify_applied(self, u, saturated):
        self.applied.append((np.array(u), saturated))

    def diagnostics(self):
        return {"own": 1.0}

    def config(self):
        return {"name": self.name}


def test_the_wrapper_hands_on_the_estimate_and_passes_the_applied_torque():
    """VelocityEstimating: the controller sees [q_m; q̌̇], the observer the applied torque;
    name, law version and attributes are the controller's; diagnostics and config add the
    estimate's."""
    inner = Recorder(2, 0.01)
    obs = VelocityObserver(PointMasses([1.0, 1.0]), 50.0, 0.01)
    ctrl = VelocityEstimating(inner, obs)
    y0 = np.array([0.1, 0.2, 0.0, 0.0])
    ctrl.reset(y0, np.zeros(4))
    ctrl.step(0, y0, np.zeros(4), np.zeros(4))
    ctrl.notify_applied(np.array([2.0, -2.0]), True)
    y1 = np.array([0.1005, 0.1995, 0.05, -0.05])
    ctrl.step(1, y1, np.zeros(4), np.zeros(4))
    assert np.array_equal(inner.seen[-1][:2], y1[:2])
    assert np.array_equal(inner.seen[-1][2:], obs.v) and not np.array_equal(obs.v, y1[2:])
    assert inner.applied[0][1] is True and np.array_equal(obs.u, [2.0, -2.0])
    assert ctrl.name == "rec" and ctrl.law_version == 7 and ctrl.extra == inner.extra
    assert set(ctrl.diagnostics()) == {"own", *ESTIMATE_DIAGNOSTIC_KEYS}
    assert ctrl.config()["velocity_estimate"]["bandwidth"] == 50.0


def test_registry_dnf_estimates_only_when_told_its_encoder_differences(paper_arm):
    """dnf's default: the estimate (on the robot its physical priors were fitted to, with
    the sector margin 2) in a scenario whose encoder differences the velocity; the plain
    DNFController (the paper's law) otherwise; dnf-raw never; the baselines only when
    asked."""
    from nfdi.control.dnf import DNFController
    from nfdi.study import ArmSetup

    arm = paper_arm
    plain = arm.controller("dnf", seed=0, scenario=arm.scenario(1.0))
    assert type(plain) is DNFController and plain.gains.alpha_M_margin == 1.0
    encoder = arm.scenario(1.0, encoder=Encoder(counts_per_rev=2**16))
    told = arm.controller("dnf", seed=0, scenario=encoder)
    assert isinstance(told, VelocityEstimating) and told.gains.alpha_M_margin == 2.0
    assert told.resolved.alpha_M == pytest.approx(2.0 * plain.resolved.alpha_M)
    assert isinstance(told.observer.model, RuleModel)  # the paper arm's priors are "rule"
    assert not told.observer.model.learned
    physical = ArmSetup("two_link", polish=False, samples=512)
    own = physical.controller("dnf", seed=3, scenario=encoder).observer.model.robot
    assert own.fingerprint == physical.perturbed_robot(3).fingerprint != arm.robot.fingerprint
    assert type(arm.controller("dnf-raw", seed=0, scenario=encoder)) is DNFController
    assert not isinstance(arm.controller("ct-perturbed", seed=0, scenario=encoder),
                          VelocityEstimating)
    ct = arm.controller("ct-perturbed+obs", seed=0, scenario=arm.scenario(1.0))
    assert isinstance(ct, VelocityEstimating)
    assert ct.observer.model.robot.fingerprint != arm.robot.fingerprint
    pd = arm.controller("pd-g+obs", seed=2, scenario=arm.scenario(1.0),
                        velocity_estimate={"scale": 2.0})  # a dict refines the alias's dict
    assert pd.observer.model.robot.fingerprint == arm.perturbed_robot(2).fingerprint
    assert pd.observer.bandwidth == pytest.approx(2.0 * 0.5 / arm.delta)
    with pytest.raises(ConfigError, match="velocity_estimate"):
        arm.controller("dnf", seed=0, velocity_estimate="always")
