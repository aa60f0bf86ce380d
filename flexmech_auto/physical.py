"""Convert between a physical slider-crank rig (lengths, masses, rpm, N) and the
non-dimensional groups of Beale & Lee (1996), eq. (34): ``gamma, R1, V, M, F, mu1``.

Owns a tiny explicit unit table, the `SliderCrankRig` description, and the apparatus of
the paper's section 4.1.2 (M = 9.2) as data.  Pure arithmetic: imports only numpy and
the standard library, nothing else from the package; runs no model and reads no file.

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

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "UnitError", "UNITS", "convert", "to_si", "from_si",
    "first_frequency_hz", "bending_stiffness_from_frequency",
    "V_from_rpm", "rpm_from_V", "V_from_omega", "omega_from_V",
    "mu1_from_damping_ratio", "damping_ratio_from_mu1",
    "nondimensional_force", "physical_force",
    "SliderCrankRig", "ReportedEvent",
    "PAPER_MU1", "PAPER_DAMPING_RATIO", "PAPER_MU1_PAIRING_V", "PAPER_M_PRINTED",
    "EXPERIMENT", "EXPERIMENT_EVENTS", "EXPERIMENT_SOURCE", "paper_experiment_rig",
]

# ---------------------------------------------------------------------------------------
# Units.  Every entry is "one <unit> in SI".  Exact definitions: international inch
# (1959) 0.0254 m; avoirdupois pound (1959) 0.45359237 kg; pound-force = 1 lb x standard
# gravity 9.80665 m/s**2 (ISO 80000-3).  "lb" is always pound-MASS here; force is "lbf".
# ---------------------------------------------------------------------------------------
INCH = 0.0254                      # m
POUND = 0.45359237                 # kg (pound-mass)
STANDARD_GRAVITY = 9.80665         # m/s**2
POUND_FORCE = POUND * STANDARD_GRAVITY   # N, = 4.4482216152605
PSI = POUND_FORCE / INCH**2        # Pa, = 6894.757293168...

UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3, "in": INCH},
    "mass": {"kg": 1.0, "lb": POUND},
    "mass per length": {"kg/m": 1.0, "lb/in": POUND / INCH},
    "density": {"kg/m^3": 1.0, "lb/in^3": POUND / INCH**3},
    # frequency in cycles per second; rad/s is an angular speed, 2 pi rad per cycle
    "frequency": {"Hz": 1.0, "rpm": 1.0 / 60.0, "rad/s": 1.0 / (2.0 * math.pi)},
    "pressure": {"Pa": 1.0, "MPa": 1e6, "GPa": 1e9, "psi": PSI},
    "force": {"N": 1.0, "lbf": POUND_FORCE},
    "bending stiffness": {"N m^2": 1.0, "lbf in^2": POUND_FORCE * INCH**2},
}


class UnitError(ValueError):
    """An unknown unit, or a conversion between units of different quantities."""


def _lookup(unit: str) -> tuple[str, float]:
    for quantity, table in UNITS.items():
        if unit in table:
            return quantity, table[unit]
    known = "; ".join(f"{q}: {', '.join(t)}" for q, t in UNITS.items())
    raise UnitError(f"unknown unit {unit!r}; known units are {known}")


def _check_quantity(unit: str, quantity: str) -> float:
    found, factor = _lookup(unit)
    if found != quantity:
        raise UnitError(f"unit {unit!r} is a {found} unit, expected a {quantity} unit "
                        f"({', '.join(UNITS[quantity])})")
    return factor


def to_si(value, unit: str, quantity: str | None = None):
    """Express `value` given in `unit` in SI (m, kg, kg/m, kg/m^3, Hz, Pa, N, N m^2).

    Parameters
    ----------
    value : float or ndarray
        Number(s) in `unit`.
    unit : str
        A key of one of the tables in `UNITS`, e.g. ``"in"``, ``"lb"``, ``"rpm"``.
    quantity : str, optional
        If given (a key of `UNITS`, e.g. ``"length"``), `unit` must belong to it.

    Returns
    -------
    float or ndarray
        `value` in the SI unit of its quantity.  Frequencies come out in Hz (cycles/s),
        also for ``"rpm"`` and ``"rad/s"``.

    Raises
    ------
    UnitError
        Unknown unit (the message names it and lists the known ones), or a unit of
        another quantity than `quantity`.

    Examples
    --------
    >>> to_si(1.0, "in")
    0.0254
    >>> to_si(2280.0, "rpm")
    38.0
    """
    factor = _lookup(unit)[1] if quantity is None else _check_quantity(unit, quantity)
    return value * factor


def from_si(value, unit: str, quantity: str | None = None):
    """Express an SI `value` in `unit`; the inverse of `to_si` (same parameters)."""
    factor = _lookup(unit)[1] if quantity is None else _check_quantity(unit, quantity)
    return value / factor


def convert(value, from_unit: str, to_unit: str):
    """Convert `value` from `from_unit` to `to_unit` (both of the same quantity).

    Examples
    --------
    >>> convert(1.0, "in", "mm")
    25.4
    >>> round(convert(10.0e6, "psi", "GPa"), 2)
    68.95

    Raises
    ------
    UnitError
        Unknown unit, or units of different quantities (e.g. ``"in"`` to ``"kg"``).
    """
    quantity, factor = _lookup(from_unit)
    return value * factor / _check_quantity(to_unit, quantity)


# ---------------------------------------------------------------------------------------
# Beam frequency and the non-dimensional groups (SI in, SI out)
# ---------------------------------------------------------------------------------------
def first_frequency_hz(length, bending_stiffness, mass_per_length):
    """First natural frequency of a pinned-pinned Euler-Bernoulli beam.

    ``f1 = omega1 / (2 pi)``, ``omega1 = (pi / L)**2 sqrt(EI / mbar)``, i.e.
    ``f1 = (pi / (2 L**2)) sqrt(EI / mbar)``.

    Parameters
    ----------
    length : float
        Rod length ``L`` [m].
    bending_stiffness : float
        ``EI`` [N m^2].
    mass_per_length : float
        ``mbar`` [kg/m].

    Returns
    -------
    float
        ``f1`` [Hz].

    References
    ----------
    Any vibration text, e.g. S. S. Rao, Mechanical Vibrations, table of beam frequencies
    (simply supported: ``omega_n = (n pi)**2 sqrt(EI / (rho A L**4))``).
    """
    return math.pi / (2.0 * length**2) * np.sqrt(bending_stiffness / mass_per_length)


def bending_stiffness_from_frequency(length, mass_per_length, first_frequency):
    """``EI`` [N m^2] that gives the pinned-pinned first frequency `first_frequency` [Hz].

    Inverse of `first_frequency_hz`: ``EI = mbar (2 L**2 f1 / pi)**2``; `length` [m],
    `mass_per_length` [kg/m].
    """
    return mass_per_length * (2.0 * length**2 * first_frequency / math.pi) ** 2


def V_from_rpm(rpm, f1_hz):
    """Speed ratio ``V = crank speed / first natural frequency = rpm / 60 / f1``.

    Parameters
    ----------
    rpm : float or ndarray
        Crank speed [rev/min].
    f1_hz : float
        First natural frequency of the rod [Hz].

    Returns
    -------
    float or ndarray
        ``V`` [-].  With the paper's 38 Hz, ``V = rpm / 2280``.
    """
    return rpm / 60.0 / f1_hz


def rpm_from_V(V, f1_hz):
    """Crank speed [rev/min] at speed ratio `V`: ``rpm = 60 f1 V``; inverse of `V_from_rpm`."""
    return 60.0 * f1_hz * V


def V_from_omega(omega, f1_hz):
    """``V = omega / (2 pi f1)`` for the crank speed `omega` [rad/s]."""
    return omega / (2.0 * math.pi * f1_hz)


def omega_from_V(V, f1_hz):
    """Crank speed ``omega = 2 pi f1 V`` [rad/s]; inverse of `V_from_omega`."""
    return 2.0 * math.pi * f1_hz * V


def mu1_from_damping_ratio(damping_ratio, V):
    """Non-dimensional damping ``mu1`` of eq. (35) from the modal damping ratio.

    ``mu1 = 2 zeta / V``.  Derivation: a viscous modal damping ``c`` in physical time,
    ``q'' + 2 zeta omega1 q' + omega1**2 q = 0`` (dots in ``t``), becomes in
    ``u = omega t`` ``gamma'' + (2 zeta omega1 / omega) gamma' + (omega1 / omega)**2 gamma
    = 0``, and ``omega / omega1 = V``.  The paper's pairing zeta = 0.02, mu1 = 0.085 holds
    only at ``V = PAPER_MU1_PAIRING_V`` (0.4706).

    Parameters
    ----------
    damping_ratio : float or ndarray
        ``zeta`` of the first rod mode [-].
    V : float or ndarray
        Speed ratio [-], > 0.

    Returns
    -------
    float or ndarray
        ``mu1`` [-].
    """
    return 2.0 * damping_ratio / V


def damping_ratio_from_mu1(mu1, V):
    """Damping ratio ``zeta = mu1 V / 2`` that a constant ``mu1`` represents at speed `V`.

    Inverse of `mu1_from_damping_ratio`; for the paper's ``mu1 = 0.085``,
    ``zeta = 0.0425 V``.
    """
    return mu1 * V / 2.0


def nondimensional_force(force, mass_per_length, length, omega):
    """Slider gas force in the paper's units: ``F = P / (mbar L**2 omega**2)``.

    Scaling corrected from the printed ``mbar L omega**2`` (eq. 34), which is not a force
    (kg/s^2): eq. (35) is eq. (29) divided by ``mbar L**2 omega**2 / 2`` and the energies
    by ``mbar L**3 omega**2``, so forces on the length-like coordinate ``s`` scale with
    ``mbar L**2 omega**2`` [N].

    Parameters
    ----------
    force : float or ndarray
        ``P`` [N], positive when it compresses the rod.
    mass_per_length : float
        ``mbar`` [kg/m].
    length : float
        ``L`` [m].
    omega : float or ndarray
        Crank speed [rad/s], > 0.

    Returns
    -------
    float or ndarray
        ``F`` [-].
    """
    return force / (mass_per_length * length**2 * omega**2)


def physical_force(F, mass_per_length, length, omega):
    """``P = F mbar L**2 omega**2`` [N]; inverse of `nondimensional_force` (same units)."""
    return F * mass_per_length * length**2 * omega**2


# ---------------------------------------------------------------------------------------
# The rig
# ---------------------------------------------------------------------------------------
def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (value > 0.0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


@dataclass(frozen=True)
class SliderCrankRig:
    """Physical description of a slider-crank with a flexible (pinned-pinned) rod.

    All fields are SI; use the ``from_*`` classmethods to build one from other units.

    Attributes
    ----------
    length : float
        Rod length ``L`` [m].
    bending_stiffness : float
        ``EI`` [N m^2].
    mass_per_length : float
        ``mbar`` [kg/m].
    slider_mass : float
        Slider (piston) mass ``Ms`` [kg].
    damping_ratio : float
        Damping ratio ``zeta`` of the first rod mode [-]; 0 for undamped.
    crank_lengths : tuple of float
        Crank length(s) ``a`` [m]; may be empty.

    Examples
    --------
    >>> rig = paper_experiment_rig()
    >>> round(rig.mass_ratio, 2), round(rig.rpm_from_V(1.0))
    (9.24, 2280)
    """

    length: float
    bending_stiffness: float
    mass_per_length: float
    slider_mass: float
    damping_ratio: float = 0.0
    crank_lengths: tuple[float, ...] = ()

    def __post_init__(self):
        for name in ("length", "bending_stiffness", "mass_per_length", "slider_mass"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        zeta = float(self.damping_ratio)
        if not (0.0 <= zeta < 1.0):
            raise ValueError(f"damping_ratio must be in [0, 1), got {zeta!r}")
        object.__setattr__(self, "damping_ratio", zeta)
        cranks = tuple(_positive("crank length", a) for a in np.atleast_1d(self.crank_lengths))
        for a in cranks:
            if a >= self.length:
                raise ValueError(f"crank length {a} m must be shorter than the rod ({self.length} m): "
                                 "R1 = a / L lies in (0, 1)")
        object.__setattr__(self, "crank_lengths", cranks)

    # -- constructors -------------------------------------------------------------------
    @classmethod
    def from_stiffness(cls, length, bending_stiffness, mass_per_length, slider_mass, *,
                       damping_ratio=0.0, crank_lengths=(), length_unit="m",
                       stiffness_unit="N m^2", mass_per_length_unit="kg/m", mass_unit="kg"):
        """Rig from ``EI`` and ``mbar`` in any units of `UNITS`.

        `length_unit` applies to `length` and `crank_lengths`.
        """
        return cls(length=to_si(length, length_unit, "length"),
                   bending_stiffness=to_si(bending_stiffness, stiffness_unit, "bending stiffness"),
                   mass_per_length=to_si(mass_per_length, mass_per_length_unit, "mass per length"),
                   slider_mass=to_si(slider_mass, mass_unit, "mass"),
                   damping_ratio=damping_ratio,
                   crank_lengths=tuple(to_si(a, length_unit, "length") for a in np.atleast_1d(crank_lengths)))

    @classmethod
    def from_section(cls, length, width, thickness, youngs_modulus, density, slider_mass, *,
                     damping_ratio=0.0, crank_lengths=(), length_unit="m", modulus_unit="Pa",
                     density_unit="kg/m^3", mass_unit="kg"):
        """Rig from a solid rectangular cross-section and its material.

        ``I = width thickness**3 / 12`` (bending in the thin direction, as a rod flexing
        in the mechanism plane), ``EI = E I``, ``mbar = density width thickness``.

        Parameters
        ----------
        length, width, thickness : float
            Rod length and section dimensions, in `length_unit` (also used for
            `crank_lengths`).
        youngs_modulus : float
            ``E`` in `modulus_unit` (``"Pa"``, ``"MPa"``, ``"GPa"``, ``"psi"``).
        density : float
            Material density in `density_unit` (``"kg/m^3"`` or ``"lb/in^3"``, pound-mass).
        slider_mass : float
            ``Ms`` in `mass_unit` (``"kg"`` or ``"lb"``).
        damping_ratio : float
            ``zeta`` of the first mode [-].
        crank_lengths : float or sequence of float
            Crank length(s) in `length_unit`.

        Returns
        -------
        SliderCrankRig
        """
        b = to_si(width, length_unit, "length")
        t = to_si(thickness, length_unit, "length")
        E = to_si(youngs_modulus, modulus_unit, "pressure")
        rho = to_si(density, density_unit, "density")
        return cls.from_stiffness(to_si(length, length_unit, "length"), E * b * t**3 / 12.0, rho * b * t,
                                  to_si(slider_mass, mass_unit, "mass"), damping_ratio=damping_ratio,
                                  crank_lengths=tuple(to_si(a, length_unit, "length")
                                                      for a in np.atleast_1d(crank_lengths)))

    @classmethod
    def from_frequency(cls, length, mass_per_length, first_frequency, slider_mass, *,
                       damping_ratio=0.0, crank_lengths=(), length_unit="m",
                       mass_per_length_unit="kg/m", frequency_unit="Hz", mass_unit="kg"):
        """Rig from a measured first (pinned-pinned) natural frequency.

        ``EI = mbar (2 L**2 f1 / pi)**2`` (inverse of ``f1 = (pi / (2 L**2)) sqrt(EI / mbar)``),
        so the rig's `first_frequency` equals the measured one.

        Parameters
        ----------
        length : float
            Rod length in `length_unit` (also used for `crank_lengths`).
        mass_per_length : float
            ``mbar`` in `mass_per_length_unit` (``"kg/m"`` or ``"lb/in"``).
        first_frequency : float
            ``f1`` in `frequency_unit` (``"Hz"``, ``"rpm"`` or ``"rad/s"``).
        slider_mass : float
            ``Ms`` in `mass_unit`.
        damping_ratio, crank_lengths
            As in `from_section`.

        Returns
        -------
        SliderCrankRig
        """
        L = to_si(length, length_unit, "length")
        mbar = to_si(mass_per_length, mass_per_length_unit, "mass per length")
        f1 = to_si(first_frequency, frequency_unit, "frequency")
        return cls.from_stiffness(L, bending_stiffness_from_frequency(L, mbar, f1), mbar,
                                  to_si(slider_mass, mass_unit, "mass"), damping_ratio=damping_ratio,
                                  crank_lengths=tuple(to_si(a, length_unit, "length")
                                                      for a in np.atleast_1d(crank_lengths)))

    # -- derived groups -----------------------------------------------------------------
    @property
    def first_frequency(self) -> float:
        """``f1 = (pi / (2 L**2)) sqrt(EI / mbar)`` [Hz]."""
        return float(first_frequency_hz(self.length, self.bending_stiffness, self.mass_per_length))

    @property
    def mass_ratio(self) -> float:
        """``M = Ms / (mbar L)`` [-] (slider mass over rod mass)."""
        return self.slider_mass / (self.mass_per_length * self.length)

    @property
    def crank_ratios(self) -> tuple[float, ...]:
        """``R1 = a / L`` [-] for each crank in `crank_lengths`."""
        return tuple(a / self.length for a in self.crank_lengths)

    def crank_ratio(self, crank_length, unit="m"):
        """``R1 = a / L`` [-] for a crank `crank_length` given in `unit`."""
        return to_si(crank_length, unit, "length") / self.length

    def V_from_rpm(self, rpm):
        """``V = rpm / (60 f1)`` [-] for a crank speed in rev/min."""
        return V_from_rpm(rpm, self.first_frequency)

    def rpm_from_V(self, V):
        """Crank speed ``60 f1 V`` [rev/min] at speed ratio `V`."""
        return rpm_from_V(V, self.first_frequency)

    def V_from_speed(self, speed, unit="rpm"):
        """``V`` for a crank speed in any frequency unit (``"rpm"``, ``"Hz"``, ``"rad/s"``)."""
        return to_si(speed, unit, "frequency") / self.first_frequency

    def mu1(self, V):
        """``mu1 = 2 zeta / V`` [-]: this rig's damping ratio expressed at speed ratio `V`."""
        return mu1_from_damping_ratio(self.damping_ratio, V)

    def deflection(self, gamma, unit="m"):
        """Mid-span deflection ``q1 = gamma L`` in `unit` (``"m"``, ``"mm"``, ``"in"``)."""
        return from_si(gamma * self.length, unit, "length")

    def gamma(self, deflection, unit="m"):
        """``gamma = q1 / L`` [-] for a mid-span deflection given in `unit`."""
        return to_si(deflection, unit, "length") / self.length

    def force_scale(self, V):
        """``mbar L**2 omega**2`` [N] at speed ratio `V` (``omega = 2 pi f1 V``)."""
        return self.mass_per_length * self.length**2 * omega_from_V(V, self.first_frequency) ** 2

    def nondimensional_force(self, force, V, unit="N"):
        """``F = P / (mbar L**2 omega**2)`` [-] for a gas force `force` in `unit` at speed `V`."""
        return to_si(force, unit, "force") / self.force_scale(V)

    def physical_force(self, F, V, unit="N"):
        """Gas force ``P = F mbar L**2 omega**2`` in `unit` at speed ratio `V`."""
        return from_si(F * self.force_scale(V), unit, "force")


