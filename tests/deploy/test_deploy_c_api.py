"""The C interface of nfdi's C++ DNF library (include/nfdi/dnf.h): what it refuses, and how."""

from __future__ import annotations

import ctypes
import json
import shutil

import numpy as np
import pytest

from nfdi.control.dnf import LAW_VERSION
from nfdi.deploy import CppDNFController, write_data_directory
from nfdi.deploy.library import load_library
from nfdi.errors import (
    ConfigError,
    ModelMismatchError,
    NonFiniteStateError,
    SerializationError,
    ShapeError,
)


@pytest.fixture(scope="module")
def paper_dnf():
    """The paper arm's DNF (experiment 1's controller, seed 0)."""
    from nfdi.study.setup import ArmSetup

    return ArmSetup.paper().controller("dnf", seed=0)


@pytest.fixture(scope="module")
def data_dir(paper_dnf, tmp_path_factory):
    return write_data_directory(paper_dnf, tmp_path_factory.mktemp("dnf"))


def _edited(data_dir, tmp_path, edit):
    """A copy of the data directory with dnf.json changed by ``edit(doc)``."""
    out = tmp_path / "edited"
    shutil.copytree(data_dir, out)
    doc = json.loads((out / "dnf.json").read_text())
    edit(doc)
    (out / "dnf.json").write_text(json.dumps(doc))
    return out


def test_the_library_implements_the_python_law_version(cpp_build, data_dir):
    """nfdi_dnf_law_version() is nfdi.control.dnf.LAW_VERSION: a Python law change without
    the C++ one fails here (and the library refuses the new files, below)."""
    cpp = CppDNFController(data_dir, library=cpp_build.library)
    assert cpp.law_version == LAW_VERSION
    assert (cpp.n, cpp.delta) == (2, 0.02)


def _set(path, value):
    def edit(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return edit


@pytest.mark.parametrize(("edit", "error", "message"), [
    (_set(["law_version"], LAW_VERSION + 1), ModelMismatchError,
     f"DNF law version {LAW_VERSION + 1}"),
    (_set(["format_version"], 99), ConfigError, "format_version 99"),
    (_set(["gains", "latency_steps"], 1), ConfigError, "DNFGains.latency_steps"),
    (_set(["gains", "after_clip"], "reset"), ConfigError, "DNFGains.after_clip = 'reset'"),
    (_set(["velocity_estimate"], {"bandwidth": 100.0}), SerializationError,
     'velocity_estimate has no field "kind"'),
    (_set(["predictor"], {"latency": 1}), ConfigError, "predictor = .*latency predictor"),
    (_set(["model", "premises"], {"kind": "callables"}), ConfigError,
     "premise kind this library implements"),
    (_set(["robot", "fingerprint"], "0123456789abcdef"), ModelMismatchError,
     "not 0123456789abcdef"),
    (_set(["priors", "b", "shape"], [32, 3]), SerializationError,
     r"priors.b has shape \(32, 3\); the model needs \(32, 2\)"),
    (_set(["resolved", "lam"], [1.0]), SerializationError, "resolved.lam has 1 entries"),
])
def test_create_refuses_a_bad_data_file_by_name(cpp_build, data_dir, tmp_path, edit, error,
                                                message):
    """nfdi_dnf_create names the field (and its value) it cannot take."""
    with pytest.raises(error, match=message):
        CppDNFController(_edited(data_dir, tmp_path, edit), library=cpp_build.library)


def test_create_refuses_an_edited_urdf_and_a_missing_file(cpp_build, data_dir, tmp_path):
    """The URDF's SHA-256 is checked (an edited file), a missing file is named."""
    out = tmp_path / "urdf"
    shutil.copytree(data_dir, out)
    urdf = out / "robot.urdf"
    urdf.write_text(urdf.read_text().replace('value="6.25"', 'value="7.25"'))
    with pytest.raises(ModelMismatchError, match="is not the URDF text nfdi wrote"):
        CppDNFController(out, library=cpp_build.library)
    with pytest.raises(SerializationError, match="cannot open the data file"):
        CppDNFController(tmp_path / "nowhere", library=cpp_build.library)


def test_create_refuses_a_urdf_of_another_robot_by_its_fingerprint(cpp_build, data_dir,
                                                                   tmp_path):
    """Another robot's URDF with a matching SHA-256 (the file rewritten consistently) still
    builds an arm whose recomputed fingerprint differs."""
    out = tmp_path / "other"
    shutil.copytree(data_dir, out)
    urdf = (out / "robot.urdf").read_text().replace('value="6.25"', 'value="7.25"')
    (out / "robot.urdf").write_text(urdf)
    import hashlib

    doc = json.loads((out / "dnf.json").read_text())
    doc["robot"]["urdf_sha256"] = hashlib.sha256(urdf.encode()).hexdigest()
    (out / "dnf.json").write_text(json.dumps(doc))
    assert 'value="7.25"' in urdf
    with pytest.raises(ModelMismatchError, match="builds robot 'two_link' with fingerprint"):
        CppDNFController(out, library=cpp_build.library)


def test_bad_step_inputs_are_refused_and_leave_the_state(cpp_build, data_dir):
    """NaN, inf, 1e308 and wrong lengths: an error naming the entry, x̂ and Ŵ unchanged; the
    same step then runs (as the Python step)."""
    cpp = CppDNFController(data_dir, library=cpp_build.library)
    x = np.array([1.0, 1.0, -0.5, -2.0])
    xd = np.array([0.0, 1.0, 1.5, 0.0])
    cpp.reset(x, xd)
    cpp.step(0, x, xd, xd)
    before = (cpp.dnf_state, cpp.weights, cpp.status().steps)
    for bad, message in [((1, np.nan), r"x\[1\] = nan"), ((2, np.inf), r"x\[2\] = inf"),
                         ((3, 1e308), "so large"), ((0, -np.inf), r"x\[0\] = -inf")]:
        y = x.copy()
        y[bad[0]] = bad[1]
        with pytest.raises(NonFiniteStateError, match=message):
            cpp.step(1, y, xd, xd)
    with pytest.raises(ShapeError, match="x has length 3; the state"):
        cpp.step(1, x[:3], xd, xd)
    with pytest.raises(ShapeError, match="xd_k1 has length 5"):
        cpp.step(1, x, xd, np.zeros(5))
    with pytest.raises(ShapeError, match="u has length 1"):
        cpp.notify_applied(np.zeros(1))
    after = (cpp.dnf_state, cpp.weights, cpp.status().steps)
    assert np.array_equal(before[0], after[0]) and np.array_equal(before[1], after[1])
    assert before[2] == after[2] == 1
    assert np.isfinite(cpp.step(1, x, xd, xd)).all()


def test_null_pointers_are_refused(cpp_build, data_dir):
    """A NULL instance or array is an error code, never a crash."""
    lib = load_library(cpp_build.library)
    assert lib.nfdi_dnf_step(None, 0, None, 4, None, 4, None, 4, None, 2) == -1
    handle = ctypes.c_void_p()
    why = ctypes.create_string_buffer(256)
    assert lib.nfdi_dnf_create(str(data_dir).encode(), ctypes.byref(handle), why, 256) == 0
    x = (ctypes.c_double * 4)()
    u = (ctypes.c_double * 2)()
    assert lib.nfdi_dnf_step(handle, 0, None, 4, x, 4, x, 4, u, 2) == -1
    assert b"x is NULL" in lib.nfdi_dnf_last_error(handle)
    lib.nfdi_dnf_destroy(handle)
    assert lib.nfdi_dnf_create(None, ctypes.byref(handle), why, 256) == -1
    assert handle.value is None
