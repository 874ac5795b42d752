"""Fixtures of the nfdi.deploy tests: the C++ library, built once per session (cached outside
the tree by a hash of its sources, nfdi.deploy.build).

Where cmake, a C++ compiler or Pinocchio's CMake package is missing, the tests that need the
library are skipped with the reason; with ``NFDI_REQUIRE_CPP=1`` (set by .ci/run) such a skip
is a failure instead.
"""

from __future__ import annotations

import os

import pytest


def _require_cpp() -> bool:
    return os.environ.get("NFDI_REQUIRE_CPP", "") not in ("", "0")


@pytest.fixture(scope="session")
def cpp_build():
    """The finished build (nfdi.deploy.CppBuild): the library and its test programs."""
    from nfdi.deploy.build import BuildUnavailable, build_library

    try:
        return build_library(jobs=2)
    except BuildUnavailable as exc:
        if _require_cpp():
            pytest.fail(f"NFDI_REQUIRE_CPP is set but the C++ library cannot be built: {exc}")
        pytest.skip(f"the C++ library cannot be built here: {exc}")
