"""Building the C++ library (nfdi.deploy.build): the cache, the missing tools, and the Eigen
configuration check that refuses flags which would lay Pinocchio's types out differently."""

from __future__ import annotations

import platform
import shutil
import subprocess
import time

import pytest

from nfdi.deploy.build import BuildUnavailable, build_library, cpp_source_dir, pinocchio_prefix


def test_a_second_build_of_the_same_sources_is_the_cached_one(cpp_build):
    """Same sources, tools and Pinocchio: the finished build, found without compiling."""
    start = time.perf_counter()
    again = build_library()
    assert again.cached and again.library == cpp_build.library
    assert time.perf_counter() - start < 10.0
    assert "-march" not in again.flags and "-ffp-contract=off" in again.flags


def test_missing_cmake_is_named(monkeypatch, tmp_path):
    """No cmake on PATH: BuildUnavailable says so (the tests that need the build skip)."""
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(BuildUnavailable, match="cmake is not installed"):
        build_library(cache_dir=tmp_path / "cache")


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86 flags")
def test_configure_refuses_an_eigen_configuration_unlike_libpinocchios(cpp_build, tmp_path):
    """-mavx2 -mfma (what -march=native gives on a recent x86) turns on Eigen's AVX paths that
    the wheel's libpinocchio was built without: CMake's configure step stops and names them."""
    proc = subprocess.run(
        [shutil.which("cmake"), "-S", str(cpp_source_dir()), "-B", str(tmp_path),
         f"-DCMAKE_PREFIX_PATH={pinocchio_prefix()}", "-DCMAKE_CXX_FLAGS=-mavx2 -mfma"],
        capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert "Eigen configuration differs from libpinocchio's" in proc.stderr
    assert "EIGEN_VECTORIZE_AVX: this build 1, libpinocchio 0" in proc.stderr


def test_a_wheel_prefix_without_the_deploy_headers_is_named(tmp_path):
    """The pin wheel alone lacks Eigen's and urdfdom's headers: BuildUnavailable names the
    packages (the tests that need the build skip) instead of a CMake error."""
    from nfdi.deploy.build import _check_headers

    prefix = tmp_path / "cmeel.prefix"
    (prefix / "include" / "eigen3" / "Eigen").mkdir(parents=True)
    (prefix / "include" / "eigen3" / "Eigen" / "Core").write_text("")
    with pytest.raises(BuildUnavailable, match=r"cmeel-urdfdom-headers .*nfdi\[deploy\]"):
        _check_headers(prefix)
