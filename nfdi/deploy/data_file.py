"""The data directory of nfdi's C++ DNF library: what one arm's DNF controller is made of.

:func:`write_data_directory` writes, for a :class:`~nfdi.control.dnf.DNFController`, the two
files the C library (``nfdi/deploy/cpp``, ``nfdi_dnf_create``) reads — the format is
docs/src/deploy.md:

- ``dnf.json``: the format and its version, the DNF's ``LAW_VERSION``, the robot (name, joints,
  fingerprint, locked joints and their positions, the effort limits the law was told), every
  field of ``DNFGains.to_dict()`` and the resolved per-joint values (Λ, r_0, r, η, a, α_M, δ),
  the sector model's antecedents (rule structure, premise set, premise bounds, state box), the
  priors M_i^0, A_i^0, b_i^0 and the weights W_0 and Ŵ(0) as arrays (Ŵ(0) as the controller's
  reset makes it: numpy's generator is not reproduced in C++);
- ``robot.urdf``: the checked URDF text the robot was built from (``Robot.urdf_xml``:
  continuous joints already revolute), its SHA-256 in ``dnf.json``.

Floats are written by ``repr`` (the shortest text that reads back to the same double), so the C
library reads every number bit for bit.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.control.dnf import LAW_VERSION, DNFController
from nfdi.errors import ConfigError, SerializationError

__all__ = ["DATA_FILE", "EXTENSIONS", "FORMAT", "FORMAT_VERSION", "URDF_FILE", "data_document",
           "loop_effort_limit", "write_data_directory"]

FORMAT = "nfdi.deploy.dnf"
#: The format's version; the C library reads this version only (NFDI_DNF_FORMAT_VERSION).
FORMAT_VERSION = 2
DATA_FILE, URDF_FILE = "dnf.json", "robot.urdf"
#: The URDF text of the velocity estimate's robot (the one the DNF's physical priors were
#: fitted to: the arm's URDF; its perturbed inertias are in ``dnf.json``).
OBSERVER_URDF_FILE = "observer.urdf"


def _array(values: Any) -> dict[str, Any]:
    """{"shape": [...], "data": [...]}: a float array, row-major."""
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise SerializationError("the controller's arrays hold non-finite values")
    return {"shape": list(arr.shape), "data": arr.ravel().tolist()}


def _limits(values: Any) -> list[float | None]:
    """Effort limits as numbers, None where unlimited (inf)."""
    return [float(v) if np.isfinite(v) else None for v in np.asarray(values, dtype=float)]


#: The DNF's extensions beyond the paper's law that the data file has a field for: the
#: velocity estimate (theory.md §9.9: an extended-state observer on a robot model, no loop
#: latency) is implemented; ``predictor`` is reserved (null: the C library refuses any other
#: value, by the field's name).
EXTENSIONS = ("velocity_estimate", "predictor")


def _unwrap(controller: Any) -> tuple[Any, Any]:
    """(the DNFController, its VelocityEstimating or None); refuses the other wrappers."""
    from nfdi.control.own_model import RobotModel
    from nfdi.control.velocity_estimate import VelocityEstimating

    if type(controller) is VelocityEstimating and isinstance(controller.inner, DNFController):
        if controller.latency != 0.0:
            raise ConfigError(
                f"the DNF's velocity estimate is aligned to a loop latency of "
                f"{controller.latency} s: the C++ library implements the estimate without "
                f"latency and not the latency predictor; deploy the DNF without a latency")
        if not isinstance(controller.observer.model, RobotModel):
            raise ConfigError(
                f"the DNF's velocity estimate runs on {controller.observer.model.label!r} "
                f"({type(controller.observer.model).__name__}): the C++ library runs it on a "
                f"robot model only (velocity_estimate={{'model': 'robot'}}, the default with "
                f"physical priors)")
        return controller.inner, controller
    if any(isinstance(getattr(controller, attr, None), DNFController)
           for attr in ("inner", "controller", "wrapped")):
        raise ConfigError(
            f"the controller is a {type(controller).__name__} around the DNF (a latency "
            f"predictor?): the C++ library implements the DNF law and its velocity estimate "
            f"(format version {FORMAT_VERSION} reserves the field 'predictor' as null); "
            f"deploy the DNF without it")
    return controller, None


def _check_controller(controller: Any) -> None:
    if type(controller) is not DNFController:
        raise ConfigError(
            f"the C++ library implements nfdi's DNFController; got {type(controller).__name__} "
            "(a subclass may change the law): build the controller with "
            "DNFController(model, priors, gains) or ArmSetup(...).controller('dnf')")
    robot = controller.model.robot
    mods = robot.source.get("modifications") if isinstance(robot.source, dict) else None
    if mods:
        raise ConfigError(
            f"the controller's robot '{robot.name}' carries modifications {mods} that its URDF "
            "text does not (the C++ library builds the arm from the URDF): write the modified "
            "robot as a URDF and load that")


def _robot_urdf(robot: Any, urdf_file: str) -> dict[str, Any]:
    """The URDF file's name and SHA-256 and the locked joints of ``robot``."""
    return {"urdf": urdf_file,
            "urdf_sha256": hashlib.sha256(robot.urdf_xml.encode("utf-8")).hexdigest(),
            "locked_joints": [{"name": name, "position": list(pos)}
                              for name, pos in robot.locked_joint_positions.items()]}


