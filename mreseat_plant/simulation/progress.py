"""The optional progress bar of the per-step engines (tqdm on stderr, imported only when shown)."""

from __future__ import annotations

import sys
from typing import Protocol

__all__ = ["CHUNK_STEPS", "ProgressBar", "progress_bar"]

CHUNK_STEPS = 1000
"""Samples between two updates of the bar (the engines loop in chunks of this size)."""


class ProgressBar(Protocol):
    """What the engines call on a bar."""

    def update(self, n: int = 1) -> object:
        """Advance by ``n`` samples."""
        ...

    def close(self) -> None:
        """Finish the bar."""
        ...


def progress_bar(total: int, *, enabled: bool) -> ProgressBar | None:
    """A tqdm bar of ``total`` samples on stderr when ``enabled``, else None."""
    if not enabled:
        return None
    from tqdm import tqdm

    bar: ProgressBar = tqdm(total=total, file=sys.stderr, desc="simulate", unit="step",
                            mininterval=0.5, disable=None)  # silent off a terminal
    return bar
