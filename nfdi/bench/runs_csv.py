"""Run records back from a suite's tidy ``runs.csv`` (or ``runs.csv.gz``): one row per
run × joint (:func:`nfdi.bench.leaderboard.write_runs_csv`) → one flat record per run, as
:func:`nfdi.bench.runs.load_records` returns them, without the decimated trace (the report's
time plots need ``OUT/runs``). Lets ``nfdi bench --report-only`` rebuild the tables of a
committed suite whose per-run records are not kept (docs/data/bench).
"""

from __future__ import annotations

import csv
import gzip
import io
from pathlib import Path
from typing import Any

__all__ = ["read_runs_csv", "runs_csv_of"]

_SETTINGS_FLOAT = ("delta", "control_delta", "duration", "diverged_at", "score", "wall_time")
_SCALARS = ("saturation", "saturation_first")


def runs_csv_of(out: str | Path) -> Path | None:
    """``OUT/runs.csv`` or ``OUT/runs.csv.gz``, whichever exists (None: neither)."""
    for name in ("runs.csv", "runs.csv.gz"):
        if (Path(out) / name).exists():
            return Path(out) / name
    return None


def read_runs_csv(path: str | Path) -> list[dict[str, Any]]:
    """The flat records of a runs.csv(.gz), each with its arm's ``default_delta``."""
    from nfdi.bench.leaderboard import _METRICS
    from nfdi.bench.suite import default_delta_of

    path = Path(path)
    raw = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
    records: dict[str, dict[str, Any]] = {}
    for row in csv.DictReader(io.StringIO(raw.decode("utf-8"))):
        rec = records.get(row["key"])
        if rec is None:
            rec = records[row["key"]] = _record(row)
        rec["joints"].append(row.get("joint_name") or "")
        for name in _METRICS:
            if name in row:
                rec["metrics"].setdefault(name, []).append(_number(row[name]))
    defaults: dict[str, float] = {}
    for rec in records.values():
        rec["n"] = len(rec["joints"])
        if rec["arm"] not in defaults:
            defaults[rec["arm"]] = default_delta_of(rec["arm"])
        rec["default_delta"] = defaults[rec["arm"]]
        if rec["status"] != "completed":
            rec["metrics"] = {}
    return list(records.values())


def _record(row: dict[str, str]) -> dict[str, Any]:
    from nfdi.bench.stresses import canonical_scenario

    rec: dict[str, Any] = {k: row.get(k) for k in ("key", "arm", "scenario", "controller",
                                                   "status")}
    rec["scenario"] = canonical_scenario(rec["scenario"])  # an earlier suite's name: today's
    rec["seed"] = int(row["seed"]) if row.get("seed") not in (None, "") else None
    for name in _SETTINGS_FLOAT:
        rec[name] = _number(row.get(name))
    rec["metrics"] = {k: _number(row[k]) for k in _SCALARS if k in row}
    rec["joints"] = []
    return rec


def _number(text: str | None) -> float | None:
    return None if text in (None, "", "None") else float(text)
