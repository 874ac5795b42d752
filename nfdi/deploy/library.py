"""The C library through ``ctypes``: its functions' prototypes and its status codes as nfdi's
errors (include/nfdi/dnf.h in ``nfdi/deploy/cpp``)."""

from __future__ import annotations

import ctypes
from pathlib import Path

from nfdi.errors import (
    ConfigError,
    ModelMismatchError,
    NfdiError,
    NonFiniteStateError,
    SerializationError,
    ShapeError,
    UrdfError,
)

__all__ = ["STATUS", "StatusInfo", "error_for", "load_library"]

#: nfdi_status codes (include/nfdi/dnf.h) → name.
STATUS = {0: "NFDI_OK", -1: "NFDI_E_NULL", -2: "NFDI_E_LENGTH", -3: "NFDI_E_NONFINITE",
          -4: "NFDI_E_FILE", -5: "NFDI_E_FORMAT", -6: "NFDI_E_UNSUPPORTED",
          -7: "NFDI_E_MISMATCH", -8: "NFDI_E_MODEL", -9: "NFDI_E_OUTPUT", -10: "NFDI_E_INTERNAL"}
_ERRORS: dict[int, type[NfdiError]] = {
    -1: ConfigError, -2: ShapeError, -3: NonFiniteStateError, -4: SerializationError,
    -5: SerializationError, -6: ConfigError, -7: ModelMismatchError, -8: UrdfError,
    -9: NfdiError, -10: NfdiError}


class StatusInfo(ctypes.Structure):
    """nfdi_dnf_status_info."""

    _fields_ = [("weight_bound", ctypes.c_double), ("vsc_gain", ctypes.c_double),
                ("sector_scale", ctypes.c_double), ("sector_hit", ctypes.c_int),
                ("learning_frozen", ctypes.c_int), ("saturated", ctypes.c_int),
                ("realigned", ctypes.c_int),
                ("premise_clipped", ctypes.c_int), ("outside_box", ctypes.c_long),
                ("steps", ctypes.c_long)]


def error_for(code: int, message: str) -> NfdiError:
    """The nfdi error of a status code (its message: the library's)."""
    return _ERRORS.get(code, NfdiError)(f"{message} [{STATUS.get(code, code)}]")


_D = ctypes.POINTER(ctypes.c_double)
_SIZE = ctypes.c_size_t
_PROTOTYPES = {
    "nfdi_dnf_create": (ctypes.c_int, [ctypes.c_char_p, ctypes.POINTER(ctypes.c_void_p),
                                       ctypes.c_char_p, _SIZE]),
    "nfdi_dnf_destroy": (None, [ctypes.c_void_p]),
    "nfdi_dnf_last_error": (ctypes.c_char_p, [ctypes.c_void_p]),
    "nfdi_dnf_joints": (ctypes.c_int, [ctypes.c_void_p]),
    "nfdi_dnf_period": (ctypes.c_double, [ctypes.c_void_p]),
    "nfdi_dnf_law_version": (ctypes.c_int, []),
    "nfdi_dnf_reset": (ctypes.c_int, [ctypes.c_void_p, _D, _SIZE, _D, _SIZE]),
    "nfdi_dnf_step": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_long, _D, _SIZE, _D, _SIZE, _D,
                                     _SIZE, _D, _SIZE]),
    "nfdi_dnf_notify_applied": (ctypes.c_int, [ctypes.c_void_p, _D, _SIZE]),
    "nfdi_dnf_notify_saturation": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int]),
    "nfdi_dnf_status": (ctypes.c_int, [ctypes.c_void_p, ctypes.POINTER(StatusInfo)]),
    "nfdi_dnf_dnf_state": (ctypes.c_int, [ctypes.c_void_p, _D, _SIZE]),
    "nfdi_dnf_weights": (ctypes.c_int, [ctypes.c_void_p, _D, _SIZE]),
    "nfdi_dnf_weight_count": (_SIZE, [ctypes.c_void_p]),
    "nfdi_dnf_terms": (ctypes.c_int, [ctypes.c_void_p, _D, _D, _D, _D, _SIZE]),
    "nfdi_dnf_effort_limit": (ctypes.c_int, [ctypes.c_void_p, _D, _SIZE]),
    "nfdi_dnf_velocity_estimate": (ctypes.c_int, [ctypes.c_void_p, _D, _D, _SIZE]),
    "nfdi_dnf_predicted_state": (ctypes.c_int, [ctypes.c_void_p, _D, _SIZE]),
}
_LOADED: dict[str, ctypes.CDLL] = {}


def load_library(path: str | Path) -> ctypes.CDLL:
    """The C library at ``path`` (``libnfdi_dnf.so``) with its prototypes declared (loaded
    once per path)."""
    key = str(Path(path).resolve())
    if key not in _LOADED:
        lib = ctypes.CDLL(key)
        for name, (restype, argtypes) in _PROTOTYPES.items():
            fn = getattr(lib, name)
            fn.restype, fn.argtypes = restype, argtypes
        _LOADED[key] = lib
    return _LOADED[key]
