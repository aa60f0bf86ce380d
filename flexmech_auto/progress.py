"""Progress lines: the one way a long call tells the user what it is doing.  Stdlib only.

A progress sink is a callable taking one line, or None for quiet.  The `flexmech`
command and ``progress=True`` in the API print to stderr (`to_stderr`), so that stdout
keeps the results.
"""

from __future__ import annotations

import sys
from typing import Callable

Say = Callable[[str], None]

# Width of the progress bar of a parallel sweep, in characters.
BAR_WIDTH = 30


def to_stderr(message: str) -> None:
    """One progress line on stderr, flushed at once (AUTO runs may take a while)."""
    print(message, file=sys.stderr, flush=True)


def quiet(message: str) -> None:
    """The sink of a call given ``progress=None``."""


def sink(progress: Say | bool | None) -> Say:
    """The callable for a call's `progress`: True -> stderr, None or False -> quiet, a
    callable as it is."""
    if progress is True:
        return to_stderr
    return progress or quiet


def bar(done: int, total: int, width: int = BAR_WIDTH) -> str:
    """``[#####.....]``: `done` of `total` cases finished."""
    filled = int(width * done / total) if total else width
    return "[" + "#" * filled + "." * (width - filled) + "]"
