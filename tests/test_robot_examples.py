"""nfdi.robot.source.UNUSABLE_EXAMPLES is true: each listed example-robot-data robot fails to
load as a fixed-base serial arm, and every other one loads (so the suggestions are arms)."""

from __future__ import annotations

import warnings

import pytest

from nfdi.errors import NotSerialChainError, RobotNotFoundError, UrdfError
from nfdi.robot import Robot
from nfdi.robot.source import (
    UNUSABLE_EXAMPLES,
    example_names,
    example_urdf,
    usable_example_names,
)
from nfdi.robot.urdf import parse_urdf, read_urdf_file


def _loads_as_an_arm(name: str) -> bool:
    """Whether nfdi's own checks accept the robot's URDF (bypassing the up-front refusal)."""
    from nfdi.robot.source import DEFAULT_LOCKED_JOINTS

    try:
        path, dirs = example_urdf(name)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            parsed = parse_urdf(read_urdf_file(path), label=name)
            Robot(parsed, package_dirs=dirs, locked_joints=DEFAULT_LOCKED_JOINTS.get(name, ()),
                  urdf_dir=path.parent, source={"kind": "example", "example": name})
    except UrdfError:
        return False
    return True


def test_the_unusable_list_is_exactly_the_robots_that_do_not_load():
    """Every installed example robot loads iff it is not in UNUSABLE_EXAMPLES."""
    installed = set(example_names())
    wrong = {name: name in UNUSABLE_EXAMPLES for name in sorted(installed)
             if _loads_as_an_arm(name) == (name in UNUSABLE_EXAMPLES)}
    assert not wrong, ("UNUSABLE_EXAMPLES disagrees with these (True: listed but loads; "
                       f"False: not listed but does not load): {wrong}")


def test_an_unusable_robot_is_refused_up_front_and_never_suggested():
    """from_example names what it is; an unknown name suggests only usable arms."""
    with pytest.raises(NotSerialChainError, match="'allegro_left_hand' is a hand"):
        Robot.from_example("allegro_left_hand")
    with pytest.raises(RobotNotFoundError) as info:
        Robot.from_example("anymall")
    assert info.value.suggestions == () or not set(info.value.suggestions) & set(
        UNUSABLE_EXAMPLES)
    assert not set(info.value.available) & set(UNUSABLE_EXAMPLES)
    assert set(usable_example_names()) == set(example_names()) - set(UNUSABLE_EXAMPLES)
