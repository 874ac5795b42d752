"""The Robot's unchecked fast paths, for the extractor's sampling and the controller's loops.

No shape checks, float64 contiguous inputs only; they return what Pinocchio's bindings return
(fresh arrays in Pinocchio 4, crba's symmetrized; :meth:`FastPaths._probe_bindings` checks
which). The checked forms are :class:`~nfdi.robot.Robot`'s ``inertia``, ``coriolis``,
``gravity`` and ``forward_dynamics``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from nfdi.robot._attributes import RobotAttributes

__all__ = ["FastPaths"]


class FastPaths(RobotAttributes):
    """Mixin of :class:`~nfdi.robot.Robot`: dynamics terms without input checks."""

    def _probe_bindings(self) -> None:
        """Record whether the bindings return fresh arrays and crba a symmetric D.

        Pinocchio 4's Python crba, computeCoriolisMatrix, computeGeneralizedGravity, aba, rnea
        and nonLinearEffects return new arrays, crba's with the lower triangle filled; older
        bindings returned views of Data's buffers with only D's upper triangle valid. The
        checked wrappers copy and symmetrize only when needed (probed once, at a generic
        state).
        """
        n = self.n
        q = 0.3 + 0.1 * np.arange(n, dtype=float)
        v = 1.0 - 0.2 * np.arange(n, dtype=float)
        model, data = self.model, self.data
        D = pin.crba(model, data, q)
        C = pin.computeCoriolisMatrix(model, data, q, v)
        g = pin.computeGeneralizedGravity(model, data, q)
        D2 = pin.crba(model, data, q + 0.5)
        others = (pin.aba(model, data, q, v, g), pin.nonLinearEffects(model, data, q, v),
                  pin.rnea(model, data, q, v, v))
        fresh = all(a.flags.owndata for a in (D, C, g, *others)) and not np.shares_memory(D, D2)
        self._pin_fresh = fresh
        self._pin_symmetric = fresh and bool(np.array_equal(D, D.T) and np.array_equal(D2, D2.T))
        self._upper = np.triu(np.ones((n, n), dtype=bool))
        self._shape_n = (n,)

    def aba(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """:meth:`forward_dynamics` without input checks, for hot loops (float64 (n,) only)."""
        return pin.aba(self.model, self.data, q, v, tau)  # a fresh array (owns its data)

    def terms_unchecked(
        self, q: np.ndarray, v: np.ndarray, need_d: bool, need_c: bool, need_g: bool
    ) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        """(D with a valid upper triangle, C, g) at one state; entries not needed are None.

        The arrays are what the bindings return: treat them as valid until the next call on
        this robot (older Pinocchio returns its buffers), and D's lower triangle as unset.
        """
        model, data = self.model, self.data
        D = pin.crba(model, data, q) if need_d else None
        C = pin.computeCoriolisMatrix(model, data, q, v) if need_c else None
        g = pin.computeGeneralizedGravity(model, data, q) if need_g else None
        return D, C, g

    def inertia_column_jacobian(self, q: np.ndarray, b: int) -> np.ndarray:
        """∂(D(q) e_b)/∂q (n, n): row a is the q-gradient of D_ab (a fresh array).

        From Pinocchio's RNEA derivatives at q̇ = 0, q̈ = e_b (τ = D e_b + g) minus the
        gravity derivatives: two O(n²) passes instead of n Coriolis matrices.
        """
        n = self.n
        e = np.zeros(n)
        e[b] = 1.0
        model, data = self.model, self.data
        dtau = np.array(pin.computeRNEADerivatives(model, data, q, np.zeros(n), e)[0])
        return dtau - pin.computeGeneralizedGravityDerivatives(model, data, q)

    def coriolis_column_jacobian(self, q: np.ndarray, v: np.ndarray, b: int
                                 ) -> tuple[np.ndarray, np.ndarray]:
        """C(q, q̇) e_b (n,) and its q-Jacobian ∂(C(q, q̇) e_b)/∂q (n, n) (fresh arrays).

        Pinocchio's C is Christoffel-consistent, C(q, u) w = C(q, w) u, so C(q, q̇) e_b is the
        polarization ¼ [h(q̇ + e_b) − h(q̇ − e_b)] of the velocity product
        h(w) = C(q, w) w = rnea(q, w, 0) − g(q). Its q-Jacobian is ¼ the difference of two
        RNEA q-derivatives (g cancels), and ∂h/∂w = 2 C(q, w) gives the column: two O(n²)
        passes instead of the n + 1 Coriolis matrices of a difference gradient.
        """
        model, data = self.model, self.data
        zero = np.zeros(self.n)
        w = np.array(v, dtype=float)
        w[b] += 1.0
        dq_plus, dv_plus, _ = pin.computeRNEADerivatives(model, data, q, w, zero)
        jacobian, column = np.array(dq_plus), np.array(dv_plus[:, b])  # copies: Data's buffers
        w[b] -= 2.0
        dq_minus, dv_minus, _ = pin.computeRNEADerivatives(model, data, q, w, zero)
        jacobian -= dq_minus
        column += dv_minus[:, b]
        return 0.25 * column, 0.25 * jacobian

    def coriolis_basis(self, q: np.ndarray) -> np.ndarray:
        """B (n, n, n) with B[k] = C(q, e_k), so C(q, q̇) = Σ_k q̇_k B[k] (C is linear in q̇)."""
        n = self.n
        out = np.empty((n, n, n))
        e = np.zeros(n)
        for k in range(n):
            e[k] = 1.0
            out[k] = pin.computeCoriolisMatrix(self.model, self.data, q, e)
            e[k] = 0.0
        return out

    def sample_terms(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """D, C, g at every row of X = [q; q̇] (N, 2n).

        Returns:
            D (N, n, n) symmetric, C (N, n, n) = C(q_i, q̇_i), g (N, n).
        """
        X = np.ascontiguousarray(X, dtype=float)
        N, n = X.shape[0], self.n
        model, data = self.model, self.data
        D, C, g = np.empty((N, n, n)), np.empty((N, n, n)), np.empty((N, n))
        for i in range(N):
            q = X[i, :n]
            D[i] = pin.crba(model, data, q)
            C[i] = pin.computeCoriolisMatrix(model, data, q, X[i, n:])
            g[i] = pin.computeGeneralizedGravity(model, data, q)
        iu = np.triu_indices(n, 1)
        D[:, iu[1], iu[0]] = D[:, iu[0], iu[1]]
        return D, C, g
