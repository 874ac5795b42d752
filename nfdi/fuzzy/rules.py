"""Takagi–Sugeno rule bases: antecedents, firing strengths θ(z), stacked consequents (§2).

Antecedents are the premise functions z(x), their bounds [z_min, z_max] over the state box and
the structure; consequents are the stacked arrays M (m, n, n), A (m, n, 2n), b (m, n).

Memberships E_j1 = (z_j − z_j^min)/(z_j^max − z_j^min) clipped to [0, 1], E_j2 = 1 − E_j1,
computed as a true division, so a premise at its bound is exactly at its vertex: z = z^max
gives E_j1 = 1, z = z^min gives 0 (x·(1/x) is 1 − 2⁻⁵³ for about 14 % of widths x).

* product (the paper): m = 2^p rules; rule i picks s_j ∈ {max, min} per premise from the bits
  of i (most significant bit ↔ premise 0; bit 1 ↔ max), θ_i = Π_j E_{j,s_j}.
* additive: m = 2p rules; rule 2j ↔ (j, max), rule 2j+1 ↔ (j, min), θ = E/p.
* no premise (p = 0: an arm whose D, C, g are constant over the box): product, one rule,
  θ = (1,) — the linear model.

Both have Σθ = 1, θ ≥ 0 for every z (also outside the box) and a *vertex matrix* V (m, p) with
Σ_i θ_i V_i = z inside the box; the consequents are X_i = X^c + Σ_j V_ij G_j^X, so the blend
Σ θ_i X_i is exactly the affine model X(z) there.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nfdi._checks import readonly
from nfdi.errors import ConfigError, InvalidChoiceError, ShapeError, WrongShapeError
from nfdi.fuzzy.premises import PremiseSet

__all__ = ["MAX_PRODUCT_RULES", "STRUCTURES", "RuleBase", "vertex_matrix"]

STRUCTURES = ("product", "additive")
#: Largest product rule base one may ask for explicitly (2^16 rules).
MAX_PRODUCT_RULES = 2**16
#: Product rule bases up to this many premises use the selector path for one z (p·2^p·2p
#: selector entries: 8 premises → 32 768).
_SELECT_MAX_PREMISES = 8

_multiply, _maximum, _minimum, _array = np.multiply, np.maximum, np.minimum, np.array
_multiply_reduce = np.multiply.reduce


def check_structure(structure: str, p: int, max_rules: int = MAX_PRODUCT_RULES) -> str:
    """Validate a structure name for p premises; ConfigError if product would be too large."""
    if structure not in STRUCTURES:
        raise InvalidChoiceError("structure", structure, STRUCTURES)
    if structure == "additive" and p == 0:
        raise ConfigError("structure='additive' needs at least one premise (θ = E/p); with "
                          "none (D, C, g constant over the box) use 'product': one rule")
    if structure == "product" and 2**p > max_rules:
        raise ConfigError(
            f"structure='product' with p = {p} premises would need 2^{p} = {2**p:,} rules "
            f"(limit {max_rules:,}); use structure='additive' ({2 * p} rules)"
        )
    return structure


def rule_bits(p: int) -> np.ndarray:
    """(2^p, p) bool: bit j of rule i (MSB ↔ premise 0); True ↔ the premise's max."""
    i = np.arange(2**p, dtype=np.int64)[:, None]
    return ((i >> np.arange(p - 1, -1, -1, dtype=np.int64)) & 1).astype(bool)


