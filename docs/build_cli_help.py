"""Refresh the ``nfdi … --help`` blocks of docs/src/cli.md from the command itself.

    python docs/build_cli_help.py           # rewrite the blocks in place
    python docs/build_cli_help.py --check   # exit 1 if a block lists other options than --help

Each block is a fenced ``text`` block whose first line is ``$ nfdi [COMMAND] --help``; the
help is rendered 100 columns wide. ``--check`` compares the option names only (argparse's
layout differs between Python versions; tests/docs/test_cli_help.py runs the same check).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import sys
from pathlib import Path

CLI_PAGE = Path(__file__).resolve().parent / "src" / "cli.md"
BLOCK = re.compile(r"```text\n\$ (nfdi(?: [a-z]+)?) --help\n(.*?)```", re.DOTALL)
OPTION = re.compile(r"(?<![\w-])--?[a-zA-Z][\w-]*")


def help_text(command: str) -> str:
    """The output of ``COMMAND --help`` (e.g. ``"nfdi simulate"``), 100 columns wide."""
    from nfdi.cli import main

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
            main([*command.split()[1:], "--help"])
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old
    return out.getvalue()


def options(text: str) -> set[str]:
    """The option names a help text lists (``-h``, ``--out``, …) in its option lines."""
    names: set[str] = set()
    for line in text.splitlines():
        stripped = line.lstrip()
        if stripped.startswith("-") and len(line) - len(stripped) in (2, 4):
            names.update(OPTION.findall(stripped.split("  ")[0]))
    return names


def blocks(page: str) -> list[tuple[str, str]]:
    """(command, shown help) of every help block of the page."""
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(page)]


def refresh(page: str) -> str:
    """The page with every help block rendered again."""
    return BLOCK.sub(lambda m: f"```text\n$ {m.group(1)} --help\n{help_text(m.group(1))}```",
                     page)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare the option names")
    args = parser.parse_args(argv)
    page = CLI_PAGE.read_text(encoding="utf-8")
    if not args.check:
        CLI_PAGE.write_text(refresh(page), encoding="utf-8")
        return 0
    stale = [cmd for cmd, shown in blocks(page) if options(shown) != options(help_text(cmd))]
    for cmd in stale:
        print(f"{CLI_PAGE}: the '{cmd} --help' block lists other options than the command; "
              "run python docs/build_cli_help.py")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
