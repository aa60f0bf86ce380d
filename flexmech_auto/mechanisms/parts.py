"""Mechanisms from parts: a planar single loop of a driven crank, links, and a slider or
a ground pivot, turned into a `Mechanism` (energies, loop-closure constraints, the
partition of the coordinates and the rigid assembly), in the scaled variables of Beale &
Lee 1996, eq. (34).

The loop, starting at the crank's ground pivot O (the origin)::

    slider loop:        O --crank--> A --link--> B,  B on the slider line y = offset
    ground-pivot loop:  O --crank--> A --coupler--> B <--rocker-- O4 = (x, y)

Lengths, masses and stiffnesses are ratios to the *reference* flexible link (length
``L``, mass per length ``mbar``, bending stiffness ``EI``), as in eq. (34): a length is
``a / L``, a mass ``m / (mbar L)``, a mass per length ``m_k / mbar``, a stiffness
``EI_k / EI``.  Time is the crank angle ``u = omega t``.

A flexible link is the paper's floating frame (section 2): pinned at its first joint,
pinned and slotted at its second, the frame's axis ``e1`` along the chord between them;
its deflection is ``v(x) / L = sum_j q_j sin(j pi x / a)`` (pinned-pinned modes, eq. 22,
coordinates scaled by ``L``) and its chord foreshortens by ``int_0^a v_x**2 / 2 dx``
(eq. 2).  Its modal coordinates are the independent coordinates; the link angles and the
slider position are the dependent ones, found from the two loop-closure equations.

Every quantity of a part (a length, a mass, ...) is a number, the name of a parameter, or
an expression in the parameters (``"M / R3"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import sympy as sp

from .base import Mechanism, Parameter, frame_velocity, integrate_over_span
from .dimensions import part_dimensions

__all__ = ["Crank", "FlexibleLink", "RigidLink", "Slider", "GroundPivot", "single_loop", "parameter",
           "crank_parameter", "speed_parameter", "damping_parameter", "KINEMATICS", "BRANCHES"]

KINEMATICS = ("simplified", "exact")
# Assembly branches of the rigid loop (the Newton start): the slider to the right or the
# left of the crank pin; the rocker pin B to the left (open) or right (crossed) of A -> O4.
BRANCHES = {"slider": ("right", "left"), "pivot": ("open", "crossed")}


@dataclass(frozen=True)
class Crank:
    """The rigid input crank O -> A, length ``R1`` (over L), turning at constant speed:
    angle ``direction * u``.  Its kinetic energy is constant and left out."""

    direction: int = 1


@dataclass(frozen=True)
class FlexibleLink:
    """A flexible link in the paper's floating frame (pinned, then pinned and slotted).

    Attributes
    ----------
    angle : str
        Name of the frame angle (a dependent coordinate), e.g. ``"phi2"``.
    length : number, str or expression
        Undeformed length over L (the reference link has 1).
    modes : int
        Pinned-pinned bending modes ``sin(j pi x / a)``, j = 1..modes.
    coordinate : str
        Name of the modal coordinate (``"gamma"``), numbered ``gamma1, gamma2, ...``
        with more than one mode.
    mass : number, str or expression
        Mass per unit length over mbar.
    stiffness : number, str or expression
        Bending stiffness over EI.
    kinematics : {"simplified", "exact"}
        ``"simplified"``: the paper's point ``r = P + x e1 + v e2`` (eqs. 24-25, the
        foreshortening only in the loop closure); ``"exact"``: ``r = P + (x - u_s(x)) e1
        + v e2`` with ``u_s(x) = int_0^x v_x**2 / 2``.
    """

    angle: str
    length: object = 1
    modes: int = 1
    coordinate: str = "gamma"
    mass: object = 1
    stiffness: object = 1
    kinematics: str = "simplified"


@dataclass(frozen=True)
class RigidLink:
    """A rigid link from its first joint to its second, at angle `angle`.

    `mass` is over ``mbar L``; its centre of mass lies at ``center`` times the length
    from the first joint; `inertia` about the centre of mass is over ``mbar L**3``
    (None: a slender rod, ``mass length**2 / 12``)."""

    angle: str
    length: object
    mass: object = 0
    center: object = sp.Rational(1, 2)
    inertia: object = None


@dataclass(frozen=True)
class Slider:
    """The loop's end: a slider (coordinate `coordinate`, over L) on the line ``y =
    offset`` carrying the last link's pin B.  ``S = 0`` at the dead centre where the
    crank and the link line up away from O, S grows towards O.  Mass over ``mbar L``;
    `force` over ``mbar L**2 omega**2`` pushes towards O (F > 0 compresses the link),
    potential ``-F S``."""

    coordinate: str = "S"
    mass: object = 0
    force: object = 0
    offset: object = 0


@dataclass(frozen=True)
class GroundPivot:
    """The loop's end: the rocker's ground pivot O4 = (x, y) (over L).  The last link of
    the loop is the rocker, described from O4 to its pin B."""

    x: object
    y: object = 0


def parameter(name: str, default: float, description: str, meaning: str = "", *, lower: float = -math.inf,
              upper: float = math.inf, lower_inclusive: bool = False, upper_inclusive: bool = False) -> Parameter:
    """A `Parameter` with its own symbol (``sympy.Symbol(name)``)."""
    return Parameter(name, sp.Symbol(name), default, description, meaning or description, lower=lower, upper=upper,
                     lower_inclusive=lower_inclusive, upper_inclusive=upper_inclusive)


def crank_parameter(default: float = 0.04, upper: float = math.inf) -> Parameter:
    """``R1``: the crank length over L (the homotopy parameter: R1 = 0 starts every run)."""
    return parameter("R1", default, "crank length over the reference link's length", "a1 / L", lower=0.0,
                     upper=upper)


def speed_parameter(default: float = 0.5) -> Parameter:
    """``V``: the crank speed over the reference link's first pinned-pinned frequency."""
    return parameter("V", default, "crank speed over the reference link's first pinned-pinned bending frequency",
                     "sqrt(mbar L**4 omega**2 / (pi**4 EI))", lower=0.0)