# ---------------------------------------------------------------------------------------
# The paper's apparatus (section 4.1.2) and its reported analytical events: data for
# comparison only, never results.
# ---------------------------------------------------------------------------------------
EXPERIMENT_SOURCE = ("Beale & Lee, J. Sound Vib. 192(5) (1996) 941-957, sec. 4.1.2 "
                     "'Non-dimensionalized mass M = 9.2' and the text after Fig. 6")

# The apparatus as printed (inch / pound-mass / Hz), sec. 4.1.2: "length of aluminum rod
# L = 11.5 in; rod cross-section 0.75 in x 0.0603 in; damping ratio = 0.02 (mu1 = 0.085 in
# equations (35)); piston mass Ms = 0.478 lb, rod mass per unit length mbar = 0.0045 lb/inch
# (M = 9.2); simply supported rod first natural frequency = 38 Hz"; cranks 0.125, 0.25,
# 0.5 and 1 in (Fig. 6 caption), R1 printed as 0.0109, 0.0217, 0.0435, 0.087.
EXPERIMENT = {
    "length_in": 11.5,
    "width_in": 0.75,
    "thickness_in": 0.0603,
    "material": "aluminium",
    "damping_ratio": 0.02,
    "mu1": 0.085,
    "slider_mass_lb": 0.478,
    "mass_per_length_lb_per_in": 0.0045,
    "first_frequency_hz": 38.0,
    "crank_lengths_in": (0.125, 0.25, 0.5, 1.0),
    "R1_printed": (0.0109, 0.0217, 0.0435, 0.087),
    "M_printed": 9.2,
    "source": EXPERIMENT_SOURCE,
}

