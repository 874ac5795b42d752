"""Fixtures of the viz tests: a short real closed-loop run of the two-link arm."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def two_link_run(two_link):
    """A 4 s closed-loop run of the two-link arm (PD + gravity, paper reference, x(0) ≠ x_d(0))."""
    from nfdi.control.baselines.pd import PDGravityController
    from nfdi.sim import PaperReference, Scenario, simulate

    scenario = Scenario(duration=4.0, reference=PaperReference(), x0=[1.0, 1.0, -0.5, -2.0])
    return simulate(two_link, PDGravityController(two_link, 0.02), scenario)
