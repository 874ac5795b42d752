"""The gain rule (nfdi.study.gain_rule) and its presets (nfdi.study.presets)."""

import numpy as np
import pytest

from nfdi.control.gains import DNFGains
from nfdi.errors import ConfigError
from nfdi.study.gain_rule import ArmScales, base_bandwidth, derive_gains, rescale_gains
from nfdi.study.presets import rule_gains
from nfdi.study.setup import ArmSetup

# the gain entries of each controller's config() that the rule sets
_GAIN_KEYS = {
    "dnn": ("lam", "K", "k_s", "eps", "gamma_D", "gamma_C", "gamma_G", "layer_q", "layer_qv"),
    "dnn-1ms": ("lam", "K", "k_s", "eps", "gamma_D", "gamma_C", "gamma_G", "layer_q",
                "layer_qv", "delta"),
    "ct-exact": ("kp", "kv"), "ct-perturbed": ("kp", "kv"),
    "dct-exact": ("lam", "r"), "dct-perturbed": ("lam", "r"),
    "pd-g": ("kp", "kd"),
    "slotine-li": ("lam", "kd", "gamma"), "slotine-li-1ms": ("lam", "kd", "gamma", "delta"),
}


def _scales(m, effort, gravity=None, rows=None):
    n = len(m)
    z = np.zeros(n)
    return ArmScales("toy", np.array(m, float), np.array(effort, float),
                     np.zeros(n) if gravity is None else np.array(gravity, float),
                     np.ones(10 * n), z - 1, z + 1, z - 2, z + 2,
                     None if rows is None else np.array(rows, float))


def test_two_link_dnf_gains_are_the_shipped_tuned_set():
    """At δ = 0.02 s the rule gives DNFGains.tuned() exactly on the shipped arm."""
    assert ArmSetup("two_link").gains("dnf")["gains"] == DNFGains.tuned()
    assert ArmSetup.paper().controller("dnf").gains == DNFGains.tuned()


def _class_defaults(name, robot):
    """The baseline built with its own two-link defaults (the comparison's gains)."""
    import nfdi.control.baselines as bl

    delta = 0.001 if name.endswith("-1ms") else 0.02
    if name.startswith("dnn"):
        return bl.DNNController.two_link(delta)
    if name.startswith("ct-"):
        return bl.ComputedTorqueController(robot, delta)
    if name.startswith("dct-"):
        return bl.DiscreteComputedTorqueController(robot, delta)
    if name == "pd-g":
        return bl.PDGravityController(robot, delta)
    return bl.SlotineLiController(robot, delta, robot.inertial_parameters())


@pytest.mark.parametrize("name", sorted(_GAIN_KEYS))
def test_two_link_baseline_gains_are_the_comparisons(name):
    """Every baseline built from the presets has its class's two-link gains (what the paper
    comparison ran with before the rule existed), on ArmSetup("two_link") and on the paper's."""
    theirs = _class_defaults(name, ArmSetup("two_link").robot).config()
    for arm in (ArmSetup("two_link"), ArmSetup.paper()):
        ours = arm.controller(name, seed=3).config()
        for key in _GAIN_KEYS[name]:
            assert np.array_equal(np.asarray(ours[key], dtype=object),
                                  np.asarray(theirs[key], dtype=object)), key


def test_explicit_preset_rescales_with_the_base_bandwidth():
    """Halving δ doubles ω (sampling bound): CT K_p × 4, K_v × 2 on the two-link arm."""
    arm = ArmSetup("two_link", delta=0.01)
    ct = arm.gains("ct-exact")
    assert ct["kp"] == (400.0, 400.0) and ct["kv"] == (40.0, 40.0)
    dnf = arm.gains("dnf")["gains"]
    assert dnf.lam == (46.0, 50.0) and dnf.delta == 0.01
    assert dnf.r0 == pytest.approx((0.091, 0.091))  # r0^(ρ δ/δ0) = r0 at ρ = 2, δ/δ0 = 1/2


def test_aliases_get_their_own_tuned_scale():
    """ct-exact and ct-perturbed are tuned apart (ur5: 2 vs 1.414); the -1ms variants take
    their base controller's gains at the arm's δ."""
    from nfdi.study.presets import TUNED

    arm = ArmSetup("ur5")
    ratio = np.array(arm.gains("ct-exact")["kv"]) / np.array(arm.gains("ct-perturbed")["kv"])
    expected = TUNED["ur5"]["ct-exact"]["scale"] / TUNED["ur5"]["ct-perturbed"]["scale"]
    np.testing.assert_allclose(ratio, expected, rtol=2e-3)  # 4 significant digits
    assert arm.gains("dnn-1ms") == arm.gains("dnn")
    assert arm.controller("dnn-1ms").delta == 0.001


def test_base_bandwidth_is_the_smaller_of_sampling_and_effort_bounds():
    """ω = min(1/(5δ), sqrt((τ − |g|)/(m e_ref))), with 10 % of τ kept under heavy gravity."""
    arm = _scales([1.0, 1.0, 1.0], [1000.0, 10.0, 10.0], gravity=[0.0, 6.0, 50.0])
    w = base_bandwidth(arm, 0.005)
    assert w[0] == pytest.approx(40.0)
    assert w[1] == pytest.approx(np.sqrt(4.0 / 0.1))
    assert w[2] == pytest.approx(np.sqrt(1.0 / 0.1))


