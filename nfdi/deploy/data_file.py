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
FORMAT_VERSION = 1
DATA_FILE, URDF_FILE = "dnf.json", "robot.urdf"


def _array(values: Any) -> dict[str, Any]:
    """{"shape": [...], "data": [...]}: a float array, row-major."""
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise SerializationError("the controller's arrays hold non-finite values")
    return {"shape": list(arr.shape), "data": arr.ravel().tolist()}


def _limits(values: Any) -> list[float | None]:
    """Effort limits as numbers, None where unlimited (inf)."""
    return [float(v) if np.isfinite(v) else None for v in np.asarray(values, dtype=float)]


#: The DNF's extensions beyond the paper's law that the data file reserves a field for (null
#: in format version 1: the C library refuses any other value, by the field's name).
EXTENSIONS = ("velocity_estimate", "predictor")


def _wrapped_dnf(controller: Any) -> bool:
    """Whether ``controller`` is another controller around a DNFController (a velocity
    estimate or a predictor in front of it)."""
    return any(isinstance(getattr(controller, attr, None), DNFController)
               for attr in ("inner", "controller", "wrapped"))


def _check_controller(controller: Any) -> None:
    if _wrapped_dnf(controller):
        raise ConfigError(
            f"the controller is a {type(controller).__name__} around the DNF (a velocity "
            f"estimate or a latency predictor): the C++ library implements the DNF law alone "
            f"(format version {FORMAT_VERSION} reserves the fields {', '.join(EXTENSIONS)} as "
            f"null); deploy the DNF without it")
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
        controller: nfdi's DNF controller (``DNFController``, not a subclass).
        effort_limit: the effort limits (n,) the law is told; default the robot's URDF limits
            (inf: unlimited).

    Raises:
        ConfigError: not a DNFController, or a robot whose modifications its URDF text lacks.
        SerializationError: premises that cannot be saved (user callables).
    """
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
            "fingerprint": robot.fingerprint, "urdf": URDF_FILE,
            "urdf_sha256": hashlib.sha256(urdf.encode("utf-8")).hexdigest(),
            "locked_joints": [{"name": name, "position": list(pos)}
                              for name, pos in robot.locked_joint_positions.items()],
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
        "velocity_estimate": None,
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
    text = json.dumps(doc, allow_nan=False, ensure_ascii=False, indent=None)
    _atomic_write(out / DATA_FILE, (text + "\n").encode("utf-8"))
    return out
