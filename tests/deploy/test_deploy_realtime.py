"""Real-time properties of the C++ step (nfdi/deploy/cpp/tools/rt_check.cpp, run on a recorded
closed-loop run): no allocation in reset, step and notify_applied (a counting allocator, and
Eigen's EIGEN_RUNTIME_NO_MALLOC guard in a second build), bad input refused with the state
unchanged, two instances in two threads equal to one alone, the caller's MXCSR restored; on
ur5 with an encoder the DNF runs its velocity estimate (theory.md §9.9), on ur5 with a 2-ms
measurement latency (δ = 5 ms: L = ρ) ``dnf+pred`` runs its latency predictor (§9.10), and on
the encoder 7 ms late both (L = δ + 2 ms), inside the counted region too."""

from __future__ import annotations

import json
import re
import subprocess

import pytest

from nfdi.deploy import write_data_directory
from nfdi.deploy.parity import loop_effort_limit, parity_run, record_run
from nfdi.deploy.replay import write_replay

pytestmark = pytest.mark.filterwarnings("ignore::nfdi.errors.StateBoxWarning")


@pytest.fixture(scope="module", params=["ur5-initial-error", "two_link-paper",
                                        "ur5-encoder", "ur5-latency-2ms", "ur5-encoder-7ms"])
def recorded(request, tmp_path_factory):
    """A data directory and a 1-s replay of its closed loop (ur5's raw start clips; with the
    encoder the data file carries the velocity estimate; told a latency, the predictor:
    2 ms = ρ < δ, and on the encoder 7 ms = δ + 2 ms, the estimate's torques aligned to it)."""
    name = "dnf+pred" if request.param.endswith("ms") else "dnf"
    if request.param == "ur5-encoder-7ms":
        arm, scenario, _, plant = parity_run("ur5", "encoder", 0, 1.0)
        scenario = scenario.replace(measurement_latency=0.007)
        controller = arm.controller(name, seed=0, scenario=scenario)
    else:
        arm, scenario, controller, plant = parity_run(*request.param.split("-", 1), 0, 1.0,
                                                      name)
    run = record_run(controller, plant, scenario)
    out = tmp_path_factory.mktemp(request.param)
    fresh = arm.controller(name, seed=0, scenario=scenario)
    write_data_directory(fresh, out, effort_limit=loop_effort_limit(arm.robot, scenario))
    write_replay(run.replay, out / "replay.bin")
    if "encoder" in request.param:
        assert json.loads((out / "dnf.json").read_text())["velocity_estimate"] is not None
    if name == "dnf+pred":
        told = json.loads((out / "dnf.json").read_text())["predictor"]["latency"]
        assert told == scenario.measurement_latency > 0
    return request.param, out, int(run.saturated.sum())


@pytest.mark.parametrize("program", ["nfdi_dnf_rt_check", "nfdi_dnf_rt_check_guarded"])
def test_realtime_checks(cpp_build, recorded, program):
    """Every check of rt_check passes; 0 allocations counted over 2 × the run's steps."""
    name, out, clipped = recorded
    proc = subprocess.run([str(cpp_build.programs[program]), str(out), str(out / "replay.bin")],
                          capture_output=True, text=True, timeout=120)
    print(proc.stdout, proc.stderr)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "result: ok" in proc.stdout
    assert re.search(r"^allocations: 0$", proc.stdout, re.M)
    assert "FAILED" not in proc.stdout
    probes = re.search(r"nfdi_dnf_create (\d+) allocations", proc.stdout)
    assert probes and int(probes.group(1)) > 0  # the counter counts the library's allocations
    assert len(re.findall(r"^bad input .*, state unchanged: \S", proc.stdout, re.M)) == 9
    realigned = int(re.search(r"realigned after (\d+) of them", proc.stdout).group(1))
    if name == "ur5-initial-error":
        assert clipped > 0 and realigned > 0  # the realignment ran inside the counted region
    if program.endswith("guarded"):
        assert re.search(r"^eigen asserts: 0 ", proc.stdout, re.M)
