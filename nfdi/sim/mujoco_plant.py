"""MuJoCo as the plant: the same arm simulated by an independent physics engine.

Needs ``pip install "nfdi[mujoco]"``. The MuJoCo model is built from the Robot's own URDF text
(:attr:`~nfdi.Robot.urdf_xml`) with:

- visuals and collisions stripped (no meshes are needed), contacts disabled, and no automatic
  reset on a numerical blow-up (the simulation loop reports divergence instead);
- the Robot's locked joints made ``fixed`` (at q = 0, where nfdi locks them);
- ``balanceinertia`` off (MuJoCo would otherwise change inertias that break its checks);
- joint ranges off (MuJoCo would otherwise enforce the URDF ``<limit>`` as constraints);
- a link of mass 0 with a nonzero inertia given :data:`MASSLESS_MASS` kg: MuJoCo drops the
  inertia of a massless body where Pinocchio (and nfdi) count it;
- the URDF's ``<dynamics damping friction>`` not imported (``Scenario.joint_friction`` decides
  whether the plant has joint friction, as on the Pinocchio plant);
- gravity = the Robot's, timestep = the scenario's plant step.

At construction — before the user's damping, armature and frictionloss are applied, since
MuJoCo's mass matrix includes armature — MuJoCo's mass matrix and bias C q̇ + g are compared
with Pinocchio's at a few seeded states; a relative difference above :data:`CHECK_TOLERANCE`
is a :class:`~nfdi.errors.ModelMismatchError` naming the worst joint: a URDF that the two
parsers read differently must not silently give another plant.

The joint torque (actuators after saturation, plus disturbances) enters as
``qfrc_applied``; payload changes and perturbed robots set the moving bodies' inertias from
the Robot's Pinocchio model (body frame = joint frame in both).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.errors import ConfigError, ModelMismatchError
from nfdi.sim.friction import resolve_friction
from nfdi.sim.plant_spec import PlantSpec

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot
    from nfdi.sim.scenario import Scenario

__all__ = ["CHECK_TOLERANCE", "MASSLESS_MASS", "MuJoCoPlant", "check_against_pinocchio",
           "mujoco_dynamics", "mujoco_xml"]

#: Largest relative Frobenius difference of M and of the bias accepted at construction.
CHECK_TOLERANCE = 1e-8
#: Mass (kg) MuJoCo gets for a URDF link of mass 0 with a nonzero inertia, so that it keeps
#: the inertia (its m r² in M, ~1e-13 kg·m², is far below :data:`CHECK_TOLERANCE`).
MASSLESS_MASS = 1e-12
#: RK4's stability limit on the negative real axis: |h λ| < 2.785.
_RK4_STABLE = 2.78
_CHECK_STATES = 5


def _import_mujoco() -> Any:
    try:
        import mujoco
    except ImportError:
        raise ConfigError('the MuJoCo plant needs the mujoco package: pip install '
                          '"nfdi[mujoco]"') from None
    return mujoco


def mujoco_xml(robot: Robot) -> str:
    """The Robot's URDF as MuJoCo should read it (module docstring's list)."""
    root = ET.fromstring(robot.urdf_xml)
    for tag in ("transmission", "gazebo", "mujoco"):
        for e in root.findall(tag):
            root.remove(e)
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
        _give_massless_inertia_a_mass(link)
    locked = set(robot.locked_joints)
    for joint in root.findall("joint"):
        if joint.attrib.get("name") in locked:
            joint.set("type", "fixed")
        for e in joint.findall("dynamics"):
            joint.remove(e)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", {"balanceinertia": "false", "discardvisual": "true",
                                    "fusestatic": "true", "strippath": "true"})
    return ET.tostring(root, encoding="unicode")


def _give_massless_inertia_a_mass(link: ET.Element) -> None:
    mass, inertia = link.find("inertial/mass"), link.find("inertial/inertia")
    if mass is None or inertia is None or float(mass.attrib.get("value", "0")) != 0.0:
        return
    if any(float(inertia.attrib.get(k, "0")) != 0.0
           for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")):
        mass.set("value", repr(MASSLESS_MASS))


class MuJoCoPlant:
    """The arm in MuJoCo (see the module docstring).

    Args:
        robot: the simulated arm (a :class:`~nfdi.Robot`).
        integrator: ``"rk4"`` (default), ``"euler"`` or ``"implicitfast"``.
        joint_damping: extra joint damping in N·m·s/rad, one value or one per joint
            (unknown to the controllers).
        armature: extra rotor inertia in kg·m² per joint.
        frictionloss: extra dry friction in N·m per joint (MuJoCo's frictionloss constraint).

    Raises:
        ConfigError: mujoco not installed, or an option of the wrong size.
        ModelMismatchError: MuJoCo's M or bias differ from Pinocchio's beyond
            :data:`CHECK_TOLERANCE` (relative), naming the worst joint.
    """

    def __init__(self, robot: Robot, integrator: str = "rk4", joint_damping: Any = 0.0,
                 armature: Any = 0.0, frictionloss: Any = 0.0) -> None:
        self.spec = PlantSpec("mujoco", integrator, joint_damping, armature, frictionloss)
        mujoco = self._mujoco = _import_mujoco()
        self.robot = robot
        n = robot.n
        self.model = self._compile(robot)
        self.data = mujoco.MjData(self.model)
        m = self.model
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name) for name in robot.joint_names]
        if m.nv != n or min(ids) < 0:
            raise ModelMismatchError(f"robot {robot.name!r}: MuJoCo reads {m.nv} joints from "
                                     f"its URDF; Pinocchio reads {n} ({list(robot.joint_names)})")
        self._dof = np.array([m.jnt_dofadr[i] for i in ids])
        self._qadr = np.array([m.jnt_qposadr[i] for i in ids])
        self._body = np.array([m.jnt_bodyid[i] for i in ids])
        check_against_pinocchio(self, _unmodified(robot))
        self._inertias_from(robot)
        self._extra = {name: _per_joint(name, getattr(self.spec, name), n)
                       for name in ("joint_damping", "armature", "frictionloss")}
        m.dof_armature[self._dof] = self._extra["armature"]
        self._current = robot
        self.applied_friction = np.zeros(n)

    def _compile(self, robot: Any) -> Any:
        mujoco = self._mujoco
        try:
            spec = mujoco.MjSpec.from_string(mujoco_xml(robot))
            for joint in spec.joints:
                joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
            # no contacts; no silent reset to qpos0 on a blow-up (the loop reports divergence)
            spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
            spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
            spec.option.gravity = np.asarray(robot.gravity_vector, dtype=float)
            spec.option.integrator = {
                "rk4": mujoco.mjtIntegrator.mjINT_RK4,
                "euler": mujoco.mjtIntegrator.mjINT_EULER,
                "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
            }[self.spec.integrator]
            model = spec.compile()
        except ValueError as exc:  # MuJoCo's compiler errors
            raise ModelMismatchError(f"robot {robot.name!r}: MuJoCo cannot build the model "
                                     f"from its URDF: {exc}") from None
        model.dof_damping[:] = 0.0  # URDF <dynamics> already removed; armature from options
        model.dof_frictionloss[:] = 0.0
        model.dof_armature[:] = 0.0
        return model

    # ------------------------------------------------------------------ dynamics
    def dynamics(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo's (M (n, n), bias C q̇ + g (n,)) in the Robot's joint order."""
        return mujoco_dynamics(self, q, v)

    def _inertias_from(self, robot: Any) -> None:
        """Set the moving bodies' mass, COM and inertia from ``robot``'s Pinocchio model
        where they differ from the unmodified URDF's (payload changes, perturbed robots)."""
        mujoco, m = self._mujoco, self.model
        base = _unmodified(robot)
        changed = False
        for j, body in enumerate(self._body, start=1):
            inertia = robot.model.inertias[j]
            if np.array_equal(inertia.toDynamicParameters(),
                              base.model.inertias[j].toDynamicParameters()):
                continue
            moments, axes = np.linalg.eigh(np.array(inertia.inertia))
            if np.linalg.det(axes) < 0:
                axes[:, 0] = -axes[:, 0]
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, axes.reshape(-1))
            m.body_mass[body] = inertia.mass
            m.body_ipos[body] = np.array(inertia.lever)
            m.body_iquat[body] = quat
            m.body_inertia[body] = moments
            changed = True
        if changed:  # derived constants; mj_setConst works on the data at qpos0: keep the state
            d = self.data
            saved = d.qpos.copy(), d.qvel.copy(), d.time
            mujoco.mj_setConst(m, d)
            d.qpos[:], d.qvel[:], d.time = saved

    # ------------------------------------------------------------------ the protocol
    def reset(self, x0: np.ndarray, scenario: Scenario) -> None:
        """State x0 = [q; q̇]; timestep, joint friction and the stability check for
        ``scenario``."""
        mujoco, m, d, n = self._mujoco, self.model, self.data, self.robot.n
        m.opt.timestep = scenario.plant_step
        friction = resolve_friction(scenario.joint_friction, self.robot)
        viscous, coulomb = friction if friction is not None else (np.zeros(n), np.zeros(n))
        m.dof_damping[self._dof] = self._extra["joint_damping"] + viscous
        m.dof_frictionloss[self._dof] = self._extra["frictionloss"] + coulomb
        mujoco.mj_resetData(m, d)
        d.qpos[self._qadr] = x0[:n]
        d.qvel[self._dof] = x0[n:]
        self._check_stable(scenario.plant_step)
        self.applied_friction = np.zeros(n)

    def _check_stable(self, h: float) -> None:
        """Explicit RK4 in MuJoCo integrates damping explicitly: refuse a step too large for
        the stiffest damped mode, λ_max(M⁻¹ B), at the initial state."""
        if self.spec.integrator != "rk4" or not self.model.dof_damping.any():
            return
        M, _ = mujoco_dynamics(self, self.data.qpos[self._qadr], self.data.qvel[self._dof])
        B = np.diag(self.model.dof_damping[self._dof])
        lam = float(np.max(np.linalg.eigvals(np.linalg.solve(M, B)).real))
        if h * lam > _RK4_STABLE:
            raise ConfigError(
                f"robot {self.robot.name!r}: joint damping makes explicit RK4 unstable at plant "
                f"step {h:g} s (largest rate of M⁻¹B is {lam:.4g} 1/s; RK4 needs h < "
                f"{_RK4_STABLE / lam:.3g} s); use a smaller plant_step or integrator "
                "'implicitfast' or 'euler' (both treat damping implicitly)")

    def advance(self, tau: np.ndarray, steps: int, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
        """``steps`` MuJoCo steps under τ held (``qfrc_applied``); returns (q, q̇)."""
        mujoco, m, d = self._mujoco, self.model, self.data
        if robot is not self._current:
            self._inertias_from(robot)
            self._current = robot
        d.qfrc_applied[self._dof] = tau
        friction = np.zeros(len(self._dof))
        step = mujoco.mj_step
        for _ in range(steps):
            step(m, d)
            friction += d.qfrc_passive[self._dof] + d.qfrc_constraint[self._dof]
        self.applied_friction = friction / steps
        return d.qpos[self._qadr].copy(), d.qvel[self._dof].copy()


def mujoco_dynamics(plant: MuJoCoPlant, q: np.ndarray,
                    v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's M(q) (n, n) and bias C(q, q̇) q̇ + g(q) (n,) of ``plant`` (its current
    model, armature included), in the Robot's joint order; leaves the plant's state as is."""
    mujoco, m = plant._mujoco, plant.model
    d = mujoco.MjData(m)
    d.qpos[plant._qadr], d.qvel[plant._dof] = q, v
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    try:
        mujoco.mj_fullM(m, d, full)  # MuJoCo 4: (m, d, dst)
    except TypeError:
        mujoco.mj_fullM(m, full, d.qM)  # MuJoCo 3: (m, dst, qM)
    idx = plant._dof
    return full[np.ix_(idx, idx)], np.array(d.qfrc_bias[idx])


def check_against_pinocchio(plant: MuJoCoPlant, robot: Robot, states: int = _CHECK_STATES,
                            tolerance: float = CHECK_TOLERANCE) -> float:
    """Largest relative Frobenius difference of M and bias between MuJoCo and Pinocchio.

    States: q uniform in the position box (clipped to ±π), q̇ uniform in ±1 rad/s (seeded).

    Raises:
        ModelMismatchError: above ``tolerance``, naming the joint with the largest
            difference.
    """
    rng = np.random.default_rng(0)
    lo = np.maximum(robot.position_lower, -np.pi)
    hi = np.minimum(robot.position_upper, np.pi)
    worst, worst_joint, what = 0.0, 0, "M"
    for _ in range(states):
        q, v = rng.uniform(lo, hi), rng.uniform(-1.0, 1.0, robot.n)
        M_mj, b_mj = mujoco_dynamics(plant, q, v)
        M_pin, b_pin = robot.inertia(q), robot.bias(q, v)
        for name, a, b in (("M", M_mj, M_pin), ("bias", b_mj, b_pin)):
            rel = float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300))
            if rel > worst:
                diff = np.abs(a - b).reshape(robot.n, -1).max(axis=1)
                worst, worst_joint, what = rel, int(np.argmax(diff)), name
    if worst > tolerance:
        raise ModelMismatchError(
            f"robot {robot.name!r}: MuJoCo and Pinocchio read its URDF differently: their "
            f"{what} differ by {worst:.3g} (relative, limit {tolerance:g}), most at joint "
            f"{robot.joint_names[worst_joint]!r}")
    return worst


def _per_joint(name: str, values: tuple[float, ...], n: int) -> np.ndarray:
    if len(values) not in (1, n):
        raise ConfigError(f"plant option {name} has {len(values)} entries; expected 1 or "
                          f"n = {n}")
    return np.broadcast_to(np.array(values, dtype=float), (n,)).copy()


def _unmodified(robot: Any) -> Any:
    """The Robot as its URDF gives it (no payload change or perturbation)."""
    if not robot.source.get("modifications"):
        return robot
    from nfdi.robot import Robot

    return Robot.from_source({**robot.source, "modifications": []})
