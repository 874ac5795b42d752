"""The tuning budget is equal in effect: 8 scales × 4 second knobs for every controller, on a
stressed tuning plant whose stresses no test scenario uses; and the two-link hand row."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.errors import ConfigError


def test_every_tuned_controller_has_32_distinct_candidates():
    """Equal counts of *distinct* candidates, each knob's four values distinct and holding
    the rule's default."""
    from nfdi.bench.tuning import CANDIDATES, SECOND_VALUES, TUNED_CONTROLLERS, candidate_grid
    from nfdi.study.gain_rule import SECOND_AXIS, family_of

    counts = {c: len(set(candidate_grid(c))) for c in TUNED_CONTROLLERS}
    assert set(counts.values()) == {32}, counts
    assert len(set(CANDIDATES)) == 8
    for controller in TUNED_CONTROLLERS:
        family = family_of(controller)
        values = SECOND_VALUES[family]
        assert len(set(values)) == 4 and SECOND_AXIS[family][1] in values, controller


def test_each_second_knob_changes_the_gains_and_its_default_leaves_them_unchanged():
    """axis=None gives the gains the rule gave before it had a second knob (K_v = 2ω, r =
    e^(−δω), ...); the default value gives the same; every other value changes a gain."""
    from nfdi.bench.tuning import SECOND_VALUES
    from nfdi.study.gain_rule import SECOND_AXIS, ArmScales, base_bandwidth, derive_gains
    from nfdi.study.setup import ArmSetup

    arm = ArmSetup("two_link")
    scales = ArmScales.from_robot(arm.robot, arm.box)
    w = base_bandwidth(scales, arm.delta, "ct")
    ct = derive_gains("ct", scales, arm.delta, 1.0)
    assert ct["kv"] == tuple(float(f"{v:.4g}") for v in 2 * w)
    for family, (_, default) in SECOND_AXIS.items():
        plain = derive_gains(family, scales, arm.delta, 1.0)
        assert derive_gains(family, scales, arm.delta, 1.0, default) == plain, family
        for value in SECOND_VALUES[family]:
            if value != default:
                assert derive_gains(family, scales, arm.delta, 1.0, value) != plain, family
    with pytest.raises(ConfigError, match="kappa"):
        derive_gains("ct-i", scales, arm.delta, 1.0, -1.0)


def test_tuning_plant_stresses_differ_from_every_test_scenario():
    """Friction, latency and encoder of the tuning plant are on, and none is a test cell's."""
    from nfdi.bench import suite
    from nfdi.bench.tuning import TUNING_STRESS, tuning_scenario
    from nfdi.sim.sensor import encoder_from_dict
    from nfdi.study.setup import ArmSetup

    arm = ArmSetup("two_link")
    sc = tuning_scenario(arm, seed=100)
    effort = arm.robot.effort_limit
    np.testing.assert_allclose(sc.joint_friction.coulomb, 0.0025 * effort)
    assert sc.measurement_latency == pytest.approx(0.003)
    assert sc.encoder.velocity == "difference"
    test_fields = [suite.scenario_fields(arm.robot, s, arm.delta, 10.0)
                   for s in suite.SCENARIOS if s != "delta-sweep"]
    for fields in test_fields:
        friction = fields.get("joint_friction")
        if friction is not None:
            assert not np.allclose(friction["coulomb"], sc.joint_friction.coulomb)
        latency = fields.get("measurement_latency",
                             fields.get("measurement_delay", 0) * arm.delta)
        assert not np.isclose(latency, TUNING_STRESS["latency"])
        encoder = encoder_from_dict(fields.get("encoder"))
        if encoder is not None:
            assert encoder.counts_per_rev != TUNING_STRESS["counts_per_rev"]
    assert not tuning_scenario(arm, seed=100, stressed=False).encoder


