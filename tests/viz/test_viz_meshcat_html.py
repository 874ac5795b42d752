"""nfdi.viz.meshcat_html: self-contained offline snapshots of runs."""

from __future__ import annotations

import base64
import re
import socket

import meshcat
import numpy as np
import pytest
import umsgpack
from viz_helpers import synthetic_result

from nfdi.errors import ConfigError, ModelMismatchError
from nfdi.viz.framing import camera_pose, ground_grid
from nfdi.viz.meshcat_html import robot_from_result, snapshot, snapshot_html
from nfdi.viz.recorder import RecordingWindow

_URL = re.compile(rb"https?://[^\s\"'<>)]*")
_XML_NAMESPACES = (b"http://www.w3.org/",)
_CMD = re.compile(r'cmd\("([A-Za-z0-9+/=]+)"\);')


def _commands(page: str) -> list[dict]:
    return [umsgpack.unpackb(base64.b64decode(b), ext_handlers={
        k: (lambda ext: ext.data) for k in range(0x10, 0x20)}) for b in _CMD.findall(page)]


def _animation(page: str) -> dict:
    anims = [c for c in _commands(page) if c["type"] == "set_animation"]
    assert len(anims) == 1
    return anims[0]


@pytest.fixture(autouse=True)
def _no_network(monkeypatch):
    """Fail any test that would open a socket or start meshcat's zmq server."""

    def refuse(*args, **kwargs):
        raise AssertionError("a snapshot must not open sockets or start a server")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket.socket, "bind", refuse)
    monkeypatch.setattr(meshcat.visualizer, "start_zmq_server_as_subprocess", refuse)


def test_snapshot_reports_file_size_and_frames(two_link, tmp_path):
    """The returned Snapshot matches the file: bytes on disk, frames = duration·fps + 1."""
    info = snapshot(synthetic_result(two_link, 4.0), tmp_path / "run.html", fps=20)
    assert info.bytes == (tmp_path / "run.html").stat().st_size
    assert (info.frames, info.fps, info.duration) == (81, 20.0, pytest.approx(4.0))


def test_no_external_urls_in_page_or_commands(ur5, tmp_path):
    """No http(s):// reference but XML namespaces, in the page or inside the embedded commands."""
    page, *_ = snapshot_html(synthetic_result(ur5, 2.0), fps=10)
    raw = page.encode()
    assert raw.count(b"<script") == 2 and not re.search(rb"<script[^>]*\ssrc=", raw)
    assert b"<link" not in raw and b"<iframe" not in raw
    urls = set(_URL.findall(raw))
    assert urls, "the inlined viewer should at least name the XHTML namespace"
    assert all(u.startswith(_XML_NAMESPACES) for u in urls), urls
    for blob in _CMD.findall(page):
        data = base64.b64decode(blob)
        assert b"http://" not in data and b"https://" not in data


def _track(clip: dict, name: str, width: int) -> tuple[np.ndarray, np.ndarray]:
    track = next(t for t in clip["tracks"] if t["name"] == name)
    times = np.frombuffer(track["times"], np.float32)
    return times, np.frombuffer(track["values"], np.float32).reshape(len(times), width)


def test_animation_matches_forward_kinematics(two_link):
    """Joint 2's animated pose is the analytic elbow: (l1 cos q1, 0, l1 sin q1), Ry(−(q1+q2))."""
    result = synthetic_result(two_link, 3.0)
    page, frames, fps, _ = snapshot_html(result, fps=10)
    anim = _animation(page)
    assert anim["options"]["play"] is True and anim["options"]["repetitions"] == float("inf")
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert len(clips) == 4  # two joints of the arm + two of the ghost
    elbow = next(c for p, c in clips.items() if p.endswith("robot/02_joint2"))
    elbow_d = next(c for p, c in clips.items() if p.endswith("desired/02_joint2"))
    assert elbow["fps"] == pytest.approx(fps)
    for clip, q in ((elbow, result.q), (elbow_d, result.q_d)):
        frame, pos = _track(clip, ".position", 3)
        _, quat = _track(clip, ".quaternion", 4)
        assert len(frame) == frames == 31
        t = frame / fps
        q1 = np.interp(t, result.t, q[:, 0])
        q12 = q1 + np.interp(t, result.t, q[:, 1])
        np.testing.assert_allclose(pos, np.c_[np.cos(q1), 0 * q1, np.sin(q1)], atol=1e-6)
        # rotation by q1 + q2 about −y: (x, y, z, w) = (0, −sin(θ/2), 0, cos(θ/2)) up to sign
        expected = np.c_[0 * q12, -np.sin(q12 / 2), 0 * q12, np.cos(q12 / 2)]
        np.testing.assert_allclose(np.abs(np.sum(quat * expected, axis=1)), 1.0, atol=1e-6)


