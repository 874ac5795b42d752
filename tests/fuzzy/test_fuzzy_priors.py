"""Tests of nfdi.fuzzy.priors: rule and physical priors, indefiniteness."""

from __future__ import annotations

import numpy as np

from nfdi.fuzzy import indefinite_fraction


def test_physical_priors_two_link_equal_perturbed_robot(two_link_model):
    """Two-link physical priors blend to the perturbed robot's own M, A, b (oracle)."""
    model = two_link_model
    priors = model.physical_priors(0.5, seed=7)
    plant = model.robot.perturbed(0.5, 7)
    assert priors.meta["kind"] == "physical"
    assert max(priors.meta["fit_residual"].values()) < 1e-12
    np.testing.assert_array_equal(priors.lower, model.rules.lower)
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.uniform(model.box.lower, model.box.upper)
        q, v = x[:2], x[2:]
        M, A, b = priors.blend(x)
        Mt = plant.inertia(q) / model.delta
        np.testing.assert_allclose(M, Mt, rtol=1e-9)
        np.testing.assert_allclose(A[:, 2:], Mt - plant.coriolis(q, v), rtol=1e-9, atol=1e-7)
        np.testing.assert_allclose(b, -plant.gravity(q), rtol=1e-9, atol=1e-7)


def test_physical_priors_are_seeded_and_differ_from_truth(two_link_model):
    """Same seed, same priors; the priors are not the true consequents."""
    a = two_link_model.physical_priors(0.5, seed=1)
    b = two_link_model.physical_priors(0.5, seed=1)
    np.testing.assert_array_equal(a.M, b.M)
    assert np.abs(a.M - two_link_model.rules.M).max() > 1.0


def test_physical_priors_panda_report_residual(panda_model):
    """On Panda the fit residual is reported honestly (finite, ≥ 0), per group."""
    priors = panda_model.physical_priors(0.5, seed=0, samples=1024)
    res = priors.meta["fit_residual"]
    assert set(res) == {"D", "C", "g"}
    assert all(np.isfinite(v) and v >= 0 for v in res.values())
    assert priors.n_rules == panda_model.n_rules


def test_indefinite_fraction(two_link_model, panda_model):
    """Exact priors are never indefinite; rule priors give a fraction in [0, 1]."""
    assert indefinite_fraction(two_link_model, two_link_model.exact_priors(), 500) == 0.0
    assert indefinite_fraction(panda_model, panda_model.exact_priors(), 300) == 0.0
    f = indefinite_fraction(panda_model, panda_model.rule_priors(0.5, 0), 300)
    assert 0.0 <= f <= 1.0
