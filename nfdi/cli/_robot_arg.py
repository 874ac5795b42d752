"""Turning a ROBOT command-line argument into a :class:`~nfdi.robot.Robot`."""

from __future__ import annotations

from collections.abc import Sequence

from nfdi.robot import Robot

__all__ = ["resolve_robot"]


def resolve_robot(
    spec: str,
    package_dirs: Sequence[str] | None = None,
    locked_joints: Sequence[str] | None = None,
) -> Robot:
    """The robot a ROBOT argument means (:func:`nfdi.study.setup.load_robot`: ``two_link``;
    a ``.urdf``/``.xml`` name or an existing file; an example-robot-data name — a folder
    named like a robot does not shadow it)."""
    from nfdi.study.setup import load_robot

    return load_robot(spec, package_dirs=package_dirs, locked_joints=locked_joints)
