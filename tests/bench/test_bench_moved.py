"""The benchmark suite's former module paths in nfdi.study still import, with a
DeprecationWarning (kept until nfdi 0.2.0)."""

import importlib
import sys

import pytest

import nfdi.study

#: old path → (a name it had, the module that defines it now)
MOVED = {
    "nfdi.study.bench": [("plan", "nfdi.bench.suite"), ("run_bench", "nfdi.bench.runs"),
                         ("step_times", "nfdi.bench.step_times"),
                         ("_cell", "nfdi.bench.suite"), ("TRACE_POINTS", "nfdi.bench.runs")],
    "nfdi.study.tuning": [("choose", "nfdi.bench.tuning"), ("_bar", "nfdi.bench.tuning")],
    "nfdi.study.leaderboard": [("compare", "nfdi.bench.leaderboard")],
    "nfdi.study.bench_report": [("write_outputs", "nfdi.bench.report")],
}


def _fresh_import(name: str, monkeypatch: pytest.MonkeyPatch):
    """Import ``name`` as if for the first time (the warning fires once per process)."""
    monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.delattr(nfdi.study, name.rpartition(".")[2], raising=False)
    return importlib.import_module(name)


@pytest.mark.parametrize("old", sorted(MOVED))
def test_old_path_warns_and_gives_the_new_objects(old, monkeypatch):
    """Importing an old path warns (naming the new one) and its names are the new objects."""
    with pytest.warns(DeprecationWarning, match=rf"{old} is deprecated .*0\.2\.0.*nfdi\.bench"):
        module = _fresh_import(old, monkeypatch)
    for name, home in MOVED[old]:
        assert getattr(module, name) is getattr(importlib.import_module(home), name), name


def test_from_import_of_the_old_bench_module(monkeypatch):
    """``from nfdi.study.bench import …`` (the form scripts use) still works; an unknown name
    is an AttributeError naming the module."""
    with pytest.warns(DeprecationWarning):
        old = _fresh_import("nfdi.study.bench", monkeypatch)
    from nfdi.bench import BenchSpec, plan

    assert old.plan is plan and old.BenchSpec is BenchSpec
    assert set(old.__all__) <= set(dir(importlib.import_module("nfdi.bench")))
    with pytest.raises(AttributeError, match="nfdi.study.bench.*no_such_name"):
        old.no_such_name  # noqa: B018
