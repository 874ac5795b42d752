"""The one-step inversion's margin check (nfdi.study.delay_margin)."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.study.delay_margin import margin_rows, one_step_margin, transition_matrix


def _simulate(lam, r, delta, gamma, delay, steps=400):
    """The double integrator with the design's acceleration on a d-period-old measurement,
    iterated as written (the oracle of transition_matrix)."""
    kv, kp = (1 - r + lam * delta) / delta, (1 - r) * lam / delta
    q, v = [1.0] * (delay + 1), [0.0] * (delay + 1)  # history, oldest first
    for _ in range(steps):
        a = -gamma * (kv * v[0] + kp * q[0])
        qn, vn = q[-1] + delta * v[-1] + 0.5 * delta**2 * a, v[-1] + delta * a
        q, v = [*q[1:], qn], [*v[1:], vn]
    return np.hypot(q[-1], v[-1] * delta)


@pytest.mark.parametrize("delay", [0, 1, 2])
def test_transition_matrix_is_the_written_loop(delay):
    """One step of the matrix equals one step of the loop as written, for any state."""
    lam, r, delta, gamma = 40.0, 0.7, 0.005, 1.3
    A = transition_matrix(lam, r, delta, gamma=gamma, delay=delay)
    z = np.random.default_rng(delay).standard_normal(2 + 2 * delay)
    kv, kp = (1 - r + lam * delta) / delta, (1 - r) * lam / delta
    qd, vd = z[2 * delay], z[2 * delay + 1]  # x(k − d)
    a = -gamma * (kv * vd + kp * qd)
    expected = np.concatenate([[z[0] + delta * z[1] + 0.5 * delta**2 * a, z[1] + delta * a],
                               z[: 2 * delay]])
    np.testing.assert_allclose(A @ z, expected, rtol=1e-12)


def test_spectral_radius_tells_which_loops_grow():
    """ρ < 1 decays and ρ > 1 grows in the iterated loop: the former rule's r = 0.091 at
    Λδ = 0.2 is unstable with one period of delay, r = exp(−Λδ) is not."""
    delta, lam = 0.005, 40.0
    old, new = one_step_margin(lam, 0.091, delta), one_step_margin(lam, np.exp(-0.2), delta)
    assert old == pytest.approx(1.109, abs=1e-3) and new == pytest.approx(0.875, abs=1e-3)
    assert _simulate(lam, 0.091, delta, 1.0, 1) > 1e3 and _simulate(lam, np.exp(-0.2), delta,
                                                                     1.0, 1) < 1e-3
    assert one_step_margin(lam, np.exp(-0.2), delta, delay=0) < 1
    assert one_step_margin(2 * lam, np.exp(-0.4), delta, gamma=1.5) > 1  # Λδ = 0.4, γ = 1.5


def test_margin_rows_report_every_arm_controller_and_delta():
    """One row per (arm, controller, δ) with the radius for every inertia factor."""
    from nfdi.study.setup import ArmSetup

    rows = margin_rows([ArmSetup("two_link")], [0.01, 0.02], controllers=("dnf", "dct-exact"))
    assert [(r["controller"], r["delta"]) for r in rows] == [
        ("dnf", 0.01), ("dnf", 0.02), ("dct-exact", 0.01), ("dct-exact", 0.02)]
    assert all(set(r["rho_delay"]) == {"0.5", "1", "1.5"} and r["rho_ideal"] < 1 for r in rows)


@pytest.mark.parametrize("delay", [1, 2])
def test_the_predicted_loop_is_the_undelayed_one_with_an_exact_model(delay):
    """With the latency predictor and γ = 1 the spectral radius is the loop's without delay
    (the prediction is exact); at Λδ = 0.4 with γ = 1.5 the predictor keeps the loop stable
    (< 1) where the delayed measurement alone does not (> 1)."""
    from nfdi.study.delay_margin import one_step_margin

    delta = 0.005
    for lam_delta in (0.1, 0.2, 0.4):
        lam, r = lam_delta / delta, np.exp(-lam_delta)
        ideal = one_step_margin(lam, r, delta, delay=0)
        assert one_step_margin(lam, r, delta, delay=delay, predicted=True) == pytest.approx(
            ideal, rel=1e-6)
    lam, r = 0.4 / delta, np.exp(-0.4)
    assert one_step_margin(lam, r, delta, gamma=1.5, delay=delay, predicted=True) < 0.95
    assert one_step_margin(lam, r, delta, gamma=1.5, delay=delay) > 1.0
