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
    (_set(["predictor"], {"latency": 1}), SerializationError, 'predictor has no field "kind"'),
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


@pytest.fixture(scope="module")
def predictor_dir(paper_dnf, tmp_path_factory):
    """The paper DNF behind its latency predictor (L = 0.03 s = δ + 0.01 s) on a perturbed
    robot."""
    from nfdi.control.latency_predictor import LatencyPredictor, Predicting
    from nfdi.control.own_model import RobotModel

    model = RobotModel(paper_dnf.model.robot.perturbed(0.5, 3))
    ctrl = Predicting(paper_dnf, LatencyPredictor(model, 0.03, paper_dnf.delta))
    return write_data_directory(ctrl, tmp_path_factory.mktemp("pred"))


@pytest.mark.parametrize(("edit", "error", "message"), [
    (_set(["predictor", "periods"], 2), SerializationError,
     "predictor.periods = 2 is not the whole periods of the latency"),
    (_set(["predictor", "remainder"], 0.0), SerializationError,
     "predictor.remainder is not latency - periods"),
    (_set(["predictor", "latency"], -0.01), SerializationError,
     r"predictor.latency \(L\) must be ≥ 0"),
    (_set(["predictor", "latency"], "2ms"), SerializationError,
     "predictor.latency must be a number"),
    (_set(["predictor", "kind"], "smith predictor"), ConfigError,
     "predictor.kind = 'smith predictor'"),
    (_set(["predictor", "horizon"], "L"), ConfigError, "predictor.horizon = 'L'"),
    (_set(["predictor", "model", "kind"], "RuleModel"), ConfigError,
     "predictor.model.kind = 'RuleModel'"),
    (_set(["predictor", "model", "fingerprint"], "0123456789abcdef"), ModelMismatchError,
     "the latency predictor's robot .* not 0123456789abcdef"),
    (_set(["predictor", "model", "inertias", "shape"], [2, 12]), SerializationError,
     r"predictor.model.inertias has shape \(2, 12\)"),
])
def test_create_refuses_a_bad_predictor_field_by_name(cpp_build, predictor_dir, tmp_path, edit,
                                                      error, message):
    """A malformed predictor field is refused with an error naming it."""
    with pytest.raises(error, match=message):
        CppDNFController(_edited(predictor_dir, tmp_path, edit), library=cpp_build.library)


def test_the_predicted_state_read_out(cpp_build, data_dir, predictor_dir):
    """nfdi_dnf_predicted_state: x(0) after the reset, then x̌(k); unsupported (None) without
    a predictor."""
    cpp = CppDNFController(predictor_dir, library=cpp_build.library)
    x = np.array([1.0, 1.0, -0.5, -2.0])
    xd = np.array([0.0, 1.0, 1.5, 0.0])
    cpp.reset(x, xd)
    assert np.array_equal(cpp.predicted_state(), x)
    u = cpp.step(0, x, xd, xd)
    assert np.array_equal(cpp.predicted_state(), x)  # t_0 = 0: nothing applied yet
    cpp.notify_applied(u)
    cpp.step(1, x, xd, xd)
    assert not np.array_equal(cpp.predicted_state(), x)  # u(0) held over δ
    assert CppDNFController(data_dir, library=cpp_build.library).predicted_state() is None


def test_bad_inputs_leave_the_predictor_as_it_was(cpp_build, predictor_dir):
    """Two instances of the predictor's data stepped alike, one of them also given every bad
    input (NaN, 1e308, wrong lengths, a short applied torque): the next step's torque and x̌
    are the same bit for bit, so the refusals moved nothing (the torque history included)."""
    x = np.array([1.0, 1.0, -0.5, -2.0])
    xd = np.array([0.0, 1.0, 1.5, 0.0])
    twins = [CppDNFController(predictor_dir, library=cpp_build.library) for _ in range(2)]
    for cpp in twins:
        cpp.reset(x, xd)
        for k in range(3):
            cpp.notify_applied(np.clip(cpp.step(k, x + 0.01 * k, xd, xd), -50, 50))
    tried = twins[1]
    for entry, value in [(1, np.nan), (2, 1e308), (3, np.inf)]:
        y = x.copy()
        y[entry] = value
        with pytest.raises(NonFiniteStateError):
            tried.step(3, y, xd, xd)
    with pytest.raises(ShapeError):
        tried.step(3, x[:3], xd, xd)
    with pytest.raises(ShapeError, match="u has length 1"):
        tried.notify_applied(np.zeros(1))
    assert np.array_equal(twins[0].predicted_state(), tried.predicted_state())
    u = [cpp.step(3, x, xd, xd) for cpp in twins]
    assert np.array_equal(u[0], u[1])
    assert np.array_equal(twins[0].predicted_state(), tried.predicted_state())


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
