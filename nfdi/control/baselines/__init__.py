"""Baseline controllers in the same harness as the DNF controller (docs/src/theory.md §7).

- :class:`DNNController` — the paper's baseline: Ge–Lee–Harris RBF-network adaptive control.
- :class:`ComputedTorqueController` — τ = rnea(q, q̇, q̈_d − K_v ė − K_p e) with the exact,
  nominal or perturbed model; :class:`DiscreteComputedTorqueController` — the same on the
  discrete model of docs/src/theory.md §1 with designed S(k+1) = r S(k).
- :class:`PDGravityController` — PD plus nominal gravity compensation.
- :class:`SlotineLiController` — Slotine–Li adaptive control with Pinocchio's regressor.
- :class:`PIDGravityController`, :class:`ComputedTorqueIntegralController` — PD + gravity and
  computed torque with a clamped integral (anti-windup); :class:`ComputedTorqueDOBController`
  — computed torque with a momentum disturbance observer; :class:`TimeDelayController` —
  time-delay control; :class:`SlidingModeController` — boundary-layer sliding mode
  (docs/src/theory.md §9.12).
"""

from nfdi.control.baselines._rbf import RBFLayer
from nfdi.control.baselines.computed_torque import (
    ComputedTorqueController,
    DiscreteComputedTorqueController,
)
from nfdi.control.baselines.disturbance_observer import ComputedTorqueDOBController
from nfdi.control.baselines.dnn import DNNController
from nfdi.control.baselines.integral import (
    ComputedTorqueIntegralController,
    PIDGravityController,
)
from nfdi.control.baselines.pd import PDGravityController
from nfdi.control.baselines.sliding_mode import SlidingModeController
from nfdi.control.baselines.slotine_li import SlotineLiController
from nfdi.control.baselines.time_delay import TimeDelayController

__all__ = [
    "ComputedTorqueController",
    "ComputedTorqueDOBController",
    "ComputedTorqueIntegralController",
    "DNNController",
    "DiscreteComputedTorqueController",
    "PDGravityController",
    "PIDGravityController",
    "RBFLayer",
    "SlidingModeController",
    "SlotineLiController",
    "TimeDelayController",
]
