"""The data directory of nfdi's C++ DNF library: what one arm's DNF controller is made of.

:func:`write_data_directory` writes, for a :class:`~nfdi.control.dnf.DNFController`, the two
files the C library (``nfdi/deploy/cpp``, ``nfdi_dnf_create``) reads — the format is
docs/src/deploy.md:

- ``dnf.json``: the format and its version, the DNF's ``LAW_VERSION``, the robot (name, joints,
  fingerprint, locked joints and their positions, the effort limits the law was told), every
  field of ``DNFGains.to_dict()`` and the resolved per-joint values (Λ, r_0, r, η, a, α_M, δ),
  the sector model's antecedents (rule structure, premise set, premise bounds, state box), the
  priors M_i^0, A_i^0, b_i^0 and the weights W_0 and Ŵ(0) as arrays (Ŵ(0) as the controller's
  reset makes it: numpy's generator is not reproduced in C++), and the extensions the DNF
  runs (``velocity_estimate``, ``predictor``: null when it does not, else their settings and
  the robot their own model runs on, with its per-body inertias and fingerprint);
- ``robot.urdf``: the checked URDF text the robot was built from (``Robot.urdf_xml``:
  continuous joints already revolute), its SHA-256 in ``dnf.json``; ``observer.urdf`` and
  ``predictor.urdf`` the URDF text of the velocity estimate's and the latency predictor's robot
  when the DNF runs them.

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

__all__ = ["DATA_FILE", "EXTENSIONS", "FORMAT", "FORMAT_VERSION", "OBSERVER_URDF_FILE",
           "PREDICTOR_URDF_FILE", "URDF_FILE", "data_document",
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


#: The DNF's extensions beyond the paper's law that the data file has a field for (null: not
#: run): the velocity estimate (theory.md §9.9: an extended-state observer on a robot model,
#: its torques aligned to the loop latency the DNF is told) and the latency predictor
#: (theory.md §9.10: the state predictor on a robot model).
EXTENSIONS = ("velocity_estimate", "predictor")
#: The URDF text of the latency predictor's robot (as the observer's: the arm's URDF; its
#: perturbed inertias are in ``dnf.json``).
PREDICTOR_URDF_FILE = "predictor.urdf"


def _unwrap(controller: Any) -> tuple[Any, Any, Any]:
    """(the DNFController, its VelocityEstimating or None, its Predicting or None): the DNF
    behind its velocity estimate (outermost) and its latency predictor, each optional; refuses
    the other wrappers and the models the C++ library does not run."""
    from nfdi.control.latency_predictor import Predicting
    from nfdi.control.velocity_estimate import VelocityEstimating

    estimating = predicting = None
    if type(controller) is VelocityEstimating:
        _check_robot_model(controller.observer.model, "velocity estimate",
                           "velocity_estimate={'model': 'robot'}")
        estimating, controller = controller, controller.inner
    if type(controller) is Predicting:
        _check_robot_model(controller.predictor.model, "latency predictor",
                           "latency_model='robot'")
        predicting, controller = controller, controller.inner
    if type(controller) is not DNFController and any(
            isinstance(getattr(controller, attr, None), DNFController)
            for attr in ("inner", "controller", "wrapped")):
        raise ConfigError(
            f"the controller is a {type(controller).__name__} around the DNF: the C++ library "
            f"implements the DNF law, its velocity estimate and its latency predictor; deploy "
            f"the DNF without it")
    return controller, estimating, predicting


def _check_robot_model(model: Any, what: str, option: str) -> None:
    """ConfigError unless the ``what``'s own model is a robot (the C++ library runs no rule
    model)."""
    from nfdi.control.own_model import RobotModel

    if not isinstance(model, RobotModel):
        raise ConfigError(
            f"the DNF's {what} runs on {model.label!r} ({type(model).__name__}): the C++ "
            f"library runs it on a robot model only ({option}, the default with physical "
            f"priors)")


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


def _own_robot_document(model: Any, robot: Any, urdf_file: str, what: str) -> dict[str, Any]:
    """``model`` of a velocity estimate or a latency predictor: its kind and label and its
    robot (URDF text, locked joints, every body's inertia: mass, centre of mass, 3 × 3 inertia
    about it, as the Robot holds them in memory, and its fingerprint)."""
    model_robot = model.robot
    if model_robot.urdf_xml != robot.urdf_xml or list(model_robot.joint_names) != list(
            robot.joint_names):
        raise ConfigError(
            f"the {what}'s robot '{model_robot.name}' is not built from the DNF's URDF (the "
            f"C++ library builds it from the DNF's URDF text and the file's inertias)")
    inertias = [[float(body.mass), *np.asarray(body.lever, dtype=float).tolist(),
                 *np.asarray(body.inertia, dtype=float).ravel().tolist()]
                for body in list(model_robot.model.inertias)[1:]]
    return {"kind": type(model).__name__, "label": model.label, "name": model_robot.name,
            "fingerprint": model_robot.fingerprint, **_robot_urdf(model_robot, urdf_file),
            "inertias": _array(inertias)}


def _estimate_document(estimating: Any, robot: Any) -> dict[str, Any]:
    """``velocity_estimate`` of ``dnf.json``: the observer's bandwidth and gains and its robot
    (:func:`_own_robot_document`)."""
    observer = estimating.observer
    l1, l2, l3 = observer.gains
    return {"kind": "extended-state observer", "bandwidth": observer.bandwidth,
            "gains": [l1, l2, l3], "torque_latency": estimating.latency,
            "model": _own_robot_document(observer.model, robot, OBSERVER_URDF_FILE,
                                         "velocity estimate")}


def _predictor_document(predicting: Any, robot: Any) -> dict[str, Any]:
    """``predictor`` of ``dnf.json``: the latency L the DNF is told, its split L = d δ + ρ, the
    horizon and torques the prediction uses, and its robot (:func:`_own_robot_document`)."""
    predictor = predicting.predictor
    config = predictor.config()
    return {"kind": config["kind"], "latency": predictor.latency,
            "periods": predictor.periods, "remainder": predictor.remainder,
            "horizon": config["horizon"], "torques": config["torques"],
            "model": _own_robot_document(predictor.model, robot, PREDICTOR_URDF_FILE,
                                         "latency predictor")}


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
        controller: nfdi's DNF controller (``DNFController``, not a subclass), the DNF
            behind its velocity estimate (``VelocityEstimating``, on a robot model: the
            DNF's default on an encoder that differences velocity), behind its latency
            predictor (``Predicting``, on a robot model: ``dnf+pred``), or behind both (the
            estimate outermost: ``dnf+pred`` on an encoder with a latency).
        effort_limit: the effort limits (n,) the law is told; default the robot's URDF limits
            (inf: unlimited).

    Raises:
        ConfigError: not a DNFController, or a robot whose modifications its URDF text lacks.
        SerializationError: premises that cannot be saved (user callables).
    """
    controller, estimating, predicting = _unwrap(controller)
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
        "predictor": None if predicting is None else _predictor_document(predicting, robot),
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
    if doc["predictor"] is not None:
        _atomic_write(out / PREDICTOR_URDF_FILE, urdf.encode("utf-8"))
    text = json.dumps(doc, allow_nan=False, ensure_ascii=False, indent=None)
    _atomic_write(out / DATA_FILE, (text + "\n").encode("utf-8"))
    return out
