"""Lagrange's equations with holonomic constraints for a `Mechanism`: mass matrix,
forcing, constraint Jacobian and the acceleration right-hand side of the differentiated
constraints (Beale & Lee 1996, eqs. 10-14).  Pure SymPy; no file I/O, no code printing.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .mechanisms import Mechanism

__all__ = ["EquationsOfMotion", "derive_eom", "speed_symbol", "acceleration_symbol"]

SPEED_SUFFIX = "_d"          # gamma -> gamma_d  (= gamma' = d gamma / du)
ACCELERATION_SUFFIX = "_dd"  # gamma -> gamma_dd (= gamma'')
MULTIPLIER_PREFIX = "Lambda"  # Lambda1, Lambda2, ... (1-based, as in the paper)


def speed_symbol(name: str) -> sp.Symbol:
    """The symbol of the speed ``q' = dq/du`` of coordinate `name` (``'gamma_d'``)."""
    return sp.Symbol(name + SPEED_SUFFIX)


def acceleration_symbol(name: str) -> sp.Symbol:
    """The symbol of the acceleration ``q''`` of coordinate `name` (``'gamma_dd'``)."""
    return sp.Symbol(name + ACCELERATION_SUFFIX)


@dataclass(frozen=True)
class EquationsOfMotion:
    r"""Constrained equations of motion of a mechanism, in plain SymPy symbols.

    With ``n`` coordinates ``q`` (order: `independent` then `dependent`), ``m`` holonomic
    constraints ``Phi(q, u) = 0`` and multipliers ``Lambda``::

        mass_matrix * q'' = forcing + constraint_jacobian.T * Lambda        (eq. 11)
        constraint_jacobian * q'' = gamma_rhs                               (eq. 13)

    so that the augmented system of eq. (12)/(14) is::

        [[mass_matrix, -Phi_q.T], [Phi_q, 0]] [q''; Lambda] = [forcing; gamma_rhs]

    (see `augmented_matrix`, `augmented_rhs`).  The sign of ``Lambda`` is that of eq. (10)
    as the paper applies it: ``d/du dT/dq' - dT/dq + dU/dq - Phi_q^T Lambda = Q_nc``.
    All quantities are in the mechanism's scaled units (`flexmech_auto.mechanisms.base`).

    Attributes
    ----------
    name : str
        Mechanism name.
    time : sympy.Symbol
        ``u``, the crank angle (``'`` = ``d/du``).
    independent, dependent : tuple of sympy.Symbol
        Coordinate symbols, e.g. ``(gamma,)`` and ``(phi, S)``.
    coordinates : tuple of sympy.Symbol
        ``independent + dependent``; the row/column order of every matrix below.
    speeds : tuple of sympy.Symbol
        ``q'`` in the same order, named ``<q>_d`` (``gamma_d, phi_d, S_d``).
    accelerations : tuple of sympy.Symbol
        ``q''`` in the same order, named ``<q>_dd``.
    multipliers : tuple of sympy.Symbol
        ``Lambda1, ..., Lambdam``, one per constraint, in constraint order.
    parameters : tuple of Parameter
        The mechanism's parameters (symbols, defaults, ranges).
    mass_matrix : sympy.Matrix, shape (n, n)
        Symmetric; function of `coordinates`, `time`, parameters.
    forcing : sympy.Matrix, shape (n, 1)
        Everything but the ``q''`` and ``Lambda`` terms, moved to the right-hand side.
    constraints : sympy.Matrix, shape (m, 1)
        ``Phi(q, u)``.
    constraint_jacobian : sympy.Matrix, shape (m, n)
        ``Phi_q``.
    constraint_time_derivative : sympy.Matrix, shape (m, 1)
        ``Phi_u`` (explicit dependence on ``u``); velocities obey ``Phi_q q' = -Phi_u``.
    gamma_rhs : sympy.Matrix, shape (m, 1)
        ``g = -(Phi_q q')_q q' - 2 Phi_qu q' - Phi_uu`` (eq. 13).
    assembly_guess : dict
        Dependent-coordinate symbol -> closed-form value for the rigid mechanism (in
        `time` and the parameters), in `dependent` order.
    origin : str
        Provenance string of the mechanism (the call that built it).
    """

    name: str
    time: sp.Symbol
    independent: tuple
    dependent: tuple
    coordinates: tuple
    speeds: tuple
    accelerations: tuple
    multipliers: tuple
    parameters: tuple
    mass_matrix: sp.Matrix
    forcing: sp.Matrix
    constraints: sp.Matrix
    constraint_jacobian: sp.Matrix
    constraint_time_derivative: sp.Matrix
    gamma_rhs: sp.Matrix
    assembly_guess: dict
    origin: str = ""

    # dataclass(frozen=True) would hash the mutable Matrix/dict fields; identity is enough.
    __hash__ = object.__hash__

    @property
    def holonomic_constraints(self) -> sp.Matrix:
        """Alias of `constraints` (the name used by sympy.physics.mechanics)."""
        return self.constraints

    @property
    def parameter_symbols(self) -> tuple:
        """Parameter symbols in declaration order."""
        return tuple(p.symbol for p in self.parameters)

    @property
    def n_coordinates(self) -> int:
        return len(self.coordinates)

    @property
    def n_constraints(self) -> int:
        return len(self.multipliers)

    def lagrange_residuals(self) -> sp.Matrix:
        """Left-hand sides of Lagrange's equations (10), one per coordinate, shape (n, 1).

        ``mass_matrix q'' - forcing - Phi_q^T Lambda``, i.e.
        ``d/du dT/dq' - dT/dq + dU/dq - Q_nc - Phi_q^T Lambda`` in scaled units, in
        `accelerations`, `speeds`, `coordinates`, `multipliers`.  Each row vanishes on a
        motion; divided by the mechanism's row factor it is the paper's equation (for the
        one-mode slider-crank: rows / (1/2, 1/pi, 1) are eqs. 35, 36, 37).
        """
        qdd = sp.Matrix(self.accelerations)
        lam = sp.Matrix(self.multipliers)
        return (self.mass_matrix * qdd - self.forcing
                - self.constraint_jacobian.T * lam).applyfunc(sp.expand)

    def augmented_matrix(self) -> sp.Matrix:
        """``[[M, -Phi_q^T], [Phi_q, 0]]``, shape (n + m, n + m), unknowns ``[q''; Lambda]``
        (eq. 12 with this module's sign of Lambda)."""
        m = self.n_constraints
        top = self.mass_matrix.row_join(-self.constraint_jacobian.T)
        bottom = self.constraint_jacobian.row_join(sp.zeros(m, m))
        return top.col_join(bottom)

    def augmented_rhs(self) -> sp.Matrix:
        """``[forcing; gamma_rhs]``, shape (n + m, 1) (eq. 12)."""
        return self.forcing.col_join(self.gamma_rhs)


