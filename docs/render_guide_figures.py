"""Render the guides' figures from the guides' own code: run the page, keep what it drew.

    python docs/render_guide_figures.py            # every figure of GUIDE_FIGURES
    python docs/render_guide_figures.py index.md   # one page's

Each page of :data:`GUIDE_FIGURES` runs as tests/docs runs it (``tests/docs/run_guide.py``:
its Python and ``nfdi`` blocks, top to bottom, in a fresh folder); the files its code saved
are copied into ``docs/src/img/`` and recorded with the hash of their inputs
(``docs/figure_inputs.py``), so a figure on a page is what that page's code draws. The
own-arm page takes a few minutes of CPU.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: page → {file its code writes: figure in docs/src/img}
GUIDE_FIGURES = {
    "index.md": {"ur5_dnf_vs_pd.png": "docs/src/img/ur5_dnf_vs_pd.png"},
    "own-arm.md": {"panda_errors.png": "docs/src/img/panda_errors.png"},
}


def render(page: str) -> list[str]:
    """Run ``page``'s code in a fresh folder; copy the figures it wrote; the figures copied."""
    env = {**os.environ, "MPLBACKEND": "Agg",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run([sys.executable, str(ROOT / "tests" / "docs" / "run_guide.py"),
                               str(ROOT / "docs" / "src" / page)], cwd=tmp, env=env,
                              capture_output=True, text=True, check=False)
        if proc.returncode:
            raise SystemExit(f"{page}: its code failed\n{proc.stderr[-4000:]}")
        for written, figure in GUIDE_FIGURES[page].items():
            shutil.copy(Path(tmp) / written, ROOT / figure)
    return list(GUIDE_FIGURES[page].values())


def main(argv: list[str] | None = None) -> int:
    """Render the pages given (default: all), then record their figures' inputs."""
    pages = (argv if argv is not None else sys.argv[1:]) or list(GUIDE_FIGURES)
    unknown = [p for p in pages if p not in GUIDE_FIGURES]
    if unknown:
        raise SystemExit(f"no figures for {unknown}; pages: {', '.join(GUIDE_FIGURES)}")
    spec = importlib.util.spec_from_file_location("figure_inputs",
                                                  ROOT / "docs" / "figure_inputs.py")
    figure_inputs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(figure_inputs)
    for page in pages:
        done = render(page)
        figure_inputs.record({f: figure_inputs.FIGURES[f] for f in done})
        print(f"{page}: rendered and recorded {', '.join(done)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
