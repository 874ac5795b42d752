"""The data directory nfdi.deploy writes for the C++ library (no build needed)."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from nfdi.control.dnf import LAW_VERSION, DNFController
from nfdi.control.gains import DNFGains
from nfdi.deploy import FORMAT_VERSION, data_document, write_data_directory
from nfdi.deploy.data_file import EXTENSIONS
from nfdi.errors import ConfigError


@pytest.fixture(scope="module")
def paper_dnf():
    """The paper arm's DNF (experiment 1's controller, seed 0)."""
    from nfdi.study.setup import ArmSetup

    return ArmSetup.paper().controller("dnf", seed=0)


def test_document_holds_every_gain_field_and_the_resolved_values(paper_dnf):
    """dnf.json has every DNFGains field, the resolved per-joint values, the law version."""
    doc, _ = data_document(paper_dnf)
    assert doc["format_version"] == FORMAT_VERSION
    assert doc["law_version"] == LAW_VERSION
    assert doc["gains"] == paper_dnf.gains.to_dict()
    res = paper_dnf.resolved
    for key in ("lam", "r0", "r", "eta", "a"):
        assert doc["resolved"][key] == getattr(res, key).tolist()
    assert doc["resolved"]["alpha_M"] == res.alpha_M
    assert doc["delta"] == paper_dnf.delta == doc["resolved"]["delta"]
    assert {key: doc[key] for key in EXTENSIONS} == {"velocity_estimate": None,
                                                     "predictor": None}


def test_arrays_read_back_bit_for_bit(paper_dnf, tmp_path):
    """Priors and Ŵ(0) written by repr read back as the same doubles; the URDF's SHA-256."""
    out = write_data_directory(paper_dnf, tmp_path / "dnf")
    doc = json.loads((out / "dnf.json").read_text())
    n = paper_dnf.n
    blocks = paper_dnf.prior_blocks
    M = np.array(doc["priors"]["M"]["data"]).reshape(doc["priors"]["M"]["shape"])
    assert np.array_equal(M, blocks[:, :, :n])
    W = np.array(doc["weights"]["W_start"]["data"]).reshape(doc["weights"]["W_start"]["shape"])
    assert np.array_equal(W, paper_dnf.weights)
    urdf = (out / "robot.urdf").read_bytes()
    assert hashlib.sha256(urdf).hexdigest() == doc["robot"]["urdf_sha256"]
    assert doc["robot"]["fingerprint"] == paper_dnf.model.robot.fingerprint


def test_random_initial_weights_are_written_as_the_reset_makes_them(paper_dnf):
    """weight_init='random': Ŵ(0) is the seeded draw of a fresh controller's reset (C++ does
    not reproduce numpy's generator), not the given controller's current weights."""
    gains = DNFGains.tuned(weight_init="random", weight_init_scale=0.1, seed=3)
    model = paper_dnf.model
    blocks = paper_dnf.prior_blocks
    priors = model.rules.with_consequents(blocks[:, :, :2], blocks[:, :, 2:6], blocks[:, :, 6])
    ctrl = DNFController(model, priors, gains)
    ctrl.reset(np.zeros(4), np.zeros(4))
    W0 = ctrl.weights
    ctrl.step(0, np.array([0.1, 0.2, 0.0, 0.0]), np.zeros(4), np.zeros(4))
    doc, _ = data_document(ctrl)
    W = np.array(doc["weights"]["W_start"]["data"]).reshape(W0.shape)
    assert np.abs(W0).max() > 0.01
    assert np.array_equal(W, W0)


def test_effort_limit_recorded_with_unlimited_joints_as_null(paper_dnf):
    """The effort limits the law was told: one per joint, null where unlimited."""
    doc, _ = data_document(paper_dnf, effort_limit=[50.0, np.inf])
    assert doc["robot"]["effort_limit"] == [50.0, None]
    with pytest.raises(ConfigError, match="effort_limit must have 2 entries"):
        data_document(paper_dnf, effort_limit=[1.0, 2.0, 3.0])


def test_refuses_a_subclass_and_a_controller_around_the_dnf(paper_dnf):
    """Only nfdi's DNFController itself (or behind its velocity estimate or its latency
    predictor, below): a subclass may change the law, another wrapper adds what the C++
    library does not implement."""

    class Tweaked(DNFController):
        pass

    tweaked = Tweaked.__new__(Tweaked)
    tweaked.__dict__.update(paper_dnf.__dict__)
    with pytest.raises(ConfigError, match="a subclass may change the law"):
        data_document(tweaked)

    class Estimating:
        def __init__(self, inner):
            self.inner = inner

    with pytest.raises(ConfigError, match="the controller is a Estimating around the DNF"):
        data_document(Estimating(paper_dnf))


def _estimating_dnf(paper_dnf, model, latency=0.0):
    from nfdi.control.velocity_estimate import VelocityEstimating, VelocityObserver

    return VelocityEstimating(paper_dnf, VelocityObserver(model, 100.0, paper_dnf.delta),
                              latency=latency)


