"""A controller's own model of the arm: the acceleration it expects from a torque.

See docs/src/theory.md §9.9. A model-based controller knows the arm only through a model of
its own — never the plant. :class:`OwnModel` is that model as the velocity estimate
(:mod:`nfdi.control.velocity_estimate`) and any state predictor use it:

    q̈ = f̂(q, q̇, u)                 the joint acceleration the model gives under torque u

and :func:`advance` runs it forward over a time t with u held (zero-order hold) at constant
acceleration, the step a sampled controller's model makes:

    q⁺ = q + t q̇ + ½ t² f̂,   q̇⁺ = q̇ + t f̂

Two kinds:

- :class:`RobotModel` — a Robot the controller knows (computed torque's, discrete computed
  torque's and Slotine–Li's perturbed robot ``robot.perturbed(fraction, seed)``, or the robot
  the DNF's physical priors were fitted to): f̂ = D̂⁻¹ (u − Ĉ q̇ − ĝ) by Pinocchio's ABA.
- :class:`RuleModel` — the DNF's own rule model (docs/src/theory.md §1–§2): the consequents
  M̂_i, Â_i, b̂_i — the priors, plus the learned Ŵ when ``learned`` — blended by θ(z(x)),
  the premises evaluated on the controller's nominal robot as the law evaluates them; over
  one period M̂ q̇(k+1) = Â x + b̂ + u, so f̂ = (M̂⁻¹ (Â x + b̂ + u) − q̇) / δ.

An OwnModel with the plant's own rigid-body model (``RobotModel(arm.robot)`` in a suite
scenario, where the nominal robot *is* the plant's) is an oracle: its ``label`` says so when
built by the registry.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

__all__ = ["OwnModel", "RobotModel", "RuleModel", "advance"]


class OwnModel(ABC):
    """The acceleration q̈ = f̂(q, q̇, u) of a controller's own model (module docstring).

    Attributes:
        n: number of joints.
        label: what the model is (``"perturbed(0.5, 3)"``, ``"rule priors"``...), for configs.
    """

    n: int
    label: str = ""

    @abstractmethod
    def acceleration(self, q: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """f̂(q, q̇, u) (n,): the joint acceleration under the torque u (a fresh array)."""

    def config(self) -> dict[str, Any]:
        """JSON description (kind and label)."""
        return {"kind": type(self).__name__, "label": self.label}


class RobotModel(OwnModel):
    """f̂ = D̂⁻¹ (u − Ĉ q̇ − ĝ) of a Robot the controller knows (Pinocchio's ABA).

    Args:
        robot: the controller's robot (e.g. ``robot.perturbed(0.5, seed)``), never the plant.
        label: what it is, for the config.
    """

    def __init__(self, robot: Any, label: str = "") -> None:
        self.robot, self.n, self.label = robot, int(robot.n), label or robot.name

    def acceleration(self, q: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """q̈ = aba(q, q̇, u) of the model robot."""
        return self.robot.aba(q, v, u)

    def config(self) -> dict[str, Any]:
        """Kind, label and the robot's source."""
        return {**super().config(), "robot": getattr(self.robot, "source", None)}


class RuleModel(OwnModel):
    """The DNF controller's rule model run forward one period (module docstring).

    Args:
        controller: the :class:`~nfdi.control.dnf.DNFController` whose consequents it blends
            (read at each call: with ``learned`` the weights Ŵ of that moment).
        learned: priors + Ŵ (True) or the priors M_i^0, A_i^0, b_i^0 alone (False).
    """

    def __init__(self, controller: Any, *, learned: bool = True) -> None:
        self.controller, self.learned = controller, bool(learned)
        self.n, self.delta = int(controller.n), float(controller.delta)
        self.label = "rule priors + learned weights" if learned else "rule priors"

    def acceleration(self, q: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """f̂ = (M̂⁻¹ (Â x + b̂ + u) − q̇) / δ with (M̂, Â, b̂) blended at x = [q; q̇]."""
        x = np.concatenate([q, v])
        M, A, b = self.controller.blended_model(x, learned=self.learned)
        return (np.linalg.solve(M, A.dot(x) + b + u) - v) / self.delta

    def config(self) -> dict[str, Any]:
        """Kind, label, δ and whether Ŵ is included."""
        return {**super().config(), "learned": self.learned, "delta": self.delta}


def advance(model: OwnModel, q: np.ndarray, v: np.ndarray, u: np.ndarray,
            t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q⁺, q̇⁺, f̂): ``model`` run over t seconds under u held, at the acceleration f̂ of the
    start (q⁺ = q + t q̇ + ½ t² f̂, q̇⁺ = q̇ + t f̂)."""
    a = model.acceleration(q, v, u)
    return q + t * v + (0.5 * t * t) * a, v + t * a, a
