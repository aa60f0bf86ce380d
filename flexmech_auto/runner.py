"""AUTO-07p process control: find the AUTO install, build a user executable, run it.

This module owns everything that touches AUTO as a program: where it is installed
(`AutoInstall`, resolved once), how a user file (C or Fortran) is compiled and linked
against it (`build_executable`, cached by a hash of sources and flags), and how one run
is carried out in its own directory (`run_auto` -> `RunResult`).  It parses nothing:
the fort.7/8/9 files it keeps are read by `flexmech_auto.fortfiles`.  It imports nothing
from the rest of the package (stdlib only).

AUTO's conventions followed here (AUTO-07p manual, "AUTO Commands" and "Files"):
``fort.2`` holds the constants, ``fort.3`` an optional restart solution; a run writes
``fort.7`` (bifurcation diagram), ``fort.8`` (solutions) and ``fort.9`` (diagnostics),
which the CLUI renames ``b.NAME``, ``s.NAME`` and ``d.NAME``.  The same is done here.
"""

from __future__ import annotations

import hashlib
import os
import select
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

# Where a build made by `make auto` lives, relative to the project root.
PROJECT_BUILD_SUBDIR = Path("build") / "auto-07p"
# Debian's package `auto-07p` (v0.9.2) installs here, with its headers in /usr/include.
DEBIAN_AUTO_DIR = Path("/usr/lib/auto-07p")
# AUTO is built with OpenMP.  On a 2-core machine with another process busy, its default
# threading made one continuation 8x slower (35 s instead of 4 s), so every AUTO process
# gets an explicit thread count: 1 unless the caller says otherwise.
DEFAULT_OMP_THREADS = 1
# Seconds one AUTO run may take before it is stopped and reported.
DEFAULT_TIMEOUT = 600.0
# How often a running AUTO's fort.7 is checked for NaN points.
NAN_POLL_SECONDS = 0.05
# The raw output files of a run, and the names AUTO's CLUI gives them (b./s./d.NAME).
FORT_OUTPUTS = {"fort.7": "b", "fort.8": "s", "fort.9": "d"}


class AutoError(RuntimeError):
    """Base class of every failure of AUTO or its toolchain."""


class AutoNotFoundError(AutoError):
    """No usable AUTO-07p install was found; the message lists where we looked."""


class AutoBuildError(AutoError):
    """Compiling or linking a user file failed; the message quotes the compiler."""


class AutoTimeoutError(AutoError):
    """An AUTO run exceeded its time limit."""


class AutoRunError(AutoError):
    """An AUTO run crashed, exited non-zero or wrote no output."""


def _project_root() -> Path:
    """The source checkout this package was imported from (editable install)."""
    return Path(__file__).resolve().parent.parent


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
        from .autobuild import default_prefix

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


