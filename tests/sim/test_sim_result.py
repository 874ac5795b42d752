"""Tests of nfdi.sim.result (the Result record and its file format)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sim_testing import StepIndexController

from nfdi import Robot
from nfdi.errors import SerializationError, ShapeError
from nfdi.sim import Result, Scenario, simulate


@pytest.fixture(scope="module")
def result():
    arm = Robot.two_link()
    return simulate(arm, StepIndexController(2), Scenario(0.2, x0=(1.0, 1.0, -0.5, -2.0)))


def test_save_load_round_trip_is_equal(result, tmp_path):
    """A saved and loaded Result equals the original (arrays, diagnostics, metadata)."""
    path = result.save(tmp_path / "run.npz")
    again = Result.load(path)
    assert again == result
    assert again.diagnostics.keys() == {"k", "vec"}
    assert again.meta["scenario"]["duration"] == 0.2
    assert again.saturated.dtype == bool


def test_changed_result_is_not_equal(result, tmp_path):
    """Equality really compares the data: one changed entry breaks it."""
    q = result.q.copy()
    q[3, 1] += 1e-12
    other = Result(result.t, q, result.qd, result.q_d, result.qd_d, result.u, result.tau_dist,
                   result.saturated, result.step_time, result.diagnostics, result.meta)
    assert other != result


def test_arrays_are_read_only(result):
    """Result arrays cannot be modified in place."""
    with pytest.raises(ValueError):
        result.q[0, 0] = 0.0


def test_loading_a_foreign_npz_names_the_file(tmp_path):
    """An .npz without the Result header raises SerializationError naming the file."""
    path = tmp_path / "other.npz"
    np.savez(path, a=np.zeros(3))
    with pytest.raises(SerializationError, match="other.npz"):
        Result.load(path)


def test_loading_text_or_missing_files_raises(tmp_path):
    """A text file or a missing path raises SerializationError naming it."""
    path = tmp_path / "notes.txt"
    path.write_text("hello")
    with pytest.raises(SerializationError, match="notes.txt"):
        Result.load(path)
    with pytest.raises(SerializationError, match="absent.npz"):
        Result.load(tmp_path / "absent.npz")


def test_newer_schema_and_incomplete_files_are_refused(result, tmp_path):
    """A header with a newer schema version, or a missing array, raises SerializationError."""
    path = result.save(tmp_path / "run.npz")
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    header = json.loads(str(arrays["__header__"]))
    header["schema_version"] = 99
    newer = dict(arrays, __header__=np.array(json.dumps(header)))
    np.savez(tmp_path / "newer.npz", **newer)
    with pytest.raises(SerializationError, match="schema version 99"):
        Result.load(tmp_path / "newer.npz")
    partial = {k: v for k, v in arrays.items() if k != "u"}
    np.savez(tmp_path / "partial.npz", **partial)
    with pytest.raises(SerializationError, match="missing"):
        Result.load(tmp_path / "partial.npz")


def test_inconsistent_shapes_raise_shape_error(result):
    """A Result whose u does not have K rows raises ShapeError naming the field."""
    with pytest.raises(ShapeError, match="Result.u"):
        Result(result.t, result.q, result.qd, result.q_d, result.qd_d, result.u[:-1],
               result.tau_dist, result.saturated, result.step_time)


def test_non_json_metadata_is_refused(result):
    """Metadata that is not JSON-serialisable raises SerializationError."""
    with pytest.raises(SerializationError, match="meta"):
        Result(result.t, result.q, result.qd, result.q_d, result.qd_d, result.u,
               result.tau_dist, result.saturated, result.step_time, meta={"x": object()})
