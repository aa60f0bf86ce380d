"""The rig: `SliderCrankRig`, a slider-crank with a flexible (pinned-pinned) rod in SI,
built from any units of `UNITS` and giving its non-dimensional groups; one case of the
general `Rig` (`SliderCrankRig.as_rig`), which `map_rig` maps onto the model's parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .nondimensional import (bending_stiffness_from_frequency, first_frequency_hz, mu1_from_damping_ratio,
                             omega_from_V, rpm_from_V, V_from_rpm)
from .rig_description import Rig
from .units import from_si, to_si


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
    >>> from flexmech_auto.physical import paper_experiment_rig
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

    def as_rig(self, crank_length: float | None = None, *, mu1: float | None = None, rpm=None,
               reference_rpm: float | None = None, parameters: dict | None = None, name: str = "") -> Rig:
        """This slider-crank as a general `Rig` of the model ``slider_crank`` (its rod is
        the link ``phi``; no gas force), for `map_rig`.

        Parameters
        ----------
        crank_length : float, optional
            The crank [m] (default: the rig's only crank, if it has one).
        mu1 : float, optional
            A constant mu1 as it is (the paper's convention); without it the rod's damping
            ratio gives ``mu1 = 2 zeta / V`` at `reference_rpm`.
        rpm, reference_rpm, parameters, name
            As `Rig`'s.
        """
        if crank_length is None and len(self.crank_lengths) == 1:
            crank_length = self.crank_lengths[0]
        quantities = {"phi.length": self.length, "phi.EI": self.bending_stiffness,
                      "phi.mass_per_length": self.mass_per_length, "slider.mass": self.slider_mass,
                      "slider.force": 0.0}
        if crank_length is not None:
            quantities["crank.length"] = _positive("crank length", crank_length)
        damping = {"phi": (self.damping_ratio,)} if self.damping_ratio > 0 else {}
        return Rig(quantities, damping, mu1, rpm, reference_rpm, dict(parameters or {}), name)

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
