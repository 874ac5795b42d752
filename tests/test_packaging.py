"""Packaging: every sub-package is listed in pyproject.toml, every data file of the package is
package data, and the shipped URDFs install."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib needs Python 3.11")
def test_every_subpackage_is_listed():
    """Each folder of nfdi/ with an __init__.py is in [tool.setuptools] packages."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "nfdi").rglob(
        "__init__.py")}
    assert found - listed == set()


@pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib needs Python 3.11")
def test_every_data_file_of_the_package_is_package_data():
    """Each file of nfdi/ that is not Python (e.g. the tuned-gains table, the C++ sources of
    nfdi.deploy) matches a pattern of its package's [tool.setuptools.package-data] — the
    nearest folder with an __init__.py, the pattern relative to it — or it would not
    install."""
    import fnmatch

    import tomllib

    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"]
    files = [p for p in (ROOT / "nfdi").rglob("*") if p.is_file() and p.suffix != ".py"
             and "__pycache__" not in p.parts]
    assert files, "nfdi/ has no data file (the tuned-gains table is one)"
    unlisted = []
    for path in files:
        home = next(d for d in path.parents if (d / "__init__.py").is_file())
        package = ".".join(home.relative_to(ROOT).parts)
        name = path.relative_to(home).as_posix()
        patterns = data.get(package, [])
        if not any(fnmatch.fnmatch(name, pattern) and name.count("/") == pattern.count("/")
                   for pattern in patterns):
            unlisted.append(path.relative_to(ROOT).as_posix())
    assert unlisted == []


def test_shipped_robot_is_package_data(tmp_path):
    """Outside the source tree, the installed nfdi has the two-link URDF as nfdi.robots data."""
    import os
    import subprocess

    code = ("import importlib.util, sys\n"
            "if importlib.util.find_spec('nfdi') is None: sys.exit(3)\n"
            "from importlib.resources import files\n"
            "import nfdi\n"
            "print((files('nfdi.robots') / 'two_link' / 'two_link.urdf').is_file(), "
            "nfdi.Robot.two_link().n)\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                          capture_output=True, text=True)
    if proc.returncode == 3:
        pytest.skip("nfdi is not installed (tests run from the source tree)")
    assert proc.stdout.split() == ["True", "2"], proc.stderr


def test_two_link_loads_from_shipped_path():
    """Robot.two_link() finds its URDF however nfdi was installed."""
    from nfdi.robot import shipped_robot_path

    assert shipped_robot_path("two_link").name == "two_link.urdf"
