"""Tests of nfdi.fuzzy.rules.RuleBase: firing strengths, blending, perturbation."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.errors import ConfigError, ShapeError
from nfdi.fuzzy.rules import RuleBase, vertex_matrix

pytestmark = pytest.mark.roundoff  # memberships exact at the bounds; one-z path = batch to 1e-15


@pytest.fixture(params=["two_link_model", "two_link_additive", "panda_model"])
def rules(request):
    return request.getfixturevalue(request.param).rules


def _random_z(rules, count, spread, seed=0):
    rng = np.random.default_rng(seed)
    centre = 0.5 * (rules.lower + rules.upper)
    half = 0.5 * (rules.upper - rules.lower)
    return centre + spread * half * rng.uniform(-1, 1, size=(count, rules.n_premises))


def test_theta_is_convex_inside_and_outside(rules):
    """θ ≥ 0 and Σθ = 1 inside the box and far outside it (memberships clipped)."""
    for spread in (1.0, 5.0):
        theta = rules.firing_strengths(_random_z(rules, 200, spread))
        assert theta.shape == (200, rules.n_rules)
        assert np.all(theta >= 0)
        np.testing.assert_allclose(theta.sum(axis=1), 1.0, atol=1e-12)


def test_theta_is_clipped_outside(rules):
    """A premise beyond its bound fires like the bound itself."""
    z = _random_z(rules, 1, 0.5)[0]
    far = z.copy()
    far[0] = rules.upper[0] + 10 * (rules.upper[0] - rules.lower[0])
    at = z.copy()
    at[0] = rules.upper[0]
    np.testing.assert_array_equal(rules.firing_strengths(far), rules.firing_strengths(at))


#: Panda's premise 0 as one machine's extraction bounded it: (hi − lo)·(1/(hi − lo)) ≠ 1.
PANDA_Z0 = (-0.0794974179671107, 3.896870172208771)


@pytest.mark.parametrize("structure", ["product", "additive"])
def test_membership_is_exact_at_the_bounds(structure):
    """z = z^max gives E = 1 and z = z^min gives E = 0 exactly, on every path (one z, the
    selector, the batch), for any width — a true division, not z·(1/w) (≠ 1 for ~14 % of w)."""
    from nfdi.fuzzy.premises import CallablePremises

    p = 3
    rng = np.random.default_rng(0)
    lows = np.vstack([[PANDA_Z0[0]] * p, rng.uniform(-5, 0, size=(199, p))])
    highs = np.vstack([[PANDA_Z0[1]] * p, lows[1:] + rng.uniform(1e-3, 5, size=(199, p))])
    lo, hi = PANDA_Z0
    assert (hi - lo) * (1.0 / (hi - lo)) != 1.0  # the old form misses this bound
    prem = CallablePremises([lambda x: 0.0] * p, 1)
    m = 2**p if structure == "product" else 2 * p
    top = m - 1 if structure == "product" else None
    for lower, upper in zip(lows, highs, strict=True):
        r = RuleBase(prem, lower, upper, structure, np.zeros((m, 1, 1)), np.zeros((m, 1, 2)),
                     np.zeros((m, 1)))
        np.testing.assert_array_equal(r.memberships(upper), 1.0)
        np.testing.assert_array_equal(r.memberships(lower), 0.0)
        at_max, at_min = r.firing_strengths(upper), r.firing_strengths(lower)
        batch = r.firing_strengths(np.vstack([upper, lower]))
        np.testing.assert_array_equal(batch, [at_max, at_min])
        if top is not None:  # the all-max rule fires alone at z^max, rule 0 at z^min
            assert at_max[top] == 1.0 and at_min[0] == 1.0
            assert at_max.sum() == 1.0 and at_min.sum() == 1.0
        else:
            np.testing.assert_array_equal(at_max, np.tile([1.0, 0.0], p) / p)


def test_theta_reproduces_z_inside(rules):
    """Σ θ_i V_i = z inside the box (the vertex identity behind exactness, §2)."""
    z = _random_z(rules, 100, 1.0)
    V = vertex_matrix(rules.lower, rules.upper, rules.structure)
    np.testing.assert_allclose(rules.firing_strengths(z) @ V, z,
                               atol=1e-12 * np.abs(V).max())


def test_batch_equals_single(rules):
    """The vectorized (N, p) path equals the single-state path row by row."""
    z = _random_z(rules, 20, 2.0)
    batch = rules.firing_strengths(z)
    for i in range(20):
        np.testing.assert_allclose(rules.firing_strengths(z[i]), batch[i], rtol=0, atol=1e-15)


def test_product_vertex_fires_one_rule(two_link_model):
    """At a product vertex exactly one rule fires, the one built there."""
    rules = two_link_model.rules
    V = vertex_matrix(rules.lower, rules.upper, "product")
    for i in (0, 7, 31):
        theta = rules.firing_strengths(V[i])
        assert theta[i] == 1.0 and theta.sum() == 1.0


def test_consequent_shapes_and_structure(two_link_model):
    """M (m,n,n), A (m,n,2n) with zero q-columns, b (m,n); arrays are read-only."""
    r = two_link_model.rules
    assert r.M.shape == (32, 2, 2) and r.A.shape == (32, 2, 4) and r.b.shape == (32, 2)
    np.testing.assert_array_equal(r.A[:, :, :2], 0.0)
    np.testing.assert_allclose(r.M, np.swapaxes(r.M, 1, 2))
    with pytest.raises(ValueError):
        r.M[0, 0, 0] = 1.0


def test_perturbed_is_seeded_and_within_bounds(rules):
    """Rule priors: factors in [1, 1+f] entry-wise, seeded, zero q-columns kept, M symmetric."""
    a = rules.perturbed(0.5, seed=3)
    b = rules.perturbed(0.5, seed=3)
    c = rules.perturbed(0.5, seed=4)
    np.testing.assert_array_equal(a.M, b.M)
    assert not np.array_equal(a.M, c.M)
    for new, old in ((a.M, rules.M), (a.A, rules.A), (a.b, rules.b)):
        nz = old != 0
        ratio = new[nz] / old[nz]
        assert ratio.min() >= 1.0 and ratio.max() <= 1.5
        assert np.ptp(ratio) > 0.05  # really perturbed, entry by entry
        np.testing.assert_array_equal(new[~nz], 0.0)
    np.testing.assert_array_equal(a.M, np.swapaxes(a.M, 1, 2))
    np.testing.assert_array_equal(a.lower, rules.lower)
    assert a.meta["kind"] == "rule"
    with pytest.raises(ConfigError):
        rules.perturbed(-0.1)


def test_with_consequents_checks_shapes(two_link_model):
    """with_consequents keeps the antecedents and rejects wrong shapes."""
    r = two_link_model.rules
    same = r.with_consequents(r.M, r.A, r.b)
    np.testing.assert_array_equal(same.firing_strengths(r.lower), r.firing_strengths(r.lower))
    with pytest.raises(ShapeError):
        r.with_consequents(r.M[:3], r.A, r.b)


def test_bad_bounds_rejected(two_link_model):
    """Bounds with max ≤ min raise ConfigError naming the premise."""
    r = two_link_model.rules
    with pytest.raises(ConfigError, match="D"):
        RuleBase(r.premises, r.upper, r.lower, "product", r.M, r.A, r.b)


def test_blend_batch_equals_single(two_link_model):
    """blend on (N, 2n) states equals blend state by state."""
    box = two_link_model.box
    X = box.sample(5, seed=9)
    M, A, b = two_link_model.rules.blend(X)
    for i in range(5):
        Mi, Ai, bi = two_link_model.rules.blend(X[i])
        np.testing.assert_allclose(M[i], Mi, rtol=1e-14)
        np.testing.assert_allclose(A[i], Ai, rtol=1e-14)
        np.testing.assert_allclose(b[i], bi, rtol=1e-14)
