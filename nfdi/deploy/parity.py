"""Is the C++ step the Python law? Two checks, for any arm, scenario and seed.

(a) :func:`replay_parity`: the C library and the Python DNF stepped on one recorded run of the
Python loop — x(k), x_d(k), x_d(k+1) and the torque the actuators applied — compared at every
step: the torque, Ŵ, x̂ and the sector-hit, saturation and anti-windup flags (a flag may differ
only where the Python value lies within 1e-12 of its switch: those steps are listed apart).

(b) :func:`closed_loop_parity`: the C library (through :class:`CppDNFController`) in nfdi's own
loop against the Python loop, measured against the Python loop's own sensitivity: the same run
from x(0) + 1e-13 on joint 1 (some arms' loops amplify a 1e-13 nudge to 1e-5 within seconds:
that is the loop, not the port). With an encoder (``Scenario.encoder``) the
loop's measurement is quantized: a 1e-13 nudge of the plant's start rarely moves a count, but
when round-off in the torque does (sooner or later, on one joint), the two loops see
measurements one count apart (2π/2¹⁶ ≈ 1e-4 rad) and each responds to its own from there on.
Between count changes the loop does not see the plant's difference, and the torque's
round-off integrates in open loop. There the yardstick adds the Python loop's own response to
round-off, its torque × (1 + 1e-14) at every step (``torque_drift``), and the check is
max|Δq| over the steps up to the first measurement that differs (``dq_before``,
``first_difference``) ≤ max(1e-9, 10 drift, 10 torque_drift); max|Δq| over the whole run is
reported beside it.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nfdi.deploy.data_file import loop_effort_limit
from nfdi.deploy.replay import RecordingController, Replay
from nfdi.errors import StateBoxWarning

__all__ = [
    "TOLERANCES",
    "ClosedLoopParity",
    "RecordedRun",
    "ReplayParity",
    "closed_loop_parity",
    "loop_effort_limit",
    "parity_run",
    "record_run",
    "replay_parity",
]

#: The per-step bounds of (a): |Δu| ≤ 1e-10 max_k |u(k)|, |ΔŴ| ≤ 1e-10 max |Ŵ|,
#: |Δx̂| ≤ 1e-12 (1 + |x̂|); a flag's switch counts as near within 1e-12 (relative).
TOLERANCES = {"u": 1e-10, "W": 1e-10, "x_hat": 1e-12, "switch": 1e-12}
_NUDGE = 1e-13
#: The relative round-off put on the Python loop's torque at every step (encoder runs).
_TORQUE_ROUNDOFF = 1e-14


class _RoundOffTorque:
    """A controller whose torque is ``inner``'s times (1 + ε): round-off at every step."""

    def __init__(self, inner: Any, eps: float) -> None:
        self.inner, self.eps = inner, eps
        self.n, self.delta, self.name = inner.n, inner.delta, inner.name

    def __getattr__(self, name: str) -> Any:
        if name in ("inner", "eps") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        self.inner.reset(x0, xd0)

    def step(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
             qdd_k: np.ndarray | None = None) -> np.ndarray:
        return self.inner.step(k, x, xd_k, xd_k1, qdd_k) * (1.0 + self.eps)


@dataclass(frozen=True)
class RecordedRun:
    """A Python closed-loop run: what its controller was given, asked and told.

    Attributes:
        replay: x(k), x_d(k), x_d(k+1), the applied torque (K steps).
        commanded: the torque the controller asked for, u_c(k) (K, n).
        saturated: whether the loop clipped u_c(k) (K,).
        effort_limit: the loop's clip (n,), inf where unlimited.
        result: the run's Result.
    """

    replay: Replay
    commanded: np.ndarray
    saturated: np.ndarray
    effort_limit: np.ndarray
    result: Any


def record_run(controller: Any, plant: Any, scenario: Any) -> RecordedRun:
    """Run ``controller`` on ``plant`` through ``scenario`` (nfdi.simulate) and record it."""
    from nfdi.sim.closed_loop import simulate
    from nfdi.sim.plant import as_plant

    rec = RecordingController(controller)
    result = simulate(plant, rec, scenario, progress=False)
    effort = loop_effort_limit(as_plant(plant).robot, scenario)
    return RecordedRun(rec.replay(result.u), np.array(rec.commanded),
                       np.array(rec.saturated, dtype=bool), effort, result)


