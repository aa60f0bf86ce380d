"""The paper's apparatus (section 4.1.2, M = 9.2) and its reported analytical events:
data for comparison only, never results.

The apparatus is `EXPERIMENT` (as printed) and `paper_experiment_rig` (as a
`SliderCrankRig`, and each crank as a general `Rig`: `paper_rig`); the speeds the paper reports are `EXPERIMENT_EVENTS`, each a
`ReportedEvent` with its source and its named tolerances (`EVENT_REL_TOL`,
`EVENT_LOOSE_REL_TOL`).
"""

from __future__ import annotations

from dataclasses import dataclass

from .nondimensional import V_from_rpm
from .rig import SliderCrankRig
from .rig_description import Rig
from .units import INCH

EXPERIMENT_SOURCE = ("Beale & Lee, J. Sound Vib. 192(5) (1996) 941-957, sec. 4.1.2 "
                     "'Non-dimensionalized mass M = 9.2' and the text after Fig. 6")

# The apparatus as printed (inch / pound-mass / Hz), sec. 4.1.2: "length of aluminum rod
# L = 11.5 in; rod cross-section 0.75 in x 0.0603 in; damping ratio = 0.02 (mu1 = 0.085 in
# equations (35)); piston mass Ms = 0.478 lb, rod mass per unit length mbar = 0.0045 lb/inch
# (M = 9.2); simply supported rod first natural frequency = 38 Hz"; cranks 0.125, 0.25,
# 0.5 and 1 in (Fig. 6 caption), R1 printed as 0.0109, 0.0217, 0.0435, 0.087.
EXPERIMENT = {
    "length_in": 11.5,
    "width_in": 0.75,
    "thickness_in": 0.0603,
    "material": "aluminium",
    "damping_ratio": 0.02,
    "mu1": 0.085,
    "slider_mass_lb": 0.478,
    "mass_per_length_lb_per_in": 0.0045,
    "first_frequency_hz": 38.0,
    "crank_lengths_in": (0.125, 0.25, 0.5, 1.0),
    "R1_printed": (0.0109, 0.0217, 0.0435, 0.087),
    "M_printed": 9.2,
    "source": EXPERIMENT_SOURCE,
}

PAPER_MU1 = 0.085            # mu1 of all slider-crank runs, sec. 4.1 ("mu1 = 0.085 was selected")
PAPER_DAMPING_RATIO = 0.02   # damping ratio of the apparatus, sec. 4.1.2
# The speed ratio at which mu1 = 2 zeta / V turns zeta = 0.02 into mu1 = 0.085:
# V = 0.04 / 0.085 = 0.470588 (1072.9 rpm at 38 Hz).  Nothing in the paper says it was
# chosen there; it lies 0.2 % below the 0.25 in crank's jump (1075 rpm, V = 0.4715, where
# 2 zeta / V = 0.08484, which also prints as 0.085).  Constant conventions do not give 0.085:
# mu1 = zeta -> 0.02, 2 zeta -> 0.04 (the value at V = 1), 4 zeta -> 0.08, 2 pi zeta -> 0.126.
PAPER_MU1_PAIRING_V = 2.0 * PAPER_DAMPING_RATIO / PAPER_MU1
# M = 0.478 / (0.0045 * 11.5) = 9.2367; the paper prints it to two significant digits.
PAPER_M_PRINTED = 9.2

# Every speed of sec. 4.1.2 is printed to the rpm (`ReportedEvent.printed_unit`): rounding
# alone justifies |computed - printed| <= 0.5 rpm (`ReportedEvent.rounding_tol`, 0.5 / 994
# = 5.0e-4 relative at 994 rpm).  The speeds computed from the rig (R1 = a / L, M = 9.2,
# mu1 = 0.085, V = rpm / 2280) all lie 0.06-0.75 rpm ABOVE the printed ones (+0.004 % to
# +0.076 %; 994.75 against 994, tests/test_experiment_slider_crank.py states each), so four
# of the seven exceed half a unit while all lie in [printed, printed + 1): the paper's
# speeds read as truncated to the rpm, not rounded (or a +0.04 % scale offset in the rpm
# conversion; the seven cannot tell these apart).  The acceptance test checks both
# readings; `rel_tol` below is only the coarse band of `ReportedEvent.agrees` and of the
# experiment table's tolerance column, 2e-3 (about 2-4 rpm), kept because
# tests/test_physical.py pins it (1908 rpm x (1 + 1.9e-3) agrees).
EVENT_REL_TOL = 2e-3
# "Experimental data collection ended at 750 rpm and before 780 rpm, where a period-doubling
# cascade is expected": no digits are claimed for 780 (loose by the paper's own word), so no
# rounding bound applies; 3 %.  (Computed: the first flip at 793.6 rpm, +1.7 %.)
EVENT_LOOSE_REL_TOL = 0.03


