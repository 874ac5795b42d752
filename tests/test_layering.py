"""Layering: every module of nfdi imports only its own layer or the layers below.

robot → fuzzy → control → sim → viz → study → bench → deploy → cli; the package root, ``errors``,
``_checks``, ``_archive``, ``budget`` and the URDF reader (``nfdi.robot.urdf``) are layer 0
(docs/src/architecture.md); ``nfdi.urdf`` is an alias of ``nfdi.robot.urdf`` kept for old
imports, so it sits with the robot package. The benchmark suite's former modules in the study
layer (:data:`MOVED`) are deprecated aliases of their new home one layer up: the one upward
import each of them makes is that alias.

Two more upward imports are allowed, by name (:data:`CALL_TIME_UPWARD`): ``Result.plot`` (sim)
calls the figures (viz), importing them inside the method — never at module level, so
``import nfdi.sim`` loads neither ``nfdi.viz`` nor matplotlib (checked below); and
``ArmSetup.deploy`` (study) writes its project with nfdi.deploy, inside the method.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAYERS = {"": 0, "errors": 0, "_checks": 0, "_archive": 0, "budget": 0, "urdf": 1, "robot": 1,
          "fuzzy": 2, "control": 3, "sim": 4, "viz": 5, "study": 6, "bench": 7, "deploy": 8,
          "cli": 9, "__main__": 9}
#: Deprecated aliases (kept until nfdi 0.2.0) → the new modules they may import.
MOVED = {
    "nfdi.study.bench": {"nfdi.bench", "nfdi.bench.suite", "nfdi.bench.runs",
                         "nfdi.bench.step_times"},
    "nfdi.study.tuning": {"nfdi.bench", "nfdi.bench.tuning"},
    "nfdi.study.leaderboard": {"nfdi.bench", "nfdi.bench.leaderboard"},
    "nfdi.study.bench_report": {"nfdi.bench", "nfdi.bench.report"},
}


#: (module, imported module) pairs allowed upward, inside a function only, and why.
CALL_TIME_UPWARD = {
    ("nfdi.sim.result", "nfdi.viz.compare"): "Result.plot() draws the run with nfdi.viz",
    ("nfdi.study.setup", "nfdi.deploy.project"): "ArmSetup.deploy() writes the project with "
                                                 "nfdi.deploy",
}


def _layer(module: str) -> int:
    parts = module.split(".")[1:]
    if len(parts) >= 2 and parts[0] == "robot" and parts[1] == "urdf":
        return 0
    top = parts[0] if parts else ""
    assert top in LAYERS, f"nfdi.{top} has no layer: add it to LAYERS in {__file__}"
    return LAYERS[top]


def _imports(path: Path) -> list[tuple[str, bool]]:
    """(imported nfdi module, whether the import runs at module load) of every import."""
    tree = ast.parse(path.read_text())
    in_function = {id(node) for fn in ast.walk(tree)
                   if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef))
                   for node in ast.walk(fn)}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(a.name, id(node) not in in_function) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.module, id(node) not in in_function))
    return [(m, top) for m, top in found if m == "nfdi" or m.startswith("nfdi.")]


def test_every_module_imports_downward():
    """No module of nfdi imports a layer above its own (function-level imports included)."""
    bad = []
    for path in sorted((ROOT / "nfdi").rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        module = ".".join(parts)
        if module == "nfdi":
            continue  # the root's lazy re-exports (PEP 562) are strings, not imports
        own = _layer(module)
        bad += [f"{module} (layer {own}) imports {m} (layer {_layer(m)})"
                + (" at module level" if top else "")
                for m, top in _imports(path)
                if _layer(m) > own and m not in MOVED.get(module, ())
                and (top or (module, m) not in CALL_TIME_UPWARD)]
    assert bad == []


def test_bench_sits_between_study_and_cli():
    """The benchmark suite is its own layer: above the study layer, below the command line;
    nfdi.deploy (the C++ library's Python side) sits above both, below the command line."""
    assert LAYERS["study"] < LAYERS["bench"] < LAYERS["deploy"] < LAYERS["cli"]
    assert _layer("nfdi.bench.suite") == LAYERS["bench"]
    assert all(_layer(old) == LAYERS["study"] for old in MOVED)


def test_allowed_upward_imports_exist_and_stay_in_functions():
    """Each CALL_TIME_UPWARD entry is a real import inside a function (the list stays short)."""
    for (module, target), why in CALL_TIME_UPWARD.items():
        path = ROOT / Path(*module.split(".")).with_suffix(".py")
        imports = _imports(path)
        assert (target, False) in imports, f"{module} no longer imports {target} ({why})"
        assert (target, True) not in imports, f"{module} imports {target} at module level"


def test_import_nfdi_sim_loads_neither_study_nor_matplotlib():
    """``import nfdi`` and ``import nfdi.sim`` stay light (lazy root, no upward import)."""
    code = ("import sys, nfdi, nfdi.sim\n"
            "print(sorted(m for m in sys.modules if m.startswith(('nfdi.study', 'nfdi.viz', "
            "'matplotlib'))))\n"
            "print(nfdi.ArmSetup.__module__)\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT), "PATH": ""})
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == ["[]", "nfdi.study.setup"]
