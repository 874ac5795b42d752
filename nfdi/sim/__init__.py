"""Closed-loop simulation of a controller on a plant Robot (docs/src/architecture.md, nfdi.sim).

``simulate(plant, controller, scenario)`` lets the plant (a Robot with nfdi's RK4 over
Pinocchio's ABA, or :class:`MuJoCoPlant`) integrate at a fine step, samples the controller
every δ with zero-order hold, saturates, adds disturbances and payload changes, senses the
state (``Scenario.encoder``: :class:`Encoder`, :mod:`nfdi.sim.sensor`), and returns a
:class:`Result`; ``result.metrics()`` turns it into numbers (a typed :class:`Metrics`,
:mod:`nfdi.sim.metrics`) and ``result.plot()`` into a figure (:mod:`nfdi.viz`).
``simulate_many(plant, controllers, scenario)`` (:mod:`nfdi.sim.batch`) runs K controllers on
one arm in lock-step, the K plants batched through Pinocchio's ``abaInParallel``.
"""

# The old module name nfdi.sim.simulate (an alias of nfdi.sim.closed_loop) is loaded first,
# so that the function simulate, bound below, owns the attribute nfdi.sim.simulate.
import nfdi.sim.simulate as _old_module_name  # noqa: F401
from nfdi.sim.batch import simulate_many
from nfdi.sim.closed_loop import SimulationInterrupted, simulate
from nfdi.sim.friction import JointFriction
from nfdi.sim.mujoco_plant import MuJoCoPlant
from nfdi.sim.pinocchio_plant import PinocchioPlant
from nfdi.sim.plant import Plant
from nfdi.sim.plant_spec import PlantSpec
from nfdi.sim.reference import (
    CallableReference,
    MinimumJerkReference,
    PaperReference,
    Reference,
    SinusoidReference,
)
from nfdi.sim.result import Result
from nfdi.sim.run_metrics import Metrics
from nfdi.sim.scenario import Disturbance, PayloadChange, Scenario, paper_experiment
from nfdi.sim.sensor import Encoder
from nfdi.sim.tabulated import TabulatedReference

__all__ = [
    "CallableReference",
    "Disturbance",
    "Encoder",
    "JointFriction",
    "Metrics",
    "MinimumJerkReference",
    "MuJoCoPlant",
    "PaperReference",
    "PayloadChange",
    "PinocchioPlant",
    "Plant",
    "PlantSpec",
    "Reference",
    "Result",
    "Scenario",
    "SimulationInterrupted",
    "SinusoidReference",
    "TabulatedReference",
    "paper_experiment",
    "simulate",
    "simulate_many",
]
