"""A :class:`~nfdi.sim.result.Result` as CSV (spreadsheets, pandas) or MATLAB ``.mat``.

CSV (:func:`result_to_csv`): one header row, then one row per control instant t_k = k δ,
k = 0..K (K + 1 rows; the torque columns of the last row are empty: no torque is applied
after t_K). Columns, with joint l = 1..n numbered as in ``meta["joint_names"]``:

==================  =========================  ==================================================
column              unit                       meaning
==================  =========================  ==================================================
t                   s                          control instant t_k
q<l>, qd<l>         rad, rad/s (m, m/s)        plant state q(k), q̇(k) (true, not measured)
q_d<l>, qd_d<l>     rad, rad/s (m, m/s)        reference q_d(k), q̇_d(k)
e<l>                rad (m)                    tracking error e = q − q_d
u<l>                N·m (N)                    actuator torque held over [t_k, t_k+1)
tau_dist<l>         N·m (N)                    external disturbance, mean over the period
saturated           0/1                        saturation clipped u(k)
step_time           s                          wall time of ``controller.step``
diag_<key>[<l>]     as the controller says     scalar or per-joint diagnostics (optional)
==================  =========================  ==================================================

(units in parentheses for prismatic joints). MATLAB (:func:`result_to_mat`):
``scipy.io.savemat`` of the same arrays as columns (t, q, qd, q_d, qd_d, e, u, tau_dist,
saturated, step_time; u etc. have K rows), a struct ``diagnostics`` (one field per key,
MATLAB-safe names), a cell ``joint_names``, a struct ``meta`` (the Result's metadata, None
as ``[]``) and ``meta_json`` (the same metadata, lossless, as a JSON string).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.errors import SerializationError

if TYPE_CHECKING:  # annotations only
    from nfdi.sim.result import Result

__all__ = ["csv_columns", "result_to_csv", "result_to_mat"]

_PER_STEP = ("u", "tau_dist")


def csv_columns(result: Result, diagnostics: bool = False) -> list[str]:
    """The CSV column names of :func:`result_to_csv`, in order."""
    n = result.n
    names = ["t"]
    for stem in ("q", "qd", "q_d", "qd_d", "e", *_PER_STEP):
        names += [f"{stem}{l + 1}" for l in range(n)]
    names += ["saturated", "step_time"]
    if diagnostics:
        for key, arr in _flat_diagnostics(result).items():
            names += [f"diag_{key}"] if arr.shape[1] == 1 else [
                f"diag_{key}{j + 1}" for j in range(arr.shape[1])]
    return names


def result_to_csv(result: Result, path: str | Path, *, diagnostics: bool = False) -> Path:
    """Write ``result`` as CSV (module docstring), optionally with its diagnostics.

    Args:
        result: the Result.
        path: file to write.
        diagnostics: add one column per scalar diagnostic and per entry of the vector ones
            (2-D and larger diagnostics, e.g. recorded weights, are left out).

    Returns:
        The path written.

    Raises:
        SerializationError: the file cannot be written.
    """
    K = result.n_steps

    def with_last_row_empty(arr: np.ndarray) -> np.ndarray:
        arr = np.asarray(arr, dtype=float).reshape(K, -1)
        return np.vstack([arr, np.full((1, arr.shape[1]), np.nan)])

    cols = [result.t[:, None], result.q, result.qd, result.q_d, result.qd_d, result.error]
    cols += [with_last_row_empty(getattr(result, name)) for name in _PER_STEP]
    cols += [with_last_row_empty(result.saturated), with_last_row_empty(result.step_time)]
    if diagnostics:
        cols += [with_last_row_empty(a) for a in _flat_diagnostics(result).values()]
    table = np.hstack(cols)
    path = Path(path)
    try:
        with open(path, "w", newline="") as fh:
            fh.write(",".join(csv_columns(result, diagnostics)) + "\n")
            for row in table:
                fh.write(",".join("" if v != v else repr(float(v)) for v in row) + "\n")
    except OSError as exc:
        raise SerializationError(f"cannot write CSV to {path}: {exc}") from exc
    return path


def result_to_mat(result: Result, path: str | Path) -> Path:
    """Write ``result`` as a MATLAB ``.mat`` file (v5, ``scipy.io.savemat``; module docstring).

    Returns:
        The path written.

    Raises:
        SerializationError: the file cannot be written.
    """
    from scipy.io import savemat

    data: dict[str, Any] = {
        "t": result.t[:, None], "q": result.q, "qd": result.qd, "q_d": result.q_d,
        "qd_d": result.qd_d, "e": result.error, "u": result.u, "tau_dist": result.tau_dist,
        "saturated": result.saturated[:, None].astype(np.uint8),
        "step_time": result.step_time[:, None],
        "diagnostics": {_matlab_name(k): (v.astype(float) if v.dtype == bool else v)
                        for k, v in result.diagnostics.items()},
        "joint_names": np.array(result.meta.get("joint_names", []), dtype=object),
        "meta": _to_matlab(result.meta),
        "meta_json": json.dumps(result.meta),
    }
    path = Path(path)
    try:
        savemat(path, data, long_field_names=True, do_compression=True, oned_as="column")
    except (OSError, ValueError, TypeError) as exc:
        raise SerializationError(f"cannot write MATLAB file {path}: {exc}") from exc
    return path


def _flat_diagnostics(result: Any) -> dict[str, np.ndarray]:
    """Diagnostics of at most one dimension per step, as (K, width) float arrays."""
    out = {}
    for key, arr in result.diagnostics.items():
        if arr.ndim <= 2:
            out[key] = np.asarray(arr, dtype=float).reshape(arr.shape[0], -1)
    return out


def _matlab_name(key: str) -> str:
    """A valid MATLAB identifier (letters, digits, _; starting with a letter; ≤ 63 chars)."""
    name = re.sub(r"\W", "_", str(key), flags=re.ASCII)
    if not name or not name[0].isalpha():
        name = "x" + name
    return name[:63]


def _to_matlab(value: Any) -> Any:
    """JSON-like metadata → savemat-friendly values (dicts → structs, None → [])."""
    if value is None:
        return np.zeros((0, 0))
    if isinstance(value, dict):
        return {_matlab_name(k): _to_matlab(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        if value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return np.asarray(value, dtype=float)
        try:
            arr = np.asarray(value, dtype=float)
            if arr.ndim > 1:
                return arr
        except (TypeError, ValueError):
            pass
        cell = np.empty(len(value), dtype=object)
        for i, v in enumerate(value):
            cell[i] = _to_matlab(v)
        return cell
    return value
