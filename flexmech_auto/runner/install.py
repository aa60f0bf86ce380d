"""Where AUTO-07p is installed: `AutoInstall`, found once by `AutoInstall.locate`.

An install is usable when it holds AUTO's Fortran objects (``lib/*.o``), its C library
(``lib/libauto_c.a``) and the header ``auto_f2c.h`` (in ``include/`` or, for Debian's
package, ``/usr/include``).  Stdlib only.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .errors import AutoNotFoundError

# Where a build made by `make auto` lives, relative to the project root.
PROJECT_BUILD_SUBDIR = Path("build") / "auto-07p"
# Debian's package `auto-07p` (v0.9.2) installs here, with its headers in /usr/include.
DEBIAN_AUTO_DIR = Path("/usr/lib/auto-07p")


def _project_root() -> Path:
    """The source checkout this package was imported from (editable install)."""
    return Path(__file__).resolve().parent.parent.parent


@dataclass(frozen=True)
class AutoInstall:
    """A usable AUTO-07p install: its object files, C library and header.

    Attributes
    ----------
    root : Path
        The AUTO directory (``AUTO_DIR``): holds ``lib/*.o`` and ``lib/libauto_c.a``.
    include_dir : Path
        Directory holding ``auto_f2c.h`` (``root/include``, or ``/usr/include`` for
        Debian's package).
    source : str
        How it was found (``argument``, ``AUTO_DIR``, ``project build``, ``Debian``).
    """

    root: Path
    include_dir: Path
    source: str

    @property
    def lib_dir(self) -> Path:
        return self.root / "lib"

    @property
    def objects(self) -> list[Path]:
        """AUTO's Fortran objects, linked into every executable (as cmds.make does)."""
        return sorted(self.lib_dir.glob("*.o"))

    @property
    def python_dir(self) -> Path:
        """AUTO's own Python package (``python/auto``), used by tests as a reference."""
        return self.root / "python"

    @classmethod
    def locate(cls, auto_dir: str | os.PathLike | None = None) -> "AutoInstall":
        """Find AUTO: the argument, then ``$AUTO_DIR``, then ``make auto``'s build in a
        checkout, then ``flexmech build-auto``'s in the user's data directory, then Debian.

        Raises
        ------
        AutoNotFoundError
            With every place looked at and what was missing there, and how to fix it.
        """
        from ..autobuild import default_prefix

        candidates: list[tuple[str, Path]] = []
        if auto_dir is not None:
            candidates.append(("argument", Path(auto_dir)))
        elif os.environ.get("AUTO_DIR"):
            candidates.append(("AUTO_DIR", Path(os.environ["AUTO_DIR"])))
        else:
            candidates.append(("project build", _project_root() / PROJECT_BUILD_SUBDIR))
            candidates.append(("flexmech build-auto", default_prefix()))
            candidates.append(("Debian", DEBIAN_AUTO_DIR))
        problems = []
        for source, root in candidates:
            problem = _check_auto_dir(root)
            if problem is None:
                include = root / "include"
                if not (include / "auto_f2c.h").is_file():
                    include = Path("/usr/include")
                return cls(root=root.resolve(), include_dir=include, source=source)
            problems.append(f"  {source}: {root}: {problem}")
        raise AutoNotFoundError(
            "no usable AUTO-07p install found. Looked at:\n"
            + "\n".join(problems)
            + "\nFix: run `flexmech build-auto` (builds AUTO-07p v0.9.3 from public source into "
            f"{default_prefix()}), or `make auto` in a checkout, or set AUTO_DIR to an existing build (a directory with "
            "lib/libauto_c.a and lib/*.o), e.g. AUTO_DIR=/usr/lib/auto-07p after "
            "`apt-get install auto-07p`."
        )


def _check_auto_dir(root: Path) -> str | None:
    """Why `root` is not a usable AUTO build, or None if it is."""
    if not root.is_dir():
        return "no such directory"
    lib = root / "lib"
    if not (lib / "libauto_c.a").is_file():
        return "lib/libauto_c.a is missing"
    if not any(lib.glob("*.o")):
        return "lib/*.o (AUTO's Fortran objects) are missing"
    if not (root / "include" / "auto_f2c.h").is_file() and not Path("/usr/include/auto_f2c.h").is_file():
        return "auto_f2c.h not found in include/ or /usr/include"
    return None
