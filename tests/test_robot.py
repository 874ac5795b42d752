"""nfdi.robot.Robot against analytic two-link formulas, finite differences and Pinocchio."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from nfdi.errors import ConfigError, MissingLimitError, RobotNotFoundError, ShapeError
from nfdi.robot import Robot

G0 = 9.81
M1, L1, M2, L2 = 10.0, 1.0, 6.25, 0.8


def analytic_two_link(q, v, m2=M2):
    """Hand-written D, C, g of a uniform two-link arm (robots/two_link/README.md)."""
    lc1, lc2 = L1 / 2, L2 / 2
    i1, i2 = M1 * L1**2 / 12, m2 * L2**2 / 12
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    d11 = M1 * lc1**2 + i1 + m2 * (L1**2 + lc2**2 + 2 * L1 * lc2 * c2) + i2
    d12 = m2 * (lc2**2 + L1 * lc2 * c2) + i2
    d22 = m2 * lc2**2 + i2
    h = -m2 * L1 * lc2 * s2
    D = np.array([[d11, d12], [d12, d22]])
    C = np.array([[h * v[1], h * (v[0] + v[1])], [-h * v[0], 0.0]])
    g = np.array([
        (M1 * lc1 + m2 * L1) * G0 * np.cos(q[0]) + m2 * lc2 * G0 * np.cos(q[0] + q[1]),
        m2 * lc2 * G0 * np.cos(q[0] + q[1]),
    ])
    return D, C, g


def random_states(rng, robot, count):
    q = rng.uniform(robot.position_lower, robot.position_upper, size=(count, robot.n))
    v = rng.uniform(-3, 3, size=(count, robot.n))
    return q, v


def test_two_link_matches_analytic_formulas(two_link):
    """D, C, g of the shipped arm equal the hand-written formulas at 200 random states."""
    rng = np.random.default_rng(0)
    for q, v in zip(*random_states(rng, two_link, 200), strict=True):
        D, C, g = analytic_two_link(q, v)
        np.testing.assert_allclose(two_link.inertia(q), D, rtol=0, atol=1e-10)
        np.testing.assert_allclose(two_link.coriolis(q, v), C, rtol=0, atol=1e-10)
        np.testing.assert_allclose(two_link.gravity(q), g, rtol=0, atol=1e-10)
        np.testing.assert_allclose(two_link.bias(q, v), C @ v + g, rtol=0, atol=1e-10)


def test_two_link_parameters(two_link):
    """The shipped arm has docs/src/theory.md §8's names, limits and masses."""
    assert two_link.n == 2
    assert two_link.joint_names == ("joint1", "joint2")
    assert two_link.link_names == ("link1", "link2")
    np.testing.assert_allclose(two_link.position_upper, [np.pi, np.pi])
    np.testing.assert_allclose(two_link.velocity_limit, [20, 20])
    np.testing.assert_allclose(two_link.effort_limit, [1000, 1000])
    assert [two_link.model.inertias[j].mass for j in (1, 2)] == [10.0, 6.25]


@pytest.mark.parametrize("name", ["two_link", "ur5", "panda7"])
def test_inertia_symmetric_positive_definite(name, request):
    """D(q) is symmetric positive definite at random states."""
    robot = request.getfixturevalue(name)
    rng = np.random.default_rng(1)
    for q, _ in zip(*random_states(rng, robot, 30), strict=True):
        D = robot.inertia(q)
        np.testing.assert_array_equal(D, D.T)
        assert np.linalg.eigvalsh(D)[0] > 0


def test_coriolis_skew_property_ur5(ur5):
    """Ḋ − 2C is skew-symmetric on UR5 (Ḋ by central finite differences along q̇)."""
    rng = np.random.default_rng(2)
    eps = 1e-6
    for q, v in zip(*random_states(rng, ur5, 20), strict=True):
        d_dot = (ur5.inertia(q + eps * v) - ur5.inertia(q - eps * v)) / (2 * eps)
        N = d_dot - 2 * ur5.coriolis(q, v)
        assert np.max(np.abs(N + N.T)) < 1e-6 * max(1.0, np.max(np.abs(d_dot)))


