"""Reading and checking URDF text before Pinocchio sees it.

Pinocchio accepts URDFs that describe impossible arms (a mass of −1, an inertia that breaks
the triangle inequality, NaN offsets). This module rejects them with errors that name the
file and the offending link or joint, and rewrites ``continuous`` joints as ``revolute`` ones
with ±π limits so that every joint has one coordinate (q ∈ Rⁿ).

The checks, in order:
    1. size and DTD: a URDF never needs a document type declaration; refusing ``<!DOCTYPE``
       and ``<!ENTITY`` makes entity-expansion bombs fail at once, in bounded memory;
    2. well-formed XML with a ``<robot>`` root;
    3. every number finite (origins, axes, masses, inertias, limits, dynamics);
    4. the tree: unique link names, every joint's parent and child link exist, one parent per
       link, one root, no floating or planar joints;
    5. yourdfpy's structural validation;
    6. physics of every ``<inertial>``: mass ≥ 0 (0 only for a massless frame link with zero
       inertia), principal moments of inertia ≥ 0 (zero moments, to round-off, are the
       physical limits of point and line masses, which real URDFs use: a mass with zero
       inertia is a point mass) and satisfying the triangle inequality I_a + I_b ≥ I_c.
       A negative moment is refused as "not positive definite".
"""

from __future__ import annotations

import io
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nfdi.errors import NotSerialChainError, UrdfError

__all__ = ["MAX_URDF_BYTES", "ParsedUrdf", "parse_urdf", "read_urdf_file"]

#: URDFs larger than this are refused (the biggest of example-robot-data is ~1 MB).
MAX_URDF_BYTES = 50 * 1024 * 1024

_NUMERIC_ATTRIBUTES: dict[str, tuple[str, ...]] = {
    "origin": ("xyz", "rpy"),
    "axis": ("xyz",),
    "mass": ("value",),
    "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
    "limit": ("lower", "upper", "effort", "velocity"),
    "dynamics": ("damping", "friction"),
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "sphere": ("radius",),
    "mesh": ("scale",),
}


@dataclass(frozen=True)
class ParsedUrdf:
    """A checked URDF.

    Attributes:
        xml: the sanitised text handed to Pinocchio (continuous joints made revolute).
        label: where the text came from (a file path or ``"<string>"``), used in messages.
        robot_name: the ``name`` attribute of ``<robot>``.
        urdf: the yourdfpy model (no meshes loaded), for limits, dynamics and inertials.
        continuous_joints: names of the joints that were ``continuous`` in the source.
    """

    xml: str
    label: str
    robot_name: str
    urdf: object
    continuous_joints: tuple[str, ...]


def read_urdf_file(path: str | Path) -> str:
    """Read a URDF file's text, with errors that name the file."""
    p = Path(path)
    if not p.exists():
        raise UrdfError(f"URDF file not found: '{p}'")
    if not p.is_file():
        raise UrdfError(f"URDF path is not a file: '{p}'")
    size = p.stat().st_size
    if size > MAX_URDF_BYTES:
        raise UrdfError(f"URDF file '{p}' is {size} bytes; the limit is {MAX_URDF_BYTES}")
    try:
        return p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfError(f"cannot read URDF file '{p}': {exc}") from None


def _owner(elem_path: list[ET.Element]) -> str:
    """'link 'x'' or 'joint 'y'' for the innermost named link/joint on the path."""
    for e in reversed(elem_path):
        if e.tag in ("link", "joint") and "name" in e.attrib:
            return f"{e.tag} '{e.attrib['name']}'"
    return "robot"


def _check_numbers(root: ET.Element, label: str) -> None:
    """Every numeric attribute parses as finite floats."""

    def walk(elem: ET.Element, path: list[ET.Element]) -> None:
        attrs = _NUMERIC_ATTRIBUTES.get(elem.tag, ())
        for name in attrs:
            if name not in elem.attrib:
                continue
            text = elem.attrib[name]
            try:
                values = [float(v) for v in text.split()]
            except ValueError:
                raise UrdfError(
                    f"{label}: {_owner(path)}: <{elem.tag} {name}=\"{text}\"> is not a number"
                ) from None
            if not all(math.isfinite(v) for v in values):
                raise UrdfError(
                    f"{label}: {_owner(path)}: <{elem.tag} {name}=\"{text}\"> is not finite "
                    "(NaN or inf)"
                )
        for child in elem:
            walk(child, [*path, child])

    walk(root, [root])


