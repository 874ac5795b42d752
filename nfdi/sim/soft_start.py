"""The soft start: a reference that begins at the measured state and blends into the task's.

Beyond the paper: docs/src/theory.md §9.1. With ``Scenario.soft_start`` = T_s > 0
the closed loop (:mod:`nfdi.sim.closed_loop`, and so :func:`~nfdi.sim.batch.simulate_many`)
hands every controller the reference

    q_r(t) = q_d(t) + ε(t),   ε(t) = e_0 H_p(s) + ė_0 T_s H_v(s),   s = t / T_s ∈ [0, 1]
    H_p(s) = 1 − 10 s³ + 15 s⁴ − 6 s⁵,   H_v(s) = s − 6 s³ + 8 s⁴ − 3 s⁵

(ε ≡ 0 for t ≥ T_s), with e_0 = y_q(0) − q_d(0) and ė_0 = y_q̇(0) − q̇_d(0) the errors of the
*measured* initial state y(0) (what the controller sees, not the plant's x(0)). The quintic
starts the reference at y(0) with zero added acceleration and joins the task reference with
zero error in position, velocity and acceleration at T_s; H_p falls monotonically from 1 to 0,
its peak slope is 15/8 e_0 / T_s and its peak curvature 10/√3 e_0 / T_s². The same for every
controller; metrics stay against the task reference q_d (the Result records q_r beside it,
``Result.q_blend``, ``Result.qd_blend``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["SoftStart", "blend_polynomials"]

# coefficients of H_p, H_v in powers s⁰..s⁵ (module docstring)
_HP = np.array([1.0, 0.0, 0.0, -10.0, 15.0, -6.0])
_HV = np.array([0.0, 1.0, 0.0, -6.0, 8.0, -3.0])


def blend_polynomials(s: np.ndarray) -> tuple[np.ndarray, ...]:
    """H_p, H_p', H_p'', H_v, H_v', H_v'' at s (clipped to [0, 1]; derivatives in s)."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    out = []
    for coeffs in (_HP, _HV):
        poly = np.polynomial.Polynomial(coeffs)
        out += [poly(s), poly.deriv(1)(s), poly.deriv(2)(s)]
    return tuple(out)


class SoftStart:
    """The blend ε(t) of one run: from the measured y(0) to the task reference over T_s.

    Args:
        duration: T_s (s), > 0.
        y0: the measured initial state y(0) = [q; q̇] (2n,).
        xd0: the task reference's x_d(0) = [q_d(0); q̇_d(0)] (2n,).
    """

    def __init__(self, duration: float, y0: np.ndarray, xd0: np.ndarray) -> None:
        self.duration = float(duration)  # T_s
        y0, xd0 = np.asarray(y0, dtype=float), np.asarray(xd0, dtype=float)
        n = y0.size // 2
        self.n = n
        self.e0 = y0[:n] - xd0[:n]  # e_0
        self.ed0 = y0[n:] - xd0[n:]  # ė_0

    def offsets(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """ε, ε̇, ε̈ at every time of ``times`` (N,): arrays (N, n), zero from T_s on."""
        T = self.duration
        t = np.asarray(times, dtype=float).reshape(-1, 1)
        hp, hp1, hp2, hv, hv1, hv2 = blend_polynomials(t / T)
        eps = self.e0 * hp + self.ed0 * T * hv
        deps = (self.e0 * hp1 + self.ed0 * T * hv1) / T
        ddeps = (self.e0 * hp2 + self.ed0 * T * hv2) / T**2
        return eps, deps, ddeps

    def on_grid(self, delta: float, steps: int) -> None:
        """Tabulate ε, ε̇, ε̈ at the instants t_k = k δ, k = 0..steps, for :meth:`blend_step`
        (the same elementwise arithmetic as :meth:`offsets` at two instants: the same bits)."""
        self._grid = self.offsets(np.arange(steps + 1) * float(delta))

    def blend_step(self, k: int, xd_k: np.ndarray, xd_k1: np.ndarray,
                   qdd_k: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """:meth:`blend` at t_k = k δ and t_k+1 from the table of :meth:`on_grid` (in place)."""
        eps, deps, ddeps = self._grid
        n = self.n
        xd_k[:n] += eps[k]
        xd_k[n:] += deps[k]
        xd_k1[:n] += eps[k + 1]
        xd_k1[n:] += deps[k + 1]
        if qdd_k is not None:
            qdd_k += ddeps[k]
        return xd_k, xd_k1, qdd_k

    def active(self, t: float) -> bool:
        """Whether t lies inside the blend (t < T_s)."""
        return t < self.duration

    def blend(self, t_k: float, t_k1: float, xd_k: np.ndarray, xd_k1: np.ndarray,
              qdd_k: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """x_r(k), x_r(k+1), q̈_r(k) from the task's x_d(k), x_d(k+1), q̈_d(k) (in place)."""
        n = self.n
        eps, deps, ddeps = self.offsets(np.array([t_k, t_k1]))
        xd_k[:n] += eps[0]
        xd_k[n:] += deps[0]
        xd_k1[:n] += eps[1]
        xd_k1[n:] += deps[1]
        if qdd_k is not None:
            qdd_k += ddeps[0]
        return xd_k, xd_k1, qdd_k
