"""Exactness certificate of a sector model against Pinocchio (docs/src/theory.md §2).

On fresh states inside the box — uniform ones and velocity corners — it measures, per block
X ∈ {M, A, b}, the worst relative error max ‖X_blend − X_true‖_F / ‖X_true‖_F (entry-wise
ratios blow up on entries near zero), and the fraction of states whose premises fell outside
their sectors (must be 0: outside, the clipped memberships no longer reproduce z).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # annotations only
    from nfdi.fuzzy.model import SectorModel

__all__ = ["EXACTNESS_TOLERANCE", "Certificate", "compute_certificate"]

#: The largest :attr:`Certificate.exactness` (worst of error_M, error_A, error_b) that passes;
#: the tests require it of every shipped extraction.
EXACTNESS_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Certificate:
    """Exactness figures of a sector model.

    Attributes:
        error_M, error_A, error_b: max over states of ‖X − X_true‖_F / ‖X_true‖_F.
        outside_fraction: fraction of states with some premise outside [z_min, z_max].
        n_uniform, n_corners: held-out states drawn uniformly / at velocity corners.
        seed: seed of the held-out states.
    """

    error_M: float
    error_A: float
    error_b: float
    outside_fraction: float
    n_uniform: int
    n_corners: int
    seed: int

    @property
    def exactness(self) -> float:
        """The worst of error_M, error_A, error_b."""
        return max(self.error_M, self.error_A, self.error_b)

    @property
    def passed(self) -> bool:
        """exactness ≤ 1e-9 and no state outside a sector."""
        return self.exactness <= EXACTNESS_TOLERANCE and self.outside_fraction == 0.0

    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable dict."""
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Certificate:
        """Inverse of :meth:`to_json`."""
        return cls(**data)

    def __str__(self) -> str:
        verdict = "PASS" if self.passed else "FAIL"
        return (
            f"exactness {self.exactness:.2e} (M {self.error_M:.2e}, A {self.error_A:.2e}, "
            f"b {self.error_b:.2e}) on {self.n_uniform} uniform + {self.n_corners} "
            f"velocity-corner states; outside a sector: {100 * self.outside_fraction:.3g} % "
            f"[{verdict}]"
        )


def _relative_errors(X: np.ndarray, X_true: np.ndarray) -> np.ndarray:
    axes = tuple(range(1, X.ndim))
    num = np.sqrt(np.sum((X - X_true) ** 2, axis=axes))
    den = np.sqrt(np.sum(X_true**2, axis=axes))
    floor = max(1e-12 * float(den.max(initial=0.0)), np.finfo(float).tiny)
    return num / np.maximum(den, floor)


def compute_certificate(model: SectorModel, *, n_uniform: int = 1000, n_corners: int = 1000,
                        seed: int = 12345) -> Certificate:
    """Certify ``model`` (a SectorModel) on held-out states against its robot.

    The truth comes from the checked public ``Robot.inertia/coriolis/gravity``; the model
    side goes through ``model.rules.blend`` (premise values, firing strengths, consequents).
    """
    box = model.box
    robot = model.robot
    n = robot.n
    rng = np.random.default_rng(seed)
    parts = []
    if n_uniform:
        parts.append(box.sample(n_uniform, seed=seed))
    if n_corners:
        q = rng.uniform(box.q_lower, box.q_upper, size=(n_corners, n))
        parts.append(box.velocity_corners(q, seed=seed + 1))
    X = np.concatenate(parts, axis=0)
    N = X.shape[0]
    D = np.empty((N, n, n))
    C = np.empty((N, n, n))
    g = np.empty((N, n))
    for i in range(N):
        q, v = X[i, :n], X[i, n:]
        D[i] = robot.inertia(q)
        C[i] = robot.coriolis(q, v)
        g[i] = robot.gravity(q)
    M_true = D / model.delta
    A_true = np.concatenate([np.zeros((N, n, n)), M_true - C], axis=2)
    b_true = -g
    rules = model.rules
    z = rules.premises.values_batch(X)
    outside = np.any((z < rules.lower) | (z > rules.upper), axis=1)
    M, A, b = rules.blend_theta(rules.firing_strengths(z))
    return Certificate(
        error_M=float(_relative_errors(M, M_true).max()),
        error_A=float(_relative_errors(A, A_true).max()),
        error_b=float(_relative_errors(b, b_true).max()),
        outside_fraction=float(outside.mean()),
        n_uniform=int(n_uniform),
        n_corners=int(n_corners),
        seed=int(seed),
    )