def test_coriolis_times_velocity_is_bias_minus_gravity(panda7):
    """C(q, q̇) q̇ + g(q) equals Pinocchio's nonlinear effects on Panda-7."""
    rng = np.random.default_rng(3)
    for q, v in zip(*random_states(rng, panda7, 20), strict=True):
        np.testing.assert_allclose(panda7.coriolis(q, v) @ v + panda7.gravity(q),
                                   panda7.bias(q, v), atol=1e-10)


@pytest.mark.parametrize("name", ["two_link", "ur5", "panda7"])
def test_forward_dynamics_inverts_rnea(name, request):
    """forward_dynamics(q, v, rnea(q, v, a)) = a, and aba (unchecked) agrees."""
    robot = request.getfixturevalue(name)
    rng = np.random.default_rng(4)
    for q, v in zip(*random_states(rng, robot, 20), strict=True):
        a = rng.normal(size=robot.n)
        tau = robot.inverse_dynamics(q, v, a)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), a, atol=1e-8)
        np.testing.assert_allclose(robot.aba(q, v, tau), a, atol=1e-8)


def test_dynamics_return_fresh_arrays(two_link):
    """Each call returns a new array (changing it does not change the next result)."""
    q, v = np.array([0.1, 0.2]), np.array([0.3, 0.4])
    D = two_link.inertia(q)
    D[:] = 0
    assert two_link.inertia(q)[0, 0] > 0
    a1 = two_link.aba(q, v, np.zeros(2))
    a2 = two_link.aba(q, v, np.ones(2))
    assert not np.allclose(a1, a2)


@pytest.mark.parametrize("bindings", ["as probed", "buffers"])
def test_checked_terms_are_fresh_symmetric_and_equal_the_raw_calls(panda7, bindings):
    """inertia/coriolis/gravity equal Pinocchio's values, fresh and D symmetric, on both paths.

    "buffers" forces the path for bindings that return Data's buffers (copy, symmetrize).
    """
    import copy

    import pinocchio as pin

    robot = copy.copy(panda7)
    robot.data = robot.model.createData()
    if bindings == "buffers":
        robot._pin_fresh = robot._pin_symmetric = False
    rng = np.random.default_rng(7)
    for q, v in zip(*random_states(rng, robot, 5), strict=True):
        D, C, g = robot.inertia(q), robot.coriolis(q, v), robot.gravity(q)
        D_raw = pin.crba(robot.model, robot.model.createData(), q)
        iu = np.triu_indices(robot.n)
        np.testing.assert_array_equal(D[iu], D_raw[iu])
        np.testing.assert_array_equal(D, D.T)
        np.testing.assert_array_equal(C, pin.computeCoriolisMatrix(robot.model,
                                                                   robot.model.createData(), q, v))
        D2, C2, g2 = robot.inertia(q + 0.1), robot.coriolis(q + 0.1, v), robot.gravity(q + 0.1)
        assert not any(np.shares_memory(a, b) for a, b in ((D, D2), (C, C2), (g, g2)))
        assert not np.array_equal(D, D2) and not np.array_equal(g, g2)
    with pytest.raises(ShapeError, match="v must have shape"):
        robot.coriolis(np.zeros(robot.n), [0.0] * (robot.n + 1))
    np.testing.assert_array_equal(robot.gravity([0.0] * robot.n), robot.gravity(np.zeros(robot.n)))


def test_shapes_checked(two_link):
    """Wrong input shapes raise ShapeError naming the argument."""
    with pytest.raises(ShapeError, match="q must have shape"):
        two_link.inertia(np.zeros(3))
    with pytest.raises(ShapeError, match="tau must have shape"):
        two_link.forward_dynamics(np.zeros(2), np.zeros(2), np.zeros((2, 1)))


