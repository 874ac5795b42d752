"""``nfdi deploy``: a CMake project for one arm's DNF controller, with a closed loop against
MuJoCo's C API (docs/src/real-arm.md).

:func:`write_project` writes into ``out``:

- ``CMakeLists.txt``: the C library (``nfdi_dnf/``, a copy of the sources shipped in
  ``nfdi/deploy/cpp``) against any Pinocchio 4.x that ``find_package(pinocchio)`` finds, the
  example ``nfdi_dnf_mujoco_loop`` (MuJoCo's folder: ``NFDI_MUJOCO_DIR``, default the mujoco
  wheel nfdi ran with), install rules for the library, its headers, the example and the data;
- ``data/``: the controller's data directory (:func:`~nfdi.deploy.write_data_directory`);
- ``example/``: the arm's MuJoCo model (:func:`mujoco_model_text`), the task reference
  sampled at the control instants (``reference.csv``) and the loop file (``loop.cfg``: x(0),
  δ, the plant step, the soft start's T_s, the actuators' clip, the measurement latency L);
- ``README.md`` (how to build against the venv or another Pinocchio, what the RUNPATH means)
  and ``nfdi-deploy.json`` (the nfdi, Pinocchio and MuJoCo versions it was written with).
"""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.deploy.build import cpp_source_dir, mujoco_dir, pinocchio_prefix
from nfdi.deploy.data_file import data_document, loop_effort_limit, write_data_directory
from nfdi.deploy.project_text import cmake_text, readme_text
from nfdi.errors import ConfigError, ModelMismatchError

__all__ = ["DEPLOYABLE", "RECORD", "deploy_scenario", "mujoco_model_text", "write_project"]

#: The controller names nfdi deploy implements (the C library's law; ``dnf+obs``: the DNF
#: behind its velocity estimate, docs/src/theory.md §9.9, for an encoder that differences
#: velocity; ``dnf+pred``: the DNF told the loop's measurement latency (``latency=``), behind
#: its latency predictor, §9.10).
DEPLOYABLE = ("dnf", "dnf+obs", "dnf+pred")
RECORD = "nfdi-deploy.json"
#: Controllers that need the loop's latency L > 0 (they are told it).
_TOLD_LATENCY = ("dnf+pred",)
#: MuJoCo model fields compared with nfdi's MuJoCo plant (bit for bit).
_MODEL_FIELDS = ("body_mass", "body_inertia", "body_ipos", "body_iquat", "body_pos",
                 "body_quat", "jnt_axis", "jnt_limited", "dof_damping", "dof_armature",
                 "dof_frictionloss")
_OPTION_FIELDS = ("gravity", "integrator", "disableflags", "enableflags")


def check_controller_name(name: str, latency: float = 0.0) -> None:
    """ConfigError (one line, naming it) unless the C library implements ``name`` (and, for
    ``dnf+pred``, the loop's measurement latency ``latency`` > 0 is given: the latency the DNF
    is told)."""
    if name in _TOLD_LATENCY and not latency > 0:
        raise ConfigError(f"controller {name!r} is the DNF told the loop's measurement latency: "
                          f"give it (--latency L, in seconds, > 0)")
    if name in DEPLOYABLE:
        return
    raise ConfigError(f"controller {name!r}: the C++ library implements the DNF law only; "
                      f"deploy one of {', '.join(DEPLOYABLE)}")


def deploy_scenario(arm: Any, duration: float, latency: float = 0.0) -> Any:
    """The project's scenario: the arm's, over ``duration``, with the measurement latency L."""
    return arm.scenario(duration, measurement_latency=float(latency)) if latency else \
        arm.scenario(duration)


def check_out(out: Path, force: bool) -> None:
    """ConfigError unless ``out`` is absent, an empty folder, or ``force`` is given."""
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out} is a file, not a folder for the project")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise ConfigError(f"--out {out} exists and is not empty: choose another folder, or "
                          "--force to replace the project's files in it")


def mujoco_model_text(robot: Any, plant_step: float) -> str:
    """The arm as nfdi's MuJoCo plant builds it (:func:`nfdi.sim.mujoco_plant.mujoco_xml`),
    in a file MuJoCo's C API loads alone: the URDF with MuJoCo's ``<mujoco>`` extension
    carrying the plant's options (RK4, contacts and auto-reset off, the robot's gravity, the
    plant step) and without joint ranges (the plant turns limits off).

    Not MuJoCo's own MJCF writer: it rounds numbers to 6 significant digits (3.2e-7 kg·m² on
    a UR5 inertia), and the example must simulate the plant nfdi's Python loop simulates.
    """
    from nfdi.sim.mujoco_plant import mujoco_xml

    root = ET.fromstring(mujoco_xml(robot))
    ext = root.find("mujoco")
    gravity = " ".join(repr(float(v)) for v in robot.gravity_vector)
    option = ET.SubElement(ext, "option", {"integrator": "RK4", "gravity": gravity,
                                           "timestep": repr(float(plant_step))})
    ET.SubElement(option, "flag", {"contact": "disable", "autoreset": "disable"})
    for limit in root.iter("limit"):
        for bound in ("lower", "upper"):
            limit.attrib.pop(bound, None)
    return ET.tostring(root, encoding="unicode") + "\n"


