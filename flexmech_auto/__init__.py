"""flexmech-auto: stability of high-speed flexible mechanisms with AUTO-07p.

For example::

    import flexmech_auto as fm
    c = fm.curve("slider_crank", R1=0.04, M=2, mu1=0.085, V_min=0.1, V_max=1.35, out="c")
    c.events, c.plot(), fm.load_curve("c")
    b = fm.boundaries("slider_crank", M=2, mu1=0.085, R1=(0.01, 0.25), V_min=0.2, V_max=1.4)

Re-exports only (the API is `flexmech_auto.api`).  The pipeline (Beale & Lee 1996, J. Sound Vib. 192(5) 941-957):
mechanism energies and constraints -> Lagrange equations with multipliers (eq. 10-14) ->
C user file for AUTO with the partitioned FUNC of section 3 -> periodic-orbit continuation
-> fort.7/8/9 -> resonance curves and stability boundaries.
"""

__version__ = "0.1.0"

from .fortfiles import (ParseError, read_constants, read_fort7, read_fort8, read_fort9,  # noqa: E402
                        solution_by_label, write_constants)
from .runner import AutoInstall, RunResult, build_executable, run_auto  # noqa: E402
from .physical import Rig, SliderCrankRig, load_rig, paper_experiment_rig, paper_rig  # noqa: E402
from .api import BoundaryMap, CascadeMap, Curve, boundaries, cascade, curve, load_curve, simulate  # noqa: E402
from .continuation.rig import model_rig  # noqa: E402
from .studies.safe_speeds import safe_speeds  # noqa: E402

__all__ = ["AutoInstall", "BoundaryMap", "CascadeMap", "Curve", "cascade", "ParseError", "RunResult", "SliderCrankRig", "boundaries",
           "build_executable", "curve", "load_curve", "paper_experiment_rig", "read_constants", "read_fort7",
           "read_fort8", "read_fort9", "run_auto", "simulate", "solution_by_label", "write_constants", "__version__",
           "Rig", "load_rig", "paper_rig", "model_rig", "safe_speeds"]
