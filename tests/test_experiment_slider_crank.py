"""The M = 9.2 apparatus of paper section 4.1.2 in physical units: every analytical
speed the paper reports, computed from the rig's lengths (R1 = a/L) with M = 9.2,
mu1 = 0.085 and V = rpm / 2280 (sources on each record of
flexmech_auto.physical.EXPERIMENT_EVENTS).

The paper prints every speed to the rpm.  Measured offsets, computed - printed [rpm]:

    crank    event               printed   computed    offset
    0.125 in jump (LP)            1908     1908.71     +0.71   (+0.037 %)
    0.25 in  jump (LP)            1075     1075.28     +0.28   (+0.026 %)
    0.25 in  flip (PD), low end   1400     1400.06     +0.06   (+0.004 %)
    0.25 in  flip (PD), high end  1467     1467.58     +0.58   (+0.040 %)
    0.5 in   jump (LP)             994      994.75     +0.75   (+0.076 %)
    0.5 in   flip (PD)            1138     1138.75     +0.75   (+0.066 %)
    1 in     jump (LP)             690      690.10     +0.10   (+0.015 %)
    1 in     flip (PD), "near"     780      793.56    +13.56   (+1.74 %, loose)

Every offset of the seven printed speeds is positive and below one rpm: read as rounded
(|offset| <= 0.5 rpm, 0.5 / 994 = 5.0e-4 relative at 994 rpm) four of them fail (1908,
1467, 994, 1138); read as truncated to the rpm (0 <= offset < 1) all seven hold.  Both
readings are asserted.  (A +0.04 % scale offset in the rpm conversion, rounded, fits the
seven as well; they cannot tell the two apart.)  The loose "near 780 rpm" is checked to
3 %, the paper giving no digits for it.
"""
import numpy as np
import pytest

from flexmech_auto.physical import EXPERIMENT_EVENTS, paper_experiment_rig
from flexmech_auto.studies.experiment import compute_experiment, experiment_table

pytestmark = [pytest.mark.auto, pytest.mark.slow]

# The computation's own uncertainty of a speed: curves with NTST = 80, DSMAX and DS 0.002,
# EPSL = EPSU = 1e-10, EPSS = 1e-8 move these events by at most 1e-7 in V (2.3e-4 rpm);
# 0.01 rpm leaves a factor 40.
COMPUTATION_MARGIN_RPM = 0.01

# Measured computed - printed [rpm], keyed (crank [in], type, which end of a range).
MEASURED_OFFSET_RPM = {
    (0.125, "LP", ""): 0.708,
    (0.25, "LP", ""): 0.284,
    (0.25, "PD", "low end"): 0.058,
    (0.25, "PD", "high end"): 0.581,
    (0.5, "LP", ""): 0.754,
    (0.5, "PD", ""): 0.754,
    (1.0, "LP", ""): 0.105,
    (1.0, "PD", ""): 13.563,
}


@pytest.fixture(scope="module")
def experiment(auto_install, tmp_path_factory):
    return compute_experiment(tmp_path_factory.mktemp("experiment"), install=auto_install, progress=None, workers=2)


def _inside_unit_circle(multipliers) -> bool:
    """All non-trivial Floquet multipliers inside the unit circle: the one nearest 1 (the
    autonomous orbit's phase) and the oscillator's (~3.5e-6) left out."""
    z = np.asarray(multipliers, complex)
    z = np.delete(z, np.argmin(np.abs(z - 1.0)))
    return bool(np.all(np.abs(z[np.abs(z) > 1e-3]) < 1.0))


def _offsets(experiment):
    """{(crank, type, which): (event, computed rpm, computed - printed)}."""
    out = {}
    for case in experiment:
        for e, rpm, which in case.comparisons:
            paper = e.rpm_low if which in ("", "low end") else e.rpm_high
            out[(case.crank_length_in, e.type, which)] = (e, rpm, None if rpm is None else rpm - paper)
    return out


def test_experiment_compares_every_reported_speed(experiment):
    compared = {id(e) for case in experiment for e, _, _ in case.comparisons}
    assert compared == {id(e) for e in EXPERIMENT_EVENTS}
    assert set(_offsets(experiment)) == set(MEASURED_OFFSET_RPM)