def test_size_budget_thins_frames(two_link):
    """A tight max_bytes lowers the frame rate until the page fits."""
    result = synthetic_result(two_link, 20.0)
    full, frames_full, _, _ = snapshot_html(result, fps=30, traces=False)
    still, *_ = snapshot_html(two_link, fps=30)
    budget = len(full.encode()) - (len(full) - len(still)) // 2  # half the animation's share
    page, frames, fps, _ = snapshot_html(result, fps=30, max_bytes=budget, traces=False)
    assert len(page.encode()) <= budget
    assert frames < frames_full and fps < 30
    assert frames > 0.3 * frames_full  # thinned, not gutted
    clip = next(iter(_animation(page)["animations"]))["clip"]
    assert len(_track(clip, ".position", 3)[0]) == frames


def test_budget_smaller_than_the_scene_is_an_error(two_link):
    """A budget below the scene's own size raises ConfigError naming max_bytes."""
    with pytest.raises(ConfigError, match="max_bytes"):
        snapshot_html(synthetic_result(two_link, 2.0), max_bytes=100_000)


def test_ur5_60s_fits_20_mb(ur5, tmp_path):
    """UR5 over a 60 s trajectory at 30 fps stays under the default 20 MB budget."""
    info = snapshot(synthetic_result(ur5, 60.0), tmp_path / "ur5.html")
    assert info.frames == 1801 and info.fps == 30.0
    assert info.bytes <= 20_000_000


def test_ghost_and_traces_are_optional(two_link):
    """ghost=False drops the desired arm; traces=False drops the end-effector lines."""
    result = synthetic_result(two_link, 2.0)
    paths = lambda page: {c["path"] for c in _commands(page)}  # noqa: E731
    both = paths(snapshot_html(result, fps=5)[0])
    bare = paths(snapshot_html(result, fps=5, ghost=False, traces=False)[0])
    assert any("/nfdi/desired/" in p for p in both) and any("/traces/" in p for p in both)
    assert not any("/nfdi/desired/" in p or "/traces/" in p for p in bare)
    assert len(_animation(snapshot_html(result, fps=5, ghost=False)[0])["animations"]) == 2


def test_robot_alone_is_a_still_pose(two_link, tmp_path):
    """A Robot (no Result) gives one frame and no animation command."""
    info = snapshot(two_link, tmp_path / "arm.html", q=np.array([0.3, -0.2]))
    assert info.frames == 1 and info.duration == 0.0
    page = (tmp_path / "arm.html").read_text()
    assert all(c["type"] != "set_animation" for c in _commands(page))


def test_wrong_robot_is_a_mismatch(ur5, two_link):
    """A two-joint Result drawn on a six-joint robot raises ModelMismatchError."""
    with pytest.raises(ModelMismatchError, match="robot 'ur5' has 6"):
        snapshot_html(synthetic_result(two_link, 1.0), robot=ur5)


def test_bad_fps_is_a_config_error(two_link):
    """fps must be positive."""
    with pytest.raises(ConfigError, match="fps"):
        snapshot_html(synthetic_result(two_link, 1.0), fps=0)


def test_robot_rebuilt_from_meta(two_link_run, two_link):
    """robot_from_result rebuilds the plant from result.meta, payload changes included."""
    robot = robot_from_result(two_link_run)
    assert robot.name == "two_link" and robot.fingerprint == two_link_run.meta["plant_fingerprint"]
    heavy = two_link.with_payload("link2", mass=10.25)
    result = synthetic_result(heavy, 1.0)
    assert robot_from_result(result).fingerprint == heavy.fingerprint != two_link.fingerprint
    with pytest.raises(ConfigError, match="robot source"):
        robot_from_result(type("R", (), {"t": result.t, "q": result.q, "meta": {}})())


def test_camera_looks_across_the_plane_of_motion():
    """For points in the x-z plane the camera sits on the -y side and sees the whole box."""
    rng = np.random.default_rng(0)
    pts = np.c_[rng.uniform(-1, 2, 500), np.zeros(500), rng.uniform(-1, 1, 500)]
    target, offset = camera_pose(pts)
    np.testing.assert_allclose(target, [0.5, 0.0, 0.0], atol=0.05)
    direction = offset / np.linalg.norm(offset)
    assert direction[1] < -0.8
    radius = 0.5 * np.linalg.norm(pts.max(0) - pts.min(0))
    assert np.linalg.norm(offset) * np.tan(np.radians(37.5)) >= radius


