"""PlantSpec: which plant simulates the arm, with its options (JSON-serialisable).

:func:`nfdi.sim.plant.build_plant` turns it into a plant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from nfdi._checks import nonnegative_values
from nfdi.errors import ConfigError

__all__ = ["PLANT_KINDS", "PlantSpec"]

#: Integrators each plant kind offers (the first is its default).
PLANT_KINDS: dict[str, tuple[str, ...]] = {
    "pinocchio": ("rk4",),
    "mujoco": ("rk4", "euler", "implicitfast"),
}


def _options(name: str, value: Any) -> tuple[float, ...]:
    return nonnegative_values(value, f"plant option {name}")


@dataclass(frozen=True)
class PlantSpec:
    """Which plant simulates the arm, with its options (JSON-serialisable, hashable).

    Attributes:
        kind: ``"pinocchio"`` (nfdi's RK4 over Pinocchio's ABA) or ``"mujoco"``.
        integrator: the plant's integrator: ``"rk4"`` (both), ``"euler"`` or
            ``"implicitfast"`` (MuJoCo's).
        joint_damping: extra viscous joint damping in N·m·s/rad the plant has and the
            controllers do not know (MuJoCo ``damping``), one value or one per joint.
        armature: extra reflected rotor inertia in kg·m² on each joint (MuJoCo ``armature``).
        frictionloss: extra dry friction in N·m on each joint (MuJoCo ``frictionloss``).
        motor_inertia: B_l in kg·m², the Pinocchio plant's flexible joints
            (:mod:`nfdi.sim.flexible_plant`, docs/src/theory.md §9.11): a motor of inertia
            B_l behind a spring ``joint_stiffness`` K_l (N·m/rad) on every joint, one value or
            one per joint; both empty (the default): rigid joints. Unknown to the controllers;
            the MuJoCo plant refuses them.
        joint_stiffness: K_l in N·m/rad (with ``motor_inertia``).
        spring_damping: ζ_l, the structural damping of each spring as a fraction of critical
            damping of its two-mass mode (a damper c_l = 2 ζ_l √(K_l μ_l) in parallel with K_l,
            μ_l = B_l D_ll / (B_l + D_ll)); default 0.05. Flexible joints only.
        measured_side: what the joint sensors read on flexible joints: ``"motor"`` (the
            default: the motor's θ, θ̇ — an encoder before the gear, collocated with the
            torque) or ``"link"`` (the link's q, q̇). Flexible joints only.
    """

    kind: str = "pinocchio"
    integrator: str = ""
    joint_damping: tuple[float, ...] = (0.0,)
    armature: tuple[float, ...] = (0.0,)
    frictionloss: tuple[float, ...] = (0.0,)
    motor_inertia: tuple[float, ...] = ()  # B (flexible joints)
    joint_stiffness: tuple[float, ...] = ()  # K
    spring_damping: float = 0.05  # ζ
    measured_side: str = "motor"

    def __post_init__(self) -> None:
        if self.kind not in PLANT_KINDS:
            raise ConfigError(f"plant kind must be one of {sorted(PLANT_KINDS)}, got "
                              f"{self.kind!r}")
        integrators = PLANT_KINDS[self.kind]
        integrator = self.integrator or integrators[0]
        if integrator not in integrators:
            raise ConfigError(f"the {self.kind} plant integrates with {list(integrators)}; got "
                              f"integrator {integrator!r}")
        object.__setattr__(self, "integrator", integrator)
        for name in ("joint_damping", "armature", "frictionloss"):
            values = _options(name, getattr(self, name))
            object.__setattr__(self, name, values)
            if self.kind == "pinocchio" and any(values):
                raise ConfigError(
                    f"plant option {name} is a MuJoCo option (kind='mujoco'); the Pinocchio "
                    "plant takes joint friction from Scenario.joint_friction")
        self._check_flexible()

    @property
    def flexible(self) -> bool:
        """Whether the joints are flexible (``motor_inertia`` and ``joint_stiffness`` set)."""
        return bool(self.motor_inertia)

    def _check_flexible(self) -> None:
        """motor_inertia and joint_stiffness: both empty, or both positive (Pinocchio only)."""
        b, k = (tuple(getattr(self, name) or ()) for name in ("motor_inertia",
                                                               "joint_stiffness"))
        if bool(b) != bool(k):
            raise ConfigError("flexible joints need both plant options motor_inertia (B, "
                              f"kg·m²) and joint_stiffness (K, N·m/rad); got B = {b}, K = {k}")
        if not b:
            object.__setattr__(self, "motor_inertia", ())
            object.__setattr__(self, "joint_stiffness", ())
            return
        if self.kind != "pinocchio":
            raise ConfigError(f"flexible joints (plant options motor_inertia, joint_stiffness) "
                              f"are the Pinocchio plant's only; the {self.kind} plant refuses "
                              "them (kind='pinocchio')")
        for name, values in (("motor_inertia", b), ("joint_stiffness", k)):
            vals = _options(name, values)
            if not all(v > 0 for v in vals):
                raise ConfigError(f"plant option {name} must be > 0 on every joint, got {vals}")
            object.__setattr__(self, name, vals)
        self._check_spring_options()

    def _check_spring_options(self) -> None:
        """spring_damping ζ finite and ≥ 0; measured_side "motor" or "link"."""
        zeta = float(self.spring_damping)
        if not (zeta >= 0 and zeta < float("inf")):
            raise ConfigError(f"plant option spring_damping (ζ of the flexible joints' springs) "
                              f"must be finite and ≥ 0, got {self.spring_damping!r}")
        object.__setattr__(self, "spring_damping", zeta)
        if self.measured_side not in ("motor", "link"):
            raise ConfigError("plant option measured_side (what the flexible joints' sensors "
                              f"read) must be 'motor' or 'link', got {self.measured_side!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON description (the flexible joints' fields only when set: a rigid plant's is as
        before them)."""
        doc: dict[str, Any] = {"kind": self.kind, "integrator": self.integrator,
                               "joint_damping": list(self.joint_damping),
                               "armature": list(self.armature),
                               "frictionloss": list(self.frictionloss)}
        if self.flexible:
            doc.update(motor_inertia=list(self.motor_inertia),
                       joint_stiffness=list(self.joint_stiffness),
                       spring_damping=self.spring_damping, measured_side=self.measured_side)
        return doc

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PlantSpec:
        """Rebuild from :meth:`to_dict`."""
        data = dict(data)
        for name in ("motor_inertia", "joint_stiffness"):  # files before flexible joints
            data[name] = tuple(data.get(name) or ())
        return cls(**data)
