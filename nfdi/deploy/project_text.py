"""The texts of an ``nfdi deploy`` project: its top-level ``CMakeLists.txt`` and its README
(:mod:`nfdi.deploy.project`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["cmake_text", "readme_text"]


def cmake_text(arm: str, mujoco: Path | None) -> str:
    """The project's CMakeLists.txt: the library (``nfdi_dnf/``), the example, the data."""
    return f"""\
# nfdi deploy: the DNF controller of '{arm}' as a C library, an example closed loop against
# MuJoCo's C API, and the controller's data directory (README.md).
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<a Pinocchio 4.x prefix> && cmake --build build -j 2
#   cmake --install build --prefix <where>
cmake_minimum_required(VERSION 3.16)
project(nfdi_deploy_{arm.replace("-", "_")} LANGUAGES CXX)

# Installed, the library and the example find libnfdi_dnf in ../lib and Pinocchio's (and
# MuJoCo's) libraries in the folders they were linked from: those folders go into their
# RUNPATH (README.md).
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
set(NFDI_DNF_TOOLS OFF CACHE BOOL "nfdi's test and benchmark programs")
set(NFDI_MUJOCO_DIR "{'' if mujoco is None else mujoco}" CACHE PATH
    "folder with include/mujoco/mujoco.h and libmujoco.so.<version> (empty: no example)")
add_subdirectory(nfdi_dnf)

install(DIRECTORY data/ DESTINATION share/nfdi/{arm}/data)
install(DIRECTORY example/ DESTINATION share/nfdi/{arm}/example)
"""


def readme_text(record: dict[str, Any]) -> str:
    """The project's README.md (what is here, how to build it, what the RUNPATH means)."""
    arm, versions = record["arm"], record["written_with"]
    prefix, mujoco = record["pinocchio_prefix"], record["mujoco_dir"]
    return f"""\
# nfdi's DNF controller for {arm}

Written by `nfdi deploy` with nfdi {versions['nfdi']}, Pinocchio {versions['pinocchio']} and
MuJoCo {versions['mujoco']} (`nfdi-deploy.json`): controller `{record['controller']}`, seed
{record['seed']}, δ = {record['delta']:g} s. nfdi's documentation page "Running nfdi on a real
arm" says what a real loop needs; "The C++ step" documents the C interface and the data file.

- `nfdi_dnf/`: the C++17 library (`include/nfdi/dnf.h`, `include/nfdi/soft_start.h`) and the
  example `examples/mujoco_loop.cpp`;
- `data/`: the controller's data directory (`dnf.json`, `robot.urdf`): what
  `nfdi_dnf_create` reads. The library refuses a data file of another law or format version;
- `example/`: the arm's MuJoCo model (nfdi's MuJoCo conversion of its URDF), the task
  reference at the control instants (`reference.csv`: t, q_d, q̇_d) and the loop file
  (`loop.cfg`: x(0), δ, the plant step, the soft start's T_s = {record['soft_start']:g} s, the
  actuators' clip).

## Build

Against the Pinocchio nfdi ran with (the `pin` wheel; `pip install "nfdi[deploy]"` adds the
Eigen and urdfdom headers it lacks):

    cmake -S . -B build -DCMAKE_PREFIX_PATH={prefix}
    cmake --build build -j 2

Against another Pinocchio 4.x (a ROS install, your own build): point `CMAKE_PREFIX_PATH` at
its prefix (e.g. `/opt/ros/jazzy`); `find_package(pinocchio)` must find a 4.x. Configuring
compares this build's Eigen configuration with libpinocchio's and stops, naming the macro,
when they differ: do not add `-march=native`.

The example links MuJoCo by the full path of its library: the mujoco wheel ships
`include/mujoco/mujoco.h` and `libmujoco.so.<version>` but no unversioned `libmujoco.so`.
`NFDI_MUJOCO_DIR` (default `{mujoco}`) names that folder; `-DNFDI_MUJOCO_DIR=` builds the
library alone.

## Run the example

    build/nfdi_dnf/nfdi_dnf_mujoco_loop example/loop.cfg            # paced at δ
    build/nfdi_dnf/nfdi_dnf_mujoco_loop example/loop.cfg --free     # as fast as it goes

It prints the tracking error per joint against the task reference and the distribution of the
`nfdi_dnf_step` time; `--trace FILE` writes t, q and the applied torque of every period.

## Install, and what the RUNPATH means

    cmake --install build --prefix /opt/nfdi-{arm}

installs `lib/libnfdi_dnf.so`, `include/nfdi/`, `bin/nfdi_dnf_mujoco_loop` and
`share/nfdi/{arm}/{{data,example}}`. The library does not carry Pinocchio: it loads
`libpinocchio_*.so` at run time from the folders in its RUNPATH, which CMake fills with the
folders it linked them from. Built against the venv's Pinocchio, that is a path inside the
venv (`readelf -d lib/libnfdi_dnf.so | grep RUNPATH`): delete or move the venv and the library
no longer loads. On the robot PC, build against the Pinocchio installed there (a ROS
install's RUNPATH points into `/opt/ros/...`, which stays).
"""
