"""Atomic file writes: a reader never sees half a file, an interrupted run leaves the
previous version (or nothing) in place.  Stdlib only."""

from __future__ import annotations

import os
import threading
from pathlib import Path
from typing import Callable


def private_suffix() -> str:
    """A suffix no other writer uses at the same time: this process and this thread
    (the re-runs of one curve write from several threads of one process)."""
    return f".tmp{os.getpid()}-{threading.get_ident()}"


def write_atomic(path: str | os.PathLike, write: Callable[[Path], None]) -> None:
    """Write `path` through a temporary file beside it and a rename; a write that fails
    leaves no temporary file behind."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}{private_suffix()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """`path` gets `text`, atomically."""
    write_atomic(path, lambda tmp: tmp.write_text(text))
