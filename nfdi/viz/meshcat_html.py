"""Offline 3-D snapshots: one self-contained HTML file replaying a run in meshcat's viewer.

``snapshot(result, "run.html")`` records, in this process (no meshcat server, zmq or port;
see :mod:`nfdi.viz.recorder`), a scene of

- the arm, animated over the run (joint transforms ``oMi`` at ``fps`` frames per second,
  linearly interpolated between the Result's samples; a ``meshcat.animation.Animation``, its
  tracks stored as binary arrays (:class:`PackedTrack`), that plays on load and loops),
- the desired pose ``q_d(t)`` as a translucent green ghost arm (``ghost=True``) sharing the
  arm's geometry (cloned in the browser, see :mod:`nfdi.viz.arm_scene`),
- the end-effector paths, actual (orange) and desired (green) (``traces=True``), drawn as
  tubes (:mod:`nfdi.viz.traces`),
- a live readout of the animation's time t (upper left) and, with ``error_bars=True``, one bar
  per joint of |e_l(t)| = |q_l − q_d,l| on a log scale (10⁻⁵ … 1 rad) with its value,
- a camera looking at the bounding box of everything the arm sweeps (perpendicular to the
  plane of motion for planar arms),

and writes it with meshcat's viewer JavaScript inlined: the file opens from disk in any
browser with networking off and contains no external URL. Frames are thinned (the frame rate
lowered) until the file fits ``max_bytes``; the returned :class:`Snapshot` reports the file's
size, frame count and frame rate. Append ``#t=12.5`` to the file's URL to open it paused at
12.5 s.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import meshcat
import meshcat.geometry as mg
import numpy as np
import umsgpack
from meshcat.animation import Animation, AnimationClip, AnimationTrack

from nfdi.errors import ConfigError, ModelMismatchError, NfdiWarning, ShapeError
from nfdi.viz.arm_scene import (
    ArmNodes,
    GhostStyle,
    ghost_arm,
    ghost_script,
    joint_placements,
    load_arm,
)
from nfdi.viz.framing import camera_pose, grid_step, ground_grid, set_camera, world_points
from nfdi.viz.meshes import confine_source
from nfdi.viz.recorder import RecordingWindow
from nfdi.viz.traces import ee_path, tube, tube_radius

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot
    from nfdi.sim.result import Result

__all__ = [
    "DEFAULT_MAX_BYTES",
    "PackedTrack",
    "Snapshot",
    "robot_from_result",
    "snapshot",
    "snapshot_html",
]

#: Default size budget of a snapshot file (bytes).
DEFAULT_MAX_BYTES = 20_000_000

_ACTUAL_TRACE = 0xE67E22
_DESIRED_TRACE = 0x22BB55
_EXT_FLOAT32 = 0x17  # msgpack extension code of Float32Array in meshcat's viewer


@dataclass(frozen=True)
class Snapshot:
    """What :func:`snapshot` wrote.

    Attributes:
        path: the HTML file.
        bytes: its size in bytes.
        frames: number of animation frames (1 for a still pose).
        fps: frames per second of the animation (after thinning to the size budget).
        duration: seconds of the run the animation covers.
    """

    path: Path
    bytes: int
    frames: int
    fps: float
    duration: float


def robot_from_result(result: Result, *, package_dirs: Sequence[str | Path] = ()) -> Robot:
    """Rebuild the robot of a Result from the source stored in ``result.meta``.

    Mesh roots never come from the file: shipped and example-robot-data robots are rebuilt
    by name (meshes from their installed folders); a URDF source gets ``package_dirs`` as its
    only roots (:func:`nfdi.viz.meshes.confine_source`), and its visuals with meshes elsewhere
    are left out, with one warning.

    Args:
        result: a Result (``meta`` holding the robot's source).
        package_dirs: directories the caller trusts to read a URDF robot's meshes from.

    Raises:
        ConfigError: the Result carries no robot source.
    """
    from nfdi.robot import Robot

    meta = getattr(result, "meta", None) or {}
    src = meta.get("plant")  # the plant's Robot.source, as nfdi.sim.simulate records it
    if not (isinstance(src, dict) and "kind" in src):
        raise ConfigError("the result's meta holds no robot source (meta['plant']); pass "
                          "robot=... explicitly")
    if src["kind"] in ("urdf", "urdf_string"):
        src, dropped = confine_source(src, package_dirs)
        if dropped:
            _warn_dropped(src.get("name", "?"), dropped)
    return Robot.from_source(src)


def _warn_dropped(name: str, dropped: list[str]) -> None:
    shown = ", ".join(f"'{m}'" for m in dropped[:3]) + (" …" if len(dropped) > 3 else "")
    warnings.warn(
        f"robot '{name}' is drawn without {len(dropped)} mesh(es) ({shown}): a saved Result "
        "does not choose the folders meshes are read from; name them with "
        "package_dirs=[...] (nfdi snapshot --package-dir DIR) or pass the robot "
        "(robot=..., nfdi snapshot --robot URDF)",
        NfdiWarning, stacklevel=3,
    )


def _is_result(obj: Any) -> bool:
    return hasattr(obj, "t") and hasattr(obj, "q")


def _frames(result: Any, n: int, fps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Frame times (F,), q (F, n) and q_d (F, n) or None, interpolated from the Result."""
    t = np.asarray(result.t, dtype=float).ravel()
    q = np.asarray(result.q, dtype=float)
    if q.ndim != 2 or q.shape != (t.size, n):
        raise ShapeError(f"result.q has shape {q.shape}; expected ({t.size}, {n}) for "
                         f"{t.size} samples of result.t and a robot with n = {n} joints")
    if t.size < 1 or not np.all(np.isfinite(q)):
        raise ConfigError("result.q is empty or not finite; nothing to render")
    qd = getattr(result, "q_d", None)
    if qd is not None:
        qd = np.asarray(qd, dtype=float)
        if qd.shape != q.shape:
            raise ShapeError(f"result.q_d has shape {qd.shape}; expected {q.shape} like result.q")
    duration = float(t[-1] - t[0]) if t.size > 1 else 0.0
    count = math.floor(duration * fps + 1e-9) + 1
    times = t[0] + np.arange(count) / fps

    def interp(x: np.ndarray) -> np.ndarray:
        if t.size == 1:
            return np.repeat(x, count, axis=0)
        return np.stack([np.interp(times, t, x[:, j]) for j in range(n)], axis=1)

    return times, interp(q), (interp(qd) if qd is not None else None)


def _build_scene(robot: Any, q_frames: np.ndarray, qd_frames: np.ndarray | None,
                 q_trace: np.ndarray | None, qd_trace: np.ndarray | None,
                 *, ghost: bool) -> tuple[RecordingWindow, meshcat.Visualizer, ArmNodes,
                                          ArmNodes | None, np.ndarray, np.ndarray | None, str,
                                          float]:
    """The scene; the last item is the ground grid's spacing (m), for the caption.

    meshcat's own world axes and 20 m grid are hidden: the caption names everything drawn.
    """
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    vis["/Background"].set_property("top_color", [0.97, 0.97, 0.98])
    vis["/Background"].set_property("bottom_color", [0.72, 0.78, 0.86])
    vis["/Axes"].set_property("visible", False)
    vis["/Grid"].set_property("visible", False)
    arm = load_arm(vis["nfdi/robot"], robot)
    ghost_nodes, script = None, ""
    if ghost and qd_frames is not None:
        ghost_nodes, pairs = ghost_arm(vis["nfdi/desired"], arm)
        script = ghost_script(pairs, GhostStyle())
    oMi = joint_placements(robot, q_frames)
    oMi_d = joint_placements(robot, qd_frames) if ghost_nodes is not None else None
    for j, path in enumerate(arm.joints):
        vis[path].set_transform(oMi[0, j])
    if ghost_nodes is not None:
        for j, path in enumerate(ghost_nodes.joints):
            vis[path].set_transform(oMi_d[0, j])
    sample = np.unique(np.linspace(0, len(q_frames) - 1, min(len(q_frames), 60)).astype(int))
    pts = [world_points(arm, oMi[sample])]
    if oMi_d is not None:
        pts.append(world_points(arm, oMi_d[sample]))
    paths = {key: ee_path(robot, qs) for key, qs in (("actual", q_trace),
                                                      ("desired", qd_trace)) if qs is not None}
    allpts = np.concatenate(pts + [p.T.astype(float) for p in paths.values()])
    radius = tube_radius(allpts)
    for key, path in paths.items():
        mesh = (tube(path, radius, _ACTUAL_TRACE) if key == "actual" else
                tube(path, 2.0 * radius, _DESIRED_TRACE, opacity=0.22))
        if mesh is not None:
            vis[f"nfdi/traces/{key}"].set_object(mesh)
    vis["nfdi/ground"].set_object(mg.LineSegments(mg.PointsGeometry(ground_grid(allpts)),
                                                  mg.LineBasicMaterial(color=0x8A8F99)))
    set_camera(vis, *camera_pose(allpts))
    return window, vis, arm, ghost_nodes, oMi, oMi_d, script, grid_step(allpts)


class PackedTrack(AnimationTrack):
    """A meshcat AnimationTrack lowered as three.js ``times``/``values`` Float32Arrays.

    three.js' ``KeyframeTrack`` JSON accepts flat ``times`` and ``values`` in place of the
    ``keys`` list meshcat writes; as msgpack typed arrays they take 4 bytes a number and pack
    instantly (meshcat's ``keys`` take ~10 bytes a number through pure-Python msgpack).
    """

    def lower(self) -> dict[str, Any]:
        """The track's three.js JSON with binary arrays."""
        return {
            "name": "." + self.name,
            "type": self.jstype,
            "times": umsgpack.Ext(_EXT_FLOAT32, np.asarray(self.frames, np.float32).tobytes()),
            "values": umsgpack.Ext(_EXT_FLOAT32, np.asarray(self.values, np.float32).tobytes()),
        }


def _animation(vis: meshcat.Visualizer, fps: float, nodes: list[tuple[ArmNodes, np.ndarray]]
               ) -> Animation:
    """A meshcat Animation with one clip per joint node: keyframe f holds oMi at frame f.

    Positions and three.js (x, y, z, w) quaternions are computed for all frames at once and
    stored as :class:`PackedTrack` s.
    """
    from scipy.spatial.transform import Rotation

    anim = Animation(default_framerate=fps)
    for arm, oMi in nodes:
        frames = np.arange(oMi.shape[0], dtype=np.float32)
        for j, path in enumerate(arm.joints):
            T = oMi[:, j]
            quat = Rotation.from_matrix(T[:, :3, :3]).as_quat()  # (x, y, z, w), like three.js
            clip = AnimationClip(fps=fps)
            clip.tracks["position"] = PackedTrack("position", "vector3", frames,
                                                  T[:, :3, 3].ravel())
            clip.tracks["quaternion"] = PackedTrack("quaternion", "quaternion", frames,
                                                    quat.ravel())
            anim.clips[vis[path].path] = clip
    return anim


def snapshot_html(
    result_or_robot: Result | Robot,
    *,
    robot: Robot | None = None,
    q: np.ndarray | None = None,
    fps: float = 30.0,
    ghost: bool = True,
    traces: bool = True,
    max_bytes: int = DEFAULT_MAX_BYTES,
    loop: bool = True,
    title: str | None = None,
    error_bars: bool = False,
) -> tuple[str, int, float, float]:
    """The snapshot page as text; see :func:`snapshot`. Returns (html, frames, fps, duration)."""
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise ConfigError(f"fps must be a positive number of frames per second, got {fps!r}")
    if not (isinstance(max_bytes, (int, float)) and max_bytes > 0):
        raise ConfigError(f"max_bytes must be a positive size in bytes, got {max_bytes!r}")
    if _is_result(result_or_robot):
        result = result_or_robot
        robot = robot if robot is not None else robot_from_result(result)
    else:
        result = None
        robot = robot if robot is not None else result_or_robot
        if not hasattr(robot, "visual_geometry"):
            raise ConfigError("snapshot() needs a Result (with t, q, q_d, meta) or a Robot; got "
                              f"{type(result_or_robot).__name__}")
    n = robot.model.nq
    if result is not None:
        if np.asarray(result.q).shape[-1:] != (n,):
            raise ModelMismatchError(
                f"result.q has {np.asarray(result.q).shape[-1]} joints; robot '{robot.name}' "
                f"has {n}")
        times, q_frames, qd_frames = _frames(result, n, float(fps))
        q_trace = np.asarray(result.q, dtype=float) if traces else None
        qd_raw = getattr(result, "q_d", None)
        qd_trace = np.asarray(qd_raw, dtype=float) if traces and qd_raw is not None else None
        duration = float(times[-1] - times[0]) if len(times) > 1 else 0.0
    else:
        pose = np.zeros(n) if q is None else np.asarray(q, dtype=float).reshape(-1)
        if pose.shape != (n,):
            raise ShapeError(f"q has shape {np.asarray(q).shape}; expected ({n},) for robot "
                             f"'{robot.name}'")
        q_frames, qd_frames, q_trace, qd_trace, duration = pose[None], None, None, None, 0.0
    window, vis, arm, ghost_nodes, oMi, oMi_d, script, step = _build_scene(
        robot, q_frames, qd_frames, q_trace, qd_trace, ghost=ghost)
    name = title or f"nfdi — {robot.name}"
    caption = f"{name}   run length {duration:.1f} s"
    if ghost and qd_frames is not None:
        caption += "   solid: actual; green ghost and outline: desired"
    if q_trace is not None:
        caption += "   tubes: end-effector path (orange actual inside a green sleeve: desired)"
    caption += f"   ground grid: {step:g} m"
    if result is not None and len(q_frames) > 1:
        script += "\n" + overlay_script(result, list(robot.joint_names), error_bars=error_bars)
    static = window.html(title=name, caption=caption, after_scene=script)
    static_bytes = len(static.encode("utf-8"))
    frames = len(q_frames)
    if frames == 1:
        if static_bytes > max_bytes:
            raise ConfigError(f"the scene alone is {static_bytes} bytes, over max_bytes = "
                              f"{int(max_bytes)}; raise max_bytes")
        return static, 1, float(fps), duration

    def page_with(rate: float, nodes: list[tuple[ArmNodes, np.ndarray]]) -> str:
        vis.set_animation(_animation(vis, rate, nodes), play=True,
                          repetitions=math.inf if loop else 1)
        return window.html(title=name, caption=caption, after_scene=script)

    def fitting_rate(per_frame: float) -> float:
        fit = int((max_bytes - static_bytes) / per_frame * 0.97)
        return (fit - 1) / duration if fit >= 2 else 0.5 / max(duration, 1e-9)

    rate = float(fps)
    nodes = [(arm, oMi)] + ([(ghost_nodes, oMi_d)] if ghost_nodes is not None else [])
    probe = 120
    if frames > 2 * probe:  # long run: price a frame on a short prefix before building all
        short = page_with(rate, [(a, T[:probe]) for a, T in nodes])
        per_frame = (len(short.encode("utf-8")) - static_bytes) / probe
        if static_bytes + per_frame * frames > max_bytes:
            rate = min(rate, fitting_rate(per_frame))  # (fitting_rate keeps a 3 % margin)
    size = static_bytes
    for _ in range(8):
        if rate != fps:
            _, q_frames, qd_frames = _frames(result, n, rate)
            oMi = joint_placements(robot, q_frames)
            oMi_d = joint_placements(robot, qd_frames) if ghost_nodes is not None else None
            nodes = [(arm, oMi)] + ([(ghost_nodes, oMi_d)] if ghost_nodes is not None else [])
        count = len(q_frames)
        if count < 2:
            raise ConfigError(
                f"a {duration:.1f} s animation does not fit max_bytes = {int(max_bytes)}: the "
                f"scene alone is {static_bytes} bytes; raise max_bytes or pass traces=False")
        page = page_with(rate, nodes)
        size = len(page.encode("utf-8"))
        if size <= max_bytes:
            return page, count, rate, duration
        rate = min(rate * 0.99, fitting_rate((size - static_bytes) / count))
    raise ConfigError(f"cannot fit the animation into max_bytes = {int(max_bytes)} "
                      f"(last try {size} bytes)")


def overlay_script(result: Any, joint_names: list[str], *, error_bars: bool = False,
                   max_samples: int = 2000) -> str:
    """JavaScript of the live overlay: the animation's time and optional per-joint |e| bars.

    The errors e = q − q_d are taken from the Result at ≤ ``max_samples`` evenly strided
    control instants (4 significant digits) and looked up by the animation's clock.
    """
    t = np.asarray(result.t, dtype=float)
    stride = max(1, math.ceil(len(t) / max_samples))
    samples: list[list[float]] = []
    dt = float(t[stride] - t[0]) if len(t) > stride else 1.0
    if error_bars:
        e = np.abs(np.asarray(result.q, dtype=float) - np.asarray(result.q_d, dtype=float))
        samples = [[float(f"{v:.4g}") for v in row] for row in e[::stride]]
    data = json.dumps({"t0": float(t[0]), "dt": dt, "e": samples, "names": joint_names})
    return _OVERLAY_JS.replace("__DATA__", data)


_OVERLAY_JS = """(function (d) {
  var box = document.createElement("div");
  box.id = "nfdi-overlay";
  box.style.cssText = "position:absolute;left:8px;top:8px;padding:4px 8px;font:13px monospace;"
    + "color:#222;background:rgba(255,255,255,0.8);border-radius:4px;pointer-events:none;";
  document.body.appendChild(box);
  function row(name, err) {
    var frac = Math.max(0, Math.min(1, (Math.log10(Math.max(err, 1e-12)) + 5) / 5));
    return "<div>" + name + " <span style='display:inline-block;width:120px;height:8px;"
      + "background:#ddd;vertical-align:middle'><span style='display:block;height:8px;width:"
      + (120 * frac).toFixed(0) + "px;background:#E67E22'></span></span> |e| = "
      + err.toExponential(2) + " rad</div>";
  }
  function update() {
    var acts = viewer.animator && viewer.animator.actions;
    if (!acts || !acts.length) { return; }
    var t = d.t0 + acts[0].time;
    var html = "t = " + t.toFixed(2) + " s";
    if (d.e.length) {
      var k = Math.max(0, Math.min(d.e.length - 1, Math.round((t - d.t0) / d.dt)));
      html += "<div style='font-size:11px;margin-top:2px'>tracking error (log scale "
        + "1e-5 … 1 rad)</div>";
      for (var j = 0; j < d.e[k].length; j++) { html += row(d.names[j] || ("q" + (j + 1)),
                                                            d.e[k][j]); }
    }
    box.innerHTML = html;
    window.nfdiTime = t;
  }
  setInterval(update, 100);
})(__DATA__);"""


def snapshot(
    result_or_robot: Result | Robot,
    path: str | Path,
    *,
    robot: Robot | None = None,
    q: np.ndarray | None = None,
    fps: float = 30.0,
    ghost: bool = True,
    traces: bool = True,
    max_bytes: int = DEFAULT_MAX_BYTES,
    loop: bool = True,
    title: str | None = None,
    error_bars: bool = False,
) -> Snapshot:
    """Write a self-contained offline HTML snapshot of a run (or of a robot at one pose).

    Args:
        result_or_robot: a Result (``t`` (K+1,), ``q`` and ``q_d`` (K+1, n), ``meta`` with
            the robot's source) or a Robot (drawn still at ``q``).
        path: the HTML file to write.
        robot: the robot to draw (default: rebuilt from ``result.meta`` with
            ``Robot.from_source``).
        q: the pose (n,) when drawing a Robot (default: zeros).
        fps: animation frames per second before thinning to the budget.
        ghost: draw the desired pose ``q_d`` as a translucent arm (polygon-offset so that it
            stays visible where it coincides with the arm, see
            :class:`~nfdi.viz.arm_scene.GhostStyle`).
        traces: draw the actual and desired end-effector paths.
        max_bytes: size budget of the file; frames are thinned to fit it.
        loop: replay the animation forever (else once).
        title: page title (default ``"nfdi — <robot name>"``).
        error_bars: overlay one bar per joint of |e_l(t)| (log scale) with its value.

    Returns:
        The file's path, size in bytes, frame count, frame rate and covered duration.

    Raises:
        UrdfError: a mesh path escapes the URDF's directory and package directories.
        ConfigError: bad fps/max_bytes, no robot source, or the scene alone exceeds the budget.
        ShapeError: arrays of the wrong shape.

    Examples:
        A still pose of the shipped arm (a Result replays the run instead):

        >>> import os, tempfile
        >>> from nfdi import Robot
        >>> from nfdi.viz import snapshot
        >>> path = os.path.join(tempfile.mkdtemp(), "pose.html")
        >>> info = snapshot(Robot.two_link(), path, q=[0.5, -1.0])
        >>> info.frames, info.bytes == os.path.getsize(path)
        (1, True)
    """
    page, frames, rate, duration = snapshot_html(
        result_or_robot, robot=robot, q=q, fps=fps, ghost=ghost, traces=traces,
        max_bytes=max_bytes, loop=loop, title=title, error_bars=error_bars)
    out = Path(path)
    data = page.encode("utf-8")
    try:
        out.write_bytes(data)
    except OSError as exc:
        from nfdi.errors import SerializationError

        raise SerializationError(f"cannot write the snapshot to '{out}': {exc}") from None
    return Snapshot(path=out, bytes=len(data), frames=frames, fps=rate, duration=duration)