def _total_derivative(expr, time, coords, speeds, accels):
    """``d expr / du`` along a motion: chain rule through ``q`` and ``q'``."""
    out = sp.diff(expr, time)
    for q, qd, qdd in zip(coords, speeds, accels):
        out += sp.diff(expr, q) * qd + sp.diff(expr, qd) * qdd
    return out


def _tidy(expr):
    """Deterministic light simplification: full expansion (no trigonometric rewriting).

    ``sympy.expand`` gives a canonical sum of products; it cancels the terms that the
    Lagrange derivatives produce in pairs and never depends on hash order."""
    return sp.expand(expr)


def derive_eom(mech: Mechanism) -> EquationsOfMotion:
    """Derive the constrained equations of motion of `mech` (Lagrange's equation, eq. 10).

    Every coordinate ``q(u)`` of the mechanism is replaced by a plain symbol ``q``, its
    derivative by ``q_d`` and its second derivative by ``q_dd``.  Then, for each
    coordinate ``q_i`` (order: independent, then dependent)::

        E_i = d/du dT/dq_i' - dT/dq_i + dU/dq_i - Q_i         (d/du by the chain rule)
        mass_matrix[i, j] = dE_i / dq_j''
        forcing[i] = -E_i |_{q'' = 0}

    so ``E_i - (Phi_q^T Lambda)_i = 0`` reads ``mass_matrix q'' = forcing + Phi_q^T Lambda``.
    The constraint quantities follow eq. (13).  Expressions are expanded (deterministic).

    Parameters
    ----------
    mech : Mechanism

    Returns
    -------
    EquationsOfMotion

    Examples
    --------
    >>> from flexmech_auto.mechanisms import slider_crank
    >>> eom = derive_eom(slider_crank())
    >>> eom.coordinates, eom.multipliers
    ((gamma, phi, S), (Lambda1, Lambda2))
    >>> eom.mass_matrix[2, 2]
    M
    """
    u = mech.time
    names = mech.coordinate_names
    coords = tuple(sp.Symbol(n) for n in names)
    speeds = tuple(speed_symbol(n) for n in names)
    accels = tuple(acceleration_symbol(n) for n in names)
    n_ind = len(mech.independent)

    # Functions of u -> symbols.  xreplace matches whole nodes top-down, so
    # Derivative(q(u), u) is replaced before the q(u) inside it.
    to_symbols = {}
    for qf, q, qd, qdd in zip(mech.coordinates, coords, speeds, accels):
        to_symbols[sp.Derivative(qf, (u, 2))] = qdd
        to_symbols[sp.Derivative(qf, u)] = qd
        to_symbols[qf] = q

    def sym(expr):
        expr = sp.sympify(expr).xreplace(to_symbols)
        leftover = expr.atoms(sp.Derivative, sp.core.function.AppliedUndef)
        if leftover:
            raise ValueError(f"{mech.name}: cannot express {sorted(map(str, leftover))} "
                             "in coordinates, speeds and accelerations")
        return expr

    T = sym(mech.kinetic_energy)
    U = sym(mech.potential_energy)
    Q = [sym(f) for f in mech.generalized_forces]

    rows = []
    for q, qd, Qi in zip(coords, speeds, Q):
        p = sp.diff(T, qd)
        E = _total_derivative(p, u, coords, speeds, accels) - sp.diff(T, q) + sp.diff(U, q) - Qi
        rows.append(sp.expand(E))
    n = len(coords)
    mass = sp.Matrix(n, n, lambda i, j: _tidy(sp.diff(rows[i], accels[j])))
    zero_acc = {a: 0 for a in accels}
    forcing = sp.Matrix(n, 1, lambda i, j: _tidy(-rows[i].xreplace(zero_acc)))

    phi = sp.Matrix([sym(c) for c in mech.holonomic_constraints])
    m = phi.rows
    qvec = sp.Matrix(coords)
    qdvec = sp.Matrix(speeds)
    phi_q = phi.jacobian(qvec).applyfunc(_tidy)
    phi_u = phi.diff(u).applyfunc(_tidy)
    # eq. (13): g = -(Phi_q q')_q q' - 2 Phi_qu q' - Phi_uu
    g = (-(phi_q * qdvec).jacobian(qvec) * qdvec
         - 2 * phi_q.diff(u) * qdvec
         - phi.diff(u, 2)).applyfunc(_tidy)

    multipliers = tuple(sp.Symbol(f"{MULTIPLIER_PREFIX}{i}") for i in range(1, m + 1))
    guess = {coords[n_ind + k]: sym(expr) for k, expr in enumerate(mech.assembly_guess)}

    return EquationsOfMotion(
        name=mech.name,
        time=u,
        independent=coords[:n_ind],
        dependent=coords[n_ind:],
        coordinates=coords,
        speeds=speeds,
        accelerations=accels,
        multipliers=multipliers,
        parameters=mech.parameters,
        mass_matrix=mass,
        forcing=forcing,
        constraints=phi.applyfunc(_tidy),
        constraint_jacobian=phi_q,
        constraint_time_derivative=phi_u,
        gamma_rhs=g,
        assembly_guess=guess,
        origin=mech.origin,
    )
