"""The suite's scenarios: each the same physical stress for every controller, defined once.

:data:`SCENARIO_TABLE` is the one definition (name, what it is in physical units, its
parameters); :func:`scenario_table_markdown` renders it for the leaderboard and the report,
:func:`scenario_fields` and :func:`plant_options` build it for one arm. Every scenario is
T = 10 s (unless the tier says otherwise), saturates the torque at the arm's effort limits
(:data:`EFFORT_LIMITS`), tracks the suite's test reference (never the tuning one of
:mod:`nfdi.bench.tuning`) with the ArmSetup's soft start (but ``initial-error``), and is
scored against q_d on the plant's true link angles.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from nfdi.errors import ConfigError

__all__ = [
    "EFFORT_LIMITS",
    "ENCODER_COUNTS",
    "FLEXIBLE_DAMPING",
    "FLEXIBLE_FREQUENCY",
    "FLEXIBLE_MEASURED_SIDE",
    "FLEXIBLE_MOTOR_FLOOR",
    "LATENCIES",
    "LEGACY_SCENARIOS",
    "NOISE_Q",
    "NOISE_QD",
    "SCENARIOS",
    "SCENARIO_TABLE",
    "Stress",
    "flexible_joints",
    "moving_mass",
    "plant_options",
    "scenario_fields",
    "scenario_table_markdown",
]

PAYLOAD_FRACTION = 0.2
FRICTION_VISCOUS, FRICTION_COULOMB = 0.005, 0.01
#: σ_q (rad) and σ_q̇ = √2 σ_q / 5 ms (rad/s): the velocity noise of differencing σ_q over 5 ms,
#: the same numbers for every controller whatever its δ.
NOISE_Q = 1e-4
NOISE_QD = math.sqrt(2.0) * NOISE_Q / 0.005
#: L (s) of the latency scenarios ``latency-1ms`` … (measurement_latency).
LATENCIES: dict[str, float] = {"latency-1ms": 0.001, "latency-2ms": 0.002, "latency-5ms": 0.005}
#: N, counts per revolution of the ``encoder`` scenario's joint encoders.
ENCODER_COUNTS = 2**16
#: The ``flexible`` scenario's joints: f_l (Hz); B_l = max(D_ll(q_c), β max_j D_jj(q_c)) with
#: β = FLEXIBLE_MOTOR_FLOOR (a gear-motor's reflected inertia N² J_rotor is of the order of a
#: link's and exceeds a distal link's: the floor keeps the light wrists' B_l at 5 % of the
#: arm's heaviest joint); ζ_l of the springs' structural damping; the side the sensors read.
FLEXIBLE_FREQUENCY, FLEXIBLE_MOTOR_FLOOR, FLEXIBLE_DAMPING = 20.0, 0.05, 0.05
FLEXIBLE_MEASURED_SIDE = "motor"
MUJOCO_ARMATURE, MUJOCO_DAMPING = 0.01, 0.1
#: τ_max (N·m) the suite uses in place of an arm's URDF efforts (``Scenario.effort_limit``):
#: so100's URDF says 35 N·m on every joint, its STS3215 servos give ≈ 3 N·m (30 kg·cm at
#: 12 V) — the suite uses the servos'. Every other arm: its URDF efforts.
EFFORT_LIMITS: dict[str, float] = {"so100": 3.0}
#: Scenario names of earlier suites, and what they are now (old bench folders still report).
LEGACY_SCENARIOS: dict[str, str] = {"delay": "delay-1-period"}


@dataclass(frozen=True)
class Stress:
    """One row of the scenario table: name, definition (physical units), parameters."""

    name: str
    definition: str
    parameters: str


SCENARIO_TABLE: tuple[Stress, ...] = (
    Stress("nominal", "q_d,l(t) = q_c,l + a_l sin(t + φ_l) about the middle q_c of each joint's "
           "range; the arm starts 0.1 rad from q_d(0) on every joint, at the reference's "
           "velocity; the controllers' reference blends from the measured state into q_d over "
           "T_s", "a_l = min(0.3 rad, 0.8 × half range), φ_l ∈ [0, π/2], T_s = 0.5 s"),
    Stress("initial-error", "nominal with the raw start: the controllers track q_d from t = 0, "
           "so the 0.1-rad initial error's transient is measured", "T_s = 0"),
    Stress("payload", "nominal, plus a point mass at the tool frame from T/2 on; no controller "
           "is told (the -exact models are the arm without it)",
           f"{PAYLOAD_FRACTION:.0%} of the arm's moving mass, at t = T/2"),
    Stress("friction", "nominal, plus unmodelled joint friction on the plant (smoothed tanh)",
           f"viscous {FRICTION_VISCOUS:.1%} of τ_max,l per rad/s, Coulomb "
           f"{FRICTION_COULOMB:.0%} of τ_max,l, ε = 0.01 rad/s"),
    Stress("noise", "nominal with white Gaussian measurement noise, the same for every "
           "controller: σ_q̇ is what differencing σ_q over 5 ms gives (√2 σ_q / 5 ms)",
           f"σ_q = {NOISE_Q:g} rad, σ_q̇ = {NOISE_QD:.3f} rad/s (seeded)"),
    *(Stress(name, "nominal with measurement latency L: the controller at t_k sees the state "
             "of t_k − L (on the 1-ms plant grid); X+pred rows run the state predictor on "
             "their own model, told L; W/T/L counts the better of X and X+pred",
             f"L = {L * 1e3:g} ms") for name, L in LATENCIES.items()),
    Stress("delay-1-period", "nominal with one of the controller's own control periods of "
           "measurement latency (5 ms for a 5-ms controller, 1 ms for a -1ms one); earlier "
           "suites' delay", "L = δ"),
    Stress("encoder", "nominal sensed by joint encoders: positions quantized, velocity the "
           "backward difference of the quantized positions over the controller's own δ (0 at "
           "k = 0); X+obs rows run the velocity estimate on their own model (the DNF's default "
           "runs it: dnf-raw is the DNF without); W/T/L counts the better of X and X+obs "
           "(dnf and dnf-raw)", f"N = 2^{int(math.log2(ENCODER_COUNTS))} counts/rev "
           f"(Δ = {2 * math.pi / ENCODER_COUNTS:.3g} rad)"),
    Stress("flexible", "nominal on flexible joints (Pinocchio plant only): a motor of inertia "
           "B_l behind a spring K_l with a parallel damper c_l on every joint; the controllers "
           "command the motor torque and measure the motor side θ, θ̇ (encoders before the "
           "gear, collocated); the score is the link's q; none knows B, K or c",
           f"B_l = max(D_ll(q_c), {FLEXIBLE_MOTOR_FLOOR:g} max_j D_jj(q_c)), K_l such that "
           f"√(K_l/B_l + K_l/D_ll(q_c)) / 2π = {FLEXIBLE_FREQUENCY:g} Hz, "
           f"c_l = 2 ζ √(K_l μ_l) with ζ = {FLEXIBLE_DAMPING:g}, "
           "μ_l = B_l D_ll / (B_l + D_ll)"),
    Stress("delta-sweep", "nominal at other control periods, gains re-derived by the rule at "
           "each δ", "δ ∈ {1, 2, 5, 10, 20} ms"),
    Stress("mujoco", "nominal on MuJoCo (RK4 at 1 ms) with armature and damping on every "
           "joint, which no controller knows",
           f"armature {MUJOCO_ARMATURE:g} kg·m², damping {MUJOCO_DAMPING:g} N·m·s/rad"),
)
SCENARIOS: tuple[str, ...] = tuple(s.name for s in SCENARIO_TABLE)


def scenario_table_markdown() -> str:
    """:data:`SCENARIO_TABLE` as a Markdown table (and the arms' effort limits below it)."""
    rows = ["| scenario | definition | parameters |", "|---|---|---|"]
    rows += [f"| `{s.name}` | {s.definition} | {s.parameters} |" for s in SCENARIO_TABLE]
    limits = ", ".join(f"{arm} {tau:g} N·m" for arm, tau in EFFORT_LIMITS.items())
    rows.append("")
    rows.append(f"Torque saturation: at the URDF efforts, except {limits} (the servos' "
                "rating, not the URDF's 35 N·m).")
    return "\n".join(rows)


def canonical_scenario(name: str) -> str:
    """``name``, or what an earlier suite's scenario is called now (``delay``)."""
    return LEGACY_SCENARIOS.get(name, name)


def moving_mass(robot: Any) -> float:
    """Total mass (kg) of the bodies moved by the arm's joints."""
    return float(sum(robot.model.inertias[j].mass for j in range(1, robot.model.njoints)))


def effort_limit_of(arm: str, robot: Any) -> np.ndarray:
    """τ_max (n,) the suite uses on ``arm``: :data:`EFFORT_LIMITS`, else the URDF efforts."""
    if arm in EFFORT_LIMITS:
        return np.full(robot.n, EFFORT_LIMITS[arm])
    return np.asarray(robot.effort_limit, dtype=float)


def scenario_fields(robot: Any, name: str, delta: float, duration: float,
                    arm: str | None = None) -> dict[str, Any]:
    """The JSON Scenario fields of the stress ``name`` (:data:`SCENARIO_TABLE`) on ``robot``
    (``arm``: its suite name, for :data:`EFFORT_LIMITS`).

    The reference and x(0) are the ArmSetup's defaults (the sine about mid-range, 0.1 rad off).
    """
    from nfdi.sim.friction import JointFriction

    name = canonical_scenario(name)
    fields: dict[str, Any] = {"saturate": True}
    if arm in EFFORT_LIMITS:
        fields["effort_limit"] = EFFORT_LIMITS[arm]
    if name == "payload":
        fields["payload_changes"] = [{
            "time": round(0.5 * duration / delta) * delta, "link": robot.end_effector_frame,
            "point_mass": PAYLOAD_FRACTION * moving_mass(robot)}]
    elif name == "friction":
        tau_max = effort_limit_of(arm or "", robot)
        effort = np.where(np.isfinite(tau_max), tau_max, 0.0)
        fields["joint_friction"] = JointFriction(
            viscous=tuple(FRICTION_VISCOUS * effort),
            coulomb=tuple(FRICTION_COULOMB * effort)).to_dict()
    elif name == "noise":
        fields["sensor_noise"] = [NOISE_Q] * robot.n + [NOISE_QD] * robot.n
    elif name in LATENCIES:
        fields["measurement_latency"] = LATENCIES[name]
    elif name == "delay-1-period":
        fields["measurement_delay"] = 1
    elif name == "encoder":
        fields["encoder"] = {"counts_per_rev": float(ENCODER_COUNTS), "velocity": "difference"}
    elif name == "initial-error":
        fields["soft_start"] = 0.0
    elif name not in ("nominal", "mujoco", "flexible"):
        raise ConfigError(f"unknown scenario {name!r}; valid: {', '.join(SCENARIOS)}")
    return fields


def plant_options(robot: Any, name: str) -> dict[str, Any]:
    """The JSON PlantSpec of the stress ``name`` on ``robot`` (Pinocchio unless it says)."""
    if name == "mujoco":
        return {"kind": "mujoco", "armature": [MUJOCO_ARMATURE],
                "joint_damping": [MUJOCO_DAMPING]}
    if name == "flexible":
        B, K, _ = flexible_joints(robot)
        return {"kind": "pinocchio", "motor_inertia": B.tolist(), "joint_stiffness": K.tolist(),
                "spring_damping": FLEXIBLE_DAMPING, "measured_side": FLEXIBLE_MEASURED_SIDE}
    return {"kind": "pinocchio"}


def flexible_joints(robot: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(B, K, D_diag) of the ``flexible`` scenario on ``robot``: B_l = max(D_ll(q_c),
    0.05 max_j D_jj(q_c)) and K_l
    putting one joint's resonance √(K_l/B_l + K_l/D_ll(q_c)) / 2π at 20 Hz
    (:func:`nfdi.sim.flexible_plant.stiffness_for`), q_c the ArmSetup's reference centre."""
    return _flexible_joints(robot)


@functools.lru_cache(maxsize=16)
def _flexible_joints(robot: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from nfdi.sim.flexible_plant import stiffness_for
    from nfdi.study.setup import ArmSetup

    D = np.diag(robot.inertia(ArmSetup(robot).centre)).copy()
    B = np.maximum(D, FLEXIBLE_MOTOR_FLOOR * D.max())
    return B, stiffness_for(FLEXIBLE_FREQUENCY, B, D), D