def test_derived_gains_follow_the_written_rule():
    """PD+g: K_p = m ω², K_d = 2 m ω; CT: ω², 2ω; DNF and DCT: Λ = s ω, r0 = r = exp(−δ Λ)."""
    arm = _scales([2.0, 0.5], [1e4, 1e4])
    pd = derive_gains("pd-g", arm, 0.01, 0.5)  # ω = 0.5 × 20 = 10
    assert pd["kp"] == (200.0, 50.0) and pd["kd"] == (40.0, 10.0)
    ct = derive_gains("ct", arm, 0.01, 2.0)
    assert ct["kp"] == (1600.0, 1600.0) and ct["kv"] == (80.0, 80.0)
    dnf = derive_gains("dnf", arm, 0.01, 1.5)
    assert dnf["lam"] == (30.0, 30.0)
    assert dnf["r0"] == pytest.approx((np.exp(-0.3),) * 2, rel=1e-3)
    dct = derive_gains("dct", arm, 0.01, 1.5)
    assert dct["lam"] == dnf["lam"] and dct["r"] == dnf["r0"]


def test_inversions_spend_their_torque_on_the_row_norm_of_the_inertia():
    """ct, dct, dnf: ω = sqrt(τ / (‖row D̂‖₁ e_ref)) where the effort bound binds; the PD-type
    laws keep the apparent inertia. Below that δ the gains do not change."""
    arm = _scales([0.04, 0.5], [10.0, 10.0], rows=[2.5, 0.5])
    for delta in (0.001, 0.002):
        for family in ("ct", "dct", "dnf"):
            w = base_bandwidth(arm, delta, family)
            np.testing.assert_allclose(w, np.sqrt(10.0 / (np.array([2.5, 0.5]) * 0.1)))
        np.testing.assert_allclose(base_bandwidth(arm, delta, "pd-g"),
                                   np.minimum(0.2 / delta, np.sqrt(10.0 / (np.array(
                                       [0.04, 0.5]) * 0.1))))
    assert derive_gains("ct", arm, 0.001, 1.0) == derive_gains("ct", arm, 0.002, 1.0)
    ct = derive_gains("ct", arm, 0.002, 1.0)  # K_p e_ref = ω² e_ref: ‖row‖₁ ω² e_ref = τ
    assert np.array(ct["kp"]) * 0.1 * np.array([2.5, 0.5]) == pytest.approx([10.0, 10.0],
                                                                          rel=1e-3)


def test_arm_scales_read_the_reference_and_the_effort_override(two_link):
    """from_robot: row norms and |ĝ| are maxima over the reference's positions; a scenario's
    effort limit replaces the URDF efforts."""
    box = ArmSetup("two_link").box
    path = np.array([[0.0, 0.0], [0.5, -1.0], [1.0, 2.0]])
    arm = ArmScales.from_robot(two_link, box, np.zeros(2), reference_q=path, effort=3.0)
    rows = np.max([np.abs(two_link.inertia(q)).sum(axis=1) for q in path], axis=0)
    grav = np.max([np.abs(two_link.gravity(q)) for q in path], axis=0)
    np.testing.assert_allclose(arm.row_inertia, rows)
    np.testing.assert_allclose(arm.gravity, grav)
    assert arm.effort.tolist() == [3.0, 3.0]
    d = two_link.inertia(np.zeros(2))
    np.testing.assert_allclose(arm.inertia, 1.0 / np.diag(np.linalg.inv(d)))


def test_rescale_at_own_delta_is_identity_and_unknown_names_fail():
    """Explicit gains come back unchanged at δ₀; unknown controllers are a ConfigError."""
    arm = _scales([1.0, 1.0], [100.0, 100.0])
    gains = {"kp": (3.0, 4.0), "kd": 1.0}
    assert rescale_gains("pd-g", gains, arm, 0.02, 0.02) == gains
    two = ArmSetup("two_link")
    with pytest.raises(ConfigError, match="gain rule must be one of .*; got 'lqr'"):
        rule_gains(two.robot, two.box, "lqr", 0.02)


def test_tuning_keeps_a_one_step_margin():
    """The chosen scale's next larger neighbour is admissible; else the best admissible."""
    from nfdi.bench.tuning import choose

    def cand(scale, score, ok):
        return {"scale": scale, "score": score, "admissible": ok}

    table = [cand(0.5, 3.0, True), cand(1.0, 2.0, True), cand(2.0, 1.0, True),
             cand(4.0, 0.5, False)]
    assert choose(table)["scale"] == 1.0  # 2.0 is best but 4.0 above it is not admissible
    assert choose([cand(1.0, 2.0, True), cand(2.0, 1.0, False)])["scale"] == 1.0
    assert choose([cand(1.0, 2.0, False), cand(2.0, 1.0, False)])["scale"] == 2.0
