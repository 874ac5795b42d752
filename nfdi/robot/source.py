"""Where a robot comes from: shipped URDFs, example-robot-data, and the replay of a source.

The example-robot-data robots nfdi cannot use as given (floating bases, hands, branching
trees) are :data:`UNUSABLE_EXAMPLES`: asked for by name, they are refused up front saying what
they are, and an unknown name gets the closest usable arms ("did you mean", :func:`not_found`).

A :class:`~nfdi.robot.Robot` records its :attr:`~nfdi.robot.Robot.source`, a JSON-serialisable
description (``"kind"``: ``shipped``, ``example``, ``urdf`` or ``urdf_string``, plus the
modifications applied); :func:`robot_from_source` rebuilds the same robot from it.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import TYPE_CHECKING, Any

from nfdi.errors import InvalidChoiceError, NotSerialChainError, RobotNotFoundError, UrdfError
from nfdi.robot.urdf import parse_urdf

if TYPE_CHECKING:
    from nfdi.robot.robot import Robot

__all__ = ["DEFAULT_LOCKED_JOINTS", "UNUSABLE_EXAMPLES", "check_usable", "example_names",
           "not_found", "robot_from_source", "shipped_robot_path", "usable_example_names"]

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

_QUADRUPED = "a floating-base quadruped"
_HUMANOID = "a floating-base humanoid"
_BIPED = "a floating-base biped"
_AERIAL = "an aerial vehicle (a floating base with no arm joint)"
_HAND = "a hand (several fingers branch from its palm: no serial chain)"
_UPPER_BODY = "an upper body (arms and head branch from the torso: no serial chain)"
_MOBILE = "a mobile manipulator (a floating base; wheels, torso and arms branch: no serial chain)"

#: example-robot-data robots nfdi cannot use as given, and why (tests/test_robot_examples.py
#: checks that each fails to load and every other one loads). nfdi needs a fixed-base serial
#: arm; ``locked_joints`` can cut some of these down to one (e.g. baxter's left arm).
UNUSABLE_EXAMPLES: dict[str, str] = {
    "a1": _QUADRUPED, "anymal": _QUADRUPED, "anymal_c": _QUADRUPED,
    "anymal_kinova": _QUADRUPED + " carrying an arm", "b1": _QUADRUPED,
    "b1_z1": _QUADRUPED + " carrying an arm", "go1": _QUADRUPED, "go2": _QUADRUPED,
    "hyq": _QUADRUPED, "laikago": _QUADRUPED, "quadruped": _QUADRUPED, "solo8": _QUADRUPED,
    "solo12": _QUADRUPED,
    "bolt": _BIPED, "cassie": _BIPED + " (an SDF model, no URDF)",
    "alexander": _HUMANOID, "centauro": _HUMANOID + " on wheeled legs", "g1": _HUMANOID,
    "g1_with_hands": _HUMANOID, "human": _HUMANOID, "icub": _HUMANOID,
    "icub_reduced": _HUMANOID, "romeo": _HUMANOID, "simple_humanoid": _HUMANOID,
    "simple_humanoid_classical": _HUMANOID, "talos": _HUMANOID, "talos_box": _HUMANOID,
    "talos_full": _HUMANOID, "talos_full_box": _HUMANOID, "talos_legs": _HUMANOID,
    "hector": _AERIAL, "iris": _AERIAL,
    "allegro_left_hand": _HAND, "allegro_right_hand": _HAND,
    "alex_nub_hands": _UPPER_BODY, "alex_psyonic_hands": _UPPER_BODY,
    "alex_sake_hands": _UPPER_BODY, "baxter": _UPPER_BODY,
    "pr2": _MOBILE, "tiago": _MOBILE, "tiago_dual": _MOBILE, "tiago_no_hand": _MOBILE,
    "tiago_pro": _MOBILE,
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


def usable_example_names() -> tuple[str, ...]:
    """The example-robot-data robots nfdi can use as given (sorted): every name but
    :data:`UNUSABLE_EXAMPLES`."""
    return tuple(n for n in example_names() if n not in UNUSABLE_EXAMPLES)


def check_usable(name: str) -> None:
    """NotSerialChainError for an example robot of :data:`UNUSABLE_EXAMPLES` (saying what it
    is and which arms nfdi can use); nothing for any other name."""
    if name in UNUSABLE_EXAMPLES:
        raise NotSerialChainError(
            f"example-robot-data '{name}' is {UNUSABLE_EXAMPLES[name]}: nfdi needs a "
            "fixed-base serial arm (locked_joints / --locked-joints may leave one chain of "
            f"it); the arms nfdi can use: {', '.join(usable_example_names())}")


def not_found(name: str, *, shipped: bool = False) -> RobotNotFoundError:
    """The error for an unknown robot name: the closest usable names first ("did you mean"),
    then all of them (``two_link`` too when ``shipped``)."""
    usable = (("two_link",) if shipped else ()) + usable_example_names()
    close = difflib.get_close_matches(name, usable, n=3, cutoff=0.6)
    if Path(name).is_dir():
        hint = f" ('{name}' is a folder here, not a URDF file: name the .urdf file inside it)"
    else:
        hint = " (or a URDF file: a path ending in .urdf or .xml)" if shipped else ""
    where = "nfdi and example-robot-data have" if shipped else "example-robot-data has"
    return RobotNotFoundError(name, usable, where=where, suggestions=close,
                              what="the arms nfdi can use are", hint=hint)


def example_urdf(name: str) -> tuple[Path, tuple[str, ...]]:
    """URDF path and package directories of an example-robot-data robot."""
    from os.path import join

    from example_robot_data.robots_loader import ROBOTS
    from example_robot_data.utils import getModelPath

    if name not in ROBOTS:
        raise not_found(name)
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
