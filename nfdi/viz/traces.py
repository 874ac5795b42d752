"""End-effector paths of a snapshot, drawn as tubes (WebGL draws every line 1 pixel wide).

A path (3, K) becomes a triangle-mesh tube of :data:`TUBE_SIDES` sides around it, its radius
a fraction of the scene's size, so that it is as visible as the arm whatever the browser
(``LineBasicMaterial.linewidth`` is ignored by WebGL on most platforms). The desired path is
a wider translucent sleeve around the actual one (opaque), as the desired arm is a
translucent ghost around the actual arm: where the arm tracks, both show. The path is thinned
to at most :data:`TUBE_POINTS` points first (bytes: 12 per vertex, 6 per face).
"""

from __future__ import annotations

from typing import Any

import meshcat.geometry as mg
import numpy as np

from nfdi.viz.arm_scene import CompactMeshGeometry, joint_placements

__all__ = ["TUBE_POINTS", "TUBE_SIDES", "ee_path", "tube", "tube_radius"]

#: Sides of a tube's cross-section.
TUBE_SIDES = 8
#: Most points of a tube's centre line (the path is thinned evenly to it).
TUBE_POINTS = 400


def ee_path(robot: Any, q: np.ndarray) -> np.ndarray:
    """End-effector positions (3, K) along q (K, n) (``robot.end_effector_frame``)."""
    model = robot.model
    frame = model.frames[model.getFrameId(robot.end_effector_frame)]
    oMi = joint_placements(robot, q)
    if frame.parentJoint == 0:
        pts = np.repeat(frame.placement.translation[None], len(q), axis=0)
    else:
        T = oMi[:, frame.parentJoint - 1]
        pts = T[:, :3, :3] @ frame.placement.translation + T[:, :3, 3]
    return pts.T.astype(np.float32)


def tube_radius(points: np.ndarray) -> float:
    """A tube radius for a scene spanning ``points`` (P, 3): 0.4 % of its diagonal, ≥ 1 mm."""
    span = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    return max(0.004 * span, 0.001)


def _thinned(path: np.ndarray) -> np.ndarray:
    """(K', 3) points: consecutive duplicates dropped, at most TUBE_POINTS, ends kept."""
    pts = np.asarray(path, dtype=float).T
    keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9]
    pts = pts[keep]
    if len(pts) > TUBE_POINTS:
        pts = pts[np.unique(np.linspace(0, len(pts) - 1, TUBE_POINTS).round().astype(int))]
    return pts


def _frames(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals and binormals (K, 3) along the polyline, parallel-transported (no twist)."""
    tangent = np.gradient(pts, axis=0)
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-12)
    seed = np.eye(3)[int(np.argmin(np.abs(tangent[0])))]
    normal = np.empty_like(pts)
    normal[0] = np.cross(tangent[0], seed)
    normal[0] /= np.linalg.norm(normal[0])
    for k in range(1, len(pts)):
        v = normal[k - 1] - (normal[k - 1] @ tangent[k]) * tangent[k]
        norm = np.linalg.norm(v)
        normal[k] = v / norm if norm > 1e-12 else normal[k - 1]
    return normal, np.cross(tangent, normal)


def tube(path: np.ndarray, radius: float, color: int, opacity: float = 1.0) -> mg.Mesh | None:
    """A tube mesh of ``radius`` (m) around ``path`` (3, K), or None for a path of one point.

    With ``opacity`` < 1 the tube is a translucent sleeve: a thinner opaque tube inside it
    (the actual path inside the desired one, where the arm tracks) stays visible.
    """
    pts = _thinned(path)
    if len(pts) < 2:
        return None
    normal, binormal = _frames(pts)
    angle = 2.0 * np.pi * np.arange(TUBE_SIDES) / TUBE_SIDES
    ring = np.cos(angle)[None, :, None] * normal[:, None] + np.sin(angle)[None, :, None] \
        * binormal[:, None]
    vertices = (pts[:, None] + radius * ring).reshape(-1, 3)
    k = np.arange(len(pts) - 1)[:, None]
    s = np.arange(TUBE_SIDES)[None, :]
    a, b = k * TUBE_SIDES + s, k * TUBE_SIDES + (s + 1) % TUBE_SIDES
    c, d = a + TUBE_SIDES, b + TUBE_SIDES
    faces = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3),
                            np.stack([a, d, c], -1).reshape(-1, 3)])
    material = (mg.MeshPhongMaterial(color=color) if opacity >= 1.0 else
                mg.MeshPhongMaterial(color=color, transparent=True, opacity=opacity))
    return mg.Mesh(CompactMeshGeometry(vertices.astype(np.float32), faces), material)
