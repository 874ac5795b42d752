"""``nfdi reproduce`` — the paper's experiments 1 and 2 on the shipped two-link arm.

Runs the DNF controller (theory.md §3–§6) on experiment 1 (disturbance on t ∈ [20, 25] s) and
experiment 2 (the same disturbance and the payload m2 6.25 → 10.25 kg, in the plant from
t = 0, plus the variant that switches at t = 30 s), unsaturated as in the paper, then the
saturated variants (torque clipped at the URDF's 1000 N·m). Writes into ``--out``:

- ``<run>.npz`` — each Result (``nfdi snapshot <run>.npz`` replays it in a browser);
- ``metrics.json`` — every run's metrics, :func:`nfdi.sim.metrics.metrics_record` (the JSON
  form of ``result.metrics()``);
- ``fig1_exp1_first40``, ``fig2_exp1_last10``, ``fig3_exp2_first40``, ``fig4_exp2_last10``
  (PNG and PDF) — the layout of the paper's Figs. 1–4 (disturbance shaded, the first 40 s
  with a zoomed column); with ``--with-dnn`` DNF and the paper's DNN baseline (Ge–Lee–Harris,
  run at δ = 1 ms, ``dnn_1ms_exp<k>.npz``) overlaid as in the paper;
- ``diagnostics_<run>`` (PNG and PDF) — ‖Ŵ‖, p, h and the torque split u_Ic / u_Ia / u_p /
  u_n of experiments 1 and 2;
- ``summary.md`` — the table this command prints, with the steps each run spent outside the
  sector model's state box and, below it, where each run first left it (no Python warning:
  the event is a line of the summary and ``outside_box`` in ``metrics.json``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from nfdi.cli._types import nonnegative_int

__all__ = ["box_line", "register", "run", "runs_for"]

#: (run name, experiment, variant, saturate)
RUNS: tuple[tuple[str, int, str, bool], ...] = (
    ("exp1", 1, "payload_from_start", False),
    ("exp2", 2, "payload_from_start", False),
    ("exp2_switch30", 2, "payload_switch", False),
    ("exp1_saturated", 1, "payload_from_start", True),
    ("exp2_saturated", 2, "payload_from_start", True),
)

FIGURES = (("fig1_exp1_first40", "exp1", "first40",
            "Fig. 1 — two_link, experiment 1: tracking errors, first 40 s"),
           ("fig2_exp1_last10", "exp1", "last10",
            "Fig. 2 — two_link, experiment 1: tracking errors, last 10 s"),
           ("fig3_exp2_first40", "exp2", "first40",
            "Fig. 3 — two_link, experiment 2 (m₂ 6.25 → 10.25 kg): tracking errors, first 40 s"),
           ("fig4_exp2_last10", "exp2", "last10",
            "Fig. 4 — two_link, experiment 2 (m₂ 6.25 → 10.25 kg): tracking errors, last 10 s"))


def runs_for(experiment: str) -> tuple[tuple[str, int, str, bool], ...]:
    """The runs of ``--experiment 1|2|all``."""
    if experiment == "all":
        return RUNS
    return tuple(r for r in RUNS if r[1] == int(experiment))


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` sub-command."""
    from nfdi.cli._help import plain_text
    from nfdi.cli.snapshot import add_html_arguments

    p = sub.add_parser(
        "reproduce", help="reproduce the paper's experiments on the shipped two-link arm",
        description=plain_text(__doc__), formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--experiment", choices=("1", "2", "all"), default="all",
                   help="which experiment (default: all)")
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of the 0–50 %% perturbed rule priors (default 0)")
    p.add_argument("--premises", choices=("paper", "auto"), default="paper",
                   help="the paper's premises z1..z5 (default) or the automatic extraction")
    p.add_argument("--gains", choices=("tuned", "paper", "generic"), default="tuned",
                   help="DNFGains.tuned() (default: the paper's gains with α_M estimated and "
                   "r = exp(−δΛ)), DNFGains.paper() (as printed, r = r_0), or DNFGains() "
                   "(nfdi's generic-arm defaults)")
    p.add_argument("--out", default="nfdi-results",
                   help="output directory (default: ./nfdi-results)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--with-dnn", action="store_true",
                   help="also run the paper's DNN baseline at δ = 1 ms and overlay it in "
                   "Figs. 1–4")
    add_html_arguments(p)  # snapshots the first run of the selection (exp1, or exp2 with -e 2)
    p.set_defaults(func=run)


def _row(name: str, metrics: dict[str, Any]) -> str:
    from nfdi.sim.run_metrics import Metrics

    if metrics.get("status") != "completed":
        t_end = metrics.get("t_end", float("nan"))
        return f"| {name} | {metrics.get('status')} at t = {t_end:.2f} s | | | | | | |"
    m = Metrics.from_dict(metrics)
    last, first = m.window("last_10s").rms, m.window("first_40s").rms
    floor = None if m.dnf_state is None else m.dnf_state["last_10s"].rms
    converged = all(a < 0.5 * b for a, b in zip(last, first, strict=True))
    rec_s = ", ".join("—" if v != v else f"{v:.2f}" for v in m.recovery_time)
    fmt = ", ".join
    return (f"| {name} | {fmt(f'{v:.2e}' for v in last)} | {fmt(f'{v:.2e}' for v in first)} | "
            f"{'yes' if converged else 'NO'} | {rec_s} | "
            f"{fmt(f'{v:.2e}' for v in floor) if floor is not None else '—'} | "
            f"{fmt(f'{v:.0f}' for v in m.torque_peak)} | {metrics.get('outside_box', '—')} |")


