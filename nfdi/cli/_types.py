"""argparse value types that reject bad numbers with a message naming the option."""

from __future__ import annotations

import argparse
import math
from typing import Any

__all__ = ["NameList", "name_list", "nonnegative_float", "nonnegative_int", "positive_float",
           "positive_int"]


def nonnegative_int(text: str) -> int:
    """An integer ≥ 0 (seeds)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ 0, got {value}")
    return value


def positive_int(text: str) -> int:
    """An integer ≥ 1 (counts)."""
    value = nonnegative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ 1, got {value}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0 (durations, periods, limits)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {value}")
    return value


def nonnegative_float(text: str) -> float:
    """A finite number ≥ 0 (standard deviations)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number ≥ 0, got {text!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"expected a finite number ≥ 0, got {value}")
    return value


def name_list(values: list[str] | None) -> list[str] | None:
    """The names of a list option given with spaces, commas or both (``dnf pd-g``,
    ``dnf,pd-g``): every option that takes several names takes both."""
    if values is None:
        return None
    return [name.strip() for value in values for name in value.split(",") if name.strip()]


class NameList(argparse.Action):
    """A ``nargs="+"`` option of names separated by spaces, commas or both (:func:`name_list`):
    ``--controllers dnf pd-g`` and ``--controllers dnf,pd-g`` are the same everywhere."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        names = name_list(list(values))
        if not names:
            parser.error(f"argument {option_string}: expected at least one name")
        setattr(namespace, self.dest, names)
