"""Turning a ROBOT command-line argument into a :class:`~nfdi.robot.Robot`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from nfdi.robot import Robot

__all__ = ["resolve_robot"]


def resolve_robot(
    spec: str,
    package_dirs: Sequence[str] | None = None,
    locked_joints: Sequence[str] | None = None,
) -> Robot:
    """``two_link`` → the shipped arm; an existing path → that URDF; else example-robot-data."""
    if spec == "two_link":
        if locked_joints:
            from nfdi.errors import ConfigError

            raise ConfigError(f"the shipped two_link arm has no joints to lock (asked to lock "
                              f"{list(locked_joints)}); its joints are joint1, joint2")
        return Robot.two_link()
    if spec.endswith(".urdf") or Path(spec).exists():
        return Robot.from_urdf(spec, package_dirs=package_dirs, locked_joints=locked_joints)
    return Robot.from_example(spec, locked_joints=locked_joints)
