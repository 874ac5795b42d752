"""simulate() runs its loop with one BLAS thread unless told otherwise."""

import pytest
from threadpoolctl import threadpool_info

from nfdi import Robot
from nfdi.control.baselines import PDGravityController
from nfdi.errors import ConfigError
from nfdi.sim import paper_experiment, simulate


def _blas_threads() -> list[int]:
    return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]


class _Spy(PDGravityController):
    """PD+g that records the BLAS thread counts seen inside its steps."""

    seen: list[list[int]]

    def step(self, *args, **kwargs):
        self.seen.append(_blas_threads())
        return super().step(*args, **kwargs)


def _run(**options):
    robot = Robot.two_link()
    ctrl = _Spy(robot, 0.02)
    ctrl.seen = []
    scenario = paper_experiment(1).replace(duration=0.1, x0=None, disturbances=())
    simulate(robot, ctrl, scenario, progress=False, **options)
    return ctrl.seen


def test_the_loop_runs_with_one_blas_thread_and_restores_the_setting():
    before = _blas_threads()
    assert {tuple(s) for s in _run()} == {tuple(1 for _ in before)}
    assert _blas_threads() == before
    assert {tuple(s) for s in _run(blas_threads=None)} == {tuple(before)}


def test_bad_thread_counts_are_refused_by_name():
    with pytest.raises(ConfigError, match="blas_threads"):
        _run(blas_threads=0)


def test_simulate_many_runs_with_one_blas_thread_too():
    from nfdi.sim import simulate_many

    robot = Robot.two_link()
    spies = [_Spy(robot, 0.02) for _ in range(2)]
    for spy in spies:
        spy.seen = []
    scenario = paper_experiment(1).replace(duration=0.1, x0=None, disturbances=())
    simulate_many(robot, spies, scenario, progress=False)
    assert {tuple(s) for spy in spies for s in spy.seen} == {tuple(1 for _ in _blas_threads())}