@pytest.mark.parametrize("key", [k for k in MEASURED_OFFSET_RPM if k != (1.0, "PD", "")], ids=str)
def test_experiment_speed_truncates_to_the_papers_rpm(experiment, key):
    # Printed digits, read as truncated: printed <= computed < printed + 1 rpm (+ margin).
    event, rpm, offset = _offsets(experiment)[key]
    assert rpm is not None, f"no computed {event.type} for the {key[0]} in crank"
    assert not event.loose
    assert -COMPUTATION_MARGIN_RPM <= offset < event.printed_unit + COMPUTATION_MARGIN_RPM, \
        f"{event.source}: computed {rpm:.2f} rpm"


def test_experiment_speeds_sit_a_measured_fraction_of_an_rpm_above_the_paper(experiment):
    # The offsets themselves, as measured (module docstring), to the computation margin ...
    offsets = {k: v[2] for k, v in _offsets(experiment).items()}
    assert all(v is not None for v in offsets.values()), offsets
    for key, measured in MEASURED_OFFSET_RPM.items():
        assert abs(offsets[key] - measured) <= COMPUTATION_MARGIN_RPM, (key, offsets[key], measured)
    # ... all positive, and read as rounded (half a unit: 0.5 rpm, 0.5 / 994 relative at
    # 994 rpm) four of the seven printed speeds are out.
    printed = {k: v[0] for k, v in _offsets(experiment).items() if not v[0].loose}
    assert all(offsets[k] > 0 for k in printed)
    over = sorted(k for k in printed if abs(offsets[k]) > printed[k].rounding_tol)
    assert over == [(0.125, "LP", ""), (0.25, "PD", "high end"), (0.5, "LP", ""), (0.5, "PD", "")]


def test_experiment_1_in_crank_flip_is_near_780_rpm(experiment):
    # "before 780 rpm, where a period-doubling cascade is expected": loose by the paper's
    # own word, 3 % (EVENT_LOOSE_REL_TOL).  Computed: the first flip at 793.6 rpm, +1.7 %.
    event, rpm, offset = _offsets(experiment)[(1.0, "PD", "")]
    assert event.loose and rpm is not None
    assert abs(offset) / event.rpm_low <= event.rel_tol


def test_experiment_0125_in_crank_jump_is_the_first_and_only_instability(experiment):
    # "For the 0.125 in crank (R1 = 0.0109) the first and only analytical instability is a
    # jump at 1908 rpm" (sec. 4.1.2).  On the computed curve (0.1 <= V, up to 2300 rpm):
    # one piece, two folds and nothing else (no flip, torus or branch point anywhere);
    # every orbit below the first fold is stable (nothing comes before the jump), the
    # stretch between the folds is the unstable middle branch, and from the second fold
    # (the upper branch's turning point, 1201 rpm, met only on decreasing speed) the upper
    # branch is stable all the way to 2300 rpm (nothing comes after the jump either).
    case = next(c for c in experiment if c.crank_length_in == 0.125)
    curve = case.curve
    rig = paper_experiment_rig()
    assert curve.n_pieces == 1
    assert [e.type for e in curve.events] == ["LP", "LP"]
    jump, turn = curve.events
    (_, rpm, _), = [r for r in case.comparisons if r[0].type == "LP"]
    assert rpm == rig.rpm_from_V(jump.V) and jump.V > turn.V

    def last_before(e):          # the last point before the event (its own point if on the curve)
        return e.index if e.between else e.index - 1

    # Stability from each point's Floquet multipliers (all non-trivial ones inside the unit
    # circle), not from AUTO's sign of PT: AUTO calls the first point past the jump stable
    # while its multiplier is already 1.057.
    stable = np.array([_inside_unit_circle(m) for m in curve.multipliers])
    before = stable[: last_before(jump) + 1]
    middle = stable[jump.index + 1: last_before(turn) + 1]
    after = stable[turn.index + 1:]
    assert before.size and middle.size and after.size
    assert before.all() and not middle.any() and after.all()
    # the upper branch reaches the top of the computed range (2300 rpm)
    assert abs(rig.rpm_from_V(curve.V[-1]) - 2300.0) <= 0.01 and curve.V[-1] == curve.V.max()


def test_experiment_table_has_a_row_per_comparison(experiment):
    csv, md = experiment_table(experiment)
    assert len(csv.splitlines()) == 1 + 8 and "| 0.5 | 0.04348 | LP | 994 |" in md