def vertex_matrix(lower: np.ndarray, upper: np.ndarray, structure: str) -> np.ndarray:
    """V (m, p): the premise vector each rule's consequent is built at (docs/src/theory.md §2).

    product: V_i = (z_j^{s_j}); additive: V_{(j,s)} = p z_j^s e_j.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    p = lower.shape[0]
    if structure == "product":
        return np.where(rule_bits(p), upper, lower)
    V = np.zeros((2 * p, p))
    j = np.arange(p)
    V[2 * j, j] = p * upper
    V[2 * j + 1, j] = p * lower
    return V


class RuleBase:
    """A T-S rule base: antecedents (premises, bounds, structure) and consequents (§2).

    Args:
        premises: the premise functions z(x).
        lower, upper: (p,) premise bounds z^min, z^max over the state box.
        structure: ``"product"`` or ``"additive"``.
        M, A, b: consequents (m, n, n), (m, n, 2n), (m, n): M_i, A_i, b_i.
        meta: free-form description (e.g. how priors were made).

    Attributes:
        n_premises: p, the number of premise variables.
        n_rules: m, the number of rules (2^p product, 2p additive).
        n: the number of joints.
        M, A, b: the consequents M_i, A_i, b_i (read-only arrays).
        lower, upper: z^min, z^max.
        structure: ``"product"`` or ``"additive"``.
    """

    def __init__(self, premises: PremiseSet, lower: Any, upper: Any, structure: str,
                 M: Any, A: Any, b: Any, meta: dict[str, Any] | None = None) -> None:
        self.premises = premises
        p = premises.p
        lower = np.asarray(lower, dtype=float)
        upper = np.asarray(upper, dtype=float)
        if lower.shape != (p,) or upper.shape != (p,):
            raise ShapeError(f"premise bounds must have shape ({p},), got {lower.shape}, "
                             f"{upper.shape}")
        if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))
                and np.all(upper > lower)):
            bad = [premises.names[j] for j in range(p)
                   if not (np.isfinite(lower[j]) and np.isfinite(upper[j]) and upper[j] > lower[j])]
            raise ConfigError(f"premise bounds must be finite with max > min; bad: {bad}")
        self.structure = check_structure(structure, p, max_rules=2**62)
        m = 2**p if structure == "product" else 2 * p
        n = premises.n
        M = np.asarray(M, dtype=float)
        A = np.asarray(A, dtype=float)
        b = np.asarray(b, dtype=float)
        for name, arr, shape in (("M", M, (m, n, n)), ("A", A, (m, n, 2 * n)), ("b", b, (m, n))):
            if arr.shape != shape:
                raise WrongShapeError(f"consequents {name}", shape, arr.shape)
        self.n = n
        self.n_premises = p
        self.n_rules = m
        self.lower = readonly(lower)
        self.upper = readonly(upper)
        self.M = readonly(M)
        self.A = readonly(A)
        self.b = readonly(b)
        self.meta = dict(meta or {})
        self._width = self.upper - self.lower  # E_j1 = (z_j − z_j^min) / width_j
        self._lo = np.array(self.lower)
        self._pshape = (p,)
        self._select = None
        if structure == "product":
            bits = rule_bits(p)
            self._off = np.where(bits, 0.0, 1.0)  # (m, p)
            if p <= _SELECT_MAX_PREMISES:
                # one-step path for a single z: factor j of rule i is F[j + p·bit_ij] with
                # F = [E_·2; E_·1] (2p,); the 0/1 selector S (p·m, 2p) gathers them, premise-major
                rows = (np.arange(p)[None, :] + p * bits).T.ravel()  # (p·m,)
                select = np.zeros((p * m, 2 * p))
                select[np.arange(p * m), rows] = 1.0
                self._select = select
                self._pm_shape = (p, m)
                self._lo_list, self._width_list = self._lo.tolist(), self._width.tolist()
        self._inv_p = np.full(m, 1.0 / max(p, 1))
        self._Mf = self.M.reshape(m, -1)
        self._Af = self.A.reshape(m, -1)

    # ------------------------------------------------------------------ antecedents
    @property
    def premise_names(self) -> tuple[str, ...]:
        """Names of the premises."""
        return self.premises.names

    def memberships(self, z: np.ndarray) -> np.ndarray:
        """E_j1 (…, p) = (z_j − z_j^min)/(z_j^max − z_j^min) clipped to [0, 1]; E_j2 = 1 − E_j1."""
        e = (np.asarray(z, dtype=float) - self._lo) / self._width
        return np.minimum(np.maximum(e, 0.0), 1.0)

    def firing_strengths(self, z: Any) -> np.ndarray:
        """θ (m,) for z (p,), or (N, m) for z (N, p). Σθ = 1, θ ≥ 0 (docs/src/theory.md §2).

        Memberships are clipped to [0, 1], so θ stays a convex weight outside the box too.
        Always a fresh array.
        """
        if not (type(z) is np.ndarray and z.shape == self._pshape and z.dtype == np.float64):
            z = np.asarray(z, dtype=float)
            if z.shape[-1:] != self._pshape or z.ndim > 2:
                raise ShapeError(f"z must have shape ({self.n_premises},) or "
                                 f"(N, {self.n_premises}), got {z.shape}")
            if z.ndim == 2:
                return self._firing_batch(z)
        select = self._select
        if select is None:
            return self._firing_one(z)
        # one z, product rules, p ≤ _SELECT_MAX_PREMISES (the controller's hot path): the same
        # floating-point operations as the batch path with few NumPy calls. Memberships in
        # Python floats; the factors F = [E_·2; E_·1] (2p,) gathered by one product with a 0/1
        # selector (exact: one 1 per row), multiplied premise by premise in one reduction.
        e1 = [
            0.0 if (e := (zj - lo) / w) < 0.0 else (1.0 if e > 1.0 else e)  # NaN stays NaN
            for zj, lo, w in zip(z.tolist(), self._lo_list, self._width_list, strict=True)
        ]
        f = _array([1.0 - e for e in e1] + e1)
        return _multiply_reduce(select.dot(f).reshape(self._pm_shape), axis=0)

    def _firing_one(self, z: np.ndarray) -> np.ndarray:
        """θ (m,) for one z (p,) (float64) without the selector (additive or large p)."""
        e1 = (z - self._lo) / self._width
        e1 = _minimum(_maximum(e1, 0.0), 1.0)
        if self.structure == "product":
            return np.abs(self._off - e1).prod(axis=1)
        theta = np.empty(self.n_rules)  # additive: θ_{2j} = E_j1/p, θ_{2j+1} = E_j2/p
        theta[0::2] = e1
        theta[1::2] = 1.0 - e1
        return _multiply(theta, self._inv_p, out=theta)

    def _firing_batch(self, z: np.ndarray) -> np.ndarray:
        """θ (N, m) for z (N, p)."""
        e1 = (z - self._lo) / self._width
        e1 = np.minimum(np.maximum(e1, 0.0), 1.0)  # faster than np.clip on small arrays
        if self.structure == "product":
            # factor of rule i for premise j: E_j1 if bit j of i is set, else E_j2 = 1 − E_j1
            # |off − E_j1| with off = 0 where the bit is set, 1 elsewhere (E_j1 ∈ [0, 1])
            return np.abs(self._off - e1[:, None, :]).prod(axis=2)
        theta = np.empty((*z.shape[:-1], self.n_rules))
        theta[..., 0::2] = e1
        theta[..., 1::2] = 1.0 - e1
        theta *= 1.0 / self.n_premises
        return theta

    # ------------------------------------------------------------------ consequents
    def blend_theta(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Σθ_i M_i, Σθ_i A_i, Σθ_i b_i) for θ (m,) or (N, m)."""
        theta = np.asarray(theta, dtype=float)
        lead = theta.shape[:-1]
        n = self.n
        M = (theta @ self._Mf).reshape(*lead, n, n)
        A = (theta @ self._Af).reshape(*lead, n, 2 * n)
        b = theta @ self.b
        return M, A, b

    def blend(self, x: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M(x), A(x), b(x)) = Σ θ_i(z(x)) (M_i, A_i, b_i) at x (2n,) or states (N, 2n)."""
        x = np.asarray(x, dtype=float)
        z = self.premises.values_batch(x) if x.ndim == 2 else self.premises.values(x)
        return self.blend_theta(self.firing_strengths(z))

    def with_consequents(self, M: Any, A: Any, b: Any, meta: dict[str, Any] | None = None
                         ) -> RuleBase:
        """A rule base with the same antecedents and new consequents."""
        return RuleBase(self.premises, self.lower, self.upper, self.structure, M, A, b,
                        meta=meta if meta is not None else self.meta)

    def perturbed(self, fraction: float = 0.5, seed: int = 0, *, symmetric: bool = True
                  ) -> RuleBase:
        """The paper's "rule" priors: every consequent entry times a factor in [1, 1+fraction].

        Factors are drawn uniformly and independently (seeded) for M_i, A_i and b_i; with
        ``symmetric`` (default) M_i's factor matrix is symmetric so M_i^0 stays symmetric.
        A_i's zero q-columns stay zero (docs/src/theory.md §2, Section IV-A of the paper).
        """
        fraction = float(fraction)
        if not (np.isfinite(fraction) and fraction >= 0):
            raise ConfigError(f"fraction must be a finite number ≥ 0, got {fraction}")
        rng = np.random.default_rng(seed)
        fM = 1.0 + fraction * rng.random(self.M.shape)
        if symmetric:
            fM = np.triu(fM) + np.swapaxes(np.triu(fM, 1), 1, 2)
        fA = 1.0 + fraction * rng.random(self.A.shape)
        fb = 1.0 + fraction * rng.random(self.b.shape)
        meta = {"kind": "rule", "fraction": fraction, "seed": int(seed), "symmetric": symmetric}
        meta.update({k: self.meta[k] for k in ("delta", "model_fingerprint") if k in self.meta})
        return self.with_consequents(self.M * fM, self.A * fA, self.b * fb, meta=meta)

    @classmethod
    def from_affine(cls, premises: PremiseSet, lower: np.ndarray, upper: np.ndarray,
                    structure: str, affine: Any, delta: float,
                    meta: dict[str, Any] | None = None) -> RuleBase:
        """Consequents M_i = D_i/δ, A_i = [0, M_i − C_i], b_i = −g_i at the rule vertices (§1–§2).

        ``affine`` has D0, GD, C0, GC, g0, Gg (see :class:`nfdi.fuzzy.model.AffineMaps`).
        """
        V = vertex_matrix(lower, upper, structure)
        D, C, g = affine.at(V)
        M = D / delta
        m, n = g.shape
        A = np.concatenate([np.zeros((m, n, n)), M - C], axis=2)
        return cls(premises, lower, upper, structure, M, A, -g, meta=meta)

    def __repr__(self) -> str:
        return (f"RuleBase(structure={self.structure!r}, n_premises={self.n_premises}, "
                f"n_rules={self.n_rules}, n={self.n}, meta={self.meta})")
