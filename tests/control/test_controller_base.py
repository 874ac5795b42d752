"""The Controller base: the checked step template, its cheap input check, and controllers
written against the former abstract ``step``."""

import numpy as np
import pytest

from nfdi.control import Controller, DNFController
from nfdi.control.baselines import (
    ComputedTorqueController,
    DiscreteComputedTorqueController,
    DNNController,
    PDGravityController,
    SlotineLiController,
)
from nfdi.errors import ShapeError, WrongShapeError
from nfdi.sim import paper_experiment, simulate


class StepWritten(Controller):
    """A user controller as written before ``law`` existed: its own step, its own check."""

    def __init__(self, n=2, delta=0.02):
        self.n, self.delta, self.name = n, delta, "step-written"

    def reset(self, x0, xd0):
        pass

    def step(self, k, x, xd_k, xd_k1, qdd_k=None):
        self.check_step_inputs(x, xd_k, xd_k1)
        return -10.0 * (x[: self.n] - xd_k[: self.n]) - 2.0 * (x[self.n :] - xd_k[self.n :])


class LawWritten(StepWritten):
    """The same law through the template: the base's step checks, then calls law."""

    step = Controller.step

    def law(self, k, x, xd_k, xd_k1, qdd_k):
        return StepWritten.step(self, k, x, xd_k, xd_k1, qdd_k)


def test_a_controller_with_its_own_step_runs_unchanged(two_link):
    """A controller overriding step (today's contract) simulates as before, and gets the
    same torques as the same law written as ``law``."""
    scenario = paper_experiment(1).replace(duration=0.5, disturbances=())
    own = simulate(two_link, StepWritten(), scenario, progress=False)
    templated = simulate(two_link, LawWritten(), scenario, progress=False)
    assert own.meta["status"] == "completed"
    np.testing.assert_array_equal(own.u, templated.u)


def test_the_template_checks_before_the_law():
    """The base's step refuses a wrong shape or a NaN before the law sees it."""
    ctrl = LawWritten()
    ok = np.zeros(4)
    with pytest.raises(WrongShapeError, match="xd_k1 must have shape"):
        ctrl.step(0, ok, ok, np.zeros(3))
    with pytest.raises(ShapeError, match="not finite"):
        ctrl.step(0, np.array([0.0, np.inf, 0.0, 0.0]), ok, ok)
    assert ctrl.step(0, ok, ok, ok).shape == (2,)


@pytest.mark.parametrize(("x", "ok"), [
    (np.zeros(4), True),
    ([0.0, 1.0, 2.0, 3.0], True),  # a list: the entry-by-entry check
    (np.arange(4), True),  # integers
    (np.full(4, 1e200), True),  # finite, but the squares overflow
    (np.array([0.0, np.nan, 0.0, 0.0]), False),
    (np.array([0.0, 0.0, -np.inf, 0.0]), False),
    (np.zeros(5), False),
    (np.zeros((4, 1)), False),
])
def test_cheap_check_gives_the_entrywise_verdict(x, ok):
    """The dot-product fast path accepts and refuses exactly what the entry-by-entry check
    does (finite (2n,) inputs), including overflowing squares and lists."""
    ctrl, zero = StepWritten(), np.zeros(4)
    verdicts = []
    for check in (ctrl.check_step_inputs, ctrl._check_step_inputs_entrywise):
        try:
            check(x, zero, zero)
            verdicts.append(True)
        except ShapeError:
            verdicts.append(False)
    assert verdicts == [ok, ok]


def test_a_class_with_neither_law_nor_step_is_refused():
    """Without law or step a controller cannot be built (as when step was abstract)."""

    class Nothing(Controller):
        def reset(self, x0, xd0):
            pass

    with pytest.raises(TypeError, match="defines neither law"):
        Nothing()


def test_baselines_use_the_template_and_the_dnf_keeps_its_step():
    """Every baseline writes only its law; the DNF keeps its fused step."""
    for cls in (PDGravityController, ComputedTorqueController,
                DiscreteComputedTorqueController, SlotineLiController, DNNController):
        assert cls.step is Controller.step and cls.law is not Controller.law, cls.__name__
    assert DNFController.step is not Controller.step
