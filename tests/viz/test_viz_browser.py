"""A real browser (headless Chromium, networking off) plays a two-link snapshot."""

from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

from nfdi.viz.meshcat_html import snapshot


def _find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


CHROMIUM = _find_chromium()

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(CHROMIUM is None and not os.environ.get("CI"),
                       reason="headless Chromium not found (apt-get install chromium); "
                       "under CI (env CI set) this test fails instead of skipping"),
]

#: Headless WebGL through SwiftShader; every network path closed.
FLAGS = (
    "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-quic", "--disable-extensions", "--disable-default-apps",
    "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9",
    "--window-size=800,600", "--hide-scrollbars", "--enable-logging=stderr", "--v=0",
)


def _screenshot(url: str, out, budget_ms: int, profile) -> np.ndarray:
    from PIL import Image

    if CHROMIUM is None:
        pytest.fail("CI is set but no Chromium is installed (apt-get install chromium)")
    profile.mkdir()
    cmd = [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}",
           f"--screenshot={out}", url]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=180, check=False)
    assert out.exists(), f"chromium wrote no screenshot (exit {proc.returncode}):\n{proc.stderr}"
    console = [ln for ln in proc.stderr.splitlines() if "CONSOLE" in ln or "Uncaught" in ln]
    assert not [ln for ln in console if "Uncaught" in ln or "Error:" in ln], "\n".join(console)
    return np.asarray(Image.open(out).convert("RGB"), dtype=int)


def _coloured_pixels(img: np.ndarray) -> int:
    """Pixels of strong colour (the blue and orange links); the background is near-grey."""
    return int(np.count_nonzero(img.max(axis=2) - img.min(axis=2) > 90))


def _changed(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.abs(a - b).max(axis=2) > 30))


def test_snapshot_renders_and_plays_offline(two_link_run, tmp_path):
    """The canvas is drawn, the animation plays on load, and #t= pauses at a given time."""
    info = snapshot(two_link_run, tmp_path / "run.html", fps=30)
    url = (tmp_path / "run.html").as_uri()
    early = _screenshot(url, tmp_path / "early.png", 500, tmp_path / "p1")
    late = _screenshot(url, tmp_path / "late.png", 2500, tmp_path / "p2")
    assert _coloured_pixels(early) > 1500 and _coloured_pixels(late) > 1500
    assert _changed(early, late) > 0.003, "the arm did not move between 0.5 s and 2.5 s"

    seek = f"{url}#t={0.75 * info.duration:.2f}"
    paused = _screenshot(seek, tmp_path / "paused.png", 500, tmp_path / "p3")
    paused_later = _screenshot(seek, tmp_path / "paused2.png", 2500, tmp_path / "p4")
    assert _coloured_pixels(paused) > 1500
    assert _changed(paused, paused_later) < 0.001, "#t= should hold the pose still"
    assert _changed(paused, early) > 0.003
