"""The Examples sections of nfdi's entry points run as doctests (as python-control does).

Each entry point of :data:`ENTRY_POINTS` must have an Examples section with at least one
``>>>`` example, and every example must print what its docstring shows. The API reference
pages show these same sections (docs/src/api/).
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import io

import pytest

#: (module, dotted attribute) of every entry point whose docstring carries Examples.
ENTRY_POINTS = (
    ("nfdi.robot", "Robot.from_urdf"),
    ("nfdi.fuzzy", "extract_sector_model"),
    ("nfdi.control", "DNFController"),
    ("nfdi.sim", "simulate"),
    ("nfdi.sim", "simulate_many"),
    ("nfdi.viz", "snapshot"),
    ("nfdi.study", "ArmSetup"),
    ("nfdi.study", "run_many"),
)

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _entry(module: str, attr: str):
    obj = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def run_examples(module: str, attr: str) -> tuple[int, int, str]:
    """(examples, failures, report) of the docstring of ``module.attr``."""
    doc = inspect.getdoc(_entry(module, attr)) or ""
    test = doctest.DocTestParser().get_doctest(doc, {}, f"{module}.{attr}", None, 0)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    report = io.StringIO()
    runner.run(test, out=report.write)
    return len(test.examples), runner.failures, report.getvalue()


@pytest.mark.parametrize(("module", "attr"), ENTRY_POINTS, ids=[a for _, a in ENTRY_POINTS])
def test_examples_run(module: str, attr: str, tmp_path, monkeypatch) -> None:
    """The entry point has examples, and each prints what the docstring shows."""
    monkeypatch.chdir(tmp_path)
    examples, failures, report = run_examples(module, attr)
    assert examples > 0, f"{module}.{attr} has no Examples section with >>> lines"
    assert failures == 0, report


def test_a_wrong_example_fails(monkeypatch) -> None:
    """The runner reports a docstring whose shown output is wrong (so the tests can fail)."""
    def fake() -> None:
        """Summary.

        Examples:
            >>> 1 + 1
            3
        """

    monkeypatch.setattr(importlib.import_module("nfdi.control"), "fake_entry", fake,
                        raising=False)
    examples, failures, report = run_examples("nfdi.control", "fake_entry")
    assert (examples, failures) == (1, 1)
    assert "Expected:\n    3\nGot:\n    2" in report
