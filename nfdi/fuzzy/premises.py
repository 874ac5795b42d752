"""Premise variables z(x) of a sector model (docs/src/theory.md §2, §8).

Three kinds, one interface (:class:`PremiseSet`):

* :class:`EntryPremises` — entries of the model's own D(q), C(q, q̇), g(q), as chosen by the
  automatic extraction (or named by hand, e.g. ``"C[1,0]"``);
* :class:`PaperPremises` — the paper's z1..z5 for a planar two-link arm, closed form (§8);
* :class:`CallablePremises` — arbitrary user functions (cannot be saved).

Each premise has a *kind* that tells the extraction how to bound it over the state box:
``"position"`` (a function of q only), ``"velocity-linear"`` (z = w(q)·q̇, bounded exactly per
sampled q over the velocity box) or ``"state"`` (anything else; bounded from samples that
include velocity corners).
"""

from __future__ import annotations

import math
import re
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi.errors import (
    ConfigError,
    ExtractionError,
    SerializationError,
    WrongShapeError,
)

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot

__all__ = [
    "CallablePremises",
    "EntryPremises",
    "PaperPremises",
    "PremiseSet",
    "parse_entry",
    "premises_from_spec",
]

POSITION, VELOCITY_LINEAR, STATE = "position", "velocity-linear", "state"
_array = np.array
_ENTRY_RE = re.compile(r"^\s*([DCg])\s*\[\s*(\d+)\s*(?:,\s*(\d+)\s*)?\]\s*(?:\(.*\))?\s*$")


def _check_state(x: Any, n: int) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.shape != (2 * n,):
        raise WrongShapeError("x = [q; q̇]", (2 * n,), x.shape)
    return x


def _check_states(X: Any, n: int) -> np.ndarray:
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[1] != 2 * n:
        raise WrongShapeError("states", f"(N, {2 * n})", X.shape)
    return X


class PremiseSet(ABC):
    """Premise functions z_j(x), j = 1..p (docs/src/theory.md §2).

    Attributes:
        n: number of joints of the robot they are computed from.
        names: human-readable name of each premise.
        kinds: ``"position"``, ``"velocity-linear"`` or ``"state"`` per premise.
        groups: the dynamics term each premise comes from: ``"D"``, ``"C"``, ``"g"``, or
            ``"user"`` (unknown).
    """

    n: int
    names: tuple[str, ...]
    kinds: tuple[str, ...]
    groups: tuple[str, ...]

    @property
    def p(self) -> int:
        """Number of premises p."""
        return len(self.names)

    @abstractmethod
    def values(self, x: np.ndarray) -> np.ndarray:
        """z(x) (p,) at one state x = [q; q̇] (2n,). Hot path (every control step)."""

    def values_batch(self, X: np.ndarray) -> np.ndarray:
        """z at every row of X (N, 2n) -> (N, p)."""
        X = _check_states(X, self.n)
        out = np.empty((X.shape[0], self.p))
        for i in range(X.shape[0]):
            out[i] = self.values(X[i])
        return out

    def velocity_gradient(self, Q: np.ndarray) -> np.ndarray:
        """w(q) (N, p, n) for the velocity-linear premises (z_j = w_j(q)·q̇); 0 for others."""
        raise NotImplementedError(f"{type(self).__name__} has no velocity-linear premises")

    @abstractmethod
    def spec(self) -> dict[str, Any]:
        """JSON description from which :func:`premises_from_spec` rebuilds them."""


# ---------------------------------------------------------------------- entries of D, C, g
def parse_entry(text: str, n: int) -> tuple[str, int, int]:
    """``"D[0,1]"``, ``"C[1,0](q, q̇)"``, ``"g[1]"`` -> (group, a, b) (0-based; b = 0 for g).

    D entries are normalised to the upper triangle (a ≤ b).
    """
    m = _ENTRY_RE.match(text)
    if not m:
        raise ConfigError(
            f"premise {text!r} is not an entry name; use 'D[a,b]', 'C[a,b]' or 'g[a]' "
            f"(0-based, a, b < {n})"
        )
    group, a, b = m.group(1), int(m.group(2)), m.group(3)
    if group == "g":
        if b is not None:
            raise ConfigError(f"premise {text!r}: g takes one index, e.g. 'g[1]'")
        b_i = 0
    else:
        if b is None:
            raise ConfigError(f"premise {text!r}: {group} takes two indices, e.g. '{group}[0,1]'")
        b_i = int(b)
    if a >= n or b_i >= n:
        raise ConfigError(f"premise {text!r}: index out of range for a {n}-joint robot")
    if group == "D" and a > b_i:
        a, b_i = b_i, a
    return group, a, b_i


