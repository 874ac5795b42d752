"""Shared fixtures: the robots are loaded once per test session (they never change)."""

from __future__ import annotations

import os

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def two_link():
    """The shipped two-link arm."""
    from nfdi.robot import Robot

    return Robot.two_link()


@pytest.fixture(scope="session")
def ur5():
    """UR5 from example-robot-data."""
    from nfdi.robot import Robot

    return Robot.from_example("ur5")


@pytest.fixture(scope="session")
def panda7():
    """Panda with its fingers locked (7 DOF)."""
    from nfdi.robot import Robot

    return Robot.from_example("panda")


def constant_inertia_urdf(axis: str) -> str:
    """A two-joint arm whose links' centres of mass lie on their joint axes (both about
    ``axis``): D(q) constant, C(q, q̇) ≡ 0. With the axes along gravity (z) g ≡ 0 too; with
    horizontal axes only g[0] varies (link 2's mass rides 0.5 m out on link 1)."""
    link = ('<link name="{name}"><inertial><origin xyz="0 0 0"/><mass value="{m}"/><inertia '
            'ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{izz}"/></inertial></link>')
    joint = ('<joint name="{name}" type="revolute"><parent link="{parent}"/><child '
             'link="{child}"/><origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/><limit '
             'lower="-3.14" upper="3.14" velocity="5" effort="100"/></joint>')
    return "".join([
        '<?xml version="1.0"?><robot name="constant_inertia"><link name="base_link"/>',
        joint.format(name="joint1", parent="base_link", child="link1", xyz="0 0 0", axis=axis),
        link.format(name="link1", m=2.0, i=0.02, izz=0.03),
        joint.format(name="joint2", parent="link1", child="link2", xyz="0.5 0 0", axis=axis),
        link.format(name="link2", m=1.0, i=0.01, izz=0.015),
        "</robot>"])


@pytest.fixture(scope="session")
def constant_arm():
    """The constant-inertia arm in a horizontal plane: D, C, g constant over the box."""
    from nfdi.robot import Robot

    return Robot.from_urdf_string(constant_inertia_urdf("0 0 1"))


@pytest.fixture(scope="session")
def constant_arm_upright():
    """The constant-inertia arm with horizontal axes: D, C constant, g[0] varies with q1."""
    from nfdi.robot import Robot

    return Robot.from_urdf_string(constant_inertia_urdf("0 1 0"))
