"""Tests of nfdi.fuzzy.extract.extract_sector_model and the SectorModel it returns."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.errors import ConfigError, ExtractionError, ModelMismatchError, ShapeError
from nfdi.fuzzy import StateBox, extract_sector_model

pytestmark = pytest.mark.roundoff  # QR rank decisions and certificates at round-off

TOL = 1e-9


def _two_link_truth(robot, x):
    """D, C, g of the shipped arm from the textbook two-link formulas (docs/src/theory.md §8)."""
    q1, q2, v1, v2 = x
    m1, l1, m2, l2 = 10.0, 1.0, 6.25, 0.8
    lc1, lc2 = l1 / 2, l2 / 2
    i1, i2 = m1 * l1**2 / 12, m2 * l2**2 / 12
    h = m2 * l1 * lc2
    c2, s2 = np.cos(q2), np.sin(q2)
    d12 = i2 + m2 * lc2**2 + h * c2
    D = np.array([[i1 + i2 + m1 * lc1**2 + m2 * (l1**2 + lc2**2) + 2 * h * c2, d12],
                  [d12, i2 + m2 * lc2**2]])
    C = np.array([[-h * s2 * v2, -h * s2 * (v1 + v2)], [h * s2 * v1, 0.0]])
    g0 = np.linalg.norm(robot.gravity_vector)
    g = g0 * np.array([(m1 * lc1 + m2 * l1) * np.cos(q1) + m2 * lc2 * np.cos(q1 + q2),
                       m2 * lc2 * np.cos(q1 + q2)])
    return D, C, g


def test_two_link_gives_five_premises_and_32_rules(two_link_model):
    """The shipped arm: p = 5 (1 from D, 2 from C, 2 from g), 32 product rules, nr = 224."""
    m = two_link_model
    assert m.n_premises == 5
    assert [g for g in m.premises.groups] == ["D", "C", "C", "g", "g"]
    assert m.structure == "product" and m.n_rules == 32
    assert (3 * m.n + 1) * m.n_rules == 224
    assert m.certificate.exactness <= TOL
    assert m.certificate.outside_fraction == 0.0


def test_two_link_blend_matches_textbook_formulas(two_link_model, two_link_additive):
    """Blended M, A, b equal the analytic two-link D/δ, [0, M − C], −g (independent oracle)."""
    rng = np.random.default_rng(1)
    box = two_link_model.box
    for model in (two_link_model, two_link_additive):
        for _ in range(50):
            x = rng.uniform(box.lower, box.upper)
            D, C, g = _two_link_truth(model.robot, x)
            M, A, b = model.rules.blend(x)
            np.testing.assert_allclose(M, D / model.delta, rtol=0, atol=1e-9 * 800)
            np.testing.assert_allclose(A[:, 2:], D / model.delta - C, rtol=0, atol=1e-7)
            np.testing.assert_array_equal(A[:, :2], 0.0)
            np.testing.assert_allclose(b, -g, rtol=0, atol=1e-9 * 150)


@pytest.mark.parametrize("fixture", ["two_link_model", "two_link_additive", "ur5_model",
                                     "panda_model"])
def test_blend_reproduces_pinocchio_bias_and_skew_property(fixture, request):
    """C q̇ + g from the blend equals Pinocchio's RNEA bias, and Ḋ − 2C (FD) is skew."""
    model = request.getfixturevalue(fixture)
    robot, n, dt = model.robot, model.n, model.delta
    rng = np.random.default_rng(2)
    lo, hi = model.box.lower, model.box.upper
    for _ in range(10):
        x = rng.uniform(lo, hi)
        q, v = x[:n], x[n:]
        M, A, b = model.rules.blend(x)
        C = M - A[:, n:]
        bias = C @ v - b
        np.testing.assert_allclose(bias, robot.bias(q, v), rtol=0,
                                   atol=1e-9 * max(1.0, np.abs(robot.bias(q, v)).max()))
        # finite difference of the blended inertia along q̇ (centre inside the box)
        x_mid = x.copy()
        x_mid[:n] = 0.5 * (lo[:n] + hi[:n]) + 0.5 * (q - 0.5 * (lo[:n] + hi[:n]))
        eps = 1e-6
        xp, xm = x_mid.copy(), x_mid.copy()
        xp[:n] += eps * v
        xm[:n] -= eps * v
        Ddot = (model.rules.blend(xp)[0] - model.rules.blend(xm)[0]) * dt / (2 * eps)
        Mc, Ac, _ = model.rules.blend(x_mid)
        N = Ddot - 2 * (Mc - Ac[:, n:])
        scale = max(1.0, np.abs(Ddot).max())
        np.testing.assert_allclose(N + N.T, 0.0, atol=1e-5 * scale)


