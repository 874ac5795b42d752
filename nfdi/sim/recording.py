"""The record of a closed-loop run: every instant and step, and the Result made from it.

:class:`Recording` is the part of a run (:mod:`nfdi.sim.closed_loop`) that keeps what the loop
produces — the sampled reference x_d, the states x(k), the torques u(k), τ_dist, the
saturation flags, the step times and the controller's diagnostics (checked against step 0's
keys and shapes at every step; a controller with ``diagnostics_record(rows)``, the DNF, keeps
its own record instead — the values its step already holds, stacked as ``diagnostics()``
would be: :mod:`nfdi.control.dnf_record` — unless ``diagnostics="full"`` adds the condition
monitor's keys) — and turns it into a :class:`~nfdi.sim.result.Result` with
its metadata. The loop owns the run's state (``n``, ``K``, ``robot``, ``plant``,
``controller``, ``scenario``, ``schedule``, ``monitor``, ``saturated``, ``step_time``,
``diagnostics``, ``law_versions``, ``started``, ``wall_start``); a Recording reads it and
calls back nothing.
:mod:`nfdi.sim.sparse_recording` records every r-th step instead.
"""

from __future__ import annotations

import platform
import sys
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.budget import check_memory
from nfdi.errors import ConfigError, ShapeError
from nfdi.sim.divergence import speed_bounds
from nfdi.sim.result import RECORD_ADVICE, Result, record_bytes
from nfdi.sim.schedule import unique_plants

if TYPE_CHECKING:
    from nfdi.control.base import Controller
    from nfdi.sim.plant import Plant

__all__ = ["LONG_RUN_BYTES", "LONG_RUN_STEPS", "Recording"]

#: A run this long (steps) or recording this much (bytes) prints its memory estimate first.
LONG_RUN_STEPS, LONG_RUN_BYTES = 100_000, 256 * 2**20
_SCALAR_TYPES = (float, int, bool, np.float64, np.bool_, np.int64)


class Recording:
    """The full record of a run (``record_every`` = 1): a mixin of the loop's run state."""

    n: int
    K: int
    robot: Any
    plant: Any
    controller: Any
    scenario: Any
    schedule: list
    monitor: Any
    saturated: np.ndarray
    step_time: np.ndarray
    diagnostics: dict[str, np.ndarray]
    law_versions: dict[str, int | None]
    started: str
    wall_start: float
    _diag_record: Any = None  # the controller's own record (step 0 decides), False: none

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

    def _record_step(self, k: int, u: np.ndarray, seen: np.ndarray) -> None:
        self.u[k] = u
        record = self._diag_record
        if record is None and k == 0:
            record = self._diag_record = self._controller_record(self.K)
        if record:
            record.record(k)
        else:
            self._store_diagnostics(k, k, self._step_diagnostics(seen), self.K)

    def _controller_record(self, rows: int) -> Any:
        """The controller's own record of its diagnostics (``diagnostics_record(rows)``: it
        keeps the values its step already has and stacks them as ``diagnostics()`` would), or
        False: ``diagnostics()`` after every step (other controllers, wrappers, a subclass
        that reports more, ``diagnostics="full"``)."""
        # the controller's own class must define it: a wrapper that forwards attributes to
        # its inner controller (and adds keys of its own) is recorded by diagnostics()
        make = getattr(type(self.controller), "diagnostics_record", None)
        record = None if self.monitor is not None or not callable(make) else make(
            self.controller, rows)
        if record is None:
            return False
        self._check_record_size(record.row_bytes)
        return record

    def _diagnostics_upto(self, steps: int) -> dict[str, np.ndarray]:
        """The diagnostics of steps 0..steps−1."""
        record = self._diag_record
        if record:
            return record.diagnostics(steps)
        return {key: arr[:steps] for key, arr in self.diagnostics.items()}

    def _step_diagnostics(self, seen: np.ndarray) -> dict[str, Any]:
        diag = self.controller.diagnostics()
        if self.monitor is not None:
            diag = {**diag, **self.monitor.update(seen)}
        return diag

    def _store_diagnostics(self, row: int | None, k: int, diag: dict[str, Any],
                           rows: int) -> None:
        """Check step k's diagnostics against step 0's and store them in ``row`` (None: skip)."""
        if k == 0:
            self._check_record_size(sum(np.asarray(v).nbytes for v in diag.values()))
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

    def _check_record_size(self, per_step: int) -> None:
        """The memory budget of the record with ``per_step`` bytes of diagnostics per step
        (ConfigError over it), and its size printed for a long run."""
        estimate = self._record_estimate(per_step)
        check_memory(f"a run of {self.K:.6g} steps of the {self.n}-joint "
                     f"'{self.robot.name}' with {self.controller.name!r}'s diagnostics",
                     estimate, RECORD_ADVICE)
        if self.K >= LONG_RUN_STEPS or estimate >= LONG_RUN_BYTES:
            every = self.scenario.record_every
            print(f"simulate {self.scenario.name or self.controller.name!r}: {self.K} steps, "
                  f"recording {'every step' if every == 1 else f'every {every}th step'}: "
                  f"about {estimate / 2**20:.0f} MiB", file=sys.stderr)

    def _record_estimate(self, diagnostics_per_step: int) -> int:
        """Bytes of the record (for the memory budget)."""
        return record_bytes(self.n, self.K, diagnostics_per_step)

    def _result(self, states: int, status: str, extra: dict[str, Any] | None = None) -> Result:
        """Result with states 0..states and controller steps 0..states−1."""
        meta = self._meta(status)
        if extra:
            meta.update(extra)
        q_blend, qd_blend = self._blended(self.t[: states + 1], self.q_d[: states + 1],
                                          self.qd_d[: states + 1])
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
            diagnostics=self._diagnostics_upto(states),
            meta=meta, q_blend=q_blend, qd_blend=qd_blend,
        )

    def _blended(self, t: np.ndarray, q_d: np.ndarray,
                 qd_d: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The reference the controller was given at the instants t, q_r = q_d + ε, q̇_d + ε̇
        (None, None without a soft start)."""
        soft = getattr(self, "soft", None)
        if soft is None:
            return None, None
        eps, deps, _ = soft.offsets(t)
        return q_d + eps, qd_d + deps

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
            "plants": [r.source for r in unique_plants(self.schedule)],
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
            "law_versions": dict(self.law_versions),
            "started": self.started,
            "wall_time": time.perf_counter() - self.wall_start,
        }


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