def _run_tool(cmd: Sequence[str], cwd: Path, what: str) -> None:
    proc = subprocess.run(list(cmd), cwd=cwd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise AutoBuildError(
            f"{what} failed (exit {proc.returncode}):\n$ {' '.join(map(str, cmd))}\n"
            f"{proc.stdout}{proc.stderr}".rstrip()
        )


def _build_key(sources: list[Path], include_dirs: list[Path], flags: str) -> str:
    """Hash of every source's name and bytes, the headers in the include directories and
    the flags: what decides whether a cached build is still good."""
    digest = hashlib.sha256(flags.encode())
    for s in sources:
        digest.update(s.name.encode() + b"\0" + s.read_bytes() + b"\0")
    for d in include_dirs:  # headers change the build too
        for h in sorted(d.glob("*.h")):
            digest.update(h.name.encode() + b"\0" + h.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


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
    key = _build_key(sources, includes, repr((toolchain, str(install.root), str(install.include_dir), auto_stamp)))
    cache = Path(cache_dir).resolve() / f"{source.stem}-{key}"
    exe = cache / f"{source.stem}.exe"
    if exe.is_file():
        return exe

    toolchain.check()
    tmp = cache.with_name(cache.name + f".tmp{os.getpid()}")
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
        _run_tool(cmd, tmp, f"compiling {s.name}")
        objects.append(str(obj))
    link = [toolchain.fc, *toolchain.fflags, f"-L{install.lib_dir}", *objects]
    link += [str(o) for o in install.objects]
    if is_c:
        link.append("-lauto_c")
    link += ["-lm", "-o", str(tmp / exe.name)]
    _run_tool(link, tmp, f"linking {source.stem} against AUTO in {install.root}")
    return _publish(tmp, cache, exe)


def _publish(tmp: Path, cache: Path, product: Path) -> Path:
    """Rename a finished build directory into the cache, atomically; a concurrent builder
    of the same key leaves an identical result, which is then used."""
    try:
        tmp.rename(cache)
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        if not product.is_file():
            raise
    return product


@dataclass(frozen=True)
class RunResult:
    """One finished AUTO run.

    Attributes
    ----------
    workdir : Path
        The run's own directory; holds ``fort.2``, ``b.NAME``, ``s.NAME``, ``d.NAME``
        and ``stdout.NAME`` (AUTO's terminal output).
    name : str
        The run's name, the suffix of the kept files.
    returncode : int
    seconds : float
        Wall time of the AUTO process.
    stdout : str
        AUTO's terminal output (the table of points it prints).
    """

    workdir: Path
    name: str
    returncode: int
    seconds: float
    stdout: str = field(repr=False)
    stopped: str = ""          # why the runner stopped AUTO early (NaN), if it did

    @property
    def b(self) -> Path:
        """The bifurcation diagram (fort.7)."""
        return self.workdir / f"b.{self.name}"

    @property
    def s(self) -> Path:
        """The solutions (fort.8)."""
        return self.workdir / f"s.{self.name}"

    @property
    def d(self) -> Path:
        """The diagnostics (fort.9)."""
        return self.workdir / f"d.{self.name}"


class _ExitWaiter:
    """Waits for an AUTO process to exit, up to a number of seconds at a time.

    On Linux it polls a pidfd, which wakes the moment AUTO exits.  ``Popen.wait(timeout)``
    instead sleeps in steps growing to 50 ms, so that it may see a run's end up to 50 ms
    late (bench/README.md, "Changes and what they saved"); it remains the fallback
    elsewhere."""

    def __init__(self, proc: subprocess.Popen):
        self.proc = proc
        try:
            self.fd = os.pidfd_open(proc.pid)
        except (AttributeError, OSError):
            self.fd = None
        if self.fd is not None:
            self.poller = select.poll()
            self.poller.register(self.fd, select.POLLIN)

    def exited(self, seconds: float) -> bool:
        """Whether the process exited within `seconds` (it is reaped when it has)."""
        if self.fd is None:
            try:
                self.proc.wait(timeout=seconds)
                return True
            except subprocess.TimeoutExpired:
                return False
        if not self.poller.poll(seconds * 1000.0):
            return False
        self.proc.wait()
        return True

    def close(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def run_auto(
    executable: str | os.PathLike,
    constants: str | os.PathLike,
    workdir: str | os.PathLike,
    name: str,
    *,
    restart: str | os.PathLike | None = None,
    timeout: float = DEFAULT_TIMEOUT,
    omp_threads: int = DEFAULT_OMP_THREADS,
    extra_files: Sequence[str | os.PathLike] = (),
) -> RunResult:
    """Run an AUTO executable once in `workdir`, keeping its raw output as b./s./d.NAME.

    Parameters
    ----------
    executable : path
        From `build_executable`.
    constants : path
        A constants file (``c.NAME``, keyword or numeric format); copied to ``fort.2``.
    workdir : path
        The run's directory, created if missing.  Earlier b./s./d.NAME there are replaced
        only once this run has finished.
    name : str
        Suffix of the kept files.
    restart : path, optional
        A solutions file (``s.NAME``) copied to ``fort.3``, for IRS != 0.
    timeout : float
        Seconds before the run is stopped (`AutoTimeoutError`).
    omp_threads : int
        ``OMP_NUM_THREADS`` of the AUTO process.
    extra_files : paths
        Further files copied into `workdir` (e.g. data read by the user file).

    Raises
    ------
    AutoTimeoutError, AutoRunError
        Quoting the tail of AUTO's output.
    """
    exe = Path(executable).resolve()
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    scratch = workdir / f".run-{name}-{os.getpid()}"
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir()
    shutil.copyfile(constants, scratch / "fort.2")
    if restart is not None:
        shutil.copyfile(restart, scratch / "fort.3")
    for f in extra_files:
        shutil.copy(f, scratch / Path(f).name)
    env = dict(os.environ, OMP_NUM_THREADS=str(omp_threads))
    start = time.perf_counter()
    out_path, err_path = scratch / ".stdout", scratch / ".stderr"
    with open(out_path, "wb") as out_f, open(err_path, "wb") as err_f:
        proc = subprocess.Popen([str(exe)], cwd=scratch, stdout=out_f, stderr=err_f, env=env)
        nan_at, timed_out, seen = None, False, 0
        waiter = _ExitWaiter(proc)
        try:
            while True:
                if waiter.exited(NAN_POLL_SECONDS):       # returns as soon as AUTO exits
                    break
                if time.perf_counter() - start > timeout:
                    timed_out = True
                else:
                    # AUTO does not stop when FUNC returns NaN (a mechanism that cannot assemble):
                    # it goes on writing NaN points.  Watch fort.7 and stop the run at the first.
                    nan_at, seen = _first_nan(scratch / "fort.7", seen)
                if timed_out or nan_at is not None:
                    proc.kill()
                    proc.wait()
                    break
        finally:
            waiter.close()
        if nan_at is None and not timed_out:
            nan_at, _ = _first_nan(scratch / "fort.7", seen)
    output = out_path.read_bytes().decode(errors="replace") + err_path.read_bytes().decode(errors="replace")
    out_path.unlink()
    err_path.unlink()
    seconds = time.perf_counter() - start
    if timed_out:
        _keep_outputs(scratch, workdir, name + ".timeout", output)
        raise AutoTimeoutError(
            f"AUTO run {name!r} ({exe.name}) exceeded {timeout:g} s; partial output kept in "
            f"{workdir} as *.{name}.timeout. Last lines:\n{_tail(output)}"
        )
    if nan_at is not None:
        # The points before the first NaN are good: keep them under the run's own name,
        # with fort.7 and fort.9 cut before the first NaN (the kill may also have cut a
        # record in half).
        _truncate_before_nan(scratch / "fort.7", separator=None)
        _truncate_before_nan(scratch / "fort.9", separator=b"=====")
        _drop_last_fort8_record(scratch / "fort.8")
        _keep_outputs(scratch, workdir, name, output)
        return RunResult(workdir=workdir, name=name, returncode=0, seconds=seconds, stdout=output,
                         stopped=f"AUTO produced NaN in fort.7 line {nan_at} and was stopped; "
                                 f"FUNC said: {_flexmech_messages(output) or 'nothing'}")
    if proc.returncode != 0:
        _keep_outputs(scratch, workdir, name + ".failed", output)
        raise AutoRunError(
            f"AUTO run {name!r} ({exe.name}) failed with exit code {proc.returncode}"
            f"{_signal_note(proc.returncode)}; output kept in {workdir} as *.{name}.failed. "
            f"Last lines:\n{_tail(output)}"
        )
    if not (scratch / "fort.7").is_file():
        _keep_outputs(scratch, workdir, name + ".failed", output)
        raise AutoRunError(
            f"AUTO run {name!r} ({exe.name}) wrote no fort.7. Last lines:\n{_tail(output)}"
        )
    _keep_outputs(scratch, workdir, name, output)
    return RunResult(workdir=workdir, name=name, returncode=proc.returncode, seconds=seconds, stdout=output)


def _keep_outputs(scratch: Path, workdir: Path, name: str, output: str) -> None:
    """Move fort.7/8/9 to b./s./d.NAME (atomic renames) and drop the scratch directory."""
    (scratch / "stdout").write_text(output)
    for fort, prefix in FORT_OUTPUTS.items():
        src = scratch / fort
        if not src.is_file():
            src.write_text("")  # AUTO writes no fort.8/9 for some runs; keep the set complete
        os.replace(src, workdir / f"{prefix}.{name}")
    os.replace(scratch / "stdout", workdir / f"stdout.{name}")
    os.replace(scratch / "fort.2", workdir / f"c.{name}")
    shutil.rmtree(scratch, ignore_errors=True)


def _first_nan(fort7: Path, offset: int) -> tuple[int | None, int]:
    """(line number of the first NaN in fort.7 at or after byte `offset`, new offset)."""
    try:
        with open(fort7, "rb") as f:
            f.seek(offset)
            chunk = f.read()
    except FileNotFoundError:
        return None, offset
    end = chunk.rfind(b"\n") + 1          # only whole lines
    pos = chunk.find(b"NaN", 0, end)
    if pos < 0:
        return None, offset + end
    with open(fort7, "rb") as f:
        line = f.read(offset + pos).count(b"\n") + 1
    return line, offset + end


def _truncate_before_nan(path: Path, separator: bytes | None) -> None:
    """Cut a file before the line holding its first NaN; with `separator`, before the last
    line starting with it that precedes the NaN (fort.9 separates points with '====')."""
    if not path.is_file():
        return
    data = path.read_bytes()
    pos = data.find(b"NaN")
    if pos < 0:
        end = data.rfind(b"\n") + 1
    else:
        end = data.rfind(b"\n", 0, pos) + 1
        if separator is not None:
            sep = data.rfind(b"\n" + separator, 0, end)
            end = sep + 1 if sep >= 0 else 0
    path.write_bytes(data[:end])


def _drop_last_fort8_record(path: Path) -> None:
    """Cut fort.8 before its last solution, which the kill may have cut in half.  A
    record starts with a header line of 12 or more integers (IBR NTOT ITP LAB ...; AUTO
    manual, "fort.8"); the one solution lost is the last label before the NaN."""
    if not path.is_file():
        return
    data = path.read_bytes()
    starts, pos = [], 0
    for line in data.splitlines(keepends=True):
        fields = line.split()
        if len(fields) >= 12 and all(f.lstrip(b"-").isdigit() for f in fields):
            starts.append(pos)
        pos += len(line)
    path.write_bytes(data[:starts[-1]] if starts else b"")


def _flexmech_messages(output: str) -> str:
    return " ".join(line.strip() for line in output.splitlines() if line.startswith("flexmech:"))


def _tail(text: str, lines: int = 25) -> str:
    return "\n".join(text.rstrip().splitlines()[-lines:])


def _signal_note(returncode: int) -> str:
    if returncode < 0:
        import signal

        try:
            return f" (killed by {signal.Signals(-returncode).name})"
        except ValueError:
            return f" (killed by signal {-returncode})"
    return ""
