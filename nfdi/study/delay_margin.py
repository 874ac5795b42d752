"""The stability margin of a one-step inversion with one period of delay (a reported check).

Beyond the paper (docs/src/theory.md §9.5). The
linear reading of the one-step inversions — discrete computed torque and the DNF, whose
inversion with r = r_0 is discrete computed torque on its priors — on one joint: a unit
double integrator under a torque held over δ (exact zero-order hold),

    q(k+1) = q(k) + δ v(k) + δ²/2 γ a(k),   v(k+1) = v(k) + δ γ a(k),

driven by the design's commanded acceleration on a measurement d periods old,

    a(k) = −[K_v v(k−d) + K_p q(k−d)],   K_v δ = 1 − r + Λ δ,   K_p δ = (1 − r) Λ

(a(k) = −(h + q̇)/δ of docs/src/theory.md §3 with q_d ≡ 0, a = 1), where γ = D̂/D is the model's
inertia error (the priors' worst factor: 0.5 and 1.5 for the 0–50 % perturbation). The loop
is stable iff the spectral radius of its (2 + 2d)-state transition matrix is below 1. E.g. at
Λδ = 0.2 with one period of delay: r = exp(−Λδ) gives 0.87 (γ = 1) and 0.89 (γ = 1.5), the
former rule's r = 0.091 gives 1.11 and 1.35; at Λδ = 0.4, r = exp(−Λδ) gives 0.92 and 1.11.

With the latency predictor (theory.md §9.10) the command uses x̌(k) — x(k−d) run forward by
the model over the d periods under the accelerations it commanded, a(k−d) … a(k−1), each as the
model expects it (γ = 1 for the model, γ for the plant) — and the state adds those d accelerations
(:func:`predicted_transition_matrix`). With γ = 1 its spectral radius is the loop's without
delay; at Λδ = 0.4, r = exp(−Λδ), one period: 0.88 (γ = 0.5), 0.76 (1), 0.82 (1.5), against
0.77, 0.92 and 1.11 without the predictor.

This is a check reported beside the gains (:func:`margin_rows`, ``benchmarks/delay_margin.py``),
not a constraint on them: a margin rule (e.g. r = Λδ + 0.5) costs tracking in the ideal loop.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = ["PRIOR_FACTORS", "margin_rows", "one_step_margin", "predicted_transition_matrix",
           "transition_matrix"]

#: γ = D̂/D, the inertia error of the 0–50 % perturbed priors at its extremes (and exact).
PRIOR_FACTORS: tuple[float, ...] = (0.5, 1.0, 1.5)


def transition_matrix(lam: float, r: float, delta: float, *, gamma: float = 1.0,
                      delay: int = 1) -> np.ndarray:
    """The (2 + 2d) × (2 + 2d) matrix of [q(k), v(k), q(k−1), v(k−1), …, q(k−d), v(k−d)]
    (module docstring)."""
    kv = (1.0 - r + lam * delta) / delta  # K_v
    kp = (1.0 - r) * lam / delta  # K_p
    size = 2 + 2 * delay
    A = np.zeros((size, size))
    A[0, 0], A[0, 1], A[1, 1] = 1.0, delta, 1.0
    gain = np.array([0.5 * delta**2, delta]) * gamma  # how a(k) enters q(k+1), v(k+1)
    cols = slice(2 * delay, 2 * delay + 2)  # the measurement a(k) uses: x(k − d)
    A[:2, cols] -= np.outer(gain, [kp, kv])
    for i in range(delay):  # shift the history: x(k−i) moves to the slot of x(k−i−1)
        A[2 + 2 * i : 4 + 2 * i, 2 * i : 2 + 2 * i] = np.eye(2)
    return A


def predicted_transition_matrix(lam: float, r: float, delta: float, *, gamma: float = 1.0,
                                delay: int = 1) -> np.ndarray:
    """The (2 + 3d) × (2 + 3d) matrix of [x(k), …, x(k−d), a(k−1), …, a(k−d)] with the
    latency predictor (module docstring): a(k) = −K x̌(k),
    x̌(k) = Φ^d x(k−d) + Σ_{i=1..d} Φ^{i−1} B a(k−i), Φ = [[1, δ], [0, 1]], B = [δ²/2, δ]."""
    kv = (1.0 - r + lam * delta) / delta  # K_v
    kp = (1.0 - r) * lam / delta  # K_p
    d, n_x = delay, 2 + 2 * delay
    size = n_x + d
    phi = np.array([[1.0, delta], [0.0, 1.0]])
    b = np.array([0.5 * delta**2, delta])
    predicted = np.zeros((2, size))  # x̌(k) as a row map of the state
    predicted[:, 2 * d : 2 * d + 2] = np.linalg.matrix_power(phi, d)
    for i in range(1, d + 1):  # a(k−i) sits at column n_x + i − 1
        predicted[:, n_x + i - 1] = np.linalg.matrix_power(phi, i - 1) @ b
    command = -np.array([kp, kv]) @ predicted  # a(k)
    A = np.zeros((size, size))
    A[:2, :2] = phi
    A[:2] += np.outer(gamma * b, command)
    for i in range(d):  # x(k−i) → the slot of x(k−i−1)
        A[2 + 2 * i : 4 + 2 * i, 2 * i : 2 + 2 * i] = np.eye(2)
    A[n_x] = command  # a(k) → the slot of a(k−1)
    for i in range(1, d):
        A[n_x + i, n_x + i - 1] = 1.0
    return A


def one_step_margin(lam: float, r: float, delta: float, *, gamma: float = 1.0,
                    delay: int = 1, predicted: bool = False) -> float:
    """Spectral radius of :func:`transition_matrix` (< 1: stable); with ``predicted``, of
    :func:`predicted_transition_matrix`."""
    matrix = predicted_transition_matrix if predicted and delay else transition_matrix
    return float(np.max(np.abs(np.linalg.eigvals(matrix(
        lam, r, delta, gamma=gamma, delay=delay)))))


def margin_rows(arms: Iterable[Any], deltas: Sequence[float],
                controllers: Sequence[str] = ("dnf", "dct-perturbed", "dct-exact"),
                factors: Sequence[float] = PRIOR_FACTORS) -> list[dict[str, Any]]:
    """The check per (arm, controller, δ): the rule's Λ and r at δ, and per joint the spectral
    radius without delay (γ = 1) and with one period of delay for each γ (worst joint kept).

    Args:
        arms: :class:`~nfdi.study.setup.ArmSetup` objects (their presets give the gains).
        deltas: control periods δ (s).
        controllers: one-step inversions of the gain rule (``dnf``, ``dct-*``).
        factors: the inertia errors γ (exact models: only 1 is meaningful).
    """
    from nfdi.study.presets import rule_gains

    rows = []
    for arm in arms:
        for name in controllers:
            for delta in deltas:
                gains = rule_gains(arm.robot, arm.box, name, delta, reference=arm.reference,
                                   q_centre=arm.centre)
                lam, r = _lam_r(gains, delta)
                pairs = list(zip(lam, r, strict=True))
                ideal = max(one_step_margin(lj, rj, delta, delay=0) for lj, rj in pairs)
                delayed = {f"{g:g}": [one_step_margin(lj, rj, delta, gamma=g)
                                      for lj, rj in pairs] for g in factors}
                rows.append({
                    "arm": str(arm.robot.name), "controller": name, "delta": float(delta),
                    "lam_delta_max": float(np.max(lam * delta)),
                    "kv_delta_max": float(np.max(1 - r + lam * delta)),
                    "rho_ideal": float(ideal),
                    "rho_delay": {g: float(max(v)) for g, v in delayed.items()},
                    "worst_joint": {g: arm.robot.joint_names[int(np.argmax(v))]
                                    for g, v in delayed.items()},
                })
    return rows


def _lam_r(gains: Any, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """Λ and the contraction of the inversion: the DNF's (r of its metric, exp(−δΛ) by
    default — its u_I + u_p is discrete computed torque on the priors with that r) or dct's r."""
    if hasattr(gains, "resolve"):  # DNFGains
        n = np.size(gains.lam)
        res = gains.resolve(n, delta, 1.0)
        return np.asarray(res.lam), np.asarray(res.r)
    lam = np.asarray(gains["lam"], dtype=float)
    return lam, np.broadcast_to(np.asarray(gains["r"], dtype=float), lam.shape)