def _estimate_document(estimating: Any, robot: Any) -> dict[str, Any]:
    """``velocity_estimate`` of ``dnf.json``: the observer's bandwidth and gains and its robot
    (URDF text, locked joints, every body's inertia: mass, centre of mass, 3 × 3 inertia about
    it, as the Robot holds them in memory, and its fingerprint)."""
    observer = estimating.observer
    model_robot = observer.model.robot
    if model_robot.urdf_xml != robot.urdf_xml or list(model_robot.joint_names) != list(
            robot.joint_names):
        raise ConfigError(
            f"the velocity estimate's robot '{model_robot.name}' is not built from the DNF's "
            f"URDF (the C++ library carries one URDF text per data directory)")
    inertias = [[float(body.mass), *np.asarray(body.lever, dtype=float).tolist(),
                 *np.asarray(body.inertia, dtype=float).ravel().tolist()]
                for body in list(model_robot.model.inertias)[1:]]
    l1, l2, l3 = observer.gains
    return {"kind": "extended-state observer", "bandwidth": observer.bandwidth,
            "gains": [l1, l2, l3], "torque_latency": estimating.latency,
            "model": {"kind": type(observer.model).__name__, "label": observer.model.label,
                      "name": model_robot.name, "fingerprint": model_robot.fingerprint,
                      **_robot_urdf(model_robot, OBSERVER_URDF_FILE),
                      "inertias": _array(inertias)}}


def _initial_weights(controller: DNFController) -> np.ndarray:
    """Ŵ(0) as the controller's reset makes it (W_0, or W_0 + its seeded noise), read from a
    fresh controller with the same model, priors and gains (the given one is not touched)."""
    model, n = controller.model, controller.n
    blocks = controller.prior_blocks
    priors = model.rules.with_consequents(blocks[:, :, :n], blocks[:, :, n : 3 * n],
                                          blocks[:, :, 3 * n])
    fresh = DNFController(model, priors, controller.gains, W0=controller.prior_weight,
                          allow_uncertified=True)
    fresh.reset(np.zeros(2 * n), np.zeros(2 * n))
    return fresh.weights


