"""Headless Chromium driven over its DevTools pipe, on virtual time (for test_viz_browser).

One browser per page load, and the screenshots at virtual times counted from the page being
ready (its ``window.nfdiReady``): the page's clock advances only by the budgets asked for, so
what a screenshot shows is set by the test, not by how busy the machine is; a busy machine
only makes it take longer. Every wait has a deadline, and running out of it names the step.

The protocol travels as NUL-terminated JSON messages over file descriptors 3 (to the
browser) and 4 (from it): ``--remote-debugging-pipe``, no port, no third-party client.
"""

from __future__ import annotations

import base64
import io
import json
import os
import select
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np

#: Headless WebGL through SwiftShader at 400 × 300 (a quarter of the pixels of 800 × 600);
#: every network path closed.
FLAGS = (
    "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-quic", "--disable-extensions", "--disable-default-apps",
    "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9",
    "--window-size=400,300", "--hide-scrollbars", "--enable-logging=stderr", "--v=0",
)
#: Virtual time stepped while the page loads (ms): its readiness is known to this precision.
LOAD_STEP_MS = 50


class HeadlessChromium:
    """One headless Chromium process and its page, for ``with`` blocks.

    Args:
        executable: the Chromium binary.
        profile: a fresh user-data directory.
        log: file for the browser's stderr (console messages included).
        deadline: seconds each protocol step may take (page load, budget, screenshot).
    """

    def __init__(self, executable: str, profile: Path, log: Path, deadline: float) -> None:
        to_browser, self._out = os.pipe()
        self._in, from_browser = os.pipe()

        def as_fds_3_and_4() -> None:
            a, b = os.dup(to_browser), os.dup(from_browser)  # a < b, both ≥ 3: no clobbering
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.log = log
        self._log = open(log, "w")
        self.proc = subprocess.Popen(
            [executable, *FLAGS, f"--user-data-dir={profile}", "--remote-debugging-pipe",
             "about:blank"], stdin=subprocess.DEVNULL, stdout=self._log, stderr=self._log,
            preexec_fn=as_fds_3_and_4, pass_fds=(3, 4))
        os.close(to_browser)
        os.close(from_browser)
        self.deadline = deadline
        self._id, self._buffer, self._events = 0, b"", []
        self.session = self._attach()

    def __enter__(self) -> HeadlessChromium:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    # ------------------------------------------------------------------ protocol
    def _message(self, until: float, what: str) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            left = until - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"headless Chromium: {what} took over {self.deadline:.0f} s "
                                   f"(log: {self.log})")
            if select.select([self._in], [], [], left)[0]:
                chunk = os.read(self._in, 1 << 20)
                if not chunk:
                    raise RuntimeError(f"headless Chromium exited during {what} (log: {self.log})")
                self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method: str, *, page: bool = True, **params: Any) -> dict[str, Any]:
        """The result of one protocol command, to the page (else to the browser)."""
        self._id += 1
        message = {"id": self._id, "method": method, "params": params}
        if page:
            message["sessionId"] = self.session
        os.write(self._out, json.dumps(message).encode() + b"\0")
        until = time.monotonic() + self.deadline
        while True:
            reply = self._message(until, method)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"headless Chromium: {method}: {reply['error']}")
                return reply["result"]
            self._events.append(reply)

    def _event(self, method: str) -> None:
        until = time.monotonic() + self.deadline
        while True:
            for i, event in enumerate(self._events):
                if event.get("method") == method:
                    del self._events[i]
                    return
            self._events.append(self._message(until, f"waiting for {method}"))

    def _attach(self) -> str:
        until = time.monotonic() + self.deadline
        while True:
            pages = [t for t in self.send("Target.getTargets", page=False)["targetInfos"]
                     if t["type"] == "page"]
            if pages:
                break
            if time.monotonic() > until:
                raise TimeoutError(f"headless Chromium opened no page (log: {self.log})")
            time.sleep(0.1)
        return self.send("Target.attachToTarget", page=False, targetId=pages[0]["targetId"],
                         flatten=True)["sessionId"]

    # ------------------------------------------------------------------ page
    def advance(self, ms: int) -> None:
        """Let the page's virtual clock run ``ms`` milliseconds, then hold it."""
        self.send("Emulation.setVirtualTimePolicy", policy="pauseIfNetworkFetchesPending",
                  budget=ms)
        self._event("Emulation.virtualTimeBudgetExpired")

    def open(self, url: str) -> None:
        """Load ``url`` with the clock held, stepping it until ``window.nfdiReady``."""
        self.send("Emulation.setVirtualTimePolicy", policy="pause")
        self.send("Page.navigate", url=url)
        while not self.send("Runtime.evaluate", expression="window.nfdiReady === true",
                            returnByValue=True)["result"].get("value"):
            self.advance(LOAD_STEP_MS)

    def screenshot(self) -> np.ndarray:
        """The page as RGB (height, width, 3) ints (the clock runs for the one frame drawn)."""
        from PIL import Image

        self.send("Emulation.setVirtualTimePolicy", policy="advance")
        data = self.send("Page.captureScreenshot", format="png")["data"]
        self.send("Emulation.setVirtualTimePolicy", policy="pause")
        png = Image.open(io.BytesIO(base64.b64decode(data)))
        return np.asarray(png.convert("RGB"), dtype=int)

    def close(self) -> None:
        """Close the browser (killed if it does not exit within the deadline)."""
        try:
            self.send("Browser.close", page=False)
        except (OSError, RuntimeError, TimeoutError):
            pass
        try:
            self.proc.wait(timeout=self.deadline)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._out, self._in):
            os.close(fd)
        self._log.close()
