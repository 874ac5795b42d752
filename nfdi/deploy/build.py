"""Building nfdi's C++ DNF library (``nfdi/deploy/cpp``) against the Pinocchio nfdi runs on.

:func:`build_library` configures and builds the CMake project of ``nfdi/deploy/cpp`` against
the Pinocchio of the ``pin`` wheel (its ``cmeel.prefix``; the ``[deploy]`` extra adds the Eigen
and urdfdom headers the wheel lacks) in a cache folder outside the source tree,
``~/.cache/nfdi/cpp-<digest>`` (``$NFDI_CPP_CACHE`` or ``$XDG_CACHE_HOME/nfdi`` instead), keyed
by a SHA-256 of the sources, the compiler, CMake and the Pinocchio install: a second call with
the same sources returns the finished build at once, and concurrent callers (two test
sessions) wait for one build under a file lock. The compiling happens in one CMake tree per
source folder (``cpp-tree-<key>``), so that after an edit of the sources only what changed
recompiles. Release flags (-O3 -DNDEBUG) plus
-ffp-contract=off, no -march (the configure step refuses an Eigen configuration that differs
from libpinocchio's).
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from nfdi.errors import NfdiError

__all__ = ["EXAMPLE", "BuildError", "BuildUnavailable", "CppBuild", "build_library",
           "cache_root", "cpp_source_dir", "mujoco_dir", "pinocchio_prefix"]

_PROGRAMS = ("nfdi_dnf_rt_check", "nfdi_dnf_rt_check_guarded", "nfdi_dnf_step_bench")
#: The example closed loop against MuJoCo's C API, built where the mujoco wheel is installed.
EXAMPLE = "nfdi_dnf_mujoco_loop"
_RECORD = "nfdi-build.json"


class BuildUnavailable(NfdiError):
    """This machine cannot build the C++ library (no cmake, no C++ compiler, or no Pinocchio
    CMake package); the message says which."""


class BuildError(NfdiError):
    """CMake failed to configure or build the C++ library (the message ends with its log)."""


@dataclass(frozen=True)
class CppBuild:
    """A finished build: its folder, the shared library and the test programs.

    Attributes:
        directory: the build folder (``~/.cache/nfdi/cpp-<digest>``).
        library: ``libnfdi_dnf.so``.
        programs: name → path of ``nfdi_dnf_rt_check``, ``nfdi_dnf_rt_check_guarded``,
            ``nfdi_dnf_step_bench``, and where the mujoco wheel is installed the example
            ``nfdi_dnf_mujoco_loop`` (:data:`EXAMPLE`).
        seconds: the wall time of the build that made it (configure + compile).
        cached: True when this call found it finished (no compilation).
        flags: the compile flags of the build type, as CMake reports them.
    """

    directory: Path
    library: Path
    programs: dict[str, Path]
    seconds: float
    cached: bool
    flags: str


def cpp_source_dir() -> Path:
    """The C++ sources shipped with nfdi (``nfdi/deploy/cpp``)."""
    return Path(__file__).resolve().parent / "cpp"


def cache_root() -> Path:
    """``$NFDI_CPP_CACHE``, else ``$XDG_CACHE_HOME/nfdi``, else ``~/.cache/nfdi``."""
    if os.environ.get("NFDI_CPP_CACHE"):
        return Path(os.environ["NFDI_CPP_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "nfdi"


def pinocchio_prefix() -> Path:
    """The install prefix holding ``lib/cmake/pinocchio/pinocchioConfig.cmake``: the ``pin``
    wheel's ``cmeel.prefix`` (``$NFDI_PINOCCHIO_PREFIX`` overrides).

    Raises:
        BuildUnavailable: no Pinocchio CMake package there.
    """
    given = os.environ.get("NFDI_PINOCCHIO_PREFIX")
    if given:
        candidates = [Path(given)]
    else:
        import pinocchio

        candidates = list(Path(pinocchio.__file__).resolve().parents)
    for prefix in candidates:
        if (prefix / "lib" / "cmake" / "pinocchio" / "pinocchioConfig.cmake").is_file():
            return prefix
    raise BuildUnavailable(
        "no Pinocchio CMake package (lib/cmake/pinocchio/pinocchioConfig.cmake) above the "
        "pinocchio Python package: install pin>=4.1 from its wheel, or set "
        "NFDI_PINOCCHIO_PREFIX to a Pinocchio 4 install prefix")


def mujoco_dir() -> Path | None:
    """The mujoco wheel's package folder (``include/mujoco/mujoco.h`` and
    ``libmujoco.so.<version>``), or None where mujoco is not installed or ships neither."""
    try:
        import mujoco
    except ImportError:
        return None
    folder = Path(mujoco.__file__).resolve().parent
    if (folder / "include" / "mujoco" / "mujoco.h").is_file() and \
            any(folder.glob("libmujoco.so.*")):
        return folder
    return None


#: Headers the ``pin`` wheel's prefix lacks unless the ``deploy`` extra installed them.
_HEADERS = {"include/eigen3/Eigen/Core": "cmeel-eigen",
            "include/urdfdom_headers/urdf_model/model.h": "cmeel-urdfdom-headers"}


def _check_headers(prefix: Path) -> None:
    """BuildUnavailable naming the packages whose headers the prefix lacks (a prefix other
    than a wheel's cmeel.prefix, e.g. a ROS install, is left to CMake)."""
    if prefix.name != "cmeel.prefix":
        return
    missing = [pkg for rel, pkg in _HEADERS.items() if not (prefix / rel).is_file()]
    if missing:
        raise BuildUnavailable(
            f"the pin wheel's prefix {prefix} lacks the headers of {', '.join(missing)} "
            "(build-only packages): pip install 'nfdi[deploy]'")


def _tool_versions() -> tuple[str, str]:
    """(cmake --version, the C++ compiler's --version), first lines; BuildUnavailable if
    either is missing."""
    cmake = shutil.which("cmake")
    if cmake is None:
        raise BuildUnavailable("cmake is not installed (apt-get install cmake, or pip install "
                               "cmake)")
    compiler = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++") or \
        shutil.which("clang++")
    if compiler is None:
        raise BuildUnavailable("no C++ compiler (c++, g++ or clang++; apt-get install g++)")

    def first_line(cmd: list[str]) -> str:
        out = subprocess.run(cmd, capture_output=True, text=True, check=False)
        return (out.stdout or out.stderr).splitlines()[0] if (out.stdout or out.stderr) else ""

    return first_line([cmake, "--version"]), first_line([compiler, "--version"])


def _digest(source: Path, prefix: Path, tools: tuple[str, ...]) -> str:
    """SHA-256 of the sources (paths and bytes), the tools' versions and the Pinocchio
    install (its prefix and its CMake package's version file)."""
    h = hashlib.sha256()
    for path in sorted(p for p in source.rglob("*") if p.is_file()
                       and "__pycache__" not in p.parts):
        h.update(path.relative_to(source).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    version = prefix / "lib" / "cmake" / "pinocchio" / "pinocchioConfigVersion.cmake"
    for item in (*tools, str(prefix.resolve()), version.read_text()):
        h.update(item.encode() + b"\0")
    return h.hexdigest()


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _finished(build: Path) -> CppBuild | None:
    record = build / _RECORD
    if not record.is_file():
        return None
    doc = json.loads(record.read_text())
    library = build / doc["library"]
    programs = {name: build / rel for name, rel in doc["programs"].items()}
    if not library.is_file() or not all(p.is_file() for p in programs.values()):
        return None
    return CppBuild(build, library, programs, doc["seconds"], True, doc["flags"])


def _run(cmd: list[str], log: Path) -> None:
    with open(log, "a") as out:
        out.write("$ " + " ".join(cmd) + "\n")
        out.flush()
        proc = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, check=False)
    if proc.returncode != 0:
        tail = "\n".join(log.read_text().splitlines()[-40:])
        raise BuildError(f"{' '.join(cmd[:2])} failed (exit {proc.returncode}); the log is "
                         f"{log}:\n{tail}")


def _flags(tree: Path) -> str:
    """The build type's compile flags, as the CMake cache of ``tree`` has them."""
    cache = (tree / "CMakeCache.txt").read_text()
    flags = " ".join(line.split("=", 1)[1] for line in cache.splitlines()
                     if line.startswith(("CMAKE_CXX_FLAGS:", "CMAKE_CXX_FLAGS_RELEASE:")))
    return f"{flags.strip()} -ffp-contract=off"


def _configured_mujoco(tree: Path) -> str | None:
    """NFDI_MUJOCO_DIR in the CMake cache of ``tree`` (None: no cache)."""
    cache = tree / "CMakeCache.txt"
    if not cache.is_file():
        return None
    for line in cache.read_text().splitlines():
        if line.startswith("NFDI_MUJOCO_DIR:"):
            return line.split("=", 1)[1]
    return ""


def _compile(tree: Path, source: Path, prefix: Path, tools: bool, jobs: int,
             mujoco: Path | None) -> None:
    """Configure ``tree`` (once, again when the MuJoCo folder changed) and build it: CMake
    and make recompile only what changed since the tree's last build (a first build compiles
    everything)."""
    configured = _configured_mujoco(tree)
    if configured is None and tree.exists():
        shutil.rmtree(tree)
    if configured != ("" if mujoco is None else str(mujoco)):
        tree.mkdir(parents=True, exist_ok=True)
        _run(["cmake", "-S", str(source), "-B", str(tree), f"-DCMAKE_PREFIX_PATH={prefix}",
              "-DCMAKE_BUILD_TYPE=Release", f"-DNFDI_DNF_TOOLS={'ON' if tools else 'OFF'}",
              f"-DNFDI_MUJOCO_DIR={'' if mujoco is None else mujoco}"],
             tree / "nfdi-build.log")
    _run(["cmake", "--build", str(tree), "-j", str(int(jobs))], tree / "nfdi-build.log")


def _publish(tree: Path, build: Path, record: dict) -> None:
    """Copy the library and the programs of ``tree`` into ``build`` (a new folder, renamed
    into place whole) with the build's record."""
    staging = build.with_name(f"{build.name}.tmp-{os.getpid()}")
    if staging.exists():
        shutil.rmtree(staging)
    staging.mkdir(parents=True)
    for rel in (record["library"], *record["programs"].values()):
        shutil.copy2(tree / rel, staging / rel)
    (staging / _RECORD).write_text(json.dumps(record, indent=1))
    if build.exists():
        shutil.rmtree(build)
    os.replace(staging, build)


def build_library(*, cache_dir: str | Path | None = None, jobs: int = 2,
                  tools: bool = True) -> CppBuild:
    """Build (or find built) the C++ DNF library and its test programs.

    A finished build is kept in ``cpp-<digest>`` (the digest of the sources, the tools, the
    Pinocchio install and ``tools``): a call with the same digest returns it without
    compiling. Compilation happens in one CMake tree per source folder (``cpp-tree-<key>``),
    so that after an edit only the changed files recompile.

    Args:
        cache_dir: where the builds live (default :func:`cache_root`).
        jobs: parallel compile jobs.
        tools: build the test and benchmark programs too.

    Raises:
        BuildUnavailable: no cmake, no C++ compiler, no Pinocchio CMake package, or the pin
            wheel without the deploy extra's Eigen and urdfdom headers.
        BuildError: CMake's configure or build failed (e.g. an Eigen configuration that differs
            from libpinocchio's; the message has the log's tail).
    """
    source = cpp_source_dir()
    prefix = pinocchio_prefix()
    _check_headers(prefix)
    versions = _tool_versions()
    mujoco = mujoco_dir()
    digest = _digest(source, prefix, (*versions, f"tools={tools}", f"mujoco={mujoco}"))
    tree_key = hashlib.sha256("\0".join(
        (str(source), str(prefix.resolve()), *versions, f"tools={tools}")).encode()).hexdigest()
    root = Path(cache_dir) if cache_dir is not None else cache_root()
    build = root / f"cpp-{digest[:16]}"
    tree = root / f"cpp-tree-{tree_key[:16]}"
    with _locked(root / f"cpp-{digest[:16]}.lock"):
        done = _finished(build)
        if done is not None:
            return done
        with _locked(root / f"cpp-tree-{tree_key[:16]}.lock"):
            start = time.perf_counter()
            _compile(tree, source, prefix, tools, jobs, mujoco)
            seconds = time.perf_counter() - start
            _publish(tree, build, {
                "digest": digest, "seconds": seconds, "library": "libnfdi_dnf.so",
                "programs": {name: name for name in (*(_PROGRAMS if tools else ()),
                                                     *((EXAMPLE,) if mujoco else ()))},
                "flags": _flags(tree), "tools": list(versions),
                "pinocchio_prefix": str(prefix), "tree": str(tree)})
        done = _finished(build)
        if done is None:
            raise BuildError(f"the build in {build} finished without its artifacts")
        return CppBuild(done.directory, done.library, done.programs, seconds, False, done.flags)
