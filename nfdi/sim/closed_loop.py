"""Closed-loop simulation: a plant driven by a zero-order-hold controller.

See docs/src/architecture.md, nfdi.sim.

At every controller instant t_k = k δ (k = 0..K−1):

1. measure y(k) = x(k) + noise (seeded; ``Scenario.sensor_noise``); the controller sees y(k),
   or y(max(k − d, 0)) with ``measurement_delay`` = d periods;
2. u_c = controller.step(k, y, x_d(k), x_d(k+1), q̈_d(k)), timed with ``time.perf_counter``;
3. u = clip(u_c, −τ_max, τ_max) at the plant's effort limits when ``saturate`` (unlimited
   joints are not clipped); ``controller.notify_saturation(u ≠ u_c)``;
4. hold u over [t_k, t_k+1) and let the plant (:mod:`nfdi.sim.plant`) integrate
   D(q) q̈ + C q̇ + g = u + τ_dist (+ τ_f) at its plant step: nfdi's RK4 over Pinocchio's ABA
   (:class:`~nfdi.sim.pinocchio_plant.PinocchioPlant`, what a bare Robot gets) or MuJoCo
   (:class:`~nfdi.sim.mujoco_plant.MuJoCoPlant`); disturbances (external) are added after
   the saturation; payload changes swap the plant's inertial parameters at their time.

This loop is the same for every plant: a plant only moves the arm.

Divergence: after each period the state must be finite and |q̇_l| ≤ 10 v̄_l, with v̄_l the
URDF velocity limit where given and max(1, max_t |q̇_d,l(t)|) rad/s where not. Otherwise the
run stops with :class:`~nfdi.errors.DivergenceError` whose ``partial_result`` ends with the
offending state (``step`` is its index). A non-finite torque from the controller stops the run
the same way, before it reaches the plant.

Ctrl-C: :class:`SimulationInterrupted` (a ``KeyboardInterrupt``) is raised with the finished
periods in ``partial_result`` — scripts still stop, and interactive users keep the work.
"""

from __future__ import annotations

import collections
import contextlib
import datetime as _dt
import itertools
import platform
import sys
import time
from typing import Any

import numpy as np

from nfdi.budget import check_memory
from nfdi.control.base import Controller
from nfdi.errors import ConfigError, DivergenceError, ModelMismatchError, ShapeError
from nfdi.sim.plant import Plant, as_plant
from nfdi.sim.result import RECORD_ADVICE, Result, record_bytes
from nfdi.sim.scenario import GRID_TOL, Scenario

__all__ = ["DIVERGENCE_FACTOR", "SimulationInterrupted", "simulate", "speed_bounds"]

#: A run this long (steps) or recording this much (bytes) prints its memory estimate first.
LONG_RUN_STEPS, LONG_RUN_BYTES = 100_000, 256 * 2**20
#: Speeds above this multiple of the velocity bound count as divergence.
DIVERGENCE_FACTOR = 10.0
_SCALAR_TYPES = (float, int, bool, np.float64, np.bool_, np.int64)


class SimulationInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`simulate`; ``partial_result`` holds the finished periods."""

    def __init__(self, message: str, partial_result: Result | None = None):
        super().__init__(message)
        self.partial_result = partial_result


def speed_bounds(plant: Any, qd_d: np.ndarray) -> np.ndarray:
    """Divergence thresholds (n,): 10 × (URDF velocity limit, or max(1, max|q̇_d|) if none)."""
    ref_speed = np.maximum(1.0, np.max(np.abs(qd_d), axis=0))
    given = np.asarray(plant.velocity_given, dtype=bool) & np.isfinite(plant.velocity_limit)
    return DIVERGENCE_FACTOR * np.where(given, plant.velocity_limit, ref_speed)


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
        ConfigError: a payload link the plant does not have, or diagnostics whose keys or
            shapes change between steps.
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
    run = prepare_run(as_plant(plant), controller, scenario, progress, diagnostics)
    with blas_thread_limit(blas_threads):
        return run.execute()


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


class _Run:
    """State of one simulation (arrays preallocated for K steps)."""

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
        self._allocate()
        self.schedule = _schedule(robot, scenario)
        self.done = 0  # periods finished: states 0..done are valid
        self.wall_start = time.perf_counter()
        self.started = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")

    def _allocate(self) -> None:
        """The record: every instant and step (``record_every`` = 1)."""
        n, K, sc, robot = self.n, self.K, self.scenario, self.robot
        check_memory(f"a run of {K:.6g} steps of the {n}-joint '{robot.name}'",
                     record_bytes(n, K), RECORD_ADVICE)
        self.t = np.arange(K + 1) * sc.delta
        self.q_d, self.qd_d, self.qdd_d = sc.reference.sample(self.t)
        if self.q_d.shape != (K + 1, n):
            raise ShapeError(f"reference gives q_d of shape {self.q_d.shape[1:]}; expected ({n},)")
        self.xd = np.concatenate([self.q_d, self.qd_d], axis=1)
        self.q = np.empty((K + 1, n))
        self.qd = np.empty((K + 1, n))
        self.u = np.zeros((K, n))
        self.tau_dist = np.zeros((K, n))
        self.vmax = speed_bounds(robot, self.qd_d)

    def _reference_at(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """x_d(k), x_d(k+1), q̈_d(k) (copies; x_d(K+1) is not asked for)."""
        qdd = self.qdd_d
        return (self.xd[k].copy(), self.xd[min(k + 1, self.K)].copy(),
                None if qdd is None else qdd[k].copy())

    def _dist_row(self, k: int) -> np.ndarray:
        return self.tau_dist[k]

    def _store_state(self, i: int, q: np.ndarray, v: np.ndarray) -> None:
        self.q[i], self.qd[i] = q, v

    # ------------------------------------------------------------------ main loop
    def execute(self) -> Result:
        """The loop of the module docstring, with this run's plant; the Result."""
        plant, K = self.plant, self.K
        plant.reset(self.begin(), self.scenario)
        bar = _progress_bar(K, self.scenario.name, self.progress)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                self.start_controller()
                for k in range(K):
                    u = self.command(k)
                    q, v = self.q_now, self.v_now
                    for m, tau_d, robot in self.segments(k):
                        q, v = plant.advance(u + tau_d if tau_d is not None else u, m, robot)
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
        self.effort = np.asarray(self.robot.effort_limit, dtype=float)
        self.clip = sc.saturate and bool(np.any(np.isfinite(self.effort)))
        self.seg = 0  # the schedule segment of the current plant step
        return x0

    def measure(self) -> np.ndarray:
        """y(k) = x(k) + noise."""
        y = np.concatenate([self.q_now, self.v_now])
        if self.noisy:
            y += self.noise * self.rng.standard_normal(2 * self.n)
        return y

    def start_controller(self) -> None:
        """Measure y(0) and reset the controller at it."""
        self.y0 = self.measure()
        self.controller.reset(self.y0.copy(), self.xd0)
        self.history = collections.deque(maxlen=self.scenario.measurement_delay + 1)

    def command(self, k: int) -> np.ndarray:
        """Steps 1–3 at t_k: measure, the timed controller step, its checks, saturation, the
        record of step k; returns the actuator torque u(k)."""
        ctrl, n = self.controller, self.n
        y = self.measure() if k else self.y0
        self.history.append(y)  # y(k − d..k)
        seen = self.history[0]
        t0 = time.perf_counter()
        xd_k, xd_k1, qdd_k = self._reference_at(k)
        u_c = ctrl.step(k, seen.copy(), xd_k, xd_k1, qdd_k)
        self.step_time[k] = time.perf_counter() - t0
        u_c = np.asarray(u_c, dtype=float)
        if u_c.shape != (n,):
            raise ShapeError(f"controller {ctrl.name!r} returned a torque of shape "
                             f"{u_c.shape} at step {k}; expected ({n},)")
        if not np.isfinite(u_c).all():
            raise self._diverged(k, f"controller {ctrl.name!r} returned a "
                                 f"non-finite torque {u_c.tolist()} at step {k}")
        effort = self.effort
        u = np.minimum(np.maximum(u_c, -effort), effort) if self.clip else u_c
        sat = self.clip and bool((u != u_c).any())
        ctrl.notify_saturation(sat)
        self.saturated[k] = sat
        self._record_step(k, u, seen)
        return u

    def segments(self, k: int) -> list[tuple[int, np.ndarray | None, Any]]:
        """Step 4's zero-order hold over period k: [(plant steps m, τ_dist or None, robot)],
        [kS, (k+1)S) split at the schedule's events; records τ_dist's mean over the period."""
        S = self.scenario.substeps
        j, j_end, schedule = k * S, (k + 1) * S, self.schedule
        dist, out = self._dist_row(k), []
        while j < j_end:
            while schedule[self.seg][1] <= j:
                self.seg += 1
            _, s_end, tau_d, robot = schedule[self.seg]
            m = min(s_end, j_end) - j
            if tau_d is not None:
                dist += tau_d * (m / S)
            out.append((m, tau_d, robot))
            j += m
        return out

    def end_period(self, k: int, q: np.ndarray, v: np.ndarray) -> None:
        """Store x(k+1) and test it for divergence (DivergenceError)."""
        self.q_now, self.v_now = q, v
        self._store_state(k + 1, q, v)
        if not (np.isfinite(q).all() and (np.abs(v) <= self.vmax).all()):
            raise self._diverged(k + 1, self._divergence_message(k + 1, q, v))
        self.done = k + 1

    def interrupted(self) -> SimulationInterrupted:
        """Ctrl-C: the error holding the finished periods."""
        K, sc = self.K, self.scenario
        partial = self._result(self.done, "interrupted")
        return SimulationInterrupted(
            f"simulation {sc.name!r} interrupted at t = {self.t[self.done]:.3f} s "
            f"({self.done}/{K} periods); the partial Result is in .partial_result",
            partial,
        )

    # ------------------------------------------------------------------ recording
    def _record_step(self, k: int, u: np.ndarray, seen: np.ndarray) -> None:
        self.u[k] = u
        self._store_diagnostics(k, k, self._step_diagnostics(seen), self.K)

    def _step_diagnostics(self, seen: np.ndarray) -> dict[str, Any]:
        diag = self.controller.diagnostics()
        if self.monitor is not None:
            diag = {**diag, **self.monitor.update(seen)}
        return diag

    def _store_diagnostics(self, row: int | None, k: int, diag: dict[str, Any],
                           rows: int) -> None:
        """Check step k's diagnostics against step 0's and store them in ``row`` (None: skip)."""
        if k == 0:
            per_step = sum(np.asarray(v).nbytes for v in diag.values())
            estimate = self._record_estimate(per_step)
            check_memory(f"a run of {self.K:.6g} steps of the {self.n}-joint "
                         f"'{self.robot.name}' with {self.controller.name!r}'s diagnostics",
                         estimate, RECORD_ADVICE)
            if self.K >= LONG_RUN_STEPS or estimate >= LONG_RUN_BYTES:
                every = self.scenario.record_every
                print(f"simulate {self.scenario.name or self.controller.name!r}: {self.K} steps, "
                      f"recording {'every step' if every == 1 else f'every {every}th step'}: "
                      f"about {estimate / 2**20:.0f} MiB", file=sys.stderr)
            for key, value in diag.items():
                arr = np.asarray(value)
                self.diagnostics[key] = np.zeros((rows, *arr.shape), dtype=arr.dtype)
            self._diag_slots = [(key, store, store.shape[1:])
                                for key, store in self.diagnostics.items()]
        if diag.keys() != self.diagnostics.keys():
            raise ConfigError(
                f"controller {self.controller.name!r} diagnostics keys changed at step {k}: "
                f"{sorted(diag)} vs {sorted(self.diagnostics)}"
            )
        ndarray, scalars = np.ndarray, _SCALAR_TYPES
        for key, store, shape in self._diag_slots:
            value = diag[key]
            kind = type(value)
            if kind is ndarray:
                value_shape = value.shape
            elif kind in scalars:
                value_shape = ()
            else:
                value_shape = np.shape(value)
            if value_shape != shape:
                raise ConfigError(
                    f"controller {self.controller.name!r} diagnostics[{key!r}] has shape "
                    f"{np.shape(value)} at step {k}; it had {store.shape[1:]}"
                )
            if row is not None:
                store[row] = value

    def _record_estimate(self, diagnostics_per_step: int) -> int:
        """Bytes of the record (for the memory budget)."""
        return record_bytes(self.n, self.K, diagnostics_per_step)

    def _divergence_message(self, i: int, q: np.ndarray, v: np.ndarray) -> str:
        names = list(self.robot.joint_names)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            return (f"closed loop diverged at t = {self.t[i]:.3f} s (step {i}): "
                    f"non-finite state q = {q.tolist()}, q̇ = {v.tolist()}")
        l = int(np.argmax(np.abs(v) / self.vmax))
        return (f"closed loop diverged at t = {self.t[i]:.3f} s (step {i}): joint {names[l]!r} "
                f"speed |q̇| = {abs(v[l]):.4g} exceeds {self.vmax[l]:.4g} rad/s "
                f"({DIVERGENCE_FACTOR:g} × its velocity bound)")

    def _diverged(self, i: int, message: str) -> DivergenceError:
        """The error for a failure at state i: the partial Result holds states 0..i."""
        partial = self._result(i, "diverged", extra={"divergence": {"step": i,
                                                                    "message": message}})
        return DivergenceError(message, partial_result=partial, step=i)

    def _result(self, states: int, status: str, extra: dict[str, Any] | None = None) -> Result:
        """Result with states 0..states and controller steps 0..states−1."""
        meta = self._meta(status)
        if extra:
            meta.update(extra)
        return Result(
            t=self.t[: states + 1],
            q=self.q[: states + 1],
            qd=self.qd[: states + 1],
            q_d=self.q_d[: states + 1],
            qd_d=self.qd_d[: states + 1],
            u=self.u[:states],
            tau_dist=self.tau_dist[:states],
            saturated=self.saturated[:states],
            step_time=self.step_time[:states],
            diagnostics={key: arr[:states] for key, arr in self.diagnostics.items()},
            meta=meta,
        )

    def _meta(self, status: str) -> dict[str, Any]:
        import pinocchio

        import nfdi

        ctrl, robot = self.controller, self.robot
        return {
            "status": status,
            "plant": robot.source,
            "plant_name": robot.name,
            "plant_fingerprint": robot.fingerprint,
            "plant_engine": self.plant.spec.to_dict(),
            "joint_names": list(robot.joint_names),
            "plants": [r.source for r in _unique_plants(self.schedule)],
            "controller": ctrl.config(),
            "controller_name": ctrl.name,
            "nominal_robot": _nominal_source(ctrl),
            "scenario": self.scenario.to_dict(),
            "seed": self.scenario.seed,
            "speed_bounds": self.vmax.tolist(),
            "versions": {
                "nfdi": nfdi.__version__,
                "pinocchio": pinocchio.__version__,
                "numpy": np.__version__,
                "python": platform.python_version(),
                **_engine_version(self.plant),
            },
            "started": self.started,
            "wall_time": time.perf_counter() - self.wall_start,
        }


