"""The Robot class: loading, structure and limits, and the checked dynamics terms.

Everything downstream asks a :class:`Robot` for D(q), C(q, q̇), g(q) (docs/src/theory.md §0), the
forward dynamics, the joint-torque regressor, and for modified copies (payload, perturbed
inertial parameters, :mod:`nfdi.robot.modify`); the extractor's unchecked fast paths are in
:mod:`nfdi.robot.fast`, where a robot comes from in :mod:`nfdi.robot.source`.

Joint limits follow one convention: a limit that is missing or zero in the URDF is *not given*.
Effort not given means unlimited (``inf``); position not given means ±π for revolute joints
(``±inf`` for prismatic ones); velocity not given is ``inf`` and must be supplied wherever a
state box is needed (:meth:`Robot.require_velocity_limits` names the joints).

``continuous`` joints are loaded as revolute joints with ±π state limits, so that every joint
has one coordinate and q ∈ Rⁿ (Pinocchio would otherwise use (cos q, sin q), nq = 2).
"""

from __future__ import annotations

import contextlib
import hashlib
import math
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from nfdi.errors import (
    NotSerialChainError,
    UnknownFrameError,
    UnknownJointError,
    UrdfError,
    WrongShapeError,
)
from nfdi.robot.fast import FastPaths
from nfdi.robot.modify import Modifications
from nfdi.robot.source import (
    DEFAULT_LOCKED_JOINTS,
    check_usable,
    example_urdf,
    robot_from_source,
    shipped_robot_path,
)
from nfdi.robot.urdf import ParsedUrdf, parse_urdf, read_urdf_file

__all__ = ["Robot"]

_F64 = np.dtype(np.float64)


def _canonical(values: Any) -> bytes:
    """Bytes of ``values`` rounded to 12 decimals, with −0.0 made 0.0 (for hashing)."""
    return (np.round(np.asarray(values, dtype=float), 12) + 0.0).tobytes()


