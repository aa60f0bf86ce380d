"""Zones followed along their loci, on synthetic loci (no AUTO): a jump zone closing at
its cusp, a band stopped where another locus enters it, a band bounded by the speed
range, and the crank lengths where further curves are needed."""
import numpy as np
import pytest

from flexmech_auto.analysis.boundaries import BoundaryPoint, Locus, Zone
from flexmech_auto.analysis.zones import breakpoints, follow_zones, uncovered

R1_RANGE = (0.01, 0.25)
V_RANGE = (0.2, 1.4)


def _cusp(number=1):
    """A fold locus with a cusp at R1 = 0.07, V = 0.48: two branches V = 0.48 -+ sqrt(R1 - 0.07)."""
    r = np.linspace(0.25, 0.07, 60)
    lower = 0.48 - 0.5 * np.sqrt(r - 0.07)
    upper = 0.48 + 0.5 * np.sqrt(r[::-1] - 0.07)
    R1 = np.concatenate([r, r[::-1][1:]])
    V = np.concatenate([lower, upper[1:]])
    return Locus(number, "LP", R1, V, np.zeros(len(R1)), None)


def _line(number, kind, r, v):
    return Locus(number, kind, np.asarray(r, float), np.asarray(v, float), np.zeros(len(r)), None)


def _zone(R1, lo, hi, kind, lo_type="LP", hi_type="LP"):
    low = BoundaryPoint(R1, lo, lo_type, lo_type, 0.0) if lo_type else None
    high = BoundaryPoint(R1, hi, hi_type, hi_type, 0.0) if hi_type else None
    return Zone(R1, lo, hi, kind, low, high)


def test_jump_zone_between_the_two_branches_of_a_fold_locus_closes_at_its_cusp():
    locus = _cusp()
    r0 = 0.16
    zone = _zone(r0, 0.48 - 0.5 * np.sqrt(r0 - 0.07), 0.48 + 0.5 * np.sqrt(r0 - 0.07), "jump")
    (band,) = follow_zones([zone], [locus], R1_RANGE, V_RANGE)
    assert band.kind == "jump"
    assert band.p[0] == pytest.approx(0.07, abs=1e-9) and band.p[-1] == pytest.approx(0.25, abs=1e-9)
    # the band's edges are the locus's branches at every crank length it spans
    k = np.searchsorted(band.p, 0.2)
    assert band.V_low[k] == pytest.approx(0.48 - 0.5 * np.sqrt(band.p[k] - 0.07), abs=2e-3)
    assert band.V_high[k] == pytest.approx(0.48 + 0.5 * np.sqrt(band.p[k] - 0.07), abs=2e-3)
    assert band.V_high[0] - band.V_low[0] < 1e-6           # closed at the cusp


def test_a_band_stops_where_another_locus_enters_it_and_a_second_curve_takes_over():
    # period-doubling zone between two vertical PD loci at V = 0.6 and 0.9; a fold locus
    # crosses into it at R1 = 0.15 (V = 0.75): the band from R1 = 0.1 ends there, and the
    # interval above holds no curve, so one is asked for
    a = _line(1, "PD", [0.01, 0.25], [0.6, 0.6])
    b = _line(2, "PD", [0.01, 0.25], [0.9, 0.9])
    c = _line(3, "LP", [0.15, 0.25], [0.75, 0.75])       # ends inside the range: a breakpoint
    zone = _zone(0.1, 0.6, 0.9, "period doubling", "PD", "PD")
    (band,) = follow_zones([zone], [a, b, c], R1_RANGE, V_RANGE)
    assert band.p[0] == pytest.approx(0.01) and band.p[-1] == pytest.approx(0.15, abs=1e-8)
    assert list(breakpoints([a, b, c], R1_RANGE)) == pytest.approx([0.15])
    assert uncovered([a, b, c], [0.1], R1_RANGE, 0.0024) == pytest.approx([0.2])
    assert uncovered([a, b, c], [0.1, 0.2], R1_RANGE, 0.0024) == []


def test_a_zone_running_to_the_top_of_the_speed_range_follows_its_flip_locus_and_v_max():
    pd = _line(1, "PD", [0.02, 0.25], [1.3, 0.5])
    r0 = 0.1
    v0 = 1.3 + (r0 - 0.02) / 0.23 * (0.5 - 1.3)
    zone = _zone(r0, v0, V_RANGE[1], "period doubling", "PD", None)
    (band,) = follow_zones([zone], [pd], R1_RANGE, V_RANGE)
    assert band.p[0] == pytest.approx(0.02) and band.p[-1] == pytest.approx(0.25)
    assert np.all(band.V_high == V_RANGE[1])
    assert band.V_low[-1] == pytest.approx(0.5)


def test_a_zone_ending_where_the_curve_ends_short_of_the_range_keeps_a_strip():
    # the unstable stretch ends at the amplitude stop (no event, not V_min or V_max)
    zone = _zone(0.22, 0.31, 0.35, "jump", None, "LP")
    locus = _line(1, "LP", [0.1, 0.25], [0.3, 0.36])
    (band,) = follow_zones([zone], [locus], R1_RANGE, V_RANGE)
    assert band.bounds == (None, None) and np.ptp(band.p) < 0.01
    assert (band.V_low[0], band.V_high[0]) == (0.31, 0.35)


def test_two_curves_of_one_band_give_it_once():
    locus = _cusp()
    zones = [_zone(r, 0.48 - 0.5 * np.sqrt(r - 0.07), 0.48 + 0.5 * np.sqrt(r - 0.07), "jump") for r in (0.1, 0.2)]
    assert len(follow_zones(zones, [locus], R1_RANGE, V_RANGE)) == 1


def test_breakpoints_are_where_loci_cross_turn_or_end_inside_the_range():
    cusp = _cusp()                                         # turns at 0.07
    cross = _line(2, "PD", [0.01, 0.25], [0.2, 0.8])       # crosses both branches of the cusp
    points = breakpoints([cusp, cross], R1_RANGE)
    assert np.any(np.abs(points - 0.07) < 1e-9)
    # the line V = 0.2 + 2.5 (R1 - 0.01) meets V = 0.48 - 0.5 sqrt(R1 - 0.07) once above the cusp
    hits = [r for r in points if abs(r - 0.07) > 1e-9]
    for r in hits:
        v = 0.2 + 2.5 * (r - 0.01)
        assert min(abs(v - (0.48 - 0.5 * np.sqrt(r - 0.07))), abs(v - (0.48 + 0.5 * np.sqrt(r - 0.07)))) < 2e-3
    assert len(hits) == 2
