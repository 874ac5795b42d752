"""DNFController against docs/src/theory.md §3–§6: algebra, learning law, closed loops."""

from __future__ import annotations

import dataclasses
import json
from types import SimpleNamespace

import numpy as np
import pytest

from nfdi.control.dnf import DIAGNOSTIC_KEYS, DNFController
from nfdi.control.gains import DNFGains
from nfdi.errors import ModelMismatchError, ShapeError
from nfdi.fuzzy import extract_sector_model

pytestmark = pytest.mark.roundoff  # diagnostics against the law's algebra at 1e-10–1e-14

DELTA = 0.02
X0 = np.array([1.0, 1.0, -0.5, -2.0])  # [q1, q2, q̇1, q̇2] of docs/src/theory.md §8


def paper_ref(t: float) -> np.ndarray:
    """x_d(t) = [q_d; q̇_d] of docs/src/theory.md §8."""
    return np.array(
        [
            0.5 * (np.sin(t) + np.sin(2 * t)),
            0.5 * (np.cos(3 * t) + np.cos(4 * t)),
            0.5 * (np.cos(t) + 2 * np.cos(2 * t)),
            -0.5 * (3 * np.sin(3 * t) + 4 * np.sin(4 * t)),
        ]
    )


def discrete_plant(robot, x: np.ndarray, u: np.ndarray, delta: float) -> np.ndarray:
    """docs/src/theory.md §1 with a ≡ 1: M(q) q̇(k+1) = [0, M − C] x + b + u, q(k+1) = q + δ q̇(k)."""
    n = robot.n
    q, v = x[:n], x[n:]
    D, C, g = robot.inertia(q), robot.coriolis(q, v), robot.gravity(q)
    v_next = v + delta * np.linalg.solve(D, u - C @ v - g)
    return np.concatenate([q + delta * v, v_next])


def run_discrete(robot, ctrl, steps: int, x0=X0, ref=paper_ref, delta=DELTA, on_step=None):
    """Closed loop of ``ctrl`` on the discrete model; returns states (steps+1, 2n), torques."""
    x = np.array(x0, dtype=float)
    ctrl.reset(x, ref(0.0))
    xs, us = [x], []
    for k in range(steps):
        u = ctrl.step(k, x, ref(k * delta), ref((k + 1) * delta))
        if on_step is not None:
            on_step(k, x, u)
        x = discrete_plant(robot, x, u, delta)
        xs.append(x)
        us.append(u)
    return np.array(xs), np.array(us)


def metric(lam: np.ndarray, x: np.ndarray, xd: np.ndarray) -> np.ndarray:
    """C (x − x_d) with C = [Λ, I]."""
    n = lam.size
    return lam * (x[:n] - xd[:n]) + (x[n:] - xd[n:])


def paper_layout(dM: np.ndarray, dA: np.ndarray, db: np.ndarray) -> np.ndarray:
    """Ŵ = [ΔM_1 … ΔM_m, ΔA_1 … ΔA_m, Δb_1 … Δb_m] (eq. (22)) from per-rule blocks."""
    return np.hstack([*dM, *dA, db.T])


def blend(theta, M, A, b, v, x):
    """Σ θ_i (M_i v + A_i x + b_i) with an explicit sum over rules (the test's oracle)."""
    return sum(t * (Mi @ v + Ai @ x + bi) for t, Mi, Ai, bi in zip(theta, M, A, b, strict=True))


@pytest.fixture(scope="module")
def model(two_link):
    return extract_sector_model(two_link, delta=DELTA, premises="paper")


@pytest.fixture(scope="module")
def priors(model):
    return model.rule_priors(fraction=0.5, seed=0)


def random_weights(model, seed: int, scale: float = 0.5):
    rng = np.random.default_rng(seed)
    m, n = model.n_rules, model.n
    dM = scale * rng.standard_normal((m, n, n))
    dA = scale * rng.standard_normal((m, n, 2 * n))
    db = scale * rng.standard_normal((m, n))
    return dM, dA, db


