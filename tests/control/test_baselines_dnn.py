"""Tests of the DNN (Ge–Lee–Harris RBF) baseline and its RBF layers."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.control.baselines import DNNController, RBFLayer
from nfdi.errors import ConfigError, ShapeError
from nfdi.sim import paper_experiment, simulate


def _state():
    x = np.array([0.4, -0.3, 0.8, -1.1])
    xd_k = np.array([0.6, -0.1, 0.5, -0.4])
    return x, xd_k, xd_k + 0.01, np.array([1.5, -2.0])


def test_rbf_grid_matches_formula():
    """A grid layer gives exp(−Σ((z − c)/w)²) at every centre, widths = spacing."""
    layer = RBFLayer.grid([-1.0, -2.0], [1.0, 2.0], 3)
    assert layer.size == 9
    np.testing.assert_allclose(layer.widths, [1.0, 2.0])
    z = np.array([0.3, -0.5])
    expected = np.exp(-(((z - layer.centres) / layer.widths) ** 2).sum(axis=1))
    np.testing.assert_allclose(layer(z), expected, rtol=1e-14)


def test_rbf_latin_hypercube_for_large_arm():
    """Latin-hypercube centres: stated count, inside the box, one per stratum in each axis."""
    lo, hi = -np.ones(12), np.ones(12)
    layer = RBFLayer.latin_hypercube(lo, hi, 256, seed=1)
    assert layer.size == 256 and layer.layout == "lhs"
    assert np.all(layer.centres >= lo) and np.all(layer.centres <= hi)
    strata = np.floor((layer.centres + 1.0) / 2.0 * 256).astype(int)
    assert all(len(set(strata[:, d])) == 256 for d in range(12))
    with pytest.raises(ConfigError, match="out of reach"):
        RBFLayer.grid(lo, hi, 5)


def test_for_box_uses_lhs_beyond_grid_reach():
    """A 6-joint DNN gets Latin-hypercube layers of the stated count."""
    c = DNNController.for_box(0.002, -np.ones(6), np.ones(6), -np.ones(6), np.ones(6),
                              lhs_count=128)
    assert c.layer_q.layout == "lhs" and c.layer_qv.layout == "lhs"
    assert c.layer_q.size == 128 and c.layer_qv.dim == 12
    u = c.step(0, np.zeros(12), np.full(12, 0.1), np.full(12, 0.1), np.zeros(6))
    assert u.shape == (6,) and np.all(np.isfinite(u))


def _one_update(c):
    """(u(1) − u(0) at the same state, the law's δ (Γ_D ξᵀξ q̈_rᵀq̈_r + Γ_C ξ_cᵀξ_c q̇_rᵀq̇_r +
    Γ_G ξᵀξ) r_f per joint, r_f) for controller ``c`` (its rates scalar or per joint)."""
    x, xd_k, xd_k1, qdd = _state()
    c.reset(x, xd_k)
    u0 = c.step(0, x, xd_k, xd_k1, qdd)
    u1 = c.step(1, x, xd_k, xd_k1, qdd)
    n, lam = 2, c.lam
    e, ed = xd_k[:n] - x[:n], xd_k[n:] - x[n:]
    r = ed + lam * e
    v_r, a_r = xd_k[n:] + lam * e, qdd + lam * ed
    xi, xc = c.layer_q(x[:n]), c.layer_qv(x)
    gain = c.delta * (c.gamma_D * (xi @ xi) * (a_r @ a_r) + c.gamma_C * (xc @ xc) * (v_r @ v_r)
                      + c.gamma_G * (xi @ xi))
    return u1 - u0, gain * r, r


def test_weight_update_sign_reduces_error():
    """One update changes τ at the same state by a positive multiple of r_f (the error)."""
    du, expected, r = _one_update(DNNController.two_link(0.02))
    np.testing.assert_allclose(du, expected, rtol=1e-12)
    assert np.all(du * r > 0)


def test_weight_update_one_step_reduces_plant_error(two_link):
    """After one update the plant's next r_fᵀ D r_f is smaller than with frozen weights."""
    x, xd_k, xd_k1, qdd = _state()
    delta = 0.001
    values = []
    for scale in (1.0, 0.0):
        c = DNNController.two_link(delta, gamma_D=13.0 * scale, gamma_C=12.0 * scale,
                                   gamma_G=25.0 * scale)
        c.reset(x, xd_k)
        c.step(0, x, xd_k, xd_k1, qdd)  # the update Ŵ(1) = Ŵ(0) + δ Ŵ̇(0)
        u = c.step(1, x, xd_k, xd_k1, qdd)  # τ with Ŵ(1) at the same state
        v1 = x[2:] + delta * two_link.forward_dynamics(x[:2], x[2:], u)
        q1 = x[:2] + delta * x[2:]
        r1 = (xd_k[2:] - v1) + c.lam * (xd_k[:2] - q1)
        values.append(r1 @ two_link.inertia(x[:2]) @ r1)
    assert values[0] < values[1]


