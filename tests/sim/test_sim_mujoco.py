"""The MuJoCo plant: same dynamics as Pinocchio's, the same loop, options and refusals."""

from __future__ import annotations

import numpy as np
import pytest
from sim_testing import ConstantController, PDController

from nfdi import Robot
from nfdi.errors import ConfigError, DivergenceError, ModelMismatchError
from nfdi.sim import Disturbance, PayloadChange, Scenario, SinusoidReference, simulate
from nfdi.sim.plant import build_plant
from nfdi.sim.plant_spec import PlantSpec

pytest.importorskip("mujoco")

from nfdi.sim.mujoco_plant import MuJoCoPlant, check_against_pinocchio

X0 = (1.0, 1.0, -0.5, -2.0)


@pytest.mark.parametrize("name", ["ur5", "panda7"])  # tests/conftest.py's arms
def test_mass_matrix_and_bias_agree_with_pinocchio(name, request):
    """At 20 seeded states MuJoCo's M and C q̇ + g equal Pinocchio's to 1e-13 (relative);
    panda's finger joints are locked (fixed) in MuJoCo too."""
    robot = request.getfixturevalue(name)
    plant = MuJoCoPlant(robot)
    assert plant.model.nv == robot.n
    assert check_against_pinocchio(plant, robot, states=20) < 1e-13


def test_open_loop_agrees_with_the_pinocchio_plant(ur5):
    """Under zero torque for 1 s, MuJoCo's RK4 and nfdi's RK4 agree to 1e-9 rad; MuJoCo's
    Euler (first order) differs, by more than 1e-5 rad."""
    ref = SinusoidReference(0.5 * np.ones(6), np.ones(6))
    sc = Scenario(1.0, reference=ref, saturate=False)
    pin_run = simulate(ur5, ConstantController(6), sc)
    mj_run = simulate(MuJoCoPlant(ur5), ConstantController(6), sc)
    euler = simulate(MuJoCoPlant(ur5, integrator="euler"), ConstantController(6), sc)
    assert np.ptp(pin_run.q[:, 1]) > 0.5  # it falls
    assert np.max(np.abs(mj_run.q - pin_run.q)) < 1e-9
    assert np.max(np.abs(euler.q - pin_run.q)) > 1e-5
    assert mj_run.meta["plant_engine"]["kind"] == "mujoco"
    assert "mujoco" in mj_run.meta["versions"]


def test_disturbance_and_payload_change_act_as_on_the_pinocchio_plant():
    """The two-link arm under PD with a disturbance window and experiment 2's payload switch
    at 0.5 s: both plants agree to 1e-8 rad, and the payload changes the run."""
    arm = Robot.two_link()
    sc = Scenario(1.0, x0=X0, disturbances=(Disturbance(0.2, 0.3, (250.0, 125.0)),),
                  payload_changes=(PayloadChange(0.5, "link2", mass=10.25),))
    pin_run = simulate(arm, PDController(arm), sc)
    mj_run = simulate(MuJoCoPlant(arm), PDController(arm), sc)
    plain = simulate(MuJoCoPlant(arm), PDController(arm), sc.replace(payload_changes=()))
    assert np.max(np.abs(mj_run.q - pin_run.q)) < 1e-8
    assert np.max(np.abs(mj_run.q - plain.q)) > 1e-3


def test_divergence_is_reported_not_reset():
    """A runaway torque on MuJoCo stops the run with DivergenceError and the partial Result
    (MuJoCo's automatic reset to q = 0 is off)."""
    arm = Robot.two_link()
    ctrl = ConstantController(2, torque=[5e4, 0.0])
    with pytest.raises(DivergenceError, match="speed") as info:
        simulate(MuJoCoPlant(arm), ctrl, Scenario(1.0, x0=X0, saturate=False))
    assert info.value.partial_result.meta["status"] == "diverged"


def test_a_perturbed_robot_is_simulated_with_its_own_inertias():
    """A Robot perturbed by 30 % gives MuJoCo its inertias (not the URDF's)."""
    arm = Robot.two_link().perturbed(0.3, seed=1)
    plant = MuJoCoPlant(arm)
    assert check_against_pinocchio(plant, arm) < 1e-12


