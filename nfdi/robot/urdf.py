"""Reading and checking URDF text before Pinocchio sees it.

Pinocchio accepts URDFs that describe impossible arms (a mass of −1, an inertia that breaks
the triangle inequality, NaN offsets). This module rejects them with errors that name the
file and the offending link or joint, and rewrites ``continuous`` joints as ``revolute`` ones
with ±π limits so that every joint has one coordinate (q ∈ Rⁿ).

The checks, in order:
    1. size (in UTF-8 bytes) and DTD: a URDF never needs a document type declaration;
       refusing ``<!DOCTYPE`` and ``<!ENTITY`` makes entity-expansion bombs fail at once, in
       bounded memory;
    2. well-formed XML with a ``<robot>`` root, nested at most :data:`MAX_URDF_DEPTH` deep,
       with at most :data:`MAX_URDF_LINKS` links and as many joints (Pinocchio's build time
       and memory grow with them);
    3. every number finite (origins, axes, masses, inertias, limits, dynamics), and origins,
       masses and inertias below :data:`MAX_MAGNITUDE` (larger ones overflow D(q));
    4. the tree: unique link and joint names, every joint's parent and child link exist, one
       parent per link, one root, no floating or planar joints;
    5. the joints: a moving joint's axis is not zero; position limits are not inverted
       (lower > upper) or empty (lower = upper ≠ 0; lower = upper = 0 means "not given");
    6. yourdfpy's structural validation;
    7. physics of every ``<inertial>``: mass ≥ 0, principal moments of inertia ≥ 0 (zero
       moments, to round-off, are the physical limits of point and line masses, which real
       URDFs use: a mass with zero inertia is a point mass) and satisfying the triangle
       inequality I_a + I_b ≥ I_c. A negative moment is refused as "not positive definite".
       A massless link with a nonzero inertia (common: fixed base links, flanges and hands
       of the iiwa and Franka collections) is accepted as physics engines accept it — its
       rotational inertia counts, its zero mass adds nothing — with one warning naming the
       links that move (a link fixed to the root cannot matter: no warning); ``strict=True``
       refuses it.

A ``<limit>`` without ``effort`` or ``velocity`` (urdfdom refuses it) reads as "not given".
"""

from __future__ import annotations

import io
import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nfdi.errors import NfdiWarning, NotSerialChainError, UrdfError

__all__ = [
    "MAX_MAGNITUDE",
    "MAX_URDF_BYTES",
    "MAX_URDF_DEPTH",
    "MAX_URDF_LINKS",
    "ParsedUrdf",
    "parse_urdf",
    "read_urdf_file",
]

