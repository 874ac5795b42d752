"""The C++ step is the Python DNF law: replay and closed-loop parity (nfdi.deploy.parity).

The suite runs the paper arm's five seeds and one seed per suite arm and scenario;
``python benchmarks/cpp_parity.py`` runs the whole matrix (two_link experiment 1, 20 s;
ur5 and panda nominal, initial-error, encoder and latency-2ms, 10 s; seeds 0–4).
"""

from __future__ import annotations

import pytest

from nfdi.deploy import CppDNFController
from nfdi.deploy.parity import (
    closed_loop_parity,
    loop_effort_limit,
    parity_run,
    record_run,
    replay_parity,
)

pytestmark = [pytest.mark.roundoff,  # two implementations of one law, compared near round-off
              pytest.mark.filterwarnings("ignore::nfdi.errors.StateBoxWarning")]  # raw starts


def _twin(cpp_build, arm, scenario, controller, tmp_path):
    return CppDNFController.from_controller(controller, tmp_path / "dnf",
                                            library=cpp_build.library,
                                            effort_limit=loop_effort_limit(arm.robot, scenario))


def _replay(cpp_build, make, tmp_path, shared_torque=False):
    arm, scenario, controller, plant = make()
    run = record_run(controller, plant, scenario)
    _, _, python, _ = make()
    parity = replay_parity(python, _twin(cpp_build, arm, scenario, python, tmp_path), run,
                           shared_torque=shared_torque)
    print(parity.summary(), parity.near_switch)
    assert parity.replay_exact  # the replayed Python DNF gave the recorded torques
    assert parity.ok, parity.summary()
    return parity


@pytest.mark.parametrize("seed", range(5))
def test_replay_parity_on_the_paper_experiment(cpp_build, tmp_path, seed):
    """Experiment 1, 20 s: per step |Δu| ≤ 1e-10 max|u|, |ΔŴ| ≤ 1e-10 max|Ŵ|,
    |Δx̂| ≤ 1e-12 (1 + |x̂|), the sector-hit flags identical."""
    parity = _replay(cpp_build, lambda: parity_run("two_link", "paper", seed, 20.0), tmp_path)
    assert parity.steps == 1000
    assert parity.counts["sector_hit"] > 0  # the VSC switched


@pytest.mark.parametrize("arm", ["ur5", "panda"])
@pytest.mark.parametrize("scenario", ["nominal", "initial-error"])
def test_replay_parity_on_the_suite_arms(cpp_build, tmp_path, arm, scenario):
    """The suite's runs, 10 s, seed 0; the raw start's clipped steps exercise notify_applied
    (anti-windup and the realignment of the DNF state)."""
    parity = _replay(cpp_build, lambda: parity_run(arm, scenario, 0, 10.0), tmp_path)
    if scenario == "initial-error":
        assert parity.counts["saturated"] > 0
        assert parity.counts["realigned"] > 0


@pytest.mark.parametrize("arm", ["ur5", "panda"])
def test_replay_parity_with_the_velocity_estimate(cpp_build, tmp_path, arm):
    """The suite's encoder run (2¹⁶ counts/rev, velocity by difference), 10 s, seed 0: the DNF
    runs its velocity estimate on the robot of its physical priors, the C library its port
    (fed the measurement): the same bounds, and q̌̇ within the x̂ bound."""
    parity = _replay(cpp_build, lambda: parity_run(arm, "encoder", 0, 10.0), tmp_path)
    assert 0.0 < parity.dv_estimate <= 1e-12  # compared (0: not compared), within the bound


