"""The gain rule's margin check: one-step inversions with one period of delay, per arm and δ.

    python benchmarks/delay_margin.py [--quick]

For the rule's gains of ``dnf``, ``dct-perturbed`` and ``dct-exact`` on every suite arm at each
δ of the sweep, the spectral radius of the sampled loop of a unit double integrator (exact
zero-order hold) under the design's commanded acceleration
(:func:`nfdi.study.delay_margin.one_step_margin`): without delay, and with one period of
delay for the inertia errors γ = D̂/D ∈ {0.5, 1, 1.5} of the 0–50 % perturbed priors (the
worst joint of each). A radius ≥ 1 means that linear reading is unstable. It is a reported
check (docs/src/theory.md, "Beyond the paper"), not a constraint on the defaults. Prints the
table and writes ``benchmarks/results/delay_margin.json``. No timing: any machine load.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results" / "delay_margin.json"


def main(argv: list[str] | None = None) -> int:
    """Compute, print and write the table; returns an exit code."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="two arms, the default δ only")
    args = ap.parse_args(argv)
    from nfdi.bench.suite import ARMS, DELTAS
    from nfdi.study.delay_margin import PRIOR_FACTORS, margin_rows
    from nfdi.study.setup import ArmSetup

    arms, deltas = (("ur5", "panda"), (0.005,)) if args.quick else (ARMS, DELTAS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        setups = [ArmSetup(name) for name in arms]
        rows = margin_rows(setups, deltas)
    head = " ".join(f"γ={g:g}" for g in PRIOR_FACTORS)
    print(f"{'arm':>9} {'controller':>14} {'δ ms':>5} {'max Λδ':>7} {'max Kvδ':>7} "
          f"{'ρ ideal':>7}  ρ with 1 period of delay ({head})")
    for row in rows:
        delayed = "  ".join(f"{row['rho_delay'][f'{g:g}']:.3f}" for g in PRIOR_FACTORS)
        print(f"{row['arm']:>9} {row['controller']:>14} {row['delta'] * 1e3:>5g} "
              f"{row['lam_delta_max']:>7.3f} {row['kv_delta_max']:>7.3f} "
              f"{row['rho_ideal']:>7.3f}  {delayed}")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps({"rows": rows, "factors": list(PRIOR_FACTORS),
                                   "command": "python benchmarks/delay_margin.py"
                                   + (" --quick" if args.quick else "")}, indent=1))
    print(f"wrote {RESULTS}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