# ---------------------------------------------------------------------- plant input
def _schedule(plant: Any, scenario: Scenario) -> list[tuple[int, int, np.ndarray | None, Any]]:
    """Piecewise-constant plant input: [(j_start, j_end, τ_dist or None, robot)] over plant steps.

    Plant step j covers [j h, (j+1) h); a window [start, end) holds the steps whose start time
    is in it; a payload change at t applies from the first step starting at or after t.
    """
    h, total = scenario.plant_step, scenario.n_steps * scenario.substeps

    def index(time_s: float) -> int:
        return min(total, int(np.ceil(time_s / h - GRID_TOL)))

    windows = [(index(d.start), index(d.end), np.array(d.torque)) for d in scenario.disturbances]
    plants, robot = [], plant
    for change in scenario.payload_changes:
        robot = change.apply(robot)
        plants.append((index(change.time), robot))
    cuts = sorted({0, total, *[w[0] for w in windows], *[w[1] for w in windows],
                   *[p[0] for p in plants]})
    schedule = []
    for a, b in itertools.pairwise(cuts):
        if a == b:
            continue
        active = [w[2] for w in windows if w[0] <= a < w[1]]
        tau_d = np.sum(active, axis=0) if active else None
        robot = plant
        for j, r in plants:
            if j <= a:
                robot = r
        schedule.append((a, b, tau_d, robot))
    return schedule


