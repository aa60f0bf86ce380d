"""Four-bar linkage with a flexible coupler and a flexible follower: the paper's future
work of "more than one flexible link" (Beale & Lee 1996, section 5), built from parts
(`flexmech_auto.mechanisms.parts`).  The equations of motion come from
`flexmech_auto.eom.derive_eom`.
"""

from __future__ import annotations

import sympy as sp

from .base import Mechanism, Parameter
from .four_bar import four_bar_parameters
from .parts import KINEMATICS, FlexibleLink, GroundPivot, single_loop

__all__ = ["four_bar_2flex", "MODULE_ORIGIN", "CONVENTIONS"]

MODULE_ORIGIN = "flexmech_auto.mechanisms.four_bar_2flex"

# The follower's conventions in words, for the mechanism's description and the study's tables
# (events.json records them with the model's description).
CONVENTIONS = (
    "follower: flexible, floating frame from its ground pivot O4 = (R4, 0) to the pin B at angle phi3, "
    "length R3, pinned-pinned modes v3(x)/L = sum_k eta_k sin(k pi x / (R3 L)) (coordinates over L, as "
    "the coupler's gamma), mass per length (M / R3) mbar (total M mbar L), bending stiffness EI3 = S3 EI, "
    "chord foreshortened by int v3_x**2 / 2, modal damping mu1 per modal mass (as the coupler); coupler "
    "and crank as four_bar")


def four_bar_2flex(n_modes: int = 1, kinematics: str = "simplified") -> Mechanism:
    r"""Four-bar with a flexible coupler **and** a flexible follower.

    The coupler, the crank and the loop are those of `four_bar` (counter-clockwise crank,
    open assembly).  The follower is a flexible link in its own floating frame, pinned
    at the ground pivot ``O4 = (R4, 0)`` and pinned and slotted at B, at angle ``phi3``
    from X; its deflection over ``L`` is::

        v3(x) / L = sum_k eta_k sin(k pi x / a3),   0 <= x <= a3 = R3 L,

    with the coupler's conventions: pinned-pinned shapes, coordinates scaled by ``L``
    (not ``a3``), the paper's simplified kinematics (point ``O4 + x e1 + v3 e2``), and the
    same modal damping law (``mu1`` times the modal mass on each modal speed).

    * mass per unit length ``(M / R3) mbar``: the follower's total mass is ``M mbar L``
      as the rigid follower of `four_bar`, and with ``eta = 0`` its kinetic energy is the
      slender rod's ``M R3**2 phi3'**2 / 6``;
    * bending stiffness ``EI3 = S3 EI``, strain energy
      ``S3 / (2 pi**4 V**2) int_0^R3 (v3_xx)**2 dx`` (x over L);
    * its first mode's natural frequency over the coupler's is ``sqrt(S3 / (M R3**3))``
      (1.21 at S3 = 1, M = 2, R3 = 0.7), so mode k of the follower resonates near
      ``V = k**2 sqrt(S3 / (M R3**3)) / n``;
    * the loop ``A + l2 e1(phi2) = O4 + l3 e1(phi3)``, both chords foreshortened,
      ``l3 = R3 - (pi**2 / (4 R3)) sum_k k**2 eta_k**2``.

    Parameters
    ----------
    n_modes : int
        Bending modes on each of the two links.
    kinematics : {"simplified", "exact"}
        As `four_bar`, for both links.

    Returns
    -------
    Mechanism
        Independent ``(gamma, eta)`` (``gamma1..N, eta1..N``); dependent ``(phi2, phi3)``;
        parameters ``R1, V, M, mu1, R3, R4, S3``.
    """
    if isinstance(n_modes, bool) or not isinstance(n_modes, int) or n_modes < 1:
        raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
    if kinematics not in KINEMATICS:
        raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
    parameters = four_bar_parameters() + (
        Parameter("S3", sp.Symbol("S3"), 1.0, "follower's bending stiffness over the coupler's", "EI3 / EI",
                  lower=0.0),
    )
    name = "four_bar_2flex" + (f"_{n_modes}mode" if n_modes > 1 else "") + ("_exact" if kinematics == "exact" else "")
    return single_loop(
        name,
        [FlexibleLink("phi2", modes=n_modes, kinematics=kinematics),
         FlexibleLink("phi3", length="R3", modes=n_modes, coordinate="eta", mass="M / R3", stiffness="S3",
                      kinematics=kinematics)],
        GroundPivot("R4"),
        parameters,
        origin=f"{MODULE_ORIGIN}:four_bar_2flex(n_modes={n_modes}, kinematics={kinematics!r})",
        description=("Four-bar linkage with a flexible coupler and a flexible follower "
                     f"({n_modes} pinned-pinned mode{'s' if n_modes > 1 else ''} each, "
                     f"{kinematics} kinematics); " + CONVENTIONS + "."),
    )
