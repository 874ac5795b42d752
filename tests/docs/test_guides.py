"""The guides run: each page's code blocks, top to bottom, print what the page shows.

``tests/docs/run_guide.py`` runs a page's Python blocks in one namespace (and its ``nfdi …``
bash blocks) in a fresh directory; a ```` ```text ```` block right after a Python block is
what that block prints, compared line by line (numbers as numbers, ``…`` for what depends on
the machine: see ``guide_blocks.output_mismatch``). Round-off-level numbers (an exactness
2.59e-14, a fit residual 2.2e-16) follow the floor rule, not ``…``: a shown number below
``guide_blocks.ROUND_OFF_FLOOR`` (1e-12) matches any printed number below it, so the page
keeps its numbers and a CPU with other kernels still matches them. Blocks marked
``<!-- not-run: REASON -->`` are skipped; every guide keeps blocks that run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from guide_blocks import blocks, output_mismatch, paired_outputs  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs" / "src"

#: The guides, with the test's timeout in s: ≥ 10× a run at a load of 4–6 on 2 cores
#: (measured: own-arm 142 s, quickstart 60 s, paper 24 s, index 19 s, controller 4 s).
GUIDES = {"index.md": 600, "quickstart.md": 900, "own-arm.md": 1800, "controller.md": 600,
          "paper.md": 600, "deploy.md": 300}


def _run(page: Path, cwd: Path, timeout: float) -> list[dict]:
    env = {**os.environ, "MPLBACKEND": "Agg",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    proc = subprocess.run([sys.executable, str(ROOT / "tests" / "docs" / "run_guide.py"),
                           str(page)], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)
    assert proc.returncode == 0, proc.stderr[-6000:]
    return json.loads(proc.stdout)


@pytest.mark.slow
@pytest.mark.roundoff  # the pages show round-off-level numbers (the floor rule)
@pytest.mark.parametrize("name", sorted(GUIDES))
def test_guide_runs_and_prints_what_it_shows(name: str, tmp_path: Path) -> None:
    """Every runnable block runs; each shown output is what its block printed."""
    page = DOCS / name
    ran = {r["line"]: r["output"] for r in _run(page, tmp_path, GUIDES[name])}
    assert ran, f"{name}: no block ran"
    mismatches = []
    for block, shown in paired_outputs(page):
        if shown is not None:
            diff = output_mismatch(shown.code, ran[block.line])
            if diff:
                mismatches.append(f"{name}:{shown.line}: {diff}")
    assert mismatches == []


def test_every_page_with_code_is_a_tested_guide() -> None:
    """A page with a runnable python block is in GUIDES (so no example goes untested)."""
    pages = {p.name for p in DOCS.glob("*.md")
             if any(b.lang in ("python", "py") and b.skip is None for b in blocks(p))}
    assert pages <= set(GUIDES)


def test_output_matching() -> None:
    """Numbers as numbers, integers exactly, … for anything, a missing line is reported."""
    assert output_mismatch("RMS [rad]: [0.0618 0.0624]", "RMS [rad]: [0.0619 0.0624]") is None
    assert output_mismatch("RMS [rad]: [0.0618 0.0624]", "RMS [rad]: [0.0700 0.0624]")
    assert output_mismatch("61 frames, 8.0 MB", "62 frames, 8.0 MB")
    assert output_mismatch("panda_link7", "panda_link6")
    assert output_mismatch("step: median … µs", "step: median 211 µs") is None
    assert output_mismatch("a\n…\nz", "a\nb\nc\nz") is None
    assert output_mismatch("a\nb", "a") is not None
    assert output_mismatch("a", "a\nb") is not None
    assert output_mismatch("['S', 'h']", "['S', 'outside_box', 'h']") is not None


def test_round_off_floor() -> None:
    """Below the floor (1e-12) any number below it matches; at or above it, the usual rule."""
    shown = "exactness 2.59e-14 (M 7.54e-16, b 2.59e-14), residual 0.0e+00"
    assert output_mismatch(shown, "exactness 2.15e-14 (M 1.1e-17, b 2.15e-14), residual "
                                  "3.3e-16") is None  # another CPU's kernels
    assert output_mismatch(shown, "exactness 2.0e-12 (M 7.54e-16, b 2.59e-14), residual 0")
    assert output_mismatch("exactness 2.59e-12", "exactness 2.15e-12")  # above: 1 %
    assert output_mismatch("0 constant", "1 constant")  # integers stay exact
