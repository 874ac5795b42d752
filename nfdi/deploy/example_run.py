"""The example closed loop of an ``nfdi deploy`` project (``nfdi_dnf_mujoco_loop``) beside
nfdi's Python closed loop on MuJoCo: same arm, controller, δ, reference, x(0) and soft start.

:func:`example_parity` runs both and measures max|Δq| against the Python loop's own drift
from x(0) + 1e-13 on joint 1 — the bound of the C++ step's closed-loop parity
(:func:`nfdi.deploy.parity.closed_loop_parity`): max|Δq| ≤ max(1e-9 rad, 10 × drift).
"""

from __future__ import annotations

import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.errors import NfdiError

__all__ = ["ExampleParity", "ExampleRun", "example_parity", "python_mujoco_loop", "run_example",
           "tracking_errors"]

_NUDGE = 1e-13


@dataclass(frozen=True)
class ExampleRun:
    """One run of the example: q at t_0..t_K (K+1, n), the applied u (K, n), its output."""

    q: np.ndarray
    u: np.ndarray
    output: str


def run_example(program: str | Path, project: str | Path, *, duration: float | None = None,
                paced: bool = False) -> ExampleRun:
    """Run ``program`` (``nfdi_dnf_mujoco_loop``) on the project's ``example/loop.cfg``.

    Raises:
        NfdiError: the program failed (its message).
    """
    with tempfile.TemporaryDirectory(prefix="nfdi-example-") as tmp:
        trace = Path(tmp) / "trace.csv"
        cmd = [str(program), str(Path(project) / "example" / "loop.cfg"), "--trace", str(trace)]
        cmd += [] if paced else ["--free"]
        cmd += [] if duration is None else ["--duration", repr(float(duration))]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise NfdiError(f"{Path(program).name} failed (exit {proc.returncode}): "
                            f"{proc.stderr.strip()}")
        rows = np.loadtxt(trace, delimiter=",", ndmin=2)
    n = (rows.shape[1] - 1) // 2
    return ExampleRun(rows[:, 1 : 1 + n], rows[:-1, 1 + n :], proc.stdout)


def python_mujoco_loop(arm: Any, duration: float, seed: int, *, nudge: float = 0.0,
                       controller: str = "dnf", latency: float = 0.0) -> Any:
    """nfdi's Python loop of ``arm``'s ``controller`` on the MuJoCo plant (the project's
    scenario, with its measurement latency; x(0) + ``nudge`` on joint 1)."""
    from nfdi.deploy.project import deploy_scenario
    from nfdi.sim.closed_loop import simulate

    scenario = deploy_scenario(arm, duration, latency)
    if nudge:
        x0 = np.array(scenario.x0, dtype=float)
        x0[0] += nudge
        scenario = scenario.replace(x0=tuple(x0))
    from nfdi.sim.mujoco_plant import MuJoCoPlant

    ctrl = arm.controller(controller, seed=seed, scenario=scenario)
    return simulate(MuJoCoPlant(arm.robot), ctrl, scenario, progress=False)


def tracking_errors(q: np.ndarray, q_d: np.ndarray, t: np.ndarray,
                    soft_start: float) -> dict[str, np.ndarray]:
    """Per joint, over the states x(1)..x(K): max |q − q_d|, the max from T_s on, the RMS."""
    e = np.abs(q[1:] - q_d[1:])
    after = e[t[1:] >= soft_start]
    return {"max": e.max(axis=0), "max_after": after.max(axis=0) if after.size else
            np.zeros(e.shape[1]), "rms": np.sqrt((e**2).mean(axis=0))}


@dataclass(frozen=True)
class ExampleParity:
    """The example beside the Python loop.

    Attributes:
        dq: max_k,l |q_C(k) − q_Python(k)|.
        drift: the same between the Python loop and itself from x(0) + 1e-13 on joint 1.
        example: the example's run; python: the Python loop's Result.
    """

    dq: float
    drift: float
    example: ExampleRun
    python: Any

    @property
    def bound(self) -> float:
        """max(1e-9 rad, 10 × drift)."""
        return max(1e-9, 10.0 * self.drift)

    @property
    def ok(self) -> bool:
        """Whether dq ≤ the bound."""
        return self.dq <= self.bound


def example_parity(program: str | Path, arm: Any, project: str | Path, *, duration: float,
                   seed: int) -> ExampleParity:
    """Run the example of ``project`` (written by ``arm.deploy(project, seed=seed, duration=
    duration)``) and the Python loop of the project's controller and latency (its
    nfdi-deploy.json), and compare (module docstring)."""
    import json

    from nfdi.deploy.project import RECORD

    record = json.loads((Path(project) / RECORD).read_text())
    loop = {"controller": record["controller"], "latency": record.get("latency", 0.0)}
    example = run_example(program, project, duration=duration)
    python = python_mujoco_loop(arm, duration, seed, **loop)
    nudged = python_mujoco_loop(arm, duration, seed, nudge=_NUDGE, **loop)
    if example.q.shape != python.q.shape:
        raise NfdiError(f"the example ran {example.q.shape[0] - 1} periods, the Python loop "
                        f"{python.q.shape[0] - 1}")
    dq = float(np.max(np.abs(example.q - python.q)))
    drift = float(np.max(np.abs(nudged.q - python.q)))
    return ExampleParity(dq, drift, example, python)