def _paper_run(args: argparse.Namespace, gains: Any, experiment: int, variant: str,
               saturate: bool) -> tuple[Any, dict[str, Any], Any]:
    """One run: (result, metrics, its StateBoxWarning or None), the warning kept for the
    summary instead of printed (any other warning is shown as usual)."""
    import warnings

    from nfdi.errors import DivergenceError, StateBoxWarning
    from nfdi.study.paper import outside_box_steps, run_paper_experiment

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StateBoxWarning)
        try:
            result, metrics = run_paper_experiment(
                experiment, seed=args.seed, premises=args.premises, variant=variant,
                gains=gains, saturate=saturate)
        except DivergenceError as exc:
            result = exc.partial_result
            metrics = {"status": "diverged", "message": str(exc),
                       "t_end": float(result.t[-1]) if result is not None else 0.0,
                       "outside_box": 0 if result is None else outside_box_steps(result)}
    box = [w.message for w in caught if issubclass(w.category, StateBoxWarning)]
    for w in caught:
        if not issubclass(w.category, StateBoxWarning):
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    return result, metrics, box[0] if box else None


def box_line(name: str, warning: Any, steps: int) -> str:
    """The summary's line of a run whose state left the sector model's box."""
    unit = "rad/s" if warning.quantity == "velocity" else "rad"
    lo, hi = warning.bounds
    return (f"- {name}: the state left the sector model's box at k = {warning.step} (joint "
            f"'{warning.joint}' {warning.quantity} {warning.value:.4g} {unit} ∉ [{lo:.4g}, "
            f"{hi:.4g}]); {steps} step(s) outside in all (the model is exact inside the box "
            "only; θ is clipped there)")


def _dnn_runs(results: dict[str, Any], out: Path) -> dict[str, Any]:
    """The DNN baseline at δ = 1 ms on the unsaturated experiments 1 and 2 that ran."""
    from nfdi.control.baselines import DNNController
    from nfdi.errors import DivergenceError
    from nfdi.robot import Robot
    from nfdi.sim.closed_loop import simulate
    from nfdi.sim.scenario import paper_experiment
    from nfdi.study.files import atomic_save

    runs = {}
    for name, experiment in (("exp1", 1), ("exp2", 2)):
        if name not in results:
            continue
        print(f"[nfdi reproduce] {name}: DNN baseline at δ = 1 ms", file=sys.stderr, flush=True)
        scenario = paper_experiment(experiment).replace(delta=0.001)
        try:
            result = simulate(Robot.two_link(), DNNController.two_link(0.001), scenario)
        except DivergenceError as exc:
            result = exc.partial_result
        atomic_save(out / f"dnn_1ms_{name}.npz", result.save)
        runs[name] = result
    return runs


def _write_figures(results: dict[str, Any], dnn: dict[str, Any], out: Path) -> None:
    """Figs. 1–4 (DNF, and the DNN at 1 ms when run) and the DNF diagnostics figures."""
    from nfdi.viz import plots
    from nfdi.viz.diagnostics import diagnostics_figure

    for stem, run_name, window, title in FIGURES:
        if run_name in results:
            runs = {"DNF (δ = 20 ms)": results[run_name]}
            if run_name in dnn:
                runs["DNN (δ = 1 ms)"] = dnn[run_name]
            plots.save_figure(plots.paper_figure(runs, window, title=title), out / stem)
    for run_name in ("exp1", "exp2"):
        if run_name in results and results[run_name].n_steps:
            plots.save_figure(diagnostics_figure(results[run_name]),
                              out / f"diagnostics_{run_name}")


def run(args: argparse.Namespace) -> int:
    """Run the experiments, write results, metrics, figures; print the summary table."""
    from nfdi.control.gains import DNFGains
    from nfdi.study.files import atomic_save, atomic_write_text, prepare_out_dir

    out = prepare_out_dir(args.out)
    gains = {"tuned": DNFGains.tuned, "paper": DNFGains.paper, "generic": DNFGains}[args.gains]()
    all_metrics: dict[str, Any] = {}
    results: dict[str, Any] = {}
    notes: list[str] = []
    for name, experiment, variant, saturate in runs_for(args.experiment):
        print(f"[nfdi reproduce] {name}: experiment {experiment}, {variant}, "
              f"{'saturated' if saturate else 'unsaturated'}", file=sys.stderr, flush=True)
        result, metrics, box = _paper_run(args, gains, experiment, variant, saturate)
        if result is not None:
            atomic_save(out / f"{name}.npz", result.save)
            results[name] = result
        if box is not None:
            notes.append(box_line(name, box, metrics["outside_box"]))
        all_metrics[name] = metrics
        atomic_write_text(out / "metrics.json", json.dumps(all_metrics, indent=1, default=float))
    table = ["| run | last-10-s RMS [rad] (joint 1, 2) | first-40-s RMS [rad] | last10 < ½ first40"
             " | recovery after disturbance [s] | DNF-state floor, last 10 s [rad]"
             " | peak abs(u) [N·m] | steps outside the model's box |",
             "|---|---|---|---|---|---|---|---|"]
    table += [_row(name, m) for name, m in all_metrics.items()]
    if notes:
        table += ["", "Where the state first left the sector model's state box:", *notes]
    header = (f"nfdi reproduce: seed {args.seed}, premises {args.premises}, gains {args.gains}\n")
    text = header + "\n".join(table) + "\n"
    atomic_write_text(out / "summary.md", text)
    print(text)
    dnn = _dnn_runs(results, out) if args.with_dnn else {}
    if not args.no_figures:
        _write_figures(results, dnn, out)
        print(f"figures and results written to {out}/", file=sys.stderr)
    if getattr(args, "html", None) and results:
        from nfdi.cli.snapshot import write_html

        write_html(next(iter(results.values())), args)
    failed = [n for n, m in all_metrics.items() if m.get("status") != "completed"
              and not n.endswith("_saturated")]
    return 1 if failed else 0
