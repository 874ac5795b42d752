"""``nfdi deploy`` (nfdi.deploy.project): the project's refusals, its MuJoCo model, the soft
start offered by the library, and the example closed loop against MuJoCo's C API beside
nfdi's Python loop on MuJoCo (nfdi.deploy.example_run)."""

from __future__ import annotations

import ctypes
import json
import os

import numpy as np
import pytest

from nfdi.cli import main
from nfdi.errors import ConfigError, ModelMismatchError

pytestmark = pytest.mark.filterwarnings("ignore::nfdi.errors.StateBoxWarning")


@pytest.fixture(scope="module")
def ur5_arm():
    """UR5 with an unpolished extraction (seconds): the parity is of one controller in two
    loops, whatever its model."""
    from nfdi.study.setup import ArmSetup

    return ArmSetup("ur5", polish=False, samples=512)


@pytest.mark.parametrize(("argv", "message"), [
    (["--controller", "dnf+pred"], "controller 'dnf+pred' is the DNF told the loop's "
                                   "measurement latency: give it (--latency L"),
    (["--controller", "ct-perturbed+pred", "--latency", "0.002"],
     "controller 'ct-perturbed+pred': the C++ library implements the DNF law only"),
    (["--controller", "pd-g"], "controller 'pd-g': the C++ library implements the DNF law only"),
])
def test_deploy_refuses_what_the_library_does_not_implement(tmp_path, capsys, argv, message):
    """One line naming the choice, exit code 2, nothing written."""
    code = main(["deploy", "ur5", "--out", str(tmp_path / "d"), *argv])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "d").exists()


def test_dnf_behind_its_velocity_estimate_is_deployable(ur5_arm):
    """``dnf+obs`` (the DNF behind its velocity estimate, theory.md §9.9) is deployable: its
    data file carries the observer on the robot of the DNF's physical priors."""
    from nfdi.deploy.data_file import data_document
    from nfdi.deploy.project import check_controller_name

    check_controller_name("dnf+obs")
    ctrl = ur5_arm.controller("dnf+obs", seed=0, scenario=ur5_arm.scenario(1.0))
    doc, _ = data_document(ctrl)
    model = doc["velocity_estimate"]["model"]
    assert model["kind"] == "RobotModel"
    assert model["fingerprint"] != doc["robot"]["fingerprint"]  # the perturbed robot


def test_dnf_behind_its_latency_predictor_is_deployable(ur5_arm):
    """``dnf+pred`` told the loop's latency (theory.md §9.10) is deployable: its data file
    carries the told L and the predictor on the robot of the DNF's physical priors."""
    from nfdi.deploy.data_file import data_document
    from nfdi.deploy.project import check_controller_name, deploy_scenario

    check_controller_name("dnf+pred", 0.002)
    scenario = deploy_scenario(ur5_arm, 1.0, 0.002)
    doc, _ = data_document(ur5_arm.controller("dnf+pred", seed=0, scenario=scenario))
    pr = doc["predictor"]
    assert pr["latency"] == 0.002 and pr["model"]["kind"] == "RobotModel"
    assert pr["model"]["fingerprint"] != doc["robot"]["fingerprint"]  # the perturbed robot