def damping_parameter(default: float = 0.085) -> Parameter:
    """``mu1``: the modal damping, the same on every mode of every flexible link."""
    return parameter("mu1", default, "modal damping coefficient (per modal mass)",
                     "c / (mbar omega), in gamma'' + mu1 gamma' + ...", lower=0.0, lower_inclusive=True)


@dataclass(frozen=True)
class _Piece:
    """What one part contributes: coordinates, energies, forces and its chord."""

    independent: tuple
    kinetic: sp.Expr
    potential: sp.Expr
    forces: tuple
    chord: sp.Expr


def single_loop(name: str, links: Sequence, end, parameters: Sequence[Parameter], *, crank: Crank = Crank(),
                branch: str | None = None, origin: str = "", description: str = "") -> Mechanism:
    r"""A planar single-loop mechanism from its parts, as a `Mechanism`.

    Parameters
    ----------
    name : str
        The model's name (file names, C identifiers).
    links : sequence of FlexibleLink / RigidLink
        With a `Slider` end, one link from the crank pin A to the slider pin B; with a
        `GroundPivot` end, the coupler from A to B, then the rocker from O4 to B.
    end : Slider or GroundPivot
        How the loop closes.
    parameters : sequence of Parameter
        Every parameter the parts name, with its range.  ``R1`` (crank length), ``V``
        (speed) and ``mu1`` (damping) are added when missing (`crank_parameter`, ...).
    crank : Crank
        The direction of the crank.
    branch : str, optional
        The rigid assembly used as the Newton start: ``"right"`` (default) or ``"left"``
        for a slider, ``"open"`` (default) or ``"crossed"`` for a ground pivot.

    Returns
    -------
    Mechanism
        Independent coordinates: every link's modal coordinates, in link order;
        dependent: the link angles, then the slider position.  Its `validate` checks
        that the rigid loop assembles at every crank angle (and, for a ground pivot,
        Grashof's crank-rocker condition).

    The equations (Beale & Lee 1996, eqs. 10-14) follow from `flexmech_auto.eom.derive_eom`.

    Examples
    --------
    >>> mech = single_loop("rod", [FlexibleLink("phi")], Slider(mass="M"),
    ...                    [parameter("M", 2.0, "slider mass", lower=0.0)])
    >>> mech.coordinate_names, mech.parameter_names
    (('gamma', 'phi', 'S'), ('R1', 'V', 'M', 'mu1'))
    """
    links = tuple(links)
    kind = "slider" if isinstance(end, Slider) else "pivot" if isinstance(end, GroundPivot) else None
    if kind is None:
        raise TypeError(f"mechanism {name}: the loop ends in a Slider or a GroundPivot, got {end!r}")
    wanted = 1 if kind == "slider" else 2
    if len(links) != wanted or not all(isinstance(k, (FlexibleLink, RigidLink)) for k in links):
        raise ValueError(f"mechanism {name}: a single loop with a driven crank has two dependent coordinates: "
                         + ("a slider end takes one link (crank pin to slider pin)" if kind == "slider" else
                            "a ground-pivot end takes two links (the coupler from the crank pin, then the rocker "
                            "from the pivot)") + f", got {len(links)} link(s)")
    if not any(isinstance(k, FlexibleLink) for k in links):
        raise ValueError(f"mechanism {name}: at least one link must be flexible (its modes are the state)")
    branch = branch or BRANCHES[kind][0]
    if branch not in BRANCHES[kind]:
        raise ValueError(f"mechanism {name}: branch must be one of {BRANCHES[kind]} for a {kind} loop, "
                         f"got {branch!r}")
    if isinstance(crank.direction, bool) or crank.direction not in (1, -1):
        raise ValueError(f"mechanism {name}: the crank's direction is 1 (counter-clockwise) or -1 (clockwise), "
                         f"got {crank.direction!r}")
    parameters = _complete(parameters)
    symbols = {p.name: p.symbol for p in parameters}
    value = _Resolver(name, symbols)

    u = sp.Symbol("u")
    R1, V, mu1 = symbols["R1"], symbols["V"], symbols["mu1"]
    theta = crank.direction * u
    A = (R1 * sp.cos(theta), R1 * sp.sin(theta))
    A_velocity = (sp.diff(A[0], u), sp.diff(A[1], u))

    angles = tuple(sp.Function(link.angle)(u) for link in links)
    if kind == "slider":
        starts = ((A, A_velocity),)
    else:
        O4 = (value(end.x, "the ground pivot's x"), value(end.y, "the ground pivot's y"))
        starts = ((A, A_velocity), (O4, (sp.S.Zero, sp.S.Zero)))
    pieces = [_flexible(link, angle, start_velocity, u, V, mu1, value) if isinstance(link, FlexibleLink)
              else _rigid(link, angle, start_velocity, u, value)
              for link, angle, (_, start_velocity) in zip(links, angles, starts)]

    B = (A[0] + pieces[0].chord * sp.cos(angles[0]), A[1] + pieces[0].chord * sp.sin(angles[0]))
    kinetic = sum((p.kinetic for p in pieces), sp.S.Zero)
    potential = sum((p.potential for p in pieces), sp.S.Zero)
    lengths = [value(link.length, f"link {link.angle}'s length") for link in links]
    if kind == "slider":
        S = sp.Function(end.coordinate)(u)
        e = value(end.offset, "the slider's offset")
        reach = lengths[0] + R1 if e == 0 else sp.sqrt((lengths[0] + R1)**2 - e**2)
        side = 1 if branch == "right" else -1
        # B on the slider line at X_B = side (reach - S): S = 0 at the outer dead centre.
        constraints = (B[1] - e, B[0] - side * (reach - S))
        dependent = angles + (S,)
        kinetic += value(end.mass, "the slider's mass") * sp.diff(S, u)**2 / 2
        potential += -value(end.force, "the slider's force") * S
        phi_rigid = sp.asin((e - A[1]) / lengths[0])
        if side == -1:
            phi_rigid = sp.pi - phi_rigid
        S_rigid = reach - side * (A[0] + lengths[0] * sp.cos(phi_rigid))
        guess = (phi_rigid, S_rigid)
        geometry = ("slider_crank", (("a1", "R1"), ("a2", str(lengths[0])), ("e", str(e))))
    else:
        C = (O4[0] + pieces[1].chord * sp.cos(angles[1]), O4[1] + pieces[1].chord * sp.sin(angles[1]))
        constraints = (B[0] - C[0], B[1] - C[1])
        dependent = angles
        guess = _triangle(A, O4, R1, theta, lengths[0], lengths[1], 1 if branch == "open" else -1)
        ground = str(O4[0]) if O4[1] == 0 else f"sqrt(({O4[0]})**2 + ({O4[1]})**2)"
        geometry = ("four_bar", (("a1", "R1"), ("L" if lengths[0] == 1 else "a2", str(lengths[0])),
                                 ("a3", str(lengths[1])), ("a4", ground)))
    independent = sum((p.independent for p in pieces), ())
    forces = sum((p.forces for p in pieces), ()) + (sp.S.Zero,) * len(dependent)
    return Mechanism(
        name=name, time=u, independent=independent, dependent=dependent, kinetic_energy=kinetic,
        potential_energy=potential, generalized_forces=forces, holonomic_constraints=constraints,
        assembly_guess=guess, parameters=parameters, origin=origin or f"{__name__}:single_loop({name!r})",
        description=description, geometry=geometry, dimensions=part_dimensions(links, end, value))