def parity_run(arm: str, scenario: str, seed: int, duration: float,
               controller: str = "dnf") -> tuple[Any, Any, Any, Any]:
    """(arm setup, scenario, a fresh DNF controller, plant) of a run the parity is checked on:
    ``("two_link", "paper")`` is the paper's experiment 1 (its arm setup, δ = 20 ms); any
    other pair is the benchmark suite's run of the DNF (``nfdi.bench.suite``, e.g. ``("ur5",
    "nominal")``, ``("panda", "initial-error")``) at the arm's default δ. ``controller`` is
    the registered name (``"dnf+pred"``: the DNF told the scenario's latency, behind its
    latency predictor, theory.md §9.10).
    """
    if arm == "two_link" and scenario == "paper":
        from nfdi.study.setup import ArmSetup

        setup = ArmSetup.paper()
        sc = setup.scenario(duration, experiment=1, seed=seed)
        return setup, sc, setup.controller(controller, seed=seed, scenario=sc), setup.robot
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.study.runner import build_run

    spec = BenchSpec(arm, controller, scenario, seed, default_delta_of(arm), duration).run_spec()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StateBoxWarning)  # a raw start's out-of-box notice
        return build_run(spec)


@dataclass
class ReplayParity:
    """The result of :func:`replay_parity` (relative deviations, the worst over the run).

    Attributes:
        steps: the steps compared.
        du: max_k |Δu(k)| / max_k |u(k)|.
        dW: max_k |ΔŴ(k)| / max_k |Ŵ(k)|.
        dx_hat: max_k max_i |Δx̂_i(k)| / (1 + |x̂_i(k)|).
        counts: steps at which each flag was set in the Python run (sector_hit, saturated,
            learning_frozen, realigned: the DNF state moved after a clip).
        mismatches: steps at which a flag differs away from its switch (must be empty).
        near_switch: steps at which a flag differs with the Python value within 1e-12 of its
            switch (allowed, listed).
        replay_exact: the replayed Python controller gave the recorded torques bit for bit
            (with ``shared_torque`` only required before the first torque the two told
            differently: from there on the Python run leaves the recorded one).
        dv_estimate: with the velocity estimate (theory.md §9.9), max_k max_i |Δq̌̇_i(k)| /
            (1 + |q̌̇_i(k)|) (bound: the x̂ tolerance); 0 without.
        dx_predicted: with the latency predictor (theory.md §9.10), max_k max_i |Δx̌_i(k)| /
            (1 + |x̌_i(k)|) of the predicted state the law was handed (bound: the x̂
            tolerance); 0 without.
        shared_torque: the Python controller was told the torque the C library's loop
            applies, clip(u_c) of the C++ command, instead of the recorded one
            (:func:`replay_parity`).
    """

    steps: int
    du: float
    dW: float
    dx_hat: float
    counts: dict[str, int]
    mismatches: dict[str, list[int]] = field(default_factory=dict)
    near_switch: dict[str, list[int]] = field(default_factory=dict)
    replay_exact: bool = True
    dv_estimate: float = 0.0
    dx_predicted: float = 0.0
    shared_torque: bool = False

    @property
    def ok(self) -> bool:
        """Every bound of :data:`TOLERANCES` met and no flag mismatch."""
        return (self.du <= TOLERANCES["u"] and self.dW <= TOLERANCES["W"]
                and self.dx_hat <= TOLERANCES["x_hat"] and self.replay_exact
                and self.dv_estimate <= TOLERANCES["x_hat"]
                and self.dx_predicted <= TOLERANCES["x_hat"]
                and not any(self.mismatches.values()))

    def summary(self) -> str:
        """One line: the three deviations, the flag counts and the near-switch steps."""
        counts = ", ".join(f"{k} {v}" for k, v in self.counts.items())
        near = sum(len(v) for v in self.near_switch.values())
        bad = sum(len(v) for v in self.mismatches.values())
        return (f"{self.steps} steps: |Δu| {self.du:.2e}, |ΔŴ| {self.dW:.2e}, "
                f"|Δx̂| {self.dx_hat:.2e}, |Δq̌̇| {self.dv_estimate:.2e}, "
                f"|Δx̌| {self.dx_predicted:.2e} (relative); flags set: "
                f"{counts}; differing flags: {bad} ({near} near a switch)")


def _sector_margin(diag: dict[str, Any]) -> float:
    """| max_l |s_e,l / A_l| − 1 |: how far the step's sector hit was from switching."""
    return abs(float(np.max(np.abs(diag["Se"] / diag["sector"]))) - 1.0)


def _clip_margin(u: np.ndarray, effort: np.ndarray) -> float:
    """min_l | |u_l| − τ_l | / τ_l over the limited joints: how far a clip was from switching."""
    limited = np.isfinite(effort)
    if not limited.any():
        return np.inf
    return float(np.min(np.abs(np.abs(u[limited]) - effort[limited]) / effort[limited]))


