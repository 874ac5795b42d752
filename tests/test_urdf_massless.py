"""URDFs as the iiwa and Franka collections write them: massless links with inertia, fixed
base links, fingers to lock, damping on every joint, velocity limits missing."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from nfdi import Robot
from nfdi.errors import UrdfError

_INERTIA = '<inertia ixx="{0}" ixy="0" ixz="0" iyy="{0}" iyz="0" izz="{1}"/>'


def _link(name: str, mass: str, com: str = "0 0 0", ixx: str = "0.01", izz: str = "0.01") -> str:
    return (f'<link name="{name}"><inertial><origin xyz="{com}"/><mass value="{mass}"/>'
            + _INERTIA.format(ixx, izz) + "</inertial></link>")


def _joint(name: str, parent: str, child: str, kind: str = "revolute", xyz: str = "0 0 0.2",
           rpy: str = "0 0 0", axis: str = "0 0 1", limit: str = 'effort="100" velocity="2"'):
    moving = kind != "fixed"
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/>'
            + (f'<axis xyz="{axis}"/><limit lower="-2.5" upper="2.5" {limit}/>'
               '<dynamics damping="0.5"/>' if moving else "") + "</joint>")


#: A 3-DOF arm in the shape of the iiwa/Franka URDFs (names as theirs).
IIWA_LIKE = "".join([
    '<robot name="iiwa_like">',
    _link("lbr_iiwa_link_0", "0", ixx="0.1", izz="0.1"),  # fixed base: mass 0, inertia 0.1·I
    _joint("lbr_iiwa_joint_1", "lbr_iiwa_link_0", "lbr_iiwa_link_1", xyz="0 0 0.1575"),
    _link("lbr_iiwa_link_1", "4", "0 -0.03 0.12", "0.1", "0.02"),
    _joint("lbr_iiwa_joint_2", "lbr_iiwa_link_1", "lbr_iiwa_link_2", rpy="1.5708 0 3.1416",
           limit='effort="100"'),  # no velocity limit
    _link("lbr_iiwa_link_2", "4", "0 0.06 0.04", "0.05", "0.02"),
    _joint("lbr_iiwa_joint_3", "lbr_iiwa_link_2", "lbr_iiwa_link_3", xyz="0 0.2 0",
           rpy="1.5708 0 3.1416"),
    _link("lbr_iiwa_link_3", "3", "0 0.03 0.13", "0.08", "0.01"),
    _joint("flange_joint", "lbr_iiwa_link_3", "flange", "fixed"),
    _link("flange", "0", ixx="0.001", izz="0.001"),  # massless flange with inertia
    _joint("hand_joint", "flange", "hand", "fixed", xyz="0 0 0.05"),
    _link("hand", "0.0", ixx="0.002", izz="0.001"),  # massless hand with inertia
    _joint("finger_joint1", "hand", "finger1", "prismatic", xyz="0 0 0.05", axis="0 1 0",
           limit='effort="20" velocity="0.2"'),
    _link("finger1", "0.015", ixx="1e-6", izz="1e-6"),
    _joint("finger_joint2", "hand", "finger2", "prismatic", xyz="0 0 0.05", axis="0 -1 0",
           limit='effort="20" velocity="0.2"'),
    _link("finger2", "0.015", ixx="1e-6", izz="1e-6"),
    "</robot>",
])
FINGERS = ["finger_joint1", "finger_joint2"]


def load(xml: str = IIWA_LIKE, **kwargs) -> tuple[Robot, list[str]]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = Robot.from_urdf_string(xml, locked_joints=FINGERS, **kwargs)
    return robot, [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


def test_massless_links_with_inertia_load_with_one_warning_naming_them():
    """One warning line names the moving massless links (not the fixed base link); the
    missing velocity limit reads as not given; every joint has the URDF damping."""
    robot, messages = load()
    assert robot.n == 3
    assert len(messages) == 1 and "\n" not in messages[0]
    assert "'flange', 'hand'" in messages[0] and "lbr_iiwa_link_0" not in messages[0]
    np.testing.assert_array_equal(robot.velocity_given, [True, False, True])
    np.testing.assert_array_equal(robot.damping, [0.5, 0.5, 0.5])


def test_strict_mode_refuses_them_with_the_old_message():
    """strict=True: the fixed base link of mass 0 with inertia is refused, as before."""
    with pytest.raises(UrdfError, match="link 'lbr_iiwa_link_0' has mass 0.0 kg; a mass must "
                                        "be positive"):
        Robot.from_urdf_string(IIWA_LIKE, locked_joints=FINGERS, strict=True)


def test_a_massless_link_counts_its_inertia_as_a_tiny_mass_would():
    """M(q) equals that of the same file with the massless links at 1e-9 kg (to 1e-8) and
    differs from the file without their inertias."""
    robot, _ = load()
    tiny, _ = load(IIWA_LIKE.replace('mass value="0"', 'mass value="1e-9"')
                   .replace('mass value="0.0"', 'mass value="1e-9"'))
    bare, _ = load(IIWA_LIKE.replace(_INERTIA.format("0.001", "0.001"), _INERTIA.format(0, 0))
                   .replace(_INERTIA.format("0.002", "0.001"), _INERTIA.format(0, 0)))
    q = np.array([0.3, 0.5, -0.4])
    D = robot.inertia(q)
    assert np.abs(D - tiny.inertia(q)).max() < 1e-8 * np.abs(D).max()
    assert np.abs(D - bare.inertia(q)).max() > 1e-4


@pytest.mark.parametrize(("mass", "izz", "match"), [
    ("-1", "0.001", "has mass -1.0 kg"),
    ("0", "-0.001", "not positive definite"),
    ("0", "0.01", "triangle inequality"),
])
def test_what_no_engine_accepts_is_still_refused(mass, izz, match):
    """Negative mass, a non-PD or impossible inertia on a massless link: UrdfError."""
    xml = IIWA_LIKE.replace(_link("flange", "0", ixx="0.001", izz="0.001"),
                            _link("flange", mass, ixx="0.001", izz=izz))
    with pytest.raises(UrdfError, match=f"link 'flange'.*{match}|link 'flange' {match}"):
        Robot.from_urdf_string(xml, locked_joints=FINGERS)


def test_strict_mode_survives_a_round_trip_through_the_source():
    """A strict robot's source says so; an example robot's source names its URDF file."""
    robot, _ = load(IIWA_LIKE.replace('mass value="0"', 'mass value="1"')
                    .replace('mass value="0.0"', 'mass value="1"'), strict=True)
    assert robot.source["strict"] is True
    assert Robot.from_source(robot.source).source["strict"] is True
    ur5 = Robot.from_example("ur5")
    assert ur5.source["path"].endswith(".urdf")
    assert Robot.from_source(ur5.source).fingerprint == ur5.fingerprint


def test_summary_prints_damping_and_friction_per_joint():
    """Robot.summary() (nfdi info) has damping and friction columns with the URDF values."""
    xarm = Robot.from_example("xarm7")
    lines = xarm.summary().splitlines()
    assert "damping" in lines[1] and "friction" in lines[1]
    assert lines[2].split() == ["[rad]", "[rad/s]", "[N·m]", "[kg]", "[N·m·s/rad]", "[N·m]"]
    first = lines[3].split()
    assert first[0] == "joint1" and first[-2:] == ["10", "1"]
