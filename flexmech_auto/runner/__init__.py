"""AUTO-07p process control: find the AUTO install, build a user executable, run it.

This package owns everything that touches AUTO as a program: where it is installed
(`AutoInstall`, resolved once; ``runner.install``), how a user file (C or Fortran) is
compiled and linked against it (`build_executable`, cached by a hash of sources and
flags; ``runner.build``), and how one run is carried out in its own directory
(`run_auto` -> `RunResult`; ``runner.run``, with ``runner.nan`` for a run that went NaN).
Its failures are the `AutoError` classes of ``runner.errors``.  It parses nothing: the
fort.7/8/9 files it keeps are read by `flexmech_auto.fortfiles`.  It imports nothing from
the rest of the package but `flexmech_auto.autobuild` (stdlib only).

AUTO's conventions followed here (AUTO-07p manual, "AUTO Commands" and "Files"):
``fort.2`` holds the constants, ``fort.3`` an optional restart solution; a run writes
``fort.7`` (bifurcation diagram), ``fort.8`` (solutions) and ``fort.9`` (diagnostics),
which the CLUI renames ``b.NAME``, ``s.NAME`` and ``d.NAME``.  The same is done here.
"""

from .build import Toolchain, build_executable
from .errors import AutoBuildError, AutoError, AutoNotFoundError, AutoRunError, AutoTimeoutError
from .install import AutoInstall
from .run import RunResult, run_auto

# The settings are public too, as they were in the single module (not in __all__: they
# were never documented).
from .install import DEBIAN_AUTO_DIR, PROJECT_BUILD_SUBDIR  # noqa: E402,F401
from .run import DEFAULT_OMP_THREADS, DEFAULT_TIMEOUT, FORT_OUTPUTS, NAN_POLL_SECONDS  # noqa: E402,F401

__all__ = [
    "AutoError", "AutoNotFoundError", "AutoBuildError", "AutoTimeoutError", "AutoRunError",
    "AutoInstall", "Toolchain", "build_executable", "RunResult", "run_auto",
]
