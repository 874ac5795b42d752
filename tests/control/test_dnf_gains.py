"""DNFGains: the paper's values, choices, and validation errors that name the parameter."""

from __future__ import annotations

import json

import numpy as np
import pytest

from nfdi.control.gains import DNFGains
from nfdi.errors import ConfigError, ModelMismatchError, ShapeError


def test_paper_values():
    """DNFGains.paper() holds Section IV's numbers (eqs. (32)–(33), docs/src/theory.md §8)."""
    g = DNFGains.paper()
    res = g.resolve(2, 0.02)
    np.testing.assert_array_equal(res.lam, [23.0, 25.0])
    np.testing.assert_array_equal(res.eta, [15.0, 40.0])
    np.testing.assert_array_equal(res.r0, [0.091, 0.091])
    assert (g.sigma, g.alpha_M, g.alpha0, g.delta) == (2.5e-6, 0.01, 0.999, 0.02)
    assert (g.weight_bound_min, g.weight_bound_max) == (0.02, 2.5)
    assert (g.vsc_gain_min, g.vsc_gain_max) == (2.5, 16.5)
    assert (g.p_start, g.h_start) == (0.02, 2.5)
    assert g.anti_windup and g.use_un and g.learning_law == "normalized"
    assert g.r == "r0" and DNFGains().r == "exp" and DNFGains.tuned().alpha_M == "estimate"


def test_resolve_broadcasts_and_r_choices():
    """Scalars broadcast to n joints; r is r_0, exp(−δλ) or explicit; α_M may be estimated."""
    g = DNFGains(lam=10.0, r0=0.5, r="exp", eta=2.0, alpha_M="estimate")
    res = g.resolve(7, 0.005, alpha_M_estimate=1.13)
    np.testing.assert_allclose(res.r, np.exp(-0.05) * np.ones(7), rtol=1e-15)
    assert res.lam.shape == (7,) and res.alpha_M == 1.13
    np.testing.assert_array_equal(g.replace(r="r0").resolve(7, 0.005, 1.0).r, 0.5 * np.ones(7))
    np.testing.assert_array_equal(g.replace(r=0.7).resolve(3, 0.005, 1.0).r, [0.7] * 3)


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("lam", -1.0, "lam"),
        ("lam", (23.0, 0.0), "lam"),
        ("r0", 1.0, "r0"),
        ("r0", 0.0, "r0"),
        ("r", 1.5, "DNFGains.r "),
        ("r", "half", "DNFGains.r must be one of"),
        ("eta", 0.0, "eta"),
        ("sigma", -1e-6, "sigma"),
        ("alpha_M", 0.0, "alpha_M"),
        ("alpha_M", "guess", "alpha_M"),
        ("alpha_M_margin", 0.5, "alpha_M_margin"),
        ("alpha0", 1.0, "alpha0"),
        ("learning_law", "sgd", "learning_law"),
        ("learning_regressor", "next", "learning_regressor"),
        ("sector_denominator", "other", "sector_denominator"),
        ("vsc_adaptation", "fast", "vsc_adaptation"),
        ("theta_source", "reference", "theta_source"),
        ("weight_init", "ones", "weight_init"),
        ("weight_bound", 3.0, "weight_bound"),
        ("vsc_gain", 1.0, "vsc_gain"),
        ("weight_bound_min", 5.0, "weight_bound_min"),
        ("a", -1.0, "a"),
        ("delta", -0.02, "delta"),
        ("lam", np.nan, "lam"),
    ],
)
def test_invalid_values_raise_config_error(field, value, match):
    """Each out-of-range value raises ConfigError naming the parameter and its value."""
    with pytest.raises(ConfigError, match=match) as info:
        DNFGains.paper(**{field: value})
    assert "DNFGains." in str(info.value)


def test_message_shows_value():
    """The message carries the offending value."""
    with pytest.raises(ConfigError, match=r"-3\.5"):
        DNFGains(eta=-3.5)


def test_a_delta_lambda_window():
    """0 < a δ λ_l < 2 is checked against the model's δ and names the joint."""
    with pytest.raises(ConfigError, match=r"joint 1.*a δ λ=2\.5"):
        DNFGains(lam=(10.0, 125.0), alpha_M=0.01).resolve(2, 0.02)
    DNFGains(lam=(10.0, 99.0), alpha_M=0.01).resolve(2, 0.02)  # a δ λ = 1.98 is fine


def test_delta_must_match_model():
    """A δ other than the model's raises ModelMismatchError naming both."""
    with pytest.raises(ModelMismatchError, match=r"δ=0\.02.*δ=0\.005"):
        DNFGains.paper().resolve(2, 0.005)
    assert DNFGains.paper(delta=None).resolve(2, 0.005).delta == 0.005


def test_per_joint_lengths():
    """A per-joint gain with neither 1 nor n entries raises ShapeError."""
    with pytest.raises(ShapeError, match="lam"):
        DNFGains.paper().resolve(3, 0.02)


def test_alpha_estimate_needs_model_value():
    """α_M = 'estimate' without a model estimate raises ConfigError."""
    with pytest.raises(ConfigError, match="alpha_M"):
        DNFGains(alpha_M="estimate").resolve(2, 0.02, alpha_M_estimate=None)


def test_derived_denominator_needs_h_above_p():
    """The derived A_l denominator 2 r (g − p) needs h > p over the whole adaptation."""
    DNFGains.paper(sector_denominator="derived")  # h/p ≥ min(125, 6.6, 125) > 1
    with pytest.raises(ConfigError, match="derived"):
        DNFGains.paper(sector_denominator="derived", weight_bound_max=20.0)
    with pytest.raises(ConfigError, match="derived"):
        DNFGains.paper(
            sector_denominator="derived",
            vsc_adaptation="constant",
            weight_bound=2.5,
            vsc_gain=2.5,
        )


def test_to_dict_is_json_and_round_trips():
    """to_dict() is JSON-serialisable and rebuilds equal gains."""
    g = DNFGains.tuned()
    d = json.loads(json.dumps(g.to_dict()))
    assert d["lam"] == [23.0, 25.0]
    rebuilt = DNFGains(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})
    assert rebuilt.to_dict() == g.to_dict()


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [("sigma", "a", "sigma must be a number"), ("alpha_M", None, "alpha_M"),
     ("anti_windup", "no", "anti_windup must be True or False"),
     ("seed", -1, "seed must be an integer ≥ 0"), ("delta", "x", "delta must be a number")],
)
def test_wrong_types_are_config_errors(field, value, message):
    """Strings, None or negative seeds in scalar fields raise ConfigError naming the field."""
    from nfdi.control import DNFGains
    from nfdi.errors import ConfigError

    with pytest.raises(ConfigError, match=message):
        DNFGains(**{field: value})


def test_alpha_M_margin_scales_the_sector_bound_only():
    """alpha_M_margin c multiplies the resolved α_M (the sector's bound) and leaves η = "auto"
    of a model with per-joint bounds as it was."""
    one = DNFGains(alpha_M_margin=1.0).resolve(2, 0.01, 0.3, alpha_M_joints=(0.1, 0.2))
    two = DNFGains(alpha_M_margin=2.0).resolve(2, 0.01, 0.3, alpha_M_joints=(0.1, 0.2))
    assert two.alpha_M == 2 * one.alpha_M == 0.6
    np.testing.assert_array_equal(two.eta, one.eta)
