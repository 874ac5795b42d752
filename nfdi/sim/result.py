"""The record of one closed-loop run: arrays + metadata, saved as one ``.npz`` file.

Layout (K controller steps, t_k = k δ):

=============  ===========  ===================================================================
field          shape        meaning
=============  ===========  ===================================================================
t              (K+1,)       controller instants
q, qd          (K+1, n)     plant state q(k), q̇(k) (true, not the noisy measurement)
q_d, qd_d      (K+1, n)     reference q_d(k), q̇_d(k)
u              (K, n)       torque applied by the actuators: commanded, after saturation,
                            before disturbance (held over [t_k, t_k+1))
tau_dist       (K, n)       external disturbance torque, mean over the period
saturated      (K,)         whether saturation clipped u(k)
step_time      (K,)         seconds spent in ``controller.step`` (time.perf_counter)
diagnostics    {key: (K, …)}  ``controller.diagnostics()`` after each step, stacked
meta           dict         JSON metadata (robots' sources, controller config, scenario, …)
q_blend,       (K+1, n)     optional (None unless the scenario has a soft start): the reference
qd_blend                    the controllers were given, q_r = q_d + ε (:mod:`nfdi.sim.soft_start`)
=============  ===========  ===================================================================

The errors and metrics are against the task reference q_d; files written without the optional
arrays load with them None.

A diverged or interrupted run is a shorter Result (``meta["status"]`` says which).
File format: nfdi's one archive format (:mod:`nfdi._archive`, shared with sector models): a
NumPy ``.npz`` archive holding the arrays and a JSON header (entry ``__header__``: ``format``,
``schema_version``, ``nfdi_version``, ``meta``, diagnostic keys); no pickles.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._archive import read_archive, write_archive
from nfdi._checks import jsonable
from nfdi.errors import SerializationError, ShapeError

if TYPE_CHECKING:  # annotations only: nfdi.sim loads neither matplotlib nor the metrics
    from matplotlib.figure import Figure

    from nfdi.sim.run_metrics import Metrics
    from nfdi.sim.scenario import Scenario

__all__ = ["RESULT_FORMAT", "RESULT_SCHEMA_VERSION", "Result", "jsonable", "record_bytes"]

RESULT_FORMAT = "nfdi.sim.Result"
RESULT_SCHEMA_VERSION = 1
_ARRAYS = ("t", "q", "qd", "q_d", "qd_d", "u", "tau_dist", "saturated", "step_time")
#: arrays a Result may hold (None when absent; older files have none of them)
_OPTIONAL = ("q_blend", "qd_blend")
_DIAG_PREFIX = "diagnostics."


def record_bytes(n: int, steps: int, diagnostics_per_step: int = 0) -> int:
    """Memory (bytes) a run of ``steps`` controller steps of an n-joint arm records.

    The loop's arrays — t, q, q̇, q_d, q̇_d, q̈_d and x_d over K+1 instants, u, τ_dist, the
    step times, the saturation flags and ``diagnostics_per_step`` bytes of diagnostics over K
    steps — twice (the Result keeps its own copies).
    """
    per_instant = 8 * (7 * n + 1)
    per_step = 8 * (2 * n + 1) + 1 + diagnostics_per_step
    return 2 * ((steps + 1) * per_instant + steps * per_step)


#: What to do when a run's record does not fit the memory budget.
RECORD_ADVICE = ("record every k-th step (Scenario(record_every=k)), shorten the duration or "
                 "lengthen delta")


@dataclass(eq=False)
class Result:
    """Arrays and metadata of one simulation (see the module docstring for shapes).

    Arrays are read-only. Two Results compare equal when every array and the metadata are.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_d: np.ndarray
    qd_d: np.ndarray
    u: np.ndarray
    tau_dist: np.ndarray
    saturated: np.ndarray
    step_time: np.ndarray
    diagnostics: dict[str, np.ndarray] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    q_blend: np.ndarray | None = None
    qd_blend: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in _ARRAYS + _OPTIONAL:
            if getattr(self, name) is None:
                continue
            arr = np.array(getattr(self, name), dtype=bool if name == "saturated" else float)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        n_t = self.t.shape[0] if self.t.ndim == 1 else -1
        n = self.q.shape[1] if self.q.ndim == 2 else -1
        expected = {
            "t": (n_t,), "q": (n_t, n), "qd": (n_t, n), "q_d": (n_t, n), "qd_d": (n_t, n),
            "u": (n_t - 1, n), "tau_dist": (n_t - 1, n), "saturated": (n_t - 1,),
            "step_time": (n_t - 1,), "q_blend": (n_t, n), "qd_blend": (n_t, n),
        }
        if n_t < 1 or n < 1:
            raise ShapeError(f"Result needs t (K+1,) and q (K+1, n); got {self.t.shape}, "
                             f"{self.q.shape}")
        for name, shape in expected.items():
            if getattr(self, name) is not None and getattr(self, name).shape != shape:
                raise ShapeError(
                    f"Result.{name} has shape {getattr(self, name).shape}; expected {shape}"
                )
        diags = {}
        for key, value in self.diagnostics.items():
            arr = np.array(value)
            if arr.ndim < 1 or arr.shape[0] != n_t - 1:
                raise ShapeError(
                    f"Result.diagnostics[{key!r}] has shape {arr.shape}; expected ({n_t - 1}, …)"
                )
            arr.flags.writeable = False
            diags[str(key)] = arr
        self.diagnostics = diags
        self.meta = jsonable(self.meta, "Result.meta")

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.q.shape[1]

    @property
    def n_steps(self) -> int:
        """K, the number of controller steps recorded."""
        return self.u.shape[0]

    @property
    def error(self) -> np.ndarray:
        """Position tracking error e = q − q_d, (K+1, n)."""
        return self.q - self.q_d

    def metrics(self, scenario: Scenario | None = None, *,
                windows: dict[str, tuple[float, float]] | None = None) -> Metrics:
        """The run's numbers as a typed :class:`~nfdi.sim.run_metrics.Metrics`.

        The same object as :func:`nfdi.sim.metrics.compute_metrics` (``m.rms``,
        ``m.window("last_10s").rms``, ``m.recovery_time``, …; ``m.to_dict()`` for JSON).

        Args:
            scenario: the run's Scenario (default: its disturbances from ``meta``).
            windows: more windows {name: (t0, t1)} (s) besides the standard ones.
        """
        from nfdi.sim.metrics import compute_metrics

        return compute_metrics(self, scenario, windows=windows)

    def plot(self, kind: str = "errors", **options: Any) -> Figure:
        """The run's figure: tracking errors (default), ``"positions"``, ``"torques"`` (with
        the effort limits) or ``"diagnostics"`` (DNF runs).

        The window follows the run's length, the title names arm, controller and δ, and a
        diverged run is marked where it diverged (:func:`nfdi.viz.plot`; ``options`` are the
        figure function's keywords: ``window``, ``title``, ``zoom``, ...). Needs matplotlib,
        imported on the first call only (``import nfdi.sim`` stays free of it).

        Returns:
            A ``matplotlib.figure.Figure`` (``fig.savefig("errors.png")``).
        """
        from nfdi.viz.compare import plot  # the layer above sim: imported on call only

        return plot(self, kind, **options)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Result):
            return NotImplemented
        return (
            all(np.array_equal(getattr(self, a), getattr(other, a)) for a in _ARRAYS)
            and all(_same_optional(getattr(self, a), getattr(other, a)) for a in _OPTIONAL)
            and self.diagnostics.keys() == other.diagnostics.keys()
            and all(np.array_equal(v, other.diagnostics[k]) for k, v in self.diagnostics.items())
            and self.meta == other.meta
        )

    __hash__ = None  # type: ignore[assignment]

    def save(self, path: str | Path) -> Path:
        """Write the Result to ``path`` (an ``.npz`` archive, written as named).

        Returns:
            The path written.
        """
        header = {"diagnostic_keys": list(self.diagnostics), "meta": self.meta}
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        arrays.update({name: getattr(self, name) for name in _OPTIONAL
                       if getattr(self, name) is not None})
        arrays.update({_DIAG_PREFIX + k: v for k, v in self.diagnostics.items()})
        return write_archive(path, RESULT_FORMAT, RESULT_SCHEMA_VERSION, header, arrays,
                             compress=True)

    def to_csv(self, path: str | Path, *, diagnostics: bool = False) -> Path:
        """Write one CSV row per control instant (columns and units: :mod:`nfdi.sim.export`).

        Args:
            path: file to write.
            diagnostics: add the scalar and per-joint diagnostics as columns.

        Returns:
            The path written.
        """
        from nfdi.sim.export import result_to_csv

        return result_to_csv(self, path, diagnostics=diagnostics)

    def to_mat(self, path: str | Path) -> Path:
        """Write a MATLAB ``.mat`` file (``scipy.io.savemat``; layout: :mod:`nfdi.sim.export`).

        Returns:
            The path written.
        """
        from nfdi.sim.export import result_to_mat

        return result_to_mat(self, path)

    @classmethod
    def load(cls, path: str | Path) -> Result:
        """Read a Result written by :meth:`save`.

        Raises:
            SerializationError: the file is missing, not an ``.npz`` archive, not a Result, of
                a newer schema, or incomplete — the message names the file.
        """
        path = Path(path)
        header, arrays = read_archive(path, RESULT_FORMAT, RESULT_SCHEMA_VERSION, what="Result")
        keys = header.get("diagnostic_keys", [])
        meta = header.get("meta", {})
        if not (isinstance(keys, list) and all(isinstance(k, str) for k in keys)
                and isinstance(meta, dict)):
            raise SerializationError(f"'{path}': the Result header's diagnostic_keys/meta are "
                                     "not a list of names and an object; the file is corrupt")
        missing = [a for a in _ARRAYS if a not in arrays]
        missing += [_DIAG_PREFIX + k for k in keys if _DIAG_PREFIX + k not in arrays]
        if missing:
            raise SerializationError(f"'{path}' is an incomplete Result: missing {missing}")
        try:
            return cls(**{a: arrays[a] for a in _ARRAYS},
                       **{a: arrays[a] for a in _OPTIONAL if a in arrays},
                       diagnostics={k: arrays[_DIAG_PREFIX + k] for k in keys}, meta=meta)
        except (ShapeError, ValueError, TypeError) as exc:
            raise SerializationError(f"'{path}' holds an inconsistent Result: {exc}") from exc


def _same_optional(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    """Two optional arrays are equal: both absent, or both present and equal."""
    if a is None or b is None:
        return a is None and b is None
    return bool(np.array_equal(a, b))