@pytest.mark.parametrize("name", ["two_link", "ur5", "panda7"])
def test_regressor_times_parameters_is_rnea(name, request):
    """Y(q, q̇, q̈) π = rnea(q, q̇, q̈)."""
    robot = request.getfixturevalue(name)
    rng = np.random.default_rng(5)
    pi = robot.inertial_parameters()
    assert pi.shape == (10 * robot.n,)
    for q, v in zip(*random_states(rng, robot, 10), strict=True):
        a = rng.normal(size=robot.n)
        np.testing.assert_allclose(robot.regressor(q, v, a) @ pi,
                                   robot.inverse_dynamics(q, v, a), atol=1e-9)


@pytest.mark.parametrize("name", ["two_link", "ur5", "panda7"])
def test_slotine_li_regressor(name, request):
    """Y_SL π = D q̈_r + C(q, q̇) q̇_r + g to 1e-10 on random states."""
    robot = request.getfixturevalue(name)
    rng = np.random.default_rng(6)
    pi = robot.inertial_parameters()
    for q, v in zip(*random_states(rng, robot, 10), strict=True):
        v_r, a_r = rng.normal(size=(2, robot.n))
        expected = robot.inertia(q) @ a_r + robot.coriolis(q, v) @ v_r + robot.gravity(q)
        np.testing.assert_allclose(robot.slotine_li_regressor(q, v, v_r, a_r) @ pi, expected,
                                   rtol=0, atol=1e-10 * max(1.0, np.abs(expected).max()))


def test_payload_changes_exactly_the_expected_terms(two_link):
    """Link 2 at 10.25 kg: D, C, g equal the analytic arm with m2 = 10.25; original untouched."""
    heavy = two_link.with_payload("link2", mass=10.25)
    rng = np.random.default_rng(7)
    for q, v in zip(*random_states(rng, two_link, 50), strict=True):
        D, C, g = analytic_two_link(q, v, m2=10.25)
        np.testing.assert_allclose(heavy.inertia(q), D, atol=1e-10)
        np.testing.assert_allclose(heavy.coriolis(q, v), C, atol=1e-10)
        np.testing.assert_allclose(heavy.gravity(q), g, atol=1e-10)
        D0, _, g0 = analytic_two_link(q, v)
        np.testing.assert_allclose(two_link.inertia(q), D0, atol=1e-10)
        np.testing.assert_allclose(two_link.gravity(q), g0, atol=1e-10)
    pi0, pi1 = two_link.inertial_parameters(), heavy.inertial_parameters()
    np.testing.assert_array_equal(pi0[:10], pi1[:10])  # link 1 untouched
    np.testing.assert_allclose(pi1[10:], pi0[10:] * 10.25 / 6.25)  # link 2 scaled by mass


def test_point_payload_adds_mass_at_offset(two_link):
    """A 2 kg point mass at the tip adds 2·9.81·(l1 cos q1 + l2 cos(q1+q2)) to g1."""
    loaded = two_link.with_payload("link2", point_mass=2.0, offset=(0.8, 0, 0))
    q = np.array([0.4, -0.3])
    extra = 2.0 * G0 * np.array([L1 * np.cos(q[0]) + L2 * np.cos(q.sum()), L2 * np.cos(q.sum())])
    np.testing.assert_allclose(loaded.gravity(q) - two_link.gravity(q), extra, atol=1e-10)


def test_payload_bad_link(two_link):
    """An unknown link is a ConfigError listing the links."""
    with pytest.raises(ConfigError, match="links are: link1, link2"):
        two_link.with_payload("link3", mass=1.0)
    with pytest.raises(ConfigError, match="must be > 0"):
        two_link.with_payload("link2", mass=-1.0)


