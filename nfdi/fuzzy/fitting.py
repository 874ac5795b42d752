"""Least-squares fitting of D, C, g entries as affine maps of premises (docs/src/theory.md §2).

Used by the extractor (:mod:`nfdi.fuzzy.extract`: which entries become premises, and the
affine maps of the others) and by the physical priors (:mod:`nfdi.fuzzy.priors`: a perturbed
robot's entries fitted over the nominal premises). The entries are grouped as the upper
triangle of D(q), the entries of C(q, q̇) and of g(q) (:data:`GROUPS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import lstsq, qr

__all__ = ["GROUPS", "AffineMaps", "affine_from_groups", "fit_affine", "fit_entry_group",
           "group_columns", "group_matrices", "group_scales", "select_entries"]

#: the entry groups, in order: vech D, vec C, g.
GROUPS = ("D", "C", "g")


@dataclass(frozen=True)
class AffineMaps:
    """X(z) = X^c + Σ_j z_j G_j^X for X ∈ {D, C, g} (docs/src/theory.md §2).

    Attributes:
        D0: D^c, the constant part of D(q), (n, n).
        GD: G_j^D, D's coefficient of each premise, (p, n, n).
        C0: C^c, the constant part of C(q, q̇), (n, n).
        GC: G_j^C, (p, n, n).
        g0: g^c, the constant part of g(q), (n,).
        Gg: G_j^g, (p, n).
    """

    D0: np.ndarray
    GD: np.ndarray
    C0: np.ndarray
    GC: np.ndarray
    g0: np.ndarray
    Gg: np.ndarray

    ARRAYS = ("D0", "GD", "C0", "GC", "g0", "Gg")

    def __post_init__(self) -> None:
        for name in self.ARRAYS:
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def at(self, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(D, C, g) at premise vectors Z (N, p) -> (N, n, n), (N, n, n), (N, n)."""
        Z = np.atleast_2d(Z)
        N = Z.shape[0]
        n = self.g0.shape[0]
        D = self.D0.ravel() + Z @ self.GD.reshape(-1, n * n)
        C = self.C0.ravel() + Z @ self.GC.reshape(-1, n * n)
        g = self.g0 + Z @ self.Gg
        return D.reshape(N, n, n), C.reshape(N, n, n), g


def group_columns(n: int) -> dict[str, list[tuple[int, int]]]:
    """(a, b) of each column of the group matrices: vech D (a ≤ b), vec C, g."""
    return {
        "D": [(a, b) for a in range(n) for b in range(a, n)],
        "C": [(a, b) for a in range(n) for b in range(n)],
        "g": [(a, 0) for a in range(n)],
    }


def group_matrices(D: np.ndarray, C: np.ndarray, g: np.ndarray) -> dict[str, np.ndarray]:
    """Per group, the sample matrix of its entries: vech D (N, n(n+1)/2), vec C (N, n²), g."""
    n = g.shape[1]
    iu = np.triu_indices(n)
    return {"D": D[:, iu[0], iu[1]], "C": C.reshape(C.shape[0], -1), "g": g}


def group_scales(robot: Any, D: np.ndarray, v_max: float) -> dict[str, float]:
    """Per group, the size of the arm's terms that round-off is judged against (§2).

    Args:
        robot: the robot (its total mass m and gravity g₀).
        D: (N, n, n) inertia matrices at the sample states.
        v_max: the largest |q̇| of the state box.

    Returns:
        ``{"D": max|D|, "C": max|D| · v_max, "g": |g₀| √(m · max_j D_jj)}``. C(q, q̇) is
        D's Christoffel combination times q̇; g is bounded by it: with r_ij the distance of
        link i's centre of mass from axis j, |g_j| ≤ |g₀| Σ_i m_i r_ij ≤ |g₀| √(m Σ_i m_i
        r_ij²) ≤ |g₀| √(m D_jj) (Cauchy–Schwarz, then the parallel-axis theorem). A group
        whose entries are all ≡ 0 (a constant-inertia arm's C) is compared with these, not
        with its own round-off.
    """
    d_max = float(np.abs(D).max(initial=0.0))
    diag = float(np.diagonal(D, axis1=1, axis2=2).max(initial=0.0))
    mass = float(sum(inertia.mass for inertia in robot.model.inertias))
    g0 = float(np.linalg.norm(robot.gravity_vector))
    return {"D": d_max, "C": d_max * float(v_max), "g": g0 * math.sqrt(max(mass * diag, 0.0))}


