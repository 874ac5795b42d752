"""The progress bar of a closed-loop run (tqdm on stderr; none when it is not shown)."""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["progress_bar"]


def progress_bar(total: int, name: str, enabled: bool) -> Any:
    """A tqdm bar of ``total`` controller steps on stderr (None when not ``enabled``)."""
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=name or "simulate", unit="step", mininterval=0.5,
                file=sys.stderr, leave=False)
