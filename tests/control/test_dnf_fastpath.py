"""The DNF hot path (reused step buffers, one-z firing strengths) against its plain forms."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.control.dnf import DNFController, regressor_vector
from nfdi.control.gains import DNFGains
from nfdi.fuzzy import extract_sector_model
from nfdi.fuzzy.rules import RuleBase

pytestmark = pytest.mark.roundoff  # the hot path's one-z θ equals the batch's bit for bit

DELTA = 0.02


@pytest.fixture(scope="module")
def model(two_link):
    return extract_sector_model(two_link, delta=DELTA, premises="paper")


def random_states(model, count: int, seed: int, spread: float = 0.3) -> np.ndarray:
    """States inside (and, with spread > 0.5, beyond) the model's box."""
    rng = np.random.default_rng(seed)
    box = model.box
    lo = np.concatenate([box.q_lower, box.v_lower])
    hi = np.concatenate([box.q_upper, box.v_upper])
    return lo + (hi - lo) * (0.5 + spread * (2 * rng.random((count, lo.size)) - 1))


@pytest.mark.parametrize("structure", ["product", "additive"])
def test_one_z_firing_strengths_equal_the_batch_rows_bit_for_bit(model, structure):
    """θ(z) for one z equals the batch path's row exactly, also outside the box (clipped)."""
    rules = model.rules
    if structure == "additive":
        rules = RuleBase(rules.premises, rules.lower, rules.upper, "additive",
                         np.zeros((10, 2, 2)), np.zeros((10, 2, 4)), np.zeros((10, 2)))
    Z = rules.premises.values_batch(random_states(model, 64, seed=1, spread=0.9))
    Z[::5] *= 1.7  # well outside the premise bounds
    batch = rules.firing_strengths(Z)
    assert np.any(batch == 0.0) and np.any((batch > 0) & (batch < 1))
    for z, row in zip(Z, batch, strict=True):
        single = rules.firing_strengths(z)
        assert single.shape == (rules.n_rules,)
        assert np.array_equal(single, row)
        assert single is not rules.firing_strengths(z)  # a fresh array every call
    assert np.array_equal(rules.firing_strengths(list(Z[3])), batch[3])  # non-array input


def test_step_outputs_are_not_overwritten_by_later_steps(model):
    """u, diagnostics, x̂, Ŵ and Y read after step k keep their values through later steps."""
    ctrl = DNFController(model, model.rule_priors(0.5, seed=0), DNFGains.tuned())
    X = random_states(model, 8, seed=2)
    ctrl.reset(X[0], X[0])
    ctrl.step(0, X[0], X[0], X[1])
    u = ctrl.step(1, X[1], X[1] + 0.05, X[2])
    diag = ctrl.diagnostics()
    kept = {key: np.array(value, copy=True) for key, value in diag.items()}
    state, weights, regressor = ctrl.dnf_state, ctrl.weights, ctrl.regressor
    u_copy = u.copy()
    for k in range(2, 7):
        ctrl.step(k, X[k], X[k] + 0.05, X[k + 1])
    np.testing.assert_array_equal(u, u_copy)
    for key, value in diag.items():
        np.testing.assert_array_equal(value, kept[key], err_msg=key)
    assert not np.array_equal(ctrl.dnf_state, state)  # the state moved on; the copy did not
    assert not np.array_equal(ctrl.weights, weights)
    assert not np.array_equal(ctrl.regressor, regressor)


def test_regressor_and_diagnostics_follow_the_last_step(model):
    """After each step Y = θ ⊗ [h̄; x; 1] of that step and x̂ is the DNF state it used."""
    ctrl = DNFController(model, model.rule_priors(0.5, seed=0))
    X = random_states(model, 6, seed=3)
    ctrl.reset(X[0], X[0])
    x_hat = ctrl.dnf_state
    for k in range(5):
        ctrl.step(k, X[k], X[k] + 0.02, X[k + 1])
        d = ctrl.diagnostics()
        np.testing.assert_array_equal(d["x_hat"], x_hat)
        x_hat = ctrl.dnf_state
        theta = model.firing_strengths(X[k])
        Y = ctrl.regressor
        n, m = model.n, model.n_rules
        np.testing.assert_array_equal(Y[-m:], theta)
        x_part = Y[n * m : 3 * n * m].reshape(m, 2 * n)
        np.testing.assert_allclose(x_part, np.outer(theta, X[k]), rtol=1e-14, atol=1e-300)
        h_bar = Y[: n * m].reshape(m, n)[np.argmax(theta)] / theta.max()
        np.testing.assert_allclose(Y, regressor_vector(theta, h_bar, X[k]), rtol=1e-12)


def test_rerun_after_reset_is_bit_identical(model):
    """reset() restarts the law: a second run over the same inputs gives the same torques."""
    ctrl = DNFController(model, model.rule_priors(0.5, seed=0), DNFGains.tuned())
    X = random_states(model, 30, seed=4)

    def run() -> np.ndarray:
        ctrl.reset(X[0], X[0])
        return np.array([ctrl.step(k, X[k], X[k] + 0.1, X[k + 1]) for k in range(29)])

    first, second = run(), run()
    np.testing.assert_array_equal(first, second)
    assert np.all(np.isfinite(first))
