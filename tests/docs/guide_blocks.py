"""Extract the runnable code blocks of a Markdown guide (for tests/docs/test_guides.py).

A guide's ```` ```python ```` blocks run top to bottom as one script, in one namespace, like
a reader pasting them into one session. A block directly preceded by the HTML comment
``<!-- not-run: REASON -->`` is skipped (a 60-s run, a block showing an error on purpose):
the reason is mandatory, and a guide must keep at least one block that runs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

FENCE_RE = re.compile(
    r"(?P<skip><!--\s*not-run:(?P<reason>[^>]*)-->\s*\n)?^```(?P<lang>[\w+-]*)[^\n]*\n"
    r"(?P<body>.*?)^```\s*$", re.DOTALL | re.MULTILINE)


@dataclass(frozen=True)
class Block:
    """One fenced block: its language, code, first line in the page, and skip reason."""

    lang: str
    code: str
    line: int
    skip: str | None


def blocks(path: Path) -> list[Block]:
    """Every fenced block of ``path``, in page order."""
    text = path.read_text(encoding="utf-8")
    found = []
    for m in FENCE_RE.finditer(text):
        line = text.count("\n", 0, m.start("lang")) + 1
        reason = m.group("reason")
        if m.group("skip") is not None and not reason.strip():
            raise ValueError(f"{path.name}:{line}: <!-- not-run: --> needs a reason")
        found.append(Block(m.group("lang"), m.group("body"), line,
                           reason.strip() if reason is not None else None))
    return found


def python_script(path: Path) -> str:
    """The page's runnable Python blocks as one script, each marked with its page line."""
    parts = []
    for block in blocks(path):
        if block.lang in ("python", "py") and block.skip is None:
            parts.append(f"# --- {path.name}:{block.line}\n{block.code}")
    return "\n".join(parts)


# ----------------------------------------------------------------------------- outputs
#: A number standing alone (not part of a name such as ``panda_link7`` or ``D[0,0]``'s 0).
NUMBER_RE = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w])")
ELLIPSIS = "…"
#: The round-off floor: a shown decimal below it in magnitude (an exactness 2.59e-14, a fit
#: residual 2.2e-16) is round-off, whose digits depend on the CPU's numpy/BLAS kernels; it
#: matches any printed number below the floor. Far below what the guides state about such
#: numbers (the certificate passes at ≤ 1e-9), so a real loss of exactness still fails.
ROUND_OFF_FLOOR = 1e-12


def paired_outputs(path: Path) -> list[tuple[Block, Block | None]]:
    """(runnable python block, the ```text block right after it or None), in page order."""
    found = blocks(path)
    pairs = []
    for i, block in enumerate(found):
        if block.lang in ("python", "py") and block.skip is None:
            nxt = found[i + 1] if i + 1 < len(found) else None
            pairs.append((block, nxt if nxt is not None and nxt.lang == "text" else None))
    return pairs


def _line_pattern(expected: str) -> tuple[re.Pattern, list[str]]:
    parts, numbers, pos = [], [], 0
    for m in NUMBER_RE.finditer(expected):
        parts.append(_literal(expected[pos:m.start()]))
        parts.append(r"([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)")
        numbers.append(m.group())
        pos = m.end()
    parts.append(_literal(expected[pos:]))
    return re.compile(r"\s*" + "".join(parts) + r"\s*$"), numbers


def _literal(text: str) -> str:
    pieces = [r"\s+".join(re.escape(w) for w in chunk.split()) if chunk.strip() else ""
              for chunk in text.split(ELLIPSIS)]
    joined = ".*?".join(pieces)
    return (r"\s*" if text[:1].isspace() else "") + joined + (r"\s*" if text[-1:].isspace()
                                                               else "")


def _close(expected: str, actual: str) -> bool:
    """Integers exactly; decimals within 2 units of the expected's last digit or 1 %, and
    below :data:`ROUND_OFF_FLOOR` any number below it."""
    if re.fullmatch(r"[-+]?\d+", expected):
        return expected.lstrip("+") == actual.lstrip("+")
    e, a = float(expected), float(actual)
    if abs(e) < ROUND_OFF_FLOOR:
        return abs(a) < ROUND_OFF_FLOOR
    mantissa = expected.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    exponent = int(expected.lower().split("e")[1]) if "e" in expected.lower() else 0
    unit = 10.0 ** (exponent - decimals)
    return abs(e - a) <= max(2 * unit, 0.01 * abs(e))


def line_matches(expected: str, actual: str) -> bool:
    """Whether one printed line matches its shown form (``…`` matches any text)."""
    pattern, numbers = _line_pattern(expected)
    m = pattern.match(actual)
    return bool(m) and all(_close(e, a) for e, a in zip(numbers, m.groups(), strict=True))


def output_mismatch(expected: str, actual: str) -> str | None:
    """None when ``actual`` (printed) matches ``expected`` (shown), else what differs.

    Shown lines match printed lines one by one; a shown line that is only ``…`` stands for
    any number of printed lines. Numbers are compared as numbers (:func:`_close`; round-off
    below :data:`ROUND_OFF_FLOOR` as any number below it); write ``…`` for what depends on
    the machine (timings).
    """
    want = [ln for ln in expected.splitlines() if ln.strip()]
    got = [ln for ln in actual.splitlines() if ln.strip()]
    i = j = 0
    while i < len(want):
        if want[i].strip() == ELLIPSIS:
            i += 1
            if i == len(want):
                return None
            while j < len(got) and not line_matches(want[i], got[j]):
                j += 1
            if j == len(got):
                return f"shown line {want[i]!r} was not printed"
            continue
        if j >= len(got):
            return f"shown line {want[i]!r} was not printed (output ended)"
        if not line_matches(want[i], got[j]):
            return f"shown {want[i]!r}\nprinted {got[j]!r}"
        i, j = i + 1, j + 1
    if j < len(got):
        return f"printed more than shown, from {got[j]!r}"
    return None
