"""The keywords a Scenario takes besides its fields, and the error a wrong one gets.

The command line names some Scenario fields otherwise (docs/src/cli.md, "Scenario field ↔
CLI flag"); Python takes those names too:

- :data:`FIELD_ALIASES` — another name of a field, taken by ``Scenario(...)`` and
  ``Scenario.replace``; those of :data:`PERIOD_ALIASES` count control periods of a field in
  seconds (``measurement_delay=2`` and ``delay_steps=2`` are ``measurement_latency=2 δ``);
- :data:`ARM_SHORTHANDS` — names that set part of a field and need the arm (its joints, its
  end-effector frame), taken by ``ArmSetup.scenario`` and ``ArmSetup.simulate``
  (:mod:`nfdi.study.shorthands`).

A keyword that is none of these is a :class:`~nfdi.errors.ConfigError` listing the fields and
the aliases, closest first ("did you mean"), not a ``TypeError`` from the dataclass.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
from collections.abc import Mapping
from typing import Any

import numpy as np

from nfdi.errors import ConfigError

__all__ = ["ARM_SHORTHANDS", "FIELD_ALIASES", "PERIOD_ALIASES", "checked_keywords",
           "keywords_checked", "periods_to_seconds"]

#: Keywords ``Scenario(...)`` takes besides its fields: another name of a field → the field.
FIELD_ALIASES: dict[str, str] = {"latency": "measurement_latency",
                                 "measurement_delay": "measurement_latency",
                                 "delay_steps": "measurement_latency"}
#: The aliases that give their field in control periods d (an integer ≥ 0; ``True`` is 1): the
#: field is d δ seconds.
PERIOD_ALIASES: frozenset[str] = frozenset({"measurement_delay", "delay_steps"})
#: The command line's shorthands that need the arm → the field each sets.
ARM_SHORTHANDS: dict[str, str] = {"noise_q": "sensor_noise", "noise_v": "sensor_noise",
                                  "payload": "payload_changes"}


def periods_to_seconds(key: str, periods: Any, delta: Any) -> float:
    """d δ (s) of the alias ``key`` = d control periods (d an integer ≥ 0, ``True`` 1).

    Raises:
        ConfigError: d not an integer ≥ 0, or δ not a number > 0.
    """
    if isinstance(periods, (bool, np.bool_)):
        periods = int(periods)
    if not isinstance(periods, (int, np.integer)) or periods < 0:
        raise ConfigError(f"{key} must be an integer ≥ 0 (control periods; measurement_latency "
                          f"takes seconds), got {periods!r}")
    if isinstance(delta, bool) or not isinstance(delta, (int, float, np.floating)) \
            or not delta > 0:
        raise ConfigError(f"delta must be a number > 0 (s), got {delta!r}")
    return int(periods) * float(delta)


def checked_keywords(cls: type, keywords: Mapping[str, Any], *,
                     accepted: Any = (), delta: Any = None) -> dict[str, Any]:
    """``keywords`` for the dataclass ``cls`` with :data:`FIELD_ALIASES` renamed to fields.

    Args:
        cls: the dataclass (``Scenario``).
        keywords: keyword arguments meant for it.
        accepted: further names the caller takes itself (kept, and listed in the error).
        delta: δ (s) that turns :data:`PERIOD_ALIASES` into seconds: ``keywords["delta"]``
            when given there, else this, else the field's default.

    Raises:
        ConfigError: a keyword that is neither a field, an alias nor ``accepted`` (the
            message lists them, closest first), a field given twice (by name and alias), or
            a period alias that is not an integer ≥ 0.
    """
    fields = tuple(f.name for f in dataclasses.fields(cls))
    out: dict[str, Any] = {}
    given: dict[str, str] = {}  # field → the keyword that set it
    for key, value in keywords.items():
        name = FIELD_ALIASES.get(key, key)
        if name not in fields and key not in accepted:
            raise ConfigError(_unknown(cls.__name__, key, fields, accepted))
        if name in out:
            raise ConfigError(f"{cls.__name__} {name} is given twice (as {given[name]} and as "
                              f"{key}); give one")
        out[name], given[name] = value, key
    for name, key in given.items():
        if key in PERIOD_ALIASES:
            out[name] = periods_to_seconds(key, out[name], keywords.get(
                "delta", _default(cls, "delta") if delta is None else delta))
    return out


def _default(cls: type, name: str) -> Any:
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


def _unknown(owner: str, key: str, fields: tuple[str, ...], accepted: Any) -> str:
    known = (*fields, *FIELD_ALIASES, *accepted)
    close = [k for k in known if key in k or k in key][:2] or difflib.get_close_matches(
        key, known, n=2)
    guess = f" (did you mean {' or '.join(close)}?)" if close else ""
    where = ("; it needs the arm: ArmSetup(robot).scenario(...) and arm.simulate(...) take it"
             if key in ARM_SHORTHANDS else "")
    aliases = ", ".join(f"{a} ({f}{' in control periods' if a in PERIOD_ALIASES else ''})"
                        for a, f in FIELD_ALIASES.items())
    more = f"; also {', '.join(accepted)}" if accepted else ""
    return (f"{owner} has no field {key!r}{guess}{where}; its fields are: "
            f"{', '.join(fields)}; aliases: {aliases}{more}")


def keywords_checked(cls: type) -> type:
    """Class decorator: ``cls(...)`` takes :data:`FIELD_ALIASES` and answers a wrong keyword
    with :func:`checked_keywords`' ConfigError (the dataclass's own ``__init__`` does the rest)."""
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        delta = args[1] if len(args) > 1 else None  # δ given by position (Scenario(T, δ))
        init(self, *args, **checked_keywords(cls, kwargs, delta=delta))

    cls.__init__ = __init__  # type: ignore[misc]
    return cls
