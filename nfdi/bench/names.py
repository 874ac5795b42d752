"""How the suite's pages name a controller row, and which rows are not the DNF's rivals.

A row's registry name (``dnf-hand``) is its key: ``--controllers``, runs.csv and the resume
keys of OUT/runs keep it. The pages a reader sees — leaderboard.md / .tex,
report.html (tables, figure legends, snapshot list), the docs pages built from them — show
:func:`display_name`'s ("dnf (hand)").
"""

from __future__ import annotations

__all__ = ["DISPLAY_NAMES", "NOT_RIVALS", "display_name"]

#: Registry name → the name the pages show (names not listed are shown as they are).
DISPLAY_NAMES: dict[str, str] = {"dnf-hand": "dnf (hand)"}
#: The DNF's own rows with other gains, and what they are: rows of the rankings, never a
#: baseline of the DNF's W/T/L, of its losses, of the best-rival table or of the snapshots.
NOT_RIVALS: dict[str, str] = {
    "dnf-hand": "the DNF with the two-link arm's hand-tuned gains (docs/src/theory.md §8)"}


def display_name(name: str) -> str:
    """The name the pages show for the registry name ``name`` (:data:`DISPLAY_NAMES`)."""
    return DISPLAY_NAMES.get(name, name)

