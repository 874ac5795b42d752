"""Save and load sector models: one .npz file, arrays plus a JSON header.

The format (nfdi's one archive format: schema version, robot fingerprint and source, box, δ,
premises, arrays) is described in :mod:`nfdi.fuzzy.model_file`; save → load is bit-identical.
Models whose premises are arbitrary Python callables refuse to save (SerializationError).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from nfdi.fuzzy.model import SectorModel
from nfdi.fuzzy.model_file import SCHEMA, SCHEMA_VERSION, read_header, save_model

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot

__all__ = ["SCHEMA", "SCHEMA_VERSION", "load_model", "read_header", "save_model"]


def load_model(path: str | Path, robot: Robot | None = None) -> SectorModel:
    """Load a model saved by :func:`save_model`.

    Args:
        path: the .npz file.
        robot: the nominal robot to attach; default: rebuilt from the saved ``source``.

    Raises:
        SerializationError: not a model file, wrong schema version, corrupt content.
        ModelMismatchError: ``robot`` (or the rebuilt one) is not the robot the model was
            extracted from (fingerprints differ).
    """
    return SectorModel.load(path, robot=robot)
