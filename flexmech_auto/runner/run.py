"""One AUTO run in its own directory: `run_auto` -> `RunResult`.

AUTO's conventions followed here (AUTO-07p manual, "AUTO Commands" and "Files"):
``fort.2`` holds the constants, ``fort.3`` an optional restart solution; a run writes
``fort.7`` (bifurcation diagram), ``fort.8`` (solutions) and ``fort.9`` (diagnostics),
which the CLUI renames ``b.NAME``, ``s.NAME`` and ``d.NAME``.  The same is done here.
Stdlib only; the files kept are read by `flexmech_auto.fortfiles`.
"""

from __future__ import annotations

import os
import select
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from .errors import AutoRunError, AutoTimeoutError
from .nan import drop_last_fort8_record, first_nan, truncate_before_nan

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
                    nan_at, seen = first_nan(scratch / "fort.7", seen)
                if timed_out or nan_at is not None:
                    proc.kill()
                    proc.wait()
                    break
        finally:
            waiter.close()
        if nan_at is None and not timed_out:
            nan_at, _ = first_nan(scratch / "fort.7", seen)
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
        truncate_before_nan(scratch / "fort.7", separator=None)
        truncate_before_nan(scratch / "fort.9", separator=b"=====")
        drop_last_fort8_record(scratch / "fort.8")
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
