"""Closed-loop simulation: a plant driven by a zero-order-hold controller.

See docs/src/architecture.md, nfdi.sim.

At every controller instant t_k = k δ (k = 0..K−1):

1. measure y = s(x) + noise (seeded; ``Scenario.sensor_noise``), s the sensor
   (:mod:`nfdi.sim.sensor`: the identity, or with ``Scenario.encoder`` the quantized positions
   and their differenced velocity, which never hands over the plant's q̇): with
   ``Scenario.measurement_latency`` L = d δ + j h (h the plant step, 0 ≤ j < δ / h) the
   controller sees the measurement of x(t_k − L) — taken at the end of the plant step that
   reaches t_k − L, so a latency shorter than δ samples the plant inside a period — and
   y(0) while t_k < L (L = 0: y(k) of x(k));
2. u_c = controller.step(k, y, x_d(k), x_d(k+1), q̈_d(k)), timed with ``time.perf_counter``
   (with ``Scenario.soft_start`` = T_s > 0 the reference handed over is the blend
   x_r = x_d + ε of :mod:`nfdi.sim.soft_start`, from the measured y(0), for t < T_s);
3. u = clip(u_c, −τ_max, τ_max) at the effort limits when ``saturate`` (the plant's URDF
   efforts, or ``Scenario.effort_limit``; unlimited joints are not clipped);
   ``controller.notify_applied(u, u ≠ u_c)`` (the torque actually applied, and whether it
   was clipped);
4. hold u over [t_k, t_k+1) and let the plant (:mod:`nfdi.sim.plant`) integrate
   D(q) q̈ + C q̇ + g = u + τ_dist (+ τ_f) at its plant step: nfdi's RK4 over Pinocchio's ABA
   (:class:`~nfdi.sim.pinocchio_plant.PinocchioPlant`, what a bare Robot gets) or MuJoCo
   (:class:`~nfdi.sim.mujoco_plant.MuJoCoPlant`); disturbances (external) are added after
   the saturation; payload changes swap the plant's inertial parameters at their time.

This loop is the same for every plant: a plant only moves the arm. What it keeps is the run's
record (:mod:`nfdi.sim.recording`, or :mod:`nfdi.sim.sparse_recording` with
``record_every`` > 1); the plant input over the period is the schedule
(:mod:`nfdi.sim.schedule`).

Divergence (:mod:`nfdi.sim.divergence`): after each period the state must be finite and
|q̇_l| ≤ 10 v̄_l, with v̄_l the URDF velocity limit where given and max(1, max_t |q̇_d,l(t)|)
rad/s where not. Otherwise the run stops with :class:`~nfdi.errors.DivergenceError` whose
``partial_result`` ends with the offending state (``step`` is its index). A non-finite torque
from the controller stops the run the same way, before it reaches the plant.

Ctrl-C: :class:`SimulationInterrupted` (a ``KeyboardInterrupt``) is raised with the finished
periods in ``partial_result`` — scripts still stop, and interactive users keep the work.
"""

from __future__ import annotations

import collections
import contextlib
import datetime as _dt
import math
import sys
import time
from typing import Any

import numpy as np

from nfdi.control.base import Controller
from nfdi.errors import ConfigError, DivergenceError, ModelMismatchError, ShapeError
from nfdi.sim.divergence import DIVERGENCE_FACTOR, divergence_message, speed_bounds
from nfdi.sim.plant import Plant, as_plant
from nfdi.sim.progress import progress_bar
from nfdi.sim.recording import Recording
from nfdi.sim.result import Result
from nfdi.sim.scenario import GRID_TOL, Scenario
from nfdi.sim.schedule import plant_schedule
from nfdi.sim.sensor import EncoderSensor
from nfdi.sim.soft_start import SoftStart
from nfdi.sim.sparse_recording import SparseRecording

__all__ = [
    "DIVERGENCE_FACTOR",
    "LAW_VERSION",
    "SimulationInterrupted",
    "law_versions",
    "simulate",
    "speed_bounds",
]

#: Version of the simulator (this loop, its record, the plants, scenarios and references of
#: nfdi.sim): bump it when a change can alter a run; saved runs of another version are re-run
#: on resume. tests/test_law_versions.py fails when those sources change and it does not.
#: 2: the soft start and Scenario.effort_limit; or, made alongside, the encoder sensor.
#: 3: both of 2's changes together.
LAW_VERSION = 3

