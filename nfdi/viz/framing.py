"""Where a snapshot's camera looks, and the ground grid under the arm.

meshcat's viewer orbits the world origin and is y-up inside (three.js); these helpers frame
the points an arm sweeps: the bounding box's centre becomes the origin (the scene is shifted),
the camera looks across the plane of motion of a planar arm, and a ground grid on z = 0 is
sized to the arm's reach.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["FOV_DEG", "camera_pose", "grid_step", "ground_grid", "set_camera", "world_points"]

#: Vertical field of view of meshcat's default camera (degrees).
FOV_DEG = 75.0


def world_points(arm: Any, oMi: np.ndarray) -> np.ndarray:
    """Corners of every geometry box at the poses oMi (K, n, 4, 4), stacked (P, 3)."""
    pts = [arm.local_boxes[0]]
    for j in range(oMi.shape[1]):
        c = arm.local_boxes[j + 1]
        if len(c):
            pts.append(np.einsum("kab,pb->kpa", oMi[:, j, :3, :3], c).reshape(-1, 3)
                       + np.repeat(oMi[:, j, :3, 3], len(c), axis=0))
    return np.concatenate(pts)


def camera_pose(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orbit target (3,) and camera offset (3,) (world frame) framing ``points`` (P, 3).

    The target is the bounding box's centre; the camera looks along the normal of the plane
    of motion when the points are (nearly) planar, else from an oblique front-right view, from
    far enough that the box's bounding sphere fits the 75° field of view.
    """
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (lo + hi)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.2)
    centred = points - points.mean(axis=0)
    evals, evecs = np.linalg.eigh(centred.T @ centred / max(len(points), 1))
    oblique = np.array([0.6, -1.0, 0.5])
    if evals[0] < 0.02 * evals[-1]:
        normal = evecs[:, 0]
        if abs(normal[2]) > 0.9:  # motion in a horizontal plane: look from above, obliquely
            direction = np.array([0.35, -0.6, 1.0])
        else:
            normal = normal if normal @ oblique >= 0 else -normal
            direction = normal + 0.35 * np.array([0.0, 0.0, 1.0]) + 0.2 * np.cross(
                np.array([0.0, 0.0, 1.0]), normal)
    else:
        direction = oblique
    direction = direction / np.linalg.norm(direction)
    distance = 1.1 * radius / math.tan(math.radians(FOV_DEG / 2))
    return centre, direction * distance


def set_camera(vis: Any, target: np.ndarray, offset: np.ndarray) -> None:
    """Aim meshcat's default camera at ``target`` from ``target + offset`` (world frame).

    The viewer's orbit controls always orbit the world origin, so the scene (``/meshcat/nfdi``
    and the axes) is shifted by ``-target`` instead of moving the camera's target.
    """
    shift = np.eye(4)
    shift[:3, 3] = -np.asarray(target, dtype=float)
    for node in ("/meshcat/nfdi", "/Axes"):
        vis[node].set_transform(shift)
    # the camera's parent is rotated +90° about x (three.js is y-up): local = (x, z, -y)
    local = [float(offset[0]), float(offset[2]), float(-offset[1])]
    vis["/Cameras/default/rotated/<object>"].set_property("position", local)


def grid_step(points: np.ndarray) -> float:
    """The ground grid's spacing (m): 1, 2.5 or 5 × 10^k, about a tenth of the x-y extent."""
    lo, hi = points[:, :2].min(axis=0), points[:, :2].max(axis=0)
    raw = max(float(np.max(hi - lo)), 0.1) / 10.0
    exp = math.floor(math.log10(raw))
    return min((m * 10.0**exp for m in (1.0, 2.5, 5.0, 10.0) if m * 10.0**exp >= raw),
               default=10.0 ** (exp + 1))


def ground_grid(points: np.ndarray) -> np.ndarray:
    """Segments (3, 2L) of a square grid on z = 0 covering the x-y extent of ``points`` (P, 3).

    The square is centred on the points' x-y box and as wide as its larger side.

    The spacing is 1, 2.5 or 5 × 10^k m, about a tenth of the extent; the grid reaches a
    spacing beyond the points on every side. (meshcat's own 20 m grid is hidden: lines that
    pass behind the camera render badly in some WebGL implementations.)
    """
    lo, hi = points[:, :2].min(axis=0), points[:, :2].max(axis=0)
    extent = max(float(np.max(hi - lo)), 0.1)
    mid = 0.5 * (lo + hi)
    lo, hi = mid - extent / 2, mid + extent / 2  # square
    step = grid_step(points)
    x0, y0 = (np.floor(lo / step) - 1) * step
    x1, y1 = (np.ceil(hi / step) + 1) * step
    segs = []
    for x in np.arange(x0, x1 + step / 2, step):
        segs += [[x, y0, 0.0], [x, y1, 0.0]]
    for y in np.arange(y0, y1 + step / 2, step):
        segs += [[x0, y, 0.0], [x1, y, 0.0]]
    return np.asarray(segs, dtype=np.float32).T
