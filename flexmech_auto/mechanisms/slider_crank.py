"""Slider-crank mechanism with a flexible, pinned-pinned connecting rod (Beale & Lee 1996,
section 4.1), built from parts (`flexmech_auto.mechanisms.parts`): a crank, one flexible
link and a slider.  The equations of motion come from `flexmech_auto.eom.derive_eom`.
"""

from __future__ import annotations

import sympy as sp

from .base import Mechanism, Parameter
from .parts import KINEMATICS, FlexibleLink, Slider, single_loop

__all__ = ["slider_crank", "MODULE_ORIGIN", "KINEMATICS"]

MODULE_ORIGIN = "flexmech_auto.mechanisms.slider_crank"


def slider_crank(n_modes: int = 1, kinematics: str = "simplified") -> Mechanism:
    r"""Slider-crank with a flexible connecting rod, in the scaled variables of eq. (34).

    ::

        Y
        ^   A (crank pin)        flexible rod: length L, mass mbar per unit length,
        |   o~~~~~.___           deflection v(x, u) measured from the floating frame
        |  /          ~~~~~.___     e1 (A -> B, angle phi from X), e2 = e1 rotated +90 deg
        | / a                  ~~~~~. B    +------+
        |/  u = omega t              o-----|  Ms  |<== P  (gas force; F > 0 compresses
        O-----------------------------+----+------+----> X       the rod)
                                      |<- s (s = 0 at top dead centre, X_B = a + L - s)

    Crank ``OA = a (cos u, sin u)`` is rigid and turns at constant speed (its kinetic
    energy is constant and is left out).  The rod is pinned to the crank at A and to the
    slider at B; its deflection uses the pinned-pinned bending modes (eq. 22)::

        v(x, u) / L = sum_k gamma_k(u) sin(k pi x / L),

    and its tip foreshortens by ``u_s(L) = int_0^L v_x**2 / 2 dx`` (eq. 2), so the
    distance A-B is ``L l`` with ``l = 1 - u_s(L) / L = 1 - (pi**2 / 4) sum_k k**2 gamma_k**2``.

    Scaling (eq. 34, with the force correction of the reading notes): ``x = L xi``,
    ``u = omega t`` (``'`` = ``d/du``), ``S = s / L``, energies divided by
    ``mbar L**3 omega**2``, so ``F = P / (mbar L**2 omega**2)``, multipliers
    ``Lambda_i = lambda_i / (mbar L**2 omega**2)``, ``M = Ms / (mbar L)`` and
    ``V**2 = mbar L**4 omega**2 / (pi**4 EI)``.

    * Kinetic energy (eq. 24-25): ``T = 1/2 int_0^1 |r'|**2 dxi + M S'**2 / 2``.  By default
      the rod point is the paper's simplified ``r = a a_hat + x e1 + v e2`` (foreshortening
      velocity dropped, rotation term ``x phi'``), which reproduces the paper's numbers.
      With ``kinematics="exact"`` it is ``r = a a_hat + (x - u_s(x)) e1 + v e2``,
      ``u_s(x) = int_0^x v_x**2 / 2 dx``, differentiated exactly.
    * Potential (eq. 26): ``U = 1/(2 pi**4 V**2) int_0^1 v_xixi**2 dxi - F S``
      (= ``gamma**2 / (4 V**2) - F S`` for one mode).
    * Damping: ``Q_k = -mu1 m_k gamma_k'`` with the modal mass ``m_k = int_0^1
      sin(k pi xi)**2 dxi = 1/2``; every modal equation divided by its modal mass carries
      the same ``mu1 gamma_k'`` (for mode 1 exactly the ``mu1 gamma'`` of eq. 35).  Mode k
      (scaled natural frequency ``k**2 / V``) therefore has damping ratio
      ``mu1 V / (2 k**2)``.
    * Constraints (eq. 38-39), from B lying on the X axis at ``X_B = 1 + R1 - S``::

          Phi1 = R1 sin u + l sin phi = 0,
          Phi2 = S + l cos phi + R1 cos u - (1 + R1) = 0.

    All integrals over the rod are done by ``sympy.integrate`` from the mode shapes.

    With one mode, `flexmech_auto.eom.derive_eom` gives rows that are (35) times 1/2
    (the gamma row), (36) times 1/pi (the phi row) and (37) itself (the S row).

    Parameters
    ----------
    n_modes : int, default 1
        Number of pinned-pinned bending modes.  One mode names the coordinate ``gamma``;
        more name them ``gamma1, gamma2, ...``.
    kinematics : {"simplified", "exact"}, default "simplified"
        ``"exact"`` keeps the foreshortening in the rod's kinematics (the reading notes
        estimate 0.5-14 % on the paper's speeds); the constraints always include
        foreshortening.

    Returns
    -------
    Mechanism
        Independent coordinates ``(gamma,)`` or ``(gamma1, ..., gamman)``; dependent
        ``(phi, S)``; parameters ``R1, V, M, mu1, F``; time symbol ``u``.

    References
    ----------
    D. G. Beale and S. W. Lee, "The applicability of fold and flip bifurcations to
    predicting instability in flexible mechanisms", J. Sound Vib. 192(5) (1996) 941-957,
    eqs. (22)-(39).

    Examples
    --------
    >>> mech = slider_crank()
    >>> mech.coordinate_names
    ('gamma', 'phi', 'S')
    >>> mech.holonomic_constraints[0]
    R1*sin(u) + (-pi**2*gamma(u)**2/4 + 1)*sin(phi(u))
    """
    if isinstance(n_modes, bool) or not isinstance(n_modes, int) or n_modes < 1:
        raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
    if kinematics not in KINEMATICS:
        raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
    R1, V, M, mu1, F = sp.symbols("R1 V M mu1 F")
    parameters = (
        # A crank of zero length drives nothing (R1 = 0 is only the homotopy start, set
        # in STPNT, never asked of a user); one as long as the rod cannot turn.
        Parameter("R1", R1, 0.04, "crank length over rod length", "a / L",
                  lower=0.0, upper=1.0),
        Parameter("V", V, 0.5, "crank speed over the rod's first pinned-pinned "
                  "bending frequency", "sqrt(mbar L**4 omega**2 / (pi**4 EI))", lower=0.0),
        Parameter("M", M, 2.0, "slider mass over rod mass", "Ms / (mbar L)", lower=0.0),
        Parameter("mu1", mu1, 0.085, "modal damping coefficient (per modal mass)",
                  "c / (mbar omega), in gamma'' + mu1 gamma' + ...", lower=0.0,
                  lower_inclusive=True),
        Parameter("F", F, 0.0, "gas force on the slider, > 0 compresses the rod",
                  "P / (mbar L**2 omega**2)"),
    )
    name = "slider_crank"
    if n_modes > 1:
        name += f"_{n_modes}mode"
    if kinematics == "exact":
        name += "_exact"
    # The rod is the reference flexible link (length, mass and stiffness 1); the slider's
    # line is the X axis, so that X_B = 1 + R1 - S (eqs. 38-39).
    return single_loop(
        name,
        [FlexibleLink("phi", modes=n_modes, kinematics=kinematics)],
        Slider("S", mass="M", force="F"),
        parameters,
        origin=f"{MODULE_ORIGIN}:slider_crank(n_modes={n_modes}, kinematics={kinematics!r})",
        description=("Slider-crank with a flexible pinned-pinned connecting rod "
                     f"({n_modes} bending mode{'s' if n_modes > 1 else ''}, "
                     f"{'exact' if kinematics == 'exact' else 'simplified (paper)'} rod kinematics), "
                     "Beale & Lee 1996 section 4.1."),
    )
