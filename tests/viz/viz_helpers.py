"""Helpers of the viz tests (a module name unique in the tests tree, unlike ``conftest``)."""

from __future__ import annotations

import numpy as np


def synthetic_result(robot, duration: float, delta: float = 0.02, *, diagnostics=None):
    """A Result with a sinusoidal q_d and a decaying error (no simulation)."""
    from nfdi.sim import Result

    t = np.arange(0.0, duration + 1e-9, delta)
    n = robot.n
    amp = np.linspace(0.6, 0.3, n)
    q_d = amp * np.sin(2 * np.pi * 0.25 * t[:, None] + np.arange(n))
    q = q_d + 0.4 * np.exp(-t[:, None] / 2.0) * np.cos(3 * t[:, None])
    k = len(t) - 1
    u = 10.0 * np.sin(t[:-1, None] + np.arange(n))
    return Result(t=t, q=q, qd=np.gradient(q, t, axis=0), q_d=q_d,
                  qd_d=np.gradient(q_d, t, axis=0), u=u, tau_dist=np.zeros((k, n)),
                  saturated=np.zeros(k, dtype=bool), step_time=np.full(k, 1e-4),
                  diagnostics=diagnostics or {},
                  meta={"plant": robot.source, "joint_names": list(robot.joint_names),
                        "controller_name": "synthetic"})
