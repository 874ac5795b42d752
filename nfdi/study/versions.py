"""Which versions of the code made a run: its controller's law and the simulator.

Each law is a module with an integer ``LAW_VERSION`` (the DNF, each baseline module, the
simulator ``nfdi.sim.closed_loop``; a user's controller through ``register_controller(...,
law_module=...)``). A study's run digest covers the versions a run would be made with now
(:func:`expected_law_versions`) and every record keeps them as ``law_versions``; a resumed
study re-runs a saved run made by other versions and says what changed
(:func:`version_change`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["expected_law_versions", "version_change"]


def expected_law_versions(controller: str) -> dict[str, int | None]:
    """``{"controller": LAW_VERSION of the registered controller's law (None: unversioned),
    "simulator": LAW_VERSION of nfdi.sim}`` — what a run of ``controller`` made now records."""
    from nfdi.sim.closed_loop import LAW_VERSION
    from nfdi.study.registry import law_version

    return {"controller": law_version(controller), "simulator": LAW_VERSION}


def version_change(record: Mapping[str, Any], controller: str) -> str | None:
    """What differs between the versions a finished saved run was made by and the current
    ones (e.g. ``"dnf 1 → 2"``, ``"simulator 1 → 2"``); None when nothing does or the run
    did not finish (a failed run is retried anyway)."""
    if not isinstance(record, Mapping) or record.get("status") not in ("completed", "diverged"):
        return None
    saved, now = record.get("law_versions"), expected_law_versions(controller)
    if saved == now:
        return None
    if not isinstance(saved, Mapping):
        return "saved without law versions (an older nfdi)"
    parts = []
    if saved.get("controller") != now["controller"]:
        parts.append(f"{controller} {saved.get('controller')} → {now['controller']}")
    if saved.get("simulator") != now["simulator"]:
        parts.append(f"simulator {saved.get('simulator')} → {now['simulator']}")
    return ", ".join(parts)
