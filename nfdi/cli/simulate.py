"""``nfdi simulate`` — one closed-loop run on any URDF arm, with any nfdi controller.

    nfdi simulate panda --controller dnf --duration 5 --out run/ --html run/run.html

ROBOT (positional, or --robot) is two_link, an example-robot-data name or a URDF file. The
run is nfdi.ArmSetup(robot, ...).simulate(controller, duration): a smooth sinusoid about the
middle of the joint range (--reference sine; paper for the paper's two-link reference), the
arm starting --initial-offset rad away from it at the reference's velocity, the plant
integrated at --plant-step (--plant pinocchio: nfdi's RK4 over Pinocchio's ABA; --plant
mujoco with --integrator rk4|euler|implicitfast and the unmodelled --joint-damping,
--armature, --frictionloss) and saturated at its URDF effort limits (unless --no-saturate).
Every option is checked before anything is written or extracted. Writes result.npz,
metrics.json, the tracking-error, torque and (dnf) diagnostics figures (PNG and PDF) and,
with --html, an offline 3-D replay.

Own references and stresses (each a Scenario field; docs: "Scenario field <-> CLI flag"):

    nfdi simulate ur5 --reference move.csv --duration 3        # t, q1..qn[, qd, qdd]
    nfdi simulate --reference minjerk --goal 0.5,-0.5 --move-time 2
    nfdi simulate --noise-q 1e-3 --noise-v 1e-2 --measurement-delay 2 --payload 2@10
    nfdi simulate --joint-friction urdf --record-every 10 --duration 60
    nfdi simulate ur5 --encoder-counts 65536       # quantized q, differenced q̇ (dnf estimates it)

metrics.json echoes them under "stresses" and records the gains used under "controller"
(for dnf: the DNFGains of the gain rule at this δ, and their per-joint resolution; printed);
--diagnostics full adds the learning conditions' margins per step ("conditions") and the
static check ("conditions_static", also printed).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

import numpy as np

from nfdi.cli._plant_args import add_plant_arguments, plant_spec
from nfdi.cli._stress import (
    add_stress_arguments,
    custom_reference,
    scenario_fields,
    stress_record,
)
from nfdi.cli._types import nonnegative_int, positive_float

__all__ = ["model_line", "register", "robot_name", "run", "write_diagnostics_figure"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` sub-command."""
    from nfdi.cli._help import name_list, plain_text
    from nfdi.cli.snapshot import add_html_arguments
    from nfdi.study.registry import available_controllers

    names = available_controllers()
    p = sub.add_parser("simulate", help="simulate one controller on any URDF arm",
                       description=plain_text(__doc__),
                       epilog=name_list("controllers (--controller NAME)", names),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("robot_arg", nargs="?", default=None, metavar="ROBOT",
                   help="two_link (default), an example-robot-data name, or a URDF file")
    p.add_argument("--robot", default=None, help="the same as ROBOT")
    p.add_argument("--package-dir", action="append", default=None,
                   help="where package:// mesh paths resolve (repeatable)")
    p.add_argument("--locked-joints", default=None,
                   help="comma-separated joints to lock (e.g. a gripper's); default: none, or "
                   "the fingers of the known arms with grippers (panda)")
    p.add_argument("--controller", choices=tuple(names), default="dnf", metavar="NAME",
                   help="the controller, one of those listed below (default dnf)")
    p.add_argument("--model", choices=("exact", "nominal", "perturbed"), default=None,
                   help="what a model-based controller knows (its own default if not given: "
                   "the robot perturbed by --fraction; dnf: exact → exact priors)")
    p.add_argument("--priors", choices=("physical", "rule"), default="physical",
                   help="DNF priors: consequents of the perturbed robot (default) or the "
                   "paper's 0–50 %% perturbation of every consequent")
    p.add_argument("--velocity-estimate", choices=("scenario", "on", "off"), default=None,
                   help="model-based controllers: estimate the velocity on their own model "
                   "(on), only when the encoder differences it (scenario: dnf's default), or "
                   "not (off: the baselines' default)")
    p.add_argument("--allow-uncertified", action="store_true",
                   help="dnf: use a sector model whose exactness certificate FAILED (refused "
                   "by default)")
    p.add_argument("--fraction", type=float, default=0.5, help="perturbation (default 0.5)")
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of the perturbation and of the sensor noise (default 0)")
    p.add_argument("--reference", default="sine", metavar="sine|paper|minjerk|FILE.csv",
                   help="sine about the middle of the joint range (default), the paper's, a "
                   "minimum-jerk move (--goal, --move-time) or a CSV trajectory file")
    p.add_argument("--amplitude", type=float, default=0.3, help="sine amplitude [rad]")
    p.add_argument("--frequency", type=float, default=1.0, help="sine frequency [rad/s]")
    p.add_argument("--initial-offset", type=float, default=0.1,
                   help="initial position error on every joint [rad] (default 0.1)")
    p.add_argument("--duration", type=positive_float, default=5.0,
                   help="simulated seconds (default 5)")
    p.add_argument("--delta", type=positive_float, default=None,
                   help="control period δ [s] (default 0.02 for two-joint arms, 0.005 otherwise)")
    p.add_argument("--plant-step", type=positive_float, default=0.001,
                   help="RK4 step [s] (default 0.001)")
    p.add_argument("--no-saturate", action="store_true", help="no torque saturation")
    p.add_argument("--velocity-limit", type=positive_float, default=None,
                   help="velocity bound [rad/s] for arms whose URDF gives none")
    p.add_argument("--out", default="nfdi-simulate",
                   help="output folder (default ./nfdi-simulate)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="print the whole sector model (default: one line)")
    add_stress_arguments(p)
    add_plant_arguments(p)
    add_html_arguments(p)
    p.set_defaults(func=run)


def robot_name(args: argparse.Namespace) -> str:
    """ROBOT, given positionally or as ``--robot`` (ConfigError if both, differently)."""
    from nfdi.errors import ConfigError

    given = [r for r in (args.robot_arg, args.robot) if r is not None]
    if len(set(given)) > 1:
        raise ConfigError(f"two robots given: ROBOT {args.robot_arg!r} and --robot "
                          f"{args.robot!r}; give one")
    return given[0] if given else "two_link"


def model_line(model: Any) -> str:
    """One line about a sector model: size, δ and the certificate's verdict."""
    cert = getattr(model, "certificate", None)
    verdict = "" if cert is None else f", certificate {'PASS' if cert.passed else 'FAIL'}"
    return (f"sector model of '{model.robot.name}': {model.n_premises} premises, "
            f"{model.n_rules} rules, δ = {model.delta:g} s{verdict}")


def _setup(args: argparse.Namespace) -> Any:
    from nfdi.study.setup import ArmSetup, load_robot

    locked = None if args.locked_joints is None else [
        j for j in args.locked_joints.split(",") if j]
    robot = load_robot(robot_name(args), package_dirs=args.package_dir, locked_joints=locked)
    reference = custom_reference(args, robot) or args.reference
    return ArmSetup(robot, delta=args.delta, velocity_limit=args.velocity_limit, seed=args.seed,
                    priors=args.priors, fraction=args.fraction, reference=reference,
                    amplitude=args.amplitude, frequency=args.frequency,
                    initial_offset=args.initial_offset, plant_step=args.plant_step)


def _overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The options the controller's factory takes (``--model``, ``--allow-uncertified``,
    ``--velocity-estimate``)."""
    from nfdi.errors import ConfigError
    from nfdi.study.registry import accepts

    wanted = {"model": args.model, "allow_uncertified": args.allow_uncertified or None}
    out = {k: v for k, v in wanted.items() if v is not None and accepts(args.controller, k)}
    if args.velocity_estimate is not None:
        if not accepts(args.controller, "velocity_estimate"):
            raise ConfigError(f"--velocity-estimate: controller {args.controller!r} has no "
                              "model to estimate the velocity on")
        out["velocity_estimate"] = None if args.velocity_estimate == "off" else \
            args.velocity_estimate
    return out


def _gains_line(controller: Any) -> str:
    """Which gains the controller runs with (printed; also in metrics.json)."""
    config = controller.config()
    resolved = config.get("resolved")
    if resolved is None:
        shown = ", ".join(f"{k} = {v}" for k, v in config.items()
                          if k not in ("name", "kind", "delta") and not isinstance(v, dict))
        return (f"{controller.name}: {shown} at δ = {config.get('delta', controller.delta):g} s "
                "(all in metrics.json, 'controller')")
    return (f"{controller.name}: Λ = {resolved['lam']}, r_0 = {resolved['r0']}, "
            f"r = {[round(v, 4) for v in resolved['r']]}, η = "
            f"{[round(v, 4) for v in resolved['eta']]}, α_M = {resolved['alpha_M']:.4g} at "
            f"δ = {config['delta']:g} s (all in metrics.json, 'controller')")


def _static_conditions(controller: Any, scenario: Any) -> Any:
    """DNFGains.check on the controller's model at the scenario's start (dnf only; printed)."""
    gains = getattr(controller, "gains", None)
    if not hasattr(gains, "check") or not hasattr(controller, "model"):
        return None
    xd0, xd1 = (np.concatenate(scenario.reference(t)[:2]) for t in (0.0, scenario.delta))
    x0 = xd0 if scenario.x0 is None else np.asarray(scenario.x0)
    report = gains.check(controller.model, x0=x0, xd0=xd0, xd1=xd1)
    print(report, file=sys.stderr)
    return report


def write_diagnostics_figure(result: Any, stem: Any) -> None:
    """The DNF diagnostics figure (‖Ŵ‖, p, h, torque split) when the run has them."""
    from nfdi.viz.diagnostics import DIAGNOSTIC_PANELS
    from nfdi.viz.plots import save_figure

    if any(key in result.diagnostics for key, _ in DIAGNOSTIC_PANELS) and result.n_steps:
        save_figure(result.plot("diagnostics"), stem)


def _checked_inputs(args: argparse.Namespace) -> tuple[Any, Any, Any, dict[str, Any]]:
    """Every input, checked before anything is written or extracted: (arm, plant, scenario,
    controller options). A bad robot, reference, stress, δ, plant, snapshot path or missing
    velocity limit is a ConfigError (or UrdfError, …) here, in a second, not after minutes."""
    from nfdi.cli.snapshot import check_html_path
    from nfdi.sim.plant import build_plant
    from nfdi.study.registry import base_name, controller_delta

    arm = _setup(args)
    overrides = _overrides(args)
    scenario = arm.scenario(args.duration,
                            delta=controller_delta(args.controller, arm, overrides),
                            saturate=not args.no_saturate,
                            name=f"simulate-{arm.robot.name}-{args.controller}",
                            **scenario_fields(args, arm.robot))
    plant = build_plant(plant_spec(args), arm.robot)
    if base_name(args.controller) in ("dnf", "dnn"):  # their state box needs velocity limits
        _ = arm.box
    check_html_path(args.html, args.out)
    return arm, plant, scenario, overrides


def run(args: argparse.Namespace) -> int:
    """Check every input, create ``--out``, set the controller up, simulate, write result,
    metrics and figures."""
    from nfdi.errors import DivergenceError
    from nfdi.sim.closed_loop import simulate
    from nfdi.sim.friction import unapplied_friction_notice
    from nfdi.study.files import atomic_save, atomic_write_text, prepare_out_dir
    from nfdi.study.registry import base_name

    arm, plant, scenario, overrides = _checked_inputs(args)
    out = prepare_out_dir(args.out)
    notice = unapplied_friction_notice(args.joint_friction, arm.robot)
    if notice:
        print(notice, file=sys.stderr)
    if base_name(args.controller) == "dnf":  # the model's verdict, before DNF may refuse it
        model = arm.model_at(scenario.delta)
        print(model if args.verbose else model_line(model), file=sys.stderr)
    controller = arm.controller(args.controller, scenario=scenario, **overrides)
    print(_gains_line(controller), file=sys.stderr)
    static = _static_conditions(controller, scenario) if args.diagnostics == "full" else None
    status = 0
    try:
        result = simulate(plant, controller, scenario, diagnostics=args.diagnostics)
        metrics = result.metrics(scenario).to_dict()
    except DivergenceError as exc:
        print(f"nfdi simulate: {exc}", file=sys.stderr)
        result, status = exc.partial_result, 1
        metrics = {"status": "diverged", "message": str(exc)}
    metrics["stresses"] = stress_record(args, arm.robot)
    metrics["controller"] = controller.config()
    if static is not None:
        metrics["conditions_static"] = static.to_dict()
    atomic_save(out / "result.npz", result.save)
    atomic_write_text(out / "metrics.json", json.dumps(metrics, indent=1, default=float))
    if not args.no_figures:  # titled with arm, controller, δ; a diverged run marked where
        from nfdi.viz.plots import save_figure

        for stem, kind in (("errors", "errors"), ("torques", "torques")):
            save_figure(result.plot(kind), out / stem)
        write_diagnostics_figure(result, out / "diagnostics")
    if args.html:
        from nfdi.cli.snapshot import write_html

        write_html(result, args, robot=arm.robot)
    if status == 0:
        rms = metrics["windows"]["all"]["rms"]
        print(f"{arm.robot.name} / {controller.name}: RMS error per joint [rad] "
              + ", ".join(f"{v:.3g}" for v in rms) + f"; results in {out}/")
    return status
