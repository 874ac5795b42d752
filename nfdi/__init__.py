"""nfdi — neuro-fuzzy dynamic-inversion (DNF) adaptive control for serial robot arms.

From a URDF to an exact Takagi–Sugeno model, the DNF controller of Sun, Li, Li & Liu
(IEEE TIE 54(3), 2007), baselines, a closed-loop simulator, figures and offline 3-D snapshots.

    import nfdi
    arm = nfdi.ArmSetup(nfdi.Robot.from_example("ur5"))
    result = arm.simulate("dnf", duration=3.0)
    print(result.metrics())

The names below, and the subpackages (``nfdi.viz.compare``, ``nfdi.sim.Result``, …), are
imported on first use (PEP 562), so ``import nfdi.sim`` loads neither the study layer nor
matplotlib.
"""

import importlib as _importlib
from typing import Any as _Any

__version__ = "0.1.0"

#: Public name → the module that defines it.
_EXPORTS: dict[str, str] = {
    "Robot": "nfdi.robot",
    "ArmSetup": "nfdi.study.setup",
    "available_controllers": "nfdi.study.registry",
    "register_controller": "nfdi.study.registry",
    "run_many": "nfdi.study.runner",
    "RunSpec": "nfdi.study.runner",
    "simulate": "nfdi.sim.closed_loop",
    "Scenario": "nfdi.sim.scenario",
    "Result": "nfdi.sim.result",
    "DNFController": "nfdi.control.dnf",
    "DNFGains": "nfdi.control.gains",
    "extract_sector_model": "nfdi.fuzzy.extract",
}

#: Subpackages reachable as attributes after ``import nfdi`` (imported on first use).
_SUBPACKAGES = ("robot", "fuzzy", "control", "sim", "viz", "study")

__all__ = [*sorted(_EXPORTS), "__version__"]


def __getattr__(name: str) -> _Any:
    module = _EXPORTS.get(name)
    if module is None and name in _SUBPACKAGES:
        return _importlib.import_module(f"nfdi.{name}")
    if module is None:
        raise AttributeError(f"module 'nfdi' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names and the subpackages (no helpers of this module)."""
    return sorted({*__all__, *_SUBPACKAGES, *(k for k in globals() if not k.startswith("_"))})