def test_writes_the_velocity_estimate_and_its_robot(paper_dnf):
    """The DNF behind its velocity estimate (theory.md §9.9) on a perturbed robot: the
    observer's bandwidth and gains, and its robot as the URDF text + every body's inertia as
    the Robot holds it in memory, with that robot's fingerprint (not the nominal one's)."""
    from nfdi.control.own_model import RobotModel
    from nfdi.control.velocity_estimate import observer_gains

    robot = paper_dnf.model.robot
    perturbed = robot.perturbed(0.5, 3)
    doc, _ = data_document(_estimating_dnf(paper_dnf, RobotModel(perturbed)))
    ve = doc["velocity_estimate"]
    assert ve["bandwidth"] == 100.0 and ve["torque_latency"] == 0.0
    assert ve["gains"] == list(observer_gains(100.0, paper_dnf.delta))
    model = ve["model"]
    assert model["fingerprint"] == perturbed.fingerprint != robot.fingerprint
    assert model["inertias"]["shape"] == [robot.n, 13]
    body = perturbed.model.inertias[2]
    row = np.reshape(model["inertias"]["data"], (robot.n, 13))[1]
    assert row[0] == body.mass and list(row[1:4]) == list(body.lever)
    assert doc["predictor"] is None


def test_refuses_an_estimate_on_the_rule_model(paper_dnf):
    """The estimate on the rule model is refused by name; aligned to a loop latency it is
    written with that latency."""
    from nfdi.control.own_model import RobotModel, RuleModel

    robot = paper_dnf.model.robot
    doc, _ = data_document(_estimating_dnf(paper_dnf, RobotModel(robot), latency=0.02))
    assert doc["velocity_estimate"]["torque_latency"] == 0.02
    with pytest.raises(ConfigError, match="runs it on a robot model only"):
        data_document(_estimating_dnf(paper_dnf, RuleModel(paper_dnf)))


def _predicting_dnf(paper_dnf, model, latency):
    from nfdi.control.latency_predictor import LatencyPredictor, Predicting

    return Predicting(paper_dnf, LatencyPredictor(model, latency, paper_dnf.delta))


def test_writes_the_latency_predictor_and_its_robot(paper_dnf, tmp_path):
    """The DNF behind its latency predictor (theory.md §9.10) on a perturbed robot: the told L,
    its split L = d δ + ρ, and its robot as the observer's (URDF text + every body's inertia,
    the perturbed robot's fingerprint); predictor.urdf beside robot.urdf."""
    from nfdi.control.own_model import RobotModel

    robot = paper_dnf.model.robot
    perturbed = robot.perturbed(0.5, 3)
    ctrl = _predicting_dnf(paper_dnf, RobotModel(perturbed), 0.03)  # δ = 0.02: d 1, ρ 0.01
    doc, _ = data_document(ctrl)
    pr = doc["predictor"]
    assert (pr["kind"], pr["latency"], pr["periods"]) == ("state predictor", 0.03, 1)
    assert pr["remainder"] == ctrl.predictor.remainder and 0 < pr["remainder"] < 0.02
    assert (pr["horizon"], pr["torques"]) == ("min(t_k, L)", "applied (after the clip)")
    model = pr["model"]
    assert model["kind"] == "RobotModel"
    assert model["fingerprint"] == perturbed.fingerprint != robot.fingerprint
    row = np.reshape(model["inertias"]["data"], (robot.n, 13))[1]
    assert row[0] == perturbed.model.inertias[2].mass
    assert doc["velocity_estimate"] is None
    out = write_data_directory(ctrl, tmp_path / "pred")
    assert hashlib.sha256((out / "predictor.urdf").read_bytes()).hexdigest() == \
        model["urdf_sha256"]


def test_refuses_a_predictor_on_the_rule_model(paper_dnf):
    """The C++ library runs the predictor on a robot model only: the rule model is refused by
    name (the paper arm's ``dnf+pred``: its rule priors make the rule model its default)."""
    from nfdi.control.own_model import RuleModel
    from nfdi.study.setup import ArmSetup

    with pytest.raises(ConfigError, match="latency predictor runs on .*robot model only"):
        data_document(_predicting_dnf(paper_dnf, RuleModel(paper_dnf), 0.02))
    arm = ArmSetup.paper()
    scenario = arm.scenario(1.0, measurement_latency=0.04)
    with pytest.raises(ConfigError, match="runs on 'rule priors' \\(RuleModel\\)"):
        data_document(arm.controller("dnf+pred", seed=0, scenario=scenario))


def test_refuses_a_file_in_place_of_the_directory(paper_dnf, tmp_path):
    """A path that is a file is not overwritten."""
    target = tmp_path / "taken"
    target.write_text("keep me")
    with pytest.raises(ConfigError, match="is a file, not a directory"):
        write_data_directory(paper_dnf, target)
    assert target.read_text() == "keep me"
