"""A real browser (headless Chromium, networking off) plays a two-link snapshot.

The work is bounded so that a busy machine only makes the test slower, never fails it: two
page loads (one browser each, over its DevTools pipe: tests/viz/headless_chromium.py), a
400 × 300 window, and screenshots at virtual times counted from the page being ready — the
animation has advanced by exactly the budgets asked for, whatever the load. Each step may
take DEADLINE s (a page load takes 2–8 s at a load of 1–7 on 2 cores).
"""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest
from headless_chromium import HeadlessChromium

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

#: Seconds one browser step (launch, page load, a virtual-time budget, a screenshot) may take:
#: ~40× a page load at a load of 7 on 2 cores.
DEADLINE = 300.0
#: Virtual times of the screenshots after the page is ready (ms): first, then this much later.
FIRST_MS, LATER_MS = 300, 1200
#: At most this many LATER_MS steps while waiting for a playing animation to show a change: on
#: a loaded machine the renderer can skip frames inside a budget, so the frame drawn at the
#: screenshot may still be an early pose; the threshold stays, the wait is bounded.
MOVE_POLLS = 6
MOVED = 0.003  # share of pixels changed that says the arm moved


def _two_screenshots(url: str, tmp_path, tag: str,
                     until_moved: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Screenshots at FIRST_MS and FIRST_MS + LATER_MS of virtual time after ``url`` is ready
    (``until_moved``: the second one after further LATER_MS steps, up to MOVE_POLLS of them,
    until it differs from the first by more than MOVED); no uncaught error in the page's
    console."""
    if CHROMIUM is None:
        pytest.fail("CI is set but no Chromium is installed (apt-get install chromium)")
    profile = tmp_path / f"profile-{tag}"
    profile.mkdir()
    with HeadlessChromium(CHROMIUM, profile, tmp_path / f"{tag}.log", DEADLINE) as browser:
        browser.open(url)
        browser.advance(FIRST_MS)
        first = browser.screenshot()
        for _ in range(MOVE_POLLS if until_moved else 1):
            browser.advance(LATER_MS)
            later = browser.screenshot()
            if _changed(first, later) > MOVED:
                break
    console = [ln for ln in browser.log.read_text().splitlines()
               if "CONSOLE" in ln or "Uncaught" in ln]
    assert not [ln for ln in console if "Uncaught" in ln or "Error:" in ln], "\n".join(console)
    return first, later


def _coloured_pixels(img: np.ndarray) -> int:
    """Pixels of strong colour (the blue and orange links); the background is near-grey."""
    return int(np.count_nonzero(img.max(axis=2) - img.min(axis=2) > 90))


def _changed(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.abs(a - b).max(axis=2) > 30))


def test_snapshot_renders_and_plays_offline(two_link_run, tmp_path):
    """The canvas is drawn, the animation plays on load, and #t= pauses at a given time."""
    info = snapshot(two_link_run, tmp_path / "run.html", fps=15)
    url = (tmp_path / "run.html").as_uri()
    early, late = _two_screenshots(url, tmp_path, "play", until_moved=True)
    # the links cover ~750–1000 of the 120 000 pixels (measured); a blank canvas has none
    assert _coloured_pixels(early) > 300 and _coloured_pixels(late) > 300
    assert _changed(early, late) > MOVED, (
        f"the arm did not move in {MOVE_POLLS * LATER_MS / 1e3:g} s of the animation")

    paused, paused_later = _two_screenshots(f"{url}#t={0.75 * info.duration:.2f}", tmp_path,
                                            "seek")
    assert _coloured_pixels(paused) > 300
    assert _changed(paused, paused_later) < 0.001, "#t= should hold the pose still"
    # against the pose #t=0 holds (both paused: no frame timing), not the playing frame `early`,
    # whose animation time depends on how long the page took to become ready
    start, _ = _two_screenshots(f"{url}#t=0", tmp_path, "seek-start")
    assert _changed(paused, start) > MOVED, "#t= should seek: the pose at 0.75 T is the start's"
