"""Help texts of the sub-commands: a module docstring shown as plain text, a list of names.

A sub-command's ``--help`` shows its module's docstring; :func:`plain_text` drops the
reStructuredText markup the API pages render (````nfdi simulate```` → nfdi simulate,
``:func:`~nfdi.sim.metrics.compute_metrics``` → compute_metrics) so the terminal shows text,
not markup.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

__all__ = ["name_list", "plain_text"]

_ROLE = re.compile(r":(?:mod|func|class|meth|data|attr|obj|exc):`~?([^`]+)`")
_LITERAL = re.compile(r"``([^`]+)``")


def plain_text(doc: str | None) -> str:
    """``doc`` without reST roles and literal markup (``:func:`~a.b``` → ``b``)."""

    def role(match: re.Match[str]) -> str:
        target = match.group(1)
        return target.rsplit(".", 1)[-1] if match.group(0).count("~") else target

    return _LITERAL.sub(r"\1", _ROLE.sub(role, doc or "")).strip() + "\n"


def name_list(title: str, names: Mapping[str, str]) -> str:
    """An epilog listing ``names`` one per line with their one-line descriptions."""
    width = max(len(n) for n in names) + 2
    rows = [f"  {name:<{width}}{text.rstrip('.')}" for name, text in names.items()]
    return "\n".join([f"{title}:", *rows])
