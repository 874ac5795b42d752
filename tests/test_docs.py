"""Docstring coverage of nfdi's public API (python-control style docstring tests).

1. Every public function and class named in the ``__all__`` of nfdi.robot, nfdi.fuzzy,
   nfdi.control, nfdi.control.baselines, nfdi.sim, nfdi.viz and nfdi.bench has a docstring,
   and so does every public method and property those classes define.
2. The same for the ``__all__`` of every module of the package (``nfdi.__main__`` excluded:
   importing it runs the command).
3. Every parameter of the central entry points (``extract_sector_model``, ``simulate``,
   ``DNFController``, ``DNFGains``) is documented as an entry of an ``Args:`` /
   ``Attributes:`` section of its docstring (the class docstring plus ``__init__``'s for
   classes); a name merely mentioned in prose does not count.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re
from typing import Any

import pytest

import nfdi

PUBLIC_PACKAGES = (
    "nfdi.robot",
    "nfdi.fuzzy",
    "nfdi.control",
    "nfdi.control.baselines",
    "nfdi.sim",
    "nfdi.viz",
    "nfdi.bench",
)

#: (import path, attribute) of the entry points whose every parameter must be documented.
DOCUMENTED_SIGNATURES = (
    ("nfdi.fuzzy", "extract_sector_model"),
    ("nfdi.sim", "simulate"),
    ("nfdi.control", "DNFController"),
    ("nfdi.control", "DNFGains"),
)

_SECTIONS = ("Args", "Arguments", "Attributes", "Parameters", "Keyword Args", "Keyword Arguments")


def _all_modules() -> list[str]:
    names = ["nfdi"]
    for info in pkgutil.walk_packages(nfdi.__path__, "nfdi."):
        if not info.name.endswith("__main__"):
            names.append(info.name)
    return sorted(names)


def _member_doc(cls: type, name: str, raw: Any) -> str | None:
    if isinstance(raw, property):
        return inspect.getdoc(raw)
    return inspect.getdoc(getattr(cls, name))


def _undocumented(module_name: str) -> list[str]:
    """Public functions, classes and class members of ``module_name.__all__`` without docs."""
    module = importlib.import_module(module_name)
    missing = []
    for name in getattr(module, "__all__", ()):
        obj = getattr(module, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue  # constants: documented by a #: comment, not introspectable
        if not inspect.getdoc(obj):
            missing.append(f"{module_name}.{name}")
        if inspect.isclass(obj):
            for member, raw in vars(obj).items():
                if member.startswith("_"):
                    continue
                func = raw.fget if isinstance(raw, property) else getattr(raw, "__func__", raw)
                if not callable(func) or inspect.isclass(func):
                    continue
                if not _member_doc(obj, member, raw):
                    missing.append(f"{module_name}.{name}.{member}")
    return missing


def documented_names(doc: str) -> set[str]:
    """Names given as entries of the Google-style Args/Attributes sections of ``doc``.

    An entry is a line indented one level below its section header that starts with one or
    more comma-separated names, an optional ``(type)``, then a colon: ``delta: ...``,
    ``lam (float): ...``, ``weight_bound_min, weight_bound_max: ...``.
    """
    names: set[str] = set()
    lines = doc.expandtabs().splitlines()
    i = 0
    while i < len(lines):
        header = lines[i].strip()
        if header.rstrip(":") in _SECTIONS and header.endswith(":"):
            base = len(lines[i]) - len(lines[i].lstrip())
            entry_indent = None
            i += 1
            while i < len(lines):
                line = lines[i]
                if not line.strip():
                    i += 1
                    continue
                indent = len(line) - len(line.lstrip())
                if indent <= base:
                    break
                if entry_indent is None:
                    entry_indent = indent
                if indent == entry_indent:
                    m = re.match(r"\s*([\w*]+(?:\s*,\s*[\w*]+)*)\s*(?:\([^)]*\))?\s*:", line)
                    if m:
                        names.update(n.strip().lstrip("*") for n in m.group(1).split(","))
                i += 1
            continue
        i += 1
    return names


def _parameters(obj: Any) -> list[str]:
    if inspect.isclass(obj) and dataclasses.is_dataclass(obj):
        return [f.name for f in dataclasses.fields(obj) if f.init]
    target = obj.__init__ if inspect.isclass(obj) else obj
    params = inspect.signature(target).parameters.values()
    return [p.name for p in params if p.name not in ("self", "cls")
            and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


def _full_doc(obj: Any) -> str:
    doc = inspect.getdoc(obj) or ""
    if inspect.isclass(obj) and "__init__" in vars(obj):
        doc += "\n\n" + (inspect.getdoc(obj.__init__) or "")
    return doc


@pytest.mark.parametrize("module_name", PUBLIC_PACKAGES)
def test_public_api_has_docstrings(module_name: str) -> None:
    """Every function/class in a sub-package's __all__ (and its public members) has a doc."""
    assert _undocumented(module_name) == []


def test_every_module_all_has_docstrings() -> None:
    """Every module of nfdi documents the functions and classes of its own __all__."""
    missing = [name for mod in _all_modules() for name in _undocumented(mod)]
    assert missing == []


def test_every_module_has_a_docstring() -> None:
    """Every module of nfdi starts with a module docstring."""
    missing = [m for m in _all_modules() if not inspect.getdoc(importlib.import_module(m))]
    assert missing == []


@pytest.mark.parametrize(("module_name", "attr"), DOCUMENTED_SIGNATURES,
                         ids=[a for _, a in DOCUMENTED_SIGNATURES])
def test_every_parameter_is_documented(module_name: str, attr: str) -> None:
    """Each parameter of the entry point is an entry of its Args/Attributes section."""
    obj = getattr(importlib.import_module(module_name), attr)
    params = _parameters(obj)
    assert params, f"{attr} has no parameters to check"
    documented = documented_names(_full_doc(obj))
    assert [p for p in params if p not in documented] == []


def test_documented_names_parser() -> None:
    """The section parser reads entries, comma lists and types, and ignores prose mentions."""
    doc = """Summary mentioning gamma in prose.

    Args:
        alpha: first.
        beta (int): second,
            continued with delta: not an entry.
        eps, zeta: two at once.

    Returns:
        omega: not a parameter.
    """
    assert documented_names(inspect.cleandoc(doc)) == {"alpha", "beta", "eps", "zeta"}