#: URDFs larger than this (UTF-8 bytes) are refused (the biggest of example-robot-data is
#: ~0.2 MB).
MAX_URDF_BYTES = 50 * 1024 * 1024
#: Deepest element nesting accepted (a URDF needs ~6 levels; vendor extensions a few more).
MAX_URDF_DEPTH = 64
#: Most links (and, separately, joints) accepted (example-robot-data's largest has 130/220).
MAX_URDF_LINKS = 1000
#: Largest magnitude of an origin offset (m), a mass (kg) or an inertia entry (kg·m²); larger
#: values are unit mistakes and make D(q) overflow.
MAX_MAGNITUDE: dict[tuple[str, str], tuple[float, str]] = {
    ("origin", "xyz"): (1e4, "m"),
    ("mass", "value"): (1e9, "kg"),
    **{("inertia", k): (1e12, "kg·m²") for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
}
_MOVING_TYPES = ("revolute", "continuous", "prismatic")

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
        massless_links: moving links with mass 0 and a nonzero inertia (accepted, warned).
    """

    xml: str
    label: str
    robot_name: str
    urdf: object
    continuous_joints: tuple[str, ...]
    massless_links: tuple[str, ...] = ()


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


def _check_shape(root: ET.Element, label: str) -> None:
    """Nesting depth and the number of links and joints are bounded."""
    stack = [(root, 1)]
    while stack:  # iterative: a deep document must not exhaust Python's recursion
        elem, depth = stack.pop()
        if depth > MAX_URDF_DEPTH:
            raise UrdfError(
                f"{label}: elements are nested more than {MAX_URDF_DEPTH} deep (at <{elem.tag}>);"
                " a URDF needs a handful of levels — this is not a URDF robot description"
            )
        stack.extend((child, depth + 1) for child in elem)
    for tag in ("link", "joint"):
        count = len(root.findall(tag))
        if count > MAX_URDF_LINKS:
            raise UrdfError(
                f"{label}: the URDF has {count} {tag}s; the limit is {MAX_URDF_LINKS} (an arm "
                "has tens; merge fixed links or load only the arm's part of the description)"
            )


def _check_value(elem: ET.Element, name: str, owner: str, label: str) -> None:
    """One numeric attribute: parses as floats, finite, below its magnitude limit."""
    text = elem.attrib[name]
    where = f"{label}: {owner}: <{elem.tag} {name}=\"{text}\">"
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        raise UrdfError(f"{where} is not a number") from None
    if not all(math.isfinite(v) for v in values):
        raise UrdfError(f"{where} is not finite (NaN or inf)")
    limit = MAX_MAGNITUDE.get((elem.tag, name))
    if limit is not None and any(abs(v) > limit[0] for v in values):
        raise UrdfError(
            f"{where} holds a value larger than {limit[0]:g} {limit[1]} (the limit nfdi "
            "accepts; larger values overflow the dynamics) — check the units"
        )


def _check_numbers(root: ET.Element, label: str) -> None:
    """Every numeric attribute parses as finite floats of a plausible magnitude."""
    stack = [(root, "robot")]
    while stack:
        elem, owner = stack.pop()
        if elem.tag in ("link", "joint") and "name" in elem.attrib:
            owner = f"{elem.tag} '{elem.attrib['name']}'"
        for name in _NUMERIC_ATTRIBUTES.get(elem.tag, ()):
            if name in elem.attrib:
                _check_value(elem, name, owner, label)
        stack.extend((child, owner) for child in reversed(elem))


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
    joint_names: set[str] = set()
    for j in root.findall("joint"):
        jname = j.attrib.get("name", "?")
        if jname in joint_names:
            raise UrdfError(f"{label}: joint '{jname}' is defined twice; rename one of them")
        joint_names.add(jname)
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


def _check_joints(root: ET.Element, label: str) -> None:
    """Moving joints: a nonzero axis; position limits neither inverted nor empty."""
    for j in root.findall("joint"):
        jname, jtype = j.attrib.get("name", "?"), j.attrib.get("type", "")
        if jtype not in _MOVING_TYPES:
            continue
        axis = j.find("axis")
        if axis is not None and "xyz" in axis.attrib:
            if all(float(v) == 0.0 for v in axis.attrib["xyz"].split()):
                raise UrdfError(
                    f"{label}: joint '{jname}' has <axis xyz=\"{axis.attrib['xyz']}\">, a zero "
                    "axis; give the unit vector the joint turns about (or slides along)"
                )
        lim = j.find("limit")
        if jtype == "continuous" or lim is None or not {"lower", "upper"} <= set(lim.attrib):
            continue
        lower, upper = float(lim.attrib["lower"]), float(lim.attrib["upper"])
        if lower > upper or (lower == upper and lower != 0.0):
            what = "inverted (lower > upper)" if lower > upper else "empty (lower = upper)"
            raise UrdfError(
                f"{label}: joint '{jname}' has position limits lower = {lim.attrib['lower']}, "
                f"upper = {lim.attrib['upper']}: {what}; give lower < upper (lower = upper = 0 "
                "means 'not given': ±π for a revolute joint)"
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


def _fill_missing_limits(root: ET.Element) -> None:
    """``effort``/``velocity`` missing from a moving joint's ``<limit>``: "0", not given."""
    for j in root.findall("joint"):
        lim = j.find("limit")
        if lim is not None and j.attrib.get("type") in _MOVING_TYPES:
            lim.attrib.setdefault("effort", "0")
            lim.attrib.setdefault("velocity", "0")


def _static_links(urdf: object) -> set[str]:
    """The root link and the links fixed to it (they never move)."""
    joints = urdf.robot.joints  # type: ignore[attr-defined]
    children = {j.child for j in joints}
    static = {lk.name for lk in urdf.robot.links if lk.name not in children}  # type: ignore
    grew = True
    while grew:
        grew = False
        for j in joints:
            if j.type == "fixed" and j.parent in static and j.child not in static:
                static.add(j.child)
                grew = True
    return static


def _check_inertials(urdf: object, label: str, strict: bool) -> tuple[str, ...]:
    """Mass ≥ 0, inertia positive definite with the triangle inequality (per link).

    Returns the moving links with mass 0 and a nonzero inertia (refused when ``strict``).
    """
    static = _static_links(urdf)
    massless = []
    for link in urdf.robot.links:  # type: ignore[attr-defined]
        inertial = link.inertial
        if inertial is None:
            continue
        mass = inertial.mass
        inertia = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia)
        if mass is None:
            raise UrdfError(f"{label}: link '{link.name}' has an <inertial> without <mass>")
        if mass < 0 or (strict and mass == 0 and np.any(inertia != 0)):
            raise UrdfError(
                f"{label}: link '{link.name}' has mass {mass} kg; a mass must be positive "
                "(0 is allowed only for a massless frame link with zero inertia)"
            )
        if mass == 0 and not np.any(inertia != 0):
            continue
        if mass == 0 and link.name not in static:
            massless.append(link.name)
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
    return tuple(massless)


def parse_urdf(xml: str, label: str = "<string>", strict: bool = False) -> ParsedUrdf:
    """Check URDF text and return it sanitised for Pinocchio.

    Args:
        xml: the URDF document.
        label: where it came from, for error messages (file path or ``"<string>"``).
        strict: refuse a link with mass 0 and a nonzero inertia (default: accept it with a
            warning naming the links that move).

    Raises:
        UrdfError: malformed, dangerous (DTD/entities) or physically invalid input.
        NotSerialChainError: floating or planar joints.
    """
    if not isinstance(xml, str):
        raise UrdfError(f"{label}: URDF text must be a str, got {type(xml).__name__}")
    size = len(xml) if xml.isascii() else len(xml.encode("utf-8", errors="surrogatepass"))
    if size > MAX_URDF_BYTES:
        raise UrdfError(f"{label}: URDF text is {size} bytes (UTF-8); the limit is "
                        f"{MAX_URDF_BYTES} bytes")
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
    _check_shape(root, label)
    _check_numbers(root, label)
    _check_tree(root, label)
    _check_joints(root, label)
    continuous = _rewrite_continuous(root)
    _fill_missing_limits(root)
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
    massless = _check_inertials(urdf, label, strict)
    if massless:
        names = ", ".join(f"'{name}'" for name in massless)
        warnings.warn(f"{label}: link(s) {names} have mass 0 and a nonzero inertia; the inertia "
                      "is used as given, as physics engines do (strict=True refuses this)",
                      NfdiWarning, stacklevel=3)
    return ParsedUrdf(
        xml=text,
        label=label,
        robot_name=root.attrib.get("name", "robot"),
        urdf=urdf,
        continuous_joints=continuous,
        massless_links=massless,
    )
