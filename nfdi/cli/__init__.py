"""The ``nfdi`` command: one sub-command per module of this package.

Each sub-command module defines ``register(subparsers)``, which adds its parser and sets
``func`` (called with the parsed arguments, returning an exit code).

What every sub-command shares (set up here): a bad option prints one line and where the
options are listed (not the whole usage block); an nfdi error prints ``nfdi <command>: error:
<message>`` and exits with 2; a notice of the library (:class:`~nfdi.errors.NfdiWarning`)
prints ``nfdi <command>: warning: <message>``, one line without a source line (installed by
:func:`main` only, for its duration: the library itself never changes how warnings show).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings
from collections.abc import Sequence
from typing import Any, NoReturn

from nfdi.errors import NfdiError, NfdiWarning

__all__ = ["NfdiArgumentParser", "build_parser", "main"]

#: Sub-command modules, in the order ``nfdi --help`` lists them.
SUBCOMMANDS: tuple[str, ...] = (
    "reproduce", "compare", "bench", "simulate", "extract", "snapshot", "export", "info",
    "deploy",
)


class NfdiArgumentParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line plus where the options are listed."""

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: error: MESSAGE`` and the ``--help`` hint on stderr; exit with 2."""
        self.exit(2, f"{self.prog}: error: {message}\n(see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``nfdi`` command with every sub-command registered."""
    from nfdi import __version__

    parser = NfdiArgumentParser(
        prog="nfdi",
        description="Neuro-fuzzy dynamic-inversion adaptive control for URDF robot arms.",
    )
    parser.add_argument("--version", action="version", version=f"nfdi {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"nfdi.cli.{name}").register(sub)
    return parser


def one_line_warnings(command: str) -> Any:
    """A ``warnings.showwarning`` that prints nfdi's notices as ``nfdi COMMAND: warning: …``
    (one line, no source line) and any other warning as Python does."""
    default = warnings.showwarning

    def show(message: Any, category: type[Warning], filename: str, lineno: int,
             file: Any = None, line: str | None = None) -> None:
        if not issubclass(category, NfdiWarning):
            default(message, category, filename, lineno, file, line)
            return
        text = " ".join(str(message).split())
        print(f"nfdi {command}: warning: {text}", file=sys.stderr if file is None else file)

    return show


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``nfdi`` command; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    with warnings.catch_warnings():
        warnings.showwarning = one_line_warnings(args.command)
        try:
            return int(args.func(args) or 0)
        except NfdiError as exc:
            print(f"nfdi {args.command}: error: {exc}", file=sys.stderr)
            return 2
        except BrokenPipeError:  # `nfdi info ur5 | head` closed the pipe: no traceback
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 1
