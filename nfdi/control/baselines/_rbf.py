"""Gaussian radial-basis-function layers for the DNN baseline (docs/src/theory.md §7).

ξ_i(z) = exp(−Σ_d ((z_d − c_id) / w_d)²), one unnormalised Gaussian per centre c_i, one width
w_d per input dimension. Centres sit on a full grid over a box (small inputs: the two-link
arm's q ∈ R², (q, q̇) ∈ R⁴) or at a scrambled Latin-hypercube sample of the box
(``scipy.stats.qmc``) when a grid is out of reach (a 6–7-joint arm's (q, q̇) ∈ R¹²).
Grid widths equal the grid spacing (neighbours overlap at e⁻¹); Latin-hypercube widths are
the box side divided by N^{1/d}, the spacing a grid of the same count would have, or — with
:meth:`RBFLayer.covering` — that spacing stretched by κ ≥ 1 until every probe point of the box
lies within one width of a centre (ξ ≥ e⁻¹ somewhere, as on a grid): in 6–14 dimensions
512 centres leave points 1.4–1.7 spacings from the nearest one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from nfdi.errors import ConfigError, ShapeError, WrongShapeError

__all__ = ["COVER_PROBES", "RBFLayer"]

#: Probe points of :meth:`RBFLayer.covering`.
COVER_PROBES = 2048


@dataclass(frozen=True)
class RBFLayer:
    """A layer of N Gaussian basis functions on R^d.

    Attributes:
        centres: c (N, d).
        widths: w (d,) > 0, per input dimension.
        layout: ``"grid"`` or ``"lhs"`` (how the centres were placed).
    """

    centres: np.ndarray
    widths: np.ndarray
    layout: str = "grid"

    def __post_init__(self) -> None:
        c = np.array(self.centres, dtype=float)
        w = np.array(self.widths, dtype=float).reshape(-1)
        if c.ndim != 2 or c.shape[0] < 1:
            raise ShapeError(f"RBF centres must have shape (N, d), got {c.shape}")
        if w.shape != (c.shape[1],):
            raise WrongShapeError("RBF widths", (c.shape[1],), w.shape)
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(w)) and np.all(w > 0)):
            raise ConfigError("RBF centres must be finite and widths finite and > 0")
        c.setflags(write=False)
        w.setflags(write=False)
        object.__setattr__(self, "centres", c)
        object.__setattr__(self, "widths", w)
        object.__setattr__(self, "_scaled", c / w)
        object.__setattr__(self, "_inv_w", 1.0 / w)

    @property
    def size(self) -> int:
        """N, the number of basis functions."""
        return int(self.centres.shape[0])

    @property
    def dim(self) -> int:
        """d, the input dimension."""
        return int(self.centres.shape[1])

    def __call__(self, z: np.ndarray) -> np.ndarray:
        """ξ(z) (N,) for one input z (d,) (no input checks: hot path)."""
        diff = self._scaled - z * self._inv_w  # type: ignore[attr-defined]
        return np.exp(-np.einsum("ij,ij->i", diff, diff))

    @classmethod
    def grid(cls, lower: np.ndarray, upper: np.ndarray, points: int | np.ndarray) -> RBFLayer:
        """Centres on a full grid over [lower, upper] with ``points`` per dimension (≥ 2).

        Widths are the grid spacing (upper − lower) / (points − 1).
        """
        lo, hi = _box(lower, upper)
        pts = np.broadcast_to(np.asarray(points, dtype=int), lo.shape)
        if np.any(pts < 2):
            raise ConfigError(f"an RBF grid needs at least 2 points per dimension, got {pts}")
        total = int(np.prod(pts.astype(float)))
        if total > 200_000:
            raise ConfigError(
                f"an RBF grid of {total} centres over {lo.size} dimensions is out of reach; "
                "use RBFLayer.latin_hypercube(...) with a stated count"
            )
        axes = [np.linspace(a, b, int(p)) for a, b, p in zip(lo, hi, pts, strict=True)]
        mesh = np.meshgrid(*axes, indexing="ij")
        centres = np.stack([m.ravel() for m in mesh], axis=1)
        return cls(centres, (hi - lo) / (pts - 1), "grid")

    @classmethod
    def latin_hypercube(
        cls, lower: np.ndarray, upper: np.ndarray, count: int, seed: int = 0
    ) -> RBFLayer:
        """``count`` centres at a scrambled Latin-hypercube sample of [lower, upper] (seeded).

        Widths are (upper − lower) / count^{1/d}.
        """
        lo, hi = _box(lower, upper)
        if int(count) < 1:
            raise ConfigError(f"RBF centre count must be ≥ 1, got {count}")
        sample = qmc.LatinHypercube(d=lo.size, seed=seed).random(int(count))
        centres = qmc.scale(sample, lo, hi)
        return cls(centres, (hi - lo) / float(count) ** (1.0 / lo.size), "lhs")

    @classmethod
    def covering(cls, lower: np.ndarray, upper: np.ndarray, count: int, seed: int = 0,
                 probes: int = COVER_PROBES) -> RBFLayer:
        """:meth:`latin_hypercube` centres with widths κ (upper − lower) / count^{1/d}, κ ≥ 1 the
        largest distance, in those spacings, from a probe point to its nearest centre
        (``probes`` Latin-hypercube points of the box, seed ``seed + 1``): every probe lies
        within one width of a centre."""
        layer = cls.latin_hypercube(lower, upper, count, seed)
        lo, hi = _box(lower, upper)
        z = qmc.scale(qmc.LatinHypercube(d=lo.size, seed=seed + 1).random(int(probes)), lo, hi)
        a, c = z / layer.widths, layer.centres / layer.widths
        sq = (a * a).sum(axis=1)[:, None] + (c * c).sum(axis=1)[None] - 2.0 * a @ c.T
        kappa = max(1.0, float(np.sqrt(max(sq.min(axis=1).max(), 0.0))))
        return cls(layer.centres, layer.widths * kappa, "lhs")

    def to_json(self) -> dict:
        """Summary for a controller's config (count, layout, widths, box)."""
        return {
            "count": self.size,
            "dim": self.dim,
            "layout": self.layout,
            "widths": self.widths.tolist(),
            "lower": self.centres.min(axis=0).tolist(),
            "upper": self.centres.max(axis=0).tolist(),
        }


def _box(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo = np.asarray(lower, dtype=float).reshape(-1)
    hi = np.asarray(upper, dtype=float).reshape(-1)
    if lo.shape != hi.shape or lo.size < 1:
        raise ShapeError(f"RBF box bounds must have one shape, got {lo.shape} and {hi.shape}")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
        raise ConfigError(f"RBF box must be finite with upper > lower, got {lo} .. {hi}")
    return lo, hi
