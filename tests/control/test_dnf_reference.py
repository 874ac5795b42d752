"""The fast DNFController agrees with the plain law of theory.md §3–§6 (ReferenceDNF)."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.control.dnf import DNFController
from nfdi.control.dnf_reference import ReferenceDNF
from nfdi.control.gains import DNFGains
from nfdi.fuzzy import extract_sector_model

pytestmark = pytest.mark.roundoff  # fast step = plain law to 1e-10 over a closed loop


@pytest.fixture(scope="module")
def models(two_link):
    return {
        "product": extract_sector_model(two_link, delta=0.02, premises="paper"),
        "additive": extract_sector_model(two_link, delta=0.02, structure="additive",
                                         samples=512),
    }


def closed_loop(robot, fast, ref, steps: int, seed: int):
    """Drive both controllers with the same states (a discrete plant under the fast u).

    Returns the largest |u_fast − u_ref| relative to max |u| (per step), the largest
    |Ŵ_fast − Ŵ_ref| relative to the largest |Ŵ| of the run, and that largest |Ŵ|.
    """
    n = robot.n
    rng = np.random.default_rng(seed)
    t = 0.02 * np.arange(steps + 1)
    xd = np.concatenate([0.5 * np.sin(t[:, None] + np.arange(n)),
                         0.5 * np.cos(t[:, None] + np.arange(n))], axis=1)
    x = xd[0] + np.concatenate([0.2 * rng.standard_normal(n), 0.5 * rng.standard_normal(n)])
    fast.reset(x, xd[0])
    ref.reset(x)
    du = dw = 0.0
    w_max = 0.0
    for k in range(steps):
        u = fast.step(k, x, xd[k], xd[k + 1])
        u_ref = ref.step(x, xd[k], xd[k + 1])
        du = max(du, np.abs(u - u_ref).max() / np.abs(u_ref).max())
        w_max = max(w_max, np.abs(ref.W).max())
        dw = max(dw, np.abs(fast.weights - ref.W).max())
        q, v = x[:n], x[n:]
        acc = robot.forward_dynamics(q, v, np.clip(u, -200.0, 200.0))
        x = np.concatenate([q + 0.02 * v, v + 0.02 * acc])
    return du, dw / w_max, w_max


@pytest.mark.parametrize("structure", ["product", "additive"])
@pytest.mark.parametrize(
    "changes",
    [
        {},  # the defaults: normalized law, previous regressor, σ = 2.5e-6
        {"learning_law": "printed", "eta_scale": 1e-6, "learning_regressor": "current"},
        {"sigma": 0.5},  # the leak folds the weight scale back into V every ~10 steps
        {"weight_init": "random", "weight_init_scale": 0.1, "sigma": 1e-2,
         "theta_source": "dnf", "sector_denominator": "derived"},
    ],
)
def test_fast_step_agrees_with_the_plain_law(two_link, models, structure, changes):
    """u(k) and Ŵ(k) of DNFController equal the plain sums of §4–§6 to round-off, 60 steps."""
    model = models[structure]
    priors = model.rule_priors(0.5, seed=1)
    gains = DNFGains(delta=0.02, alpha_M="estimate", **changes)
    W0 = None
    if "weight_init" in changes:  # with a prior weight W_0 too
        W0 = 0.05 * np.random.default_rng(4).standard_normal((2, (3 * 2 + 1) * model.n_rules))
    fast = DNFController(model, priors, gains, W0=W0)
    fast.reset(np.zeros(4), np.zeros(4))
    ref = ReferenceDNF(model, priors, gains, W_start=fast.weights, W0=W0)
    du, dw, w_max = closed_loop(two_link, fast, ref, 60, seed=len(changes))
    assert w_max > 1e-3  # learning moved the weights
    assert du < 1e-10
    assert dw < 1e-10
