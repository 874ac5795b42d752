"""Tests of nfdi.fuzzy.bounds and the exact gradients it polishes with."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from nfdi.errors import ExtractionError
from nfdi.fuzzy import StateBox, bounds, extract_sector_model
from nfdi.fuzzy._terms import entry_value_and_gradient
from nfdi.fuzzy.bounds import velocity_extremes
from nfdi.fuzzy.premises import EntryPremises

pytestmark = pytest.mark.roundoff  # streamed = unchunked extremes bit for bit (stacked matmul)


def test_velocity_extremes_equal_corner_enumeration():
    """Σ_k max/min(w_k v_lo, w_k v_hi) equals the max/min over all 2^n velocity corners."""
    rng = np.random.default_rng(0)
    box = StateBox.from_arrays([-1.0] * 3, [1.0] * 3, [-2.0, -0.5, -3.0], [1.0, 4.0, 0.5])
    w = rng.normal(size=(50, 3, 4))
    vmin, vmax = velocity_extremes(w, box)
    corners = np.array(list(itertools.product(*zip(box.v_lower, box.v_upper, strict=True))))
    values = np.einsum("ink,cn->ick", w, corners)
    np.testing.assert_allclose(vmax, values.max(axis=1), rtol=1e-14)
    np.testing.assert_allclose(vmin, values.min(axis=1), rtol=1e-14)


def test_entry_gradients_match_finite_differences(panda):
    """∂D_ab/∂q = C(q, e_k) + C(q, e_k)ᵀ and Pinocchio's ∂g/∂q agree with central differences."""
    rng = np.random.default_rng(1)
    q = rng.uniform(-1, 1, size=7)
    h = 1e-6
    for group, a, b in (("D", 0, 3), ("D", 5, 5), ("D", 2, 6), ("g", 1, 0), ("g", 3, 0)):
        _, grad = entry_value_and_gradient(panda, group, a, b, q)
        fd = np.array([(entry_value_and_gradient(panda, group, a, b, q + h * e)[0]
                        - entry_value_and_gradient(panda, group, a, b, q - h * e)[0]) / (2 * h)
                       for e in np.eye(7)])
        np.testing.assert_allclose(grad, fd, atol=1e-7 * max(1.0, np.abs(fd).max()))


def test_coriolis_column_jacobian_matches_coriolis_and_differences(panda):
    """C(q, q̇) e_b by polarization equals Pinocchio's C; its q-Jacobian, central differences.

    Also the Christoffel symmetry the polarization rests on: C(q, e_k)_ab = C(q, e_b)_ak.
    """
    rng = np.random.default_rng(5)
    q, v = rng.uniform(-1, 1, size=7), rng.uniform(-2, 2, size=7)
    basis = panda.coriolis_basis(q)  # [k, a, b] = C(q, e_k)_ab
    np.testing.assert_allclose(basis, basis.transpose(2, 1, 0), atol=1e-12)
    h = 1e-6
    for b in (0, 3, 6):
        column, jacobian = panda.coriolis_column_jacobian(q, v, b)
        np.testing.assert_allclose(column, panda.coriolis(q, v)[:, b], rtol=1e-12, atol=1e-12)
        fd = np.stack([(panda.coriolis(q + h * e, v)[:, b] - panda.coriolis(q - h * e, v)[:, b])
                       / (2 * h) for e in np.eye(7)], axis=1)
        np.testing.assert_allclose(jacobian, fd, atol=1e-7 * max(1.0, np.abs(fd).max()))


def test_streamed_velocity_ranges_equal_the_unchunked_extremes(panda, monkeypatch):
    """Chunks of 3 samples give the same per-sample velocity extremes as all samples at once."""
    prem = EntryPremises(panda, [("C", 0, 1), ("D", 0, 0), ("C", 5, 2), ("C", 6, 6)])
    box = StateBox.from_robot(panda)
    Q = box.sample(10, seed=2)[:, :7]
    vel = np.array([0, 2, 3])
    w = np.swapaxes(prem.velocity_gradient(Q)[:, vel, :], 1, 2)
    expected = velocity_extremes(w, box)
    monkeypatch.setattr(bounds, "_CHUNK_FLOATS", 3 * prem.p * 7)
    streamed = bounds._velocity_ranges(prem, Q, box, vel)
    for got, want in zip(streamed, expected, strict=True):
        np.testing.assert_array_equal(got, want)


