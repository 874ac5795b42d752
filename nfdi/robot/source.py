"""Where a robot comes from: shipped URDFs, example-robot-data, and the replay of a source.

A :class:`~nfdi.robot.Robot` records its :attr:`~nfdi.robot.Robot.source`, a JSON-serialisable
description (``"kind"``: ``shipped``, ``example``, ``urdf`` or ``urdf_string``, plus the
modifications applied); :func:`robot_from_source` rebuilds the same robot from it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from nfdi.errors import InvalidChoiceError, RobotNotFoundError, UrdfError
from nfdi.robot.urdf import parse_urdf

if TYPE_CHECKING:
    from nfdi.robot.robot import Robot

__all__ = ["DEFAULT_LOCKED_JOINTS", "example_names", "robot_from_source", "shipped_robot_path"]

#: example-robot-data arms whose gripper joints are locked by default, giving the bare arm.
DEFAULT_LOCKED_JOINTS: dict[str, tuple[str, ...]] = {
    "panda": ("panda_finger_joint1", "panda_finger_joint2"),
    "panda_collision": ("panda_finger_joint1", "panda_finger_joint2"),
    "bravo7_gripper": ("bravo_finger1_joint", "bravo_finger2_joint"),
    "falcon_bravo7_gripper": ("bravo_finger1_joint", "bravo_finger2_joint"),
    "bluevolta_bravo7_gripper": ("bravo_finger1_joint", "bravo_finger2_joint"),
    "z1": ("jointGripper",),
    "so100": ("gripper",),
}

#: the repository's ``robots/`` folder (used when nfdi runs from a source tree).
_SOURCE_TREE_ROBOTS = Path(__file__).resolve().parents[2] / "robots"


def shipped_robot_path(name: str) -> Path:
    """Path of a URDF that ships with nfdi (``robots/<name>/<name>.urdf``)."""
    try:
        from importlib.resources import files

        base = Path(str(files("nfdi.robots")))
    except (ModuleNotFoundError, TypeError):
        base = _SOURCE_TREE_ROBOTS
    path = base / name / f"{name}.urdf"
    if not path.exists():
        alt = _SOURCE_TREE_ROBOTS / name / f"{name}.urdf"
        if alt.exists():
            return alt
        raise RobotNotFoundError(f"nfdi ships no robot '{name}' (looked for '{path}')")
    return path


def example_names() -> tuple[str, ...]:
    """Names of the robots of example-robot-data."""
    from example_robot_data.robots_loader import ROBOTS

    return tuple(sorted(ROBOTS))


def example_urdf(name: str) -> tuple[Path, tuple[str, ...]]:
    """URDF path and package directories of an example-robot-data robot."""
    from os.path import join

    from example_robot_data.robots_loader import ROBOTS
    from example_robot_data.utils import getModelPath

    if name not in ROBOTS:
        raise RobotNotFoundError(name, sorted(ROBOTS))
    loader = ROBOTS[name]
    if not getattr(loader, "urdf_filename", None):
        raise UrdfError(f"example-robot-data robot '{name}' has no URDF (it is an SDF model)")
    rel = join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    model_path = getModelPath(rel)
    return Path(model_path) / rel, (str(Path(model_path).parent.parent),)


def robot_from_source(cls: type[Robot], source: dict[str, Any]) -> Robot:
    """Rebuild a robot of class ``cls`` from its :attr:`~nfdi.robot.Robot.source`."""
    kind = source.get("kind")
    locked = source.get("locked_joints")
    if kind == "shipped":
        robot = cls.two_link() if source.get("shipped") == "two_link" else None
        if robot is None:
            raise RobotNotFoundError(f"unknown shipped robot {source.get('shipped')!r}")
    elif kind == "example":
        robot = cls.from_example(source["example"], locked_joints=locked)
    elif kind in ("urdf", "urdf_string"):
        parsed = parse_urdf(source["urdf_xml"], label=source.get("path", "<string>"),
                            strict=bool(source.get("strict", False)))
        urdf_dir = Path(source["path"]).parent if source.get("path") else None
        base = {k: v for k, v in source.items() if k != "modifications"}
        robot = cls(parsed, package_dirs=source.get("package_dirs", ()),
                    locked_joints=locked or (), urdf_dir=urdf_dir, source=base)
    else:
        raise InvalidChoiceError("robot source kind", kind,
                                 ("shipped", "example", "urdf", "urdf_string"))
    if kind != "example" and locked and tuple(locked) != robot.locked_joints:
        robot = cls(robot._parsed, package_dirs=robot.package_dirs, locked_joints=locked,
                    urdf_dir=robot.urdf_dir, source={**robot.source, "modifications": []})
    return replay_modifications(robot, source.get("modifications", []))


def replay_modifications(robot: Robot, modifications: list[dict[str, Any]]) -> Robot:
    """Apply a source's recorded modifications (perturbation, payload) in order.

    Each is ``{"kind": "perturbed" | "payload", ...}``; files written before the key was
    named ``kind`` say ``"type"``, which is read too.
    """
    for mod in modifications:
        kind = mod.get("kind", mod.get("type"))
        if kind == "perturbed":
            robot = robot.perturbed(mod["fraction"], mod["seed"])
        elif kind == "payload":
            robot = robot.with_payload(**mod["args"])
        else:
            raise InvalidChoiceError("robot modification kind", kind, ("perturbed", "payload"))
    return robot
