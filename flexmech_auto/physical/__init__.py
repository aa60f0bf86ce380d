"""Mechanisms in physical units: the non-dimensional groups of Beale & Lee (1996), eq. (34)
(``gamma, R1, V, M, F, mu1``), a rig of any mechanism built from parts (`Rig`, its
lengths, sections, masses, forces, damping and crank speeds) mapped onto a model's
parameters (`map_rig`), and the paper's slider-crank rig (`SliderCrankRig`, one case).

Its modules, each pure arithmetic or data (numpy and the standard library only, nothing
else from the package; no model is run and no file read):

* ``physical.units``: a tiny explicit unit table (`UNITS`) and conversions to SI;
* ``physical.nondimensional``: the beam frequency and the groups of eq. (34);
* ``physical.rig``: the `SliderCrankRig` description;
* ``physical.rig_description``: `Rig`, any mechanism in physical units (`load_rig` from a
  TOML or JSON file);
* ``physical.rig_map``: `map_rig`, a `Rig` on a model's parameters (`RigMapping`), from
  the model's own part dimensions, and the damping of every mode;
* ``physical.experiment``: the apparatus of the paper's section 4.1.2 (M = 9.2) and the
  speeds it reports, as data (`EXPERIMENT`, `EXPERIMENT_EVENTS`, `paper_experiment_rig`).

Every public name is importable from ``flexmech_auto.physical`` itself.

Relations (Beale & Lee 1996, eq. 34, with the force scaling corrected as explained at
`nondimensional_force`):

========================  ====================================================
first natural frequency   ``f1 = (pi / (2 L**2)) sqrt(EI / mbar)``  [Hz], pinned-pinned
                          Euler-Bernoulli beam, mode ``sin(pi x / L)``
speed ratio               ``V = omega / omega1 = rpm / 60 / f1``, i.e.
                          ``V**2 = mbar L**4 omega**2 / (pi**4 EI)``
mass ratio                ``M = Ms / (mbar L)``
crank ratio               ``R1 = a / L``
deflection                ``gamma = q1 / L`` (``q1`` = mid-span deflection)
force                     ``F = P / (mbar L**2 omega**2)`` (F > 0 compresses the rod)
damping                   ``mu1 = 2 zeta / V``  (``zeta`` = damping ratio of mode 1)
========================  ====================================================

The damping relation follows from the linear part of eq. (35),
``gamma'' + mu1 gamma' + gamma / V**2 = 0`` with ``' = d/du``, ``u = omega t``: its natural
frequency in ``u``-time is ``1/V``, so ``zeta = mu1 V / 2``.  A constant ``mu1`` (as the
paper uses) is therefore a damping ratio that grows with speed.  The paper's pairing
"damping ratio 0.02 (mu1 = 0.085)" holds only at ``V = 2 (0.02) / 0.085 = 0.4706``
(1073 rpm at 38 Hz); no speed-independent convention (``mu1 = zeta``, ``2 zeta``,
``4 zeta``, ``2 pi zeta``) gives 0.085.  See `PAPER_MU1_PAIRING_V`.

References
----------
D. G. Beale and S. W. Lee, "A numerical method for stability analysis of pinned flexible
mechanisms", J. Sound Vib. 192(5) (1996) 941-957, eq. (34)-(35) and section 4.1.2.
"""

from .experiment import (EXPERIMENT, EXPERIMENT_EVENTS, EXPERIMENT_SOURCE, PAPER_DAMPING_RATIO, PAPER_M_PRINTED,
                         PAPER_MU1, PAPER_MU1_PAIRING_V, PAPER_RPM, ReportedEvent, paper_experiment_rig, paper_rig)
from .nondimensional import (bending_stiffness_from_frequency, damping_ratio_from_mu1, first_frequency_hz,
                             mu1_from_damping_ratio, nondimensional_force, omega_from_V, physical_force,
                             rpm_from_V, V_from_omega, V_from_rpm)
from .rig import SliderCrankRig
from .rig_description import Rig, load_rig, rig_from_dict
from .rig_map import ModeDamping, RigMapping, map_rig
from .units import UNITS, UnitError, convert, from_si, to_si

# Public as well, though not in __all__ (as in the single module): the unit constants and
# the events' tolerances.
from .experiment import EVENT_LOOSE_REL_TOL, EVENT_REL_TOL  # noqa: E402,F401
from .units import INCH, POUND, POUND_FORCE, PSI, STANDARD_GRAVITY  # noqa: E402,F401

__all__ = [
    "UnitError", "UNITS", "convert", "to_si", "from_si",
    "first_frequency_hz", "bending_stiffness_from_frequency",
    "V_from_rpm", "rpm_from_V", "V_from_omega", "omega_from_V",
    "mu1_from_damping_ratio", "damping_ratio_from_mu1",
    "nondimensional_force", "physical_force",
    "SliderCrankRig", "ReportedEvent", "Rig", "load_rig", "rig_from_dict", "RigMapping", "ModeDamping", "map_rig",
    "PAPER_MU1", "PAPER_DAMPING_RATIO", "PAPER_MU1_PAIRING_V", "PAPER_M_PRINTED",
    "EXPERIMENT", "EXPERIMENT_EVENTS", "EXPERIMENT_SOURCE", "paper_experiment_rig", "paper_rig", "PAPER_RPM",
]
