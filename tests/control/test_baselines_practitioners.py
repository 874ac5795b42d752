"""The practitioners' baselines (docs/src/theory.md §9.12) against a hand-written oracle.

The oracle is the constant-inertia arm of tests/conftest.py in a horizontal plane: D constant
(written out by hand below), C ≡ 0, g ≡ 0, so a torque held over a period moves it exactly as
q(k+1) = q + δ q̇ + ½ δ² D⁻¹ (u + d), q̇(k+1) = q̇ + δ D⁻¹ (u + d) (RK4 is exact on it). Each
law is written out in numpy beside that plant and the closed loop is compared with
:func:`nfdi.sim.simulate` step by step. The controllers that use a model know a heavier
link 2 (1.5 kg for 1 kg): their known D̂ is written out by hand too.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import constant_inertia_urdf

from nfdi.control.baselines import (
    ComputedTorqueDOBController,
    ComputedTorqueIntegralController,
    PIDGravityController,
    SlidingModeController,
    TimeDelayController,
)
from nfdi.control.baselines.disturbance_observer import observer_radius
from nfdi.control.baselines.integral import ClampedIntegral
from nfdi.control.baselines.time_delay import lowpass_bandwidth
from nfdi.errors import ConfigError, ShapeError
from nfdi.sim import Disturbance, Scenario, SinusoidReference, simulate

DELTA, STEPS = 0.01, 150
#: D of the constant arm: link 1 I_zz = 0.03; link 2 I_zz = 0.015 with its 1 kg 0.5 m out
D = np.array([[0.03 + 0.015 + 1.0 * 0.5**2, 0.015], [0.015, 0.015]])
#: D̂ of the same arm with a 1.5-kg link 2 (the model the controllers know)
D_HAT = np.array([[0.03 + 0.015 + 1.5 * 0.5**2, 0.015], [0.015, 0.015]])
DIST = np.array([0.4, -0.05])  # τ_dis (N·m), on from t = 0
REF = SinusoidReference([0.3, 0.2], [1.0, 2.0])
X0 = np.array([0.1, -0.1, 0.0, 0.0])


@pytest.fixture(scope="module")
def heavy_arm():
    """The constant arm with a 1.5-kg link 2 (the controllers' known model)."""
    from nfdi.robot import Robot

    urdf = constant_inertia_urdf("0 0 1").replace('name="link2"><inertial><origin xyz="0 0 0"/>'
                                                  '<mass value="1.0"/>',
                                                  'name="link2"><inertial><origin xyz="0 0 0"/>'
                                                  '<mass value="1.5"/>')
    return Robot.from_urdf_string(urdf)


def _scenario():
    return Scenario(duration=STEPS * DELTA, delta=DELTA, plant_step=0.001, x0=tuple(X0),
                    reference=REF, saturate=False,
                    disturbances=(Disturbance(0.0, STEPS * DELTA, tuple(DIST)),))


def _oracle_loop(law):
    """The closed loop of ``law(k, q, v, q_d, v_d, a_d) -> u`` on the exact constant plant."""
    q, v = X0[:2].copy(), X0[2:].copy()
    qs = [q.copy()]
    for k in range(STEPS):
        q_d, v_d, a_d = REF(k * DELTA)
        u = law(k, q, v, q_d, v_d, a_d)
        acc = np.linalg.solve(D, u + DIST)
        q, v = q + DELTA * v + 0.5 * DELTA**2 * acc, v + DELTA * acc
        qs.append(q.copy())
    return np.array(qs)


def _compare(plant, controller, law):
    res = simulate(plant, controller, _scenario(), progress=False)
    expected = _oracle_loop(law)
    # both are exact on this plant: they differ by the round-off of 150 steps
    np.testing.assert_allclose(res.q, expected, rtol=0, atol=1e-9)
    return res


def test_hand_written_inertia_is_the_arm_s(constant_arm, heavy_arm):
    """The oracle's D and D̂ are Pinocchio's (anywhere: they are constant)."""
    q = np.array([0.7, -1.2])
    np.testing.assert_allclose(constant_arm.inertia(q), D, atol=1e-12)
    np.testing.assert_allclose(heavy_arm.inertia(q), D_HAT, atol=1e-12)
    np.testing.assert_allclose(heavy_arm.gravity(q), 0.0, atol=1e-12)


def test_pid_gravity_matches_the_hand_loop(constant_arm, heavy_arm):
    """τ = ĝ − K_p e − K_d ė − K_i z with z(k+1) = clip(z + δ e) (ĝ = 0 on this arm)."""
    kp, kd, ki = np.array([30.0, 3.0]), np.array([4.0, 0.4]), np.array([40.0, 4.0])
    z_max = 0.1 * kp / ki
    z = np.zeros(2)

    def law(k, q, v, q_d, v_d, a_d):
        nonlocal z
        e = q - q_d
        u = -kp * e - kd * (v - v_d) - ki * z
        z = np.clip(z + DELTA * e, -z_max, z_max)
        return u

    ctrl = PIDGravityController(heavy_arm, DELTA, kp=kp, kd=kd, ki=ki)
    res = _compare(constant_arm, ctrl, law)
    assert np.abs(res.diagnostics["integral"]).max() > 0  # the integral did act


def test_ct_integral_matches_the_hand_loop(constant_arm, heavy_arm):
    """τ = D̂ (q̈_d − K_v ė − K_p e − K_i z) (Ĉ = ĝ = 0 on this arm)."""
    w, kappa = 8.0, 0.3
    z = np.zeros(2)

    def law(k, q, v, q_d, v_d, a_d):
        nonlocal z
        e = q - q_d
        u = D_HAT @ (a_d - 2 * w * (v - v_d) - w**2 * e - kappa * w**3 * z)
        z = np.clip(z + DELTA * e, -0.1 / (kappa * w), 0.1 / (kappa * w))
        return u

    ctrl = ComputedTorqueIntegralController(heavy_arm, DELTA, kp=w**2, kv=2 * w,
                                            ki=kappa * w**3)
    _compare(constant_arm, ctrl, law)


def test_ct_dob_matches_the_hand_loop_and_estimates_the_disturbance(constant_arm, heavy_arm):
    """σ(k) = σ + δ (u(k−1) + r(k−1)), r = K_O (D̂ q̇ − D̂ q̇₀ − σ), τ = D̂ a_ct − r; the
    estimate r settles on what the model misses, D̂ q̈ − u."""
    w, k_o = 8.0, np.array([30.0, 20.0])
    state = {"sigma": np.zeros(2), "r": np.zeros(2), "u": None, "p0": D_HAT @ X0[2:]}

    def law(k, q, v, q_d, v_d, a_d):
        if state["u"] is not None:
            state["sigma"] = state["sigma"] + DELTA * (state["u"] + state["r"])
            state["r"] = k_o * (D_HAT @ v - state["p0"] - state["sigma"])
        u = D_HAT @ (a_d - 2 * w * (v - v_d) - w**2 * (q - q_d)) - state["r"]
        state["u"] = u
        return u

    ctrl = ComputedTorqueDOBController(heavy_arm, DELTA, kp=w**2, kv=2 * w, omega_q=k_o)
    res = _compare(constant_arm, ctrl, law)
    # what the model misses at the end: D̂ q̈ − u with q̈ = D⁻¹ (u + d)
    u = res.u[-1]
    missed = D_HAT @ np.linalg.solve(D, u + DIST) - u
    assert np.allclose(res.diagnostics["disturbance"][-1], missed, atol=0.05 * np.abs(DIST).max())


def test_momentum_observer_is_a_first_order_filter_on_an_exact_model(constant_arm):
    """With D̂ = D and no control, r(k) = d (1 − (1 − ω_Q δ)^k) exactly."""
    w_q = np.array([25.0, 40.0])
    ctrl = ComputedTorqueDOBController(constant_arm, DELTA, kp=1e-6, kv=1e-6, omega_q=w_q)
    sc = Scenario(duration=0.3, delta=DELTA, plant_step=0.001, x0=(0.0, 0.0, 0.0, 0.0),
                  reference=SinusoidReference([0.0, 0.0], [1.0, 1.0]), saturate=False,
                  disturbances=(Disturbance(0.0, 0.3, tuple(DIST)),))
    res = simulate(constant_arm, ctrl, sc, progress=False)
    r = res.diagnostics["disturbance"]
    k = np.arange(len(r))[:, None]
    # the law feeds −r back: the filter sees d + (the tiny PD's torque), r → d geometrically
    closed = DIST * (1 - (1 - w_q * DELTA) ** k)
    np.testing.assert_allclose(r, closed, atol=1e-4 * np.abs(DIST).max())


def test_observer_radius_is_the_loop_s_spectral_radius(constant_arm, heavy_arm):
    """ρ(I − δ K_O D̂ D⁻¹), by hand, and > 1 once δ K_O is too large for D̂ D⁻¹."""
    k_o = np.array([50.0, 50.0])
    by_hand = np.max(np.abs(np.linalg.eigvals(
        np.eye(2) - DELTA * np.diag(k_o) @ D_HAT @ np.linalg.inv(D))))
    got = observer_radius(heavy_arm, constant_arm, DELTA, k_o, [np.zeros(2)])
    assert got == pytest.approx(by_hand, rel=1e-12)
    assert observer_radius(heavy_arm, constant_arm, DELTA, 4 * k_o, [np.zeros(2)]) > 1


def test_tdc_matches_the_hand_loop(constant_arm):
    """τ(k) = u(k−1) + M̄ (a_ct − (q̇(k) − q̇(k−1))/δ), τ(0) = M̄ a_ct."""
    w, mbar = 8.0, np.array([0.15, 0.008])
    last = {"u": np.zeros(2), "v": None}

    def law(k, q, v, q_d, v_d, a_d):
        a = a_d - 2 * w * (v - v_d) - w**2 * (q - q_d)
        acc = np.zeros(2) if last["v"] is None else (v - last["v"]) / DELTA
        u = last["u"] - mbar * acc + mbar * a
        last["u"], last["v"] = u, v.copy()
        return u

    ctrl = TimeDelayController(2, DELTA, mbar=mbar, kp=w**2, kv=2 * w)
    _compare(constant_arm, ctrl, law)


def test_tdc_lowpass_matches_the_hand_loop(constant_arm):
    """ĥ_f(k) = ĥ_f(k−1) + α (u(k−1) − M̄ q̈(k−1) − ĥ_f(k−1)), τ = ĥ_f + M̄ a_ct,
    α = 1 − e^(−ω_f δ)."""
    w, mbar, w_f = 8.0, np.array([0.15, 0.008]), np.array([16.0, 30.0])
    alpha = 1 - np.exp(-w_f * DELTA)
    last = {"u": np.zeros(2), "v": None, "h": np.zeros(2)}

    def law(k, q, v, q_d, v_d, a_d):
        a = a_d - 2 * w * (v - v_d) - w**2 * (q - q_d)
        acc = np.zeros(2) if last["v"] is None else (v - last["v"]) / DELTA
        last["h"] = last["h"] + alpha * (last["u"] - mbar * acc - last["h"])
        u = last["h"] + mbar * a
        last["u"], last["v"] = u, v.copy()
        return u

    ctrl = TimeDelayController(2, DELTA, mbar=mbar, kp=w**2, kv=2 * w, lowpass=w_f)
    res = _compare(constant_arm, ctrl, law)
    unfiltered = simulate(constant_arm, TimeDelayController(2, DELTA, mbar=mbar, kp=w**2,
                                                            kv=2 * w), _scenario(),
                          progress=False)
    assert np.max(np.abs(res.q - unfiltered.q)) > 1e-4  # the filter changed the run


def test_tdc_without_lowpass_is_the_classical_law_exactly():
    """lowpass None, 0 or (0, 0): the same torques as ĥ = u(k−1) − M̄ q̈(k−1), bit for bit."""
    rng = np.random.default_rng(3)
    states = rng.normal(size=(20, 4))
    refs = rng.normal(size=(21, 4))
    mbar, kp, kv = np.array([0.15, 0.008]), 64.0, 16.0
    u, v_last = np.zeros(2), None
    classical = []
    for k in range(20):
        x, xd = states[k], refs[k]
        a = (refs[k + 1, 2:] - xd[2:]) / DELTA - kv * (x[2:] - xd[2:]) - kp * (x[:2] - xd[:2])
        acc = np.zeros(2) if v_last is None else (x[2:] - v_last) / DELTA
        u = (u - mbar * acc) + mbar * a
        v_last = x[2:].copy()
        classical.append(u)
    for lowpass in (None, 0.0, (0.0, 0.0)):
        ctrl = TimeDelayController(2, DELTA, mbar=mbar, kp=kp, kv=kv, lowpass=lowpass)
        ctrl.reset(states[0], refs[0])
        got = []
        for k in range(20):
            qdd_d = (refs[k + 1, 2:] - refs[k, 2:]) / DELTA
            got.append(ctrl.law(k, states[k], refs[k], refs[k + 1], qdd_d))
            ctrl.notify_applied(got[-1], False)
        np.testing.assert_array_equal(np.array(got), np.array(classical))
        assert ctrl.lowpass is None


def test_tdc_lowpass_step_response_is_the_zoh_closed_form():
    """A unit step of u(k−1) from k = 1 at rest: ĥ_f(k) = 1 − (1 − α)^k = 1 − e^(−ω_f δ k)."""
    w_f = np.array([5.0, 40.0])
    ctrl = TimeDelayController(2, DELTA, mbar=0.1, kp=1.0, kv=1.0, lowpass=w_f)
    x, xd = np.array([0.0, 0.0, 0.3, -0.2]), np.array([0.0, 0.0, 0.3, -0.2])
    ctrl.reset(x, xd)
    got = []
    for k in range(30):  # constant velocity, no error, q̈_d = 0: ĥ(k) = u(k−1)
        ctrl.law(k, x, xd, xd, np.zeros(2))
        got.append(ctrl.diagnostics()["estimate"])
        ctrl.notify_applied(np.ones(2), False)
    k = np.arange(30)[:, None]
    np.testing.assert_allclose(np.array(got), 1 - np.exp(-w_f * DELTA * k), rtol=0, atol=1e-14)


def test_tdc_lowpass_rule_and_bad_bandwidths():
    """ω_f = min(2 sqrt(K_p), 0.5/δ); a negative, NaN or misshapen ω_f names lowpass (ω_f)."""
    np.testing.assert_allclose(lowpass_bandwidth([100.0, 1e6], DELTA), [20.0, 50.0])
    for bad in (-1.0, np.nan, (1.0, np.inf)):
        with pytest.raises(ConfigError, match=r"lowpass \(ω_f\)"):
            TimeDelayController(2, DELTA, lowpass=bad)
    with pytest.raises(ShapeError, match=r"lowpass \(ω_f\)"):
        TimeDelayController(2, DELTA, lowpass=(1.0, 2.0, 3.0))


def test_registry_tdc_filters_by_the_rule():
    """The registry's tdc low-passes at the rule's ω_f of its K_p; lowpass=0 is the old law."""
    from nfdi.study import ArmSetup, build_controller

    arm = ArmSetup("two_link")
    ctrl = build_controller("tdc", arm)
    np.testing.assert_allclose(ctrl.lowpass, lowpass_bandwidth(ctrl.kp, ctrl.delta),
                               rtol=1e-15)
    assert build_controller("tdc", arm, lowpass=0).lowpass is None


def test_smc_matches_the_hand_loop(constant_arm, heavy_arm):
    """τ = D̂ (q̈_d − Λ ė) − k sat((ė + Λ e)/φ)."""
    lam, k_sw, phi = np.array([8.0, 6.0]), np.array([2.0, 0.2]), np.array([0.05, 0.08])

    def law(k, q, v, q_d, v_d, a_d):
        e, ed = q - q_d, v - v_d
        return D_HAT @ (a_d - lam * ed) - k_sw * np.clip((ed + lam * e) / phi, -1, 1)

    ctrl = SlidingModeController(heavy_arm, DELTA, lam=lam, k=k_sw, phi=phi)
    res = _compare(constant_arm, ctrl, law)
    s = res.diagnostics["s"]
    assert np.any(np.abs(s) > phi) and np.any(np.abs(s) < phi)  # both regimes were visited


def test_clamped_integral_clamps_and_freezes_the_clipped_joints():
    """z += δ e up to ±z_max; a joint clipped at the last step keeps its z."""
    integ = ClampedIntegral(2, 0.1, np.array([0.25, 1.0]))
    for _ in range(4):
        integ.value_and_advance(np.array([1.0, 1.0]))
    np.testing.assert_allclose(integ.z, [0.25, 0.4])  # joint 1 at its clamp
    integ.notify_applied(np.array([5.0, 1.0]), np.array([2.0, 1.0]))  # joint 1 clipped
    z = integ.value_and_advance(np.array([1.0, -1.0]))
    np.testing.assert_allclose(z, [0.25, 0.4])
    np.testing.assert_allclose(integ.z, [0.25, 0.3])


def test_bad_gains_are_named(heavy_arm):
    """A non-positive gain or an observer bandwidth at ω_Q δ ≥ 2 names the parameter."""
    with pytest.raises(ConfigError, match="ki"):
        PIDGravityController(heavy_arm, DELTA, ki=-1.0)
    with pytest.raises(ConfigError, match="omega_q"):
        ComputedTorqueDOBController(heavy_arm, DELTA, omega_q=250.0)
    with pytest.raises(ConfigError, match="phi"):
        SlidingModeController(heavy_arm, DELTA, phi=0.0)
