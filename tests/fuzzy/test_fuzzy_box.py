"""Tests of nfdi.fuzzy.box.StateBox."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi import Robot
from nfdi.errors import ConfigError, MissingLimitError, ShapeError
from nfdi.fuzzy import StateBox


def test_from_robot_uses_urdf_limits(two_link):
    """The default box is the URDF's position and velocity limits."""
    box = StateBox.from_robot(two_link)
    np.testing.assert_array_equal(box.q_lower, two_link.position_lower)
    np.testing.assert_array_equal(box.q_upper, two_link.position_upper)
    np.testing.assert_array_equal(box.v_upper, two_link.velocity_limit)
    np.testing.assert_array_equal(box.v_lower, -two_link.velocity_limit)
    assert box.joint_names == ("joint1", "joint2")


def test_missing_velocity_limit_names_joint():
    """A URDF without velocity limits raises MissingLimitError naming the joints."""
    robot = Robot.from_example("double_pendulum")
    with pytest.raises(MissingLimitError, match=r"joint1.*velocity"):
        StateBox.from_robot(robot)
    box = StateBox.from_robot(robot, velocity=(np.array([-1.0, -2.0]), np.array([3.0, 4.0])))
    np.testing.assert_array_equal(box.v_lower, [-1.0, -2.0])
    np.testing.assert_array_equal(box.v_upper, [3.0, 4.0])


@pytest.mark.parametrize(
    ("q_lo", "q_hi", "v_lo", "v_hi", "match"),
    [
        ([0.0, 0.0], [1.0, -1.0], -1.0, 1.0, "inverted"),
        ([0.0, 0.0], [1.0, 0.0], -1.0, 1.0, "empty"),
        ([0.0, 0.0], [1.0, np.inf], -1.0, 1.0, "finite"),
        ([0.0, 0.0], [1.0, 1.0], -1.0, np.nan, "finite"),
    ],
)
def test_bad_bounds_raise_config_error(q_lo, q_hi, v_lo, v_hi, match):
    """Inverted, empty and non-finite bounds raise ConfigError naming the problem."""
    with pytest.raises(ConfigError, match=match):
        StateBox.from_arrays(q_lo, q_hi, v_lo, v_hi)


def test_wrong_shapes_raise_shape_error():
    """Bounds of different lengths raise ShapeError."""
    with pytest.raises(ShapeError):
        StateBox.from_arrays([0.0, 0.0], [1.0, 1.0, 1.0], -1.0, 1.0)


def test_from_trajectory_contains_it_with_margin():
    """A trajectory box contains every trajectory state, widened by the margin."""
    t = np.linspace(0, 2 * np.pi, 200)
    q = np.stack([np.sin(t), 0.5 * np.cos(t)], axis=1)
    qd = np.stack([np.cos(t), -0.5 * np.sin(t)], axis=1)
    box = StateBox.from_trajectory(q, qd, margin=0.1)
    assert np.all(box.contains(np.concatenate([q, qd], axis=1)))
    lo, hi = q[:, 0].min(), q[:, 0].max()
    np.testing.assert_allclose(box.q_upper[0], hi + 0.1 * (hi - lo), rtol=1e-12)
    np.testing.assert_allclose(box.q_lower[0], lo - 0.1 * (hi - lo), rtol=1e-12)
    still = StateBox.from_trajectory(np.zeros((5, 2)), np.zeros((5, 2)), min_width=0.2)
    np.testing.assert_allclose(still.q_upper - still.q_lower, [0.2, 0.2])


def test_sample_inside_and_seeded(two_link):
    """Samples fill the box, are inside it and repeat with the seed."""
    box = StateBox.from_robot(two_link)
    a = box.sample(500, seed=3)
    assert a.shape == (500, 4)
    assert np.all(box.contains(a))
    np.testing.assert_array_equal(a, box.sample(500, seed=3))
    assert not np.array_equal(a, box.sample(500, seed=4))
    corners = box.velocity_corners(a[:, :2], seed=1)
    assert np.all(np.isin(corners[:, 2], [box.v_lower[0], box.v_upper[0]]))


def test_json_round_trip(two_link):
    """to_json / from_json give an equal box."""
    box = StateBox.from_robot(two_link, velocity=(-3.0, 5.0))
    assert StateBox.from_json(box.to_json()) == box