def test_recording_window_serves_meshcat_static_html():
    """meshcat.Visualizer(window=RecordingWindow()).static_html() needs no server."""
    vis = meshcat.Visualizer(window=RecordingWindow())
    vis["box"].set_object(meshcat.geometry.Box([0.1, 0.2, 0.3]))
    vis["box"].set_transform(np.eye(4))
    vis["gone"].set_object(meshcat.geometry.Sphere(0.1))
    vis["gone"].delete()
    page = vis.static_html()
    cmds = _commands(page)
    assert [c["type"] for c in cmds] == ["set_object", "set_transform"]
    assert cmds[0]["path"] == "/meshcat/box"


def test_ghost_shares_the_arm_geometry(ur5):
    """The ghost adds only clone instructions: UR5's page grows by < 2 % with ghost=True."""
    result = synthetic_result(ur5, 1.0)
    with_ghost, *_ = snapshot_html(result, fps=5)
    without, *_ = snapshot_html(result, fps=5, ghost=False)
    assert len(with_ghost) < 1.02 * len(without)
    pairs = re.search(r"\}\)\((\[\[.*?\]\]), \d+, [0-9.]+, (?:true|false), [0-9.]+\);",
                      with_ghost).group(1)
    assert pairs.count("/meshcat/nfdi/desired/") == pairs.count("/meshcat/nfdi/robot/") > 6
    assert "00_universe" not in pairs  # the fixed base has no ghost


def test_ground_grid_covers_the_points():
    """The ground grid lies on z = 0 and spans the points' x-y box with a round spacing."""

    pts = np.array([[-0.3, 0.1, 0.5], [1.7, 0.2, -1.0]])
    seg = ground_grid(pts)
    assert seg.shape[0] == 3 and np.all(seg[2] == 0.0)
    assert seg[0].min() < -0.3 and seg[0].max() > 1.7 and seg[1].max() - seg[1].min() >= 2.0
    steps = np.diff(np.unique(seg[0]))
    np.testing.assert_allclose(steps, 0.25, atol=1e-6)


def test_ghost_is_polygon_offset_and_time_overlay_carries_errors(two_link_run):
    """The ghost loses coincident depth tests and has an outline hull; the overlay holds |e|."""
    import json

    from nfdi.viz.meshcat_html import overlay_script

    page, *_ = snapshot_html(two_link_run, fps=10, error_bars=True)
    assert "polygonOffsetFactor = 2;" in page and "hull.side = 1" in page
    assert "nfdi-overlay" in page
    assert "run length 4.0 s" in page
    script = overlay_script(two_link_run, ["a", "b"], error_bars=True, max_samples=50)
    data = json.loads(re.search(r"\}\)\((\{.*\})\);$", script, re.S).group(1))
    stride = 5  # 201 instants in ≤ 50 samples
    assert data["dt"] == pytest.approx(stride * 0.02) and len(data["e"]) == 41
    e = np.abs(two_link_run.q - two_link_run.q_d)
    np.testing.assert_allclose(data["e"][3], e[3 * stride], rtol=1e-3)
    assert json.loads(re.search(r"\}\)\((\{.*\})\);$", overlay_script(
        two_link_run, ["a", "b"]), re.S).group(1))["e"] == []


def test_robot_from_result_reads_the_plant_source(two_link):
    """The robot comes from meta['plant'] (what simulate records); without it, a ConfigError."""
    result = synthetic_result(two_link, 0.1)
    assert robot_from_result(result).fingerprint == two_link.fingerprint
    result.meta = {k: v for k, v in result.meta.items() if k != "plant"}
    result.meta["source"] = two_link.source  # no other key is read
    with pytest.raises(ConfigError, match=r"no robot source \(meta\['plant'\]\)"):
        robot_from_result(result)


def test_world_axes_hidden_and_traces_are_tubes(ur5):
    """meshcat's world axes are hidden; each end-effector path is a tube mesh (WebGL draws
    lines 1 pixel wide); the caption names what is drawn, the grid's spacing too."""
    page, *_ = snapshot_html(synthetic_result(ur5, 2.0), fps=5)
    cmds = _commands(page)
    hidden = [c for c in cmds if c["type"] == "set_property" and c["path"] == "/Axes"]
    assert hidden and hidden[-1]["property"] == "visible" and hidden[-1]["value"] is False
    traces = [c for c in cmds if c["type"] == "set_object" and "/traces/" in c["path"]]
    assert sorted(c["path"].rsplit("/", 1)[1] for c in traces) == ["actual", "desired"]
    for c in traces:
        obj = c["object"]["object"]
        assert obj["type"] == "Mesh"
    assert "tubes: end-effector path (orange actual inside a green sleeve: desired)" in page
    assert re.search(r"ground grid: [\d.]+ m", page)
