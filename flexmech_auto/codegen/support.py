"""Where the hand-written C linked into every generated model lives.

A wheel ships ``csrc/`` inside the package as ``flexmech_auto/_csrc`` (setup.py); a
checkout uses ``csrc/`` beside the package.  `importlib.resources` finds the package
either way (an installed wheel, an editable install, a plain checkout).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

# The C files compiled with every model: dense LU, the Newton solve of the loop-closure
# constraints and the partitioned right-hand side (each file says what it owns).
CSRC_SOURCES = ("fm_linalg.c", "fm_newton.c", "fm_partition.c")


def csrc_dir() -> Path:
    """The directory of the hand-written C: the wheel's ``flexmech_auto/_csrc``, else the
    checkout's ``csrc/``."""
    package = Path(str(resources.files("flexmech_auto")))
    packaged = package / "_csrc"
    return packaged if packaged.is_dir() else package.parent / "csrc"


CSRC = csrc_dir()


def csrc_sources(*extra: str) -> list[Path]:
    """Paths of `CSRC_SOURCES` (and of `extra` files of csrc/) to compile with a model."""
    return [CSRC / name for name in CSRC_SOURCES + extra]