@pytest.mark.parametrize("name", ["two_link", "ur5", "panda7"])
def test_perturbed_is_seeded_bounded_and_consistent(name, request):
    """perturbed(): a new robot, same seed same result, masses within ±f, pseudo-inertia PD."""
    robot = request.getfixturevalue(name)
    a, b, c = robot.perturbed(0.5, 1), robot.perturbed(0.5, 1), robot.perturbed(0.5, 2)
    np.testing.assert_array_equal(a.inertial_parameters(), b.inertial_parameters())
    assert not np.allclose(a.inertial_parameters(), c.inertial_parameters())
    for j in range(1, robot.n + 1):
        m0, m1 = robot.model.inertias[j].mass, a.model.inertias[j].mass
        assert 0.5 * m0 <= m1 <= 1.5 * m0
        I = a.model.inertias[j]
        # pseudo-inertia J = [[½tr(Ī)·1 − Ī, h], [hᵀ, m]] with Ī the inertia about the origin
        Ibar = np.array(I.inertia) + m1 * (np.dot(I.lever, I.lever) * np.eye(3)
                                          - np.outer(I.lever, I.lever))
        J = np.zeros((4, 4))
        J[:3, :3] = 0.5 * np.trace(Ibar) * np.eye(3) - Ibar
        J[:3, 3] = J[3, :3] = m1 * np.array(I.lever)
        J[3, 3] = m1
        assert np.linalg.eigvalsh(J)[0] > 0
    assert robot.model.inertias[1].mass == request.getfixturevalue(name).model.inertias[1].mass


@pytest.mark.parametrize("name", ["two_link", "ur5"])
def test_source_rebuilds_the_same_robot(name, request):
    """Robot.from_source(robot.source) (through JSON) has the same dynamics, modifications too."""
    robot = request.getfixturevalue(name).perturbed(0.3, 4)
    if name == "two_link":
        robot = robot.with_payload("link2", mass=8.0)
    rebuilt = Robot.from_source(json.loads(json.dumps(robot.source)))
    np.testing.assert_array_equal(rebuilt.inertial_parameters(), robot.inertial_parameters())
    assert rebuilt.fingerprint == robot.fingerprint
    assert rebuilt.fingerprint != request.getfixturevalue(name).fingerprint


def test_sources_saved_with_type_keys_still_load(two_link):
    """A source written before modifications said ``"kind"`` (``"type"``) rebuilds the robot."""
    robot = two_link.perturbed(0.3, 4).with_payload("link2", mass=8.0)
    assert [m["kind"] for m in robot.source["modifications"]] == ["perturbed", "payload"]
    old = json.loads(json.dumps(robot.source))
    old["modifications"] = [{("type" if k == "kind" else k): v for k, v in m.items()}
                            for m in old["modifications"]]
    rebuilt = Robot.from_source(old)
    np.testing.assert_array_equal(rebuilt.inertial_parameters(), robot.inertial_parameters())
    with pytest.raises(ConfigError, match="robot modification kind must be one of perturbed, "
                       "payload; got 'scaled'"):
        Robot.from_source({**old, "modifications": [{"kind": "scaled"}]})


def test_from_urdf_string_source_round_trip(two_link):
    """A robot loaded from a string keeps the text and rebuilds from it."""
    r = Robot.from_urdf_string(two_link.urdf_xml, name="mine")
    assert r.name == "mine"
    rebuilt = Robot.from_source(json.loads(json.dumps(r.source)))
    np.testing.assert_array_equal(rebuilt.inertial_parameters(), two_link.inertial_parameters())


def test_example_robots_load(ur5, panda7):
    """ur5 (6 DOF), panda (7 DOF after locking its fingers) and double_pendulum load."""
    assert ur5.n == 6
    assert panda7.n == 7 and panda7.locked_joints == ("panda_finger_joint1",
                                                       "panda_finger_joint2")
    assert "panda_finger_joint1" not in panda7.joint_names
    dp = Robot.from_example("double_pendulum")
    assert dp.n == 2
    # double_pendulum gives lower = upper = velocity = effort = 0: "not given"
    np.testing.assert_allclose(dp.position_upper, [np.pi, np.pi])
    assert np.all(np.isinf(dp.effort_limit)) and not dp.velocity_given.any()
    with pytest.raises(MissingLimitError, match=r"joints \['joint1', 'joint2'\]"):
        dp.require_velocity_limits()


