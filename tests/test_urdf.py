"""Bad URDF input: every case gets a typed error that names the file and the link/joint."""

from __future__ import annotations

import resource
import time

import pytest

from nfdi.errors import NotSerialChainError, UrdfError
from nfdi.robot import Robot, shipped_robot_path

TWO_LINK = shipped_robot_path("two_link").read_text()


def write(tmp_path, text, name="arm.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_file_missing(tmp_path):
    """A missing file names the path."""
    missing = tmp_path / "nope.urdf"
    with pytest.raises(UrdfError, match=f"not found: '{missing}'"):
        Robot.from_urdf(missing)


def test_malformed_xml(tmp_path):
    """Malformed XML names the file and the position."""
    p = write(tmp_path, TWO_LINK.replace("</robot>", ""))
    with pytest.raises(UrdfError, match=rf"{p}: malformed XML: .*line"):
        Robot.from_urdf(p)


def test_entity_bomb_fails_fast_in_bounded_memory(tmp_path):
    """A billion-laughs document is refused at once, without expanding it."""
    lol = ['<!ENTITY lol0 "lol">'] + [
        f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 10)
    ]
    bomb = ('<?xml version="1.0"?>\n<!DOCTYPE robot [\n' + "\n".join(lol) + "\n]>\n"
            '<robot name="b"><link name="&lol9;"/></robot>')
    p = write(tmp_path, bomb)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    with pytest.raises(UrdfError, match=rf"{p}: .*entity declaration"):
        Robot.from_urdf(p)
    assert time.perf_counter() - t0 < 1.0
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 50_000  # KiB


def test_joint_with_missing_parent_link(tmp_path):
    """A joint whose parent link does not exist names the joint and the link."""
    p = write(tmp_path, TWO_LINK.replace('<parent link="link1"/>', '<parent link="link9"/>'))
    with pytest.raises(UrdfError, match="joint 'joint2' names parent link 'link9'"):
        Robot.from_urdf(p)


@pytest.mark.parametrize("jtype", ["floating", "planar"])
def test_floating_or_planar_root(tmp_path, jtype):
    """A floating or planar joint is NotSerialChainError naming it."""
    p = write(tmp_path, TWO_LINK.replace('name="joint1" type="revolute"',
                                         f'name="joint1" type="{jtype}"'))
    with pytest.raises(NotSerialChainError, match=f"joint 'joint1' is of type '{jtype}'"):
        Robot.from_urdf(p)


def test_branching_tree_names_branches(tmp_path):
    """Two moving joints on link1 name both branches and suggest locked_joints."""
    extra = """
  <joint name="joint2b" type="revolute">
    <parent link="link1"/><child link="link2b"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <link name="link2b"><inertial><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
</robot>"""
    p = write(tmp_path, TWO_LINK.replace("</robot>", extra))
    with pytest.raises(NotSerialChainError, match=r"\['joint2', 'joint2b'\].*locked_joints"):
        Robot.from_urdf(p)
    assert Robot.from_urdf(p, locked_joints=["joint2b"]).n == 2


@pytest.mark.parametrize(("mass", "strict"), [("-1", False), ("0", True)])
def test_non_positive_mass(tmp_path, mass, strict):
    """A link with mass < 0 (and, with strict=True, mass 0 with an inertia) names the link;
    Pinocchio alone accepts −1."""
    p = write(tmp_path, TWO_LINK.replace('<mass value="6.25"/>', f'<mass value="{mass}"/>'))
    with pytest.raises(UrdfError, match=f"link 'link2' has mass {float(mass)}"):
        Robot.from_urdf(p, strict=strict)


def test_inertia_not_positive_definite(tmp_path):
    """A negative principal moment names the link."""
    p = write(tmp_path, TWO_LINK.replace('ixx="0.0125"', 'ixx="-0.0125"'))
    with pytest.raises(UrdfError, match="link 'link1' has an inertia that is not positive"):
        Robot.from_urdf(p)


def test_inertia_breaks_triangle_inequality(tmp_path):
    """Moments (0.0125, 0.83, 5) cannot belong to a rigid body."""
    p = write(tmp_path, TWO_LINK.replace('izz="0.8333333333333334"', 'izz="5"'))
    with pytest.raises(UrdfError, match="link 'link1'.*triangle inequality"):
        Robot.from_urdf(p)


@pytest.mark.parametrize(
    ("old", "new", "owner"),
    [
        ('<mass value="10.0"/>', '<mass value="nan"/>', "link 'link1'"),
        ('<origin xyz="1.0 0 0"', '<origin xyz="inf 0 0"', "joint 'joint2'"),
        ('velocity="20" effort="1000"/>\n  </joint>\n\n  <link name="link1">',
         'velocity="NaN" effort="1000"/>\n  </joint>\n\n  <link name="link1">', "joint 'joint1'"),
        ('ixx="0.0078125"', 'ixx="abc"', "link 'link2'"),
    ],
)
def test_non_finite_numbers(tmp_path, old, new, owner):
    """NaN/inf/garbage in any number names the element and its link/joint."""
    assert old in TWO_LINK
    p = write(tmp_path, TWO_LINK.replace(old, new, 1))
    with pytest.raises(UrdfError, match=f"{p}: {owner}: <"):
        Robot.from_urdf(p)


def test_missing_velocity_limit_needed_for_state_box(tmp_path):
    """A missing velocity limit is 'not given' and named when a state box needs it."""
    from nfdi.errors import MissingLimitError

    p = write(tmp_path, TWO_LINK.replace('velocity="20"', 'velocity="0"', 1))
    r = Robot.from_urdf(p)
    assert list(r.velocity_given) == [False, True]
    with pytest.raises(MissingLimitError, match=r"\['joint1'\] have no velocity limit"):
        r.require_velocity_limits()


def test_not_a_robot_document(tmp_path):
    """Another root element is refused."""
    p = write(tmp_path, "<sdf><model/></sdf>")
    with pytest.raises(UrdfError, match="root element is <sdf>"):
        Robot.from_urdf(p)


def test_string_errors_say_string():
    """Errors for URDF text say it came from a string."""
    with pytest.raises(UrdfError, match="<string>: malformed XML"):
        Robot.from_urdf_string("<robot")


def test_point_and_line_masses_are_accepted(tmp_path):
    """Zero principal moments (a point mass, a thin rod) are physical limits, not errors."""
    point = TWO_LINK.replace('ixx="0.0078125" ixy="0" ixz="0" iyy="0.3333333333333333" iyz="0" '
                             'izz="0.3333333333333333"',
                             'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"')
    assert point != TWO_LINK
    assert Robot.from_urdf(write(tmp_path, point, "point.urdf")).n == 2
    rod = TWO_LINK.replace('ixx="0.0125"', 'ixx="0"')
    assert Robot.from_urdf(write(tmp_path, rod, "rod.urdf")).n == 2


def test_unlockable_joint_is_a_clear_error(monkeypatch):
    """A reduction Pinocchio refuses is a UrdfError naming the file and the joints (so100's
    joint 'gripper', named like a link, now locks: tests/test_robot.py)."""
    import pinocchio as pin

    def refuse(*args, **kwargs):
        raise RuntimeError("Several frames match the filter")

    monkeypatch.setattr(pin, "buildReducedModel", refuse)
    with pytest.raises(UrdfError, match=r"so100.*cannot lock the joints \['gripper'\]"):
        Robot.from_example("so100", locked_joints=["gripper"])
