"""Batched Monte Carlo: K closed-loop runs of one arm in lock-step (docs/src/architecture.md,
nfdi.sim).

``simulate_many(plant, controllers, scenario)`` runs the loop of :mod:`nfdi.sim.closed_loop`
for K controllers on one plant and one scenario at once. Each run keeps its own state of that
loop — reference, sensor noise (each run's stream seeded by ``scenario.seed``, as in
``simulate``), measurement latency, the timed controller step and its checks, saturation, the
record, the divergence test and the :class:`~nfdi.sim.result.Result` — built and stepped by the
same code as ``simulate`` (``nfdi.sim.closed_loop.prepare_run`` and the steps of its run).
What is batched is the plant: nfdi's RK4 (:func:`nfdi.sim.pinocchio_plant.rk4`) written once
over the K states (K, 2n), with one call of Pinocchio's ``abaInParallel`` over a ``ModelPool``
per RK4 stage, each run's torque held over δ (zero-order hold) plus the scenario's disturbance.

Agreement with ``simulate``: the same method, not the same bits. ``abaInParallel`` evaluates
the articulated-body algorithm in Pinocchio's WORLD convention, ``Robot.aba`` in its LOCAL
one; the accelerations differ at round-off (~1e-14 relative), so the trajectories agree to
round-off amplified by the closed loop (``tests/sim/test_sim_batch.py``: ≤ 1e-9 in q over
1 s; a sensitive closed loop amplifies any 1e-14 difference, a change of x(0) as well, over
tens of seconds: ``benchmarks/batch.py`` measures both). ``simulate`` on a
:class:`WorldConventionPlant` (the ABA in the WORLD convention) reproduces a run of the batch
bit for bit.

What batches exactly: disturbances and payload changes (the scenario is common to the K
runs, so the plant's model switches at the same plant step for all of them: one ModelPool
per plant of the schedule), saturation, sensor noise, measurement latency (sub-period too),
``record_every``, ``diagnostics="full"``. What is refused with a
:class:`~nfdi.errors.ConfigError` naming the feature (run ``simulate`` once per run instead):
a plant other than nfdi's Pinocchio plant (MuJoCo, or any other :mod:`nfdi.sim.plant`) and
joint friction that applies (``Scenario.joint_friction``: its implicit friction step is a
per-run convex problem).

A run that diverges stops there — its entry is the partial Result of ``simulate``'s
DivergenceError, ``meta["status"] == "diverged"`` with ``meta["divergence"]`` — and the
others go on. The controllers are stepped one by one, each by its own ``step``.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.control.base import Controller
from nfdi.errors import ConfigError, DivergenceError
from nfdi.sim.closed_loop import SimulationInterrupted, blas_thread_limit, prepare_run
from nfdi.sim.friction import resolve_friction
from nfdi.sim.pinocchio_plant import PinocchioPlant, _rk4_matrices, rk4
from nfdi.sim.progress import progress_bar
from nfdi.sim.result import Result
from nfdi.sim.scenario import Scenario

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot
    from nfdi.sim.plant import Plant

__all__ = ["BatchedRK4", "WorldConventionPlant", "simulate_many", "unbatchable_feature"]


class BatchedRK4:
    """K copies of :class:`~nfdi.sim.pinocchio_plant.PinocchioPlant`'s RK4, advanced together.

    The state is Q, V (K, n); a step is :func:`~nfdi.sim.pinocchio_plant.rk4`'s
    Runge–Kutta–Nyström form over all K rows — four ``pin.abaInParallel`` calls (one per
    stage, column-major (n, K) batches: the transposes of the C-ordered (K, n) arrays) and
    four products of the constant stage matrices with the rows written so far.

    Args:
        h: the plant step (s).
        num_threads: threads of ``abaInParallel`` (its ModelPool holds as many Data).
    """

    def __init__(self, h: float, num_threads: int = 1) -> None:
        self.h, self.num_threads = float(h), int(num_threads)
        self._pools: dict[int, tuple[Any, Any]] = {}  # id(robot) → (robot, ModelPool)

    def pool(self, robot: Any) -> Any:
        """The ModelPool of ``robot``'s Pinocchio model (made once per plant)."""
        import pinocchio as pin

        entry = self._pools.get(id(robot))
        if entry is None:
            entry = self._pools[id(robot)] = (robot, pin.ModelPool(robot.model,
                                                                   self.num_threads))
        return entry[1]

    def advance(self, Q: np.ndarray, V: np.ndarray, TAU: np.ndarray, steps: int,
                robot: Any) -> tuple[np.ndarray, np.ndarray]:
        """``steps`` RK4 steps of the K rows under the held torques TAU (K, n); returns fresh
        (Q, V) arrays."""
        import pinocchio as pin

        aba, pool, threads = pin.abaInParallel, self.pool(robot), self.num_threads
        c2, c3, c4, c5 = _rk4_matrices(self.h)
        K, n = Q.shape
        Z, Z_next = np.empty((6, K, n)), np.empty((6, K, n))  # [q; q̇; a1; a2; a3; a4]
        stage = np.empty((2, K, n))
        Z[0], Z[1] = Q, V
        tau = np.ascontiguousarray(TAU).T
        q_s, v_s, stage_flat = stage[0].T, stage[1].T, stage.reshape(2, K * n)
        for _ in range(steps):
            flat = Z.reshape(6, K * n)
            aba(threads, pool, Z[0].T, Z[1].T, tau, Z[2].T)
            c2.dot(flat[:3], out=stage_flat)
            aba(threads, pool, q_s, v_s, tau, Z[3].T)
            c3.dot(flat[:4], out=stage_flat)
            aba(threads, pool, q_s, v_s, tau, Z[4].T)
            c4.dot(flat[:5], out=stage_flat)
            aba(threads, pool, q_s, v_s, tau, Z[5].T)
            c5.dot(flat, out=Z_next.reshape(6, K * n)[:2])
            Z, Z_next = Z_next, Z
        return Z[0].copy(), Z[1].copy()


