"""The gain rule's DNN (nfdi.study.dnn_rule): centres on the reference tube, Γ per joint ∝ m_l."""

import numpy as np
import pytest

from nfdi.bench.tuning import tuning_reference
from nfdi.errors import ConfigError
from nfdi.study.dnn_rule import (
    TUBE_MARGIN_Q,
    TUBE_MARGIN_V,
    dnn_gains,
    reference_range,
    reference_tube,
)
from nfdi.study.gain_rule import ArmScales
from nfdi.study.setup import SOFT_START, ArmSetup


@pytest.fixture(scope="module")
def ur5_arm(ur5):
    return ArmSetup(ur5)


def _inside(tube, ranges, tol=1e-9):
    """ranges (4, n) of a reference lie inside the tube (q_lo, q_hi, v_lo, v_hi)."""
    q_lo, q_hi, v_lo, v_hi = (np.asarray(b) for b in tube)
    return (np.all(ranges[0] >= q_lo - tol) and np.all(ranges[1] <= q_hi + tol)
            and np.all(ranges[2] >= v_lo - tol) and np.all(ranges[3] <= v_hi + tol))


def test_tube_margins_are_the_suites_start():
    """μ_q is the suite's 0.1-rad initial error; μ_v the soft start's peak blend velocity."""
    assert TUBE_MARGIN_Q == pytest.approx(ArmSetup("two_link").initial_offset)
    assert TUBE_MARGIN_V == pytest.approx(15 / 8 * TUBE_MARGIN_Q / SOFT_START)


def test_tube_holds_test_and_tuning_references(ur5_arm):
    """The tube is the test reference's range ± (μ_q, μ_v), and the tuning reference (smaller
    amplitude, faster) lies inside it too."""
    q_lo, q_hi, v_lo, v_hi = (np.asarray(b) for b in ur5_arm.gains("dnn")["tube"])
    test = reference_range(ur5_arm.reference)
    np.testing.assert_allclose(q_lo, test[0] - TUBE_MARGIN_Q, rtol=1e-3)
    np.testing.assert_allclose(v_hi, test[3] + TUBE_MARGIN_V, rtol=1e-3)
    for ref in (ur5_arm.reference, tuning_reference(ur5_arm)):
        assert _inside((q_lo, q_hi, v_lo, v_hi), reference_range(ref))
    assert np.all(q_hi - q_lo < 0.25 * (ur5_arm.box.q_upper - ur5_arm.box.q_lower))


def test_centres_lie_in_the_tube_and_cover_it(ur5_arm):
    """Every centre lies in the tube, its widths are the spacing side / 512^{1/d} stretched
    (κ ≥ 1), and every tube sample (the reference's states, uniform points of the tube) lies
    within one width of a centre: on every axis, and in the Gaussian's own distance up to 5 %
    (the widths cover 2048 probe points exactly; these are other points)."""
    tube = np.array(ur5_arm.gains("dnn")["tube"])
    ctrl = ur5_arm.controller("dnn")
    n = ur5_arm.robot.n
    rng = np.random.default_rng(0)
    q_d, v_d, _ = ur5_arm.reference.sample(np.linspace(0.0, 10.0, 201))
    for layer, lo, hi, path in ((ctrl.layer_q, tube[0], tube[1], q_d),
                                (ctrl.layer_qv, np.r_[tube[0], tube[2]],
                                 np.r_[tube[1], tube[3]], np.hstack([q_d, v_d]))):
        c, w = layer.centres, layer.widths
        assert layer.size == 512 and layer.dim in (n, 2 * n)
        assert np.all(c >= lo - 1e-12) and np.all(c <= hi + 1e-12)
        kappa = w / ((hi - lo) / 512 ** (1 / lo.size))
        np.testing.assert_allclose(kappa, kappa[0])
        assert 1.0 <= kappa[0] < 2.0
        samples = np.vstack([path, lo + (hi - lo) * rng.random((300, lo.size))])
        scaled = np.abs(samples[:, None, :] - c[None]) / w  # distances in widths
        assert scaled.max(axis=2).min(axis=1).max() <= 1.0
        assert np.sqrt((scaled**2).sum(axis=2)).min(axis=1).max() <= 1.05
        assert layer(path[0]).max() >= np.exp(-1.0)


