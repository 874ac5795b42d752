"""The one file format nfdi saves: a NumPy ``.npz`` archive of arrays plus a JSON header.

The header is the archive entry ``__header__``, a JSON object with at least ``format`` (what
the file holds, e.g. ``"nfdi.sim.Result"``), ``schema_version`` (an int, per format) and
``nfdi_version``. Arrays are plain numeric/bool ``.npy`` entries; pickles are never read.

Reading checks everything a damaged or foreign file can get wrong — missing, empty, not a zip,
a single ``.npy`` array, a flipped byte (zip CRC, zlib), no header, a header that is not a
JSON object, another format, a newer schema — and raises :class:`SerializationError` naming
the file. Files written before the format was shared (sector models of schema 1 kept their
header in the entry ``header`` under the key ``schema``) are read too.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.errors import SerializationError

__all__ = ["HEADER_ENTRY", "read_archive", "write_archive"]

HEADER_ENTRY = "__header__"
_LEGACY_HEADER_ENTRY = "header"  # sector models of schema 1


def write_archive(path: str | Path, fmt: str, version: int, header: dict[str, Any],
                  arrays: dict[str, np.ndarray], *, compress: bool = False,
                  allow_nan: bool = True) -> Path:
    """Write ``arrays`` and the JSON ``header`` (with format and version) to ``path``.

    Args:
        path: the file, written as named.
        fmt: the ``format`` key, e.g. ``"nfdi.fuzzy.SectorModel"``.
        version: the format's schema version.
        header: further JSON-serialisable header fields.
        arrays: the arrays to store (no ``__header__`` among them).
        compress: deflate the entries (``np.savez_compressed``).
        allow_nan: allow NaN/inf in the header (non-strict JSON, as Python's ``json``).

    Returns:
        The path written.

    Raises:
        SerializationError: the header is not JSON-serialisable or the file cannot be written.
    """
    from nfdi import __version__

    path = Path(path)
    full = {"format": fmt, "schema_version": int(version), "nfdi_version": __version__, **header}
    try:
        text = json.dumps(full, allow_nan=allow_nan)
    except (TypeError, ValueError) as exc:
        raise SerializationError(f"{path}: the header is not JSON-serialisable: {exc}") from exc
    entries = {**arrays, HEADER_ENTRY: np.array(text)}
    save = np.savez_compressed if compress else np.savez
    try:
        with open(path, "wb") as fh:
            save(fh, **entries)
    except OSError as exc:
        raise SerializationError(f"cannot write '{path}': {exc}") from exc
    return path


def read_archive(path: str | Path, fmt: str, version: int, *, what: str
                 ) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The header and arrays of a file written by :func:`write_archive` (or a legacy one).

    Args:
        path: the file.
        fmt: the expected ``format``.
        version: the newest schema version this nfdi reads.
        what: what the file should be, for messages (e.g. ``"sector model"``).

    Returns:
        (header, arrays): the header dict and every other entry, read eagerly.

    Raises:
        SerializationError: naming the file, for any of the faults of the module docstring.
    """
    path = Path(path)
    entries = _read_entries(path, what)
    raw = entries.pop(HEADER_ENTRY, None)
    if raw is None:
        raw = entries.pop(_LEGACY_HEADER_ENTRY, None)
    if raw is None or raw.dtype.kind != "U" or raw.ndim != 0:
        raise SerializationError(f"'{path}' is an .npz archive but not an nfdi {what} (no "
                                 f"{HEADER_ENTRY} entry holding a JSON text)")
    try:
        header = json.loads(str(raw))
    except ValueError as exc:
        raise SerializationError(f"'{path}': the {what} header is not JSON: {exc}") from exc
    if not isinstance(header, dict):
        raise SerializationError(f"'{path}': the {what} header is a JSON "
                                 f"{type(header).__name__}, not an object; not an nfdi file")
    kind = header.get("format", header.get("schema"))
    if kind != fmt:
        raise SerializationError(f"'{path}' is not an nfdi {what} (format {kind!r}, expected "
                                 f"{fmt!r})")
    found = header.get("schema_version")
    if type(found) is not int or not 1 <= found <= version:
        raise SerializationError(
            f"'{path}' has {what} schema version {found!r}; this nfdi reads versions 1 to "
            f"{version} — update nfdi, or save the file again with this one"
        )
    return header, entries


def _is_text(head: bytes) -> bool:
    try:
        head.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


def _read_entries(path: Path, what: str) -> dict[str, np.ndarray]:
    """Every entry of the archive, read (and CRC-checked) now, or SerializationError."""
    if not path.is_file():
        raise SerializationError(f"{what} file '{path}' does not exist")
    if path.stat().st_size == 0:
        raise SerializationError(f"{what} file '{path}' is empty (0 bytes); save it again")
    with open(path, "rb") as fh:
        head = fh.read(6)
    if not head.startswith((b"PK", b"\x93NUMPY")):  # neither a zip (.npz) nor a .npy
        kind = "a text file" if _is_text(head) else "another binary file"
        raise SerializationError(f"'{path}' is not an nfdi {what}: it is {kind}, not an .npz "
                                 f"archive (nfdi writes {what}s as .npz)")
    try:
        loaded = np.load(path, allow_pickle=False)
    except Exception as exc:  # OSError, ValueError, EOFError, BadZipFile, …: not an archive
        raise SerializationError(
            f"'{path}' is not a readable nfdi {what} (.npz): {type(exc).__name__}: {exc}"
        ) from exc
    if not isinstance(loaded, np.lib.npyio.NpzFile):
        raise SerializationError(f"'{path}' holds a single .npy array, not an nfdi {what} "
                                 "(.npz archive)")
    try:
        with loaded:
            return {name: loaded[name] for name in loaded.files}
    except Exception as exc:  # BadZipFile (CRC), zlib.error, NotImplementedError, EOFError, …
        raise SerializationError(
            f"'{path}' is damaged (truncated or altered): {type(exc).__name__}: {exc}; "
            f"regenerate the {what}"
        ) from exc
