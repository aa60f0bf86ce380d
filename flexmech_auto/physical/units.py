"""Units: a tiny explicit table of the units a rig is given in, and conversions to SI.

Every entry of `UNITS` is "one <unit> in SI", grouped by quantity; a conversion between
units of different quantities is refused (`UnitError`).  Pure arithmetic, stdlib only.
"""

from __future__ import annotations

import math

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
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "in": INCH},
    "mass": {"kg": 1.0, "g": 1e-3, "lb": POUND},
    "mass per length": {"kg/m": 1.0, "g/m": 1e-3, "lb/in": POUND / INCH},
    "density": {"kg/m^3": 1.0, "g/cm^3": 1e3, "lb/in^3": POUND / INCH**3},
    # frequency in cycles per second; rad/s is an angular speed, 2 pi rad per cycle
    "frequency": {"Hz": 1.0, "rpm": 1.0 / 60.0, "rad/s": 1.0 / (2.0 * math.pi)},
    "pressure": {"Pa": 1.0, "MPa": 1e6, "GPa": 1e9, "N/mm^2": 1e6, "psi": PSI},
    "force": {"N": 1.0, "lbf": POUND_FORCE},
    "bending stiffness": {"N m^2": 1.0, "N mm^2": 1e-6, "lbf in^2": POUND_FORCE * INCH**2},
    # a section's area and second moment of area, a rigid link's moment of inertia
    "area": {"m^2": 1.0, "mm^2": 1e-6, "in^2": INCH**2},
    "second moment of area": {"m^4": 1.0, "mm^4": 1e-12, "in^4": INCH**4},
    "moment of inertia": {"kg m^2": 1.0, "g mm^2": 1e-9, "lb in^2": POUND * INCH**2},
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
    """Express `value` given in `unit` in SI (m, kg, kg/m, kg/m^3, Hz, Pa, N, N m^2, m^2, m^4,
    kg m^2).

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