def _complete(parameters) -> tuple:
    """The parameters with R1 and V first (the standard ones where missing), the rest in
    the order given, and mu1 last where missing."""
    parameters = tuple(parameters)
    for p in parameters:
        if not isinstance(p, Parameter):
            raise TypeError(f"parameters must be Parameter objects (parts.parameter(...)), got {p!r}")
    given = {p.name: p for p in parameters}
    front = (given.get("R1") or crank_parameter(), given.get("V") or speed_parameter())
    back = () if "mu1" in given else (damping_parameter(),)
    return front + tuple(p for p in parameters if p.name not in ("R1", "V")) + back


class _Resolver:
    """A part's quantity as a SymPy expression in the parameters (a clear error for a name
    that is no parameter)."""

    def __init__(self, mechanism: str, symbols: dict):
        self.mechanism, self.symbols = mechanism, symbols

    def __call__(self, quantity, what: str) -> sp.Expr:
        if isinstance(quantity, str):
            try:
                expr = sp.sympify(quantity, locals=dict(self.symbols))
            except (sp.SympifyError, SyntaxError, TypeError) as err:
                raise ValueError(f"mechanism {self.mechanism}: {what} {quantity!r} is not an expression: {err}") \
                    from None
        else:
            expr = sp.sympify(quantity)
            if isinstance(expr, sp.Float) and expr == int(expr):
                expr = sp.Integer(int(expr))
        unknown = expr.free_symbols - set(self.symbols.values())
        if unknown:
            raise ValueError(f"mechanism {self.mechanism}: {what} {quantity!r} names "
                             f"{', '.join(sorted(map(str, unknown)))}, which is no parameter; parameters: "
                             f"{', '.join(self.symbols)}")
        return expr


