"""Run every benchmark script: ``python -m benchmarks [--quick] [NAME ...]``.

Each script prints its table and writes ``benchmarks/results/<name>.json``. Run them on an
otherwise idle machine: they time things.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCRIPTS = ("extract", "control_step", "step_check", "simulate", "batch", "ablation", "tracking",
           "sweep", "cpp_step", "cpp_parity")


def main() -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    parser.add_argument("names", nargs="*",
                        help=f"benchmarks to run (default: all of {', '.join(SCRIPTS)})")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = parser.parse_args()
    unknown = [n for n in args.names if n not in SCRIPTS]
    if unknown:
        parser.error(f"unknown benchmarks {unknown}; choose from {', '.join(SCRIPTS)}")
    status = 0
    for name in args.names or SCRIPTS:
        script = HERE / f"{name}.py"
        if not script.exists():
            print(f"[benchmarks] {name}: {script} missing, skipped")
            continue
        print(f"\n=== {name} ===", flush=True)
        cmd = [sys.executable, str(script), *(["--quick"] if args.quick else [])]
        status |= subprocess.call(cmd)
    return status


if __name__ == "__main__":
    raise SystemExit(main())
