"""Declarative description of a flexible mechanism: coordinates, energies, constraints,
named parameters.  Pure SymPy data; derives no equations (that is `flexmech_auto.eom`)
and imports nothing else from the package.

Conventions shared by every mechanism (Beale & Lee 1996, eq. 34):

* lengths are divided by the flexible link length ``L``;
* time is the crank angle ``u = omega t`` (``'`` is ``d/du``), so speeds are per radian
  of crank rotation;
* energies are divided by ``mbar L**3 omega**2`` (``mbar`` = mass per unit length of the
  flexible link), hence generalized forces on length-like coordinates and Lagrange
  multipliers of length-like constraints are divided by ``mbar L**2 omega**2``.

Coordinates are SymPy applied functions of the time symbol (``gamma(u)``, ``phi(u)``),
as in ``sympy.physics.mechanics.dynamicsymbols``; `flexmech_auto.eom` replaces them by
plain symbols.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import sympy as sp

from ..parameters import ParameterRange, ParameterTable
from sympy.simplify.fu import TR8, TRpower

__all__ = ["Parameter", "Mechanism", "frame_velocity", "integrate_over_span"]


@dataclass(frozen=True)
class Parameter:
    """One named, non-dimensional model parameter with its valid range.

    Attributes
    ----------
    name : str
        Name used everywhere (Python keyword, AUTO ``parnames``, C ``P_<NAME>``).
    symbol : sympy.Symbol
        The symbol that appears in the energies and constraints.
    default : float
        Default value (from the paper).
    description : str
        What the parameter is physically.
    meaning : str
        Its non-dimensional definition, e.g. ``"a / L"``.
    lower, upper : float
        Bounds of the valid range; ``-inf`` / ``inf`` for unbounded.
    lower_inclusive, upper_inclusive : bool
        Whether the bound itself is valid (infinite bounds are always open).

    Examples
    --------
    >>> import sympy as sp
    >>> p = Parameter("R1", sp.Symbol("R1"), 0.04, "crank length", "a / L",
    ...               lower=0.0, upper=1.0, lower_inclusive=True)
    >>> p.range_text
    '[0, 1)'
    >>> p.contains(1.2)
    False
    """

    name: str
    symbol: sp.Symbol
    default: float
    description: str
    meaning: str
    lower: float = -math.inf
    upper: float = math.inf
    lower_inclusive: bool = False
    upper_inclusive: bool = False

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ValueError(f"parameter name {self.name!r} is not an identifier")
        if not isinstance(self.symbol, sp.Symbol):
            raise TypeError(f"parameter {self.name}: symbol must be a sympy.Symbol")
        if self.lower > self.upper:
            raise ValueError(f"parameter {self.name}: lower bound exceeds upper bound")
        if math.isinf(self.lower) and self.lower_inclusive:
            raise ValueError(f"parameter {self.name}: an infinite bound cannot be inclusive")
        if math.isinf(self.upper) and self.upper_inclusive:
            raise ValueError(f"parameter {self.name}: an infinite bound cannot be inclusive")
        if not self.contains(self.default):
            raise ValueError(
                f"parameter {self.name}: default {self.default!r} is outside {self.range_text}"
            )

    @property
    def range(self) -> ParameterRange:
        """The same parameter without its symbol (`flexmech_auto.parameters`)."""
        return ParameterRange(self.name, self.default, self.description, self.meaning, self.lower, self.upper,
                              self.lower_inclusive, self.upper_inclusive)

    @property
    def range_text(self) -> str:
        """The valid range in interval notation, e.g. ``'[0, 1)'`` or ``'(-inf, inf)'``."""
        return self.range.range_text

    def contains(self, value: float) -> bool:
        """True if `value` is a finite real number inside the valid range."""
        return self.range.contains(value)

    def check(self, value: float) -> float:
        """Return `value` as a float, or raise if it is outside the valid range.

        Raises
        ------
        ValueError
            Naming the parameter, its meaning and its valid range.
        """
        return self.range.check(value)


@dataclass(frozen=True)
class Mechanism:
    """A flexible mechanism in non-dimensional form, ready for `flexmech_auto.eom.derive_eom`.

    The equations it implies are Lagrange's equations with holonomic constraints
    (Beale & Lee 1996, eq. 10), in the scaled variables described in the module docstring::

        d/du dT/dq' - dT/dq + dU/dq - Phi_q^T Lambda = Q_nc ,   Phi(q, u) = 0 .

    Attributes
    ----------
    name : str
        Identifier of the model (used for generated file names).
    time : sympy.Symbol
        The independent variable ``u = omega t`` (crank angle).
    independent : tuple of sympy applied functions of `time`
        Independent (elastic, modal) coordinates, e.g. ``(gamma(u),)``.  These are the
        AUTO state variables (with their speeds).
    dependent : tuple of sympy applied functions of `time`
        Dependent (rigid-body) coordinates, found from the constraints, e.g.
        ``(phi(u), S(u))``.  ``len(dependent) == len(holonomic_constraints)``.
    kinetic_energy : sympy.Expr
        Scaled kinetic energy ``T / (mbar L**3 omega**2)``, in the coordinates, their
        first derivatives ``Derivative(q(u), u)``, `time` and the parameters.
    potential_energy : sympy.Expr
        Scaled strain plus load potential ``U / (mbar L**3 omega**2)``.
    generalized_forces : tuple of sympy.Expr
        Non-conservative generalized forces ``Q_nc`` (e.g. modal damping), one per
        coordinate in the order ``independent + dependent``.
    holonomic_constraints : tuple of sympy.Expr
        Loop-closure constraints ``Phi(q, u)``; each expression equals 0.
    assembly_guess : tuple of sympy.Expr
        For each dependent coordinate (same order), a closed-form value in `time` and the
        parameters for the RIGID mechanism (all independent coordinates zero); the
        Newton-Raphson start for the constraints.
    parameters : tuple of Parameter
        Named parameters, in the order AUTO will number them.
    origin : str
        The call that built the mechanism, e.g.
        ``"flexmech_auto.mechanisms.slider_crank:slider_crank(n_modes=1)"``, for provenance
        in generated files.
    description : str
        One-paragraph human description.
    geometry : tuple, optional
        The loop's geometric check as plain data, ``(kind, ((label, expression), ...))``
        with each length an expression in the parameter names
        (`flexmech_auto.parameters.LOOP_CHECKS`); `flexmech_auto.mechanisms.parts` sets it.
    dimensions : tuple, optional
        Each part's physical quantity as an expression in the parameter names,
        ``((quantity, kind, expression), ...)`` (`flexmech_auto.parameters.ParameterTable`);
        `flexmech_auto.mechanisms.parts` sets it.
    """

    name: str
    time: sp.Symbol
    independent: tuple
    dependent: tuple
    kinetic_energy: sp.Expr
    potential_energy: sp.Expr
    generalized_forces: tuple
    holonomic_constraints: tuple
    assembly_guess: tuple
    parameters: tuple
    origin: str = ""
    description: str = field(default="", compare=False)
    geometry: tuple | None = field(default=None, compare=False)
    dimensions: tuple | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        for name in ("independent", "dependent", "generalized_forces",
                     "holonomic_constraints", "assembly_guess", "parameters"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        for name in ("kinetic_energy", "potential_energy"):
            object.__setattr__(self, name, sp.sympify(getattr(self, name)))
        object.__setattr__(self, "generalized_forces",
                           tuple(sp.sympify(e) for e in self.generalized_forces))
        object.__setattr__(self, "holonomic_constraints",
                           tuple(sp.sympify(e) for e in self.holonomic_constraints))
        object.__setattr__(self, "assembly_guess",
                           tuple(sp.sympify(e) for e in self.assembly_guess))
        self._check_consistency()

    # -- structure checks -------------------------------------------------------------
    def _check_consistency(self) -> None:
        t = self.time
        if not isinstance(t, sp.Symbol):
            raise TypeError("time must be a sympy.Symbol")
        coords = self.coordinates
        for q in coords:
            if not (isinstance(q, sp.core.function.AppliedUndef) and q.args == (t,)):
                raise TypeError(f"coordinate {q!r} must be an undefined function of {t}")
        names = self.coordinate_names
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate coordinate names in {names}")
        if len(self.generalized_forces) != len(coords):
            raise ValueError("generalized_forces needs one entry per coordinate "
                             "(order: independent + dependent)")
        if len(self.holonomic_constraints) != len(self.dependent):
            raise ValueError("coordinate partitioning needs as many holonomic constraints "
                             f"({len(self.holonomic_constraints)}) as dependent coordinates "
                             f"({len(self.dependent)})")
        if len(self.assembly_guess) != len(self.dependent):
            raise ValueError("assembly_guess needs one expression per dependent coordinate")
        pnames = [p.name for p in self.parameters]
        if len(set(pnames)) != len(pnames):
            raise ValueError(f"duplicate parameter names in {pnames}")
        psyms = [p.symbol for p in self.parameters]
        if len(set(psyms)) != len(psyms):
            raise ValueError("two parameters share one symbol")
        clash = set(pnames) & set(names)
        if clash:
            raise ValueError(f"names used both as parameter and coordinate: {sorted(clash)}")

        allowed = {t, *psyms}
        exprs = [self.kinetic_energy, self.potential_energy, *self.generalized_forces,
                 *self.holonomic_constraints]
        for expr in exprs:
            extra = expr.free_symbols - allowed
            if extra:
                raise ValueError(f"undeclared symbols {sorted(map(str, extra))} in {expr}")
            funcs = {f for f in expr.atoms(sp.core.function.AppliedUndef)} - set(coords)
            if funcs:
                raise ValueError(f"undeclared functions {sorted(map(str, funcs))} in {expr}")
        for expr in self.assembly_guess:
            if expr.free_symbols - allowed or expr.atoms(sp.core.function.AppliedUndef):
                raise ValueError(f"assembly guess {expr} may depend only on {t} and parameters")

    # -- convenience views ------------------------------------------------------------
    @property
    def coordinates(self) -> tuple:
        """All coordinates, ``independent + dependent`` (the order used everywhere)."""
        return self.independent + self.dependent

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        """Names of the coordinates, e.g. ``('gamma', 'phi', 'S')``."""
        return tuple(q.func.__name__ for q in self.coordinates)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Names of the parameters, in declaration order."""
        return self.parameter_table().names

    @property
    def defaults(self) -> dict[str, float]:
        """``{name: default}`` for every parameter, in declaration order."""
        return self.parameter_table().defaults

    def parameter(self, name: str) -> Parameter:
        """The parameter called `name`.

        Raises
        ------
        ValueError
            If there is none; the message lists the known names.
        """
        for p in self.parameters:
            if p.name == name:
                return p
        raise ValueError(f"unknown parameter {name!r} for mechanism {self.name}; "
                         f"known parameters: {', '.join(self.parameter_names)}")

    def parameter_table(self) -> ParameterTable:
        """The parameters as plain data (no SymPy), with the mechanism's geometric check."""
        return ParameterTable(self.name, tuple(p.range for p in self.parameters), self.geometry, self.dimensions)

    def validate(self, values: Mapping[str, float]) -> dict[str, float]:
        """Check parameter values and complete them with the defaults.

        Parameters
        ----------
        values : mapping of str to float
            Parameter values by name; missing ones take their default.

        Returns
        -------
        dict of str to float
            Every parameter, in declaration order.

        Raises
        ------
        ValueError
            For an unknown name (listing the known names), a value outside its range
            (naming the parameter and the range), or parameters the mechanism's geometric
            check rejects.
        """
        return self.parameter_table().validate(values)


