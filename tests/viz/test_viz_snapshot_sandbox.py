"""A crafted Result cannot choose where `nfdi snapshot` reads meshes from.

The Result's saved robot source says ``package_dirs: [...]`` / ``path: "/x.urdf"``; mesh roots
come only from what the user names (``package_dirs=`` / ``--package-dir`` / ``--robot``).
"""

from __future__ import annotations

import argparse
import dataclasses

import pytest
from viz_helpers import TET_STL, one_link_urdf, synthetic_result

import nfdi.viz.arm_scene as arm_scene
from nfdi.cli import snapshot as snapshot_cli
from nfdi.robot import Robot
from nfdi.viz.meshcat_html import robot_from_result, snapshot


@pytest.fixture
def reads(monkeypatch):
    """Paths of every mesh file the snapshot reads."""
    seen: list[str] = []
    real = arm_scene.read_mesh

    def spy(path, *args, **kwargs):
        seen.append(str(path))
        return real(path, *args, **kwargs)

    monkeypatch.setattr(arm_scene, "read_mesh", spy)
    return seen


def _crafted(tmp_path, absolute: bool):
    """A Result whose robot source points the mesh sandbox at a folder outside the user's."""
    outside = tmp_path / "outside"
    (outside / "evil").mkdir(parents=True)
    secret = outside / "evil" / "secret.stl"
    secret.write_text(TET_STL)
    mesh = str(secret) if absolute else "package://evil/secret.stl"
    xml = one_link_urdf(mesh, base_box=True)
    result = synthetic_result(Robot.from_urdf_string(xml), 0.4)
    source = {"kind": "urdf", "urdf_xml": xml, "name": "one_link", "path": "/x.urdf",
              "package_dirs": ["/" if absolute else str(outside)], "locked_joints": [],
              "modifications": []}
    return dataclasses.replace(result, meta={**result.meta, "plant": source}), outside, secret


@pytest.mark.parametrize("absolute", [False, True], ids=["package", "absolute"])
def test_result_alone_draws_without_meshes_and_warns_once(tmp_path, reads, absolute):
    """No mesh is read from the roots the file names; the arm is drawn and one warning says so."""
    result, _, secret = _crafted(tmp_path, absolute)
    with pytest.warns(UserWarning, match=r"without 1 mesh.*package_dirs") as rec:
        info = snapshot(result, tmp_path / "out.html")
    assert len([w for w in rec if "mesh" in str(w.message)]) == 1
    assert info.path.exists() and str(secret) not in " ".join(reads)
    assert reads == []


@pytest.mark.parametrize("absolute", [False, True], ids=["package", "absolute"])
def test_user_named_package_dir_draws_the_meshes(tmp_path, reads, absolute):
    """The same file with the folder named by the user: the mesh is read from there."""
    result, outside, secret = _crafted(tmp_path, absolute)
    robot = robot_from_result(result, package_dirs=[outside])
    snapshot(result, tmp_path / "out.html", robot=robot)
    assert [str(secret.resolve())] == [str(type(secret)(p).resolve()) for p in reads]


def test_cli_package_dir_option(tmp_path, reads):
    """`nfdi snapshot R.npz --package-dir DIR` trusts DIR; without it no mesh is read."""
    result, outside, secret = _crafted(tmp_path, absolute=False)
    assert secret.is_file()
    saved = result.save(tmp_path / "crafted.npz")
    parser = argparse.ArgumentParser(prog="nfdi")
    snapshot_cli.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["snapshot", str(saved), "-o", str(tmp_path / "a.html")])
    with pytest.warns(UserWarning, match="without 1 mesh"):
        assert args.func(args) == 0
    assert reads == []
    args = parser.parse_args(["snapshot", str(saved), "-o", str(tmp_path / "b.html"),
                              "--package-dir", str(outside)])
    assert args.func(args) == 0
    assert len(reads) == 1 and reads[0].endswith(secret.name)
