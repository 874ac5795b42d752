"""Plants: what :func:`nfdi.sim.simulate` integrates between two controller instants.

The closed loop (sampling, zero-order hold, saturation, anti-windup notice, noise, delay,
divergence test, the Result) is written once in the simulation loop; a plant only moves the
arm. Any object with this small protocol is a plant:

``robot``
    the :class:`~nfdi.Robot` it simulates (names, limits, source; payload changes derive
    from it);
``reset(x0, scenario)``
    put the arm at x0 = [q; q̇] and prepare for ``scenario.plant_step`` and its
    ``joint_friction``;
``advance(tau, steps, robot) -> (q, q̇)``
    integrate ``steps`` plant steps with the joint torque τ (actuator torque after saturation
    plus the external disturbance) held, with the inertial parameters of ``robot`` (the
    plant's Robot, or a payload-changed copy of it from the scenario's schedule), and return
    the state reached;
``applied_friction``
    the mean joint-friction torque (n,) the plant applied over the last ``advance`` call
    (zeros without friction);
``spec``
    a :class:`~nfdi.sim.plant_spec.PlantSpec`, the JSON description recorded in the Result
    (:func:`build_plant` makes a plant from one).

Three plants ship: :class:`~nfdi.sim.pinocchio_plant.PinocchioPlant` (nfdi's own RK4 over
Pinocchio's ABA; a bare Robot given to ``simulate`` is wrapped in it), its flexible-joint
variant :class:`~nfdi.sim.flexible_plant.FlexibleJointPlant` (``PlantSpec`` motor_inertia and
joint_stiffness) and
:class:`~nfdi.sim.mujoco_plant.MuJoCoPlant` (MuJoCo, an independent engine; ``pip install
"nfdi[mujoco]"``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from nfdi.sim.plant_spec import PlantSpec

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot
    from nfdi.sim.scenario import Scenario

__all__ = ["Plant", "as_plant", "build_plant"]


@runtime_checkable
class Plant(Protocol):
    """The protocol of a plant (module docstring)."""

    robot: Any
    spec: PlantSpec
    applied_friction: np.ndarray

    def reset(self, x0: np.ndarray, scenario: Scenario) -> None:
        """Set the state to x0 = [q; q̇] for a run of ``scenario``."""

    def advance(self, tau: np.ndarray, steps: int, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
        """Integrate ``steps`` plant steps under the held torque τ; return (q, q̇)."""


def build_plant(spec: PlantSpec, robot: Robot) -> Plant:
    """The plant of ``spec``'s kind, with its options, for ``robot``."""
    if spec.kind == "mujoco":
        from nfdi.sim.mujoco_plant import MuJoCoPlant

        return MuJoCoPlant(robot, integrator=spec.integrator, joint_damping=spec.joint_damping,
                           armature=spec.armature, frictionloss=spec.frictionloss)
    if spec.flexible:
        from nfdi.sim.flexible_plant import FlexibleJointPlant

        return FlexibleJointPlant(robot, spec.motor_inertia, spec.joint_stiffness,
                                  spec.spring_damping, spec.measured_side)
    from nfdi.sim.pinocchio_plant import PinocchioPlant

    return PinocchioPlant(robot)


def as_plant(plant: Robot | Plant) -> Plant:
    """``plant`` itself if it follows the protocol, else a PinocchioPlant around a Robot."""
    if callable(getattr(plant, "advance", None)) and callable(getattr(plant, "reset", None)):
        return plant
    from nfdi.sim.pinocchio_plant import PinocchioPlant

    return PinocchioPlant(plant)