# -- helpers used by mechanism definitions ----------------------------------------------

def frame_velocity(origin_velocity, angle, local_position, time):
    """Velocity of a point of a rotating planar frame, in that frame's components.

    A point at ``r = r_O + R(angle) rho`` (``R`` the rotation by `angle`, ``rho`` the
    position in frame components) has ``R(-angle) r' = R(-angle) r_O' + rho' + angle' J rho``
    with ``J (x, y) = (-y, x)`` (standard rotating-frame kinematics, e.g. Shabana,
    *Dynamics of Multibody Systems*, ch. 2).

    Parameters
    ----------
    origin_velocity : pair of sympy.Expr
        Global components of ``r_O'``.
    angle : sympy.Expr
        Frame angle from the global X axis (a function of `time`).
    local_position : pair of sympy.Expr
        ``rho`` in frame components.
    time : sympy.Symbol
        Differentiation variable.

    Returns
    -------
    tuple of two sympy.Expr
        Frame components (along ``e1``, ``e2``) of the velocity.
    """
    vx, vy = origin_velocity
    c, s = sp.cos(angle), sp.sin(angle)
    o1 = sp.trigsimp(c * vx + s * vy)
    o2 = sp.trigsimp(-s * vx + c * vy)
    r1, r2 = local_position
    w = sp.diff(angle, time)
    return (o1 + sp.diff(r1, time) - w * r2, o2 + sp.diff(r2, time) + w * r1)