def test_deploy_refuses_a_non_empty_out_unless_forced(tmp_path, capsys):
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "mine.txt").write_text("keep")
    assert main(["deploy", "ur5", "--out", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "exists and is not empty" in err and "--force" in err
    (tmp_path / "f").write_text("")
    assert main(["deploy", "ur5", "--out", str(tmp_path / "f")]) == 2
    assert "is a file" in capsys.readouterr().err
    assert (tmp_path / "d" / "mine.txt").read_text() == "keep"


def test_the_example_model_is_nfdis_mujoco_plant(ur5):
    """MuJoCo compiles the project's model file to the Python plant's model, bit for bit; a
    changed inertia is refused."""
    from nfdi.deploy.project import _check_model, mujoco_model_text

    text = mujoco_model_text(ur5, 0.001)
    _check_model(ur5, text)
    assert '<mass value="8.393"' in text  # the upper arm
    with pytest.raises(ModelMismatchError, match="body_mass"):
        _check_model(ur5, text.replace('<mass value="8.393"', '<mass value="8.3930001"'))


def test_the_librarys_soft_start_is_the_loops(cpp_build):
    """nfdi_soft_start_blend against nfdi.sim.soft_start.SoftStart at round-off (the same
    arithmetic; |Δ| ≤ 4e-16 (1 + |x_r|)), unchanged at and after T_s."""
    from nfdi.deploy.library import load_library
    from nfdi.sim.soft_start import SoftStart

    lib = load_library(cpp_build.library)
    blend = lib.nfdi_soft_start_blend
    D = ctypes.POINTER(ctypes.c_double)
    blend.restype, blend.argtypes = ctypes.c_int, [ctypes.c_double, D, D, ctypes.c_size_t,
                                                    ctypes.c_double, D]
    rng = np.random.default_rng(0)
    y0, xd0 = rng.normal(size=6), rng.normal(size=6)
    soft = SoftStart(0.5, y0, xd0)
    for t in (0.0, 0.005, 0.123, 0.3, 0.495, 0.5, 0.7):
        xd = rng.normal(size=6)
        want, _, _ = soft.blend(t, t, xd.copy(), xd.copy(), None)
        got = xd.copy()
        assert blend(0.5, y0.ctypes.data_as(D), xd0.ctypes.data_as(D), 6, t,
                     got.ctypes.data_as(D)) == 0
        assert np.all(np.abs(got - want) <= 4e-16 * (1 + np.abs(want))), (t, got - want)
        if t >= 0.5:
            assert np.array_equal(got, xd)
    assert blend(-1.0, y0.ctypes.data_as(D), xd0.ctypes.data_as(D), 6, 0.0,
                 got.ctypes.data_as(D)) == -3  # NFDI_E_NONFINITE


@pytest.mark.roundoff  # the C++ law and MuJoCo's C loop against the Python ones
def test_the_example_tracks_as_the_python_loop_on_mujoco(cpp_build, ur5_arm, tmp_path):
    """The example (the cached build's nfdi_dnf_mujoco_loop) on the project ur5_arm.deploy
    writes: max|Δq| against nfdi's Python loop on MuJoCo ≤ max(1e-9 rad, 10 × the Python
    loop's drift from x(0) + 1e-13 on joint 1), over the soft start and after it."""
    from nfdi.deploy.build import EXAMPLE
    from nfdi.deploy.example_run import example_parity, tracking_errors

    if EXAMPLE not in cpp_build.programs:
        why = "mujoco (include/mujoco/mujoco.h, libmujoco.so.<version>) is not installed"
        if os.environ.get("NFDI_REQUIRE_CPP", "") not in ("", "0"):
            pytest.fail(f"NFDI_REQUIRE_CPP is set but the example was not built: {why}")
        pytest.skip(why)
    project = ur5_arm.deploy(tmp_path / "d", seed=0, duration=1.5)
    with pytest.raises(ConfigError, match="exists and is not empty"):
        ur5_arm.deploy(project, seed=0, duration=1.5)
    (project / "mine.txt").write_text("kept")
    ur5_arm.deploy(project, seed=0, duration=1.5, force=True)  # the project's files replaced
    assert (project / "mine.txt").read_text() == "kept"
    record = json.loads((project / "nfdi-deploy.json").read_text())
    assert record["written_with"]["pinocchio"] and record["delta"] == ur5_arm.delta
    parity = example_parity(cpp_build.programs[EXAMPLE], ur5_arm, project, duration=1.5, seed=0)
    print(f"|Δq| {parity.dq:.2e}, drift {parity.drift:.2e}")
    assert parity.python.meta["status"] == "completed"
    assert parity.ok, (parity.dq, parity.drift)
    errors = tracking_errors(parity.python.q, parity.python.q_d, parity.python.t, 0.5)
    out = parity.example.output
    assert "tracking error" in out and "nfdi_dnf_step time" in out
    assert f"{errors['max_after'][0]:.4e}" in out  # the printed errors are the Python loop's


@pytest.mark.roundoff
@pytest.mark.parametrize("latency", [0.004, 0.007])  # L = ρ < δ = 5 ms; L = δ + 2 ms
def test_the_example_with_the_latency_predictor_tracks_as_the_python_loop(
        cpp_build, ur5_arm, tmp_path, latency):
    """``nfdi deploy --controller dnf+pred --latency L``: the example's loop hands the library
    the measurement L old (loop.cfg's latency; sampled inside a period for L not a multiple of
    δ), the library predicts; max|Δq| against nfdi's Python loop of dnf+pred on MuJoCo with
    the same latency ≤ max(1e-9 rad, 10 × its own drift from x(0) + 1e-13), as above."""
    from nfdi.deploy.build import EXAMPLE
    from nfdi.deploy.example_run import example_parity

    if EXAMPLE not in cpp_build.programs:
        pytest.skip("mujoco is not installed")
    project = ur5_arm.deploy(tmp_path / "p", controller="dnf+pred", seed=0, duration=1.0,
                             latency=latency)
    assert f"latency {latency!r}" in (project / "example" / "loop.cfg").read_text()
    assert json.loads((project / "data" / "dnf.json").read_text())["predictor"]["latency"] == \
        latency
    parity = example_parity(cpp_build.programs[EXAMPLE], ur5_arm, project, duration=1.0, seed=0)
    print(f"L {latency}: |Δq| {parity.dq:.2e}, drift {parity.drift:.2e}")
    assert parity.python.meta["status"] == "completed"
    assert parity.ok, (parity.dq, parity.drift)