def _check_model(robot: Any, text: str) -> None:
    """ModelMismatchError unless MuJoCo compiles ``text`` to nfdi's MuJoCo plant's model."""
    import mujoco

    from nfdi.sim.mujoco_plant import MuJoCoPlant

    try:
        ours = mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:  # MuJoCo's compiler errors
        raise ModelMismatchError(f"robot {robot.name!r}: MuJoCo cannot compile the example's "
                                 f"model: {' '.join(str(exc).split())}") from None
    plant = MuJoCoPlant(robot).model
    for name in _MODEL_FIELDS:
        if not np.array_equal(getattr(ours, name), getattr(plant, name)):
            raise ModelMismatchError(f"robot {robot.name!r}: the example's MuJoCo model "
                                     f"differs from nfdi's MuJoCo plant in {name}")
    for name in _OPTION_FIELDS:
        if not np.array_equal(getattr(ours.opt, name), getattr(plant.opt, name)):
            raise ModelMismatchError(f"robot {robot.name!r}: the example's MuJoCo options "
                                     f"differ from nfdi's MuJoCo plant in {name}")


def _reference_csv(scenario: Any, n: int) -> str:
    """t, q_d, q̇_d at t_k = k δ, k = 0..K, as nfdi's loop samples them (repr: bit for bit)."""
    t = np.arange(scenario.n_steps + 1) * scenario.delta
    q, qd, _ = scenario.reference.sample(t)
    header = ",".join(["t", *(f"q{l}" for l in range(n)), *(f"qd{l}" for l in range(n))])
    rows = [",".join(repr(float(v)) for v in (t[k], *q[k], *qd[k])) for k in range(t.size)]
    return "\n".join([header, *rows]) + "\n"


def _loop_file(robot: Any, scenario: Any, model_file: str) -> str:
    """example/loop.cfg: what nfdi_dnf_mujoco_loop reads (examples/mujoco_loop.cpp)."""
    effort = loop_effort_limit(robot, scenario)

    def values(v: Any) -> str:
        return " ".join("inf" if not np.isfinite(x) else repr(float(x)) for x in v)

    return "\n".join([
        f"# nfdi_dnf_mujoco_loop's loop file for {robot.name} (written by nfdi deploy); paths",
        "# relative to this file; effort_limit: the actuators' clip (inf: none)",
        f"model {model_file}", "data ../data", "reference reference.csv",
        "joints " + " ".join(robot.joint_names),
        f"delta {scenario.delta!r}", f"plant_step {scenario.plant_step!r}",
        f"soft_start {scenario.soft_start!r}", f"latency {scenario.measurement_latency!r}",
        f"x0 {values(scenario.x0)}", f"effort_limit {values(effort)}", ""])


def _versions() -> dict[str, str]:
    import mujoco
    import pinocchio

    import nfdi

    return {"nfdi": nfdi.__version__, "pinocchio": pinocchio.__version__,
            "mujoco": mujoco.__version__}


def _copy_sources(out: Path) -> None:
    target = out / "nfdi_dnf"
    if target.exists():
        shutil.rmtree(target)
    shutil.copytree(cpp_source_dir(), target, ignore=shutil.ignore_patterns("__pycache__"))


def write_project(arm: Any, out: str | Path, *, controller: str = "dnf", seed: int | None = None,
                  duration: float = 10.0, latency: float = 0.0, force: bool = False) -> Path:
    """Write the CMake project of ``arm``'s DNF controller into ``out`` (module docstring).

    Args:
        arm: an :class:`~nfdi.study.setup.ArmSetup` (its δ, gains, priors, reference, x(0) and
            soft start are the project's).
        out: the project folder (absent or empty, unless ``force``).
        controller: a registered controller name the C library implements (:data:`DEPLOYABLE`).
        seed: the controller's seed (default the arm's).
        duration: the example's run length T (s): the reference is sampled over [0, T].
        latency: the loop's measurement latency L (s, a multiple of the arm's plant step):
            ``Scenario.measurement_latency`` of the example's loop, the latency ``dnf+pred``
            is told (it needs L > 0).
        force: write into a non-empty ``out`` (the project's files are replaced).

    Returns:
        The project folder.

    Raises:
        ConfigError: a controller the library does not implement, a non-empty ``out``
            without ``force``, mujoco not installed, or what the data file refuses (a robot
            with in-memory modifications).
        SerializationError: premises the library cannot evaluate.
        ModelMismatchError: the example's MuJoCo model is not nfdi's MuJoCo plant.
    """
    check_controller_name(controller, latency)
    out = Path(out)
    check_out(out, force)
    if mujoco_dir() is None:
        raise ConfigError('nfdi deploy writes a MuJoCo example: pip install "nfdi[mujoco]"')
    robot = arm.robot
    scenario = deploy_scenario(arm, duration, latency)
    ctrl = arm.controller(controller, seed=seed, scenario=scenario)
    effort = loop_effort_limit(robot, scenario)
    data_document(ctrl, effort_limit=effort)  # what the library cannot build, refused first
    model_file = f"{robot.name}.mujoco.urdf"
    model_text = mujoco_model_text(robot, scenario.plant_step)
    _check_model(robot, model_text)
    out.mkdir(parents=True, exist_ok=True)
    write_data_directory(ctrl, out / "data", effort_limit=effort)
    example = out / "example"
    example.mkdir(exist_ok=True)
    (example / model_file).write_text(model_text)
    (example / "reference.csv").write_text(_reference_csv(scenario, robot.n))
    (example / "loop.cfg").write_text(_loop_file(robot, scenario, model_file))
    _copy_sources(out)
    record = {"arm": robot.name, "fingerprint": robot.fingerprint, "controller": controller,
              "seed": arm.seed if seed is None else seed, "delta": scenario.delta,
              "duration": scenario.duration, "soft_start": scenario.soft_start,
              "latency": scenario.measurement_latency,
              "written_with": _versions(), "pinocchio_prefix": str(pinocchio_prefix()),
              "mujoco_dir": str(mujoco_dir())}
    (out / RECORD).write_text(json.dumps(record, indent=1) + "\n")
    (out / "CMakeLists.txt").write_text(cmake_text(robot.name, mujoco_dir()))
    (out / "README.md").write_text(readme_text(record))
    return out