#: Former private names, kept for scripts that imported them from this module.
_schedule, _progress_bar = plant_schedule, progress_bar


class SimulationInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`simulate`; ``partial_result`` holds the finished periods."""

    def __init__(self, message: str, partial_result: Result | None = None):
        super().__init__(message)
        self.partial_result = partial_result


def law_versions(controller: Controller) -> dict[str, int | None]:
    """The code versions a run records: the controller's law and the simulator's.

    ``{"controller": controller.law_version, "simulator": LAW_VERSION}`` (``None`` for a
    controller whose module defines no ``LAW_VERSION``).
    """
    return {"controller": getattr(controller, "law_version", None), "simulator": LAW_VERSION}


def simulate(
    plant: Any,
    controller: Controller,
    scenario: Scenario,
    *,
    progress: bool | None = None,
    diagnostics: str = "basic",
    blas_threads: int | None = 1,
) -> Result:
    """Run ``controller`` on ``plant`` through ``scenario`` and record a :class:`Result`.

    Args:
        plant: the simulated arm: an :class:`nfdi.Robot` (integrated by
            :class:`~nfdi.sim.pinocchio_plant.PinocchioPlant`) or a plant
            (:mod:`nfdi.sim.plant`, e.g. :class:`~nfdi.sim.mujoco_plant.MuJoCoPlant`); payload
            changes derive from its Robot.
        controller: a :class:`~nfdi.control.base.Controller` with the same n and δ.
        scenario: the experiment.
        progress: show a tqdm bar; ``None`` shows it when stderr is a terminal.
        diagnostics: ``"basic"`` (default: ``controller.diagnostics()`` only, nothing more
            per step) or ``"full"``: for a DNF controller also the per-step margins of the
            learning law's step-size condition and of (25b)
            (:class:`nfdi.control.conditions.ConditionMonitor`: keys lr_factor,
            lr_factor_global, Y2, c25b_lhs, c25b_rhs; one inertia evaluation per step).
        blas_threads: BLAS threads while the loop runs (default 1: the loop's arrays are
            small; a multi-threaded BLAS call on the DNF's weights costs up to 1000 × more on
            a busy machine, ``benchmarks/blas_threads.py``); ``None`` leaves BLAS as it is.

    Returns:
        The Result, ``meta["status"] == "completed"``.

    Raises:
        ModelMismatchError: controller.n ≠ the plant's n or controller.delta ≠ scenario.delta.
        ShapeError: scenario fields (x0, disturbances, reference) of the wrong size, or a
            controller torque that is not (n,).
        ConfigError: a controller that is not a Controller object (e.g. a name), a scenario
            that is not a Scenario (e.g. a duration), a payload link the plant does not
            have, or diagnostics whose keys or shapes change between steps.
        DivergenceError: the loop diverged (``partial_result``, ``step``).
        SimulationInterrupted: Ctrl-C (``partial_result``).

    Examples:
        A 0.2-s run of the paper's experiment 1 (started on the reference, no disturbance):

        >>> from nfdi import Robot
        >>> from nfdi.control import DNFController, DNFGains
        >>> from nfdi.fuzzy import extract_sector_model
        >>> from nfdi.sim import paper_experiment, simulate
        >>> robot = Robot.two_link()
        >>> model = extract_sector_model(robot, delta=0.02, samples=512)
        >>> ctrl = DNFController(model, model.rule_priors(0.5, seed=0), DNFGains.tuned())
        >>> scenario = paper_experiment(1).replace(duration=0.2, x0=None, disturbances=())
        >>> result = simulate(robot, ctrl, scenario, progress=False)
        >>> result.meta["status"], result.t.shape, result.q.shape, result.u.shape
        ('completed', (11,), (11, 2), (10, 2))
    """
    check_arguments(controller, scenario)
    run = prepare_run(as_plant(plant), controller, scenario, progress, diagnostics)
    with blas_thread_limit(blas_threads):
        return run.execute()


def check_arguments(controller: Any, scenario: Any) -> None:
    """ConfigError unless ``controller`` is a controller object and ``scenario`` a Scenario
    (a name or a duration belongs to ``nfdi.ArmSetup(robot).simulate``, which says so)."""
    if isinstance(controller, str) or not callable(getattr(controller, "step", None)):
        raise ConfigError(
            f"simulate(plant, controller, scenario) takes a Controller object, got "
            f"{controller!r}; a controller by name runs with "
            f"nfdi.ArmSetup(robot).simulate({controller!r}, duration) (or build it with "
            f"nfdi.ArmSetup(robot).controller({controller!r}))")
    if not isinstance(scenario, Scenario):
        raise ConfigError(
            f"simulate(plant, controller, scenario) takes a Scenario, got {scenario!r}; a "
            "duration alone runs with nfdi.ArmSetup(robot).simulate(name, duration), or "
            "build one with nfdi.ArmSetup(robot).scenario(duration) or nfdi.Scenario(...)")


def prepare_run(plant: Plant, controller: Controller, scenario: Scenario,
                progress: bool | None, diagnostics: str) -> _Run:
    """simulate's checks of its arguments, then the run's state (not started)."""
    n = plant.robot.n
    if controller.n != n:
        raise ModelMismatchError(
            f"controller {controller.name!r} has n = {controller.n} joints; the plant "
            f"{plant.robot.name!r} has {n}"
        )
    if abs(controller.delta - scenario.delta) > GRID_TOL * scenario.delta:
        raise ModelMismatchError(
            f"controller {controller.name!r} has delta = {controller.delta}; the scenario "
            f"{scenario.name!r} has delta = {scenario.delta} (nfdi.ArmSetup(robot) builds "
            "both at one δ)"
        )
    scenario.check_size(n)
    if progress is None:
        progress = sys.stderr.isatty()
    if diagnostics not in ("basic", "full"):
        raise ConfigError(f"diagnostics must be 'basic' or 'full', got {diagnostics!r}")
    run_class = _Run if scenario.record_every == 1 else _SparseRun
    run = run_class(plant, controller, scenario, bool(progress))
    if diagnostics == "full":
        run.monitor = _condition_monitor(controller)
    return run


def blas_thread_limit(count: int | None) -> contextlib.AbstractContextManager[Any]:
    """A context limiting BLAS to ``count`` threads (``threadpoolctl``); None: no change."""
    if count is None:
        return contextlib.nullcontext()
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ConfigError(f"blas_threads must be an integer ≥ 1 or None, got {count!r}")
    from threadpoolctl import threadpool_limits

    return threadpool_limits(count, user_api="blas")


class _Run(Recording):
    """State of one simulation (arrays preallocated for K steps) and the steps of its loop."""

    def __init__(self, plant: Plant, controller: Controller, scenario: Scenario, progress: bool):
        self.plant, self.controller, self.scenario, self.progress = (
            plant, controller, scenario, progress
        )
        self.robot = robot = plant.robot
        n, K = robot.n, scenario.n_steps
        self.n, self.K = n, K
        self.saturated = np.zeros(K, dtype=bool)
        self.step_time = np.zeros(K)
        self.diagnostics: dict[str, np.ndarray] = {}
        self.monitor: Any = None  # diagnostics="full": extra per-step diagnostics
        self.soft: SoftStart | None = None  # the soft start's blend, from y(0)
        self._allocate()
        self.schedule = plant_schedule(robot, scenario)
        self.law_versions = law_versions(controller)
        self.done = 0  # periods finished: states 0..done are valid
        self.wall_start = time.perf_counter()
        self.started = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")

    # ------------------------------------------------------------------ main loop
    def execute(self) -> Result:
        """The loop of the module docstring, with this run's plant; the Result."""
        plant, K = self.plant, self.K
        plant.reset(self.begin(), self.scenario)
        bar = progress_bar(K, self.scenario.name, self.progress)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                self.start_controller()
                for k in range(K):
                    u = self.command(k)
                    q, v = self.q_now, self.v_now
                    for m, tau_d, robot, sample in self.segments(k):
                        q, v = plant.advance(u + tau_d if tau_d is not None else u, m, robot)
                        if sample:
                            self.sample(q, v)
                    self.end_period(k, q, v)
                    if bar is not None:
                        bar.update(1)
        except KeyboardInterrupt:
            raise self.interrupted() from None
        finally:
            if bar is not None:
                bar.close()
        return self._result(K, "completed")

    # The steps of the loop, one method each (nfdi.sim.batch runs them for K runs at once).
    def begin(self) -> np.ndarray:
        """x(0) (stored as state 0), the noise stream, the saturation bounds; returns x(0)."""
        sc, n = self.scenario, self.n
        self.xd0 = self._reference_at(0)[0]
        x0 = self.xd0.copy() if sc.x0 is None else np.array(sc.x0, dtype=float)
        self.q_now, self.v_now = x0[:n].copy(), x0[n:].copy()
        self._store_state(0, self.q_now, self.v_now)
        self.rng = np.random.default_rng(sc.seed)
        self.noise = np.broadcast_to(np.asarray(sc.sensor_noise, dtype=float), (2 * n,))
        self.noisy = bool(np.any(self.noise > 0))
        self.speed_limits = self.vmax.tolist()  # v̄ of the divergence test
        self.effort = sc.effort_limits(self.robot.effort_limit)
        self.clip = sc.saturate and bool(np.any(np.isfinite(self.effort)))
        self.sensed = getattr(self.plant, "sensed", None)  # (q, v) → what the sensors read
        self.sensor = (None if sc.encoder is None
                       else EncoderSensor(sc.encoder, self.robot, sc.delta))
        self.seg = 0  # the schedule segment of the current plant step
        periods, sub = sc.latency_steps  # L = d δ + j h
        self.delay_periods = periods  # the controller sees the measurement d instants old
        self.sample_step = sc.substeps - sub if sub else None  # plant step of the sample
        self.sampled: np.ndarray | None = None  # the last measurement inside a period
        return x0

    def measure(self, q: np.ndarray | None = None, v: np.ndarray | None = None) -> np.ndarray:
        """y = s(x) + noise, of the state now (or of the state (q, v) given); once per instant:
        the sensor differences in order."""
        q = self.q_now if q is None else q
        v = self.v_now if v is None else v
        if self.sensed is not None:  # flexible joints: the side the sensors read
            q, v = self.sensed(q, v)
        y = np.concatenate([q, v] if self.sensor is None else self.sensor.read(q, v))
        if self.noisy:
            y += self.noise * self.rng.standard_normal(2 * self.n)
        return y

    def sample(self, q: np.ndarray, v: np.ndarray) -> None:
        """Measure the plant state (q, v) inside a period: at t_k+1 − j h (sub-period latency)."""
        self.sampled = self.measure(q, v)

    def start_controller(self) -> None:
        """Measure y(0), start the soft start's blend from it, reset the controller at it."""
        self.y0 = self.measure()
        xr0 = self.xd0
        if self.scenario.soft_start > 0:
            self.soft = SoftStart(self.scenario.soft_start, self.y0, self.xd0)
            delta = self.scenario.delta  # the blend's instants k δ with k δ < T_s, and one more
            self.soft.on_grid(delta, min(self.K, math.ceil(self.scenario.soft_start / delta)) + 1)
            xr0 = self.y0.copy()  # x_r(0) = y(0)
        self.controller.reset(self.y0.copy(), xr0)
        self.history = collections.deque(maxlen=self.delay_periods + 1)

    def command(self, k: int) -> np.ndarray:
        """Steps 1–3 at t_k: measure, the timed controller step, its checks, saturation, the
        record of step k; returns the actuator torque u(k)."""
        ctrl, n = self.controller, self.n
        if k == 0:
            y = self.y0
        else:  # x(t_k), or x(t_k − j h) sampled in the last period
            y = self.measure() if self.sample_step is None else self.sampled
        self.history.append(y)  # the measurements of t_k − L .. t_k − j h
        seen = self.history[0]
        t0 = time.perf_counter()
        xd_k, xd_k1, qdd_k = self._reference_at(k)
        soft = self.soft
        if soft is not None and soft.active(k * self.scenario.delta):
            xd_k, xd_k1, qdd_k = soft.blend_step(k, xd_k, xd_k1, qdd_k)
        u_c = ctrl.step(k, seen.copy(), xd_k, xd_k1, qdd_k)
        self.step_time[k] = time.perf_counter() - t0
        u_c = np.asarray(u_c, dtype=float)
        if u_c.shape != (n,):
            raise ShapeError(f"controller {ctrl.name!r} returned a torque of shape "
                             f"{u_c.shape} at step {k}; expected ({n},)")
        if not u_c.dot(u_c) < math.inf and not np.isfinite(u_c).all():  # the cheap test first
            raise self._diverged(k, f"controller {ctrl.name!r} returned a "
                                 f"non-finite torque {u_c.tolist()} at step {k}")
        effort = self.effort
        u = np.minimum(np.maximum(u_c, -effort), effort) if self.clip else u_c
        sat = self.clip and bool((u != u_c).any())
        ctrl.notify_applied(u, sat)
        self.saturated[k] = sat
        self._record_step(k, u, seen)
        return u

    def segments(self, k: int) -> list[tuple[int, np.ndarray | None, Any, bool]]:
        """Step 4's zero-order hold over period k: [(plant steps m, τ_dist or None, robot,
        sample)], [kS, (k+1)S) split at the schedule's events and at the sub-period latency's
        sample (``sample``: measure the state at the segment's end); records τ_dist's mean
        over the period."""
        S = self.scenario.substeps
        j, j_end, schedule = k * S, (k + 1) * S, self.schedule
        at = None if self.sample_step is None else k * S + self.sample_step
        dist, out = self._dist_row(k), []
        while j < j_end:
            while schedule[self.seg][1] <= j:
                self.seg += 1
            _, s_end, tau_d, robot = schedule[self.seg]
            end = min(s_end, j_end)
            if at is not None and j < at < end:
                end = at
            m = end - j
            if tau_d is not None:
                dist += tau_d * (m / S)
            out.append((m, tau_d, robot, end == at))
            j += m
        return out

    def end_period(self, k: int, q: np.ndarray, v: np.ndarray) -> None:
        """Store x(k+1) and test it for divergence (DivergenceError)."""
        self.q_now, self.v_now = q, v
        self._store_state(k + 1, q, v)
        if not self._within_bounds(q, v):
            raise self._diverged(k + 1, self._divergence_message(k + 1, q, v))
        self.done = k + 1

    def _within_bounds(self, q: np.ndarray, v: np.ndarray) -> bool:
        """The divergence test: q finite and |q̇_l| ≤ v̄_l (q·q < ∞ first, the entrywise test
        only when that product overflows; the n speeds in Python floats)."""
        if not q.dot(q) < math.inf and not np.isfinite(q).all():
            return False
        return all(-b <= a <= b for a, b in zip(v.tolist(), self.speed_limits, strict=True))

    def interrupted(self) -> SimulationInterrupted:
        """Ctrl-C: the error holding the finished periods."""
        K, sc = self.K, self.scenario
        partial = self._result(self.done, "interrupted")
        return SimulationInterrupted(
            f"simulation {sc.name!r} interrupted at t = {self.t[self.done]:.3f} s "
            f"({self.done}/{K} periods); the partial Result is in .partial_result",
            partial,
        )

    def _divergence_message(self, i: int, q: np.ndarray, v: np.ndarray) -> str:
        return divergence_message(self.robot.joint_names, self.t[i], i, q, v, self.vmax)

    def _diverged(self, i: int, message: str) -> DivergenceError:
        """The error for a failure at state i: the partial Result holds states 0..i."""
        partial = self._result(i, "diverged", extra={"divergence": {"step": i,
                                                                    "message": message}})
        return DivergenceError(message, partial_result=partial, step=i)


class _SparseRun(SparseRecording, _Run):
    """A run that records every ``record_every``-th controller step (the same loop)."""


def _condition_monitor(controller: Controller) -> Any:
    """The per-step condition monitor of a DNF controller (None for other controllers)."""
    from nfdi.control.conditions import ConditionMonitor
    from nfdi.control.dnf import DNFController

    dnf = controller
    while hasattr(dnf, "inner"):  # a wrapped controller's (VelocityEstimating, Predicting)
        dnf = dnf.inner
    return ConditionMonitor(dnf) if isinstance(dnf, DNFController) else None