def test_gamma_per_joint_in_proportion_to_inertia(ur5_arm):
    """Γ_D, Γ_C, Γ_G per joint ∝ m_l (4 significant digits): the lightest joint keeps the
    scalar rule's Γ, the heaviest max m / min m times it."""
    scales = ArmScales.from_robot(ur5_arm.robot, ur5_arm.box, ur5_arm.centre)
    m = scales.inertia
    gains = ur5_arm.gains("dnn")
    ctrl = ur5_arm.controller("dnn")
    w_bar = float(np.mean(gains["lam"]))
    for key, rate, p in (("gamma_D", 13.0, 4), ("gamma_C", 12.0, 4), ("gamma_G", 25.0, 1)):
        g = np.asarray(gains[key])
        np.testing.assert_allclose(g / g[0], m / m[0], rtol=1e-3)
        np.testing.assert_allclose(g.min(), rate * m.min() * (5.0 / w_bar) ** p, rtol=1e-3)
        np.testing.assert_allclose(getattr(ctrl, key), g)
    assert m.max() / m.min() > 50  # UR5's shoulder against its last wrist joint


def test_second_knob_scales_every_rate(ur5_arm):
    """The search's second knob (rate_ratio) multiplies the three rates, per joint."""
    from nfdi.study.presets import gains_for

    one, ten = gains_for(ur5_arm, "dnn", 1.0, axis=1.0), gains_for(ur5_arm, "dnn", 1.0, axis=10.0)
    for key in ("gamma_D", "gamma_C", "gamma_G"):
        np.testing.assert_allclose(np.asarray(ten[key]), 10 * np.asarray(one[key]), rtol=1e-3)
    assert one["tube"] == ten["tube"]


def _toy(ranges):
    n = 2
    z = np.zeros(n)
    return ArmScales("toy", np.array([2.0, 0.5]), np.array([50.0, 20.0]), z, np.ones(10 * n),
                     z - 1, z + 1, z - 2, z + 2, None, None if ranges is None else
                     np.array(ranges, float))


def test_tube_is_clipped_to_the_box_and_degenerate_tube_is_named():
    """A reference near a limit gets the tube clipped to the box; one outside it is an error
    that names the joint; without a reference the tube is the box (the former rule)."""
    near = _toy([[0.7, -0.2], [0.95, 0.2], [-0.3, -0.3], [0.3, 0.3]])
    q_lo, q_hi, _, _ = reference_tube(near)
    np.testing.assert_allclose(q_lo, [0.6, -0.3])
    np.testing.assert_allclose(q_hi, [1.0, 0.3])
    outside = _toy([[-0.2, 1.5], [0.2, 1.8], [-0.3, -0.3], [0.3, 0.3]])
    with pytest.raises(ConfigError, match=r"tube is empty on joint 1 \(q\)"):
        dnn_gains(outside, np.array([10.0, 10.0]))
    box = reference_tube(_toy(None))
    np.testing.assert_allclose(np.array(box), [[-1, -1], [1, 1], [-2, -2], [2, 2]])


def test_paper_dnn_keeps_the_papers_grids_and_scalar_rates():
    """ArmSetup.paper()'s DNN: no tube, the 7 × 7 and 5⁴ grids over the paper's box, the
    paper's scalar Γ; the suite's two-link arm (rule's gains) gets grids over its tube."""
    paper = ArmSetup.paper()
    assert "tube" not in paper.gains("dnn")
    c = paper.controller("dnn")
    assert (c.layer_q.size, c.layer_qv.size) == (49, 625)
    assert (c.gamma_D, c.gamma_C, c.gamma_G) == (13.0, 12.0, 25.0)
    np.testing.assert_allclose(c.layer_q.widths, [0.5, 0.5])
    suite = ArmSetup("two_link", hand_tuned=False)
    tube = np.array(suite.gains("dnn")["tube"])
    s = suite.controller("dnn")
    assert (s.layer_q.size, s.layer_qv.size) == (49, 625)
    np.testing.assert_allclose(s.layer_q.centres.min(axis=0), tube[0])
    np.testing.assert_allclose(s.layer_qv.centres.max(axis=0), np.r_[tube[1], tube[3]])
    assert np.ndim(s.gamma_D) == 1
