"""Four-bar linkage with a flexible, pinned-pinned coupler (Beale & Lee 1996, section 4.2),
as a `Mechanism`, and the check that its crank turns fully (Grashof crank-rocker).
Energies, constraints and rigid assembly only; the equations of motion come from
`flexmech_auto.eom.derive_eom`.
"""

from __future__ import annotations

import sympy as sp

from flexmech_auto.parameters import check_four_bar  # noqa: F401 -- re-exported: tests and users import it here
from flexmech_auto.mechanisms.base import Mechanism, Parameter, frame_velocity, integrate_over_span
# Shared with the slider-crank: the modal coordinate names and the energy tidying.
from .hand_slider_crank import _modal_names, _tidy_energy

__all__ = ["four_bar", "check_four_bar", "MODULE_ORIGIN", "BRANCHES"]

MODULE_ORIGIN = "flexmech_auto.mechanisms.four_bar"
BRANCHES = ("open", "crossed")


# Its validate checks the link lengths (check_four_bar), as the parts-built four-bar's.
_GEOMETRY = ("four_bar", (("a1", "R1"), ("L", "1"), ("a3", "R3"), ("a4", "R4")))


def four_bar(n_modes: int = 1, direction: int = 1, branch: str = "open") -> Mechanism:
    r"""Four-bar linkage with a flexible coupler, in the scaled variables of eq. (34).

    ::

        Y
        ^                                 B (follower pin)
        |                       ___.~~~~~o
        |            ___.~~~~~~~         /   coupler: length L, mass mbar per length,
        |   ___.~~~~~                   /      deflection v(x, u) from the floating frame
        A  o  e1 (A -> B), angle phi2  /       e1 (A -> B), e2 = e1 rotated +90 deg
        | / a1                        /  a3  follower: rigid slender rod, mass m3,
        |/  u (counter-clockwise)    /         angle phi3 from X about O4
        O---------------------------o---------> X
        |<----------- a4 ---------->| O4 (follower pivot)

    Crank ``OA = a1 (cos(d u), sin(d u))`` (``d = direction``) is rigid and turns at
    constant speed (its kinetic energy is constant and left out).  The coupler is pinned
    to the crank at A and to the follower at B; its deflection uses pinned-pinned modes
    (eq. 22) measured from a floating frame from A towards B at angle ``phi2``::

        v(x, u) / L = sum_k gamma_k(u) sin(k pi x / L),

    so ``gamma`` (one mode) is the coupler's mid-span deflection over ``L``.  Its tip
    foreshortens by ``u_s(L) / L = (pi**2 / 4) sum_k k**2 gamma_k**2`` (eq. 2), so
    ``|AB| / L = l = 1 - u_s(L) / L``.  The follower is a rigid slender rod ``O4 B`` of
    length ``a3`` and mass ``m3`` pivoted at ``O4 = (a4, 0)``, at angle ``phi3`` from X.

    Scaling (eq. 34, as the slider-crank): lengths over ``L`` (``R1 = a1/L``,
    ``R3 = a3/L``, ``R4 = a4/L``), time ``u = omega t`` (``'`` = ``d/du``), energies over
    ``mbar L**3 omega**2``, ``M = m3 / (mbar L)``, ``V**2 = mbar L**4 omega**2 / (pi**4 EI)``.

    * Kinetic energy: coupler as the slider-crank's rod (eq. 24-25, the paper's
      simplification: point ``r = A + x e1 + v e2``, foreshortening velocity dropped),
      ``T_c = 1/2 int_0^1 |r'|**2 dxi``; follower ``T_3 = 1/2 (M R3**2 / 3) phi3'**2``
      (inertia about its centre ``m3 a3**2 / 12`` plus ``m3 (a3/2)**2``).
    * Potential: bending only, ``U = 1/(2 pi**4 V**2) int_0^1 v_xixi**2 dxi``
      (``= gamma**2 / (4 V**2)`` for one mode); no gravity, no external load.
    * Damping: ``Q_k = -mu1 m_k gamma_k'``, modal mass ``m_k = 1/2`` (as the slider-crank).
    * Constraints: the vector loop ``O A + A B - O O4 - O4 B = 0`` dotted with i and j::

          Phi1 = R1 cos(d u) + l cos phi2 - R4 - R3 cos phi3 = 0,
          Phi2 = R1 sin(d u) + l sin phi2      - R3 sin phi3 = 0.

    Rigid assembly (``gamma = 0``, ``l = 1``; the Newton start of the generated C): with
    ``D = O4 - A`` at angle ``alpha = atan2(-R1 sin(d u), R4 - R1 cos(d u))`` and length
    ``delta``, the law of cosines in triangle A-B-O4 gives the angles at A and O4,
    ``beta2 = acos((1 + delta**2 - R3**2) / (2 delta))`` and
    ``beta3 = acos((R3**2 + delta**2 - 1) / (2 R3 delta))``, and

    * ``branch="open"`` (B to the left of the directed line A -> O4, above the ground
      line): ``phi2 = alpha + beta2``, ``phi3 = alpha + pi - beta3`` (in ``(0, pi)``);
    * ``branch="crossed"`` (B to the right, below the ground line):
      ``phi2 = alpha - beta2``, ``phi3 = alpha - pi + beta3`` (in ``(-pi, 0)``).

    For a Grashof crank-rocker (`check_four_bar`) ``R4 > R1`` keeps ``alpha`` in
    ``(-pi/2, pi/2)`` and the acos arguments stay inside ``(-1, 1)``, so the assembly is
    smooth (no branch jump) over a full crank turn.

    Parameters
    ----------
    n_modes : int, default 1
        Number of pinned-pinned bending modes of the coupler.  One mode names the
        coordinate ``gamma``; more name them ``gamma1, gamma2, ...``.
    direction : {1, -1}, default 1
        1: the crank turns counter-clockwise (crank angle ``+u``); -1: clockwise (``-u``).
    branch : {"open", "crossed"}, default "open"
        Assembly branch of the rigid linkage used as the Newton start (see above).

    Returns
    -------
    Mechanism
        Independent coordinates ``(gamma,)`` or ``(gamma1, ..., gamman)``; dependent
        ``(phi2, phi3)``; parameters ``R1, V, M, mu1, R3, R4``; time symbol ``u``.  Its
        `validate` also applies `check_four_bar`.

    References
    ----------
    D. G. Beale and S. W. Lee, "The applicability of fold and flip bifurcations to
    predicting instability in flexible mechanisms", J. Sound Vib. 192(5) (1996) 941-957,
    section 4.2 and Fig. 7 (the paper does not print the equations; these are derived
    from the energies above).

    Examples
    --------
    >>> mech = four_bar()
    >>> mech.coordinate_names
    ('gamma', 'phi2', 'phi3')
    >>> mech.parameter_names
    ('R1', 'V', 'M', 'mu1', 'R3', 'R4')
    >>> mech.holonomic_constraints[1]
    R1*sin(u) - R3*sin(phi3(u)) + (-pi**2*gamma(u)**2/4 + 1)*sin(phi2(u))
    """
    if isinstance(n_modes, bool) or not isinstance(n_modes, int) or n_modes < 1:
        raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
    if isinstance(direction, bool) or direction not in (1, -1):
        raise ValueError(f"direction must be 1 (counter-clockwise crank) or -1 (clockwise), "
                         f"got {direction!r}")
    if branch not in BRANCHES:
        raise ValueError(f"branch must be one of {BRANCHES}, got {branch!r}")
    d = int(direction)
    side = 1 if branch == "open" else -1

    u = sp.Symbol("u")
    xi = sp.Symbol("xi")           # x / L, position along the undeformed coupler
    R1, V, M, mu1, R3, R4 = sp.symbols("R1 V M mu1 R3 R4")
    parameters = (
        # R1 = 0 (crank at rest) is only the homotopy start set in STPNT.  No fixed upper
        # bound: whether the crank turns fully depends on R3 and R4 (check_four_bar).
        Parameter("R1", R1, 0.04, "crank length over coupler length", "a1 / L", lower=0.0),
        Parameter("V", V, 0.5, "crank speed over the coupler's first pinned-pinned "
                  "bending frequency", "sqrt(mbar L**4 omega**2 / (pi**4 EI))", lower=0.0),
        Parameter("M", M, 2.0, "follower mass over coupler mass", "m3 / (mbar L)", lower=0.0),
        Parameter("mu1", mu1, 0.01, "modal damping coefficient (per modal mass)",
                  "c / (mbar omega), in gamma'' + mu1 gamma' + ...", lower=0.0,
                  lower_inclusive=True),
        Parameter("R3", R3, 0.7, "follower length over coupler length", "a3 / L", lower=0.0),
        Parameter("R4", R4, 0.9, "ground link (pivot distance) over coupler length", "a4 / L",
                  lower=0.0),
    )

    gammas = tuple(sp.Function(name)(u) for name in _modal_names(n_modes))
    phi2 = sp.Function("phi2")(u)
    phi3 = sp.Function("phi3")(u)

    shapes = [sp.sin(k * sp.pi * xi) for k in range(1, n_modes + 1)]
    v = sum((g * shape for g, shape in zip(gammas, shapes)), sp.S.Zero)   # v / L
    v_x = sp.diff(v, xi)
    ell = 1 - integrate_over_span(v_x**2 / 2, xi)                    # |AB| / L (eq. 2)

    # Kinetic energy.  Crank pin A = R1 (cos(d u), sin(d u)) in global components.
    theta = d * u
    crank_velocity = (sp.diff(R1 * sp.cos(theta), u), sp.diff(R1 * sp.sin(theta), u))
    vel = frame_velocity(crank_velocity, phi2, (xi, v), u)
    T_coupler = integrate_over_span((vel[0]**2 + vel[1]**2) / 2, xi)
    T_follower = M * R3**2 / 3 * sp.diff(phi3, u)**2 / 2
    T = _tidy_energy(T_coupler) + T_follower

    # Bending strain energy (eq. 26 without the load term).
    U = integrate_over_span(sp.diff(v, xi, 2)**2, xi) / (2 * sp.pi**4 * V**2)

    # Modal damping: mu1 times the modal mass on each modal speed.
    modal_masses = [integrate_over_span(shape**2, xi) for shape in shapes]
    forces = tuple(-mu1 * m_k * sp.diff(g, u) for g, m_k in zip(gammas, modal_masses))
    forces += (sp.S.Zero, sp.S.Zero)                                  # phi2, phi3

    # Loop closure: B = A + R(phi2) (ell, v(1)) equals O4 + R3 (cos phi3, sin phi3).
    tip_deflection = v.subs(xi, 1)
    if tip_deflection != 0:      # pinned-pinned modes vanish at x = L
        raise AssertionError("mode shapes must vanish at the follower pin")
    B_x = R1 * sp.cos(theta) + ell * sp.cos(phi2)
    B_y = R1 * sp.sin(theta) + ell * sp.sin(phi2)
    constraints = (B_x - R4 - R3 * sp.cos(phi3), B_y - R3 * sp.sin(phi3))

    # Rigid assembly (all gamma = 0, ell = 1) on the chosen branch: triangle A-B-O4.
    alpha = sp.atan2(-R1 * sp.sin(theta), R4 - R1 * sp.cos(theta))   # direction of O4 - A
    delta2 = R1**2 + R4**2 - 2 * R1 * R4 * sp.cos(theta)             # |O4 - A|**2
    delta = sp.sqrt(delta2)
    beta2 = sp.acos((1 + delta2 - R3**2) / (2 * delta))              # angle at A
    beta3 = sp.acos((R3**2 + delta2 - 1) / (2 * R3 * delta))         # angle at O4
    phi2_rigid = alpha + side * beta2
    phi3_rigid = alpha + side * (sp.pi - beta3)

    name = "four_bar"
    if n_modes > 1:
        name += f"_{n_modes}mode"
    if d == -1:
        name += "_cw"
    if branch != "open":
        name += f"_{branch}"
    return Mechanism(
        name=name,
        time=u,
        independent=gammas,
        dependent=(phi2, phi3),
        kinetic_energy=T,
        potential_energy=U,
        generalized_forces=forces,
        holonomic_constraints=constraints,
        assembly_guess=(phi2_rigid, phi3_rigid),
        parameters=parameters,
        geometry=_GEOMETRY,
        origin=f"{MODULE_ORIGIN}:four_bar(n_modes={n_modes}, direction={d}, branch={branch!r})",
        description=(
            "Four-bar linkage with a flexible pinned-pinned coupler "
            f"({n_modes} bending mode{'s' if n_modes > 1 else ''}, simplified (paper) "
            "coupler kinematics) and a rigid slender-rod follower, Beale & Lee 1996 "
            "section 4.2.  Crank pivot at the origin, follower pivot at (R4, 0); crank "
            f"turning {'counter-clockwise (angle +u)' if d == 1 else 'clockwise (angle -u)'}"
            f"; {branch} assembly branch (follower pin B "
            f"{'left of A -> O4, above' if side == 1 else 'right of A -> O4, below'} the "
            "ground line)."),
    )
