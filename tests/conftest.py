"""Shared fixtures: the robots are loaded once per test session (they never change)."""

from __future__ import annotations

import os

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def two_link():
    """The shipped two-link arm."""
    from nfdi.robot import Robot

    return Robot.two_link()


@pytest.fixture(scope="session")
def ur5():
    """UR5 from example-robot-data."""
    from nfdi.robot import Robot

    return Robot.from_example("ur5")


@pytest.fixture(scope="session")
def panda7():
    """Panda with its fingers locked (7 DOF)."""
    from nfdi.robot import Robot

    return Robot.from_example("panda")