def _check_tree(root: ET.Element, label: str) -> None:
    """Unique links, joints that connect existing links, a single root, no floating base."""
    links = [e.attrib.get("name", "") for e in root.findall("link")]
    seen: set[str] = set()
    for name in links:
        if not name:
            raise UrdfError(f"{label}: a <link> has no name")
        if name in seen:
            raise UrdfError(f"{label}: link '{name}' is defined twice")
        seen.add(name)
    if not links:
        raise UrdfError(f"{label}: the URDF has no <link>")
    parent_of: dict[str, str] = {}
    for j in root.findall("joint"):
        jname = j.attrib.get("name", "?")
        jtype = j.attrib.get("type", "")
        if jtype in ("floating", "planar"):
            raise NotSerialChainError(
                f"{label}: joint '{jname}' is of type '{jtype}'; nfdi controls fixed-base serial "
                "arms only (revolute, continuous, prismatic and fixed joints)"
            )
        for role in ("parent", "child"):
            e = j.find(role)
            if e is None or "link" not in e.attrib:
                raise UrdfError(f"{label}: joint '{jname}' has no <{role} link=...>")
            if e.attrib["link"] not in seen:
                raise UrdfError(
                    f"{label}: joint '{jname}' names {role} link '{e.attrib['link']}', "
                    "which does not exist"
                )
        child = j.find("child").attrib["link"]  # type: ignore[union-attr]
        if child in parent_of:
            raise UrdfError(
                f"{label}: link '{child}' is the child of two joints ('{parent_of[child]}' and "
                f"'{jname}')"
            )
        parent_of[child] = jname
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        raise UrdfError(
            f"{label}: the links must form one tree with a single root; roots found: {roots}"
        )


def _rewrite_continuous(root: ET.Element) -> tuple[str, ...]:
    """Make continuous joints revolute with ±π position limits (in place)."""
    names = []
    for j in root.findall("joint"):
        if j.attrib.get("type") != "continuous":
            continue
        names.append(j.attrib.get("name", "?"))
        j.set("type", "revolute")
        lim = j.find("limit")
        if lim is None:
            lim = ET.SubElement(j, "limit")
        lim.set("lower", repr(-math.pi))
        lim.set("upper", repr(math.pi))
        lim.attrib.setdefault("effort", "0")
        lim.attrib.setdefault("velocity", "0")
    return tuple(names)


def _check_inertials(urdf: object, label: str) -> None:
    """Mass ≥ 0, inertia positive definite with the triangle inequality (per link)."""
    for link in urdf.robot.links:  # type: ignore[attr-defined]
        inertial = link.inertial
        if inertial is None:
            continue
        mass = inertial.mass
        inertia = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia)
        if mass is None:
            raise UrdfError(f"{label}: link '{link.name}' has an <inertial> without <mass>")
        if mass < 0 or (mass == 0 and np.any(inertia != 0)):
            raise UrdfError(
                f"{label}: link '{link.name}' has mass {mass} kg; a mass must be positive "
                "(0 is allowed only for a massless frame link with zero inertia)"
            )
        if mass == 0:
            continue
        eig = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
        scale = max(float(np.max(np.abs(eig))), 1e-300)
        if eig[0] < -1e-12 * scale:
            raise UrdfError(
                f"{label}: link '{link.name}' has an inertia that is not positive definite "
                f"(principal moments {eig.tolist()} kg·m²)"
            )
        if eig[0] + eig[1] < eig[2] * (1 - 1e-9):
            raise UrdfError(
                f"{label}: link '{link.name}' has principal moments {eig.tolist()} kg·m² that "
                "break the triangle inequality I1 + I2 ≥ I3 (no rigid body has them)"
            )


def parse_urdf(xml: str, label: str = "<string>") -> ParsedUrdf:
    """Check URDF text and return it sanitised for Pinocchio.

    Args:
        xml: the URDF document.
        label: where it came from, for error messages (file path or ``"<string>"``).

    Raises:
        UrdfError: malformed, dangerous (DTD/entities) or physically invalid input.
        NotSerialChainError: floating or planar joints.
    """
    if not isinstance(xml, str):
        raise UrdfError(f"{label}: URDF text must be a str, got {type(xml).__name__}")
    if len(xml) > MAX_URDF_BYTES:
        raise UrdfError(f"{label}: URDF text is {len(xml)} characters; limit {MAX_URDF_BYTES}")
    head = xml.upper()
    if "<!DOCTYPE" in head or "<!ENTITY" in head:
        raise UrdfError(
            f"{label}: the URDF contains a document type or entity declaration (<!DOCTYPE/"
            "<!ENTITY); these are refused (entity-expansion attacks) and no URDF needs them"
        )
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise UrdfError(f"{label}: malformed XML: {exc}") from None
    if root.tag != "robot":
        raise UrdfError(f"{label}: the root element is <{root.tag}>, expected <robot>")
    _check_numbers(root, label)
    _check_tree(root, label)
    continuous = _rewrite_continuous(root)
    text = ET.tostring(root, encoding="unicode")

    import yourdfpy

    try:
        urdf = yourdfpy.URDF.load(
            io.StringIO(text), build_scene_graph=False, load_meshes=False,
            load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises several kinds
        raise UrdfError(f"{label}: yourdfpy cannot parse the URDF: {exc}") from None
    errors: list = []
    urdf.validate(validation_fn=lambda errs: errors.extend(errs) or not errs)
    if errors:
        raise UrdfError(f"{label}: invalid URDF: " + "; ".join(str(e) for e in errors))
    _check_inertials(urdf, label)
    return ParsedUrdf(
        xml=text,
        label=label,
        robot_name=root.attrib.get("name", "robot"),
        urdf=urdf,
        continuous_joints=continuous,
    )