def _condition_monitor(controller: Controller) -> Any:
    """The per-step condition monitor of a DNF controller (None for other controllers)."""
    from nfdi.control.conditions import ConditionMonitor
    from nfdi.control.dnf import DNFController

    return ConditionMonitor(controller) if isinstance(controller, DNFController) else None


def _engine_version(plant: Plant) -> dict[str, str]:
    """{"mujoco": version} for a MuJoCo plant (Pinocchio's version is always recorded)."""
    if plant.spec.kind != "mujoco":
        return {}
    import mujoco

    return {"mujoco": mujoco.__version__}


def _nominal_source(controller: Controller) -> dict[str, Any] | None:
    """``source`` of the controller's nominal Robot: ``controller.model.robot`` (a sector
    model), ``controller.model`` or ``controller.robot`` (a Robot); None if it has none."""
    for attr in ("model", "robot"):
        obj = getattr(controller, attr, None)
        robot = getattr(obj, "robot", obj)
        source = getattr(robot, "source", None)
        if isinstance(source, dict):
            return source
    return None


def _unique_plants(schedule: list) -> list[Any]:
    seen: list[Any] = []
    for *_, robot in schedule:
        if all(robot is not r for r in seen):
            seen.append(robot)
    return seen


def _progress_bar(total: int, name: str, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=name or "simulate", unit="step", mininterval=0.5,
                file=sys.stderr, leave=False)


