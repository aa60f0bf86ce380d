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


def check_four_bar(R1: float, R3: float, R4: float, coupler: float = 1.0, labels: Mapping[str, str] | None = None) -> None:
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
        Crank, follower and ground lengths over the reference length L.
    coupler : float
        The coupler's length over L (1: the coupler is the reference link).
    labels : mapping, optional
        How each length is named in the message (default ``a1 = R1``, ``L``, ``a3 = R3``,
        ``a4 = R4``).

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
    a2 = "L" if coupler == 1.0 else "a2"
    lengths = {"a1": R1, a2: coupler, "a3": R3, "a4": R4}
    names = {"a1": "a1 = R1", "L": "L", "a2": "a2", "a3": "a3 = R3", "a4": "a4 = R4", **(labels or {})}
    where = "four-bar " + ", ".join(f"{names[k]} = {_number(v)}" for k, v in lengths.items()) + " (lengths / L)"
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


def _number(value) -> str:
    try:
        return f"{float(value):g}"
    except (TypeError, ValueError):
        return repr(value)


def check_slider_crank(a1: float, a2: float, e: float = 0.0, labels: Mapping[str, str] | None = None) -> None:
    """Reject a slider-crank whose loop cannot close at every crank angle.

    The link ``a2`` from the crank pin reaches the slider line ``y = e`` at every crank
    angle only if ``a1 + |e| < a2`` (equality: the link stands perpendicular to the
    line once per turn, where the loop-closure Jacobian is singular).

    Raises
    ------
    ValueError
        Naming the lengths and the condition.
    """
    names = {"a1": "a1 = R1", "a2": "a2", "e": "offset e", **(labels or {})}
    where = (f"slider-crank {names['a1']} = {_number(a1)}, {names['a2']} = {_number(a2)}, "
             f"{names['e']} = {_number(e)} (lengths / L)")
    for key, value in (("a1", a1), ("a2", a2)):
        if not (math.isfinite(float(value)) and float(value) > 0):
            raise ValueError(f"{where}: {names[key]} = {value!r} must be a finite length > 0")
    if not float(a1) + abs(float(e)) < float(a2):
        raise ValueError(f"{where}: the loop cannot close at every crank angle: it needs a1 + |e| < a2, "
                         f"but a1 + |e| = {float(a1) + abs(float(e)):g} >= a2 = {float(a2):g}")


def _four_bar_loop(lengths: dict, labels: dict) -> None:
    a2 = "L" if "L" in lengths else "a2"
    check_four_bar(lengths["a1"], lengths["a3"], lengths["a4"], coupler=lengths[a2], labels=labels)


# The checks of loops built from parts (`flexmech_auto.mechanisms.parts`): each gets the
# loop's lengths by label, evaluated at the parameter values, and their labels.
LOOP_CHECKS = {
    "four_bar": _four_bar_loop,
    "slider_crank": lambda lengths, labels: check_slider_crank(lengths["a1"], lengths["a2"], lengths["e"], labels),
}

_MATH = {name: getattr(math, name) for name in ("sqrt", "sin", "cos", "tan", "pi", "exp", "log", "atan2", "hypot")}


def _loop_check(geometry: tuple, values: Mapping[str, float]) -> None:
    """Evaluate a loop's lengths (expressions in the parameter names) and check them."""
    kind, items = geometry
    lengths, labels = {}, {}
    for label, expression in items:
        lengths[label] = float(eval(expression, {"__builtins__": {}, **_MATH}, dict(values)))  # noqa: S307
        if expression != label and label != "L":
            numeric = expression.replace(".", "", 1).isdigit()
            labels[label] = label if numeric else f"{label} = {expression}"
    LOOP_CHECKS[kind](lengths, labels)


@dataclass(frozen=True)
class ParameterTable:
    """A mechanism's parameters (in declaration order) and its geometric check, if any.

    `dimensions` is what each part's physical quantity is in the parameters, as plain data
    ``((quantity, kind, expression), ...)`` (``("phi3.mass", "mass", "M")``: the link's
    mass over ``mbar L`` is M), recorded by `flexmech_auto.mechanisms.parts`; a rig in
    physical units maps onto the parameters through it (`flexmech_auto.physical.map_rig`).
    None for a mechanism not built from parts."""

    mechanism: str
    ranges: tuple
    geometry: tuple | None = None
    dimensions: tuple | None = None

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
            _loop_check(self.geometry, resolved)
        return resolved
