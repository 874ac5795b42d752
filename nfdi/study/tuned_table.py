"""The tuned-gains table: the bandwidth scales the tuning search chose, kept as data.

The table ships with nfdi as the package data file ``nfdi/study/tuned_gains.json`` (read by
:mod:`nfdi.study.presets`); ``nfdi bench --retune`` writes one in the same format
(:mod:`nfdi.bench.tuning`). The format, version :data:`VERSION`::

    {"format": "nfdi tuned gains", "version": 1,
     "sources": [{"command": ..., "commit": ..., "date": ..., "nfdi": ..., "note": ...}, ...],
     "tuned": {arm: {controller: {"scale": s_c, "score": rad, "meets": bool, "delta": s,
                                  "source": i}}}}

An entry written by a search with a second tuned knob (every family of
:data:`nfdi.study.gain_rule.SECOND_AXIS`) also has ``"axis"``: the knob's value.

``tuned[arm][controller]`` is one search's answer: the scale s_c, its tuning score (the mean
RMS error after 1 s, rad; null when every candidate diverged), whether it meets the tracking
criterion and the δ it was tuned at; ``source`` indexes ``sources``, the provenance of the
search that wrote it (the command, the commit of the code that ran it — ``-dirty`` when the
tree had changes, null outside a git checkout —, the UTC date, nfdi's version). A re-tune of
some arms or controllers replaces those entries only (:func:`merge`); sources no entry cites
are dropped. The file is written one entry per line, so that a re-tune's diff shows what
changed.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from importlib.resources import files
from pathlib import Path
from typing import Any

from nfdi.errors import ConfigError

__all__ = ["FORMAT", "PACKAGE_FILE", "VERSION", "dumps", "load", "merge", "tuned_entries"]

FORMAT = "nfdi tuned gains"
VERSION = 1
#: The file name of the shipped table (package data of nfdi.study).
PACKAGE_FILE = "tuned_gains.json"
_ENTRY_KEYS = ("scale", "score", "meets", "delta")
#: Optional entry keys: the second knob the search chose (nfdi.study.gain_rule.SECOND_AXIS).
_OPTIONAL_KEYS = ("axis",)


def _entry(entry: Mapping[str, Any]) -> dict[str, Any]:
    return {**{k: entry[k] for k in _ENTRY_KEYS},
            **{k: entry[k] for k in _OPTIONAL_KEYS if entry.get(k) is not None}}


def load(path: str | Path | None = None) -> dict[str, Any]:
    """The table document of ``path`` (default: the one shipped with nfdi), checked.

    Raises:
        ConfigError: not a table of this format and version, or an entry without a scale.
    """
    if path is None:
        text = files("nfdi.study").joinpath(PACKAGE_FILE).read_text(encoding="utf-8")
        where = f"nfdi/study/{PACKAGE_FILE}"
    else:
        text, where = Path(path).read_text(encoding="utf-8"), str(path)
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise ConfigError(f"{where}: not a JSON tuned-gains table: {exc}") from None
    _check(doc, where)
    return doc


def _check(doc: Any, where: str) -> None:
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ConfigError(f"{where}: not a tuned-gains table (format {FORMAT!r})")
    if doc.get("version") != VERSION:
        raise ConfigError(f"{where}: tuned-gains table version {doc.get('version')!r}; this "
                          f"nfdi reads version {VERSION}")
    sources = doc.get("sources")
    for arm, entries in doc.get("tuned", {}).items():
        for ctrl, entry in entries.items():
            if not isinstance(entry.get("scale"), (int, float)) or entry["scale"] <= 0:
                raise ConfigError(f"{where}: tuned[{arm!r}][{ctrl!r}] has no positive scale")
            if not 0 <= entry.get("source", -1) < len(sources or ()):
                raise ConfigError(f"{where}: tuned[{arm!r}][{ctrl!r}] cites no source")


def tuned_entries(doc: Mapping[str, Any]) -> dict[str, dict[str, dict[str, Any]]]:
    """``{arm: {controller: {"scale", "score", "meets", "delta"}}}`` of a table document."""
    return {arm: {ctrl: _entry(entry) for ctrl, entry in entries.items()}
            for arm, entries in doc["tuned"].items()}


def merge(old: Mapping[str, Any] | None, entries: Mapping[str, Mapping[str, Any]],
          source: Mapping[str, Any]) -> dict[str, Any]:
    """``old`` with ``entries`` ({arm: {controller: {scale, score, meets, delta}}}) written by
    ``source`` (its provenance) in place of the same (arm, controller) entries.

    The arms and controllers keep ``old``'s order, new ones follow; sources no entry cites any
    more are dropped, and equal ones are one.
    """
    tuned: dict[str, dict[str, dict[str, Any]]] = {}
    sources: list[dict[str, Any]] = []
    old_sources = [] if old is None else old["sources"]
    if old is not None:
        for arm, ctrls in old["tuned"].items():
            tuned[arm] = {c: dict(e, source=("old", e["source"])) for c, e in ctrls.items()}
    for arm, ctrls in entries.items():
        for ctrl, entry in ctrls.items():
            tuned.setdefault(arm, {})[ctrl] = {**_entry(entry),
                                               "source": ("new", 0)}
    for ctrls in tuned.values():
        for entry in ctrls.values():
            tag = entry["source"]
            cited = dict(source) if tag[0] == "new" else dict(old_sources[tag[1]])
            if cited not in sources:
                sources.append(cited)
            entry["source"] = sources.index(cited)
    return {"format": FORMAT, "version": VERSION, "sources": sources, "tuned": tuned}


def dumps(doc: Mapping[str, Any]) -> str:
    """The table as text: one source and one (arm, controller) entry per line."""
    _check(doc, "the table to write")
    lines = ["{", f' "format": {json.dumps(doc["format"])},', f' "version": {doc["version"]},',
             ' "sources": [']
    lines += [f"  {json.dumps(s, ensure_ascii=False)}," for s in doc["sources"]]
    lines[-1] = lines[-1].rstrip(",")
    lines += [" ],", ' "tuned": {']
    for arm, ctrls in doc["tuned"].items():
        lines.append(f"  {json.dumps(arm)}: {{")
        lines += [f"   {json.dumps(c)}: {json.dumps(e)}," for c, e in ctrls.items()]
        lines[-1] = lines[-1].rstrip(",")
        lines.append("  },")
    lines[-1] = lines[-1].rstrip(",")
    lines += [" }", "}"]
    return "\n".join(lines) + "\n"