def test_additive_structure_is_exact_on_two_link(two_link_additive):
    """structure='additive' gives 2p = 10 rules and the same exactness."""
    m = two_link_additive
    assert m.n_rules == 10
    assert m.certificate.exactness <= TOL and m.certificate.outside_fraction == 0.0


def test_ur5_and_panda_pick_additive_and_are_exact(ur5_model, panda_model):
    """UR5 and Panda-7: auto picks the additive structure; exactness ≤ 1e-9, none outside."""
    for m in (ur5_model, panda_model):
        assert m.n_premises > 10
        assert m.structure == "additive" and m.n_rules == 2 * m.n_premises
        assert m.certificate.exactness <= TOL
        assert m.certificate.outside_fraction == 0.0
    assert panda_model.n == 7


def test_product_too_large_raises_config_error(ur5):
    """Asking for a product base with p = 40 premises says how many rules and suggests additive."""
    with pytest.raises(ConfigError, match=r"2\^\d+ = .*rules.*additive"):
        extract_sector_model(ur5, delta=0.005, samples=256, structure="product",
                             certify=False)


def test_hand_given_callables_give_32_exact_rules(two_link, two_link_model):
    """Hand-given premises (the paper's z1..z5 as callables) give 32 exact rules."""
    def z1(x):
        return np.cos(x[1])

    def z2(x):
        return np.sin(x[1]) * x[3]

    def z3(x):
        return np.sin(x[1]) * x[2]

    def z4(x):
        return np.cos(x[0] + x[1])

    def z5(x):
        return np.cos(x[0])

    m = extract_sector_model(two_link, delta=0.02, samples=1024, premises=[z1, z2, z3, z4, z5],
                             certificate_states=300)
    assert m.n_rules == 32 and m.premise_names == ("z1", "z2", "z3", "z4", "z5")
    assert m.certificate.exactness <= TOL and m.certificate.outside_fraction == 0.0


def test_paper_preset_gives_32_exact_rules(two_link_paper):
    """premises='paper' gives z1..z5, 32 product rules, exact."""
    m = two_link_paper
    assert m.n_premises == 5 and m.n_rules == 32
    assert m.premise_names[0].startswith("z1")
    assert m.certificate.exactness <= TOL and m.certificate.outside_fraction == 0.0


def test_entry_names_as_premises(two_link):
    """Premises given as entry names are accepted and exact."""
    m = extract_sector_model(two_link, delta=0.02, samples=512,
                             premises=["D[0,1]", "C[0,1]", "C[1,0]", "g[0]", "g[1]"],
                             certificate_states=200)
    assert m.premise_names[0] == "D[0,1](q)" and m.n_rules == 32
    assert m.certificate.exactness <= TOL


def test_premises_that_do_not_span_raise(two_link):
    """Dropping a needed premise is an ExtractionError saying the premises don't span."""
    with pytest.raises(ExtractionError, match="do not span"):
        extract_sector_model(two_link, delta=0.02, samples=512,
                             premises=["D[0,1]", "C[1,0]", "g[0]", "g[1]"])


def test_bad_arguments_raise_typed_errors(two_link):
    """Bad δ, samples, structure, premises, box raise ConfigError/ShapeError."""
    with pytest.raises(ConfigError, match="delta"):
        extract_sector_model(two_link, delta=0.0)
    with pytest.raises(ConfigError, match="samples"):
        extract_sector_model(two_link, delta=0.02, samples=3)
    with pytest.raises(ConfigError, match="structure"):
        extract_sector_model(two_link, delta=0.02, structure="tree")
    with pytest.raises(ConfigError, match="premises"):
        extract_sector_model(two_link, delta=0.02, premises="magic")
    with pytest.raises(ConfigError, match="not an entry name"):
        extract_sector_model(two_link, delta=0.02, premises=["M[0,0]"])
    with pytest.raises(ShapeError):
        extract_sector_model(two_link, StateBox.from_arrays(-1.0, [1.0, 1, 1], -1.0, 1.0),
                             delta=0.02)


def test_paper_preset_rejects_other_arms(ur5):
    """premises='paper' on a 6-DOF arm is an ExtractionError."""
    with pytest.raises(ExtractionError, match="two-link"):
        extract_sector_model(ur5, delta=0.005, samples=256, premises="paper")


