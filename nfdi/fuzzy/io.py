"""Save and load sector models: one .npz file, arrays plus a JSON header.

The header holds the schema version, the robot's name, fingerprint (hash of its dynamics
parameters and source) and ``source`` (so the robot can be rebuilt), the state box, δ, the
structure, the premise description, the extraction settings (tolerances, seed), α_M and the
certificate. Arrays are stored uncompressed as float64: save → load is bit-identical.
Models whose premises are arbitrary Python callables refuse to save (SerializationError).
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.errors import ConfigError, ModelMismatchError, SerializationError
from nfdi.fuzzy.box import StateBox
from nfdi.fuzzy.certificate import Certificate
from nfdi.fuzzy.model import AffineMaps, SectorModel
from nfdi.fuzzy.premises import premises_from_spec
from nfdi.fuzzy.rules import RuleBase

__all__ = ["SCHEMA", "SCHEMA_VERSION", "load_model", "read_header", "save_model"]

SCHEMA = "nfdi.fuzzy.SectorModel"
SCHEMA_VERSION = 1
_RULE_ARRAYS = ("lower", "upper", "M", "A", "b")


def _npz_path(path: str | Path) -> Path:
    path = Path(path)
    return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")


def save_model(model: SectorModel, path: str | Path) -> Path:
    """Write ``model`` to ``path`` (".npz" appended if missing); returns the path written.

    Raises:
        SerializationError: the premises are user callables, or the file cannot be written.
    """
    from nfdi import __version__

    premise_spec = model.premises.spec()  # raises SerializationError for callables
    robot = model.robot
    header = {
        "schema": SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "nfdi_version": __version__,
        "robot": {"name": robot.name, "n": int(robot.n), "fingerprint": robot.fingerprint,
                  "source": robot.source},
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
    try:
        text = json.dumps(header, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise SerializationError(f"model header is not JSON-serialisable: {exc}") from exc
    arrays = {"header": np.array(text)}
    for name in _RULE_ARRAYS:
        arrays[name] = getattr(model.rules, name)
    for name in AffineMaps.ARRAYS:
        arrays[f"affine_{name}"] = getattr(model.affine, name)
    out = _npz_path(path)
    try:
        with open(out, "wb") as fh:
            np.savez(fh, **arrays)
    except OSError as exc:
        raise SerializationError(f"cannot write model file '{out}': {exc}") from exc
    return out


def _open(path: str | Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    path = Path(path)
    if not path.is_file():
        raise SerializationError(f"model file '{path}' does not exist")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise SerializationError(f"'{path}' is not an nfdi model file (.npz): {exc}") from exc
    if "header" not in arrays:
        raise SerializationError(f"'{path}' has no nfdi header; not an nfdi model file")
    try:
        header = json.loads(str(arrays.pop("header")))
    except json.JSONDecodeError as exc:
        raise SerializationError(f"'{path}': corrupt header: {exc}") from exc
    if header.get("schema") != SCHEMA:
        raise SerializationError(
            f"'{path}' is not a sector model (schema {header.get('schema')!r})"
        )
    if header.get("schema_version") != SCHEMA_VERSION:
        raise SerializationError(
            f"'{path}' has schema version {header.get('schema_version')}; this nfdi reads "
            f"version {SCHEMA_VERSION} — re-extract the model"
        )
    return header, arrays


def read_header(path: str | Path) -> dict[str, Any]:
    """The JSON header of a model file (no robot needed)."""
    return _open(path)[0]


def load_model(path: str | Path, robot: Any = None) -> SectorModel:
    """Load a model saved by :func:`save_model`.

    Args:
        path: the .npz file.
        robot: the nominal robot to attach; default: rebuilt from the saved ``source``.

    Raises:
        SerializationError: not a model file, wrong schema version, corrupt content.
        ModelMismatchError: ``robot`` (or the rebuilt one) is not the robot the model was
            extracted from (fingerprints differ).
    """
    header, arrays = _open(path)
    saved = header["robot"]
    if robot is None:
        from nfdi.robot import Robot

        try:
            robot = Robot.from_source(saved["source"])
        except Exception as exc:
            raise SerializationError(
                f"'{path}': cannot rebuild robot '{saved['name']}' from its saved source: {exc}; "
                "pass robot=..."
            ) from exc
    if robot.fingerprint != saved["fingerprint"]:
        raise ModelMismatchError(
            f"model file '{path}' was extracted from robot '{saved['name']}' (fingerprint "
            f"{saved['fingerprint']}), not from robot '{robot.name}' (fingerprint "
            f"{robot.fingerprint}); re-extract the model for this robot"
        )
    try:
        premises = premises_from_spec(header["premises"], robot)
        rules = RuleBase(premises, arrays["lower"], arrays["upper"], header["structure"],
                         arrays["M"], arrays["A"], arrays["b"], meta={"kind": "exact"})
        affine = AffineMaps(**{k: arrays[f"affine_{k}"] for k in AffineMaps.ARRAYS})
        box = StateBox.from_json(header["box"])
        cert = header.get("certificate")
        return SectorModel(
            robot=robot, box=box, delta=float(header["delta"]), premises=premises, rules=rules,
            affine=affine, structure=header["structure"],
            alpha_M_estimate=float(header["alpha_M_estimate"]),
            alpha_M_joints=None if header.get("alpha_M_joints") is None else
            np.asarray(header["alpha_M_joints"], dtype=float),
            certificate=Certificate.from_json(cert) if cert else None,
            settings=dict(header.get("settings", {})), info=dict(header.get("info", {})),
        )
    except (KeyError, ConfigError, TypeError) as exc:
        raise SerializationError(f"'{path}': corrupt model file: {exc!r}") from exc
