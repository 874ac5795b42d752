"""nfdi.viz.meshes: mesh paths are confined to the URDF's directory and package directories."""

from __future__ import annotations

import os

import numpy as np
import pytest
from viz_helpers import TET_STL, one_link_urdf

from nfdi.errors import UrdfError
from nfdi.robot import Robot
from nfdi.viz.meshcat_html import snapshot
from nfdi.viz.meshes import allowed_roots, check_urdf_meshes, read_mesh, resolve_mesh_filename


def _robot(tmp_path, mesh: str, package_dirs=None) -> Robot:
    d = tmp_path / "arm"
    (d / "meshes").mkdir(parents=True, exist_ok=True)
    (d / "meshes" / "tet.stl").write_text(TET_STL)
    path = d / "arm.urdf"
    path.write_text(one_link_urdf(mesh))
    return Robot.from_urdf(path, package_dirs=package_dirs)


def _forbid_geometry(robot: Robot) -> Robot:
    """Make building the visual geometry (which reads meshes) fail loudly."""

    def boom():
        raise AssertionError("visual_geometry() was called before the mesh paths were checked")

    robot.visual_geometry = boom
    return robot


@pytest.mark.parametrize("mesh", [
    "../../../../../../../../etc/passwd",
    "/etc/passwd",
    "file:///etc/passwd",
    "meshes/../../outside.stl",
    "http://example.com/evil.stl",
])
def test_escaping_mesh_is_refused_before_reading(tmp_path, mesh):
    """A mesh path outside the URDF directory is refused before any geometry is loaded."""
    (tmp_path / "outside.stl").write_text(TET_STL)
    robot = _forbid_geometry(_robot(tmp_path, mesh))
    with pytest.raises(UrdfError) as info:
        snapshot(robot, tmp_path / "x.html")
    msg = str(info.value)
    assert mesh in msg
    assert str(os.path.realpath(tmp_path / "arm")) in msg  # names the allowed root
    assert not (tmp_path / "x.html").exists()


def test_symlink_out_of_the_urdf_dir_is_refused(tmp_path):
    """A mesh inside the URDF directory that is a symlink to a file outside is refused."""
    outside = tmp_path / "secret"
    outside.mkdir()
    (outside / "secret.stl").write_text(TET_STL)
    robot = _robot(tmp_path, "meshes/link.stl")
    os.symlink(outside / "secret.stl", tmp_path / "arm" / "meshes" / "link.stl")
    _forbid_geometry(robot)
    with pytest.raises(UrdfError, match="link.stl.*outside the directories"):
        snapshot(robot, tmp_path / "x.html")


def test_package_uri_escape_is_refused(tmp_path):
    """package:// paths that climb out of the package directories are refused."""
    pkgs = tmp_path / "pkgs"
    (pkgs / "mypkg").mkdir(parents=True)
    robot = _forbid_geometry(_robot(tmp_path, "package://mypkg/../../../etc/passwd",
                                    package_dirs=[pkgs]))
    with pytest.raises(UrdfError, match="package://mypkg/../../../etc/passwd"):
        check_urdf_meshes(robot)


def test_read_mesh_refuses_paths_outside_roots(tmp_path):
    """read_mesh itself checks the realpath (e.g. a meshPath Pinocchio resolved elsewhere)."""
    (tmp_path / "outside.stl").write_text(TET_STL)
    robot = _robot(tmp_path, "meshes/tet.stl")
    with pytest.raises(UrdfError, match="outside the directories"):
        read_mesh(tmp_path / "outside.stl", allowed_roots(robot), mesh="outside.stl")


def test_mesh_inside_the_urdf_dir_is_read(tmp_path):
    """A relative mesh inside the URDF directory (even via '..' that stays inside) renders."""
    robot = _robot(tmp_path, "meshes/../meshes/tet.stl")
    resolved = check_urdf_meshes(robot)
    assert resolved == {"meshes/../meshes/tet.stl":
                        (tmp_path / "arm" / "meshes" / "tet.stl").resolve()}
    info = snapshot(robot, tmp_path / "x.html")
    assert info.bytes == (tmp_path / "x.html").stat().st_size
    parts = read_mesh(resolved["meshes/../meshes/tet.stl"], allowed_roots(robot))
    assert sum(len(p.faces) for p in parts) == 2


def test_missing_mesh_names_the_candidates(tmp_path):
    """A mesh that does not exist gives a UrdfError naming where it was looked for."""
    robot = _robot(tmp_path, "meshes/nothere.stl")
    with pytest.raises(UrdfError, match="nothere.stl' not found"):
        check_urdf_meshes(robot)


def test_two_link_has_no_meshes(two_link):
    """The shipped two-link arm uses primitives only."""
    assert check_urdf_meshes(two_link) == {}


def test_ur5_meshes_resolve_inside_its_package_dir(ur5):
    """UR5's package:// meshes resolve inside example-robot-data's package directory."""
    resolved = check_urdf_meshes(ur5)
    roots = allowed_roots(ur5)
    assert len(resolved) == 7
    assert all(any(root in p.parents for root in roots) for p in resolved.values())
    assert resolve_mesh_filename(next(iter(resolved)), ur5) == next(iter(resolved.values()))


def test_read_mesh_matches_pinocchio_bvh(ur5):
    """Vertices read from a UR5 mesh span the same box as Pinocchio's (assimp) BVH of it."""
    roots = allowed_roots(ur5)
    for obj in ur5.visual_geometry().geometryObjects[:4]:
        parts = read_mesh(obj.meshPath, roots)
        v = np.concatenate([p.vertices for p in parts]) * np.asarray(obj.meshScale)
        bvh = np.asarray(obj.geometry.vertices())
        np.testing.assert_allclose(v.min(axis=0), bvh.min(axis=0), atol=1e-5)
        np.testing.assert_allclose(v.max(axis=0), bvh.max(axis=0), atol=1e-5)
        assert all(p.color is not None for p in parts)


_OPENED: list[str] = []
_RECORDING = [False]


def _audit(event, args):
    if _RECORDING[0] and event == "open" and isinstance(args[0], (str, bytes, os.PathLike)):
        _OPENED.append(os.fsdecode(args[0]))


def test_mesh_references_to_other_files_are_not_followed(tmp_path):
    """nfdi opens the mesh file only: its material libraries (one a symlink out) stay unread."""
    import sys

    secret = tmp_path / "secret"
    secret.mkdir()
    (secret / "secret.mtl").write_text("newmtl m\nKd 1 0 0\n")
    robot = _robot(tmp_path, "meshes/box.obj")
    meshes = tmp_path / "arm" / "meshes"
    os.symlink(secret / "secret.mtl", meshes / "secret.mtl")
    (meshes / "local.mtl").write_text("newmtl m\nKd 0 1 0\n")
    (meshes / "box.obj").write_text(
        "mtllib local.mtl\nmtllib secret.mtl\nusemtl m\n"
        "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    robot.visual_geometry()  # Pinocchio (assimp, not Python) builds its BVH first
    if not getattr(sys, "_nfdi_viz_audit", False):
        sys.addaudithook(_audit)
        sys._nfdi_viz_audit = True
    _OPENED.clear()
    _RECORDING[0] = True
    try:
        info = snapshot(robot, tmp_path / "x.html")
    finally:
        _RECORDING[0] = False
    assert info.bytes > 0
    root = os.path.realpath(tmp_path)
    read = {os.path.realpath(p) for p in _OPENED if os.path.realpath(p).startswith(root)}
    assert read == {os.path.realpath(meshes / "box.obj"), os.path.realpath(tmp_path / "x.html")}