def entry_name(group: str, a: int, b: int) -> str:
    """Human-readable name of an entry premise, e.g. ``C[1,0](q, q̇)``."""
    if group == "D":
        return f"D[{a},{b}](q)"
    if group == "C":
        return f"C[{a},{b}](q, q̇)"
    return f"g[{a}](q)"


class EntryPremises(PremiseSet):
    """Premises that are entries of the robot's D(q), C(q, q̇), g(q) (docs/src/theory.md §2).

    Args:
        robot: the nominal ``nfdi.Robot`` they are evaluated on.
        entries: (group, a, b) triples, group ∈ {"D", "C", "g"} (b ignored for g), in premise
            order; none for an arm whose D, C, g are constant (the one-rule model).
    """

    def __init__(self, robot: Robot, entries: Sequence[tuple[str, int, int]]) -> None:
        self.robot = robot
        self.n = n = int(robot.n)
        norm: list[tuple[str, int, int]] = []
        for group, a, b in entries:
            if group not in ("D", "C", "g"):
                raise ConfigError(f"entry group must be 'D', 'C' or 'g', got {group!r}")
            a, b = int(a), (0 if group == "g" else int(b))
            if not (0 <= a < n and 0 <= b < n):
                raise ConfigError(f"entry {group}[{a},{b}] out of range for {n} joints")
            if group == "D" and a > b:
                a, b = b, a
            norm.append((group, a, b))
        if len(set(norm)) != len(norm):
            raise ConfigError(f"duplicate premise entries in {norm}")
        self.entries = tuple(norm)
        self.names = tuple(entry_name(*e) for e in norm)
        self.groups = tuple(e[0] for e in norm)
        self.kinds = tuple(VELOCITY_LINEAR if g == "C" else POSITION for g in self.groups)
        idx = {g: np.array([j for j, e in enumerate(norm) if e[0] == g], dtype=np.intp)
               for g in ("D", "C", "g")}
        flat = {g: np.array([e[1] * n + e[2] if g != "g" else e[1] for e in norm if e[0] == g],
                            dtype=np.intp) for g in ("D", "C", "g")}
        self._slot = idx
        self._flat = flat
        self._need = {g: bool(idx[g].size) for g in idx}

    def values(self, x: np.ndarray) -> np.ndarray:
        """z(x) (p,): the chosen entries of D(q), C(q, q̇), g(q) at x = [q; q̇]."""
        x = _check_state(x, self.n)
        n = self.n
        D, C, g = self.robot.terms_unchecked(x[:n], x[n:], self._need["D"], self._need["C"],
                           self._need["g"])
        z = np.empty(len(self.entries))
        if D is not None:
            z[self._slot["D"]] = D.ravel()[self._flat["D"]]
        if C is not None:
            z[self._slot["C"]] = C.ravel()[self._flat["C"]]
        if g is not None:
            z[self._slot["g"]] = g[self._flat["g"]]
        return z

    def from_terms(self, D: np.ndarray, C: np.ndarray, g: np.ndarray) -> np.ndarray:
        """z from precomputed D (N, n, n), C (N, n, n), g (N, n) -> (N, p)."""
        N = D.shape[0]
        z = np.empty((N, len(self.entries)))
        z[:, self._slot["D"]] = D.reshape(N, -1)[:, self._flat["D"]]
        z[:, self._slot["C"]] = C.reshape(N, -1)[:, self._flat["C"]]
        z[:, self._slot["g"]] = g[:, self._flat["g"]]
        return z

    def velocity_gradient(self, Q: np.ndarray) -> np.ndarray:
        """w (N, p, n): w[i, j, k] = C_ab(q_i, e_k) for C premises, 0 for D/g premises."""
        Q = np.asarray(Q, dtype=float)
        out = np.zeros((Q.shape[0], self.p, self.n))
        if not self._need["C"]:
            return out
        for i in range(Q.shape[0]):
            B = self.robot.coriolis_basis(np.ascontiguousarray(Q[i]))
            out[i, self._slot["C"], :] = B.reshape(self.n, -1)[:, self._flat["C"]].T
        return out

    def spec(self) -> dict[str, Any]:
        """``{"kind": "entries", "entries": [[group, a, b], ...]}``."""
        return {"kind": "entries", "entries": [list(e) for e in self.entries]}