def test_differently_read_dynamics_are_refused_naming_a_joint(ur5):
    """The construction check refuses M or bias that differ beyond 1e-8, naming the joint
    where they differ most (a 10 g payload at the wrist weighs most on the shoulder)."""
    plant = MuJoCoPlant(ur5)
    other = ur5.with_payload("wrist_3_link", point_mass=0.01)
    with pytest.raises(ModelMismatchError,
                       match=r"bias differ by .*limit 1e-08.* most at joint 'shoulder_lift_joint'"):
        check_against_pinocchio(plant, other)


def test_armature_damping_and_frictionloss_options(ur5):
    """Armature adds to M's diagonal (and is not in the construction check); damping and
    frictionloss are MuJoCo's dof parameters."""
    plant = MuJoCoPlant(ur5, joint_damping=0.5, armature=0.01, frictionloss=(0.1,) * 6)
    q, v = np.full(6, 0.3), np.zeros(6)
    M, _ = plant.dynamics(q, v)
    np.testing.assert_allclose(M - ur5.inertia(q), 0.01 * np.eye(6), atol=1e-12)
    plant.reset(np.zeros(12), Scenario(0.02, reference=SinusoidReference([0.0] * 6, [1.0] * 6)))
    np.testing.assert_array_equal(plant.model.dof_damping, 0.5)
    np.testing.assert_array_equal(plant.model.dof_frictionloss, 0.1)
    with pytest.raises(ConfigError, match="armature has 2 entries"):
        MuJoCoPlant(ur5, armature=(0.1, 0.2))


def test_stiff_damping_with_explicit_rk4_is_refused_with_the_step_it_needs():
    """xarm7's URDF damping on MuJoCo's explicit RK4 at h = 1 ms: a ConfigError giving the
    largest stable step; implicitfast runs it."""
    arm = Robot.from_example("xarm7")
    ref = SinusoidReference(0.3 * np.ones(7), np.ones(7))
    sc = Scenario(0.1, reference=ref, joint_friction="urdf")
    with pytest.raises(ConfigError, match=r"RK4 needs h < .* s\); use a smaller plant_step"):
        simulate(MuJoCoPlant(arm), PDController(arm), sc)
    res = simulate(MuJoCoPlant(arm, integrator="implicitfast"), PDController(arm), sc)
    assert res.meta["status"] == "completed"


def test_plant_spec_builds_and_serialises(ur5):
    """PlantSpec is JSON-serialisable, rebuilds itself, and refuses MuJoCo options for the
    Pinocchio plant."""
    spec = PlantSpec("mujoco", "euler", joint_damping=0.5, armature=0.01)
    assert PlantSpec.from_dict(spec.to_dict()) == spec
    assert build_plant(spec, ur5).spec == spec
    assert PlantSpec().integrator == "rk4"
    with pytest.raises(ConfigError, match="MuJoCo option"):
        PlantSpec("pinocchio", joint_damping=0.5)
    with pytest.raises(ConfigError, match="integrates with"):
        PlantSpec("pinocchio", "euler")


def test_an_iiwa_shaped_urdf_extracts_and_tracks_on_both_plants():
    """The massless-link URDF of tests/test_urdf_massless.py: MuJoCo reads the same dynamics
    (1e-10), and DNF on its extracted model tracks on both plants to the same error."""
    import warnings

    from test_urdf_massless import FINGERS, IIWA_LIKE

    from nfdi.control import DNFController, DNFGains
    from nfdi.fuzzy import StateBox, extract_sector_model

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        arm = Robot.from_urdf_string(IIWA_LIKE, locked_joints=FINGERS)
    plant = MuJoCoPlant(arm)
    assert check_against_pinocchio(plant, arm, states=20) < 1e-10
    model = extract_sector_model(arm, StateBox.from_robot(arm, velocity=2.0), delta=0.005,
                                 samples=512)
    ref = SinusoidReference(0.3 * np.ones(3), np.ones(3), offsets=np.zeros(3))
    sc = Scenario(2.0, delta=0.005, reference=ref, x0=(0.1,) * 3 + (0.3,) * 3)

    def run(p):
        ctrl = DNFController(model, model.physical_priors(0.5, 0), DNFGains(lam=10.0, r0=0.95))
        return simulate(p, ctrl, sc)

    pin_run, mj_run = run(arm), run(plant)
    last = pin_run.t >= 1.0
    err = np.abs(pin_run.error[last]).max()
    assert err < 0.01
    assert np.abs(mj_run.error[last]).max() == pytest.approx(err, rel=1e-3)
