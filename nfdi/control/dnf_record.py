"""The DNF's diagnostics of a whole run, kept as the values its steps already hold.

A run's record (:mod:`nfdi.sim.recording`) asks the controller's ``diagnostics()`` after each
step and stacks the dicts. For the DNF controller that dict is derived from what the step
kept (its buffers, θ's premises z, the adaptive state: :mod:`nfdi.control.dnf_diagnostics`),
and building it — eighteen keys, a dozen small arrays — costs about as much as a third of the
step itself. :class:`DNFRecord` instead copies, after each step, the few values the
diagnostics are made of into preallocated rows (one slice assignment each), and derives the
diagnostics of all recorded steps at once in :meth:`DNFRecord.diagnostics`, with the same
elementwise operations as ``diagnostics()`` (docs/src/theory.md §4–§6):

    u_Ic = −R_prior,φ̂,  u_Ia = −ws R_weight,φ̂,  u_I = u_Ic + u_Ia,
    u_p = −R_prior,ψ + (−ws R_weight,ψ),  sector A_l = scale / r_l,

so the arrays are the stacked ``diagnostics()`` bit for bit (tests/control/test_dnf_record.py).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["DNFRecord"]


class DNFRecord:
    """The diagnostics of up to ``rows`` steps of one DNF controller (rows written in turn).

    Args:
        controller: the :class:`~nfdi.control.dnf.DNFController` whose steps are recorded.
        rows: the number of steps to hold.
    """

    def __init__(self, controller: Any, rows: int) -> None:
        n = controller.n
        self.controller, self.rows, self.n = controller, rows, n
        self._block_start = 3 * controller.K  # S_e, S_0, S, x̂(k+1), q̂ − q_d in L ξ
        self.R = np.empty((rows, 2 * n, 2))  # columns against φ̂, ψ (prior rows, weight rows)
        self.block = np.empty((rows, 6 * n))
        self.x_hat = np.empty((rows, 2 * n))
        self.u_n = np.empty((rows, n))
        self.scalars = np.empty((rows, 5))  # p, h, scale, ws, ‖Ŵ‖_F
        self.flags = np.empty((rows, 2), dtype=bool)  # sector_hit, learning_frozen
        self.outside = np.empty(rows, dtype=np.int64)
        self.z: np.ndarray | None = None  # premises, when the model has bounds (made at row 0)

    @property
    def row_bytes(self) -> int:
        """Bytes of one step's diagnostics (the stacked dict's, for the memory budget)."""
        floats = 12 * self.n + 3  # u_I … u_n, W_norm, p, h, S, S0, Se, x̂, A, q̂ − q_d
        return 8 * floats + 2 + 8 * 2  # two flags, two integer counts

    def record(self, row: int) -> None:
        """Keep the values of the controller's last step in ``row``."""
        ctrl = self.controller
        R, lin, z, x_hat, u_n, p, h, hit, scale, frozen, W_norm, ws = ctrl._last
        self.R[row] = R[:, :2]
        o = self._block_start
        self.block[row] = lin[o : o + 6 * self.n]
        self.x_hat[row] = x_hat
        self.u_n[row] = u_n
        self.scalars[row] = (p, h, scale, ws, ctrl._weight_norm() if W_norm is None else W_norm)
        self.flags[row] = (hit, frozen)
        self.outside[row] = ctrl._outside
        if ctrl._zlo is not None:
            if self.z is None:
                self.z = np.empty((self.rows, np.shape(z)[0]))
            self.z[row] = z

    def diagnostics(self, rows: int) -> dict[str, np.ndarray]:
        """The diagnostics of rows 0..rows−1: ``diagnostics()`` of each step, stacked."""
        ctrl, n = self.controller, self.n
        neg = -self.R[:rows]
        neg[:, n:] *= self.scalars[:rows, 3, None, None]
        u_Ic, u_Ia = neg[:, :n, 0], neg[:, n:, 0]
        block, scalars = self.block[:rows], self.scalars[:rows]
        clipped = np.zeros(rows, dtype=np.int64)
        if ctrl._zlo is not None and self.z is not None:
            z = self.z[:rows]
            clipped = np.count_nonzero((z < ctrl._zlo) | (z > ctrl._zhi), axis=1).astype(np.int64)
        return {  # in the order of nfdi.control.dnf_diagnostics.DIAGNOSTIC_KEYS
            "u_I": u_Ic + u_Ia,
            "u_Ic": u_Ic,
            "u_Ia": u_Ia,
            "u_p": neg[:, :n, 1] + neg[:, n:, 1],
            "u_n": self.u_n[:rows].copy(),
            "W_norm": scalars[:, 4].copy(),
            "p": scalars[:, 0].copy(),
            "h": scalars[:, 1].copy(),
            "sector_hit": self.flags[:rows, 0].copy(),
            "premise_clipped": clipped,
            "S": block[:, 2 * n : 3 * n].copy(),
            "S0": block[:, n : 2 * n].copy(),
            "Se": block[:, :n].copy(),
            "x_hat": self.x_hat[:rows].copy(),
            "learning_frozen": self.flags[:rows, 1].copy(),
            "sector": ctrl._inv_r * scalars[:, 2, None],
            "dnf_error": block[:, 5 * n : 6 * n].copy(),
            "outside_box": self.outside[:rows].copy(),
        }