PAPER_MU1 = 0.085            # mu1 of all slider-crank runs, sec. 4.1 ("mu1 = 0.085 was selected")
PAPER_DAMPING_RATIO = 0.02   # damping ratio of the apparatus, sec. 4.1.2
# The speed ratio at which mu1 = 2 zeta / V turns zeta = 0.02 into mu1 = 0.085:
# V = 0.04 / 0.085 = 0.470588 (1072.9 rpm at 38 Hz).  Nothing in the paper says it was
# chosen there; it lies 0.2 % below the 0.25 in crank's jump (1075 rpm, V = 0.4715, where
# 2 zeta / V = 0.08484, which also prints as 0.085).  Constant conventions do not give 0.085:
# mu1 = zeta -> 0.02, 2 zeta -> 0.04 (the value at V = 1), 4 zeta -> 0.08, 2 pi zeta -> 0.126.
PAPER_MU1_PAIRING_V = 2.0 * PAPER_DAMPING_RATIO / PAPER_MU1
# M = 0.478 / (0.0045 * 11.5) = 9.2367; the paper prints it to two significant digits.
PAPER_M_PRINTED = 9.2

# Every speed of sec. 4.1.2 is printed to the rpm (`ReportedEvent.printed_unit`): rounding
# alone justifies |computed - printed| <= 0.5 rpm (`ReportedEvent.rounding_tol`, 0.5 / 994
# = 5.0e-4 relative at 994 rpm).  The speeds computed from the rig (R1 = a / L, M = 9.2,
# mu1 = 0.085, V = rpm / 2280) all lie 0.06-0.75 rpm ABOVE the printed ones (+0.004 % to
# +0.076 %; 994.75 against 994, tests/test_experiment_slider_crank.py states each), so four
# of the seven exceed half a unit while all lie in [printed, printed + 1): the paper's
# speeds read as truncated to the rpm, not rounded (or a +0.04 % scale offset in the rpm
# conversion; the seven cannot tell these apart).  The acceptance test checks both
# readings; `rel_tol` below is only the coarse band of `ReportedEvent.agrees` and of the
# experiment table's tolerance column, 2e-3 (about 2-4 rpm), kept because
# tests/test_physical.py pins it (1908 rpm x (1 + 1.9e-3) agrees).
EVENT_REL_TOL = 2e-3
# "Experimental data collection ended at 750 rpm and before 780 rpm, where a period-doubling
# cascade is expected": no digits are claimed for 780 (loose by the paper's own word), so no
# rounding bound applies; 3 %.  (Computed: the first flip at 793.6 rpm, +1.7 %.)
EVENT_LOOSE_REL_TOL = 0.03


