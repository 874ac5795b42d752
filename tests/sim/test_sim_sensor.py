"""Encoder sensing (nfdi.sim.sensor): quantize → difference → noise → delay, on both loops."""

import math

import numpy as np
import pytest
from sim_testing import ConstantController

from nfdi import Robot
from nfdi.errors import ConfigError, InvalidChoiceError, ShapeError
from nfdi.sim import simulate, simulate_many
from nfdi.sim.reference import SinusoidReference
from nfdi.sim.scenario import Scenario
from nfdi.sim.sensor import Encoder, EncoderSensor, joint_kinds

COUNTS = 2**12  # coarse, so that quantization shows
STEP = 2 * math.pi / COUNTS

SLIDER_URDF = """<robot name="slider">
  <link name="base"/>
  <link name="cart"><inertial><mass value="2"/><origin xyz="0 0 0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="pole"><inertial><mass value="1"/><origin xyz="0 0 0.2"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="cart"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="2"/></joint>
  <joint name="hinge" type="revolute"><parent link="cart"/><child link="pole"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
</robot>"""


def swinging(two_link, duration=0.4, delta=0.02, **fields):
    """The arm swinging freely from a non-zero velocity (a torque-free plant moves a lot)."""
    ref = SinusoidReference([0.3, 0.3], [1.0, 1.0])
    return Scenario(duration=duration, delta=delta, x0=(0.2, -0.3, 1.5, -2.0), reference=ref,
                    saturate=False, **fields)


def quantized(q, step):
    """Δ·round(q/Δ) with the sensor's own arithmetic (q times 1/Δ), so the comparison with
    its output is exact by construction, not up to a last-ulp tie of q/Δ."""
    return step * np.rint(q * (1.0 / step))


def test_quantization_rounds_to_the_nearest_count_of_each_joint_kind():
    """Revolute joints round to 2π/N, prismatic ones to their pitch; |q_m − q| ≤ Δ/2."""
    robot = Robot.from_urdf_string(SLIDER_URDF)
    assert joint_kinds(robot) == ["prismatic", "revolute"]
    enc = Encoder(counts_per_rev=COUNTS, metres_per_count=1e-4)
    np.testing.assert_allclose(enc.resolutions(robot), [1e-4, STEP])
    sensor = EncoderSensor(enc, robot, 0.01)
    q = np.array([0.123456, 0.987654])
    q_m = sensor.quantize(q)
    np.testing.assert_allclose(q_m / enc.resolutions(robot), np.rint(q / [1e-4, STEP]))
    assert np.all(np.abs(q_m - q) <= 0.5 * enc.resolutions(robot) + 1e-15)
    only_revolute = EncoderSensor(Encoder(counts_per_rev=COUNTS), robot, 0.01)
    assert only_revolute.quantize(q)[0] == q[0]  # a prismatic joint without a pitch


def test_the_sensor_never_hands_the_controller_the_plants_velocity(two_link):
    """The controller sees q_m(k) and (q_m(k) − q_m(k−1)) / δ, 0 at k = 0 — never the plant's
    q̇ (the plant moves at 1.5–2 rad/s from the start); the Result keeps the plant's state."""
    ctrl = ConstantController(2)
    scenario = swinging(two_link, encoder=Encoder(counts_per_rev=COUNTS))
    result = simulate(two_link, ctrl, scenario, progress=False)
    seen = np.array(ctrl.seen)
    q_m = quantized(result.q[:-1], STEP)
    np.testing.assert_array_equal(seen[:, :2], q_m)
    assert np.all(seen[0, 2:] == 0.0) and np.all(ctrl.reset_args[0][2:] == 0.0)
    np.testing.assert_allclose(seen[1:, 2:], np.diff(q_m, axis=0) / 0.02, rtol=1e-12)
    assert np.all(np.abs(seen[:, 2:] - result.qd[:-1]) > 1e-3)  # not the plant's, ever
    assert not np.allclose(result.q, quantized(result.q, STEP))  # the score's q is the plant's
    assert result.meta["scenario"]["encoder"]["counts_per_rev"] == COUNTS


def test_simulate_many_senses_each_run_the_same_way(two_link):
    """The batched loop hands every run the sensor's output, as simulate does."""
    ctrls = [ConstantController(2), ConstantController(2, torque=[5.0, -5.0])]
    scenario = swinging(two_link, encoder=Encoder(counts_per_rev=COUNTS))
    results = simulate_many(two_link, ctrls, scenario, progress=False)
    for ctrl, result in zip(ctrls, results, strict=True):
        seen, q_m = np.array(ctrl.seen), quantized(result.q[:-1], STEP)
        np.testing.assert_array_equal(seen[:, :2], q_m)
        assert np.all(seen[0, 2:] == 0.0)
        np.testing.assert_allclose(seen[1:, 2:], np.diff(q_m, axis=0) / 0.02, rtol=1e-12)


