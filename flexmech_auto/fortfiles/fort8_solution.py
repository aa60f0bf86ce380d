"""A labelled solution of fort.8 as data: `SolutionHeader` (its header line, AUTO's
names) and `Solution` (its mesh, state, parameters and direction, read-only arrays).

Built by `flexmech_auto.fortfiles.read_fort8`; see ``fort8`` for the file format.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .labels import PointType, point_type, type_name


class SolutionHeader(NamedTuple):
    """The identifying line of a solution in fort.8 (names as in src/bvp.f90 WRTBV8).

    IBR branch, NTOT point number, ITP type code, LAB label, NFPR number of free
    parameters, ISW, NTPL number of mesh points written, NAR values per mesh point
    (NDIM + 1), NROWPR lines that follow, NTST mesh intervals, NCOL collocation points,
    NPAR parameters written; AUTO-07p only (None in older files): NPARI internal
    parameters at the end of PAR, NDIM the user's dimension, IPS problem type, IPRIV.
    """

    IBR: int
    NTOT: int
    ITP: int
    LAB: int
    NFPR: int
    ISW: int
    NTPL: int
    NAR: int
    NROWPR: int
    NTST: int
    NCOL: int
    NPAR: int
    NPARI: int | None = None
    NDIM: int | None = None
    IPS: int | None = None
    IPRIV: int | None = None


@dataclass(frozen=True, eq=False)
class Solution:
    """One labelled solution of a fort.8 file.

    Attributes
    ----------
    header : SolutionHeader
    t : ndarray, shape (NTPL,)
        Mesh points in AUTO's scaled time, 0..1 (a single 0 for an equilibrium).
    u : ndarray, shape (NTPL, NDIM)
        The state at each mesh point (AUTO's U(1..NDIM), 0-based columns here).
    par : ndarray, shape (NPAR,)
        PAR(1..NPAR); ``par[i]`` is AUTO's PAR(i+1) (see `parameter`).
    free : tuple of int
        The free-parameter indices ICP (1-based, as in AUTO); () if the file has no
        direction information for this solution.
    rldot : ndarray, shape (NFPR,), or None
        Direction of the free parameters along the branch.
    udot : ndarray, shape (NTPL, NDIM), or None
        Direction of the state along the branch.
    line : int
        1-based line number of the header in the file.
    """

    header: SolutionHeader
    t: np.ndarray
    u: np.ndarray
    par: np.ndarray
    free: tuple[int, ...] = ()
    rldot: np.ndarray | None = None
    udot: np.ndarray | None = None
    line: int = 0
    source: str = field(default="", repr=False)

    @property
    def branch(self) -> int:
        """IBR (positive in fort.8, also for periodic branches)."""
        return self.header.IBR

    @property
    def point(self) -> int:
        """NTOT, the point number (fort.7's PT without its stability sign)."""
        return self.header.NTOT

    @property
    def ty(self) -> int:
        """ITP, the type code."""
        return self.header.ITP

    @property
    def label(self) -> int:
        return self.header.LAB

    @property
    def type_name(self) -> str:
        return type_name(self.header.ITP)

    @property
    def point_type(self) -> PointType:
        return point_type(self.header.ITP)

    @property
    def ndim(self) -> int:
        """Number of state components written (NAR - 1)."""
        return self.header.NAR - 1

    def parameter(self, index: int) -> float:
        """AUTO's PAR(index), 1-based as in the manual (PAR(11) is the period of a
        periodic solution)."""
        if not 1 <= index <= len(self.par):
            raise IndexError(f"PAR({index}) is not in this solution (NPAR = {len(self.par)})")
        return float(self.par[index - 1])