@dataclass(frozen=True)
class ReportedEvent:
    """One analytical bifurcation speed the paper reports for the M = 9.2 apparatus.

    Attributes
    ----------
    crank_length_in : float
        Crank length [in] as printed.
    R1_printed : float
        ``R1`` as the paper prints it.
    type : str
        ``"LP"`` (jump, fold) or ``"PD"`` (period doubling / flip).
    rpm_low, rpm_high : float
        Reported crank speed [rev/min]; equal for a single speed, the two ends when the
        paper gives a range ("between 1400 rpm and 1467 rpm").
    rel_tol : float
        Coarse relative band of `agrees` (2e-3; 3 % for "near 780 rpm"); see
        `EVENT_REL_TOL` for why the acceptance test uses `rounding_tol` instead.
    source : str
        Where and how the paper says it.
    note : str
        What the experiment did there, and any ambiguity of the wording.
    printed_unit : float
        Unit of the last printed digit [rpm]: 1 (every speed is printed to the rpm).
    loose : bool
        The wording claims no digits ("expected near 780 rpm"): no rounding bound applies.
    """

    crank_length_in: float
    R1_printed: float
    type: str
    rpm_low: float
    rpm_high: float
    rel_tol: float
    source: str
    note: str = ""
    printed_unit: float = 1.0
    loose: bool = False

    @property
    def rounding_tol(self) -> float:
        """Half a unit in the last printed digit [rpm] (printed digits: 994 -> 0.5 rpm)."""
        return 0.5 * self.printed_unit

    def V_range(self, f1_hz: float = EXPERIMENT["first_frequency_hz"]) -> tuple[float, float]:
        """``(V_low, V_high)`` at the first frequency `f1_hz` (default the paper's 38 Hz)."""
        return V_from_rpm(self.rpm_low, f1_hz), V_from_rpm(self.rpm_high, f1_hz)

    def agrees(self, rpm: float) -> bool:
        """Whether a computed speed [rev/min] lies in ``[rpm_low, rpm_high]`` widened by `rel_tol`."""
        return self.rpm_low * (1.0 - self.rel_tol) <= rpm <= self.rpm_high * (1.0 + self.rel_tol)


