"""An in-process meshcat window: records scene commands and renders them as one HTML file.

``meshcat.Visualizer`` normally sends every command over zmq to a server subprocess, which
keeps a scene tree and, on request, writes a static HTML page (``static_html``). A
:class:`RecordingWindow` is the same thing without the server: it keeps a
``meshcat.servers.tree.SceneTree`` in this process, updated exactly as the server updates its
own (``set_object`` / ``set_transform`` / ``set_property`` / ``set_animation`` / ``delete``),
and :meth:`RecordingWindow.html` renders it the way the server's ``get_scene`` does, with the
viewer's JavaScript inlined. No socket, port or subprocess is ever opened.

Two differences from the server's page, both for robustness offline:

- commands are decoded synchronously from base64 (the server uses ``fetch("data:...")``,
  whose promises may resolve in any order), and animations are replayed last, after every
  object they target exists (an optional script runs just before them);
- the page honours ``#t=SECONDS`` in its URL (seek to that time and pause), which makes a
  given instant of the animation linkable and screenshots deterministic.
"""

from __future__ import annotations

import base64
import html as html_lib
from pathlib import Path
from typing import Any

import umsgpack
from meshcat.servers.tree import SceneTree, find_node, walk

from nfdi.errors import ConfigError

__all__ = ["RecordingWindow", "viewer_js"]

_VIEWER_JS = Path(__import__("meshcat").__file__).parent / "viewer" / "dist" / "main.min.js"

#: Commands a recording window keeps (the zmq server's MESHCAT_COMMANDS).
_COMMANDS = ("set_transform", "set_object", "delete", "set_property", "set_animation")


def viewer_js() -> str:
    """The meshcat viewer's JavaScript bundle (``viewer/dist/main.min.js``) as text."""
    try:
        return _VIEWER_JS.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"the meshcat viewer bundle '{_VIEWER_JS}' cannot be read: {exc}"
                          ) from None


class RecordingWindow:
    """A meshcat ``window`` that records commands instead of sending them to a server.

    Use it as ``meshcat.Visualizer(window=RecordingWindow())``. Plain floats in animation
    commands (meshcat's own ``keys`` lists) are packed in single precision by default, which
    halves them; typed arrays are unchanged.

    Args:
        animation_float_precision: ``"single"`` (default) or ``"double"``.
    """

    def __init__(self, *, animation_float_precision: str = "single") -> None:
        if animation_float_precision not in ("single", "double"):
            raise ConfigError(f"animation_float_precision must be 'single' or 'double', got "
                              f"{animation_float_precision!r}")
        self.tree = SceneTree()
        self.web_url = ""
        self._anim_precision = animation_float_precision

    # -- the interface meshcat.Visualizer uses -------------------------------------------------
    def send(self, command: Any) -> None:
        """Record one command (the zmq server's ``handle_zmq`` for scene commands)."""
        data = command.lower()
        cmd = data["type"]
        if cmd not in _COMMANDS:
            raise ConfigError(f"a recording window cannot run '{cmd}'; it records only "
                              + ", ".join(_COMMANDS))
        if cmd == "set_animation":
            blob = umsgpack.packb(data, force_float_precision=self._anim_precision)
        else:
            blob = umsgpack.packb(data)
        path = [p for p in data["path"].split("/") if p]
        if cmd == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = find_node(self.tree, path)
        if cmd == "set_transform":
            node.transform = blob
        elif cmd == "set_object":
            node.object = blob
            node.properties = []
        elif cmd == "set_property":
            node.properties.append(blob)
        else:
            node.animation = blob

    def open(self) -> RecordingWindow:
        """Nothing to open: the scene is only written to a file."""
        return self

    def close(self) -> None:
        """Nothing to close."""

    def get_scene(self) -> str:
        """The static HTML of the scene (what ``Visualizer.static_html()`` returns)."""
        return self.html()

    # -- rendering ----------------------------------------------------------------------------
    def command_blobs(self) -> tuple[list[bytes], list[bytes]]:
        """The recorded msgpack commands in replay order: (scene commands, animations)."""
        scene: list[bytes] = []
        animations: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                scene.append(node.object)
            scene.extend(node.properties)
            if node.transform is not None:
                scene.append(node.transform)
            if node.animation is not None:
                animations.append(node.animation)
        return scene, animations

    def html(self, *, title: str = "MeshCat", caption: str = "", after_scene: str = "") -> str:
        """A self-contained HTML page replaying the recorded scene (viewer JS inlined).

        Args:
            title: the page title (escaped).
            caption: a short plain-text caption shown in the lower left corner (escaped).
            after_scene: JavaScript run after the scene commands and before the animations
                (``viewer`` is the MeshCat.Viewer); must not contain ``</script``.
        """
        if "</script" in after_scene.lower():
            raise ConfigError("after_scene JavaScript must not contain '</script'")
        scene, animations = self.command_blobs()

        def calls(blobs: list[bytes]) -> str:
            return "\n".join(f'cmd("{base64.b64encode(b).decode("ascii")}");' for b in blobs)

        caption_div = (f'<div id="nfdi-caption">{html_lib.escape(caption)}</div>'
                       if caption else "")
        return _PAGE.format(
            title=html_lib.escape(title), viewer_js=viewer_js(), scene=calls(scene),
            after_scene=after_scene, animations=calls(animations), caption=caption_div,
        )


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#nfdi-caption {{ position: absolute; left: 8px; bottom: 8px; padding: 4px 8px;
  font: 13px sans-serif; color: #222; background: rgba(255, 255, 255, 0.75);
  border-radius: 4px; white-space: pre-wrap; max-width: calc(100vw - 32px);
  pointer-events: none; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
{caption}
<script>
{viewer_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
function cmd(b64) {{
  var bin = atob(b64);
  var bytes = new Uint8Array(bin.length);
  for (var i = 0; i < bin.length; i++) {{ bytes[i] = bin.charCodeAt(i); }}
  viewer.handle_command_bytearray(bytes);
}}
{scene}
{after_scene}
{animations}
(function () {{
  var m = /(?:^#|&)t=([0-9.eE+-]+)/.exec(window.location.hash);
  if (m) {{
    viewer.animator.pause();
    viewer.animator.seek(parseFloat(m[1]));
  }}
  window.nfdiReady = true;
}})();
</script>
</body>
</html>
"""
