"""The keywords a Scenario takes besides its fields, and the error a wrong one gets.

The command line names some Scenario fields otherwise (docs/src/cli.md, "Scenario field ↔
CLI flag"); Python takes those names too:

- :data:`FIELD_ALIASES` — another name of a field, taken by ``Scenario(...)`` and
  ``Scenario.replace`` (``delay_steps=2`` is ``measurement_delay=2``);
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

from nfdi.errors import ConfigError

__all__ = ["ARM_SHORTHANDS", "FIELD_ALIASES", "checked_keywords", "keywords_checked"]

#: Keywords ``Scenario(...)`` takes besides its fields: the command line's name of a field
#: → the field.
FIELD_ALIASES: dict[str, str] = {"delay_steps": "measurement_delay"}
#: The command line's shorthands that need the arm → the field each sets.
ARM_SHORTHANDS: dict[str, str] = {"noise_q": "sensor_noise", "noise_v": "sensor_noise",
                                  "payload": "payload_changes"}


def checked_keywords(cls: type, keywords: Mapping[str, Any], *,
                     accepted: Any = ()) -> dict[str, Any]:
    """``keywords`` for the dataclass ``cls`` with :data:`FIELD_ALIASES` renamed to fields.

    Args:
        cls: the dataclass (``Scenario``).
        keywords: keyword arguments meant for it.
        accepted: further names the caller takes itself (kept, and listed in the error).

    Raises:
        ConfigError: a keyword that is neither a field, an alias nor ``accepted`` (the
            message lists them, closest first), or a field given twice (by name and alias).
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
    return out


def _unknown(owner: str, key: str, fields: tuple[str, ...], accepted: Any) -> str:
    known = (*fields, *FIELD_ALIASES, *accepted)
    close = [k for k in known if key in k or k in key][:2] or difflib.get_close_matches(
        key, known, n=2)
    guess = f" (did you mean {' or '.join(close)}?)" if close else ""
    where = ("; it needs the arm: ArmSetup(robot).scenario(...) and arm.simulate(...) take it"
             if key in ARM_SHORTHANDS else "")
    aliases = ", ".join(f"{a} ({f})" for a, f in FIELD_ALIASES.items())
    more = f"; also {', '.join(accepted)}" if accepted else ""
    return (f"{owner} has no field {key!r}{guess}{where}; its fields are: "
            f"{', '.join(fields)}; aliases: {aliases}{more}")


def keywords_checked(cls: type) -> type:
    """Class decorator: ``cls(...)`` takes :data:`FIELD_ALIASES` and answers a wrong keyword
    with :func:`checked_keywords`' ConfigError (the dataclass's own ``__init__`` does the rest)."""
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        init(self, *args, **checked_keywords(cls, kwargs))

    cls.__init__ = __init__  # type: ignore[misc]
    return cls
