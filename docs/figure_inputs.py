"""The docs' rendered figures against what they were drawn from: a hash of their inputs.

    python docs/figure_inputs.py            # exit 1 if a committed figure is stale
    python docs/figure_inputs.py --record   # record the current inputs (after re-rendering)

A figure cannot be compared with a fresh render byte for byte (a closed loop amplifies the
CPU's round-off; fonts and matplotlib versions move pixels), so each figure of
:data:`FIGURES` is recorded in :data:`MANIFEST` with the SHA-256 of every input it was drawn
from — the data it shows (or the guide's code that runs it) and the code that draws it — and
of the image itself. The check
recomputes them: a changed input (new data, a changed figure style, layout or title) or an
image replaced by hand makes the figure stale, and the message names the input and the
command that re-renders it: ``docs/build_results.py --collect`` (the reproduction figures)
or ``docs/render_guide_figures.py`` (the guides' figures); both record what they render.
``docs/build_results.py --check`` (run by tests/docs) includes this check.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = ROOT / "docs" / "data" / "figures.json"
#: The code that draws the figures (their layout, style, titles and labels).
DRAWING_CODE = ("nfdi/viz/plots.py", "nfdi/viz/style.py", "nfdi/viz/runs.py")
REPRODUCE_COMMAND = "python docs/build_results.py --collect"
GUIDES_COMMAND = "python docs/render_guide_figures.py"
#: figure (relative to the repository) → (the inputs it is drawn from, the command that
#: renders it). ``page.md#python`` is the page's Python code blocks alone (not its prose).
FIGURES: dict[str, tuple[tuple[str, ...], str]] = {
    **{f"docs/src/img/reproduce/{stem}.png": (
        ("docs/data/reproduce.json", *DRAWING_CODE, "nfdi/cli/reproduce.py"), REPRODUCE_COMMAND)
       for stem in ("fig1_exp1_first40", "fig2_exp1_last10", "fig3_exp2_first40",
                    "fig4_exp2_last10")},
    "docs/src/img/ur5_dnf_vs_pd.png": (("docs/src/index.md#python", *DRAWING_CODE),
                                       GUIDES_COMMAND),
    "docs/src/img/panda_errors.png": (("docs/src/own-arm.md#python", *DRAWING_CODE),
                                      GUIDES_COMMAND),
}
_PYTHON_BLOCK = re.compile(r"^```python[^\n]*\n(.*?)^```", re.DOTALL | re.MULTILINE)


def sha256(name: str) -> str:
    """SHA-256 of an input or a figure (a path relative to the repository; ``page.md#python``
    its Python blocks); text with ``\\r\\n`` line ends (a Windows checkout) as ``\\n``."""
    path, _, part = name.partition("#")
    data = (ROOT / path).read_bytes()
    if not path.endswith(".png"):
        data = data.replace(b"\r\n", b"\n")
    if part == "python":
        data = "".join(_PYTHON_BLOCK.findall(data.decode("utf-8"))).encode("utf-8")
    return hashlib.sha256(data).hexdigest()


def current(figures: dict[str, tuple[tuple[str, ...], str]] | None = None
            ) -> dict[str, dict]:
    """{figure: {"sha256": image hash, "inputs": {input: hash}, "command": …}}, as they are."""
    out = {}
    for figure, (inputs, command) in (figures or FIGURES).items():
        out[figure] = {"sha256": sha256(figure), "command": command,
                       "inputs": {name: sha256(name) for name in inputs}}
    return out


def record(figures: dict[str, tuple[tuple[str, ...], str]] | None = None,
           manifest: Path = MANIFEST) -> None:
    """Record the given figures (default: all) as they are now, right after rendering them;
    the manifest's other entries are kept."""
    import matplotlib

    old = json.loads(manifest.read_text(encoding="utf-8")) if manifest.is_file() else {}
    entries = {**old.get("figures", {}), **current(figures)}
    manifest.parent.mkdir(parents=True, exist_ok=True)
    manifest.write_text(json.dumps({"matplotlib": matplotlib.__version__,
                                    "figures": dict(sorted(entries.items()))}, indent=1)
                        + "\n", encoding="utf-8")


def stale(figures: dict[str, tuple[tuple[str, ...], str]] | None = None,
          manifest: Path = MANIFEST) -> list[str]:
    """One line per stale figure: what changed since it was rendered and the command that
    renders it again (empty: all fresh)."""
    figures = figures or FIGURES
    recorded = (json.loads(manifest.read_text(encoding="utf-8"))["figures"]
                if manifest.is_file() else {})
    problems = []
    for figure, now in current(figures).items():
        then = recorded.get(figure)
        fix = f"; run {now['command']}"
        if then is None:
            problems.append(f"{figure} has no record in {manifest.name}{fix}")
            continue
        changed = [name for name, digest in now["inputs"].items()
                   if then["inputs"].get(name) != digest]
        if changed:
            problems.append(f"{figure} is stale: {', '.join(changed)} changed since it was "
                            f"rendered{fix}")
        elif then["sha256"] != now["sha256"]:
            problems.append(f"{figure} is not the image rendered from its inputs (edited or "
                            f"replaced by hand){fix}")
    return problems


def main(argv: list[str] | None = None) -> int:
    """Check (default) or record (--record) the figures' inputs."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--record", action="store_true",
                        help="record the current inputs and images as rendered")
    args = parser.parse_args(argv)
    if args.record:
        record()
        print(f"recorded {len(FIGURES)} figures in {MANIFEST.relative_to(ROOT)}")
        return 0
    problems = stale()
    for line in problems:
        print(line)
    if not problems:
        print(f"{len(FIGURES)} figures match their inputs")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
