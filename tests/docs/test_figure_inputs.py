"""The docs' reproduction figures match the hash of their inputs (docs/figure_inputs.py)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture()
def figure_inputs():
    spec = importlib.util.spec_from_file_location("figure_inputs",
                                                  ROOT / "docs" / "figure_inputs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_figures_match_their_inputs(figure_inputs):
    """Each reproduction figure was rendered from the committed data and drawing code."""
    assert figure_inputs.stale() == []


def test_only_a_guide_s_code_blocks_are_its_input(figure_inputs, tmp_path, monkeypatch):
    """``page.md#python``: editing the page's prose keeps the hash, editing its code does not."""
    monkeypatch.setattr(figure_inputs, "ROOT", tmp_path)
    page = tmp_path / "page.md"
    page.write_text("Intro.\n\n```python\nx = 1\n```\n")
    before = figure_inputs.sha256("page.md#python")
    page.write_text("Another intro.\n\n```python\nx = 1\n```\n\n```text\n1\n```\n")
    assert figure_inputs.sha256("page.md#python") == before
    page.write_text("Intro.\n\n```python\nx = 2\n```\n")
    assert figure_inputs.sha256("page.md#python") != before


def test_a_changed_input_or_a_replaced_image_makes_a_figure_stale(figure_inputs, tmp_path,
                                                                  monkeypatch):
    """Editing the style (an input) or the image after recording: stale, naming the cause."""
    monkeypatch.setattr(figure_inputs, "ROOT", tmp_path)
    (tmp_path / "style.py").write_text("COLOR = 'red'\n")
    (tmp_path / "data.json").write_text("{}\n")
    (tmp_path / "fig.png").write_bytes(b"\x89PNG one")
    figures = {"fig.png": (("data.json", "style.py"), "render it")}
    manifest = tmp_path / "figures.json"
    figure_inputs.record(figures, manifest)
    assert figure_inputs.stale(figures, manifest) == []
    (tmp_path / "style.py").write_text("COLOR = 'blue'\n")
    assert figure_inputs.stale(figures, manifest) == [
        "fig.png is stale: style.py changed since it was rendered; run render it"]
    figure_inputs.record(figures, manifest)
    (tmp_path / "fig.png").write_bytes(b"\x89PNG two")
    assert "edited or replaced by hand" in figure_inputs.stale(figures, manifest)[0]
    (tmp_path / "new.png").write_bytes(b"\x89PNG new")
    assert "new.png has no record" in figure_inputs.stale({"new.png": ((), "x")}, manifest)[0]
