"""Compiling and publishing: a user file built into an AUTO executable, cached by content.

`build_executable` compiles a user file (C or Fortran) and links it against an
`AutoInstall` (AUTO's cmds.make).  The pieces it is made of are public for the other
builders of the package (`flexmech_auto.native.build_shared_library`): `run_tool` runs
one compiler command, `build_key` hashes what decides a build, and `publish` moves a
finished build into the cache atomically.  Stdlib only.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from .errors import AutoBuildError
from .install import AutoInstall


@dataclass(frozen=True)
class Toolchain:
    """Compilers and flags used to build user executables (AUTO's cmds.make defaults)."""

    cc: str = "cc"
    fc: str = "gfortran"
    cflags: tuple[str, ...] = ("-O2", "-std=gnu99")
    fflags: tuple[str, ...] = ("-O", "-fopenmp")

    def check(self) -> None:
        for tool in (self.cc, self.fc):
            if shutil.which(tool) is None:
                raise AutoBuildError(
                    f"compiler {tool!r} not found on PATH; install it "
                    "(Debian: apt-get install gcc gfortran) or run `make auto`, which installs gfortran"
                )


def run_tool(cmd: Sequence[str], cwd: Path, what: str) -> None:
    """Run one compiler or linker command in `cwd`.

    Raises
    ------
    AutoBuildError
        Saying `what` failed, with the command and the tool's own output.
    """
    proc = subprocess.run(list(cmd), cwd=cwd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise AutoBuildError(
            f"{what} failed (exit {proc.returncode}):\n$ {' '.join(map(str, cmd))}\n"
            f"{proc.stdout}{proc.stderr}".rstrip()
        )


def build_key(sources: list[Path], include_dirs: list[Path], flags: str) -> str:
    """Hash of every source's name and bytes, the headers in the include directories and
    the flags: what decides whether a cached build is still good."""
    digest = hashlib.sha256(flags.encode())
    for s in sources:
        digest.update(s.name.encode() + b"\0" + s.read_bytes() + b"\0")
    for d in include_dirs:  # headers change the build too
        for h in sorted(d.glob("*.h")):
            digest.update(h.name.encode() + b"\0" + h.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def publish(tmp: Path, cache: Path, product: Path) -> Path:
    """Rename a finished build directory into the cache, atomically; a concurrent builder
    of the same key leaves an identical result, which is then used.  Returns `product`."""
    try:
        tmp.rename(cache)
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        if not product.is_file():
            raise
    return product


def scratch_beside(cache: Path) -> Path:
    """A build directory beside `cache` that no other builder uses at the same time (this
    process and this thread), published into `cache` by `publish`.  (The runner stands
    alone, so this is not `atomic.private_suffix`, which does the same for files.)"""
    return cache.with_name(f"{cache.name}.tmp{os.getpid()}-{threading.get_ident()}")


def build_executable(
    source: str | os.PathLike,
    install: AutoInstall,
    cache_dir: str | os.PathLike,
    *,
    extra_sources: Sequence[str | os.PathLike] = (),
    include_dirs: Sequence[str | os.PathLike] = (),
    toolchain: Toolchain = Toolchain(),
) -> Path:
    """Compile a user file (``.c`` or ``.f90``/``.f``) and link it against AUTO.

    C: ``cc -I$AUTO/include -c``, then ``gfortran -fopenmp -L$AUTO/lib user.o
    $AUTO/lib/*.o -lauto_c``; Fortran: ``gfortran -fopenmp user.o $AUTO/lib/*.o``
    (AUTO's cmds.make).  The executable is cached in `cache_dir` under a hash of every
    source's bytes, the flags and the AUTO install, so an unchanged model is not rebuilt.

    Parameters
    ----------
    source : path
        The user file with FUNC, STPNT, BCND, ICND, FOPT, PVLS.
    extra_sources : paths
        Further C files linked in (e.g. ``csrc/fm_linalg.c``).
    include_dirs : paths
        Extra ``-I`` directories for C files (e.g. ``csrc/``).

    Returns
    -------
    Path
        The executable.

    Raises
    ------
    AutoBuildError
        Quoting the compiler's own output.
    """
    source = Path(source).resolve()
    sources = [source] + [Path(s).resolve() for s in extra_sources]
    for s in sources:
        if not s.is_file():
            raise AutoBuildError(f"source file not found: {s}")
    includes = [Path(d).resolve() for d in include_dirs]
    # AUTO rebuilt in place must relink: its objects' sizes and times are part of the key
    auto_stamp = [(p.name, p.stat().st_size, p.stat().st_mtime_ns) for p in install.objects + [install.lib_dir / "libauto_c.a"]]
    key = build_key(sources, includes, repr((toolchain, str(install.root), str(install.include_dir), auto_stamp)))
    cache = Path(cache_dir).resolve() / f"{source.stem}-{key}"
    exe = cache / f"{source.stem}.exe"
    if exe.is_file():
        return exe

    toolchain.check()
    tmp = scratch_beside(cache)
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    objects = []
    is_c = source.suffix == ".c"
    for s in sources:
        obj = tmp / (s.stem + ".o")
        if s.suffix == ".c":
            cmd = [toolchain.cc, *toolchain.cflags, f"-I{install.include_dir}"]
            cmd += [f"-I{d}" for d in includes] + ["-c", str(s), "-o", str(obj)]
        elif s.suffix in (".f90", ".f"):
            cmd = [toolchain.fc, *toolchain.fflags, "-c", str(s), "-o", str(obj)]
        else:
            raise AutoBuildError(f"unsupported source type {s.suffix!r} for {s} (need .c, .f90 or .f)")
        run_tool(cmd, tmp, f"compiling {s.name}")
        objects.append(str(obj))
    link = [toolchain.fc, *toolchain.fflags, f"-L{install.lib_dir}", *objects]
    link += [str(o) for o in install.objects]
    if is_c:
        link.append("-lauto_c")
    link += ["-lm", "-o", str(tmp / exe.name)]
    run_tool(link, tmp, f"linking {source.stem} against AUTO in {install.root}")
    return publish(tmp, cache, exe)