def test_dnn_one_ms_stable_on_short_run(two_link):
    """The DNN at 1 ms stays bounded and its error falls on the paper's start (2 s)."""
    sc = paper_experiment(1).replace(duration=2.0, delta=0.001, disturbances=())
    res = simulate(two_link, DNNController.two_link(0.001), sc, progress=False)
    err = np.abs(res.q - res.q_d)
    assert np.all(np.isfinite(err)) and np.abs(res.qd).max() < 50
    assert err[-200:].max() < 0.5 * err[:10].max()
    assert set(res.diagnostics) == {"r_f", "u_nn", "u_fb", "u_robust", "D_hat_norm",
                                    "C_hat_norm", "G_hat_norm"}


def test_dnn_rejects_bad_input():
    """Layers of the wrong dimension and negative gains raise typed errors."""
    lq = RBFLayer.grid([-1.0, -1.0], [1.0, 1.0], 3)
    with pytest.raises(ShapeError, match="layer_qv"):
        DNNController(2, 0.02, lq, lq)
    with pytest.raises(ConfigError, match="K"):
        DNNController.two_link(0.02, K=-1.0)


def test_rates_per_joint_scale_each_row():
    """Γ per joint updates row k of D̂, Ĉ, Ĝ at Γ_k: the change of τ_k at the same state is
    δ (Γ_D,k ξᵀξ q̈_rᵀq̈_r + Γ_C,k ξ_cᵀξ_c q̇_rᵀq̇_r + Γ_G,k ξᵀξ) r_f,k; equal rates per joint
    give the scalar law's torques bit for bit."""
    rates = {"gamma_D": (13.0, 1.3), "gamma_C": (12.0, 0.6), "gamma_G": (25.0, 5.0)}
    c = DNNController.two_link(0.02, **rates)
    for key, value in rates.items():
        np.testing.assert_array_equal(getattr(c, key), value)
    du, expected, _ = _one_update(c)
    np.testing.assert_allclose(du, expected, rtol=1e-12)
    assert c.config()["gamma_D"] == [13.0, 1.3]
    x, xd_k, xd_k1, qdd = _state()
    scalar, per_joint = DNNController.two_link(0.02), DNNController.two_link(
        0.02, gamma_D=(13.0, 13.0), gamma_C=(12.0, 12.0), gamma_G=(25.0, 25.0))
    for ctrl in (scalar, per_joint):
        ctrl.reset(x, xd_k)
    for k in range(3):
        np.testing.assert_array_equal(scalar.step(k, x, xd_k, xd_k1, qdd),
                                      per_joint.step(k, x, xd_k, xd_k1, qdd))
    with pytest.raises(ConfigError, match="gamma_G must be ≥ 0 on every joint"):
        DNNController.two_link(0.02, gamma_G=(1.0, -1.0))


def test_covering_widths_put_every_probe_within_one_width():
    """RBFLayer.covering: the Latin-hypercube centres, widths κ × spacing (κ ≥ 1) with every
    probe point within one width of a centre, and the smallest such κ (one probe at exactly
    one width)."""
    from scipy.stats import qmc

    lo, hi = -np.ones(12), np.ones(12)
    plain = RBFLayer.latin_hypercube(lo, hi, 128, seed=3)
    cover = RBFLayer.covering(lo, hi, 128, seed=3, probes=512)
    np.testing.assert_array_equal(cover.centres, plain.centres)
    kappa = cover.widths / plain.widths
    assert np.all(kappa > 1.0) and np.ptp(kappa) < 1e-12
    probes = qmc.scale(qmc.LatinHypercube(d=12, seed=4).random(512), lo, hi)
    dist = np.sqrt((((probes[:, None] - cover.centres[None]) / cover.widths) ** 2).sum(-1))
    np.testing.assert_allclose(dist.min(axis=1).max(), 1.0, rtol=1e-9)
    with pytest.raises(ConfigError, match="lhs_widths"):
        DNNController.for_box(0.002, -np.ones(6), np.ones(6), -np.ones(6), np.ones(6),
                              lhs_widths="wide")
