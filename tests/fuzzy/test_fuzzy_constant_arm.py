"""A constant-inertia arm (centres of mass on the joint axes, C ≡ 0): round-off is not a premise.

Pinocchio computes this arm's C ≡ 0 with round-off of ~1e-17, and its Coriolis basis too. The
extraction compares such entries with the arm's scale (nfdi.fuzzy.fitting.group_scales), not
with their own round-off: they are constants, an arm with nothing varying gets one rule, and
the Christoffel check of the bound polish has an absolute floor (1e-12 · max|D(q)|).
"""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.errors import ConfigError, ExtractionError
from nfdi.fuzzy import StateBox, extract_sector_model
from nfdi.fuzzy import bounds as bounds_module
from nfdi.fuzzy.fitting import group_scales

pytestmark = pytest.mark.roundoff  # round-off entries judged against the arm's scale


def test_its_coriolis_is_round_off(constant_arm):
    """The premise of these tests: C and the Coriolis basis are ≈ 0, not exactly 0, and far
    below the arm's scale (else this arm would not test the floors)."""
    box = StateBox.from_robot(constant_arm)
    X = box.sample(256, seed=0)
    D, C, _ = constant_arm.sample_terms(X)
    scales = group_scales(constant_arm, D, 5.0)
    assert 0 < np.abs(C).max() < 1e-15 < 1e-12 * scales["C"]
    np.testing.assert_allclose(D, np.broadcast_to(D[0], D.shape), rtol=1e-14)


def test_christoffel_check_passes_at_round_off(constant_arm):
    """The symmetry gap of a basis ≈ 0 is round-off: below the floor 1e-12 · max|D(q)|."""
    for q in np.random.default_rng(0).uniform(-3, 3, size=(20, 2)):
        basis = constant_arm.coriolis_basis(np.ascontiguousarray(q))
        assert np.abs(basis).max() < 1e-15
        bounds_module._check_christoffel(constant_arm, q)  # raised ExtractionError before


def test_nothing_varies_so_one_rule(constant_arm):
    """D, C, g constant over the box: no premise, one rule (the linear model), certified."""
    m = extract_sector_model(constant_arm, delta=0.01, samples=256, certificate_states=200)
    assert (m.n_premises, m.n_rules, m.structure) == (0, 1, "product")
    groups = m.info["groups"]
    assert [groups[g]["constant"] for g in "DCg"] == [3, 4, 2]
    assert m.certificate.passed and m.certificate.outside_fraction == 0.0
    assert m.certificate.exactness < 1e-12
    np.testing.assert_array_equal(m.firing_strengths(np.array([1.0, -2.0, 3.0, 4.0])), [1.0])
    assert "premises: none" in str(m)
    with pytest.raises(ConfigError, match="additive"):
        extract_sector_model(constant_arm, delta=0.01, samples=256, structure="additive")


def test_only_gravity_varies(constant_arm_upright):
    """Horizontal axes: g[0] is the one premise; C's round-off entries are constants."""
    m = extract_sector_model(constant_arm_upright, delta=0.01, samples=256,
                             certificate_states=200)
    assert m.premise_names == ("g[0](q)",) and m.n_rules == 2
    assert m.info["groups"]["C"]["constant"] == 4
    assert m.certificate.passed and m.certificate.exactness < 1e-12


def test_a_named_round_off_premise_is_refused(constant_arm):
    """Asking for C[0,0] (≡ 0) by name: refused as constant, with its range and the floor."""
    with pytest.raises(ExtractionError, match=r"C\[0,0\].*range .* constant"):
        extract_sector_model(constant_arm, delta=0.01, samples=256, premises=["C[0,0]"])


def test_one_rule_model_saves_and_loads(constant_arm, tmp_path):
    """The p = 0 model goes through its file and back."""
    from nfdi.fuzzy import SectorModel

    m = extract_sector_model(constant_arm, delta=0.01, samples=256, certificate_states=50)
    back = SectorModel.load(m.save(tmp_path / "m.npz"), constant_arm)
    assert (back.n_premises, back.n_rules) == (0, 1)
    np.testing.assert_array_equal(back.rules.M, m.rules.M)
    assert back.settings["extraction_version"] == m.settings["extraction_version"]
