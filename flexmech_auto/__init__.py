"""flexmech-auto: stability of high-speed flexible mechanisms with AUTO-07p.

Re-exports only.  The pipeline (Beale & Lee 1996, J. Sound Vib. 192(5) 941-957):
mechanism energies and constraints -> Lagrange equations with multipliers (eq. 10-14) ->
C user file for AUTO with the partitioned FUNC of section 3 -> periodic-orbit continuation
-> fort.7/8/9 -> resonance curves and stability boundaries.
"""

__version__ = "0.1.0"

from .fortfiles import (ParseError, read_constants, read_fort7, read_fort8, read_fort9,  # noqa: E402
                        write_constants)
from .runner import AutoInstall, RunResult, build_executable, run_auto  # noqa: E402

__all__ = ["AutoInstall", "ParseError", "RunResult", "build_executable", "read_constants", "read_fort7",
           "read_fort8", "read_fort9", "run_auto", "write_constants", "__version__"]