@dataclass(frozen=True)
class ReportedEvent:
    """One analytical bifurcation speed the paper reports for the M = 9.2 apparatus.

    Attributes
    ----------
    crank_length_in : float
        Crank length [in] as printed.
    R1_printed : float
        ``R1`` as the paper prints it.
    type : str
        ``"LP"`` (jump, fold) or ``"PD"`` (period doubling / flip).
    rpm_low, rpm_high : float
        Reported crank speed [rev/min]; equal for a single speed, the two ends when the
        paper gives a range ("between 1400 rpm and 1467 rpm").
    rel_tol : float
        Coarse relative band of `agrees` (2e-3; 3 % for "near 780 rpm"); see
        `EVENT_REL_TOL` for why the acceptance test uses `rounding_tol` instead.
    source : str
        Where and how the paper says it.
    note : str
        What the experiment did there, and any ambiguity of the wording.
    printed_unit : float
        Unit of the last printed digit [rpm]: 1 (every speed is printed to the rpm).
    loose : bool
        The wording claims no digits ("expected near 780 rpm"): no rounding bound applies.
    """

    crank_length_in: float
    R1_printed: float
    type: str
    rpm_low: float
    rpm_high: float
    rel_tol: float
    source: str
    note: str = ""
    printed_unit: float = 1.0
    loose: bool = False

    @property
    def rounding_tol(self) -> float:
        """Half a unit in the last printed digit [rpm] (printed digits: 994 -> 0.5 rpm)."""
        return 0.5 * self.printed_unit

    def V_range(self, f1_hz: float = EXPERIMENT["first_frequency_hz"]) -> tuple[float, float]:
        """``(V_low, V_high)`` at the first frequency `f1_hz` (default the paper's 38 Hz)."""
        return V_from_rpm(self.rpm_low, f1_hz), V_from_rpm(self.rpm_high, f1_hz)

    def agrees(self, rpm: float) -> bool:
        """Whether a computed speed [rev/min] lies in ``[rpm_low, rpm_high]`` widened by `rel_tol`."""
        return self.rpm_low * (1.0 - self.rel_tol) <= rpm <= self.rpm_high * (1.0 + self.rel_tol)


_S = "sec. 4.1.2, text after Fig. 6: "
EXPERIMENT_EVENTS = (
    ReportedEvent(0.125, 0.0109, "LP", 1908.0, 1908.0, EVENT_REL_TOL,
                  _S + "'For the 0.125 in crank (R1 = 0.0109) the first and only analytical "
                       "instability is a jump at 1908 rpm'",
                  "experiment: the rod yielded just beyond the same speed"),
    ReportedEvent(0.25, 0.0217, "LP", 1075.0, 1075.0, EVENT_REL_TOL,
                  _S + "'For the 0.25 in crank, the first analytical instability is a jump at 1075 rpm'",
                  "experiment: jump just below that speed"),
    ReportedEvent(0.25, 0.0217, "PD", 1400.0, 1467.0, EVENT_REL_TOL,
                  _S + "'a period-doubling bifurcation occurred between 1400 rpm and 1467 rpm'",
                  "wording ambiguous: one flip located within the range, or a period-2 zone "
                  "bounded by flips at both ends (Fig. 6 marks a period-doubling region)"),
    ReportedEvent(0.5, 0.0435, "LP", 994.0, 994.0, EVENT_REL_TOL,
                  _S + "'For the 0.5 in crank, the first analytical instability is a jump at 994 rpm'",
                  "experiment: jump just below that speed"),
    ReportedEvent(0.5, 0.0435, "PD", 1138.0, 1138.0, EVENT_REL_TOL,
                  _S + "'until a period-doubling bifurcation at 1138 rpm'",
                  "experiment: a trace became transient or chaotic at 1080 rpm and was stopped"),
    ReportedEvent(1.0, 0.087, "LP", 690.0, 690.0, EVENT_REL_TOL,
                  _S + "'For the 1 in crank, the first encountered instability is at 690 rpm, where "
                       "the response ... did jump to the top of the backbone curve'",
                  "experiment jumped there too"),
    ReportedEvent(1.0, 0.087, "PD", 780.0, 780.0, EVENT_LOOSE_REL_TOL,
                  _S + "'Experimental data collection ended at 750 rpm and before 780 rpm, where a "
                       "period-doubling cascade is expected'",
                  "loose: 'expected near 780 rpm', hence 3 %", loose=True),
)


def paper_experiment_rig() -> SliderCrankRig:
    """The section 4.1.2 apparatus as a `SliderCrankRig`.

    Built from the *measured* first frequency (38 Hz) and the printed mass per length
    (0.0045 lb/in), not from the section and material, so that ``V = rpm / 2280`` exactly
    as in the paper.  (The nominal section with handbook aluminium gives about 41 Hz;
    see tests/test_physical.py.)
    """
    e = EXPERIMENT
    return SliderCrankRig.from_frequency(
        e["length_in"], e["mass_per_length_lb_per_in"], e["first_frequency_hz"], e["slider_mass_lb"],
        damping_ratio=e["damping_ratio"], crank_lengths=e["crank_lengths_in"],
        length_unit="in", mass_per_length_unit="lb/in", frequency_unit="Hz", mass_unit="lb")


# The experiment's speed range [rpm]: its curves run from V = 0.1 (228 rpm) to 2300 rpm.
PAPER_RPM = (228.0, 2300.0)


def paper_rig(crank_length_in: float) -> Rig:
    """One crank of the section 4.1.2 apparatus as a general `Rig` of ``slider_crank``: the
    rod and piston of `paper_experiment_rig`, the crank `crank_length_in` [in], the paper's
    constant mu1 = 0.085 (its damping ratio 0.02 is kept, and compared, not used) and its
    analysis value M = 9.2 set in place of the masses' 9.237 (`PAPER_M_PRINTED`)."""
    return paper_experiment_rig().as_rig(crank_length_in * INCH, mu1=PAPER_MU1, rpm=PAPER_RPM,
                                         parameters={"M": PAPER_M_PRINTED},
                                         name=f"Beale & Lee sec. 4.1.2 apparatus, {crank_length_in:g} in crank")