class WorldConventionPlant(PinocchioPlant):
    """:class:`~nfdi.sim.pinocchio_plant.PinocchioPlant` with the ABA in Pinocchio's WORLD
    convention, as ``abaInParallel`` evaluates it: ``simulate`` on it gives run i of
    :func:`simulate_many` bit for bit (to check the batch, or rerun one of its runs alone).

    Args:
        robot: the simulated arm (an :class:`~nfdi.Robot`).
    """

    def advance(self, tau: np.ndarray, steps: int, robot: Any) -> tuple[np.ndarray, np.ndarray]:
        """``steps`` RK4 steps under τ held, the ABA in the WORLD convention; returns (q, q̇).

        Raises:
            ConfigError: joint friction (not batched, so nothing to reproduce).
        """
        if self._friction is not None:
            raise ConfigError("WorldConventionPlant reproduces simulate_many, which does not "
                              "batch joint friction (Scenario.joint_friction)")
        self._q, self._v = rk4(_world_aba(robot), self._q, self._v, tau, self._h, steps,
                               self._scratch)
        return self._q, self._v


def _world_aba(robot: Any) -> Any:
    """q̈ = aba(q, q̇, τ) of ``robot`` in Pinocchio's WORLD convention."""
    import pinocchio as pin

    return functools.partial(_aba_world, pin.aba, robot.model, robot.data, pin.Convention.WORLD)


def _aba_world(aba: Any, model: Any, data: Any, convention: Any, q: np.ndarray, v: np.ndarray,
               tau: np.ndarray) -> np.ndarray:
    return aba(model, data, q, v, tau, convention)


def unbatchable_feature(plant: Any, scenario: Scenario) -> str | None:
    """Why ``simulate_many`` refuses this plant and scenario (None: it batches them)."""
    spec = getattr(plant, "spec", None)
    if getattr(spec, "flexible", False):
        return ("flexible joints (PlantSpec motor_inertia, joint_stiffness; "
                "nfdi.sim.flexible_plant): the batched RK4 integrates rigid arms only")
    kind = getattr(spec, "kind", "pinocchio")
    if kind != "pinocchio" or (callable(getattr(plant, "advance", None))
                               and not isinstance(plant, PinocchioPlant)):
        return (f"the plant {type(plant).__name__} (kind {kind!r}): only nfdi's Pinocchio plant "
                "(a Robot or a PinocchioPlant) is batched")
    robot = getattr(plant, "robot", plant)
    if getattr(robot, "model", None) is None:
        return f"the plant {type(robot).__name__} has no Pinocchio model (robot.model)"
    if resolve_friction(scenario.joint_friction, robot) is not None:
        return (f"joint friction (Scenario.joint_friction = {scenario.joint_friction!r}): its "
                "implicit friction step is solved per run")
    return None


