"""AUTO's point-type codes (the TY column of fort.7, ITP of fort.8) and their names.

Pure lookup, no file access.  The codes and names are AUTO-07p's (manual, chapter
"Output Files", tables "Solution Types" and "Codimension-two solution types";
src/support.f90 LBTYPE; python/auto/parseB.py type_translation):

======  ====  ==============================================================
code    name  meaning
======  ====  ==============================================================
 0            regular point (no label)
 1      BP    branch point (algebraic problems: equilibria, maps)
 2      LP    fold (algebraic problems)
 3      HB    Hopf bifurcation
 4      RG    regular point written every NPR steps (printed blank on screen)
-4      UZ    output at a user-specified parameter value (UZR)
 5      LP    fold (differential equations: periodic orbits, BVPs)
 6      BP    branch point (differential equations)
 7      PD    period doubling
 8      TR    torus (Neimark-Sacker) bifurcation
 9      EP    end point of a family, normal start or end
-9      MX    abnormal termination (no convergence)
-1      BT    Bogdanov-Takens (on fold or Hopf curves: -21, -31)
-2      CP    cusp (-22)
-3      ZH    zero-Hopf (-13, -23, -33)
-5..-8  R1-4  1:1 ... 1:4 resonances (-25, -55, -85, -76, -86, -87, -88)
-32     GH    generalized Hopf (Bautin), on a Hopf curve
23, 83  LTR   fold-torus (maps)
77, 87  PTR   flip-torus (maps)
28, 78  LPD   fold-flip (maps)
88      TTR   torus-torus (maps)
======  ====  ==============================================================

In a continuation of special points (ISW=2) AUTO adds ten times the branch type: a
regular point on a fold curve has code 20, a UZ point on a Hopf curve -34.  The type is
read with the mod-10 rule, keeping the sign (Fortran ``MOD``): ``-34 -> -4`` (UZ),
``25 -> 5`` (LP), except for the codes GH, LTR, PTR, LPD and TTR listed above.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class PointType(IntEnum):
    """Basic type of a point, after the mod-10 rule (`point_type`).

    Two pairs share AUTO's short name: `LP`/`LP_ODE` are both ``LP`` and `BP`/`BP_ODE`
    both ``BP`` (AUTO uses codes 2/1 for equilibria and maps, 5/6 for periodic orbits
    and boundary-value problems); `short_name` gives the name AUTO prints.
    """

    NONE = 0
    BP = 1
    LP = 2
    HB = 3
    RG = 4
    UZ = -4
    LP_ODE = 5
    BP_ODE = 6
    PD = 7
    TR = 8
    EP = 9
    MX = -9
    BT = -1
    CP = -2
    ZH = -3
    R1 = -5
    R2 = -6
    R3 = -7
    R4 = -8
    GH = -32
    LTR = 23
    PTR = 77
    LPD = 28
    TTR = 88

    @property
    def short_name(self) -> str:
        """AUTO's two- or three-letter name; '' for a regular point (code 0)."""
        return _SHORT_NAMES[self]

    @property
    def long_name(self) -> str:
        """AUTO's description (python/auto/parseB.py)."""
        return _LONG_NAMES[self]


_SHORT_NAMES = {t: t.name for t in PointType}
_SHORT_NAMES.update({PointType.NONE: "", PointType.LP_ODE: "LP", PointType.BP_ODE: "BP"})
_LONG_NAMES = {
    PointType.NONE: "No Label",
    PointType.BP: "Branch point (algebraic problem)",
    PointType.LP: "Fold (algebraic problem)",
    PointType.HB: "Hopf bifurcation (algebraic problem)",
    PointType.RG: "Regular point (every NPR steps)",
    PointType.UZ: "User requested point",
    PointType.LP_ODE: "Fold (ODE)",
    PointType.BP_ODE: "Bifurcation point (ODE)",
    PointType.PD: "Period doubling bifurcation (ODE)",
    PointType.TR: "Bifurcation to invariant torus (ODE)",
    PointType.EP: "Normal begin or end",
    PointType.MX: "Abnormal termination",
    PointType.BT: "Bogdanov-Takens bifurcation (algebraic problem)",
    PointType.CP: "Cusp (algebraic problem)",
    PointType.ZH: "Zero-Hopf bifurcation (algebraic problem)",
    PointType.R1: "1:1 Resonance bifurcation (ODE)",
    PointType.R2: "1:2 Resonance bifurcation (ODE)",
    PointType.R3: "1:3 Resonance bifurcation (ODE)",
    PointType.R4: "1:4 Resonance bifurcation (ODE)",
    PointType.GH: "Generalized Hopf bifurcation (algebraic problem)",
    PointType.LTR: "Fold-torus bifurcation (maps)",
    PointType.PTR: "Flip-torus bifurcation (maps)",
    PointType.LPD: "Fold-flip bifurcation (maps)",
    PointType.TTR: "Torus-torus bifurcation (maps)",
}

# Codes that keep their identity under the mod-10 rule (src/support.f90 LBTYPE).
_WHOLE_CODES = {-32: PointType.GH, 23: PointType.LTR, 83: PointType.LTR, 77: PointType.PTR,
                87: PointType.PTR, 28: PointType.LPD, 78: PointType.LPD, 88: PointType.TTR}
# Regular points: AUTO writes the full solution for them only when labelled (RG, every NPR).
REGULAR_TYPES = frozenset({PointType.NONE, PointType.RG})
END_TYPES = frozenset({PointType.EP, PointType.MX})


def point_type(code: int) -> PointType:
    """The basic type of an AUTO type code, by AUTO's mod-10 rule.

    >>> point_type(-4), point_type(25), point_type(-34), point_type(-32), point_type(20)
    (<PointType.UZ: -4>, <PointType.LP_ODE: 5>, <PointType.UZ: -4>, <PointType.GH: -32>, <PointType.NONE: 0>)
    """
    code = int(code)
    if code in _WHOLE_CODES:
        return _WHOLE_CODES[code]
    basic = code % 10 if code >= 0 else -((-code) % 10)  # Fortran MOD keeps the sign
    return PointType(basic)


def type_name(code: int) -> str:
    """AUTO's short name of a type code ('' for a regular point).

    >>> [type_name(c) for c in (9, -9, 3, 5, 2, 6, 1, 7, 8, -4, 4, 0, -32, 78)]
    ['EP', 'MX', 'HB', 'LP', 'LP', 'BP', 'BP', 'PD', 'TR', 'UZ', 'RG', '', 'GH', 'LPD']
    """
    return point_type(code).short_name


def branch_type(code: int) -> int:
    """The tens digit: the type of curve a point lies on in an ISW=2 continuation (0 for
    an ordinary continuation), e.g. 2 for any point of a fold curve (codes 20..29)."""
    return abs(int(code)) // 10


def type_names(codes) -> tuple[str, ...]:
    """`type_name` of each code of a sequence or integer array."""
    return tuple(type_name(c) for c in np.asarray(codes).ravel().tolist())
