"""The ``flexible`` scenario's resonance in the commanded torque, one run per arm and controller.

    python benchmarks/flexible_resonance.py [--arms ur5 panda] [--controllers pd-g dnf]
                                            [--probe-scale 0.1] [--seed 0] [--json FILE]

Per arm: the linear modes of the flexible arm at the reference's centre q_c (the generalized
eigenvalues of [[K, −K], [−K, K]] against blockdiag(D(q_c), B), B and K of
:func:`nfdi.bench.stresses.flexible_joints`), then each controller's run of the suite's
``nominal`` and ``flexible`` scenarios (10 s, the bench's run spec) and the commanded torque's
spectrum after the first second (Welch, 200 Hz for δ = 5 ms, each joint's mean removed,
normalised by τ_max,l² and summed over the joints): the share of the torque's power in the
10–30 Hz band, rigid and flexible, the flexible run's 10–30 Hz power over the rigid run's, and
the frequency above 5 Hz where the flexible spectrum's ratio to the rigid one peaks (where the
springs add torque). A run
that diverges is reported with its time and the spectrum of its steps before (if ≥ 1 s).

The *probe* row (``pd-g×s``, ``--probe-scale`` s, 0 to skip) runs PD+g at s times its gains
(k_p and k_d): a softer loop, for comparison.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

import numpy as np

BAND = (10.0, 30.0)


def arm_modes(arm: str) -> np.ndarray:
    """The flexible arm's n non-zero linear mode frequencies (Hz) at q_c."""
    from scipy.linalg import eigh

    from nfdi.bench.stresses import flexible_joints
    from nfdi.bench.suite import suite_robot
    from nfdi.study.setup import ArmSetup

    robot = suite_robot(arm)
    B, K, _ = flexible_joints(robot)
    D = robot.inertia(ArmSetup(robot).centre)
    n = robot.n
    mass = np.block([[D, np.zeros((n, n))], [np.zeros((n, n)), np.diag(B)]])
    Kd = np.diag(K)
    stiff = np.block([[Kd, -Kd], [-Kd, Kd]])
    w2 = eigh(stiff, mass, eigvals_only=True)
    return np.sort(np.sqrt(np.clip(w2[n:], 0.0, None)) / (2 * np.pi))


def torque_spectrum(u: np.ndarray, delta: float, tau_max: np.ndarray) -> tuple[np.ndarray, ...]:
    """(f, P): Welch spectrum of u / τ_max (each joint's mean removed), summed over joints."""
    from scipy.signal import welch

    scale = np.where(np.isfinite(tau_max), tau_max, 1.0)
    x = (u - u.mean(axis=0)) / scale
    f, p = welch(x, fs=1.0 / delta, nperseg=min(512, len(x)), axis=0)
    return f, p.sum(axis=1)


def one_run(arm: str, controller: str, scenario: str, seed: int,
            scale: float = 1.0) -> dict[str, Any]:
    """One bench run (its gains k_p, k_d times ``scale``, a PD+g probe) and its torque
    spectrum's figures."""
    from nfdi.bench.suite import BenchSpec, default_delta_of
    from nfdi.errors import DivergenceError
    from nfdi.sim import simulate
    from nfdi.study.registry import is_seeded
    from nfdi.study.runner import build_run

    spec = BenchSpec(arm, controller, scenario, seed if is_seeded(controller) else None,
                     default_delta_of(arm)).run_spec()
    setup, scen, ctrl, plant = build_run(spec, spec.key)
    if scale != 1.0:
        cfg = ctrl.config()
        ctrl = setup.controller(controller, scenario=scen,
                                **{k: [scale * g for g in cfg[k]] for k in ("kp", "kd")})
    row: dict[str, Any] = {"arm": arm, "controller": controller, "scenario": scenario}
    try:
        result = simulate(plant, ctrl, scen, progress=False)
        row["status"] = "completed"
    except DivergenceError as exc:
        result = exc.partial_result
        row["status"] = f"diverged at {exc.step * scen.delta:.3f} s"
    t, u = result.t[:-1], result.u
    keep = t >= 1.0
    if keep.sum() < 200:
        return row
    e = result.q[:-1][keep] - result.q_d[:-1][keep]
    row["score"] = float(np.mean(np.sqrt(np.mean(e**2, axis=0))))
    f, p = torque_spectrum(u[keep], scen.delta, scen.effort_limits(plant.robot.effort_limit))
    band = (f >= BAND[0]) & (f <= BAND[1])
    row["band_share"] = float(p[band].sum() / p.sum())
    above = f > 5.0
    row["peak_hz"] = float(f[above][np.argmax(p[above])])
    row["spectrum"] = [f.tolist(), p.tolist()]
    return row


def flexible_over_rigid(rigid: dict[str, Any], flex: dict[str, Any]) -> dict[str, float]:
    """The flexible run's torque spectrum over the rigid run's: its 10–30 Hz band power ratio
    and the frequency (> 5 Hz) where the ratio peaks — where the springs add torque."""
    if "spectrum" not in rigid or "spectrum" not in flex:
        return {}
    f, pr = (np.asarray(a) for a in rigid["spectrum"])
    pf = np.asarray(flex["spectrum"][1])
    band, above = (f >= BAND[0]) & (f <= BAND[1]), f > 5.0
    ratio = pf / np.maximum(pr, 1e-300)
    return {"band_ratio": float(pf[band].sum() / pr[band].sum()),
            "ratio_peak_hz": float(f[above][np.argmax(ratio[above])]),
            "ratio_peak": float(ratio[above].max())}


def main(argv: list[str] | None = None) -> int:
    from nfdi.bench.suite import ARMS

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--arms", nargs="+", default=list(ARMS))
    ap.add_argument("--controllers", nargs="*", default=["pd-g", "dnf"])
    ap.add_argument("--probe-scale", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    rows = []
    print("| arm | modes at q_c [Hz] | controller | 10–30 Hz share, rigid | flexible | "
          "10–30 Hz power flexible / rigid | peak of flexible / rigid [Hz] | flexible run | "
          "score rigid → flexible [rad] |")
    print("|---|---|---|---:|---:|---:|---:|---|---|")
    for arm in args.arms:
        modes = arm_modes(arm)
        runs = [(c, 1.0) for c in args.controllers]
        runs += [("pd-g", args.probe_scale)] if args.probe_scale > 0 else []
        for ctrl, scale in runs:
            rigid, flex = (one_run(arm, ctrl, s, args.seed, scale) for s in ("nominal",
                                                                             "flexible"))
            rigid["scale"] = flex["scale"] = scale
            ratio = flexible_over_rigid(rigid, flex)
            rows.append({"modes_hz": modes.tolist(), "rigid": rigid, "flexible": flex,
                         **ratio})
            ctrl = ctrl if scale == 1.0 else f"{ctrl}×{scale:g}"
            nan = float("nan")
            print(f"| {arm} | {modes.min():.1f}–{modes.max():.1f} | {ctrl} | "
                  f"{_pct(rigid)} | {_pct(flex)} | {ratio.get('band_ratio', nan):.3g} | "
                  f"{ratio.get('ratio_peak_hz', nan):.1f} (×{ratio.get('ratio_peak', nan):.3g}) | "
                  f"{flex['status']} | {_score(rigid)} → {_score(flex)} |", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


def _pct(row: dict[str, Any]) -> str:
    return "—" if "band_share" not in row else f"{row['band_share']:.3g}"


def _score(row: dict[str, Any]) -> str:
    return "—" if "score" not in row else f"{row['score']:.3g}"


if __name__ == "__main__":
    sys.exit(main())
