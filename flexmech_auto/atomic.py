"""Atomic file writes: a reader never sees half a file, an interrupted run leaves the
previous version (or nothing) in place.  Stdlib only."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable


def write_atomic(path: str | os.PathLike, write: Callable[[Path], None]) -> None:
    """Write `path` through a temporary file beside it and a rename."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    write(tmp)
    os.replace(tmp, path)


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """`path` gets `text`, atomically."""
    write_atomic(path, lambda tmp: tmp.write_text(text))