_S = "sec. 4.1.2, text after Fig. 6: "
EXPERIMENT_EVENTS = (
    ReportedEvent(0.125, 0.0109, "LP", 1908.0, 1908.0, EVENT_REL_TOL,
                  _S + "'For the 0.125 in crank (R1 = 0.0109) the first and only analytical "
                       "instability is a jump at 1908 rpm'",
                  "experiment: the rod yielded just beyond the same speed"),
    ReportedEvent(0.25, 0.0217, "LP", 1075.0, 1075.0, EVENT_REL_TOL,
                  _S + "'For the 0.25 in crank, the first analytical instability is a jump at 1075 rpm'",
                  "experiment: jump just below that speed"),
    ReportedEvent(0.25, 0.0217, "PD", 1400.0, 1467.0, EVENT_REL_TOL,
                  _S + "'a period-doubling bifurcation occurred between 1400 rpm and 1467 rpm'",
                  "wording ambiguous: one flip located within the range, or a period-2 zone "
                  "bounded by flips at both ends (Fig. 6 marks a period-doubling region)"),
    ReportedEvent(0.5, 0.0435, "LP", 994.0, 994.0, EVENT_REL_TOL,
                  _S + "'For the 0.5 in crank, the first analytical instability is a jump at 994 rpm'",
                  "experiment: jump just below that speed"),
    ReportedEvent(0.5, 0.0435, "PD", 1138.0, 1138.0, EVENT_REL_TOL,
                  _S + "'until a period-doubling bifurcation at 1138 rpm'",
                  "experiment: a trace became transient or chaotic at 1080 rpm and was stopped"),
    ReportedEvent(1.0, 0.087, "LP", 690.0, 690.0, EVENT_REL_TOL,
                  _S + "'For the 1 in crank, the first encountered instability is at 690 rpm, where "
                       "the response ... did jump to the top of the backbone curve'",
                  "experiment jumped there too"),
    ReportedEvent(1.0, 0.087, "PD", 780.0, 780.0, EVENT_LOOSE_REL_TOL,
                  _S + "'Experimental data collection ended at 750 rpm and before 780 rpm, where a "
                       "period-doubling cascade is expected'",
                  "loose: 'expected near 780 rpm', hence 3 %", loose=True),
)


def paper_experiment_rig() -> SliderCrankRig:
    """The section 4.1.2 apparatus as a `SliderCrankRig`.

    Built from the *measured* first frequency (38 Hz) and the printed mass per length
    (0.0045 lb/in), not from the section and material, so that ``V = rpm / 2280`` exactly
    as in the paper.  (The nominal section with handbook aluminium gives about 41 Hz;
    see tests/test_physical.py.)
    """
    e = EXPERIMENT
    return SliderCrankRig.from_frequency(
        e["length_in"], e["mass_per_length_lb_per_in"], e["first_frequency_hz"], e["slider_mass_lb"],
        damping_ratio=e["damping_ratio"], crank_lengths=e["crank_lengths_in"],
        length_unit="in", mass_per_length_unit="lb/in", frequency_unit="Hz", mass_unit="lb")
