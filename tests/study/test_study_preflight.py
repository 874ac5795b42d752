"""The pre-flight check (nfdi.study.preflight) and the ArmSetup centre it chooses."""

from __future__ import annotations

import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from nfdi.errors import PreflightError, PreflightWarning
from nfdi.robot import Robot
from nfdi.sim import Scenario, SinusoidReference
from nfdi.study.preflight import (
    FEEDBACK_MARGIN,
    feasible_centre,
    gripper_like_joints,
    preflight,
    reference_torques,
)
from nfdi.study.setup import ArmSetup


@pytest.fixture(scope="module")
def weak_two_link(two_link):
    """The shipped arm with 150 N·m actuators: holding it level needs more than 80 % of it."""
    return Robot.from_urdf_string(two_link.urdf_xml.replace('effort="1000"', 'effort="150"'))


def _level_sine(n=2):
    return SinusoidReference(np.full(n, 0.3), np.ones(n), offsets=np.zeros(n))


def test_reference_torques_are_the_inverse_dynamics(two_link):
    """τ_d = D q̈_d + C q̇_d + g along the reference (Pinocchio, rnea)."""
    ref = _level_sine()
    t = np.linspace(0.0, 2.0, 5)
    tau = reference_torques(two_link, ref, t)[2]
    for i, ti in enumerate(t):
        qi, vi, ai = ref(ti)
        expected = (two_link.inertia(qi) @ ai + two_link.coriolis(qi, vi) @ vi
                    + two_link.gravity(qi))
        np.testing.assert_allclose(tau[i], expected, rtol=1e-10, atol=1e-9)


def test_effort_speed_and_position_findings_name_joint_and_numbers(two_link):
    """One finding (and one warning line) per problem: the joint, the peak, the limit."""
    sc = Scenario(duration=2.0, delta=0.02, reference=_level_sine(), effort_limit=(120.0, 1e3),
                  name="level")
    with pytest.warns(PreflightWarning) as caught:
        report = preflight(two_link, sc)
    effort = report.of_kind("effort")
    assert [f.joint for f in effort] == ["joint1"] and len(caught) == 1
    peak = np.abs(reference_torques(two_link, sc.reference, np.arange(101) * 0.02)[2][:, 0]).max()
    assert effort[0].value == pytest.approx(peak) and effort[0].limit == 120.0
    message = str(caught[0].message)
    assert "\n" not in message and "'joint1'" in message and f"{peak:.3g} N·m" in message
    assert "120 N·m limit" in message and "exceeds the limit" in message
    fast = Scenario(duration=2.0, delta=0.02, name="fast",
                    reference=SinusoidReference([4.0, 0.1], [6.0, 1.0]))
    report = preflight(two_link, fast, warn=False)
    assert [f.joint for f in report.of_kind("speed")] == ["joint1"]
    assert report.of_kind("speed")[0].value == pytest.approx(24.0, rel=1e-3)
    assert [f.joint for f in report.of_kind("position")] == ["joint1"]


def test_strict_raises_with_every_finding(two_link):
    """strict=True: PreflightError carrying the findings; a feasible set-up passes quietly."""
    sc = Scenario(duration=1.0, delta=0.02, reference=_level_sine(), effort_limit=20.0)
    with pytest.raises(PreflightError) as info:
        preflight(two_link, sc, strict=True)
    assert {f.joint for f in info.value.findings} == {"joint1", "joint2"}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert preflight(two_link, sc.replace(effort_limit=None)).ok


def test_gripper_like_joints_by_name_and_structure():
    """By name (gripper, finger, jaw, hand) or structure (prismatic after the last revolute
    joint, a mimic joint); a revolute wrist is not one."""
    xml = """<robot name="r">
      <joint name="j1" type="revolute"/><joint name="wrist" type="revolute"/>
      <joint name="left_finger_joint" type="revolute"/>
      <joint name="follower" type="revolute"><mimic joint="j1"/></joint>
      <joint name="slide" type="prismatic"/>
    </robot>"""
    robot = SimpleNamespace(joint_names=("j1", "wrist", "left_finger_joint", "follower",
                                         "slide"), urdf_xml=xml)
    found = dict(gripper_like_joints(robot))
    assert set(found) == {"slide", "left_finger_joint", "follower"}
    assert "finger" in found["left_finger_joint"] and "mimics 'j1'" in found["follower"]
    prismatic_first = SimpleNamespace(joint_names=("slide", "j1"), urdf_xml=xml)
    assert gripper_like_joints(prismatic_first) == []


def test_feasible_centre_leaves_the_margin(weak_two_link):
    """Where the sine about the middle needs more than 80 % of a limit, the centre found keeps
    the reference within 75 % (the margin and 5 % of slack) along a whole period."""
    amp, freq, phases = np.full(2, 0.3), np.ones(2), np.zeros(2)
    centre, load = feasible_centre(weak_two_link, amp, freq, phases, start=np.zeros(2))
    assert centre is not None and load <= 1 - FEEDBACK_MARGIN - 0.05 + 1e-9
    ref = SinusoidReference(amp, freq, phases=phases, offsets=centre)
    tau = reference_torques(weak_two_link, ref, np.linspace(0, 2 * np.pi, 200))[2]
    assert np.abs(tau).max() / 150.0 <= 0.76
    none, least = feasible_centre(weak_two_link, amp, freq, phases, effort=5.0,
                                  start=np.zeros(2))
    assert none is None and least > 0.8


def test_armsetup_moves_an_infeasible_default_centre_and_says_so(weak_two_link):
    """ArmSetup's default sine: a warning naming the new centre, then scenarios that pass; with
    no feasible centre at all, strict=True raises."""
    with pytest.warns(PreflightWarning, match=r"its centre is moved to q_c = \["):
        arm = ArmSetup(weak_two_link)
        centre = arm.centre
    assert not np.allclose(centre, 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sc = arm.scenario(2.0)
    phases = np.linspace(0.0, np.pi / 2, 2)  # the default sine's
    np.testing.assert_allclose(sc.reference(0.0)[0], centre + 0.3 * np.sin(phases))
    weaker = Robot.from_urdf_string(weak_two_link.urdf_xml.replace('effort="150"',
                                                                   'effort="5"'))
    with pytest.raises(PreflightError, match="no centre of the default sine"):
        ArmSetup(weaker, strict=True).centre  # noqa: B018 - the property computes it