def simulate_many(
    plant: Robot | Plant,
    controllers: Sequence[Controller],
    scenario: Scenario,
    *,
    progress: bool | None = None,
    diagnostics: str = "basic",
    num_threads: int = 1,
    blas_threads: int | None = 1,
) -> list[Result]:
    """Run each controller on ``plant`` through ``scenario``, the K runs in lock-step.

    Each entry is the Result ``simulate(plant, controllers[i], scenario)`` gives, to round-off
    (module docstring), with ``meta["batch"] = {"runs": K, "index": i, "num_threads": …}``;
    ``meta["wall_time"]`` is the batch's wall time up to that run's end.

    Args:
        plant: an :class:`nfdi.Robot` (or a :class:`~nfdi.sim.pinocchio_plant.PinocchioPlant`).
        controllers: K distinct controllers with the plant's n and the scenario's δ.
        scenario: the experiment, common to the K runs.
        progress: a tqdm bar over the controller steps; ``None``: when stderr is a terminal.
        diagnostics: ``"basic"`` or ``"full"``, as in ``simulate``.
        num_threads: threads of Pinocchio's ``abaInParallel`` (1: one core).
        blas_threads: BLAS threads while the runs advance, as in ``simulate`` (default 1).

    Returns:
        K Results in the order of ``controllers``: ``meta["status"]`` is ``"completed"``, or
        ``"diverged"`` (a partial Result, ``meta["divergence"]``) for a run that diverged.

    Raises:
        ConfigError: no controllers, one controller object given twice, ``num_threads`` < 1,
            or a feature that is not batched (module docstring; the message names it).
        ModelMismatchError, ShapeError: as ``simulate``, for any of the runs.
        SimulationInterrupted: Ctrl-C; ``partial_results`` holds the K Results so far.

    Examples:
        Three prior seeds of DNF on the first 0.2 s of the paper's experiment 1, in one batch:

        >>> from nfdi import Robot
        >>> from nfdi.control import DNFController, DNFGains
        >>> from nfdi.fuzzy import extract_sector_model
        >>> from nfdi.sim import paper_experiment, simulate_many
        >>> robot = Robot.two_link()
        >>> model = extract_sector_model(robot, delta=0.02, samples=512)
        >>> controllers = [DNFController(model, model.rule_priors(0.5, seed=s), DNFGains.tuned())
        ...                for s in range(3)]
        >>> scenario = paper_experiment(1).replace(duration=0.2, disturbances=())
        >>> runs = simulate_many(robot, controllers, scenario, progress=False)
        >>> [r.meta["status"] for r in runs], runs[0].q.shape
        (['completed', 'completed', 'completed'], (11, 2))
    """
    controllers = list(controllers)
    _check_batch(plant, controllers, scenario, num_threads)
    pin_plant = plant if isinstance(plant, PinocchioPlant) else PinocchioPlant(plant)
    if progress is None:
        progress = sys.stderr.isatty()
    runs = [prepare_run(pin_plant, c, scenario, False, diagnostics) for c in controllers]
    for run in runs[1:]:  # one schedule (and so one ModelPool per plant) for all runs
        run.schedule = runs[0].schedule
    batch = _Batch(runs, BatchedRK4(scenario.plant_step, num_threads), bool(progress))
    with blas_thread_limit(blas_threads):
        results = batch.execute()
    for i, result in enumerate(results):
        result.meta["batch"] = {"runs": len(runs), "index": i, "num_threads": int(num_threads)}
    return results