def _modal_names(prefix: str, n_modes: int) -> list[str]:
    """``[prefix]`` for one mode, else ``[prefix1, prefix2, ...]``."""
    return [prefix] if n_modes == 1 else [f"{prefix}{k}" for k in range(1, n_modes + 1)]


def _flexible(link: FlexibleLink, angle, start_velocity, u, V, mu1, value) -> _Piece:
    """A flexible link's modal coordinates, kinetic and strain energy, modal damping and
    foreshortened chord.  The span is integrated over ``s = x / a`` in [0, 1] (so that
    SymPy meets only ``sin(j pi s)``), with ``dx = a ds`` and ``d/dx = (1/a) d/ds``."""
    if isinstance(link.modes, bool) or not isinstance(link.modes, int) or link.modes < 1:
        raise ValueError(f"link {link.angle}: modes must be a positive integer, got {link.modes!r}")
    if link.kinematics not in KINEMATICS:
        raise ValueError(f"link {link.angle}: kinematics must be one of {KINEMATICS}, got {link.kinematics!r}")
    a = value(link.length, f"link {link.angle}'s length")
    mass = value(link.mass, f"link {link.angle}'s mass per length")
    stiffness = value(link.stiffness, f"link {link.angle}'s stiffness")
    s = sp.Symbol("xi")
    q = tuple(sp.Function(n)(u) for n in _modal_names(link.coordinate, link.modes))
    shapes = [sp.sin(j * sp.pi * s) for j in range(1, link.modes + 1)]
    v = sum((qj * shape for qj, shape in zip(q, shapes)), sp.S.Zero)            # v / L
    v_x = sp.diff(v, s) / a
    chord = a - a * integrate_over_span(v_x**2 / 2, s)                          # eq. (2)
    if link.kinematics == "exact":
        r = sp.Dummy("r")
        point = (a * s - a * integrate_over_span((v_x**2 / 2).subs(s, r), r, 0, s), v)
    else:
        point = (a * s, v)
    vel = frame_velocity(start_velocity, angle, point, u)
    kinetic = _tidy_energy(mass * a * integrate_over_span((vel[0]**2 + vel[1]**2) / 2, s))   # eqs. (24)-(25)
    v_xx = sp.diff(v, s, 2) / a**2
    potential = stiffness * a * integrate_over_span(v_xx**2, s) / (2 * sp.pi**4 * V**2)         # eq. (26)
    # Modal damping mu1 times the modal mass on each modal speed (eq. 35's mu1 gamma').
    forces = tuple(-mu1 * (mass * a * integrate_over_span(shape**2, s)) * sp.diff(qj, u)
                   for qj, shape in zip(q, shapes))
    return _Piece(q, kinetic, potential, forces, chord)


