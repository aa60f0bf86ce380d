"""Model parameters as plain data: names, defaults, valid ranges and the geometric checks
of a mechanism, without SymPy.  A warm `flexmech curve` validates its parameters from a
`ParameterTable` read back from the model cache, so that it never imports SymPy
(`flexmech_auto.mechanisms` builds the same table from its symbolic parameters).
Imports nothing from the package.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

# Relative tolerance below which s + l and p + q count as equal (a change-point linkage).
GRASHOF_TOL = 1e-12


def _format_bound(value: float) -> str:
    if value == math.inf:
        return "inf"
    if value == -math.inf:
        return "-inf"
    return f"{float(value):g}"


@dataclass(frozen=True)
class ParameterRange:
    """One named, non-dimensional parameter's default and valid range.

    Bounds are ``-inf`` / ``inf`` when open-ended; ``lower_inclusive`` / ``upper_inclusive``
    say whether the bound itself is valid (infinite bounds are always open).
    """

    name: str
    default: float
    description: str
    meaning: str
    lower: float = -math.inf
    upper: float = math.inf
    lower_inclusive: bool = False
    upper_inclusive: bool = False

    @property
    def range_text(self) -> str:
        """The valid range in interval notation, e.g. ``'[0, 1)'`` or ``'(-inf, inf)'``."""
        left = "[" if self.lower_inclusive else "("
        right = "]" if self.upper_inclusive else ")"
        return f"{left}{_format_bound(self.lower)}, {_format_bound(self.upper)}{right}"

    def contains(self, value: float) -> bool:
        """True if `value` is a finite real number inside the valid range."""
        try:
            x = float(value)
        except (TypeError, ValueError):
            return False
        if not math.isfinite(x):
            return False
        above = x >= self.lower if self.lower_inclusive else x > self.lower
        below = x <= self.upper if self.upper_inclusive else x < self.upper
        return above and below

    def check(self, value: float) -> float:
        """Return `value` as a float, or raise if it is outside the valid range.

        Raises
        ------
        ValueError
            Naming the parameter, its meaning and its valid range.
        """
        if not self.contains(value):
            raise ValueError(
                f"parameter {self.name} ({self.meaning}) = {value!r} is outside its valid "
                f"range {self.name} in {self.range_text}"
            )
        return float(value)


def check_four_bar(R1: float, R3: float, R4: float) -> None:
    """Reject a four-bar whose crank cannot turn fully, or that cannot assemble at all.

    Lengths are over the coupler length ``L``: crank ``a1 = R1``, coupler ``L = 1``,
    follower ``a3 = R3``, ground ``a4 = R4``.  With ``s, l`` the shortest and longest
    links and ``p, q`` the other two, the linkage

    * assembles (somewhere) only if ``l < s + p + q``;
    * is a Grashof crank-rocker, its crank turning fully while the follower rocks, only
      if the crank is a shortest link and ``s + l < p + q`` (Grashof's criterion, e.g.
      Norton, *Design of Machinery*, section 2.12).

    Equality ``s + l = p + q`` (a change-point linkage) is rejected too: there all four
    links line up once per turn, the loop-closure Jacobian is singular and the two
    assembly branches meet.  Under these conditions the triangle A-B-O4 never
    degenerates (``|1 - R3| < |O4 - A| < 1 + R3`` for every crank angle), so the rigid
    assembly of `four_bar` is smooth over a full turn.

    Parameters
    ----------
    R1, R3, R4 : float
        Crank, follower and ground lengths over the coupler length.

    Raises
    ------
    ValueError
        Naming the four lengths and the condition they violate.

    Examples
    --------
    >>> check_four_bar(0.04, 0.7, 0.9)
    >>> check_four_bar(0.65, 0.7, 0.9)
    Traceback (most recent call last):
    ...
    ValueError: four-bar a1 = R1 = 0.65, L = 1, a3 = R3 = 0.7, a4 = R4 = 0.9 (lengths / L): \
the crank cannot turn fully: Grashof's crank-rocker condition s + l < p + q fails, \
s + l = a1 + L = 1.65 > p + q = a3 + a4 = 1.6
    """
    lengths = {"a1": R1, "L": 1.0, "a3": R3, "a4": R4}
    where = (f"four-bar a1 = R1 = {R1:g}, L = 1, a3 = R3 = {R3:g}, a4 = R4 = {R4:g} "
             "(lengths / L)")
    for name, value in lengths.items():
        try:
            ok = math.isfinite(float(value)) and float(value) > 0
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"{where}: link {name} = {value!r} must be a finite length > 0")
    # Sort by length; ties keep the order a1, L, a3, a4 (so the crank counts as shortest
    # when it ties, which Grashof's strict inequality then settles).
    order = sorted(lengths, key=lambda k: float(lengths[k]))
    s, p, q, l = (float(lengths[k]) for k in order)
    if l >= s + p + q:
        others = " + ".join(order[:3])
        raise ValueError(f"{where}: the linkage cannot assemble at any crank angle: the "
                         f"longest link {order[3]} = {l:g} is not shorter than the sum of "
                         f"the other three {others} = {s + p + q:g}")
    shorter = [k for k in order if float(lengths[k]) < float(R1)]
    if shorter:
        raise ValueError(f"{where}: the crank cannot turn fully: a Grashof crank-rocker "
                         f"needs the crank a1 to be the shortest link, but "
                         + ", ".join(f"{k} = {float(lengths[k]):g}" for k in shorter)
                         + f" < a1 = {float(R1):g}")
    sl = f"{order[0]} + {order[3]}"
    pq = f"{order[1]} + {order[2]}"
    if abs((s + l) - (p + q)) <= GRASHOF_TOL * (p + q):
        raise ValueError(f"{where}: change-point linkage, s + l = {sl} = {s + l:g} equals "
                         f"p + q = {pq} = {p + q:g}: all links line up once per turn, where "
                         "the loop closure is singular and the assembly branches meet")
    if s + l > p + q:
        raise ValueError(f"{where}: the crank cannot turn fully: Grashof's crank-rocker "
                         f"condition s + l < p + q fails, s + l = {sl} = {s + l:g} > "
                         f"p + q = {pq} = {p + q:g}")


# Geometric checks a mechanism's parameters must pass besides their ranges, by name.
GEOMETRY_CHECKS = {
    "four_bar": lambda p: check_four_bar(p["R1"], p["R3"], p["R4"]),
}


@dataclass(frozen=True)
class ParameterTable:
    """A mechanism's parameters (in declaration order) and its geometric check, if any."""

    mechanism: str
    ranges: tuple
    geometry: str | None = None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.ranges)

    @property
    def defaults(self) -> dict[str, float]:
        """``{name: default}`` for every parameter, in declaration order."""
        return {r.name: float(r.default) for r in self.ranges}

    def validate(self, values: Mapping[str, float]) -> dict[str, float]:
        """Check parameter values and complete them with the defaults.

        Returns every parameter, in declaration order.

        Raises
        ------
        ValueError
            For an unknown name (listing the known names), a value outside its range
            (naming the parameter and the range), or a geometry the check rejects.
        """
        unknown = [k for k in values if k not in self.names]
        if unknown:
            raise ValueError(f"unknown parameter(s) {', '.join(map(repr, unknown))} for "
                             f"mechanism {self.mechanism}; known parameters: "
                             f"{', '.join(self.names)}")
        resolved = self.defaults
        for r in self.ranges:
            if r.name in values:
                resolved[r.name] = r.check(values[r.name])
        if self.geometry is not None:
            GEOMETRY_CHECKS[self.geometry](resolved)
        return resolved
