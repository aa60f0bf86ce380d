"""The non-dimensional groups of Beale & Lee (1996), eq. (34), and the beam frequency
they are built on: SI in, SI out (the relations are tabulated in `flexmech_auto.physical`).

Pure arithmetic on numbers or numpy arrays: imports numpy and the standard library only.
"""

from __future__ import annotations

import math

import numpy as np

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
