"""The API pages link docstrings' theory references to the Theory page (docs/griffe_nfdi.py)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytest.importorskip("griffe")


@pytest.fixture(scope="module")
def griffe_nfdi():
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        spec = importlib.util.spec_from_file_location("griffe_nfdi",
                                                      ROOT / "docs" / "griffe_nfdi.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.path.remove(str(ROOT / "docs"))


def test_theory_reference_becomes_a_link_to_its_heading(griffe_nfdi):
    """"docs/src/theory.md §4" → an autorefs link to theory.md's "## 4." heading anchor."""
    anchors = griffe_nfdi.theory_anchors()
    text = griffe_nfdi.link_references("the law (docs/src/theory.md §3–§6), see", anchors)
    assert text == ('the law (<autoref identifier="3-tracking-metric-and-its-dynamics-58">'
                    "theory.md §3–§6</autoref>), see")
    assert "architecture.md</autoref>" in griffe_nfdi.link_references(
        "layers (docs/src/architecture.md)", anchors)


def test_every_theory_reference_in_the_package_names_a_section(griffe_nfdi):
    """Each "theory.md §N" of nfdi's sources is a section of theory.md (no dead link)."""
    anchors = griffe_nfdi.theory_anchors()
    cited = {m.group(1) for path in (ROOT / "nfdi").rglob("*.py")
             for m in griffe_nfdi.THEORY_RE.finditer(path.read_text(encoding="utf-8"))}
    assert cited and cited <= set(anchors), sorted(cited - set(anchors))