def test_noise_comes_after_the_difference_and_the_delay_after_the_noise(two_link):
    """y = [q_m; v_m] + noise (the noise stream of the ideal sensor, unchanged), and with one
    period of delay the controller at k sees y(k − 1)."""
    sigma = (1e-3, 1e-3, 0.05, 0.05)
    enc = Encoder(counts_per_rev=COUNTS)
    clean, noisy, late = (ConstantController(2) for _ in range(3))
    simulate(two_link, clean, swinging(two_link, encoder=enc), progress=False)
    simulate(two_link, noisy, swinging(two_link, encoder=enc, sensor_noise=sigma, seed=4),
             progress=False)
    simulate(two_link, late, swinging(two_link, encoder=enc, sensor_noise=sigma, seed=4,
                                      measurement_delay=1), progress=False)
    draws = np.random.default_rng(4).standard_normal((len(clean.seen), 4)) * sigma
    np.testing.assert_allclose(np.array(noisy.seen) - np.array(clean.seen), draws, atol=1e-12)
    np.testing.assert_array_equal(np.array(late.seen)[1:], np.array(noisy.seen)[:-1])


def test_measured_velocity_and_the_low_pass():
    """velocity='measured' passes the plant's q̇; the cutoff filters the difference first
    order: v_f(k) = v_f(k−1) + β (v_m(k) − v_f(k−1)), β = 1 − exp(−2π f_c δ)."""
    robot = Robot.two_link()
    tacho = EncoderSensor(Encoder(counts_per_rev=COUNTS, velocity="measured"), robot, 0.01)
    assert np.array_equal(tacho.read(np.array([0.1, 0.2]), np.array([3.0, 4.0]))[1], [3.0, 4.0])
    f_c, delta = 20.0, 0.01
    beta = 1 - math.exp(-2 * math.pi * f_c * delta)
    lowpass = EncoderSensor(Encoder(velocity_cutoff=f_c), robot, delta)
    plain = EncoderSensor(Encoder(), robot, delta)
    v_f = np.zeros(2)
    for k in range(6):
        q = np.array([0.1 * k**2, -0.2 * k])
        v_m = plain.read(q, q)[1]
        v_f = v_f + beta * (v_m - v_f)
        np.testing.assert_allclose(lowpass.read(q, q)[1], v_f, rtol=1e-13)


def test_scenario_encoder_is_json_and_old_files_load():
    """Scenario.encoder round-trips through to_dict/from_dict; a dict written before the
    field existed loads as the ideal sensor."""
    ref = SinusoidReference([0.3, 0.3], [1.0, 1.0])
    sc = Scenario(duration=1.0, reference=ref, encoder={"counts_per_rev": [4096, 65536]})
    again = Scenario.from_dict(sc.to_dict())
    assert again.encoder == sc.encoder == Encoder(counts_per_rev=(4096.0, 65536.0))
    old = sc.to_dict()
    del old["encoder"]
    assert Scenario.from_dict(old).encoder is None


@pytest.mark.parametrize(("fields", "error", "words"), [
    ({"counts_per_rev": 0}, ConfigError, "counts_per_rev"),
    ({"metres_per_count": -1e-3}, ConfigError, "metres_per_count"),
    ({"velocity": "tacho"}, InvalidChoiceError, "velocity"),
    ({"velocity": "measured", "velocity_cutoff": 10.0}, ConfigError, "velocity='difference'"),
    ({"velocity_cutoff": 0.0}, ConfigError, "velocity_cutoff"),
    ({"resolution": 1}, ConfigError, "unknown keys"),
])
def test_bad_encoder_settings_name_the_field(fields, error, words):
    """Each bad setting raises a clear error that names it."""
    ref = SinusoidReference([0.3, 0.3], [1.0, 1.0])
    with pytest.raises(error, match=words):
        Scenario(duration=1.0, reference=ref, encoder=fields)


def test_per_joint_resolutions_need_n_entries():
    """A per-joint field of the wrong length is a ShapeError naming it and n."""
    ref = SinusoidReference([0.3, 0.3], [1.0, 1.0])
    with pytest.raises(ShapeError, match="counts_per_rev has 3 entries"):
        Scenario(duration=1.0, reference=ref, encoder={"counts_per_rev": [1, 2, 3]})