def test_polished_bounds_are_the_analytic_extremes(two_link):
    """Two-link, margin 0: polished bounds equal the analytic extremes of D00, C, g (§8)."""
    m = extract_sector_model(two_link, delta=0.02, samples=64, margin=0.0, certify=False,
                             premises=["D[0,0]", "C[0,0]", "C[1,0]", "g[0]", "g[1]"])
    g0 = np.linalg.norm(two_link.gravity_vector)
    h = 6.25 * 1.0 * 0.4  # m2 l1 lc2
    d00_mid = 10.0 / 12 + 10 * 0.25 + 6.25 * 0.64 / 12 + 6.25 * (1 + 0.16)
    expected_hi = [d00_mid + 2 * h, h * 20, h * 20, (5 + 6.25 + 2.5) * g0, 2.5 * g0]
    expected_lo = [d00_mid - 2 * h, -h * 20, -h * 20, -(5 + 6.25 + 2.5) * g0, -2.5 * g0]
    np.testing.assert_allclose(m.rules.upper, expected_hi, rtol=1e-6)
    np.testing.assert_allclose(m.rules.lower, expected_lo, rtol=1e-6)
    assert m.info["bounds"]["polish_gain"] > 0.0


def test_polish_covers_dense_random_states(panda_model):
    """Panda, 4096 samples: unwidened polished bounds miss < 1 % of the range on 3000 states."""
    m = panda_model
    margin = m.settings["margin"]
    w0 = (m.rules.upper - m.rules.lower) / (1 + 2 * margin)  # undo the margin
    lo0, hi0 = m.rules.lower + margin * w0, m.rules.upper - margin * w0
    rng = np.random.default_rng(3)
    q = rng.uniform(m.box.q_lower, m.box.q_upper, size=(3000, 7))
    X = m.box.velocity_corners(q, seed=4)
    Z = m.premises.values_batch(X)
    over = np.maximum((Z - hi0) / w0, (lo0 - Z) / w0).max()
    assert over < 0.01  # so the 5 % margin covers it with room to spare
    assert np.all((Z >= m.rules.lower) & (Z <= m.rules.upper))


def test_alpha_M_estimate_is_the_two_link_maximum(two_link_model):
    """α_M = max over the box of δ/λ_min(D): equals a dense q2-grid of the analytic D."""
    q2 = np.linspace(-np.pi, np.pi, 200001)
    h = 6.25 * 1.0 * 0.4
    d22 = 6.25 * 0.64 / 12 + 6.25 * 0.16
    d12 = d22 + h * np.cos(q2)
    d11 = 10.0 / 12 + 10 * 0.25 + d22 + 6.25 + 2 * h * np.cos(q2)
    lam = 0.5 * (d11 + d22) - np.sqrt(0.25 * (d11 - d22) ** 2 + d12**2)
    np.testing.assert_allclose(two_link_model.alpha_M_estimate, 0.02 / lam.min(), rtol=1e-6)


def test_velocity_premise_bounds_symmetric_and_asymmetric_boxes(panda):
    """C premises: a box [−v̄, v̄] gives lower = −upper (one search serves both); an
    asymmetric box is searched on both sides, and both bounds hold on dense corner states."""
    prem = EntryPremises(panda, [("C", 0, 1), ("C", 2, 4), ("C", 5, 3)])
    v = panda.velocity_limit
    asymmetric = StateBox.from_robot(panda, velocity=(-0.3 * v, v))
    for box in (StateBox.from_robot(panda), asymmetric):
        X = box.sample(256, seed=0)
        lower, upper, _ = bounds.premise_bounds(prem, X, prem.values_batch(X), box,
                                                margin=0.05, seed=0)
        if box is not asymmetric:
            np.testing.assert_array_equal(lower, -upper)
            continue
        assert not np.array_equal(lower, -upper)
        q = np.random.default_rng(6).uniform(box.q_lower, box.q_upper, size=(2000, 7))
        Z = prem.values_batch(box.velocity_corners(q, seed=7))
        assert np.all((Z >= lower) & (Z <= upper))


def test_a_coriolis_without_christoffel_symmetry_is_refused(panda, monkeypatch):
    """The C-premise search relies on C(q, e_k)_ab = C(q, e_b)_ak: a robot whose basis lacks
    it is refused with the gap named, instead of getting bounds from wrong values."""
    basis = panda.coriolis_basis

    def skewed(q):
        out = basis(q).copy()
        out[0, 1, 2] += 1.0
        return out

    monkeypatch.setattr(panda, "coriolis_basis", skewed)
    prem = EntryPremises(panda, [("C", 1, 2), ("D", 0, 0)])
    box = StateBox.from_robot(panda)
    X = box.sample(64, seed=0)
    with pytest.raises(ExtractionError, match="Christoffel"):
        bounds.premise_bounds(prem, X, prem.values_batch(X), box, margin=0.05, seed=0)