# ---------------------------------------------------------------------- the paper's z1..z5
class PaperPremises(PremiseSet):
    """The paper's premises (30) for a planar two-link arm, closed form (docs/src/theory.md §8).

    With f(q2) = β_c cos q2 + β_s sin q2 the varying part of D12 (= m2 r1 r2 cos φ for the
    paper's arm, φ = q2) and f' its derivative:

        z1 = f(q2)                      ∝ varying part of D12
        z2 = −f'(q2) q̇2                 ∝ sin q2 · q̇2
        z3 = −f'(q2) q̇1                 ∝ sin q2 · q̇1
        z4 = (a4 cos(q1+q2) + b4 sin(q1+q2)) / |g|     = g2(q)/|g|     (∝ m2 r2 cos(θ+φ))
        z5 = (a5 cos q1 + b5 sin q1) / |g|             = (g1 − g2)/|g| (∝ (m1+m2) r1 cos θ)

    The six coefficients are fitted to the robot (:meth:`fit`), so the premises follow the
    URDF's zero angles and axis signs.
    """

    NAMES = (
        "z1 = D[0,1] varying part ∝ cos q2",
        "z2 ∝ sin q2 · q̇2",
        "z3 ∝ sin q2 · q̇1",
        "z4 ∝ g[1](q)",
        "z5 ∝ g[0](q) − g[1](q)",
    )
    COEFFICIENTS = ("beta_c", "beta_s", "a4", "b4", "a5", "b5")

    def __init__(self, coefficients: dict[str, float]) -> None:
        missing = [k for k in self.COEFFICIENTS if k not in coefficients]
        if missing:
            raise ConfigError(f"paper premises need coefficients {missing}")
        self.coefficients = {k: float(coefficients[k]) for k in self.COEFFICIENTS}
        self.n = 2
        self.names = self.NAMES
        self.kinds = (POSITION, VELOCITY_LINEAR, VELOCITY_LINEAR, POSITION, POSITION)
        self.groups = ("D", "C", "C", "g", "g")
        c = self.coefficients
        self._bc, self._bs = c["beta_c"], c["beta_s"]
        self._a4, self._b4, self._a5, self._b5 = c["a4"], c["b4"], c["a5"], c["b5"]
        self._coef = (self._bc, self._bs, self._a4, self._b4, self._a5, self._b5)

    @classmethod
    def fit(cls, robot: Robot, samples: int = 256, seed: int = 0, tol: float = 1e-8
            ) -> PaperPremises:
        """Fit the six coefficients to a planar two-link robot.

        Raises:
            ExtractionError: the robot is not a two-link arm, or its D12 / g are not of the
                planar form above (fit residual above ``tol``, relative).
        """
        if int(robot.n) != 2:
            raise ExtractionError(
                "premises='paper' is the preset of the planar two-link arm (docs/src/theory.md "
                f"§8); "
                f"robot '{robot.name}' has {robot.n} joints — use premises='auto'"
            )
        rng = np.random.default_rng(seed)
        Q = rng.uniform(-np.pi, np.pi, size=(samples, 2))
        d12 = np.empty(samples)
        g = np.empty((samples, 2))
        zero = np.zeros(2)
        for i in range(samples):
            D, _, gi = robot.terms_unchecked(np.ascontiguousarray(Q[i]), zero, True, False, True)
            d12[i] = D[0, 1]
            g[i] = gi
        gnorm = float(np.linalg.norm(robot.gravity_vector)) or 1.0

        def lsq(basis: np.ndarray, y: np.ndarray, what: str) -> np.ndarray:
            coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
            res = np.linalg.norm(basis @ coef - y) / max(np.linalg.norm(y), 1e-300)
            if res > tol and np.linalg.norm(y) > 1e-12 * samples:
                raise ExtractionError(
                    f"premises='paper' does not fit robot '{robot.name}': {what} is not of the "
                    f"planar two-link form (relative residual {res:.2e}); use premises='auto'"
                )
            return coef

        s = Q[:, 0] + Q[:, 1]
        cd = lsq(np.stack([np.ones(samples), np.cos(Q[:, 1]), np.sin(Q[:, 1])], 1), d12, "D[0,1]")
        c4 = lsq(np.stack([np.cos(s), np.sin(s)], 1), g[:, 1], "g[1]")
        c5 = lsq(np.stack([np.cos(Q[:, 0]), np.sin(Q[:, 0])], 1), g[:, 0] - g[:, 1],
                 "g[0] − g[1]")
        return cls({"beta_c": cd[1], "beta_s": cd[2], "a4": c4[0] / gnorm, "b4": c4[1] / gnorm,
                    "a5": c5[0] / gnorm, "b5": c5[1] / gnorm})

    def values(self, x: np.ndarray) -> np.ndarray:
        """z1..z5 at x = [q1, q2, q̇1, q̇2] (closed form, a few µs)."""
        if type(x) is not np.ndarray or x.shape != (4,):
            x = _check_state(x, 2)
        q1, q2, v1, v2 = x.tolist()
        bc, bs, a4, b4, a5, b5 = self._coef
        cos, sin = math.cos, math.sin
        c2, s2 = cos(q2), sin(q2)
        fp = bs * c2 - bc * s2
        s = q1 + q2
        return _array((
            bc * c2 + bs * s2,
            -fp * v2,
            -fp * v1,
            a4 * cos(s) + b4 * sin(s),
            a5 * cos(q1) + b5 * sin(q1),
        ))

    def values_batch(self, X: np.ndarray) -> np.ndarray:
        """z1..z5 at every row of X (N, 4), vectorized."""
        X = _check_states(X, 2)
        q1, q2, v1, v2 = X.T
        c2, s2 = np.cos(q2), np.sin(q2)
        fp = self._bs * c2 - self._bc * s2
        s = q1 + q2
        return np.stack([
            self._bc * c2 + self._bs * s2,
            -fp * v2,
            -fp * v1,
            self._a4 * np.cos(s) + self._b4 * np.sin(s),
            self._a5 * np.cos(q1) + self._b5 * np.sin(q1),
        ], axis=1)

    def velocity_gradient(self, Q: np.ndarray) -> np.ndarray:
        """w (N, 5, 2): z2 = (0, −f') · q̇, z3 = (−f', 0) · q̇; zero rows for z1, z4, z5."""
        Q = np.asarray(Q, dtype=float)
        fp = self._bs * np.cos(Q[:, 1]) - self._bc * np.sin(Q[:, 1])
        out = np.zeros((Q.shape[0], 5, 2))
        out[:, 1, 1] = -fp
        out[:, 2, 0] = -fp
        return out

    def spec(self) -> dict[str, Any]:
        """``{"kind": "paper", "coefficients": {...}}``."""
        return {"kind": "paper", "coefficients": dict(self.coefficients)}


