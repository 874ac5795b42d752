"""The sources each versioned law runs, and their committed hashes (tests/data/law_sources.json).

    python tests/law_sources.py            # which laws' sources changed since the file was written
    python tests/law_sources.py --write    # refresh the file: the current hashes and versions

A law is a module with an integer ``LAW_VERSION`` (each controller module, and the simulator's
``nfdi.sim.closed_loop``); a run records the versions of its controller's law and of the
simulator, and a resumed study re-runs a saved run whose versions differ. :data:`LAWS` lists
the source files each law runs; tests/test_law_versions.py fails when one of them changed
against the committed hash while its law's ``LAW_VERSION`` did not, and tells what to bump.

The hash is SHA-256 of the file's text with its line endings made ``\\n`` (a checkout with CRLF
endings hashes the same). It covers the whole text: a change to a docstring or a comment
counts too. That is the simple, safe side — the test cannot tell a comment from a law, so it
makes whoever edits a law's files decide (bump, or refresh only) instead of guessing.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "law_sources.json"
REFRESH = "python tests/law_sources.py --write"

_BASELINE = ["nfdi/control/base.py", "nfdi/control/baselines/_params.py"]
#: the velocity estimate any model-based law can run (docs/src/theory.md §9.9)
_ESTIMATE = ["nfdi/control/velocity_estimate.py", "nfdi/control/own_model.py",
             "nfdi/study/velocity_estimates.py", "nfdi/study/own_models.py"]
#: the latency predictor any model-based law can run (docs/src/theory.md §9.10)
_PREDICTOR = ["nfdi/control/latency_predictor.py", "nfdi/control/own_model.py",
              "nfdi/study/predictors.py", "nfdi/study/own_models.py"]
#: law module → the source files (globs, from the repository root) its runs execute.
LAWS: dict[str, list[str]] = {
    # the DNF: its modules, the nominal model's fast dynamics its premises evaluate, the
    # sector model and rule base it blends (nfdi/fuzzy), its gains, the gain rule and the
    # velocity estimate it runs when told its encoder differences velocity and the latency
    # predictor it runs when told its latency
    "nfdi.control.dnf": ["nfdi/control/dnf.py", "nfdi/control/dnf_layout.py",
                         "nfdi/control/dnf_realign.py",
                         "nfdi/control/dnf_checks.py", "nfdi/control/dnf_diagnostics.py",
                         "nfdi/control/dnf_record.py",
                         "nfdi/control/gains.py", "nfdi/fuzzy/*.py", "nfdi/robot/fast.py",
                         "nfdi/study/gain_rule.py", *_ESTIMATE, *_PREDICTOR],
    "nfdi.control.baselines.dnn": ["nfdi/control/baselines/dnn.py",
                                   "nfdi/control/baselines/_rbf.py", *_BASELINE],
    "nfdi.control.baselines.computed_torque": ["nfdi/control/baselines/computed_torque.py",
                                               *_BASELINE, *_ESTIMATE, *_PREDICTOR],
    "nfdi.control.baselines.pd": ["nfdi/control/baselines/pd.py", *_BASELINE, *_ESTIMATE,
                                  *_PREDICTOR],
    "nfdi.control.baselines.slotine_li": ["nfdi/control/baselines/slotine_li.py", *_BASELINE,
                                          *_ESTIMATE, *_PREDICTOR],
    # the practitioners' baselines (docs/src/theory.md §9.12)
    "nfdi.control.baselines.integral": ["nfdi/control/baselines/integral.py", *_BASELINE,
                                        *_ESTIMATE, *_PREDICTOR],
    "nfdi.control.baselines.disturbance_observer": [
        "nfdi/control/baselines/disturbance_observer.py",
        "nfdi/control/baselines/computed_torque.py", *_BASELINE, *_ESTIMATE, *_PREDICTOR],
    "nfdi.control.baselines.time_delay": ["nfdi/control/baselines/time_delay.py", *_BASELINE],
    "nfdi.control.baselines.sliding_mode": ["nfdi/control/baselines/sliding_mode.py",
                                            *_BASELINE, *_ESTIMATE, *_PREDICTOR],
    # the simulator: the loop, its record, the plants, the scenario and its reference
    "nfdi.sim.closed_loop": ["nfdi/sim/closed_loop.py", "nfdi/sim/recording.py",
                             "nfdi/sim/sparse_recording.py", "nfdi/sim/schedule.py",
                             "nfdi/sim/divergence.py", "nfdi/sim/plant.py",
                             "nfdi/sim/plant_spec.py", "nfdi/sim/pinocchio_plant.py",
                             "nfdi/sim/mujoco_plant.py", "nfdi/sim/friction.py",
                             "nfdi/sim/scenario.py", "nfdi/sim/reference.py",
                             "nfdi/sim/streaming.py", "nfdi/sim/soft_start.py",
                             "nfdi/sim/sensor.py"],
}


def source_hash(path: Path) -> str:
    """SHA-256 of a source file's text, line endings normalized to ``\\n``."""
    text = path.read_bytes().decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def sources(law: str) -> dict[str, str]:
    """{relative path: hash} of the files of ``law`` (globs expanded, sorted)."""
    paths = sorted({p for pattern in LAWS[law] for p in ROOT.glob(pattern)})
    missing = [pattern for pattern in LAWS[law] if not any(ROOT.glob(pattern))]
    if missing:
        raise FileNotFoundError(f"LAWS[{law!r}] in {__file__} names no file: {missing}")
    return {p.relative_to(ROOT).as_posix(): source_hash(p) for p in paths}