def _linearize_trig(expr):
    """Rewrite products and powers of sin/cos as sums of single sin/cos (fixpoint of
    ``fu.TRpower`` then ``fu.TR8``), expanded."""
    expr = sp.expand(expr)
    while True:
        new = sp.expand(TR8(TRpower(expr)))
        if new == expr:
            return new
        expr = new


def integrate_over_span(expr, x, lower=0, upper=1):
    """Integrate `expr` over ``x`` in ``[lower, upper]`` term by term with ``sympy.integrate``.

    `expr` is expanded (without trigonometric expansion of the coordinates); in each term
    the factor that depends on `x` (the mode shapes) is linearised into sums of
    ``x**p sin(c x)`` / ``x**p cos(c x)`` (product-to-sum formulas, ``sympy.simplify.fu``)
    and integrated with ``sympy.integrate``; the rest (coordinates, speeds, parameters)
    is kept as a coefficient.  Each distinct integrand is integrated once.
    Deterministic: terms are visited in SymPy's canonical order.

    Examples
    --------
    >>> import sympy as sp
    >>> x, a = sp.symbols("x a")
    >>> integrate_over_span(a * sp.sin(sp.pi * x) ** 2 + x, x)
    a/2 + 1/2
    """
    cache: dict = {}

    def integral(shape):
        if shape not in cache:
            total = sp.S.Zero
            for piece in sp.Add.make_args(_linearize_trig(shape)):
                number, rest = piece.as_coeff_Mul()
                if rest not in cache:
                    cache[rest] = sp.integrate(rest, (x, lower, upper), risch=False)
                total += number * cache[rest]
            cache[shape] = total
        return cache[shape]

    total = sp.S.Zero
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, shape = term.as_independent(x, as_Add=False)
        total += coeff * integral(shape)
    return sp.expand(total)
