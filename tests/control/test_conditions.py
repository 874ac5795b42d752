"""DNFGains.check (static step-size and (25b) conditions) and the online ConditionMonitor."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.control import DNFController, DNFGains
from nfdi.fuzzy import extract_sector_model
from nfdi.sim import paper_experiment, simulate
from nfdi.sim.metrics import metrics_record

pytestmark = pytest.mark.roundoff  # condition figures at rtol 1e-12


@pytest.fixture(scope="module")
def model(two_link):
    return extract_sector_model(two_link, delta=0.02, premises="paper")


def test_auto_eta_holds_per_joint_by_construction(model):
    """eta='auto': η_l r_l α_M,l = κ exactly; the global form is ≥ it (α_M ≥ α_M,l)."""
    rep = DNFGains(eta_scale=0.5).check(model)
    np.testing.assert_allclose(rep.per_joint, 0.5, rtol=1e-12)
    assert np.all(rep.global_ >= rep.per_joint) and rep.step_size_ok


def test_a_large_eta_names_the_joint_and_the_bound(model):
    """η_2 = 1e4 fails on joint 2 and the advice gives the admissible η_2."""
    rep = DNFGains.tuned(eta=(15.0, 1e4)).check(model)
    assert not rep.step_size_ok
    bound = 1.0 / (rep.r[1] * rep.alpha_joints[1])
    assert any(a.startswith("joint 2:") and f"{bound:.4g}" in a for a in rep.advice)
    assert "joint 2" in str(rep)


def test_printed_law_start_regressor_matches_the_controller(model):
    """‖Y(0)‖² of the static check equals ‖Y‖² of the controller's first step."""
    sc = paper_experiment(1)
    x0 = np.array(sc.x0)
    xd0, xd1 = (np.concatenate(sc.reference(t)[:2]) for t in (0.0, 0.02))
    gains = DNFGains.tuned(learning_law="printed")
    rep = gains.check(model, x0=x0, xd0=xd0, xd1=xd1)
    ctrl = DNFController(model, model.exact_priors(), gains)
    ctrl.reset(x0, xd0)
    ctrl.step(0, x0, xd0, xd1)
    Y = ctrl.regressor
    assert rep.y2_at_start == pytest.approx(float(Y @ Y), rel=1e-12)
    assert not rep.step_size_ok and any("normalized" in a for a in rep.advice)


def test_full_diagnostics_margins_and_metrics(two_link, model):
    """'full' adds the margins (f_l recomputed from D(q) here); 'basic' adds nothing."""
    sc = paper_experiment(1).replace(duration=0.4, disturbances=())
    gains = DNFGains.tuned()
    basic = simulate(two_link, DNFController(model, model.exact_priors(), gains), sc)
    full = simulate(two_link, DNFController(model, model.exact_priors(), gains), sc,
                    diagnostics="full")
    assert "lr_factor" not in basic.diagnostics
    np.testing.assert_array_equal(basic.q, full.q)  # diagnostics do not change the run
    ctrl = DNFController(model, model.exact_priors(), gains)
    d = full.diagnostics
    k = 7
    y2 = d["Y2"][k]
    m_inv = 0.02 * np.linalg.inv(two_link.inertia(full.q[k]))
    eta_r = ctrl.resolved.eta * ctrl.resolved.r
    np.testing.assert_allclose(d["lr_factor"][k], eta_r * y2 / (1 + y2) * np.diag(m_inv))
    cond = metrics_record(full, sc)["conditions"]
    f_max = d["lr_factor"].max(axis=1)
    assert cond["step_size_per_joint"]["fraction_held"] == pytest.approx(np.mean(f_max < 1))
    assert cond["step_size_per_joint"]["worst_margin"] == pytest.approx(1 - f_max.max())
    assert "conditions" not in metrics_record(basic, sc)


def test_full_diagnostics_weight_rows(two_link, model):
    """W_norm_joints are the row norms of Ŵ; their squares sum to W_norm² (Frobenius)."""
    sc = paper_experiment(1).replace(duration=0.2, disturbances=())
    ctrl = DNFController(model, model.exact_priors(), DNFGains.tuned())
    d = simulate(two_link, ctrl, sc, diagnostics="full").diagnostics
    np.testing.assert_allclose(np.sum(d["W_norm_joints"][-1] ** 2), d["W_norm"][-1] ** 2)
    np.testing.assert_allclose(d["W_norm_joints"][-1], np.linalg.norm(ctrl.weights, axis=1))