class _Instants:
    """t_i = i δ on demand (a sparse run keeps no array of every instant)."""

    def __init__(self, delta: float) -> None:
        self.delta = delta

    def __getitem__(self, i: int) -> float:
        return i * self.delta


class _SparseRun(_Run):
    """A run that records every ``record_every``-th controller step (and the last state).

    The loop is the same; the reference is sampled in chunks, the Result keeps the states at
    the recorded instants (0, r, 2r, … and the last) with their step's u, τ_dist, flags, step
    time and diagnostics, and the metrics are computed over every step as the run goes
    (:class:`~nfdi.sim.streaming.StreamingMetrics`, in ``meta["metrics"]``).
    """

    CHUNK = 4096  # reference instants sampled at a time

    def _allocate(self) -> None:
        from nfdi.sim.streaming import StreamingMetrics

        n, K, sc = self.n, self.K, self.scenario
        r = self.every = sc.record_every
        self.rows = -(-K // r)  # recorded controller steps: 0, r, …
        self.t = _Instants(sc.delta)
        self._chunk_start = -2 * self.CHUNK  # no chunk yet
        qd_max = np.zeros((1, n))
        for c0 in range(0, K + 1, self.CHUNK):  # max |q̇_d| for the divergence bound
            _, qd, _ = self._sample(np.arange(c0, min(c0 + self.CHUNK, K + 1)))
            qd_max = np.maximum(qd_max, np.abs(qd).max(axis=0, keepdims=True))
        self.vmax = speed_bounds(self.robot, qd_max)
        self.q, self.qd = np.empty((self.rows, n)), np.empty((self.rows, n))
        self.u, self.tau_dist = np.zeros((self.rows, n)), np.zeros((self.rows, n))
        self._dist = np.zeros(n)
        self.q_last = self.qd_last = np.zeros(n)
        self.stream = StreamingMetrics(n, sc.delta, [(d.start, d.end) for d in sc.disturbances],
                                       sc.duration)

    def _record_estimate(self, diagnostics_per_step: int) -> int:
        # every step's time and saturation flag (8 + 1 B), the streamed metrics' step times (8 B)
        return record_bytes(self.n, self.rows, diagnostics_per_step) + 17 * self.K

    def _sample(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        q_d, qd_d, qdd_d = self.scenario.reference.sample(idx * self.scenario.delta)
        if q_d.shape != (idx.size, self.n):
            raise ShapeError(f"reference gives q_d of shape {q_d.shape[1:]}; "
                             f"expected ({self.n},)")
        return q_d, qd_d, qdd_d

    def _reference_at(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        if not self._chunk_start <= k < self._chunk_start + self.CHUNK:
            self._chunk_start = k
            q_d, qd_d, self._qdd = self._sample(np.arange(k, min(k + self.CHUNK + 1,
                                                                 self.K + 1)))
            self._xd = np.concatenate([q_d, qd_d], axis=1)
        i = k - self._chunk_start
        xd = self._xd
        return (xd[i].copy(), xd[min(i + 1, xd.shape[0] - 1)].copy(),
                None if self._qdd is None else self._qdd[i].copy())

    def _dist_row(self, k: int) -> np.ndarray:
        if k % self.every == 0:
            return self.tau_dist[k // self.every]
        self._dist[:] = 0.0
        return self._dist

    def _store_state(self, i: int, q: np.ndarray, v: np.ndarray) -> None:
        if i % self.every == 0 and i // self.every < self.rows:
            self.q[i // self.every], self.qd[i // self.every] = q, v
        self.q_last, self.qd_last = q, v

    def _record_step(self, k: int, u: np.ndarray, seen: np.ndarray) -> None:
        diag = self._step_diagnostics(seen)
        row = k // self.every if k % self.every == 0 else None
        self._store_diagnostics(row, k, diag, self.rows)
        q_d = self._reference_at(k)[0][: self.n]
        e = self.q_last - q_d  # the state at t_k (stored before the step)
        x_hat = diag.get("x_hat")
        e_hat = None
        if isinstance(x_hat, np.ndarray) and x_hat.shape == (2 * self.n,):
            e_hat = x_hat[: self.n] - q_d
        self.stream.add_step(k * self.scenario.delta, e, u, bool(self.saturated[k]),
                             float(self.step_time[k]), e_hat)
        if row is not None:
            self.u[row] = u

    def _result(self, states: int, status: str, extra: dict[str, Any] | None = None) -> Result:
        """Recorded rows of steps 0..states−1, the state at ``states``, streamed metrics."""
        r, delta = self.every, self.scenario.delta
        rows = -(-states // r)
        idx = np.append(np.arange(rows) * r, states)
        q_d, qd_d, _ = self._sample(idx)
        self.stream.add_state(states * delta, self.q_last - q_d[-1])
        meta = self._meta(status)
        meta["record_every"] = r
        meta["metrics"] = self.stream.result(status)
        if extra:
            meta.update(extra)
        steps = np.arange(rows) * r
        return Result(
            t=idx * delta,
            q=np.concatenate([self.q[:rows], self.q_last[None]]),
            qd=np.concatenate([self.qd[:rows], self.qd_last[None]]),
            q_d=q_d, qd_d=qd_d,
            u=self.u[:rows], tau_dist=self.tau_dist[:rows],
            saturated=self.saturated[steps], step_time=self.step_time[steps],
            diagnostics={key: arr[:rows] for key, arr in self.diagnostics.items()},
            meta=meta,
        )
