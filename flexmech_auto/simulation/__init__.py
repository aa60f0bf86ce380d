"""Time-domain verification beside the continuation (`flexmech simulate`).

The same generated equations AUTO continues, integrated over many crank turns at each
crank speed of a sweep, up and down, each speed starting from the last state of the
previous one (so the jumps show their hysteresis); the up sweep starts from rest at the
lowest speed, the down sweep where a run-up from there arrives at the highest (rest is
no state of the motion there: ``simulation.sweep``):

* the drive is put on its circle (oscillator state (sin u, cos u), u the crank angle);
  the independent coordinates and their speeds y (``layout.state`` without the
  oscillator's ``xs, yc``: n = NDIM - 2 of them, any number of modes) obey the
  2 pi-periodic ODE y' = f(y, u), ' = d/du, of FUNC's first n components;
* the integrator is DOP853 in C (csrc/fm_integrate.c), linked into one shared library
  with the model's FUNC and called once per speed through ctypes: no Python in the
  inner loop (measured against scipy's solve_ivp, GSL and others in
  bench/README-simulate.md: 18x faster than solve_ivp's DOP853 through a callback; the
  issue's 201 speeds x 300 turns both ways take ~37 s of CPU per direction, one thread
  each);
* after `transient` turns, every turn's end (u = 0 mod 2 pi) is recorded: the Poincare
  points of the once-per-turn map;
* over the recorded turns one tangent vector of the variational equations
  v' = J v, J the n x n block of FUNC's own dfdu (IJAC = 1), renormalised once per turn,
  gives the largest Lyapunov exponent **per crank turn** (divide by 2 pi for per unit of
  u = crank angle; per second of time multiply by the crank speed in turns per second).
  On a stable periodic orbit of k turns it is ln|mu| / k, mu the orbit's largest
  non-trivial Floquet multiplier: negative; it reaches 0 at a fold or flip and is
  positive on a chaotic attractor.

Beside the simulated points, `auto_orbits` gives the AUTO branches' own Poincare points:
for every labelled orbit of a curve's (or a cascade's) s-files, the state where the
oscillator's angle is 0 mod 2 pi, by AUTO's own piecewise polynomials (degree NCOL on
each mesh interval).  AUTO's orbit starts at crank angle 0 only where STPNT put it
((xs, yc) = (0, 1) at t = 0): its integral phase condition lets the orbit slide in time
along a continuation, and a branch switch at a flip starts wherever the flip's orbit
was.  Measured at t = 0: 4e-6 .. 0.018 rad along the M = 2, R1 = 0.04 curve, 0.19 rad on
its period-2 branch, 0.04 .. 0.05 rad for M = 9.2, R1 = 0.087; the first mesh point
would be off by that times ``|gamma'|``, ~3e-3, against the 1e-6 asked for.  So the point
is located by the oscillator's angle, not taken as the first mesh point.

Plain data and files: no plotting here (`plotting_time` draws ``bifurcation.png``).

The package, one concern a module: ``simulation.integrator`` (the compiled library and
`TurnIntegrator`), ``simulation.results`` (`Sweep`, `AutoOrbit`, `Simulation`),
``simulation.points`` (`period_of`, `set_distance`, `jumps` on the recorded points),
``simulation.orbits`` (AUTO's own Poincare points: `poincare_points_of`, `auto_orbits`),
``simulation.sweep`` (`compute_simulation` and the sweep of one direction) and
``simulation.outputs`` (`write_simulation_outputs`).
"""

from .integrator import TurnIntegrator, integrator_library
from .orbits import auto_orbits, poincare_points_of
from .outputs import write_simulation_outputs
from .points import jumps, period_of, set_distance
from .results import AutoOrbit, Simulation, Sweep
from .sweep import compute_simulation

# The settings are public too, as they were in the single module (not in __all__: they
# were never documented), and `events_of` (private there; the sweep's module uses it now).
from .integrator import DEFAULT_ATOL, DEFAULT_RTOL, INTEGRATOR_SOURCE, STATUS_NAMES  # noqa: E402,F401
from .orbits import TWO_PI, events_of  # noqa: E402,F401
from .points import MAX_PERIOD, PERIOD_TOL, PERIOD_WINDOW  # noqa: E402,F401
from .sweep import DEFAULT_TRANSIENT, DEFAULT_TURNS, DIRECTIONS  # noqa: E402,F401

__all__ = [
    "integrator_library", "TurnIntegrator", "Sweep", "AutoOrbit", "Simulation", "period_of", "set_distance",
    "jumps", "poincare_points_of", "auto_orbits", "compute_simulation", "write_simulation_outputs",
]