def test_control_terms_match_theory_and_identity(two_link, model, priors):
    """u_Ic, u_Ia, u_p follow §4–§5 and u_I + u_p = −Σθ(M⁰h̄ + A⁰x + b⁰) − ŴY (random Ŵ)."""
    gains = DNFGains.paper(r="exp", learning_law="off")
    ctrl = DNFController(model, priors, gains)
    dM, dA, db = random_weights(model, seed=3)
    W = paper_layout(dM, dA, db)
    lam, r, r0 = ctrl.resolved.lam, ctrl.resolved.r, ctrl.resolved.r0
    n = model.n
    M0, A0, b0 = priors.M, priors.A, priors.b
    checked = []

    def check(k, x, u):
        if k == 0:
            return
        d = ctrl.diagnostics()
        xd, xd1 = paper_ref(k * DELTA), paper_ref((k + 1) * DELTA)
        theta = model.firing_strengths(x)
        x_hat = d["x_hat"]
        S, S0 = metric(lam, x, xd), metric(lam, x_hat, xd)
        Cdd = metric(lam, xd, xd1)
        ald = lam * DELTA - 1.0
        h = ald * x[n:] + (1 - r) * S + Cdd
        h_bar = h + (r - r0) * S0
        h_hat = ald * x_hat[n:] + (1 - r0) * S0 + Cdd
        xt = x - x_hat
        Se = metric(lam, xt, np.zeros(2 * n))
        Y = np.concatenate([np.kron(theta, h_bar), np.kron(theta, x), theta])
        u_Ic = -blend(theta, M0, A0, b0, h_hat, x_hat)
        u_Ia = -blend(theta, dM, dA, db, h_hat, x_hat)
        v = ald * xt[n:] + (1 - r) * Se
        u_p = -blend(theta, M0 + dM, A0 + dA, 0 * b0, v, xt)
        scale = np.abs(u_Ic).max()
        np.testing.assert_allclose(d["u_Ic"], u_Ic, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(d["u_Ia"], u_Ia, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(d["u_p"], u_p, rtol=0, atol=1e-10 * scale)
        identity = -blend(theta, M0, A0, b0, h_bar, x) - W @ Y
        np.testing.assert_allclose(d["u_I"] + d["u_p"], identity, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(u, d["u_I"] + d["u_p"] + d["u_n"], rtol=0, atol=1e-10 * scale)
        assert np.abs(W @ Y).max() > 1e4 * 1e-10 * scale  # the random Ŵ matters
        assert np.abs(xt).max() > 1e-3  # x̂ ≠ x: u_p is exercised
        checked.append(k)

    ctrl_reset = ctrl.reset

    def reset_with_weights(x0, xd0):
        ctrl_reset(x0, xd0)
        ctrl.set_weights(W)

    ctrl.reset = reset_with_weights
    run_discrete(two_link, ctrl, 15, on_step=check)
    assert len(checked) == 14


@pytest.mark.parametrize("r_choice", ["r0", "exp"])
def test_tracking_metric_dynamics_with_exact_priors(two_link, model, r_choice):
    """Exact priors, Ŵ = 0, no u_n, on the §1 plant: S(k+1) = r S(k) − (r − r_0) S_0(k)."""
    gains = DNFGains.paper(r=r_choice, learning_law="off", use_un=False)
    ctrl = DNFController(model, model.exact_priors(), gains)
    S0s, clipped = [], []

    def record(k, x, u):
        S0s.append(ctrl.diagnostics()["S0"])
        clipped.append(ctrl.diagnostics()["premise_clipped"])

    xs, _ = run_discrete(two_link, ctrl, 150, on_step=record)
    lam, r, r0 = ctrl.resolved.lam, ctrl.resolved.r, ctrl.resolved.r0
    S = np.array([metric(lam, x, paper_ref(k * DELTA)) for k, x in enumerate(xs)])
    predicted = r * S[:-1] - (r - r0) * np.array(S0s)
    assert max(clipped) == 0  # inside the box: the T-S model is exact
    assert np.abs(S).max() > 1.0
    np.testing.assert_allclose(S[1:], predicted, rtol=0, atol=1e-9 * np.abs(S).max())


def test_dnf_state_follows_assigned_dynamics(two_link, model, priors):
    """S_0(k+1) = r_0 S_0(k) to round-off, whatever the plant does (eq. (15))."""
    ctrl = DNFController(model, priors, DNFGains.paper(alpha_M="estimate", r="exp"))
    S0s = []
    run_discrete(two_link, ctrl, 60, on_step=lambda k, x, u: S0s.append(ctrl.diagnostics()["S0"]))
    S0 = np.array(S0s)
    r0 = ctrl.resolved.r0
    assert np.abs(S0[0]).max() > 1.0
    np.testing.assert_allclose(S0[1:], r0 * S0[:-1], rtol=0, atol=1e-12)


def test_regressor_order_matches_weight_columns(two_link, model, priors):
    """Y has (3n+1)m entries ordered as Ŵ's columns: ŴY = Σθ_i(ΔM_i h̄ + ΔA_i x + Δb_i)."""
    ctrl = DNFController(model, priors, DNFGains.paper(r="exp", learning_law="off"))
    dM, dA, db = random_weights(model, seed=11)
    W = paper_layout(dM, dA, db)
    x = np.array([0.3, -0.7, 1.5, -2.5])
    ctrl.reset(np.array([0.2, -0.6, 1.0, -2.0]), paper_ref(0.0))
    ctrl.set_weights(W)
    np.testing.assert_array_equal(ctrl.weights, W)
    ctrl.step(0, x, paper_ref(0.0), paper_ref(DELTA))
    Y = ctrl.regressor
    n, m = model.n, model.n_rules
    assert Y.shape == ((3 * n + 1) * m,) == (224,)
    theta = model.firing_strengths(x)
    lam, r, r0 = ctrl.resolved.lam, ctrl.resolved.r, ctrl.resolved.r0
    S = metric(lam, x, paper_ref(0.0))
    S0 = metric(lam, ctrl.diagnostics()["x_hat"], paper_ref(0.0))
    h_bar = (lam * DELTA - 1) * x[n:] + (1 - r) * S + metric(lam, paper_ref(0.0), paper_ref(DELTA))
    h_bar = h_bar + (r - r0) * S0
    expected = blend(theta, dM, dA, db, h_bar, x)
    np.testing.assert_allclose(W @ Y, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("law", ["normalized", "printed"])
def test_learning_from_true_weights_does_not_drift(two_link, model, priors, law):
    """On the §1 plant, learning started at W_0 = true W (σ > 0) keeps Ŵ = W_0, S_e = 0."""
    true = model.rules  # the test may read the true consequents; the controller may not
    W_true = paper_layout(true.M - priors.M, true.A - priors.A, true.b - priors.b)
    gains = DNFGains.paper(alpha_M="estimate", learning_law=law, sigma=1e-3)
    ctrl = DNFController(model, priors, gains, W0=W_true)
    Se = []
    xs, _ = run_discrete(
        two_link, ctrl, 150, on_step=lambda k, x, u: Se.append(ctrl.diagnostics()["Se"])
    )
    drift = np.abs(ctrl.weights - W_true).max()
    assert drift <= 1e-9 * np.abs(W_true).max()
    assert np.abs(np.array(Se)).max() < 1e-8
    e = np.abs(xs[:, :2] - np.array([paper_ref(k * DELTA)[:2] for k in range(len(xs))]))
    assert e[-25:].max() < 0.05 * e[0].max()
    # control: from Ŵ = 0 the same loop does learn (the check above could fail)
    ctrl0 = DNFController(model, priors, gains)
    run_discrete(two_link, ctrl0, 20)
    assert np.abs(ctrl0.weights).max() > 1e-3


def test_true_consequents_are_never_read(two_link, model, priors):
    """Replacing the model's true consequents by NaN leaves every torque unchanged."""
    nan = model.rules.with_consequents(
        np.full(model.rules.M.shape, np.nan),
        np.full(model.rules.A.shape, np.nan),
        np.full(model.rules.b.shape, np.nan),
    )
    blind = dataclasses.replace(model, rules=nan)
    gains = DNFGains.paper(alpha_M="estimate")
    ctrl, ctrl_blind = DNFController(model, priors, gains), DNFController(blind, priors, gains)
    xs, us = run_discrete(two_link, ctrl, 40)
    ctrl_blind.reset(xs[0], paper_ref(0.0))
    for k in range(40):
        u = ctrl_blind.step(k, xs[k], paper_ref(k * DELTA), paper_ref((k + 1) * DELTA))
        np.testing.assert_array_equal(u, us[k])


@pytest.mark.parametrize(
    ("law", "regressor"),
    [("normalized", "previous"), ("printed", "previous"), ("normalized", "current")],
)
def test_learning_law_single_update(model, priors, law, regressor):
    """One update is η r S_e Yᵀ [/(1 + ‖Y‖²)] + σ (W_0 − Ŵ) with the chosen regressor (§6)."""
    rng = np.random.default_rng(5)
    W0 = 0.1 * rng.standard_normal((model.n, (3 * model.n + 1) * model.n_rules))
    gains = DNFGains.paper(
        alpha_M="estimate", learning_law=law, learning_regressor=regressor, sigma=1e-2
    )
    ctrl = DNFController(model, priors, gains, W0=W0)
    ctrl.reset(X0, paper_ref(0.0))
    x1 = X0 + np.array([0.01, -0.02, 0.3, -0.1])
    ctrl.step(0, X0, paper_ref(0.0), paper_ref(DELTA))
    Y_prev, W_before = ctrl.regressor, ctrl.weights
    ctrl.step(1, x1, paper_ref(DELTA), paper_ref(2 * DELTA))
    Se = ctrl.diagnostics()["Se"]
    Y = Y_prev if regressor == "previous" else ctrl.regressor
    r, eta = ctrl.resolved.r, ctrl.resolved.eta
    step = np.outer(eta * r * Se, Y)
    if law == "normalized":
        step /= 1.0 + Y @ Y
    expected = W_before + step + 1e-2 * (W0 - W_before)
    assert np.abs(Se).max() > 1e-3
    np.testing.assert_allclose(ctrl.weights, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("anti_windup", [True, False])
def test_anti_windup_freezes_learning_after_saturation(model, priors, anti_windup):
    """notify_saturation(True) freezes the next update when anti-windup is on (default)."""
    ctrl = DNFController(model, priors, DNFGains.paper(alpha_M="estimate", anti_windup=anti_windup))
    assert DNFGains().anti_windup
    ctrl.reset(X0, paper_ref(0.0))
    ctrl.step(0, X0, paper_ref(0.0), paper_ref(DELTA))
    ctrl.notify_saturation(True)
    W_before = ctrl.weights
    x1 = X0 + np.array([0.01, -0.02, 0.3, -0.1])
    ctrl.step(1, x1, paper_ref(DELTA), paper_ref(2 * DELTA))
    frozen = ctrl.diagnostics()["learning_frozen"]
    unchanged = np.array_equal(ctrl.weights, W_before)
    assert frozen is anti_windup and unchanged is anti_windup
    ctrl.notify_saturation(False)
    W_before = ctrl.weights
    ctrl.step(2, x1 + 0.01, paper_ref(2 * DELTA), paper_ref(3 * DELTA))
    assert not ctrl.diagnostics()["learning_frozen"]
    assert not np.array_equal(ctrl.weights, W_before)


@pytest.mark.parametrize("denominator", ["printed", "derived"])
def test_vsc_term_and_sector(model, priors, denominator):
    """u_n = −p_a h sat(S_e / A), A_l = α_M (p + h)² p_a / (2 r_l (h or h − p)) (eqs. (23)–(24))."""
    gains = DNFGains.paper(
        sector_denominator=denominator, weight_bound=0.5, vsc_gain=4.0, vsc_adaptation="constant"
    )
    ctrl = DNFController(model, priors, gains)
    ctrl.reset(X0, paper_ref(0.0))
    ctrl.step(0, X0, paper_ref(0.0), paper_ref(DELTA))
    hits = set()
    for k, dx in enumerate([np.array([1e-4, 0.0, 2e-4, 1e-4]), np.array([0.4, -0.3, 3.0, -2.0])]):
        x = ctrl.dnf_state + dx  # S_e = C dx
        ctrl.step(k + 1, x, paper_ref((k + 1) * DELTA), paper_ref((k + 2) * DELTA))
        d, Y = ctrl.diagnostics(), ctrl.regressor
        p_a = np.abs(Y).sum()
        den = 2 * ctrl.resolved.r * (4.0 if denominator == "printed" else 4.0 - 0.5)
        A = 0.01 * (0.5 + 4.0) ** 2 * p_a / den
        np.testing.assert_allclose(d["sector"], A, rtol=1e-12)
        u_n = -p_a * 4.0 * np.clip(d["Se"] / A, -1, 1)
        np.testing.assert_allclose(d["u_n"], u_n, rtol=0, atol=1e-12 * p_a * 4.0)
        assert d["sector_hit"] == bool(np.any(np.abs(d["Se"]) > A))
        assert (d["p"], d["h"]) == (0.5, 4.0)
        hits.add(d["sector_hit"])
    assert hits == {False, True}  # both branches of sat() were exercised


def test_weight_bound_and_gain_adaptation(two_link, model, priors):
    """Adaptive p, h grow by 1/α_0 outside the sector and shrink by α_0 inside (clipped)."""
    g = DNFGains.paper()
    ctrl = DNFController(model, priors, g)
    rec = []
    run_discrete(two_link, ctrl, 80, on_step=lambda k, x, u: rec.append(ctrl.diagnostics()))
    p = np.array([d["p"] for d in rec] + [ctrl.weight_bound])
    h = np.array([d["h"] for d in rec] + [ctrl.vsc_gain])
    hit = np.array([d["sector_hit"] for d in rec])
    assert hit.any() and p[0] == g.weight_bound_min and h[0] == g.vsc_gain_min
    p_exp = np.where(hit, np.minimum(p[:-1] / 0.999, 2.5), np.maximum(p[:-1] * 0.999, 0.02))
    h_exp = np.where(hit, np.minimum(h[:-1] / 0.999, 16.5), np.maximum(h[:-1] * 0.999, 2.5))
    np.testing.assert_allclose(p[1:], p_exp, rtol=1e-14)
    np.testing.assert_allclose(h[1:], h_exp, rtol=1e-14)
    assert p.max() > g.weight_bound_min
    const = DNFController(model, priors, g.replace(vsc_adaptation="constant"))
    run_discrete(two_link, const, 20)
    assert (const.weight_bound, const.vsc_gain) == (0.02, 2.5)


def test_diagnostics_config_and_theta_source(two_link, model, priors):
    """Diagnostics keep keys/shapes every step; config() is JSON; θ can come from x̂."""
    seen = []

    class Spy:
        def __init__(self, inner):
            self.inner = inner

        def __getattr__(self, name):
            return getattr(self.inner, name)

        def premise_values(self, x):
            seen.append(np.array(x))
            return self.inner.premise_values(x)

    ctrl = DNFController(Spy(model), priors, DNFGains.paper(theta_source="dnf"))
    shapes = []

    def record(k, x, u):
        d = ctrl.diagnostics()
        assert tuple(d) == DIAGNOSTIC_KEYS
        shapes.append({key: np.shape(v) for key, v in d.items()})
        np.testing.assert_array_equal(seen[-1], d["x_hat"])

    run_discrete(two_link, ctrl, 10, on_step=record)
    assert all(s == shapes[0] for s in shapes)
    n = model.n
    assert shapes[0]["x_hat"] == (2 * n,) and shapes[0]["u_n"] == (n,) and shapes[0]["p"] == ()
    cfg = json.loads(json.dumps(ctrl.config()))
    assert cfg["gains"]["theta_source"] == "dnf" and cfg["resolved"]["lam"] == [23.0, 25.0]
    assert cfg["n_weights"] == n * 224 and cfg["resolved"]["alpha_M"] == 0.01
    assert ctrl.dnf_error.shape == (n,) and ctrl.dnf_state.shape == (2 * n,)


def test_bad_inputs_raise_typed_errors(two_link, model, priors):
    """Wrong shapes, mismatched priors and a foreign δ raise ShapeError / ModelMismatchError."""
    ctrl = DNFController(model, priors)
    ctrl.reset(X0, paper_ref(0.0))
    with pytest.raises(ShapeError, match="shape"):
        ctrl.step(0, X0[:3], paper_ref(0.0), paper_ref(DELTA))
    other = extract_sector_model(two_link, delta=0.01, premises="paper")
    with pytest.raises(ModelMismatchError, match="δ"):
        DNFController(other, other.rule_priors(), DNFGains.paper())
    bad = SimpleNamespace(M=priors.M[:4], A=priors.A[:4], b=priors.b[:4])
    with pytest.raises(ModelMismatchError, match="priors.M"):
        DNFController(model, bad)
    with pytest.raises(ShapeError, match="W0"):
        DNFController(model, priors, W0=np.zeros((2, 3)))


def test_two_link_paper_loop_converges(two_link, model, priors):
    """The default law tracks the paper's reference on the shipped arm (simulate, 12 s)."""
    from nfdi.sim import paper_experiment, simulate

    scenario = dataclasses.replace(paper_experiment(1), duration=12.0, disturbances=())
    result = simulate(two_link, DNFController(model, priors, DNFGains.tuned()), scenario)
    err = result.q - result.q_d
    rms = lambda mask: np.sqrt((err[mask] ** 2).mean(axis=0))  # noqa: E731
    early, late = rms(result.t < 2.0), rms(result.t >= 10.0)
    assert np.all(late < 0.2 * early)
    assert np.all(late < 0.01)


def test_panda7_tracks_with_saturation(panda7):
    """Panda-7 (additive rules, physical priors, δ = 5 ms, saturated at its effort limits)."""
    from nfdi.sim import Scenario, SinusoidReference, simulate

    delta = 0.005
    model = extract_sector_model(panda7, delta=delta, samples=1024, seed=0)
    assert model.structure == "additive" and model.n == 7
    mid = 0.5 * (panda7.position_lower + panda7.position_upper)
    ref = SinusoidReference(
        amplitudes=0.2 * np.ones(7), frequencies=np.linspace(0.8, 1.4, 7), offsets=mid
    )
    qd0, vd0, _ = ref(0.0)
    gains = DNFGains(lam=10.0, r0=0.95, r="exp", eta=15.0, alpha_M="estimate", delta=delta)
    ctrl = DNFController(model, model.physical_priors(0.5, seed=0), gains)
    scenario = Scenario(
        duration=3.0,
        delta=delta,
        plant_step=0.001,
        reference=ref,
        x0=tuple(np.concatenate([qd0 + 0.3, vd0])),
        saturate=True,
    )
    result = simulate(panda7, ctrl, scenario)
    err = np.abs(result.q - result.q_d).max(axis=1)
    assert np.all(np.isfinite(result.q)) and np.all(np.abs(result.u) <= panda7.effort_limit)
    assert err[result.t >= 2.5].max() < 0.05 * err[0]
    assert err[result.t >= 2.5].max() < err[(result.t >= 0.5) & (result.t < 1.0)].max()


def test_bad_priors_and_weights_are_config_errors(model, priors):
    """Priors that are not a rule base, or non-finite weights, raise ConfigError."""
    from nfdi.errors import ConfigError

    with pytest.raises(ConfigError, match="priors must be a RuleBase"):
        DNFController(model, None, DNFGains.tuned())
    ctrl = DNFController(model, priors, DNFGains.tuned())
    W = np.zeros((model.n, (3 * model.n + 1) * model.n_rules))
    W[0, 0] = np.nan
    with pytest.raises(ConfigError, match="non-finite"):
        ctrl.set_weights(W)


def test_eta_auto_scales_with_each_joints_inverse_inertia(model):
    """eta="auto": η_l = κ / (r_l α_M,l), α_M,l = δ max (D⁻¹)_ll over the box samples."""
    alpha = np.asarray(model.alpha_M_joints)
    D = [model.robot.inertia(x[:2]) for x in model.box.sample(512, seed=3)]
    sampled = model.delta * np.max([np.diag(np.linalg.inv(d)) for d in D], axis=0)
    assert np.all(sampled <= alpha * (1 + 1e-9)) and np.all(sampled >= 0.8 * alpha)
    res = DNFGains.tuned(eta="auto", eta_scale=0.5).resolve(
        2, model.delta, model.alpha_M_estimate, alpha_M_joints=alpha)
    np.testing.assert_allclose(res.eta, 0.5 / (res.r * alpha))


@pytest.mark.parametrize("name", ["xarm7", "ur10"])
def test_default_gains_track_arms_with_light_wrists(name):
    """DNFGains() (eta="auto") tracks xArm7 / UR10 (saturated, physical priors) for 2 s;
    the same gains with a fixed η = 15 diverge, within 50 ms with the paper's DNF state after
    a clip (the wrist's (M⁻¹)_ll is 10-40x the arm's)."""
    from nfdi.errors import DivergenceError
    from nfdi.robot import Robot
    from nfdi.sim import Scenario, SinusoidReference, simulate

    robot = Robot.from_example(name)
    model = extract_sector_model(robot, delta=0.005, samples=1024, seed=0)
    mid = 0.5 * (robot.position_lower + robot.position_upper)
    ref = SinusoidReference(np.full(robot.n, 0.3), np.full(robot.n, 1.0),
                            phases=np.linspace(0, np.pi / 2, robot.n), offsets=mid)
    q0, v0, _ = ref(0.0)
    scenario = Scenario(duration=2.0, delta=0.005, x0=np.concatenate([q0 + 0.1, v0]),
                        reference=ref, saturate=True)
    priors = model.physical_priors(0.5, 0)
    result = simulate(robot, DNFController(model, priors, DNFGains()), scenario)
    err = np.abs(result.q - result.q_d)
    assert err[0].max() == pytest.approx(0.1)
    assert err[result.t > 1.5].max() < 0.01  # from 0.1 rad to below 10 mrad
    with pytest.raises(DivergenceError) as info:  # the paper's DNF state after a clip
        simulate(robot, DNFController(model, priors, DNFGains(eta=15.0, after_clip="assigned")),
                 scenario)
    assert info.value.partial_result.t[-1] < 0.05
    with pytest.raises(DivergenceError):  # re-aligned after each clip: later (70 ms on UR10)
        simulate(robot, DNFController(model, priors, DNFGains(eta=15.0)), scenario)
