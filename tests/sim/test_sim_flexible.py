"""The flexible-joint plant (nfdi.sim.flexible_plant): the two-mass closed form, and where it
is refused."""

import numpy as np
import pytest

from nfdi import Robot
from nfdi.errors import ConfigError
from nfdi.sim import Scenario, SinusoidReference, simulate_many
from nfdi.sim.flexible_plant import FlexibleJointPlant, resonance_hz, stiffness_for
from nfdi.sim.plant import build_plant
from nfdi.sim.plant_spec import PlantSpec

# one revolute joint about the vertical: no gravity torque, constant link inertia D = izz
TURNTABLE = """<robot name="turntable">
  <link name="base"/>
  <link name="disk"><inertial><origin xyz="0 0 -0.5"/><mass value="1.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
  <joint name="spin" type="revolute"><parent link="base"/><child link="disk"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
</robot>"""
STILL = SinusoidReference([0.0], [1.0])


def _step_response(robot, B, K, tau0, h):
    """The link angle at t = 5 ms … 0.5 s after a motor-torque step τ₀ from rest."""
    plant = FlexibleJointPlant(robot, (B,), (K,))
    plant.reset(np.zeros(2), Scenario(duration=0.5, delta=0.005, plant_step=h, reference=STILL))
    steps = round(0.005 / h)
    return np.array([plant.advance(np.array([tau0]), steps, robot)[0][0] for _ in range(100)])


def test_one_joint_follows_the_two_mass_closed_form():
    """A torque step τ₀ on motor B behind spring K on link D, from rest: the link follows
    q(t) = τ₀ t² / 2J − τ₀ (1 − cos ωt) / (J ω²), J = B + D, ω² = K/B + K/D (the centre of
    inertia accelerates at τ₀ / J, the spring rings at ω). Over 0.5 s at h = 1 ms (ωh ≈ 0.13)
    RK4's phase error is ≈ 100 (ωh)⁵ / 120 ≈ 1.3e-4 rad, so the error is below 1e-3 of the
    ringing's amplitude, and it falls as h⁴ (≥ 12× at h / 2)."""
    robot = Robot.from_urdf_string(TURNTABLE)
    D = float(robot.inertia(np.zeros(1))[0, 0])
    B, f = 0.5 * D, 20.0
    K = float(stiffness_for(f, np.array([B]), np.array([D]))[0])
    assert resonance_hz(B, K, D) == pytest.approx(f, rel=1e-12)
    tau0, J, w = 0.3, B + D, 2 * np.pi * f
    t = np.arange(1, 101) * 0.005
    exact = tau0 * t**2 / (2 * J) - tau0 * (1 - np.cos(w * t)) / (J * w * w)
    ringing = tau0 / (J * w * w)
    err = np.max(np.abs(_step_response(robot, B, K, tau0, 0.001) - exact))
    err_half = np.max(np.abs(_step_response(robot, B, K, tau0, 0.0005) - exact))
    assert err < 1e-3 * ringing
    assert err_half < err / 12
    # the rigid arm would be off by the ringing itself: the test sees the spring
    rigid = tau0 * t**2 / (2 * J)
    assert np.max(np.abs(_step_response(robot, B, K, tau0, 0.001) - rigid)) > 1.5 * ringing


def test_springs_start_holding_gravity_and_the_arm_stays_put():
    """θ(0) = q(0) + K⁻¹ g(q(0)); under τ = g(q₀) the two-link arm stays at q₀ (to 1e-9 rad)."""
    robot = Robot.two_link()
    q0 = np.array([0.3, -0.4])
    plant = build_plant(PlantSpec(motor_inertia=(0.5,), joint_stiffness=(2e4,)), robot)
    assert isinstance(plant, FlexibleJointPlant)
    plant.reset(np.concatenate([q0, np.zeros(2)]),
                Scenario(duration=0.1, reference=SinusoidReference([0.0] * 2, [1.0] * 2)))
    theta, _ = plant.motor_state
    assert np.allclose(theta - q0, robot.gravity(q0) / 2e4, rtol=1e-12, atol=0)
    q, _ = plant.advance(robot.gravity(q0), 100, robot)
    assert np.max(np.abs(q - q0)) < 1e-9


def test_flexible_joints_refused_by_name():
    with pytest.raises(ConfigError, match="Pinocchio plant's only"):
        PlantSpec("mujoco", motor_inertia=(0.1,), joint_stiffness=(100.0,))
    with pytest.raises(ConfigError, match="both"):
        PlantSpec(motor_inertia=(0.1,))
    with pytest.raises(ConfigError, match="joint_stiffness"):
        PlantSpec(motor_inertia=(0.1,), joint_stiffness=(0.0,))
    spec = PlantSpec(motor_inertia=(0.1,), joint_stiffness=(100.0,))
    assert PlantSpec.from_dict(spec.to_dict()) == spec
    assert PlantSpec.from_dict({"kind": "pinocchio"}) == PlantSpec()  # files before
    robot = Robot.from_urdf_string(TURNTABLE)
    plant = build_plant(spec, robot)
    from nfdi.control.baselines.pd import PDGravityController

    with pytest.raises(ConfigError, match="flexible joints"):
        simulate_many(plant, [PDGravityController(robot, 0.02, kp=1.0, kd=0.1)],
                      Scenario(duration=0.1, reference=STILL))
