"""Boundary bookkeeping on synthetic curves and loci (no AUTO)."""
import numpy as np

from flexmech_auto.analysis.boundaries import BoundaryPoint, Locus, distance_to_locus, label_events, unstable_zones
from flexmech_auto.analysis.resonance import Event, ResonanceCurve, combine_pieces


def _curve(V, stable, events=()):
    n = len(V)
    return ResonanceCurve("toy", {"R1": 0.1}, np.array(V, float), np.ones(n), np.array(stable, bool), np.ones(n, int),
                          np.arange(1, n + 1), [np.zeros(0, complex)] * n, list(events), {})


def _event(kind, V, index):
    return Event(kind, V, 0.0, np.zeros(0, complex), index)


def test_label_events_numbers_folds_and_flips_along_the_curve_like_the_paper_and_tori_on_their_own():
    curve = _curve([0.1, 0.2, 0.3, 0.4], [1, 1, 1, 1], [_event("LP", 0.2, 1), _event("TR", 0.25, 1), _event("PD", 0.3, 2),
                                                        _event("TR", 0.35, 2)])
    points = label_events(curve, "R1")
    assert [p.label for p in points] == ["J1", "T1", "P2", "T2"]
    assert {p.p for p in points} == {0.1}


def test_label_events_and_zones_sit_at_the_curves_value_of_the_maps_parameter():
    # a torus zone: unstable from the torus bifurcation at V = 0.2 to the one at 0.4
    from dataclasses import replace
    curve = _curve([0.1, 0.2, 0.3, 0.4], [1, 0, 0, 1], [_event("TR", 0.2, 1), _event("TR", 0.4, 3)])
    curve = replace(curve, parameters={"R1": 0.1, "S3": 3.0})
    assert [p.p for p in label_events(curve, "S3")] == [3.0, 3.0]
    (zone,) = unstable_zones(curve, "S3")
    assert zone.p == 3.0 and zone.kind == "torus" and (zone.V_low, zone.V_high) == (0.2, 0.4)
    assert zone.low.type == zone.high.type == "TR" and (zone.low.V, zone.high.V) == (0.2, 0.4)


def test_unstable_zones_stay_inside_their_piece():
    # piece 0 stable then unstable to its end; piece 1 starts far away, stable
    curve = combine_pieces([_curve([0.1, 0.2, 0.3], [1, 0, 0], [_event("PD", 0.15, 0)]), _curve([0.9, 1.0], [1, 1])])
    (zone,) = unstable_zones(curve, "R1")
    assert (zone.V_low, zone.V_high) == (0.1, 0.3) and zone.kind == "period doubling"


def test_distance_to_locus_is_relative_and_zero_on_the_polyline():
    locus = Locus(1, "LP", np.array([0.1, 0.2]), np.array([0.5, 0.6]), np.zeros(2), None)
    assert distance_to_locus(BoundaryPoint(0.15, 0.55, "LP", "J1", 0.0), locus) < 1e-12
    assert abs(distance_to_locus(BoundaryPoint(0.2, 0.66, "LP", "J1", 0.0), locus) - 0.06 / 0.66) < 1e-9


def test_a_flip_pair_located_between_two_stable_orbits_is_a_period_doubling_zone():
    # the four-bar R1 = 0.08 case: both flips of a narrow zone (0.6464-0.6502) lie between
    # two stable orbits of the sweep; the re-run located them and their counts
    from flexmech_auto.analysis.stability import Counts
    pd_out = Event("PD", 0.6464, 0.0, np.zeros(0, complex), 1, between=True,
                   counts_before=Counts(0, 0, 0), counts_after=Counts(0, 1, 0))
    pd_in = Event("PD", 0.6502, 0.0, np.zeros(0, complex), 1, between=True,
                  counts_before=Counts(0, 1, 0), counts_after=Counts(0, 0, 0))
    curve = _curve([0.60, 0.64, 0.66, 0.70], [1, 1, 1, 1], [pd_out, pd_in])
    (zone,) = unstable_zones(curve, "R1")
    assert (zone.V_low, zone.V_high, zone.kind) == (0.6464, 0.6502, "period doubling")
    from flexmech_auto.analysis.track import amplitudes_at
    assert len(amplitudes_at(curve, 0.65)) == 0 and len(amplitudes_at(curve, 0.645)) == 1
    assert len(amplitudes_at(curve, 0.65, stable_only=False)) == 1