def _check_batch(plant: Any, controllers: list[Controller], scenario: Scenario,
                 num_threads: int) -> None:
    if not controllers:
        raise ConfigError("simulate_many needs at least one controller; got none")
    if len({id(c) for c in controllers}) != len(controllers):
        raise ConfigError("simulate_many got one controller object twice; each run needs its "
                          "own controller (its state is the run's)")
    if isinstance(num_threads, bool) or not isinstance(num_threads, (int, np.integer)) \
            or num_threads < 1:
        raise ConfigError(f"num_threads must be an integer >= 1, got {num_threads!r}")
    feature = unbatchable_feature(plant, scenario)
    if feature is not None:
        raise ConfigError(f"simulate_many cannot batch {feature}; run nfdi.sim.simulate once "
                          "per run instead")


class _Batch:
    """The lock-step loop: per-run controller halves, one batched plant."""

    def __init__(self, runs: list[Any], plant: BatchedRK4, progress: bool) -> None:
        self.runs, self.plant, self.progress = runs, plant, progress
        self.results: list[Result | None] = [None] * len(runs)
        self.active = list(range(len(runs)))  # indices of the runs still going

    def execute(self) -> list[Result]:
        runs, K = self.runs, self.runs[0].K
        for run in runs:
            run.begin()
        bar = progress_bar(K, runs[0].scenario.name or "simulate_many", self.progress)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                for run in runs:
                    run.start_controller()
                Q = np.array([run.q_now for run in runs])
                V = np.array([run.v_now for run in runs])
                for k in range(K):
                    U, keep = self._commands(k)
                    Q, V = Q[keep], V[keep]
                    if not self.active:
                        break
                    Q, V = self._hold(k, Q, V, U)
                    keep = self._end_period(k, Q, V)
                    Q, V = Q[keep], V[keep]
                    if not self.active:
                        break
                    if bar is not None:
                        bar.update(1)
        except KeyboardInterrupt:
            raise self._interrupted() from None
        finally:
            if bar is not None:
                bar.close()
        for i in self.active:
            self.results[i] = runs[i]._result(K, "completed")
        return list(self.results)

    def _stop(self, i: int, error: DivergenceError) -> None:
        self.results[i] = error.partial_result

    def _commands(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """u(k) of every active run (K_a, n); the rows still active (a run whose controller
        returned a non-finite torque stops)."""
        runs, active = self.runs, self.active
        U = np.empty((len(active), runs[0].n))
        keep = np.ones(len(active), dtype=bool)
        for row, i in enumerate(active):
            try:
                U[row] = runs[i].command(k)
            except DivergenceError as error:
                self._stop(i, error)
                keep[row] = False
        self.active = [i for i, kept in zip(active, keep, strict=True) if kept]
        return U[keep], keep

    def _hold(self, k: int, Q: np.ndarray, V: np.ndarray,
              U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Step 4 for all active runs: U held over period k, plus the disturbance."""
        runs = self.runs
        for i in self.active:  # each run records its τ_dist; the schedule is common
            segments = runs[i].segments(k)
        for m, tau_d, robot, sample in segments:
            Q, V = self.plant.advance(Q, V, U + tau_d if tau_d is not None else U, m, robot)
            if sample:  # the sub-period latency's measurement (Scenario.measurement_latency)
                for row, i in enumerate(self.active):
                    runs[i].sample(Q[row], V[row])
        return Q, V

    def _end_period(self, k: int, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Store x(k+1) of each run and test it; the rows still active."""
        runs, active = self.runs, self.active
        keep = np.ones(len(active), dtype=bool)
        for row, i in enumerate(active):
            try:
                runs[i].end_period(k, Q[row], V[row])
            except DivergenceError as error:
                self._stop(i, error)
                keep[row] = False
        self.active = [i for i, kept in zip(active, keep, strict=True) if kept]
        return keep

    def _interrupted(self) -> SimulationInterrupted:
        partial = list(self.results)
        for i in self.active:
            partial[i] = self.runs[i].interrupted().partial_result
        error = SimulationInterrupted(
            f"simulate_many interrupted: {len(self.active)} of {len(self.runs)} runs were "
            "still going; the K Results so far are in .partial_results")
        error.partial_results = partial
        return error