def _rigid(link: RigidLink, angle, start_velocity, u, value) -> _Piece:
    """A rigid link's kinetic energy, ``m |v_G|**2 / 2 + J phi'**2 / 2``, and its length."""
    a = value(link.length, f"link {link.angle}'s length")
    m = value(link.mass, f"link {link.angle}'s mass")
    c = value(link.center, f"link {link.angle}'s centre of mass")
    J = m * a**2 / 12 if link.inertia is None else value(link.inertia, f"link {link.angle}'s inertia")
    vel = frame_velocity(start_velocity, angle, (c * a, sp.S.Zero), u)
    kinetic = _tidy_energy(m * (vel[0]**2 + vel[1]**2) / 2) + J * sp.diff(angle, u)**2 / 2
    return _Piece((), kinetic, sp.S.Zero, (), a)


def _triangle(A, O4, R1, theta, a2, a3, side):
    """The rigid ground-pivot loop (triangle A-B-O4): the coupler and rocker angles.

    ``alpha`` is the direction of O4 - A and ``delta`` its length; the law of cosines
    gives the angles at A and O4.  ``side = 1`` puts B to the left of A -> O4 (open),
    -1 to the right (crossed)."""
    alpha = sp.atan2(O4[1] - A[1], O4[0] - A[0])
    # |O4 - A|**2 with |A| = R1 written out (no sin**2 + cos**2 to simplify).
    delta2 = O4[0]**2 + O4[1]**2 + R1**2 - 2 * R1 * (O4[0] * sp.cos(theta) + O4[1] * sp.sin(theta))
    delta = sp.sqrt(delta2)
    beta2 = sp.acos((a2**2 + delta2 - a3**2) / (2 * a2 * delta))
    beta3 = sp.acos((a3**2 + delta2 - a2**2) / (2 * a3 * delta))
    return (alpha + side * beta2, alpha + side * (sp.pi - beta3))


def _tidy_energy(expr: sp.Expr) -> sp.Expr:
    """Expand, then combine ``sin(x)**2 + cos(x)**2`` within groups of like terms.

    Terms are grouped by their non-trigonometric factor (speeds, coordinates,
    parameters); only the small trigonometric sum of each group goes through
    ``sympy.trigsimp``.  Groups keep SymPy's canonical term order, so the result is
    deterministic.
    """
    groups: dict = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        trig, rest = [], []
        for factor in sp.Mul.make_args(term):
            base = factor.base if isinstance(factor, sp.Pow) else factor
            (trig if isinstance(base, (sp.sin, sp.cos)) else rest).append(factor)
        key = sp.Mul(*rest)
        groups[key] = groups.get(key, sp.S.Zero) + sp.Mul(*trig)
    return sp.Add(*[key * sp.trigsimp(trig) for key, trig in groups.items()])