def select_entries(Y: np.ndarray, *, rank_tol: float, constant_tol: float,
                   scale: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Minimal premise columns of a sample matrix by column-pivoted QR (docs/src/theory.md §2).

    Args:
        Y: (N, k) samples of a group's entries.
        rank_tol: a pivot |R_ii| counts while ≥ rank_tol · |R_00| (columns scaled by std).
        constant_tol: a column is constant when its std ≤ constant_tol · max(max|Y|, scale).
        scale: the group's size on this arm (:func:`group_scales`): entries that vary by
            round-off only are constant even when the whole group is round-off.

    Returns:
        (chosen, constant): sorted indices of the premise columns and a bool mask (k,) of
        the constant ones.
    """
    scale = max(float(np.abs(Y).max(initial=0.0)), float(scale), np.finfo(float).tiny)
    std = Y.std(axis=0)
    constant = std <= constant_tol * scale
    varying = np.flatnonzero(~constant)
    if varying.size == 0:
        return np.zeros(0, dtype=np.intp), constant
    Ys = (Y[:, varying] - Y[:, varying].mean(axis=0)) / std[varying]
    _, R, piv = qr(Ys, mode="economic", pivoting=True)
    d = np.abs(np.diag(R))
    rank = int(np.count_nonzero(d >= rank_tol * d[0]))
    return np.sort(varying[piv[:rank]]), constant


def fit_affine(Z: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least squares Y ≈ c + Z G on centred data.

    Returns:
        (c (k,), G (p, k), residual (k,)): residual = max |Y − c − Z G| per column.
    """
    z_mean = Z.mean(axis=0)
    y_mean = Y.mean(axis=0)
    if Z.shape[1]:  # complete orthogonal factorization (gelsy): 2× faster than the SVD's
        G, *_ = lstsq(Z - z_mean, Y - y_mean, cond=np.finfo(float).eps * max(Z.shape),
                      lapack_driver="gelsy", check_finite=False)
    else:
        G = np.zeros((0, Y.shape[1]))
    c = y_mean - z_mean @ G
    residual = np.abs(Y - c - Z @ G).max(axis=0)
    return c, G, residual


def fit_entry_group(Z: np.ndarray, Y: np.ndarray, chosen: np.ndarray, constant: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`fit_affine` of a group whose premises Z are its own entries Y[:, chosen].

    The chosen entries map to themselves (residual 0), the constant ones to their mean;
    only the other entries are fitted by least squares.

    Returns:
        (c (k,), G (p, k), residual (k,)) as :func:`fit_affine`.
    """
    k = Y.shape[1]
    c, G, residual = np.zeros(k), np.zeros((Z.shape[1], k)), np.zeros(k)
    G[np.arange(chosen.size), chosen] = 1.0  # Z's columns are Y's chosen entries, in order
    c[constant] = Y[:, constant].mean(axis=0)
    residual[constant] = np.abs(Y[:, constant] - c[constant]).max(axis=0, initial=0.0)
    others = np.setdiff1d(np.flatnonzero(~constant), chosen)
    if others.size:
        c[others], G[:, others], residual[others] = fit_affine(Z, Y[:, others])
    return c, G, residual


def affine_from_groups(coef: dict[str, tuple[np.ndarray, np.ndarray]], n: int, p: int
                        ) -> AffineMaps:
    """Assemble AffineMaps from per-group (constant, coefficients) of vech D, vec C, g."""
    iu = np.triu_indices(n)
    cD, GDv = coef["D"]
    D0 = np.zeros((n, n))
    D0[iu] = cD
    D0[iu[1], iu[0]] = cD
    GD = np.zeros((p, n, n))
    GD[:, iu[0], iu[1]] = GDv
    GD[:, iu[1], iu[0]] = GDv
    cC, GCv = coef["C"]
    return AffineMaps(D0=D0, GD=GD, C0=cC.reshape(n, n), GC=GCv.reshape(p, n, n),
                      g0=coef["g"][0], Gg=coef["g"][1])

