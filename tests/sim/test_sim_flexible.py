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


def _step_response(robot, B, K, tau0, h, zeta=0.05):
    """The link angle at t = 5 ms … 0.5 s after a motor-torque step τ₀ from rest."""
    plant = FlexibleJointPlant(robot, (B,), (K,), spring_damping=zeta)
    plant.reset(np.zeros(2), Scenario(duration=0.5, delta=0.005, plant_step=h, reference=STILL))
    steps = round(0.005 / h)
    return np.array([plant.advance(np.array([tau0]), steps, robot)[0][0] for _ in range(100)])


@pytest.mark.parametrize("zeta", [0.05, 0.0])
def test_one_joint_follows_the_damped_two_mass_closed_form(zeta):
    """A torque step τ₀ on motor B behind spring K ∥ damper c on link D, from rest: the centre
    of inertia accelerates at τ₀ / J (J = B + D) and the deflection δ = θ − q obeys
    μ δ̈ + c δ̇ + K δ = μ τ₀ / B (μ = B D / J, ω² = K/μ, c = 2ζ√(Kμ)), so the link follows
    q(t) = τ₀ t² / 2J − τ₀ [1 − e^(−ζωt) (cos ω_d t + ζ/√(1−ζ²) sin ω_d t)] / (J ω²),
    ω_d = ω √(1 − ζ²). Over 0.5 s at h = 1 ms (ωh ≈ 0.13) RK4's phase error is
    ≈ 100 (ωh)⁵ / 120 ≈ 1.3e-4 rad, so the error is below 1e-3 of the ringing's amplitude,
    and it falls as h⁴ (≥ 12× at h / 2)."""
    robot = Robot.from_urdf_string(TURNTABLE)
    D = float(robot.inertia(np.zeros(1))[0, 0])
    B, f = 0.5 * D, 20.0
    K = float(stiffness_for(f, np.array([B]), np.array([D]))[0])
    assert resonance_hz(B, K, D) == pytest.approx(f, rel=1e-12)
    tau0, J, w = 0.3, B + D, 2 * np.pi * f
    wd = w * np.sqrt(1 - zeta**2)
    t = np.arange(1, 101) * 0.005
    ring = 1 - np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2)
                                         * np.sin(wd * t))
    exact = tau0 * t**2 / (2 * J) - tau0 * ring / (J * w * w)
    ringing = tau0 / (J * w * w)
    err = np.max(np.abs(_step_response(robot, B, K, tau0, 0.001, zeta) - exact))
    err_half = np.max(np.abs(_step_response(robot, B, K, tau0, 0.0005, zeta) - exact))
    assert err < 1e-3 * ringing
    assert err_half < err / 12
    # the rigid arm would be off by the ringing itself: the test sees the spring
    rigid = tau0 * t**2 / (2 * J)
    assert np.max(np.abs(_step_response(robot, B, K, tau0, 0.001, zeta) - rigid)) > 0.9 * ringing
    if zeta > 0:  # and the damper: the undamped spring's ringing is off by more than RK4
        undamped = tau0 * t**2 / (2 * J) - tau0 * (1 - np.cos(w * t)) / (J * w * w)
        assert np.max(np.abs(exact - undamped)) > 100 * err


def test_sensors_read_the_motor_side_by_default():
    """Motor side: the controller's y(0) is θ(0) = q(0) + K⁻¹ g(q(0)); link side: q(0)."""
    robot = Robot.two_link()
    q0 = np.array([0.3, -0.4])
    x0 = np.concatenate([q0, np.zeros(2)])
    sc = Scenario(duration=0.1, reference=SinusoidReference([0.0] * 2, [1.0] * 2))
    for side, expect in (("motor", q0 + robot.gravity(q0) / 2e4), ("link", q0)):
        plant = build_plant(PlantSpec(motor_inertia=(0.5,), joint_stiffness=(2e4,),
                                      measured_side=side), robot)
        plant.reset(x0, sc)
        q, _ = plant.sensed(q0, np.zeros(2))
        assert np.allclose(q, expect, rtol=1e-12, atol=0), side
    with pytest.raises(ConfigError, match="measured_side"):
        PlantSpec(motor_inertia=(0.5,), joint_stiffness=(2e4,), measured_side="gear")
    with pytest.raises(ConfigError, match="spring_damping"):
        PlantSpec(motor_inertia=(0.5,), joint_stiffness=(2e4,), spring_damping=-0.1)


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