def test_the_tuned_table_reads_a_second_knob():
    """An entry's "axis" reaches the gains (ct-i's κ: K_i = κ ω³)."""
    from nfdi.study import presets

    table = {"two_link": {"ct-i": {"scale": 1.0, "score": 1e-3, "meets": True, "delta": 0.02,
                                   "axis": 1.0}}}
    old = presets.TUNED
    try:
        presets.TUNED = table
        assert presets.preset_axis("two_link", "ct-i") == 1.0
        arm = __import__("nfdi").ArmSetup("two_link")
        one = presets.gains_for(arm, "ct-i")
        three = presets.gains_for(arm, "ct-i", axis=0.3)
    finally:
        presets.TUNED = old
    np.testing.assert_allclose(np.array(one["ki"]) * 0.3, three["ki"], rtol=1e-3)


def test_ct_dob_factory_lowers_omega_q_until_the_observer_loop_is_stable():
    """ω_Q × 0.8^j, the first j whose loop I − δ K_O D̂ D̄⁻¹ contracts enough along the
    reference (observer_admits)."""
    from nfdi.control.baselines.disturbance_observer import observer_admits, observer_radius
    from nfdi.study import ArmSetup
    from nfdi.study.gain_rule import reference_positions

    arm = ArmSetup.paper()
    ctrl = arm.controller("ct-dob", seed=0, omega_q=99.0)  # ω_Q δ = 1.98
    w = ctrl.omega_q
    known = arm.perturbed_robot(0)
    where = reference_positions(arm.reference, samples=21)
    assert np.all(w < 99.0)
    assert observer_admits(observer_radius(known, arm.robot, arm.delta, w, where), arm.delta, w)
    up = np.asarray(w) / 0.8  # the step before (4 significant digits of w)
    assert not observer_admits(observer_radius(known, arm.robot, arm.delta, up * 0.999, where),
                               arm.delta, up)
    unchecked = arm.controller("ct-dob", seed=0, omega_q=99.0, check=False)
    assert np.all(unchecked.omega_q == 99.0)


def test_two_link_suite_rows_take_the_rule_beside_the_hand_row():
    """The suite's two-link arm takes the rule's gains; dnf-hand the hand-tuned ones (only
    there); ArmSetup.paper() keeps the hand-tuned ones (reproduce, compare)."""
    from nfdi.bench.suite import plan
    from nfdi.control.gains import DNFGains
    from nfdi.study import ArmSetup

    specs = plan(arms=["two_link", "ur5"], controllers=["dnf", "dnf-hand"],
                 scenarios=["nominal"], seeds=1)
    assert {(s.arm, s.controller) for s in specs} == {
        ("two_link", "dnf"), ("two_link", "dnf-hand"), ("ur5", "dnf")}
    arms = {s.arm: s.run_spec().arm for s in specs}
    assert arms["two_link"]["hand_tuned"] is False and "hand_tuned" not in arms["ur5"]
    suite_arm = ArmSetup("two_link", hand_tuned=False)
    assert suite_arm.gains("dnf")["gains"].lam != DNFGains.tuned().lam
    assert suite_arm.gains("dnf-hand")["gains"] == DNFGains.tuned()
    assert ArmSetup.paper().gains("dnf")["gains"] == DNFGains.tuned()
    with pytest.raises(ConfigError, match="hand-tuned"):
        ArmSetup("ur5").gains("dnf-hand")


def test_the_margin_is_the_next_larger_scale_at_the_same_knob():
    """(1, 0.3) scores best but (2, 0.3) above it is not admissible, so the best with a
    margin is (1, 1.0) — (2, 1.0) has no larger neighbour; with no margin anywhere the
    lowest admissible score wins."""
    from nfdi.bench.tuning import choose

    def cand(scale, axis, score, ok):
        return {"scale": scale, "axis": axis, "score": score, "admissible": ok}

    table = [cand(0.5, 0.3, 3.0, True), cand(1.0, 0.3, 1.0, True), cand(2.0, 0.3, 0.5, False),
             cand(0.5, 1.0, 4.0, True), cand(1.0, 1.0, 2.5, True), cand(2.0, 1.0, 2.0, True)]
    assert (choose(table)["scale"], choose(table)["axis"]) == (1.0, 1.0)
    table[1] = cand(1.0, 0.3, 1.0, False)
    table[4] = cand(1.0, 1.0, 2.5, False)
    assert (choose(table)["scale"], choose(table)["axis"]) == (2.0, 1.0)  # no margin anywhere