def test_panda_with_fingers_unlocked_is_refused():
    """Unlocking the panda's fingers gives a branching tree error that names the branches."""
    from nfdi.errors import NotSerialChainError

    with pytest.raises(NotSerialChainError, match="panda_finger_joint1.*locked_joints"):
        Robot.from_example("panda", locked_joints=[])


def test_unknown_locked_joint(two_link):
    """Locking a joint that does not exist lists the joints."""
    with pytest.raises(ConfigError, match="joints are: joint1, joint2"):
        Robot.from_urdf_string(two_link.urdf_xml, locked_joints=["elbow"])


def test_unknown_example_name_lists_valid_ones():
    """An unknown example-robot-data name suggests the closest arm and lists the usable ones."""
    with pytest.raises(RobotNotFoundError, match=r"'ur55' \(did you mean ur5\?\); the arms "
                       "nfdi can use are: .*ur5"):
        Robot.from_example("ur55")


def test_continuous_joints_become_revolute():
    """double_pendulum_continuous loads with nq = n = 2 and ±π position limits."""
    r = Robot.from_example("double_pendulum_continuous")
    assert r.model.nq == r.n == 2
    np.testing.assert_allclose(r.position_lower, [-np.pi, -np.pi])


def test_visual_geometry_of_locked_panda(panda7):
    """The visual geometry of Panda-7 is attached to the reduced model's joints."""
    geom = panda7.visual_geometry()
    assert geom.ngeoms > 0
    assert max(o.parentJoint for o in geom.geometryObjects) == panda7.n


def test_package_import_and_cli_help():
    """`python -m nfdi --help` lists sub-commands."""
    out = subprocess.run([sys.executable, "-m", "nfdi", "--help"], capture_output=True,
                         text=True, check=True).stdout
    assert "info" in out


def test_perturbed_rejects_bad_seed_and_fraction(two_link):
    """A negative seed or a fraction outside [0, 1) is a ConfigError."""
    with pytest.raises(ConfigError, match="seed must be an integer ≥ 0"):
        two_link.perturbed(0.5, -1)
    with pytest.raises(ConfigError, match=r"fraction must be in \[0, 1\)"):
        two_link.perturbed(1.5, 0)


@pytest.mark.parametrize(("name", "n", "locked"), [
    ("z1", 6, ("jointGripper",)),
    ("bravo7_gripper", 6, ("bravo_finger1_joint", "bravo_finger2_joint")),
    ("so100", 5, ("gripper",)),  # a joint and a link both named "gripper"
])
def test_known_grippers_are_locked_by_default(name, n, locked):
    """The DEFAULT_LOCKED_JOINTS table gives the bare arm of the known arms with grippers."""
    robot = Robot.from_example(name)
    assert robot.n == n and robot.locked_joints == locked


def test_locking_a_joint_named_like_a_link_keeps_the_link_frame():
    """so100's joint and link are both "gripper": the lock works and the link's frame keeps
    its name and its place (the jaw frame rides on the last arm joint)."""
    full = Robot.from_example("so100", locked_joints=())
    bare = Robot.from_example("so100")
    assert full.n == 6 and bare.n == 5
    names = [f.name for f in bare.model.frames]
    assert "gripper" in names and not any("\x00" in n for n in names)
    q = np.array([0.1, 1.0, -1.0, 0.3, 0.2])

    def jaw(robot, q):
        import pinocchio as pin

        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        return data.oMf[robot.model.getFrameId("jaw")].translation

    np.testing.assert_allclose(jaw(bare, q), jaw(full, np.append(q, 0.0)), atol=1e-12)
    geom = bare.visual_geometry()  # the geometry is reduced with the same lock
    assert geom.ngeoms > 0

