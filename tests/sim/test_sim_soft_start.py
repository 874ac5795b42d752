"""The soft start (nfdi.sim.soft_start), the effort-limit override, notify_applied in the loop."""

from __future__ import annotations

import numpy as np
import pytest
from sim_testing import ConstantController, PDController

from nfdi.errors import ConfigError, ShapeError
from nfdi.sim import Scenario, SinusoidReference, simulate, simulate_many
from nfdi.sim.result import Result
from nfdi.sim.soft_start import SoftStart, blend_polynomials


class ReferenceRecorder(PDController):
    """PD + gravity that records the reference it is handed and what notify_applied gets."""

    def __init__(self, robot, **kwargs):
        super().__init__(robot, **kwargs)
        self.refs, self.applied, self.resets = [], [], []

    def reset(self, x0, xd0):
        self.resets.append((x0.copy(), xd0.copy()))

    def step(self, k, x, xd_k, xd_k1, qdd_k=None):
        self.refs.append((xd_k.copy(), xd_k1.copy(), None if qdd_k is None else qdd_k.copy()))
        return super().step(k, x, xd_k, xd_k1, qdd_k)

    def notify_applied(self, u, saturated):
        self.applied.append((np.array(u), saturated))


def _scenario(**fields):
    ref = SinusoidReference([0.3, 0.2], [1.0, 2.0], offsets=[0.1, -0.2])
    q0, v0, _ = ref(0.0)
    values = {"duration": 1.0, "delta": 0.02, "x0": tuple(np.r_[q0 + 0.1, v0 - 0.3]),
              "reference": ref, "saturate": False}
    values.update(fields)
    return Scenario(**values)


def test_blend_polynomials_meet_their_end_conditions():
    """H_p: 1 → 0, H_v: slope 1 → 0, zero acceleration at both ends; derivatives as stated."""
    hp, hp1, hp2, hv, hv1, hv2 = (np.asarray(v) for v in blend_polynomials(np.array([0.0, 1.0])))
    assert hp.tolist() == [1.0, 0.0] and hp1.tolist() == [0.0, 0.0] and hp2.tolist() == [0, 0]
    assert hv.tolist() == [0.0, 0.0] and hv1.tolist() == [1.0, 0.0] and hv2.tolist() == [0, 0]
    s = np.linspace(0.01, 0.99, 50)
    h = 1e-6
    for f, df in ((0, 1), (1, 2), (3, 4), (4, 5)):
        fd = (blend_polynomials(s + h)[f] - blend_polynomials(s - h)[f]) / (2 * h)
        np.testing.assert_allclose(fd, blend_polynomials(s)[df], atol=1e-6)
    assert np.all(np.diff(blend_polynomials(s)[0]) < 0)  # H_p falls monotonically


def test_soft_start_offsets_start_at_the_measured_error_and_vanish():
    """ε(0) = e_0, ε̇(0) = ė_0, ε̈(0) = 0 and ε = ε̇ = ε̈ = 0 from T_s on."""
    soft = SoftStart(0.5, np.array([1.0, 2.0, 0.3, -0.1]), np.array([0.9, 2.2, 0.0, 0.0]))
    eps, deps, ddeps = soft.offsets(np.array([0.0, 0.5, 0.7]))
    np.testing.assert_allclose(eps[0], [0.1, -0.2])
    np.testing.assert_allclose(deps[0], [0.3, -0.1])
    np.testing.assert_allclose(ddeps[0], [0.0, 0.0], atol=1e-12)
    assert np.all(eps[1:] == 0) and np.all(deps[1:] == 0) and np.all(ddeps[1:] == 0)


@pytest.mark.roundoff  # one machine: the table and the two-instant evaluation, bit for bit
def test_the_tabulated_blend_equals_the_blend_at_each_instant():
    """blend_step(k) (the loop's: a table made once) gives blend(k δ, (k+1) δ)'s bits."""
    rng = np.random.default_rng(5)
    y0, xd0 = rng.standard_normal(6), rng.standard_normal(6)
    soft, delta = SoftStart(0.37, y0, xd0), 0.013
    steps = int(np.ceil(0.37 / delta)) + 1
    soft.on_grid(delta, steps)
    for k in range(steps):
        x, x1, a = rng.standard_normal(6), rng.standard_normal(6), rng.standard_normal(3)
        want = soft.blend(k * delta, (k + 1) * delta, x.copy(), x1.copy(), a.copy())
        got = soft.blend_step(k, x.copy(), x1.copy(), a.copy())
        for w, g in zip(want, got, strict=True):
            assert np.array_equal(w, g)


def test_the_loop_hands_the_blend_from_the_measured_state(two_link):
    """With sensor noise the blend starts at the measured y(0) (not x(0)); the controller is
    reset on x_r(0) = y(0); from T_s on it gets the task reference; the Result's q_d is the
    task reference and q_blend = q_d + ε beside it."""
    sc = _scenario(soft_start=0.4, sensor_noise=1e-3, seed=5)
    ctrl = ReferenceRecorder(two_link)
    result = simulate(two_link, ctrl, sc, progress=False)
    y0, xr0 = ctrl.resets[0]
    np.testing.assert_array_equal(y0, xr0)
    assert not np.allclose(y0, sc.x0, atol=1e-5)  # the noisy measurement
    np.testing.assert_allclose(ctrl.refs[0][0], y0)
    soft = SoftStart(0.4, y0, np.concatenate(sc.reference(0.0)[:2]))
    eps, deps, ddeps = soft.offsets(result.t)
    np.testing.assert_allclose(result.q_blend, result.q_d + eps)
    np.testing.assert_allclose(result.qd_blend, result.qd_d + deps)
    q_d, qd_d, qdd_d = sc.reference.sample(result.t)
    np.testing.assert_array_equal(result.q_d, q_d)  # the task reference
    for k, (xd_k, xd_k1, qdd_k) in enumerate(ctrl.refs):
        np.testing.assert_allclose(xd_k, np.r_[q_d[k] + eps[k], qd_d[k] + deps[k]])
        np.testing.assert_allclose(xd_k1, np.r_[q_d[k + 1] + eps[k + 1],
                                                qd_d[k + 1] + deps[k + 1]])
        np.testing.assert_allclose(qdd_k, qdd_d[k] + ddeps[k], atol=1e-12)
        if k * sc.delta >= 0.4:
            np.testing.assert_array_equal(xd_k, np.r_[q_d[k], qd_d[k]])
    assert result.meta["scenario"]["soft_start"] == 0.4