def law_version(law: str) -> int:
    """The ``LAW_VERSION`` the module ``law`` defines now."""
    return importlib.import_module(law).LAW_VERSION


def current() -> dict[str, dict]:
    """{law: {"version": LAW_VERSION, "sources": {path: hash}}} of the working tree."""
    return {law: {"version": law_version(law), "sources": sources(law)} for law in LAWS}


def committed() -> dict[str, dict]:
    """The same, as tests/data/law_sources.json holds it."""
    return json.loads(DATA.read_text(encoding="utf-8"))["laws"]


def problems(now: dict[str, dict], saved: dict[str, dict]) -> list[str]:
    """What is out of date, one message per law, each saying exactly what to do."""
    out = []
    for law in sorted(set(now) | set(saved)):
        if law not in saved or law not in now:
            out.append(f"{law}: not in both {__file__}'s LAWS and {DATA.name}: refresh the "
                       f"file: {REFRESH}")
            continue
        new, old = now[law], saved[law]
        changed = sorted(p for p in set(new["sources"]) | set(old["sources"])
                         if new["sources"].get(p) != old["sources"].get(p))
        if changed and new["version"] == old["version"]:
            out.append(
                f"{law}: {', '.join(changed)} changed since {DATA.name} was written, but "
                f"{law}.LAW_VERSION is still {new['version']}. If the change can alter a run "
                f"of this law (an equation, a default, the numerics, what it records), set "
                f"LAW_VERSION = {new['version'] + 1} in {law} (saved runs of it are then "
                f"re-run on resume); if it cannot (a docstring, a comment, a rename), leave it. "
                f"Either way, then refresh the hashes: {REFRESH}")
        elif changed or new["version"] != old["version"]:
            also = f"; {', '.join(changed)} changed" if changed else ""
            out.append(f"{law}: LAW_VERSION is {new['version']} (the file says "
                       f"{old['version']}){also}: refresh the hashes: {REFRESH}")
    return out


def write() -> None:
    """Write tests/data/law_sources.json from the working tree."""
    doc = {"about": f"Hashes of the sources each law runs (tests/law_sources.py); refresh: "
                    f"{REFRESH}", "laws": current()}
    DATA.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    """Report the laws whose sources changed, or (--write) refresh the hash file."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help=f"refresh {DATA.name}")
    args = parser.parse_args(argv)
    if args.write:
        write()
        print(f"wrote {DATA.relative_to(ROOT)}")
        return 0
    found = problems(current(), committed())
    print("\n".join(found) if found else f"{DATA.name} is up to date")
    return 1 if found else 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main())
