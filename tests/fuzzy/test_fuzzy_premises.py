"""Tests of nfdi.fuzzy.premises: entry premises, the paper preset, callables."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.errors import ConfigError, ExtractionError
from nfdi.fuzzy.premises import EntryPremises, PaperPremises, parse_entry

pytestmark = pytest.mark.roundoff  # batch (np.cos) = one-state (math.cos) premises to 1e-15


def test_entry_premises_equal_robot_terms(ur5):
    """Entry premises are the entries of Robot.inertia/coriolis/gravity (independent path)."""
    prem = EntryPremises(ur5, [("D", 1, 0), ("C", 2, 3), ("g", 1, 0)])
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = rng.uniform(-2, 2, size=12)
        q, v = x[:6], x[6:]
        z = prem.values(x)
        np.testing.assert_allclose(z, [ur5.inertia(q)[0, 1], ur5.coriolis(q, v)[2, 3],
                                       ur5.gravity(q)[1]], rtol=1e-13, atol=1e-13)
    assert prem.names == ("D[0,1](q)", "C[2,3](q, q̇)", "g[1](q)")


def test_velocity_gradient_is_linear_part(ur5):
    """For C premises z = w(q)·q̇ with w from velocity_gradient."""
    prem = EntryPremises(ur5, [("C", 0, 1), ("C", 4, 2), ("D", 0, 0)])
    rng = np.random.default_rng(1)
    x = rng.uniform(-2, 2, size=12)
    w = prem.velocity_gradient(x[None, :6])[0]
    np.testing.assert_allclose(w @ x[6:], np.r_[prem.values(x)[:2], 0.0], atol=1e-12)


def test_paper_premises_match_the_papers_formulas(two_link):
    """Paper preset: z1 = m2 r1 r2 cos q2, z2 = m2 r1 r2 sin q2 q̇2, … (docs/src/theory.md §8)."""
    prem = PaperPremises.fit(two_link)
    m1, l1, m2, lc2 = 10.0, 1.0, 6.25, 0.4
    rng = np.random.default_rng(2)
    X = rng.uniform(-3, 3, size=(20, 4))
    Z = prem.values_batch(X)
    q1, q2, v1, v2 = X.T
    h = m2 * l1 * lc2
    np.testing.assert_allclose(Z[:, 0], h * np.cos(q2), atol=1e-10)
    np.testing.assert_allclose(Z[:, 1], h * np.sin(q2) * v2, atol=1e-10)
    np.testing.assert_allclose(Z[:, 2], h * np.sin(q2) * v1, atol=1e-10)
    np.testing.assert_allclose(np.abs(Z[:, 3]), m2 * lc2 * np.abs(np.cos(q1 + q2)), atol=1e-10)
    np.testing.assert_allclose(np.abs(Z[:, 4]), (m1 * l1 / 2 + m2 * l1) * np.abs(np.cos(q1)),
                               atol=1e-10)
    for i in range(20):
        np.testing.assert_allclose(prem.values(X[i]), Z[i], rtol=1e-15)


def test_paper_premises_rejects_other_arms(ur5):
    """The paper preset refuses a 6-DOF arm."""
    with pytest.raises(ExtractionError, match="two-link"):
        PaperPremises.fit(ur5)


@pytest.mark.parametrize(("text", "expected"), [("D[1,0]", ("D", 0, 1)),
                                                 ("C[1,0](q, q̇)", ("C", 1, 0)),
                                                 ("g[1]", ("g", 1, 0))])
def test_parse_entry(text, expected):
    """Entry names parse, D normalised to the upper triangle."""
    assert parse_entry(text, 2) == expected


@pytest.mark.parametrize("text", ["D[0]", "g[0,1]", "C[2,0]", "X[0,0]"])
def test_parse_entry_errors(text):
    """Malformed or out-of-range entry names raise ConfigError."""
    with pytest.raises(ConfigError):
        parse_entry(text, 2)