@pytest.mark.parametrize("scenario", ["latency-2ms", "latency-5ms"])
def test_replay_parity_with_the_latency_predictor(cpp_build, tmp_path, scenario):
    """``dnf+pred`` on the suite's latency runs of ur5 (δ = 5 ms; the measurement 2 ms old:
    L = ρ, one partial period; 5 ms: L = δ, one whole period), 3 s, seed 0: the DNF runs its
    latency predictor on the robot of its physical priors, the C library its port (fed the
    delayed measurement and the applied torques, the same torque history told both:
    ``shared_torque``, nfdi.deploy.parity): the same bounds, and the predicted state x̌
    handed to the law within the x̂ bound, 1e-12 (1 + |x̌|) (here bit for bit: the same
    Pinocchio ABA on the same inputs)."""
    def make():
        return parity_run("ur5", scenario, 0, 3.0, "dnf+pred")

    assert type(make()[2]).__name__ == "Predicting"  # x̌ is compared (inf: the library has none)
    parity = _replay(cpp_build, make, tmp_path, shared_torque=True)
    assert parity.dx_predicted <= 1e-12


def test_replay_parity_with_the_predictor_on_its_own_torques(cpp_build, tmp_path):
    """latency-2ms (L = ρ < δ, 3 s): each predictor on its own torques (the recorded ones for
    Python, the C++ command's for the library) stays within the bounds too."""
    parity = _replay(cpp_build, lambda: parity_run("ur5", "latency-2ms", 0, 3.0, "dnf+pred"),
                     tmp_path)
    assert 0.0 < parity.dx_predicted <= 1e-12


def _encoder_with_latency():
    """ur5's encoder run (2¹⁶ counts/rev, velocity by difference) measured 7 ms late (δ = 5 ms:
    L = δ + 2 ms), 3 s, seed 0: ``dnf+pred`` runs the velocity estimate (its torques aligned
    to L) in front of the latency predictor in front of the DNF."""
    arm, scenario, _, plant = parity_run("ur5", "encoder", 0, 3.0)
    scenario = scenario.replace(measurement_latency=0.007)
    return arm, scenario, arm.controller("dnf+pred", seed=0, scenario=scenario), plant


def test_replay_parity_with_the_estimate_and_the_predictor(cpp_build, tmp_path):
    """The estimate aligned to the latency (the torque held over the period its measurement
    closes, blended over ρ) and the predictor, both in C++: the same bounds, q̌̇ and x̌ within
    the x̂ bound (the torque history shared, as above; both bit for bit here). The realigned
    steps after the 2 clips run inside the compared region."""
    from nfdi.control.velocity_estimate import VelocityEstimating

    controller = _encoder_with_latency()[2]
    assert type(controller) is VelocityEstimating and controller.latency == 0.007
    assert type(controller.inner).__name__ == "Predicting"
    parity = _replay(cpp_build, _encoder_with_latency, tmp_path, shared_torque=True)
    assert parity.dv_estimate <= 1e-12 and parity.dx_predicted <= 1e-12
    assert parity.counts["saturated"] > 0


@pytest.mark.parametrize(("arm", "scenario"), [("two_link", "paper"), ("ur5", "initial-error"),
                                               ("panda", "initial-error"), ("ur5", "encoder"),
                                               ("ur5", "latency-5ms")])
def test_closed_loop_parity(cpp_build, tmp_path, arm, scenario):
    """The C++ step in nfdi's loop: max|Δq| ≤ max(1e-9 rad, 10 × the Python loop's own drift
    from x(0) + 1e-13 on joint 1); with the encoder, up to the first step whose quantized
    measurement differs between the loops (nfdi.deploy.parity); on the latency run
    ``dnf+pred``, each predictor on its own torques (the plant answers them)."""
    name = "dnf+pred" if scenario.startswith("latency") else "dnf"

    def make():
        return parity_run(arm, scenario, 0, 20.0 if arm == "two_link" else 10.0, name)

    arm_setup, sc, python, plant = make()
    cpp = _twin(cpp_build, arm_setup, sc, python, tmp_path)
    parity = closed_loop_parity(python, cpp, plant, sc)
    print(f"{arm} {scenario}: |Δq| {parity.dq:.2e}, drift {parity.drift:.2e}, first "
          f"differing measurement {parity.first_difference}, |Δq| up to it "
          f"{parity.dq_before}, round-off drift {parity.torque_drift:.2e}")
    assert parity.ok, parity