def replay_parity(python: Any, cpp: Any, run: RecordedRun, *,
                  shared_torque: bool = False) -> ReplayParity:
    """Step ``python`` (a DNFController) and ``cpp`` (a CppDNFController of the same data) on
    ``run``'s recorded inputs and compare them at every step (module docstring, part (a)).

    The Python controller is told what the loop applied (``notify_applied(u, saturated)``,
    recorded); the C library the torque the loop would apply to its own command
    (``notify_applied(clip(u_c))``), so that its saturation flag and its realignment are its
    own. With ``shared_torque`` the Python controller is told that same torque (and whether
    it clipped the C++ command): the latency predictor's torque history is an input of the
    step (theory.md §9.10), and the two then hold the same one. Without it each predictor
    runs on its own torques while the recorded measurement does not answer them (in the
    loop it would: the plant closes that path), and the path torque → prediction → torque
    alone can amplify the torques' round-off difference: on ur5 with L = δ by ≈ 1.5 per
    period, to O(1) within ~100 steps — so does the Python law alone, told its own torque
    × (1 + 1e-14) (benchmarks/cpp_parity.py prints both); the closed loop stays at
    round-off. The saturation flag compared is then the clip of the Python command. x̂ is
    compared after the notification (the realigned state the next step starts from). Both are
    reset first at the run's x(0), x_d(0). BLAS runs one thread, as in nfdi's loop (a
    multi-threaded BLAS call on the DNF's weights costs up to 1000 × more on a busy machine).
    """
    from nfdi.sim.closed_loop import blas_thread_limit

    with blas_thread_limit(1):
        return _replay(python, cpp, run, shared_torque)


def _replay(python: Any, cpp: Any, run: RecordedRun, shared: bool) -> ReplayParity:
    rp, effort, tol = run.replay, run.effort_limit, TOLERANCES["switch"]
    python.reset(rp.x[0], rp.xd[0])
    cpp.reset(rp.x[0], rp.xd[0])
    names = ("sector_hit", "saturated", "learning_frozen", "realigned")
    counts = dict.fromkeys(names, 0)
    mismatches: dict[str, list[int]] = {k: [] for k in names}
    near: dict[str, list[int]] = {k: [] for k in names}
    du = u_max = dW = W_max = dx = dv = dp = 0.0
    observer = getattr(python, "observer", None)  # the velocity estimate in front of the DNF
    predicting = getattr(python, "predictor", None) is not None  # the latency predictor
    exact = True
    told_differently = False  # shared: a torque told the Python controller ≠ the recorded one
    clip_near_prev = False
    for k in range(rp.steps):
        u_py = python.step(k, rp.x[k], rp.xd[k], rp.xd1[k])
        u_c = cpp.step(k, rp.x[k], rp.xd[k], rp.xd1[k])
        exact = exact and (bool(np.array_equal(u_py, run.commanded[k])) or (
            shared and told_differently))
        du, u_max = max(du, float(np.max(np.abs(u_c - u_py)))), max(u_max, float(
            np.max(np.abs(u_py))))
        W_py = python.weights
        dW, W_max = max(dW, float(np.max(np.abs(cpp.weights - W_py)))), max(
            W_max, float(np.max(np.abs(W_py))))
        diag = python.diagnostics()
        status = cpp.status()
        if observer is not None:
            v_py = observer.v
            v_cpp = cpp.velocity_estimate()
            dv = max(dv, np.inf if v_cpp is None else float(
                np.max(np.abs(v_cpp[0] - v_py) / (1.0 + np.abs(v_py)))))
        if predicting:
            p_py, p_cpp = python.predicted, cpp.predicted_state()
            dp = max(dp, np.inf if p_cpp is None else float(
                np.max(np.abs(p_cpp - p_py) / (1.0 + np.abs(p_py)))))
        clip_near = _clip_margin(u_py, effort) <= tol
        x_assigned = python.dnf_state
        applied_c = np.minimum(np.maximum(u_c, -effort), effort)
        if shared:
            saturated = not np.array_equal(np.minimum(np.maximum(u_py, -effort), effort), u_py)
            python.notify_applied(applied_c, not np.array_equal(applied_c, u_c))
            told_differently = told_differently or not np.array_equal(applied_c, rp.applied[k])
        else:
            saturated = bool(run.saturated[k])
            python.notify_applied(rp.applied[k], saturated)
        cpp.notify_applied(applied_c)
        status_after = cpp.status()
        x_py = python.dnf_state
        dx = max(dx, float(np.max(np.abs(cpp.dnf_state - x_py) / (1.0 + np.abs(x_py)))))
        flags = {
            "realigned": (not np.array_equal(x_py, x_assigned), bool(status_after.realigned),
                          clip_near),
            "sector_hit": (bool(diag["sector_hit"]), bool(status.sector_hit),
                           _sector_margin(diag) <= tol),
            "saturated": (saturated, bool(status_after.saturated), clip_near),
            "learning_frozen": (bool(diag["learning_frozen"]), bool(status.learning_frozen),
                                clip_near_prev),
        }
        for name, (mine, theirs, is_near) in flags.items():
            counts[name] += mine
            if mine != theirs:
                (near if is_near else mismatches)[name].append(k)
        clip_near_prev = clip_near
    return ReplayParity(rp.steps, du / max(u_max, 1e-300), dW / max(W_max, 1e-300), dx,
                        counts, mismatches, near, exact, dv, dp, shared)