def test_check_delta(two_link_model):
    """check_delta accepts the model's δ and rejects another with ModelMismatchError."""
    two_link_model.check_delta(0.02)
    with pytest.raises(ModelMismatchError, match="δ"):
        two_link_model.check_delta(0.01)


def test_asymmetric_velocity_box_bounds_hold(two_link):
    """An asymmetric velocity box: exact per-sign C bounds, and none outside at the corners."""
    box = StateBox.from_robot(two_link, position=([-3.0, 0.2], [3.0, 3.0]),
                              velocity=(np.array([-2.0, -15.0]), np.array([10.0, 1.0])))
    m = extract_sector_model(two_link, box, delta=0.02, samples=1024, certificate_states=500,
                             premises=["D[0,1]", "C[0,0]", "C[1,0]", "g[0]", "g[1]"])
    assert m.certificate.outside_fraction == 0.0 and m.certificate.exactness <= TOL
    # C[1,0] = h sin q2 q̇1 with sin q2 ∈ (0, 1], q̇1 ∈ [−2, 10], h = 2.5: range [−5, 25]
    # (+5 % margin each side); a symmetric bound max(|lo|, |hi|) would give [−25, 25].
    j = m.premise_names.index("C[1,0](q, q̇)")
    assert -6.5 - 1e-9 <= m.rules.lower[j] < -6.0
    assert 25.0 < m.rules.upper[j] <= 26.5 + 1e-9


def test_same_seed_same_model(two_link, two_link_model):
    """Extraction is deterministic for a seed."""
    again = extract_sector_model(two_link, delta=0.02, samples=2048, seed=0)
    np.testing.assert_array_equal(again.rules.M, two_link_model.rules.M)
    np.testing.assert_array_equal(again.rules.lower, two_link_model.rules.lower)


def test_summary_lists_premises_bounds_rules_exactness(two_link_model):
    """print(model) shows premise names, bounds, rule count and the exactness figure."""
    text = str(two_link_model)
    assert "C[1,0](q, q̇)" in text and "32 rules" in text and "exactness" in text
    lo = two_link_model.rules.lower[0]
    assert f"{lo:+.6g}" in text


def test_controller_side_api(two_link_model):
    """premise_values / firing_strengths at one state: shapes, Σθ = 1, α_M > 0."""
    m = two_link_model
    x = np.array([0.3, -0.4, 1.0, -2.0])
    z = m.premise_values(x)
    assert z.shape == (5,)
    theta = m.firing_strengths(x)
    assert theta.shape == (32,) and np.isclose(theta.sum(), 1.0)
    np.testing.assert_array_equal(theta, m.rules.firing_strengths(z))
    D = m.robot.inertia(x[:2])
    assert m.alpha_M_estimate >= m.delta / np.linalg.eigvalsh(D)[0] - 1e-12
    with pytest.raises(ShapeError):
        m.premise_values(np.zeros(3))


def test_extract_rejects_non_robots_and_boolean_delta():
    """A non-Robot or δ=True is a ConfigError that says what is expected."""
    from nfdi.errors import ConfigError
    from nfdi.fuzzy import extract_sector_model
    from nfdi.robot import Robot

    with pytest.raises(ConfigError, match="robot must be an nfdi.Robot"):
        extract_sector_model(None, delta=0.02)
    with pytest.raises(ConfigError, match="delta"):
        extract_sector_model(Robot.two_link(), delta=True)


def test_too_few_samples_for_the_premises_are_refused_with_the_count(panda7):
    """Panda-7 with 32 samples: the QR runs out of samples; the error says how many to use."""
    with pytest.raises(ExtractionError, match=r"samples=32 is too few.*use samples ≥ (\d+)") as e:
        extract_sector_model(panda7, delta=0.005, samples=32, certify=False, polish=False)
    needed = int(e.value.args[0].split("use samples ≥ ")[1].split()[0])
    assert needed > 32


def test_progress_bar_counts_every_premise(two_link, monkeypatch):
    """progress=True: one tqdm bar over the bounds step, advanced once per premise."""
    import tqdm

    seen = {}

    class FakeBar:
        def __init__(self, total, **kwargs):
            seen["total"], seen["done"] = total, 0

        def update(self, k):
            seen["done"] += k

        def close(self):
            seen["closed"] = True

    monkeypatch.setattr(tqdm, "tqdm", FakeBar)
    model = extract_sector_model(two_link, delta=0.02, samples=256, certify=False, progress=True)
    assert seen == {"total": model.n_premises, "done": model.n_premises, "closed": True}
