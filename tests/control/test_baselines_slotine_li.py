"""Tests of the Slotine–Li adaptive baseline."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.control.baselines import SlotineLiController
from nfdi.errors import ShapeError
from nfdi.sim import Scenario, SinusoidReference, paper_experiment, simulate


def test_exact_prior_model_term_is_inverse_dynamics(two_link):
    """With π̂ exact, Y_SL π̂ = D q̈_r + C q̇_r + g, and on the reference τ = rnea(q_d, q̇_d, q̈_d)."""
    c = SlotineLiController(two_link, 0.02, two_link.inertial_parameters(), gamma=0.0)
    xd = np.array([0.2, -0.4, 0.7, 1.1])
    qdd = np.array([0.3, -0.9])
    u = c.step(0, xd, xd, xd, qdd)
    np.testing.assert_allclose(u, two_link.inverse_dynamics(xd[:2], xd[2:], qdd), atol=1e-9)


def test_adaptation_descends_along_s(two_link):
    """One update changes π̂ by −δ Γ Y_SLᵀ s, lowering the model torque along s."""
    c = SlotineLiController.with_perturbed_prior(two_link, 0.02, 0, gamma=0.01)
    x = np.array([0.4, -0.3, 0.8, -1.1])
    xd = np.array([0.6, -0.1, 0.5, -0.4])
    u0 = c.step(0, x, xd, xd, np.zeros(2))
    u1 = c.step(1, x, xd, xd, np.zeros(2))
    s = c.diagnostics()["s"]
    assert (u1 - u0) @ s < 0


@pytest.mark.parametrize("exp", [1, 2])
def test_slotine_li_stable_on_paper_start(two_link, exp):
    """Slotine–Li at 20 ms converges from the paper's start (6 s, perturbed prior)."""
    sc = paper_experiment(exp).replace(duration=6.0, disturbances=())
    res = simulate(two_link, SlotineLiController.with_perturbed_prior(two_link, 0.02, 1), sc,
                   progress=False)
    err = np.abs(res.q - res.q_d)
    assert err[-50:].max() < 0.3 * err[:5].max()


def test_slotine_li_tracks_ur5(ur5):
    """On UR5 (perturbed prior, δ = 2 ms) the error stays bounded and decreases over 3 s."""
    n = ur5.n
    q0 = np.array([0.0, -1.2, 1.2, -1.5, -1.5, 0.0])
    ref = SinusoidReference(np.full(n, 0.2), np.linspace(0.8, 1.5, n), offsets=q0)
    x0 = tuple(np.concatenate([q0 + 0.1, np.zeros(n)]))
    sc = Scenario(duration=3.0, delta=0.002, plant_step=0.001, x0=x0, reference=ref,
                  saturate=False)
    kd = 100.0 * np.diag(ur5.inertia(q0))  # K_D,l = ω D_ll(q0), ω = 100 rad/s (ω δ = 0.2)
    ctrl = SlotineLiController.with_perturbed_prior(ur5, 0.002, 2, lam=10.0, kd=kd, gamma=0.1)
    res = simulate(ur5, ctrl, sc, progress=False)
    err = np.linalg.norm(res.q - res.q_d, axis=1)
    assert np.all(np.isfinite(err)) and err.max() < 0.5
    assert err[-250:].max() < 0.3 * err[0]
    assert err[750:1000].mean() > err[-250:].mean()


def test_slotine_li_rejects_bad_prior(two_link):
    """A π̂(0) of the wrong size raises ShapeError naming pi0."""
    with pytest.raises(ShapeError, match="pi0"):
        SlotineLiController(two_link, 0.02, np.zeros(7))
