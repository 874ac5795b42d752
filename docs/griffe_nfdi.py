"""Griffe extension: nfdi's docstring conventions, read for the API pages.

Two conventions of nfdi's Google-style docstrings that Griffe does not read by itself; after
Griffe has loaded the package, this extension rewrites every docstring:

1. **Sphinx roles.** Docstrings name other objects the Sphinx way (``:class:`DNFGains```,
   ``:meth:`~nfdi.sim.Result.save```, ``:data:`CONTROLLERS```), which Markdown would show
   verbatim. Each becomes an *optional* autorefs reference: a link when the object is on an
   API page, plain code otherwise (private helpers) — never a broken link.
2. **Several names per entry.** An ``Args:`` / ``Attributes:`` entry may document several
   names at once (``lower, upper: (p,) premise bounds``), as tests/test_docs.py reads them;
   Griffe wants one name per entry, so the entry is repeated for each name.
3. **Theory references.** ``docs/src/theory.md §4`` (or ``theory.md §3–§6``) becomes a link
   to that section of the Theory page (an autorefs reference to the heading's anchor, so a
   section that does not exist fails the strict build); ``docs/src/architecture.md`` links to
   the Architecture page.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import griffe
from markdown.extensions.toc import slugify

THEORY = Path(__file__).resolve().parent / "src" / "theory.md"
THEORY_RE = re.compile(r"(?:docs/src/)?theory\.md\s?§\s?(\d+)((?:\.\d+)?(?:\s?[–-]\s?§?\d+)?)")
ARCHITECTURE_RE = re.compile(r"docs/src/architecture\.md")


def theory_anchors(path: Path = THEORY) -> dict[str, str]:
    """Section number → heading anchor of theory.md (``## 4. The DNF system …``), as the
    Markdown ``toc`` extension writes it."""
    anchors = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        match = re.match(r"^##\s+(\d+)\.\s+(.*)$", line)
        if match:
            anchors[match.group(1)] = slugify(f"{match.group(1)}. {match.group(2)}", "-")
    return anchors


def link_references(text: str, anchors: dict[str, str]) -> str:
    """Theory and architecture references of a docstring as autorefs links."""
    def theory(match: re.Match) -> str:
        section = match.group(1)
        anchor = anchors.get(section, f"theory-section-{section}-does-not-exist")
        title = f"theory.md §{section}{match.group(2)}"
        return f'<autoref identifier="{anchor}">{title}</autoref>'

    text = THEORY_RE.sub(theory, text)
    return ARCHITECTURE_RE.sub('<autoref identifier="architecture">architecture.md</autoref>',
                               text)

ROLE_RE = re.compile(r":(?:py:)?(?:class|meth|func|attr|mod|data|exc|obj|const):`(~?)([\w.]+)(\(\))?`")


def _identifier(obj: griffe.Object, target: str) -> str:
    """The full path of ``target`` as named in ``obj``'s docstring (best effort)."""
    if target.startswith("nfdi."):
        return target
    head, _, rest = target.partition(".")
    scope: griffe.Object | None = obj
    while scope is not None:
        try:
            path = scope.resolve(head)
        except griffe.NameResolutionError:
            scope = scope.parent
            continue
        return f"{path}.{rest}" if rest else path
    return target


def _rewrite(obj: griffe.Object, text: str) -> str:
    def replace(match: re.Match) -> str:
        tilde, target, call = match.groups()
        title = (target.rsplit(".", 1)[-1] if tilde else target) + (call or "")
        ident = _identifier(obj, target)
        return f'<autoref identifier="{ident}" optional><code>{title}</code></autoref>'

    return ROLE_RE.sub(replace, text)


SECTIONS = ("Args", "Arguments", "Attributes", "Parameters", "Keyword Args", "Keyword Arguments")
MULTI_RE = re.compile(r"^(\s*)([\w*]+(?:\s*,\s*[\w*]+)+)(\s*(?:\([^)]*\))?\s*:.*)$")


def _split_entries(text: str) -> str:
    """Repeat each multi-name entry of an Args/Attributes section once per name."""
    lines = text.splitlines()
    out: list[str] = []
    i, section_indent, entry_indent = 0, None, None
    while i < len(lines):
        line = lines[i]
        indent = len(line) - len(line.lstrip())
        stripped = line.strip()
        if stripped.endswith(":") and stripped[:-1] in SECTIONS:
            section_indent, entry_indent = indent, None
        elif stripped and section_indent is not None and indent <= section_indent:
            section_indent = None
        elif stripped and section_indent is not None:
            entry_indent = indent if entry_indent is None else entry_indent
            match = MULTI_RE.match(line) if indent == entry_indent else None
            if match:
                j = i + 1  # the entry's continuation lines
                while j < len(lines) and (not lines[j].strip() or
                                          len(lines[j]) - len(lines[j].lstrip()) > indent):
                    j += 1
                lead, names, rest = match.groups()
                for name in (n.strip() for n in names.split(",")):
                    out.append(f"{lead}{name}{rest}")
                    out.extend(lines[i + 1:j])
                i = j
                continue
        out.append(line)
        i += 1
    return "\n".join(out)


def _walk(obj: griffe.Object, anchors: dict[str, str]) -> None:
    if obj.docstring is not None:
        obj.docstring.value = link_references(
            _rewrite(obj, _split_entries(obj.docstring.value)), anchors)
    for member in obj.members.values():
        if not member.is_alias:
            _walk(member, anchors)


class NfdiDocstrings(griffe.Extension):
    """Rewrites the roles and multi-name entries of every docstring of a loaded package."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        """Called once the whole package is loaded: names resolve across its modules."""
        _walk(pkg, theory_anchors())