def test_raw_start_is_unchanged_and_records_no_blend(two_link):
    """soft_start = 0 (the default): the controller gets x_d from t = 0, no q_blend."""
    sc = _scenario()
    ctrl = ReferenceRecorder(two_link)
    result = simulate(two_link, ctrl, sc, progress=False)
    q_d, qd_d, _ = sc.reference.sample(result.t)
    np.testing.assert_array_equal(ctrl.refs[0][0], np.r_[q_d[0], qd_d[0]])
    np.testing.assert_array_equal(ctrl.resets[0][1], np.r_[q_d[0], qd_d[0]])
    assert result.q_blend is None and result.qd_blend is None


def test_blend_is_saved_and_old_files_load(two_link, tmp_path):
    """q_blend / qd_blend round-trip through save/load; a Result written before loads with None."""
    result = simulate(two_link, PDController(two_link), _scenario(soft_start=0.3),
                      progress=False)
    again = Result.load(result.save(tmp_path / "soft.npz"))
    assert again == result and again.q_blend is not None
    np.testing.assert_array_equal(again.q_blend, result.q_blend)
    from pathlib import Path

    old = Result.load(Path(__file__).parents[1] / "data" / "two_link_result_v1.npz")
    assert old.q_blend is None and old.qd_blend is None


def test_sparse_and_batched_runs_blend_the_same(two_link):
    """record_every > 1 keeps q_blend at the recorded instants; simulate_many blends each run
    from its own y(0) as simulate does."""
    sc = _scenario(soft_start=0.3, duration=0.6)
    full = simulate(two_link, PDController(two_link), sc, progress=False)
    sparse = simulate(two_link, PDController(two_link), sc.replace(record_every=3),
                      progress=False)
    idx = np.round(sparse.t / sc.delta).astype(int)
    np.testing.assert_allclose(sparse.q_blend, full.q_blend[idx], atol=1e-12)
    batch = simulate_many(two_link, [PDController(two_link), PDController(two_link)], sc,
                          progress=False)
    for run in batch:
        np.testing.assert_allclose(run.q_blend, full.q_blend, atol=1e-9)
        np.testing.assert_allclose(run.q, full.q, atol=1e-9)


def test_scenario_fields_validate_and_round_trip():
    """soft_start ≥ 0 s and effort_limit > 0 (scalar or per joint) are checked, saved and
    loaded; a dict written before them loads with their defaults."""
    sc = _scenario(soft_start=0.5, effort_limit=(50.0, 20.0))
    again = Scenario.from_dict(sc.to_dict())
    assert again == sc and again.effort_limit == (50.0, 20.0) and again.soft_start == 0.5
    old = sc.to_dict()
    del old["soft_start"], old["effort_limit"]
    legacy = Scenario.from_dict(old)
    assert legacy.soft_start == 0.0 and legacy.effort_limit is None
    assert _scenario(effort_limit=3).effort_limits([10.0, 10.0]).tolist() == [3.0, 3.0]
    for bad in ({"soft_start": -0.1}, {"soft_start": float("nan")}, {"effort_limit": 0.0},
                {"effort_limit": (1.0, -2.0)}, {"effort_limit": float("nan")}):
        with pytest.raises(ConfigError, match=next(iter(bad))):
            _scenario(**bad)
    with pytest.raises(ShapeError, match="effort_limit has 3 entries; expected 1 or n = 2"):
        _scenario(effort_limit=(1.0, 2.0, 3.0))


def test_effort_limit_clips_the_torque_and_is_reported_applied(two_link):
    """The clip uses Scenario.effort_limit, and notify_applied gets the clipped torque."""
    ctrl = ReferenceRecorder(two_link)
    result = simulate(two_link, ctrl, _scenario(saturate=True, effort_limit=(40.0, 7.0)),
                      progress=False)
    assert np.abs(result.u[:, 0]).max() <= 40.0 and np.abs(result.u[:, 1]).max() <= 7.0
    assert result.saturated.any()
    for k, (u, sat) in enumerate(ctrl.applied):
        np.testing.assert_array_equal(u, result.u[k])
        assert sat == bool(result.saturated[k])


class OldHookController(ConstantController):
    """A controller written against notify_saturation only (before notify_applied)."""


def test_controllers_written_against_notify_saturation_keep_working(two_link):
    """The default notify_applied calls notify_saturation(saturated), in simulate and batch."""
    sc = _scenario(saturate=True, effort_limit=5.0, duration=0.2)
    for run in ("simulate", "batch"):
        ctrl = OldHookController(2, torque=[10.0, 1.0])
        result = (simulate(two_link, ctrl, sc, progress=False) if run == "simulate"
                  else simulate_many(two_link, [ctrl], sc, progress=False)[0])
        assert ctrl.saturation == result.saturated.tolist() and all(ctrl.saturation)
