"""Shared, session-scoped robots and sector models for the nfdi.fuzzy tests."""

from __future__ import annotations

import pytest

from nfdi import Robot
from nfdi.fuzzy import extract_sector_model


@pytest.fixture(scope="session")
def two_link() -> Robot:
    return Robot.two_link()


@pytest.fixture(scope="session")
def ur5() -> Robot:
    return Robot.from_example("ur5")


@pytest.fixture(scope="session")
def panda() -> Robot:
    return Robot.from_example("panda")


@pytest.fixture(scope="session")
def two_link_model(two_link):
    return extract_sector_model(two_link, delta=0.02, samples=2048, seed=0)


@pytest.fixture(scope="session")
def two_link_additive(two_link):
    return extract_sector_model(two_link, delta=0.02, samples=2048, seed=0,
                                structure="additive")


@pytest.fixture(scope="session")
def two_link_paper(two_link):
    return extract_sector_model(two_link, delta=0.02, samples=2048, seed=0, premises="paper")


@pytest.fixture(scope="session")
def ur5_model(ur5):
    return extract_sector_model(ur5, delta=0.005, samples=4096, seed=0,
                                certificate_states=400)


@pytest.fixture(scope="session")
def panda_model(panda):
    return extract_sector_model(panda, delta=0.005, samples=4096, seed=0,
                                certificate_states=400)