def data_document(controller: DNFController, *, effort_limit: Any = None) -> tuple[dict, str]:
    """The ``dnf.json`` document of ``controller`` and the URDF text it goes with.

    Args:
        controller: nfdi's DNF controller (``DNFController``, not a subclass), or the DNF
            behind its velocity estimate (``VelocityEstimating``, on a robot model, no
            latency: the DNF's default on an encoder that differences velocity).
        effort_limit: the effort limits (n,) the law is told; default the robot's URDF limits
            (inf: unlimited).

    Raises:
        ConfigError: not a DNFController, or a robot whose modifications its URDF text lacks.
        SerializationError: premises that cannot be saved (user callables).
    """
    controller, estimating = _unwrap(controller)
    _check_controller(controller)
    model = controller.model
    robot = model.robot
    n = controller.n
    try:
        premises = model.premises.spec()
    except SerializationError as exc:
        raise SerializationError(f"the C++ library cannot evaluate these premises: {exc}") from exc
    limits = robot.effort_limit if effort_limit is None else effort_limit
    if np.shape(limits) != (n,):
        raise ConfigError(f"effort_limit must have {n} entries (one per joint), got "
                          f"{np.shape(limits)}")
    res = controller.resolved
    blocks = controller.prior_blocks
    W0 = controller.prior_weight
    box = getattr(model, "box", None)
    urdf = robot.urdf_xml
    import pinocchio

    import nfdi

    doc = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "law_version": LAW_VERSION,
        "written_by": {"nfdi": nfdi.__version__, "pinocchio": pinocchio.__version__},
        "robot": {
            "name": robot.name, "n": n, "joint_names": list(robot.joint_names),
            "fingerprint": robot.fingerprint, **_robot_urdf(robot, URDF_FILE),
            "effort_limit": _limits(limits),
        },
        "delta": controller.delta,
        "gains": controller.gains.to_dict(),
        "resolved": {"lam": res.lam.tolist(), "r0": res.r0.tolist(), "r": res.r.tolist(),
                     "eta": res.eta.tolist(), "a": res.a.tolist(), "alpha_M": res.alpha_M,
                     "delta": res.delta},
        "model": {
            "structure": model.structure, "premises": premises,
            "premise_names": list(model.premise_names),
            "lower": np.asarray(model.rules.lower, dtype=float).tolist(),
            "upper": np.asarray(model.rules.upper, dtype=float).tolist(),
            "box": None if box is None else {"lower": box.lower.tolist(),
                                             "upper": box.upper.tolist()},
            "fingerprint": model.fingerprint,
        },
        "priors": {"M": _array(blocks[:, :, :n]), "A": _array(blocks[:, :, n : 3 * n]),
                   "b": _array(blocks[:, :, 3 * n])},
        "weights": {"W0": None if W0 is None else _array(W0),
                    "W_start": _array(_initial_weights(controller))},
        "velocity_estimate": None if estimating is None else _estimate_document(estimating,
                                                                                 robot),
        "predictor": None,
    }
    return doc, urdf


def loop_effort_limit(robot: Any, scenario: Any) -> np.ndarray:
    """The clip of nfdi's loop (n,): ``Scenario.effort_limit`` or the robot's URDF limits
    when the scenario saturates, inf otherwise (and where unlimited)."""
    if not scenario.saturate:
        return np.full(robot.n, np.inf)
    return np.array(scenario.effort_limits(robot.effort_limit), dtype=float)


def _atomic_write(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_data_directory(controller: DNFController, directory: str | Path, *,
                         effort_limit: Any = None) -> Path:
    """Write ``dnf.json`` and ``robot.urdf`` for ``controller`` into ``directory``.

    The directory is created if needed; the two files are replaced (each atomically). See
    :func:`data_document` for the arguments and the errors.

    Returns:
        The directory.

    Examples:
        >>> import tempfile
        >>> from nfdi import ArmSetup
        >>> from nfdi.deploy import write_data_directory
        >>> ctrl = ArmSetup.paper().controller("dnf", seed=0)
        >>> out = write_data_directory(ctrl, tempfile.mkdtemp())
        >>> sorted(p.name for p in out.iterdir())
        ['dnf.json', 'robot.urdf']
    """
    doc, urdf = data_document(controller, effort_limit=effort_limit)
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"'{out}' is a file, not a directory for the C++ library's data")
    out.mkdir(parents=True, exist_ok=True)
    _atomic_write(out / URDF_FILE, urdf.encode("utf-8"))
    if doc["velocity_estimate"] is not None:
        _atomic_write(out / OBSERVER_URDF_FILE, urdf.encode("utf-8"))
    text = json.dumps(doc, allow_nan=False, ensure_ascii=False, indent=None)
    _atomic_write(out / DATA_FILE, (text + "\n").encode("utf-8"))
    return out