class Robot(FastPaths, Modifications):
    """A fixed-base serial arm: Pinocchio model, limits and dynamics (docs/src/theory.md §0).

        D(q) q̈ + C(q, q̇) q̇ + g(q) = τ

    Build one with :meth:`two_link`, :meth:`from_example`, :meth:`from_urdf`,
    :meth:`from_urdf_string` or :meth:`from_source`. A Robot never changes: :meth:`perturbed`
    and :meth:`with_payload` return new ones.

    Attributes:
        name: the robot's name.
        n: number of joints (nq = nv = n).
        joint_names: the moving joints, root to tip.
        link_names: the link moved by each joint.
        position_lower, position_upper: position limits (n,).
        velocity_limit: velocity limits (n,), ``inf`` where not given.
        velocity_given: (n,) bool, which velocity limits the URDF gives.
        effort_limit: effort limits (n,), ``inf`` (unlimited) where not given.
        damping, friction: joint damping and Coulomb friction of the URDF (n,), 0 if absent
            (a simulation applies them with ``Scenario(joint_friction="urdf")``).
        gravity_vector: gravity acceleration (3,) in the world frame.
        source: JSON-serialisable description from which :meth:`from_source` rebuilds it;
            ``source["path"]`` is the URDF file for robots loaded from a file and for
            example-robot-data robots.
        urdf_xml: the checked URDF text the model was built from (``continuous`` joints
            rewritten as ``revolute``; locked joints still moving in it), e.g. for another
            engine (:class:`~nfdi.sim.mujoco_plant.MuJoCoPlant` reads it).
        model, data: the Pinocchio model and data of the reduced arm.
    """

    def __init__(
        self,
        parsed: ParsedUrdf,
        *,
        package_dirs: Sequence[str | Path] = (),
        locked_joints: Sequence[str] = (),
        urdf_dir: Path | None = None,
        source: dict[str, Any],
    ) -> None:
        self._parsed = parsed
        self.urdf_xml: str = parsed.xml
        self.urdf_dir: Path | None = urdf_dir
        self.package_dirs: tuple[str, ...] = tuple(str(p) for p in package_dirs)
        self.locked_joints: tuple[str, ...] = tuple(locked_joints)
        self.name: str = str(source.get("name") or parsed.robot_name)
        try:
            full = pin.buildModelFromXML(parsed.xml)
        except Exception as exc:  # pinocchio raises RuntimeError/ValueError
            raise UrdfError(f"{parsed.label}: Pinocchio cannot build the model: {exc}") from None
        self._full_model = full
        lock_ids = []
        for jname in self.locked_joints:
            if not full.existJointName(jname):
                raise UnknownJointError(jname, [full.names[i] for i in range(1, full.njoints)],
                                        owner=parsed.label, hint=" (asked to lock it)")
            lock_ids.append(full.getJointId(jname))
        self._lock_ids = lock_ids
        self._q_lock = pin.neutral(full)
        try:
            model = _reduced_model(full, lock_ids, self._q_lock) if lock_ids else full
        except (ValueError, RuntimeError) as exc:
            raise UrdfError(f"{parsed.label}: Pinocchio cannot lock the joints "
                            f"{list(self.locked_joints)}: {exc}") from None
        self._check_serial(model, parsed.label)
        self.model: pin.Model = model
        self.data: pin.Data = model.createData()
        self.n: int = model.nv
        self._probe_bindings()
        self.joint_names: tuple[str, ...] = tuple(model.names[i] for i in range(1, model.njoints))
        self.link_names: tuple[str, ...] = tuple(
            self._link_of_joint(j) for j in range(1, self.n + 1)
        )
        self._check_tip_inertia(parsed.label)
        self._read_limits(parsed)
        self.gravity_vector: np.ndarray = np.array(model.gravity.linear, dtype=float)
        self.source: dict[str, Any] = dict(source)
        self.source.setdefault("modifications", [])
        self.source["locked_joints"] = list(self.locked_joints)
        self._visual: pin.GeometryModel | None = None

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        package_dirs: Sequence[str | Path] | None = None,
        locked_joints: Sequence[str] | None = None,
        strict: bool = False,
    ) -> Robot:
        """Load a URDF file (mesh ``package://`` paths resolved in ``package_dirs``).

        ``strict=True`` refuses a link of mass 0 with a nonzero inertia (by default it is
        accepted, as physics engines accept it, with one warning naming the moving ones).

        Examples:
            >>> from nfdi.robot import Robot, shipped_robot_path
            >>> arm = Robot.from_urdf(shipped_robot_path("two_link"))
            >>> arm.n, arm.joint_names
            (2, ('joint1', 'joint2'))
            >>> arm.effort_limit
            array([1000., 1000.])
        """
        p = Path(path)
        text = read_urdf_file(p)
        parsed = parse_urdf(text, label=str(p), strict=strict)
        dirs = tuple(str(d) for d in (package_dirs or ()))
        source = {"kind": "urdf", "path": str(p.resolve()), "urdf_xml": text,
                  "package_dirs": list(dirs), "name": parsed.robot_name, **_strict(strict)}
        return cls(parsed, package_dirs=dirs, locked_joints=locked_joints or (),
                   urdf_dir=p.resolve().parent, source=source)

    @classmethod
    def from_urdf_string(
        cls,
        xml: str,
        package_dirs: Sequence[str | Path] | None = None,
        locked_joints: Sequence[str] | None = None,
        name: str | None = None,
        strict: bool = False,
    ) -> Robot:
        """Load a URDF document given as text (``strict`` as in :meth:`from_urdf`)."""
        parsed = parse_urdf(xml, label="<string>" if name is None else f"<string {name}>",
                            strict=strict)
        dirs = tuple(str(d) for d in (package_dirs or ()))
        source = {"kind": "urdf_string", "urdf_xml": xml, "package_dirs": list(dirs),
                  "name": name or parsed.robot_name, **_strict(strict)}
        return cls(parsed, package_dirs=dirs, locked_joints=locked_joints or (),
                   urdf_dir=None, source=source)

    @classmethod
    def from_example(cls, name: str, locked_joints: Sequence[str] | None = None) -> Robot:
        """Load a robot of example-robot-data by name (``"ur5"``, ``"panda"``, ...).

        The arms of :data:`DEFAULT_LOCKED_JOINTS` (e.g. ``panda``) get their gripper joints
        locked by default, giving the bare arm (7 DOF for panda); ``locked_joints`` overrides.
        A robot nfdi cannot use as given (a floating base, a hand:
        :data:`~nfdi.robot.source.UNUSABLE_EXAMPLES`) is refused with what it is, unless
        ``locked_joints`` says which joints to lock.

        Raises:
            RobotNotFoundError: an unknown name, with the closest arms ("did you mean").
            NotSerialChainError: a robot of ``UNUSABLE_EXAMPLES`` and no ``locked_joints``.
        """
        if locked_joints is None:
            check_usable(name)
        path, dirs = example_urdf(name)
        locked = DEFAULT_LOCKED_JOINTS.get(name, ()) if locked_joints is None else locked_joints
        parsed = parse_urdf(read_urdf_file(path), label=f"example-robot-data '{name}'")
        source = {"kind": "example", "example": name, "name": name, "path": str(path)}
        return cls(parsed, package_dirs=dirs, locked_joints=locked, urdf_dir=path.parent,
                   source=source)

    @classmethod
    def two_link(cls) -> Robot:
        """The paper's two-link arm as nfdi ships it (``robots/two_link``).

        See docs/src/theory.md §8.
        """
        path = shipped_robot_path("two_link")
        parsed = parse_urdf(read_urdf_file(path), label=str(path))
        return cls(parsed, urdf_dir=path.parent,
                   source={"kind": "shipped", "shipped": "two_link", "name": "two_link"})

    @classmethod
    def from_source(cls, source: dict[str, Any]) -> Robot:
        """Rebuild a robot from its :attr:`source` (e.g. read back from a saved result)."""
        return robot_from_source(cls, source)

    # ------------------------------------------------------------------ structure
    @staticmethod
    def _check_serial(model: pin.Model, label: str) -> None:
        if model.nq != model.nv:
            bad = [model.names[j] for j in range(1, model.njoints) if model.nqs[j] != model.nvs[j]]
            raise UrdfError(f"{label}: joints {bad} have nq ≠ nv; nfdi needs one coordinate "
                            "per joint")
        if model.njoints <= 1:
            raise UrdfError(f"{label}: the arm has no moving joint")
        for j in range(1, model.njoints):
            if model.parents[j] != j - 1:
                parent = model.parents[j]
                siblings = [model.names[c] for c in range(1, model.njoints)
                            if model.parents[c] == parent]
                at = "the base" if parent == 0 else f"joint '{model.names[parent]}'"
                raise NotSerialChainError(
                    f"{label}: not a serial chain: {at} has several moving branches, starting "
                    f"at joints {siblings}; lock the joints of all but one branch with "
                    f"locked_joints=[...]"
                )

    def _check_tip_inertia(self, label: str) -> None:
        """The tip body must have inertia along its joint (else D(q) is singular for every q).

        D_nn, the tip body's inertia about (mass along) the last joint's axis, does not
        depend on q; it is 0 for a tip link with no ``<inertial>``, a massless tip, or a
        massless prismatic tip whatever its inertia.
        """
        n = self.n
        d_nn = float(pin.crba(self.model, self.data, pin.neutral(self.model))[n - 1, n - 1])
        if d_nn > 0.0:
            return
        raise UrdfError(
            f"{label}: the tip link '{self.link_names[-1]}' (moved by joint "
            f"'{self.joint_names[-1]}') has no inertia about the joint's axis (no <inertial>, "
            "or mass 0), so D(q) is singular at every q; give the link an <inertial> with a "
            "mass (and inertia), or lock the joint (locked_joints=[...])"
        )

    def _link_of_joint(self, j: int) -> str:
        for f in self.model.frames:
            if f.parentJoint == j and f.type == pin.FrameType.BODY:
                return f.name
        return self.model.names[j]

    def _read_limits(self, parsed: ParsedUrdf) -> None:
        jmap = {jt.name: jt for jt in parsed.urdf.robot.joints}  # type: ignore[attr-defined]
        n = self.n
        lo, hi = np.empty(n), np.empty(n)
        vel, eff = np.full(n, np.inf), np.full(n, np.inf)
        damping, friction = np.zeros(n), np.zeros(n)
        for i, name in enumerate(self.joint_names):
            jt = jmap[name]
            lim = jt.limit
            revolute = jt.type in ("revolute", "continuous")
            lower = getattr(lim, "lower", None)
            upper = getattr(lim, "upper", None)
            if lower is not None and upper is not None and upper > lower:
                lo[i], hi[i] = lower, upper
            else:
                lo[i], hi[i] = (-math.pi, math.pi) if revolute else (-np.inf, np.inf)
            if lim is not None and lim.velocity is not None and lim.velocity > 0:
                vel[i] = lim.velocity
            if lim is not None and lim.effort is not None and lim.effort > 0:
                eff[i] = lim.effort
            if jt.dynamics is not None:
                damping[i] = jt.dynamics.damping or 0.0
                friction[i] = jt.dynamics.friction or 0.0
        for arr in (lo, hi, vel, eff, damping, friction):
            arr.setflags(write=False)
        self.position_lower, self.position_upper = lo, hi
        self.velocity_limit, self.effort_limit = vel, eff
        self.velocity_given = np.isfinite(vel)
        self.velocity_given.setflags(write=False)
        self.damping, self.friction = damping, friction

    def require_velocity_limits(self) -> np.ndarray:
        """The velocity limits, or MissingLimitError naming the joints that have none."""
        from nfdi.errors import MissingLimitError

        missing = [nm for nm, g in zip(self.joint_names, self.velocity_given, strict=True) if not g]
        if missing:
            raise MissingLimitError(
                f"robot '{self.name}': joints {missing} have no velocity limit in the URDF "
                "(missing or 0); give the velocity bounds explicitly (e.g. "
                "StateBox.from_robot(robot, velocity=[...]))"
            )
        return self.velocity_limit.copy()

    @property
    def locked_joint_positions(self) -> dict[str, tuple[float, ...]]:
        """The configuration each locked joint is held at, by name (Pinocchio's neutral
        configuration of the full model: 0 for revolute and prismatic joints)."""
        full = self._full_model
        return {name: tuple(float(v) for v in self._q_lock[full.idx_qs[jid]:
                                                          full.idx_qs[jid] + full.nqs[jid]])
                for name, jid in zip(self.locked_joints, self._lock_ids, strict=True)}

    @property
    def end_effector_frame(self) -> str:
        """Name of the last body frame attached to the last joint (e.g. ``tool0``)."""
        names = [f.name for f in self.model.frames
                 if f.parentJoint == self.n and f.type == pin.FrameType.BODY]
        return names[-1] if names else self.link_names[-1]

    @property
    def fingerprint(self) -> str:
        """SHA-256 (16 hex digits) of what D(q), C(q, q̇), g(q) are made of (identifies a model).

        The joint types and axes, the joint placements, the inertial parameters (rounded to
        12 decimals) and gravity — not the name, source or file path: one URDF loaded from a
        file or from a string has one fingerprint.
        """
        h = hashlib.sha256()
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            h.update(joint.shortname().encode())
            axis = getattr(joint.extract(), "axis", None)
            if axis is not None:
                h.update(_canonical(axis))
            h.update(_canonical(self.model.jointPlacements[j].homogeneous))
        h.update(_canonical(self.inertial_parameters()))
        h.update(_canonical(self.gravity_vector))
        return h.hexdigest()[:16]

    def __repr__(self) -> str:
        return f"Robot(name={self.name!r}, n={self.n}, joints={list(self.joint_names)})"

    def summary(self) -> str:
        """A human-readable table of joints, limits, masses and the URDF's joint damping and
        friction (``<dynamics>``, applied by a simulation only with ``joint_friction``)."""
        lines = [f"robot '{self.name}': {self.n} joints, gravity "
                 f"{self.gravity_vector.tolist()} m/s²"]
        lines.append(f"  {'joint':<24}{'link':<22}{'position':>22}{'velocity':>10}"
                     f"{'effort':>10}{'mass':>11}{'damping':>13}{'friction':>9}")
        lines.append(f"  {'':<46}{'[rad]':>22}{'[rad/s]':>10}{'[N·m]':>10}{'[kg]':>11}"
                     f"{'[N·m·s/rad]':>13}{'[N·m]':>9}")
        for i in range(self.n):
            m = self.model.inertias[i + 1].mass
            lines.append(
                f"  {self.joint_names[i]:<24}{self.link_names[i]:<22}"
                f"{f'[{self.position_lower[i]:+.3f}, {self.position_upper[i]:+.3f}]':>22}"
                f"{self.velocity_limit[i]:>10.3g}{self.effort_limit[i]:>10.4g}{m:>11.4g}"
                f"{self.damping[i]:>13.3g}{self.friction[i]:>9.3g}"
            )
        prismatic = [self.joint_names[j - 1] for j in range(1, self.model.njoints)
                     if self.model.joints[j].shortname().startswith("JointModelP")]
        if prismatic:
            lines.append(f"  prismatic joints ({', '.join(prismatic)}): position [m], velocity "
                         "[m/s], effort [N], damping [N·s/m], friction [N]")
        if self.locked_joints:
            lines.append(f"  locked joints: {', '.join(self.locked_joints)}")
        if self.source.get("modifications"):
            lines.append(f"  modifications: {self.source['modifications']}")
        return "\n".join(lines)

    # ------------------------------------------------------------------ dynamics
    def _vec(self, name: str, x: Any) -> np.ndarray:
        if type(x) is np.ndarray and x.dtype == _F64 and x.shape == self._shape_n:
            return x  # the common case, without a conversion
        a = np.asarray(x, dtype=float)
        if a.shape != (self.n,):
            raise WrongShapeError(name, (self.n,), a.shape, owner=f"robot '{self.name}'")
        return a

    def inertia(self, q: np.ndarray) -> np.ndarray:
        """D(q), the joint-space inertia matrix (n, n), symmetric (Pinocchio's crba), fresh."""
        D = pin.crba(self.model, self.data, self._vec("q", q))
        return D if self._pin_symmetric else np.where(self._upper, D, D.T)

    def coriolis(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, q̇) (n, n), Pinocchio's Coriolis matrix: Ḋ − 2C is skew-symmetric; fresh."""
        C = pin.computeCoriolisMatrix(self.model, self.data, self._vec("q", q),
                                      self._vec("v", v))
        return C if self._pin_fresh else np.array(C)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """g(q) (n,), the generalized gravity torques; fresh."""
        g = pin.computeGeneralizedGravity(self.model, self.data, self._vec("q", q))
        return g if self._pin_fresh else np.array(g)

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, q̇) q̇ + g(q) (n,) (Pinocchio's nonLinearEffects)."""
        b = pin.nonLinearEffects(self.model, self.data, self._vec("q", q), self._vec("v", v))
        return b if self._pin_fresh else np.array(b)

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """q̈ = D⁻¹(τ − C q̇ − g) (n,), Pinocchio's articulated-body algorithm; fresh."""
        a = pin.aba(self.model, self.data, self._vec("q", q), self._vec("v", v),
                    self._vec("tau", tau))
        return a if self._pin_fresh else np.array(a)

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """τ = D q̈ + C q̇ + g (n,), Pinocchio's recursive Newton–Euler algorithm; fresh."""
        tau = pin.rnea(self.model, self.data, self._vec("q", q), self._vec("v", v),
                       self._vec("a", a))
        return tau if self._pin_fresh else np.array(tau)

    def regressor(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Y(q, q̇, q̈) (n, 10n) with Y π = τ (Pinocchio's joint-torque regressor)."""
        return np.array(pin.computeJointTorqueRegressor(
            self.model, self.data, self._vec("q", q), self._vec("v", v), self._vec("a", a)))

    def slotine_li_regressor(
        self, q: np.ndarray, v: np.ndarray, v_r: np.ndarray, a_r: np.ndarray
    ) -> np.ndarray:
        """Y_SL (n, 10n) with Y_SL π = D(q) q̈_r + C(q, q̇) q̇_r + g(q).

        From the joint-torque regressor and the symmetry of the Christoffel symbols::

            Y_SL = Y(q, 0, q̈_r) + ½ [Y(q, q̇ + q̇_r, 0) − Y(q, q̇, 0) − Y(q, q̇_r, 0) + Y(q, 0, 0)]
        """
        q, v = self._vec("q", q), self._vec("v", v)
        v_r, a_r = self._vec("v_r", v_r), self._vec("a_r", a_r)
        z = np.zeros(self.n)

        def Y(vv: np.ndarray, aa: np.ndarray) -> np.ndarray:
            return pin.computeJointTorqueRegressor(self.model, self.data, q, vv, aa).copy()

        return Y(z, a_r) + 0.5 * (Y(v + v_r, z) - Y(v, z) - Y(v_r, z) + Y(z, z))

    def gravity_jacobian(self, q: np.ndarray) -> np.ndarray:
        """∂g/∂q (n, n) (Pinocchio's generalized-gravity derivatives)."""
        q = np.ascontiguousarray(self._vec("q", q))
        return np.array(pin.computeGeneralizedGravityDerivatives(self.model, self.data, q))

    def inertial_parameters(self) -> np.ndarray:
        """π (10n,): each moving body's (m, m c, I) as Pinocchio orders them, root to tip."""
        return np.concatenate([self.model.inertias[j].toDynamicParameters()
                               for j in range(1, self.n + 1)])

    def frame_position(self, q: np.ndarray, frame: str) -> np.ndarray:
        """World position (3,) of a frame at configuration q."""
        if not self.model.existFrame(frame):
            raise UnknownFrameError(frame, [f.name for f in self.model.frames],
                                    owner=f"robot '{self.name}'")
        pin.framesForwardKinematics(self.model, self.data, self._vec("q", q))
        return np.array(self.data.oMf[self.model.getFrameId(frame)].translation)

    def visual_geometry(self) -> pin.GeometryModel:
        """The URDF's visual geometry, consistent with :attr:`model` (locked joints merged)."""
        if self._visual is None:
            try:
                geom = pin.buildGeomFromUrdfString(self._full_model, self.urdf_xml, pin.VISUAL,
                                                   package_dirs=list(self.package_dirs)
                                                   + ([str(self.urdf_dir)] if self.urdf_dir
                                                      else []))
            except Exception as exc:
                raise UrdfError(f"robot '{self.name}': cannot build its visual geometry: {exc}"
                                ) from None
            if self._lock_ids:
                with _lock_names_apart(self._full_model, self._lock_ids):
                    _, geoms = pin.buildReducedModel(self._full_model, [geom], self._lock_ids,
                                                     self._q_lock)
                geom = geoms[0]
            self._visual = geom
        return self._visual


def _strict(strict: bool) -> dict[str, bool]:
    """``{"strict": True}`` for a source loaded in strict mode (replayed by from_source)."""
    return {"strict": True} if strict else {}


_TEMPORARY = "\x00nfdi"


def _reduced_model(full: pin.Model, lock_ids: list[int], q_lock: np.ndarray) -> pin.Model:
    """``pin.buildReducedModel`` that also locks a joint named like a link (so100's
    ``gripper``): see :func:`_lock_names_apart`."""
    with _lock_names_apart(full, lock_ids):
        model = pin.buildReducedModel(full, lock_ids, q_lock)
    for i, frame in enumerate(model.frames):
        if frame.name.endswith(_TEMPORARY):
            _rename_frame(model, i, frame.name[: -len(_TEMPORARY)])
    return model


@contextlib.contextmanager
def _lock_names_apart(full: pin.Model, lock_ids: list[int]) -> Iterator[None]:
    """Pinocchio finds a locked joint's frame by name alone: for the reduction, any other frame
    of that name is renamed (and named back afterwards)."""
    clashes = [(i, full.names[jid]) for jid in lock_ids for i, frame in enumerate(full.frames)
               if frame.name == full.names[jid] and frame.type != pin.FrameType.JOINT]
    for i, name in clashes:
        _rename_frame(full, i, name + _TEMPORARY)
    try:
        yield
    finally:
        for i, name in clashes:
            _rename_frame(full, i, name)


def _rename_frame(model: pin.Model, index: int, name: str) -> None:
    frame = model.frames[index]
    frame.name = name
    model.frames[index] = frame
