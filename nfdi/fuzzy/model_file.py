"""The file format of sector models: one .npz file, arrays plus a JSON header.

The file format is nfdi's one archive format (:mod:`nfdi._archive`, shared with Results). The
header holds the schema version, the robot's name, fingerprint (hash of its dynamics
parameters) and ``source`` (so the robot can be rebuilt), the state box, δ, the structure, the
premise description, the extraction settings (tolerances, seed), α_M and the certificate.
Arrays are stored uncompressed as float64: save → load is bit-identical. Models whose premises
are arbitrary Python callables refuse to save (SerializationError). Files of schema 1 (header
entry ``header``) still load; files without ``robot.fingerprint_kind = "dynamics"`` are checked
against the fingerprint they were saved with (source and inertial parameters).

This module knows the format, not the :class:`~nfdi.fuzzy.model.SectorModel` class:
:func:`read_model` returns the model's fields, from which ``SectorModel.load`` builds it
(:mod:`nfdi.fuzzy.io` is the public face: ``save_model``, ``load_model``, ``read_header``).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._archive import read_archive, write_archive
from nfdi.errors import ConfigError, ModelMismatchError, SerializationError
from nfdi.fuzzy.box import StateBox
from nfdi.fuzzy.certificate import Certificate
from nfdi.fuzzy.fitting import AffineMaps
from nfdi.fuzzy.premises import premises_from_spec
from nfdi.fuzzy.rules import RuleBase

if TYPE_CHECKING:  # annotations only
    from nfdi.fuzzy.model import SectorModel
    from nfdi.robot import Robot

__all__ = ["SCHEMA", "SCHEMA_VERSION", "read_header", "read_model", "save_model"]

SCHEMA = "nfdi.fuzzy.SectorModel"
#: 2: the shared archive format (header entry ``__header__``, key ``format``).
SCHEMA_VERSION = 2
_RULE_ARRAYS = ("lower", "upper", "M", "A", "b")


def _npz_path(path: str | Path) -> Path:
    path = Path(path)
    return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")


def save_model(model: SectorModel, path: str | Path) -> Path:
    """Write ``model`` to ``path`` (".npz" appended if missing); returns the path written.

    Raises:
        SerializationError: the premises are user callables, or the file cannot be written.
    """
    premise_spec = model.premises.spec()  # raises SerializationError for callables
    robot = model.robot
    header = {
        "robot": {"name": robot.name, "n": int(robot.n), "fingerprint": robot.fingerprint,
                  "fingerprint_kind": "dynamics", "source": robot.source},
        "box": model.box.to_json(),
        "delta": model.delta,
        "structure": model.structure,
        "premises": premise_spec,
        "premise_names": list(model.premise_names),
        "alpha_M_estimate": model.alpha_M_estimate,
        "alpha_M_joints": None if model.alpha_M_joints is None else
        [float(v) for v in model.alpha_M_joints],
        "certificate": model.certificate.to_json() if model.certificate else None,
        "settings": model.settings,
        "info": model.info,
    }
    arrays = {name: getattr(model.rules, name) for name in _RULE_ARRAYS}
    for name in AffineMaps.ARRAYS:
        arrays[f"affine_{name}"] = getattr(model.affine, name)
    return write_archive(_npz_path(path), SCHEMA, SCHEMA_VERSION, header, arrays,
                         allow_nan=False)


def _open(path: str | Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    return read_archive(path, SCHEMA, SCHEMA_VERSION, what="sector model")


def _number(header: dict[str, Any], key: str, path: Path, *, positive: bool = False) -> float:
    """A finite number field of the header (> 0 with ``positive``), or SerializationError."""
    value = header.get(key)
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or (positive and value <= 0):
        need = "a finite number > 0" if positive else "a finite number"
        raise SerializationError(f"'{path}': header field '{key}' = {value!r} is not {need}; "
                                 "the file is corrupt — re-extract the model")
    return float(value)


def _saved_robot(header: dict[str, Any], path: Path) -> dict[str, Any]:
    saved = header.get("robot")
    if not (isinstance(saved, dict) and isinstance(saved.get("name"), str)
            and isinstance(saved.get("fingerprint"), str)):
        raise SerializationError(f"'{path}': header field 'robot' = {saved!r} lacks the robot's "
                                 "name and fingerprint; the file is corrupt — re-extract")
    return saved


def read_header(path: str | Path) -> dict[str, Any]:
    """The JSON header of a model file (no robot needed)."""
    return _open(path)[0]


def _source_fingerprint(robot: Any) -> str:
    """The fingerprint files saved before ``fingerprint_kind`` were written with.

    SHA-256 of the robot's source (without modifications), inertial parameters and gravity.
    """
    h = hashlib.sha256()
    h.update(json.dumps({k: v for k, v in robot.source.items() if k != "modifications"},
                        sort_keys=True).encode())
    h.update(np.round(robot.inertial_parameters(), 12).tobytes())
    h.update(robot.gravity_vector.tobytes())
    return h.hexdigest()[:16]


def read_model(path: str | Path, robot: Robot | None = None) -> dict[str, Any]:
    """The fields of the model in ``path``: the keyword arguments of ``SectorModel``.

    ``robot`` is attached after its fingerprint is checked, or rebuilt from the saved source
    when None; :func:`nfdi.fuzzy.io.load_model` (which builds the model from these fields)
    documents the arguments and the errors.
    """
    path = Path(path)
    header, arrays = _open(path)
    saved = _saved_robot(header, path)
    if robot is None:
        from nfdi.robot import Robot

        try:
            robot = Robot.from_source(saved.get("source"))
        except Exception as exc:
            raise SerializationError(
                f"'{path}': cannot rebuild robot '{saved['name']}' from its saved source: {exc}; "
                "pass robot=..."
            ) from exc
    mine = (robot.fingerprint if saved.get("fingerprint_kind") == "dynamics"
            else _source_fingerprint(robot))
    if mine != saved["fingerprint"]:
        raise ModelMismatchError(
            f"model file '{path}' was extracted from robot '{saved['name']}' (fingerprint "
            f"{saved['fingerprint']}), not from robot '{robot.name}' (fingerprint "
            f"{mine}); re-extract the model for this robot"
        )
    delta = _number(header, "delta", path, positive=True)
    alpha = _number(header, "alpha_M_estimate", path, positive=True)
    try:
        premises = premises_from_spec(header["premises"], robot)
        rules = RuleBase(premises, arrays["lower"], arrays["upper"], header["structure"],
                         arrays["M"], arrays["A"], arrays["b"], meta={"kind": "exact"})
        affine = AffineMaps(**{k: arrays[f"affine_{k}"] for k in AffineMaps.ARRAYS})
        box = StateBox.from_json(header["box"])
        cert = header.get("certificate")
        return dict(
            robot=robot, box=box, delta=delta, premises=premises, rules=rules,
            affine=affine, structure=header["structure"], alpha_M_estimate=alpha,
            alpha_M_joints=None if header.get("alpha_M_joints") is None else
            np.asarray(header["alpha_M_joints"], dtype=float),
            certificate=Certificate.from_json(cert) if cert else None,
            settings=dict(header.get("settings", {})), info=dict(header.get("info", {})),
        )
    except (KeyError, ConfigError, TypeError, ValueError, AttributeError) as exc:
        raise SerializationError(f"'{path}': corrupt model file: {exc!r}; re-extract the "
                                 "model") from exc