# ---------------------------------------------------------------------- user callables
class CallablePremises(PremiseSet):
    """Premises given as Python callables z_j = f_j(x) (x = [q; q̇]); cannot be saved.

    Args:
        functions: callables x -> float.
        n: number of joints.
        names: optional names (default: the functions' ``__name__``).
    """

    def __init__(self, functions: Sequence[Callable[[np.ndarray], float]], n: int,
                 names: Sequence[str] | None = None) -> None:
        if not functions:
            raise ConfigError("premises=[...] must name at least one premise")
        bad = [f for f in functions if not callable(f)]
        if bad:
            raise ConfigError(f"premises must be callables x -> float, got {bad!r}")
        self.functions = tuple(functions)
        self.n = int(n)
        if names is None:
            names = [getattr(f, "__name__", f"z{j + 1}") for j, f in enumerate(functions)]
            names = [nm if nm != "<lambda>" else f"z{j + 1}(x)" for j, nm in enumerate(names)]
        if len(names) != len(functions):
            raise ConfigError(f"{len(names)} names for {len(functions)} premises")
        self.names = tuple(names)
        self.kinds = (STATE,) * len(functions)
        self.groups = ("user",) * len(functions)

    def values(self, x: np.ndarray) -> np.ndarray:
        """z(x) (p,) by calling each function."""
        x = _check_state(x, self.n)
        return np.array([float(f(x)) for f in self.functions])

    def spec(self) -> dict[str, Any]:
        """Always raises: arbitrary callables cannot be serialised."""
        raise SerializationError(
            "this sector model uses user-given premise callables "
            f"({', '.join(self.names)}), which cannot be saved; rebuild it with premises='auto', "
            "'paper' or entry names such as ['D[0,1]', 'C[1,0]', 'g[1]']"
        )


def premises_from_spec(spec: dict[str, Any], robot: Robot) -> PremiseSet:
    """Rebuild a premise set from :meth:`PremiseSet.spec` on ``robot`` (files written before
    the key was named ``kind`` say ``type``, which is read too)."""
    kind = spec.get("kind", spec.get("type"))
    if kind == "entries":
        return EntryPremises(robot, [tuple(e) for e in spec["entries"]])
    if kind == "paper":
        return PaperPremises(spec["coefficients"])
    raise SerializationError(f"unknown premise kind {kind!r}; known: 'entries', 'paper'")
