"""The numbers Beale & Lee (1996) report, carried into the project (no file of the
paper is read at run or test time).  They are compared against, never used as results.

Source: D. G. Beale and S. W. Lee, "A numerical method for stability analysis of pinned
flexible mechanisms", J. Sound Vib. 192(5) (1996) 941-957, section 4.1.1 (M = 2, text
describing Fig. 4 and Fig. 5) and section 4.1.2 (M = 9.2, experiment, Fig. 6).
"""

from __future__ import annotations

from dataclasses import dataclass

# Common to section 4.1: damping mu1 = 0.085 (damping ratio 0.02), no gas force.
SLIDER_CRANK_MU1 = 0.085
SLIDER_CRANK_F = 0.0


@dataclass(frozen=True)
class PaperEvent:
    """One bifurcation speed the paper reports.

    ``order`` counts events of this type on increasing speed along the curve (1 = first),
    which is how the text names them ("the response jumps at V = 0.8034").
    ``printed_unit`` is the unit of the last printed digit of ``V`` (the text prints every
    speed of section 4.1.1 to four decimals); a computed speed that rounds to the printed
    one lies within ``rounding_tol`` = half of it.
    """

    M: float
    R1: float
    type: str          # "LP" (jump, fold) or "PD" (flip, period doubling)
    V: float
    order: int
    source: str
    printed_unit: float = 1e-4

    @property
    def rounding_tol(self) -> float:
        """Half a unit in the last printed digit of V (printed digits: 0.8034 -> 0.5e-4)."""
        return 0.5 * self.printed_unit


# Section 4.1.1, M = 2.  Tolerance for acceptance tests: half a unit in the last printed
# digit, |computed - printed| <= 0.5e-4 (`PaperEvent.rounding_tol`), plus the computation's
# own margin, which tests/test_slider_crank_paper.py measures and states.
SLIDER_CRANK_M2 = (
    PaperEvent(2.0, 0.04, "LP", 0.8034, 1, "sec. 4.1.1, Fig. 4: R1 = 0.04 jumps at V = 0.8034"),
    PaperEvent(2.0, 0.04, "PD", 1.0714, 1, "sec. 4.1.1, Fig. 4: R1 = 0.04 flip at V = 1.0714"),
    # The curve first passes a narrow fold pair near V = 0.47 that the text does not
    # mention (amplitude ~0.04-0.06); the jump the paper reports is the third fold.
    PaperEvent(2.0, 0.08, "LP", 0.7322, 3, "sec. 4.1.1, Fig. 4: R1 = 0.08 jumps at V = 0.7322"),
    PaperEvent(2.0, 0.2, "LP", 0.4203, 1, "sec. 4.1.1, Fig. 4: R1 = 0.2 jump between V = 0.4203 and 0.3641"),
    PaperEvent(2.0, 0.2, "LP", 0.3641, 2, "sec. 4.1.1, Fig. 4: R1 = 0.2 jump between V = 0.4203 and 0.3641"),
    PaperEvent(2.0, 0.2, "PD", 0.4941, 1, "sec. 4.1.1, Fig. 4: R1 = 0.2 period doubling from V = 0.4941"),
    PaperEvent(2.0, 0.2, "PD", 0.5785, 2, "sec. 4.1.1, Fig. 4: R1 = 0.2 period doubling to V = 0.5785"),
)

# Section 4.1.1 (Fig. 5 text): the order of bifurcations along the backbone at R1 = 0.15,
# J = jump (LP), P = period doubling (PD): J1-J2-P3-P4-J5-J6-P7.
SLIDER_CRANK_M2_R1_015_ORDER = ("LP", "LP", "PD", "PD", "LP", "LP", "PD")


# Section 4.2 (four-bar with a flexible coupler): the paper reports figures only.
# Fig. 8 and Fig. 9: R1 = 0.04 and 0.08 (Fig. 9 over R1), R3 = 0.7, R4 = 0.9, M = 2, mu1 = 0.01.
FOUR_BAR_FIG8 = {"R1": (0.04, 0.08), "fixed": {"R3": 0.7, "R4": 0.9, "M": 2.0, "mu1": 0.01}}
# Fig. 10: R3 = 0.5, 0.7, 0.964286 with R1 = 0.06, R4 = 0.90714, M = 0.8143, mu1 = 0.01.
FOUR_BAR_FIG10 = {"R3": (0.5, 0.7, 0.964286), "fixed": {"R1": 0.06, "R4": 0.90714, "M": 0.8143, "mu1": 0.01}}
# The text's statements (sec. 4.2), checked on the computed curves by tests/test_four_bar_paper.py:
FOUR_BAR_STATEMENTS = (
    "jumps with a softening spring character (Figs. 8, 10)",
    "a period-doubling boundary (Figs. 8, 9)",
    "the larger crank induces a larger bending response in the coupler at a given V (Fig. 8)",
    "a response that amplifies with followers of larger length (Fig. 10)",
)
