"""Compare two output folders of the same plan, file by file, with the timing fields removed.

    python benchmarks/compare_runs.py BEFORE AFTER [--ignore KEY ...] [--json FILE]

For checking that a change which must not change results (a move, a split, a new record field)
did not: run the same commands at both commits into fresh folders (``nfdi reproduce``,
``nfdi compare``, ``nfdi bench``, ...), then compare them. Each file present in both:

- ``.json`` (run records, metrics, comparison.json): equal after dropping every key in the
  ignore set, at any depth;
- ``.npz`` (Results, sector models; nfdi's archive: arrays + a JSON ``__header__``): the same
  array names, each equal in dtype, shape and bytes (``step_time`` excepted), and the header
  equal as a JSON document after the same drop;
- ``.csv``: equal after dropping the columns named in the ignore set or a step time;
- ``.md``, ``.tex`` and the rest: equal text, except the leaderboard's timing lines (its
  "Runs: …" line and its step-time section, both measured wall clock) and the tables' step
  time columns (``step [µs]``); report.html is not compared (it embeds those and the figures:
  its data are compared instead);
- figures (``.png``, ``.pdf``) are not compared: they are renders of the arrays compared above;
  nor are logs and the output folders' lock files.

The ignore set is :data:`TIMING` (what depends on the machine's speed: the study layer's
``TIMING_FIELDS`` and the step-time table) plus ``--ignore`` (e.g. the fields a change adds).
Prints one line per kind of file and every difference; exits 1 when anything differs or a file
is missing on one side.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import re
import sys
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

#: Fields that depend on the machine's speed (nfdi.study.runner.TIMING_FIELDS, the comparison's
#: step time, a sector model's extraction times) or on where the folder is (the model cache).
TIMING = frozenset({"wall_time", "started", "step_time", "step_time_us", "extraction_seconds",
                    "timing", "model_cache"})
#: Table columns (CSV, Markdown, LaTeX) of a measured time.
TIMING_COLUMN = re.compile(r"^\s*step \[(µs|us)\]")
SKIPPED_SUFFIXES = (".png", ".pdf", ".log", ".lock")
SKIPPED_NAMES = ("step_times.json", "report.html", "times.txt")


def drop(doc: Any, keys: frozenset[str]) -> Any:
    """``doc`` without the dict keys in ``keys``, at any depth."""
    if isinstance(doc, dict):
        return {k: drop(v, keys) for k, v in doc.items() if k not in keys}
    if isinstance(doc, list):
        return [drop(v, keys) for v in doc]
    return doc


def _json_diff(a: Any, b: Any, path: str = "") -> list[str]:
    """Where two JSON documents differ (paths, at most a few per document)."""
    if type(a) is not type(b):
        return [f"{path or '.'}: {type(a).__name__} vs {type(b).__name__}"]
    if isinstance(a, dict):
        out = [f"{path}.{k}: only on one side" for k in sorted(set(a) ^ set(b))]
        for k in sorted(set(a) & set(b)):
            out += _json_diff(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} vs {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b, strict=True))
                for d in _json_diff(x, y, f"{path}[{i}]")]
    return [] if a == b or (a != a and b != b) else [f"{path}: {a!r} vs {b!r}"]


def compare_json(a: Path, b: Path, keys: frozenset[str]) -> list[str]:
    """Differences of two JSON files after the drop."""
    return _json_diff(drop(json.loads(a.read_text()), keys), drop(json.loads(b.read_text()), keys))


def _npz(path: Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    header: dict[str, Any] = {}
    arrays = {}
    with np.load(path, allow_pickle=False) as data:
        for name in data.files:
            if name in ("__header__", "header"):
                header = json.loads(bytes(data[name]).decode() if data[name].dtype.kind in "uS"
                                    else str(data[name]))
            else:
                arrays[name] = data[name]
    return header, arrays


def compare_npz(a: Path, b: Path, keys: frozenset[str]) -> list[str]:
    """Differences of two nfdi archives: array names, dtypes, shapes, bytes; the header."""
    try:
        (ha, xa), (hb, xb) = _npz(a), _npz(b)
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        return [f"unreadable: {exc}"]
    out = [f"array {k}: only on one side" for k in sorted(set(xa) ^ set(xb))]
    for name in sorted(set(xa) & set(xb)):
        if name in keys:
            continue
        u, v = xa[name], xb[name]
        if u.dtype != v.dtype or u.shape != v.shape:
            out.append(f"array {name}: {u.dtype}{u.shape} vs {v.dtype}{v.shape}")
        elif u.tobytes() != v.tobytes():
            diff = np.abs(u.astype(float) - v.astype(float)) if u.dtype.kind in "fiub" else None
            worst = "" if diff is None else f" (max |Δ| {np.nanmax(diff):.3g})"
            out.append(f"array {name}: values differ{worst}")
    out += [f"header{d}" for d in _json_diff(drop(ha, keys), drop(hb, keys))]
    return out


def _csv_rows(path: Path, keys: frozenset[str]) -> list[dict[str, str]]:
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    return [{k: v for k, v in row.items() if k not in keys and not TIMING_COLUMN.match(k)}
            for row in rows]


def compare_csv(a: Path, b: Path, keys: frozenset[str]) -> list[str]:
    """Differences of two CSV tables without the ignored columns."""
    ra, rb = _csv_rows(a, keys), _csv_rows(b, keys)
    if len(ra) != len(rb):
        return [f"{len(ra)} vs {len(rb)} rows"]
    return [f"row {i}: {x} vs {y}" for i, (x, y) in enumerate(zip(ra, rb, strict=True)) if x != y]


_TIMING_LINE = re.compile(r"^Runs: \d+ of \d+ planned .*wall clock.*$", re.MULTILINE)
_STEP_SECTION = re.compile(r"^## Controller step time.*?(?=^## |\Z)", re.MULTILINE | re.DOTALL)


def _row_kind(line: str) -> str | None:
    """"|" for a Markdown table row, "&" for a LaTeX one, else None."""
    if line.lstrip().startswith("|"):
        return "|"
    if " & " in line and line.rstrip().endswith("\\\\"):
        return "&"
    return None


def _drop_timing_columns(lines: list[str]) -> list[str]:
    """Markdown and LaTeX tables without the columns whose header is a measured time
    (:data:`TIMING_COLUMN`). A table is a run of rows of one kind; its first row is the
    header; columns are counted from the end of the row (a header cell may hold a "|")."""
    out: list[str] = []
    kind, drop = None, set()
    for line in lines:
        row = _row_kind(line)
        if row is None and kind == "&" and line.strip().startswith("\\"):
            out.append(line)  # \midrule and the like: the same LaTeX table goes on
            continue
        if row != kind:  # a new table (or none) starts here: its first row is the header
            kind = row
            cells = line.split(row) if row else []
            drop = {len(cells) - i for i, c in enumerate(cells) if TIMING_COLUMN.match(c)}
        if row and drop:
            cells = line.split(row)
            line = row.join(c for i, c in enumerate(cells) if len(cells) - i not in drop)
        out.append(line)
    return out


def compare_text(a: Path, b: Path, keys: frozenset[str]) -> list[str]:
    """Differences of two text files, the leaderboard's timing lines and the tables' time
    columns removed."""
    def clean(text: str) -> list[str]:
        return _drop_timing_columns(_STEP_SECTION.sub("", _TIMING_LINE.sub("", text))
                                    .splitlines())

    la, lb = clean(a.read_text(errors="replace")), clean(b.read_text(errors="replace"))
    if la == lb:
        return []
    pairs = enumerate(zip(la, lb, strict=False))  # the length difference is reported below
    diff = [f"line {i + 1}: {x!r} vs {y!r}" for i, (x, y) in pairs if x != y]
    if len(la) != len(lb):
        diff.append(f"{len(la)} vs {len(lb)} lines")
    return diff


COMPARE = {".json": compare_json, ".npz": compare_npz, ".csv": compare_csv}


def compare_folders(before: Path, after: Path, keys: frozenset[str]) -> dict[str, Any]:
    """{"files": {kind: count}, "missing": [...], "differ": {file: [differences]}}."""
    def files(root: Path) -> set[str]:
        return {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()
                and not p.name.endswith(SKIPPED_SUFFIXES) and p.name not in SKIPPED_NAMES}

    fa, fb = files(before), files(after)
    report: dict[str, Any] = {"files": {}, "missing": sorted(fa ^ fb), "differ": {}}
    for rel in sorted(fa & fb):
        suffix = Path(rel).suffix
        report["files"][suffix] = report["files"].get(suffix, 0) + 1
        diff = COMPARE.get(suffix, compare_text)(before / rel, after / rel, keys)
        if diff:
            report["differ"][rel] = diff
    return report


def main(argv: list[str] | None = None) -> int:
    """Compare the folders; print the summary and every difference."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--ignore", nargs="*", default=[],
                        help="further keys / columns / array names to drop (e.g. new fields)")
    parser.add_argument("--json", type=Path, default=None, help="also write the report here")
    args = parser.parse_args(argv)
    keys = TIMING | frozenset(args.ignore)
    report = compare_folders(args.before, args.after, keys)
    counts = ", ".join(f"{n} {kind or '(no suffix)'}"
                       for kind, n in sorted(report["files"].items()))
    print(f"compared {sum(report['files'].values())} files ({counts}); ignored keys: "
          f"{', '.join(sorted(keys))}")
    for rel in report["missing"]:
        print(f"  only on one side: {rel}")
    for rel, diff in report["differ"].items():
        print(f"  {rel}: {len(diff)} differences, e.g. {diff[:3]}")
    same = not report["missing"] and not report["differ"]
    print("identical" if same else
          f"{len(report['differ'])} files differ, {len(report['missing'])} on one side only")
    if args.json is not None:
        args.json.write_text(json.dumps({"before": str(args.before), "after": str(args.after),
                                         "ignored": sorted(keys), **report}, indent=1))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
