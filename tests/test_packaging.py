"""Packaging: every sub-package is listed in pyproject.toml and the shipped URDFs install."""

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


def test_shipped_robot_is_package_data():
    """The two-link URDF is reachable through importlib.resources (works after pip install)."""
    from importlib.resources import files

    assert (files("nfdi.robots") / "two_link" / "two_link.urdf").is_file()