@dataclass(frozen=True)
class ClosedLoopParity:
    """The result of :func:`closed_loop_parity`.

    Attributes:
        dq: max |q_cpp − q_py| over the run (rad or m).
        drift: max |q_py' − q_py|, the Python loop run again from x(0) + 1e-13 on joint 1.
        bound: max(1e-9, 10 drift, 10 torque_drift), the bound dq must meet.
        torque_drift: with an encoder, max |q_py'' − q_py| of the Python loop with its
            torque × (1 + 1e-14) at every step (module docstring); 0 without.
        first_difference: with an encoder, the first step k whose measurement differs between
            the Python and the C++ loop (None: none did; without an encoder, None).
        dq_before: with an encoder, max |q_cpp − q_py| over the steps up to that one (the
            whole run when none differs); without, dq.
    """

    dq: float
    drift: float
    bound: float
    torque_drift: float = 0.0
    first_difference: int | None = None
    dq_before: float | None = None

    @property
    def ok(self) -> bool:
        """dq ≤ bound (with an encoder: dq_before ≤ bound)."""
        return (self.dq if self.dq_before is None else self.dq_before) <= self.bound


def closed_loop_parity(python: Any, cpp: Any, plant: Any, scenario: Any) -> ClosedLoopParity:
    """Run ``python`` and ``cpp`` in nfdi's loop on one scenario, and ``python`` again from
    x(0) + 1e-13 on joint 1 (module docstring, part (b))."""
    from nfdi.sim.closed_loop import simulate

    encoder = getattr(scenario, "encoder", None) is not None
    if encoder:
        python, cpp = RecordingController(python), RecordingController(cpp)
    base = simulate(plant, python, scenario, progress=False)
    x0 = np.concatenate([base.q[0], base.qd[0]])
    x0[0] += _NUDGE
    nudged = simulate(plant, python, scenario.replace(x0=x0), progress=False)
    ported = simulate(plant, cpp, scenario, progress=False)
    steps = min(len(base.q), len(nudged.q), len(ported.q))
    drift = float(np.max(np.abs(nudged.q[:steps] - base.q[:steps])))
    dq = float(np.max(np.abs(ported.q[:steps] - base.q[:steps])))
    if len(ported.q) != len(base.q):
        dq = np.inf  # one diverged and the other did not
    if not encoder:
        return ClosedLoopParity(dq, drift, max(1e-9, 10.0 * drift))
    first, dq_before = _first_difference(python, cpp, base, ported)
    rounded = simulate(plant, _RoundOffTorque(python.inner, _TORQUE_ROUNDOFF), scenario,
                       progress=False)
    steps = min(len(base.q), len(rounded.q))
    torque_drift = float(np.max(np.abs(rounded.q[:steps] - base.q[:steps])))
    return ClosedLoopParity(dq, drift, max(1e-9, 10.0 * drift, 10.0 * torque_drift),
                            torque_drift, first, dq_before)


def _first_difference(python: Any, cpp: Any, base: Any, ported: Any) -> tuple[int | None,
                                                                              float]:
    """(the first step whose recorded measurement differs between the two loops, or None;
    max |Δq| over the plant states up to and including that step)."""
    steps = min(len(python.inputs), len(cpp.inputs))
    first = next((k for k in range(steps)
                  if not np.array_equal(python.inputs[k][0], cpp.inputs[k][0])), None)
    last = min(len(base.q), len(ported.q)) if first is None else first + 1
    return first, float(np.max(np.abs(ported.q[:last] - base.q[:last])))
