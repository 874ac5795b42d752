"""The C++ DNF step as an nfdi :class:`~nfdi.control.base.Controller` (through ``ctypes``), so
that it runs in nfdi's own loop (``nfdi.simulate``) beside the Python law it implements.

    from nfdi.deploy import CppDNFController
    cpp = CppDNFController.from_controller(arm.controller("dnf", seed=0))
    result = nfdi.simulate(arm.robot, cpp, scenario)
"""

from __future__ import annotations

import ctypes
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from nfdi.control.base import Controller
from nfdi.deploy.data_file import write_data_directory
from nfdi.deploy.library import StatusInfo, error_for, load_library

__all__ = ["CppDNFController"]

_D = ctypes.POINTER(ctypes.c_double)


def _ptr(a: np.ndarray) -> Any:
    return a.ctypes.data_as(_D)


class CppDNFController(Controller):
    """nfdi's C library's DNF controller, created from a data directory.

    Args:
        directory: a data directory (:func:`~nfdi.deploy.write_data_directory`).
        library: the shared library (``libnfdi_dnf.so``); default: :func:`build_library`'s.
        name: label for tables and figures.

    Raises:
        BuildUnavailable, BuildError: no library given and none can be built.
        ConfigError, ModelMismatchError, SerializationError, UrdfError: the library refused the
            data directory (its message names the file and the field).
    """

    def __init__(self, directory: str | Path, *, library: str | Path | None = None,
                 name: str = "dnf-cpp") -> None:
        if library is None:
            from nfdi.deploy.build import build_library

            library = build_library().library
        self._lib = lib = load_library(library)
        self.directory = Path(directory)
        handle = ctypes.c_void_p()
        why = ctypes.create_string_buffer(4096)
        code = lib.nfdi_dnf_create(str(self.directory).encode(), ctypes.byref(handle), why,
                                   len(why))
        if code != 0:
            raise error_for(code, why.value.decode(errors="replace"))
        self._handle = handle
        self.n = n = lib.nfdi_dnf_joints(handle)
        self.delta = lib.nfdi_dnf_period(handle)
        self.name = name
        self._u = np.empty(n)
        self._x = np.empty(2 * n)
        self._xd = np.empty(2 * n)
        self._xd1 = np.empty(2 * n)
        self._applied = np.empty(n)
        self._pointers = (_ptr(self._x), _ptr(self._xd), _ptr(self._xd1), _ptr(self._u))

    @classmethod
    def from_controller(cls, controller: Any, directory: str | Path | None = None, *,
                        library: str | Path | None = None, name: str = "dnf-cpp",
                        effort_limit: Any = None) -> CppDNFController:
        """The C++ twin of a Python :class:`~nfdi.control.dnf.DNFController`: its data
        directory written (into a new temporary folder unless ``directory`` is given), then
        loaded by the library."""
        out = Path(directory) if directory is not None else Path(
            tempfile.mkdtemp(prefix="nfdi-dnf-"))
        write_data_directory(controller, out, effort_limit=effort_limit)
        return cls(out, library=library, name=name)

    def __del__(self) -> None:
        handle = getattr(self, "_handle", None)
        if handle is not None and handle.value:
            self._lib.nfdi_dnf_destroy(handle)
            self._handle = None

    # ------------------------------------------------------------------ the loop's calls
    @property
    def law_version(self) -> int:
        """The law version the C library implements (nfdi_dnf_law_version)."""
        return int(self._lib.nfdi_dnf_law_version())

    def _fail(self, code: int) -> None:
        raise error_for(code, self._lib.nfdi_dnf_last_error(self._handle).decode(
            errors="replace"))

    def reset(self, x0: np.ndarray, xd0: np.ndarray) -> None:
        """nfdi_dnf_reset."""
        x0 = np.ascontiguousarray(x0, dtype=float)
        xd0 = np.ascontiguousarray(xd0, dtype=float)
        code = self._lib.nfdi_dnf_reset(self._handle, _ptr(x0), x0.size, _ptr(xd0), xd0.size)
        if code != 0:
            self._fail(code)

    def step(self, k: int, x: np.ndarray, xd_k: np.ndarray, xd_k1: np.ndarray,
             qdd_k: np.ndarray | None = None) -> np.ndarray:
        """nfdi_dnf_step: u(k) (a fresh array). A non-finite torque (NFDI_E_OUTPUT) is
        returned as it is, for the loop's divergence check, as the Python law does."""
        two = 2 * self.n
        arrays = (x, xd_k, xd_k1)
        if all(type(a) is np.ndarray and a.shape == (two,) for a in arrays):
            self._x[:], self._xd[:], self._xd1[:] = x, xd_k, xd_k1
            px, pxd, pxd1, pu = self._pointers
            sizes = (two, two, two)
        else:  # any length: the library names the wrong one
            bufs = [np.ascontiguousarray(np.ravel(a), dtype=float) for a in arrays]
            px, pxd, pxd1 = (_ptr(b) for b in bufs)
            pu = self._pointers[3]
            sizes = tuple(b.size for b in bufs)
            self._keep = bufs
        code = self._lib.nfdi_dnf_step(self._handle, int(k), px, sizes[0], pxd, sizes[1],
                                       pxd1, sizes[2], pu, self.n)
        if code not in (0, -9):  # NFDI_E_OUTPUT: the torque is returned
            self._fail(code)
        return self._u.copy()

    def notify_saturation(self, saturated: bool) -> None:
        """nfdi_dnf_notify_saturation."""
        self._lib.nfdi_dnf_notify_saturation(self._handle, int(bool(saturated)))

    def notify_applied(self, u: np.ndarray, saturated: bool | None = None) -> None:
        """nfdi_dnf_notify_applied: the torque applied over the last period. The library
        decides ``saturated`` itself (u differs from the step's torque), as nfdi's loop does;
        after a clip it realigns the DNF state (``DNFGains.after_clip``)."""
        u = np.asarray(u, dtype=float)
        if type(u) is np.ndarray and u.shape == (self.n,):
            self._applied[:] = u
            applied = self._applied
        else:  # any length: the library names the wrong one (no broadcast)
            applied = np.ascontiguousarray(np.ravel(u))
        code = self._lib.nfdi_dnf_notify_applied(self._handle, _ptr(applied), applied.size)
        if code != 0:
            self._fail(code)

    # ------------------------------------------------------------------ read-outs
    def status(self) -> StatusInfo:
        """nfdi_dnf_status: p, h, the sector scale and the last step's flags."""
        info = StatusInfo()
        self._lib.nfdi_dnf_status(self._handle, ctypes.byref(info))
        return info

    @property
    def dnf_state(self) -> np.ndarray:
        """x̂ for the next step (2n)."""
        out = np.empty(2 * self.n)
        self._lib.nfdi_dnf_dnf_state(self._handle, _ptr(out), out.size)
        return out

    @property
    def weights(self) -> np.ndarray:
        """Ŵ (n, (3n+1) m) in the paper's column order (eq. (22))."""
        count = self._lib.nfdi_dnf_weight_count(self._handle)
        out = np.empty(count)
        self._lib.nfdi_dnf_weights(self._handle, _ptr(out), count)
        return out.reshape(self.n, -1)

    def terms(self) -> dict[str, np.ndarray]:
        """The last step's u_Ic, u_Ia, u_p, u_n (each (n,))."""
        out = {key: np.empty(self.n) for key in ("u_Ic", "u_Ia", "u_p", "u_n")}
        self._lib.nfdi_dnf_terms(self._handle, *(_ptr(out[k]) for k in out), self.n)
        return out

    def velocity_estimate(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(q̌̇, ď) of the library's velocity estimate after the last step (each (n,)), or None
        when its DNF runs none (docs/src/theory.md §9.9)."""
        v, d = np.empty(self.n), np.empty(self.n)
        code = self._lib.nfdi_dnf_velocity_estimate(self._handle, _ptr(v), _ptr(d), self.n)
        return None if code != 0 else (v, d)

    def predicted_state(self) -> np.ndarray | None:
        """x̌(k) (2n) of the library's latency predictor for the last step taken, or None when
        its DNF runs none (docs/src/theory.md §9.10)."""
        out = np.empty(2 * self.n)
        code = self._lib.nfdi_dnf_predicted_state(self._handle, _ptr(out), out.size)
        return None if code != 0 else out

    def diagnostics(self) -> dict[str, Any]:
        """p, h, sector_hit, learning_frozen, realigned, premise_clipped, outside_box of the
        last step."""
        s = self.status()
        return {"p": s.weight_bound, "h": s.vsc_gain, "sector_hit": bool(s.sector_hit),
                "learning_frozen": bool(s.learning_frozen), "realigned": bool(s.realigned),
                "premise_clipped": int(s.premise_clipped), "outside_box": int(s.outside_box)}

    def config(self) -> dict[str, Any]:
        """The controller's name, δ, its data directory and the library's law version."""
        return {"name": self.name, "kind": "dnf-cpp", "delta": self.delta,
                "directory": str(self.directory), "law_version": self.law_version}
