"""The DNF state after a clipped step (nfdi.control.dnf_realign, DNFGains.after_clip)."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.control.dnf import DNFController
from nfdi.control.dnf_realign import realigned_state
from nfdi.control.dnf_reference import ReferenceDNF
from nfdi.control.gains import DNFGains
from nfdi.errors import InvalidChoiceError
from nfdi.fuzzy import extract_sector_model


@pytest.fixture(scope="module")
def model(two_link):
    return extract_sector_model(two_link, delta=0.02, premises="paper")


def _clipped_loop(robot, controllers, steps, limit):
    """Drive the controllers with one state trajectory (the first one's clipped torque on a
    discrete plant); each is told the applied torque. Returns the per-step outputs."""
    n = robot.n
    t = 0.02 * np.arange(steps + 1)
    xd = np.concatenate([0.5 * np.sin(t[:, None] + np.arange(n)),
                         0.5 * np.cos(t[:, None] + np.arange(n))], axis=1)
    x = xd[0] + np.array([0.3, -0.2, 0.5, -0.8])
    for c in controllers:
        c.reset(x, xd[0]) if isinstance(c, DNFController) else c.reset(x)
    out = []
    for k in range(steps):
        us = [c.step(k, x, xd[k], xd[k + 1]) if isinstance(c, DNFController)
              else c.step(x, xd[k], xd[k + 1]) for c in controllers]
        applied = np.clip(us[0], -limit, limit)
        clipped = bool(np.any(applied != us[0]))
        for c in controllers:
            c.notify_applied(applied, clipped)
        out.append((us, [np.array(c.dnf_state if isinstance(c, DNFController) else c.x_hat)
                         for c in controllers], clipped))
        q, v = x[:n], x[n:]
        acc = robot.forward_dynamics(q, v, applied)
        x = np.concatenate([q + 0.02 * v, v + 0.02 * acc])
    return out


def test_fast_realignment_agrees_with_the_plain_law(two_link, model):
    """With clips, DNFController and ReferenceDNF give the same u(k) and x̂(k+1) to
    round-off; realigning changes x̂ against the paper's assigned state."""
    priors = model.rule_priors(0.5, seed=2)
    gains = DNFGains.tuned(after_clip="realign")
    fast = DNFController(model, priors, gains)
    ref = ReferenceDNF(model, priors, gains)
    paper = DNFController(model, priors, gains.replace(after_clip="assigned"))
    out = _clipped_loop(two_link, [fast, ref, paper], 40, limit=150.0)
    assert sum(c for *_, c in out) >= 3
    scale = max(np.abs(us[1]).max() for us, _, _ in out)
    for us, states, _ in out:
        assert np.abs(us[0] - us[1]).max() <= 1e-10 * scale
        np.testing.assert_allclose(states[0], states[1], rtol=0, atol=1e-9)
    assert max(np.abs(s[0] - s[2]).max() for _, s, _ in out) > 1e-3


def test_realigned_state_is_the_models_response_to_the_missing_torque(two_link, model):
    """After a clipped first step: q̂(1) as assigned, q̂̇(1) = assigned + M̂⁻¹ (u − u_c) with
    M̂ = Σθ_i M_i^0 at x(0) (no learned weights yet)."""
    priors = model.physical_priors(0.5, 1)
    x0, xd0 = np.array([0.4, -0.3, 0.0, 0.0]), np.zeros(4)
    ctrl = DNFController(model, priors, DNFGains.tuned(after_clip="realign"))
    ctrl.reset(x0, xd0)
    u_c = ctrl.step(0, x0, xd0, xd0)
    assigned = ctrl.dnf_state
    applied = np.clip(u_c, -50.0, 50.0)
    assert np.any(applied != u_c)
    ctrl.notify_applied(applied, True)
    theta = model.rules.firing_strengths(model.premise_values(x0))
    M_hat = np.tensordot(theta, np.asarray(priors.M), axes=1)
    moved = ctrl.dnf_state
    np.testing.assert_array_equal(moved[:2], assigned[:2])
    np.testing.assert_allclose(moved[2:], assigned[2:] + np.linalg.solve(M_hat, applied - u_c),
                               rtol=1e-10)
    quiet = DNFController(model, priors, DNFGains.tuned(after_clip="realign"))
    quiet.reset(x0, xd0)
    quiet.step(0, x0, xd0, xd0)
    quiet.notify_applied(applied, False)  # not clipped: nothing moves
    np.testing.assert_array_equal(quiet.dnf_state, assigned)


def test_indefinite_blend_is_left_as_assigned():
    """realigned_state refuses an M̂ whose symmetric part is not positive definite."""
    x = np.array([0.0, 0.0, 1.0, 2.0])
    assert realigned_state(x, np.diag([1.0, -1.0]), np.array([1.0, 1.0])) is None
    np.testing.assert_allclose(realigned_state(x, np.diag([2.0, 4.0]), np.array([1.0, 1.0])),
                               [0.0, 0.0, 1.5, 2.25])


def test_after_clip_defaults_and_choices():
    """The rule's DNFGains realign; the paper's and the tuned two-link gains keep the paper's
    state; anything else is refused with the choices."""
    assert DNFGains().after_clip == "realign"
    assert DNFGains.paper().after_clip == DNFGains.tuned().after_clip == "assigned"
    with pytest.raises(InvalidChoiceError, match="after_clip"):
        DNFGains(after_clip="reset")
