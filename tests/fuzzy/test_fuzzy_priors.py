"""Tests of nfdi.fuzzy.priors: rule and physical priors, indefiniteness."""

from __future__ import annotations

import numpy as np
import pytest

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
    """Panda: each group's reported fit residual is the least-squares one, recomputed here
    state by state from the perturbed robot's D, C, g (checked API) over the nominal premises,
    and it is below the residual of the nominal model's own affine maps (a feasible fit)."""
    model = panda_model
    priors = model.physical_priors(0.5, seed=0, samples=1024)
    res = priors.meta["fit_residual"]
    assert set(res) == {"D", "C", "g"} and priors.n_rules == model.n_rules
    plant, n = model.robot.perturbed(0.5, 0), model.n
    X = model.box.sample(1024, seed=model.settings.get("seed", 0))
    iu = np.triu_indices(n)
    Y = {"D": np.array([plant.inertia(x[:n])[iu] for x in X]),
         "C": np.array([plant.coriolis(x[:n], x[n:]).ravel() for x in X]),
         "g": np.array([plant.gravity(x[:n]) for x in X])}
    Z = model.premises.values_batch(X)
    Dn, Cn, gn = model.affine.at(Z)  # the nominal model's maps, over the same premises
    nominal = {"D": Dn[:, iu[0], iu[1]], "C": Cn.reshape(len(X), -1), "g": gn}
    groups = np.array(model.premises.groups)
    for grp, Yg in Y.items():
        cols = np.flatnonzero((groups == grp) | (groups == "user"))
        basis = np.hstack([np.ones((len(X), 1)), Z[:, cols]])
        coef, *_ = np.linalg.lstsq(basis, Yg, rcond=None)
        norm = np.linalg.norm(Yg)
        assert res[grp] == pytest.approx(np.linalg.norm(Yg - basis @ coef) / norm,
                                         rel=1e-6, abs=1e-12)
        assert res[grp] <= np.linalg.norm(Yg - nominal[grp]) / norm


def _indefinite_count_by_cholesky(model, priors, samples, seed=0):
    """(count, borderline): box states where Σ θ_i M_i^0 (blended rule by rule) has no
    Cholesky factor, i.e. its symmetric part is not positive definite; and states whose
    λ_min is within round-off of 0 (|λ_min| ≤ 1e-12 ‖M‖), which either test may call
    either way."""
    X = model.box.sample(samples, seed=seed)
    count = borderline = 0
    for x in X:
        theta = model.firing_strengths(x)
        M = sum(t * Mi for t, Mi in zip(theta, priors.M, strict=True))
        sym = 0.5 * (M + M.T)
        lam = np.linalg.eigvalsh(sym)
        borderline += abs(lam[0]) <= 1e-12 * np.abs(lam).max()
        try:
            np.linalg.cholesky(sym)
        except np.linalg.LinAlgError:
            count += 1
    return count, borderline


@pytest.mark.roundoff  # two computations classify the same matrices
def test_indefinite_fraction(two_link_model, panda_model):
    """Exact priors are never indefinite, negated ones always; on Panda's rule priors the
    fraction equals a rule-by-rule blend tested with Cholesky factorizations, up to the
    states at round-off from singular (none, on this seed)."""
    assert indefinite_fraction(two_link_model, two_link_model.exact_priors(), 500) == 0.0
    exact = panda_model.exact_priors()
    assert indefinite_fraction(panda_model, exact, 300) == 0.0
    negated = exact.with_consequents(-exact.M, exact.A, exact.b)
    assert indefinite_fraction(panda_model, negated, 50) == 1.0
    rule = panda_model.rule_priors(0.5, 0)
    count, borderline = _indefinite_count_by_cholesky(panda_model, rule, 300)
    assert 0 < count < 300  # the comparison means something: some states are indefinite
    assert abs(round(300 * indefinite_fraction(panda_model, rule, 300)) - count) <= borderline
