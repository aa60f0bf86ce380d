"""Resonance-curve bookkeeping on small synthetic curves (no AUTO): joining a backward and
a forward run, pieces, amplitudes at a speed."""
import numpy as np

from flexmech_auto.analysis.resonance import Event, ResonanceCurve, combine_pieces, join_runs
from flexmech_auto.analysis.track import amplitudes_at


def _curve(V, amp, stable, events=(), piece=None):
    n = len(V)
    return ResonanceCurve("toy", {"R1": 0.1}, np.array(V, float), np.array(amp, float), np.array(stable, bool),
                          np.ones(n, int), np.arange(1, n + 1), [np.zeros(0, complex)] * n, list(events), {},
                          None if piece is None else np.array(piece))


def _event(kind, V, index, between=False):
    return Event(kind, V, 0.0, np.zeros(0, complex), index, "run", 0, 0, between)


def test_join_runs_reverses_the_backward_run_and_keeps_the_seed_once():
    # seed at V = 0.5; backward run 0.5 -> 0.3 with an AUTO fold at its point 1 (V = 0.4),
    # forward run 0.5 -> 0.7 with a re-located flip between its points 1 and 2.
    back = _curve([0.5, 0.4, 0.3], [1, 2, 3], [1, 1, 0], [_event("LP", 0.4, 1)])
    fwd = _curve([0.5, 0.6, 0.7], [1, 0.5, 0.4], [1, 1, 0], [_event("PD", 0.65, 1, between=True)])
    piece = join_runs([(back, True), (fwd, False)])
    np.testing.assert_allclose(piece.V, [0.3, 0.4, 0.5, 0.6, 0.7])
    lp, pd = piece.events
    assert piece.V[lp.index] == 0.4                     # an AUTO event keeps its own point
    assert piece.V[pd.index] == 0.6 and pd.between      # a re-located one stays between 0.6 and 0.7


def test_join_runs_moves_an_event_on_the_dropped_seed_copy_to_the_kept_seed():
    back = _curve([0.5, 0.4], [1, 2], [1, 1])
    fwd = _curve([0.5, 0.6], [1, 0.5], [1, 0], [_event("PD", 0.55, 0, between=True)])
    piece = join_runs([(back, True), (fwd, False)])
    (pd,) = piece.events
    assert piece.V[pd.index] == 0.5


def test_join_runs_reversed_between_event_sits_between_the_same_two_orbits():
    back = _curve([0.5, 0.4, 0.3], [1, 2, 3], [1, 1, 0], [_event("PD", 0.35, 1, between=True)])
    piece = join_runs([(back, True)])
    (pd,) = piece.events
    assert (piece.V[pd.index], piece.V[pd.index + 1]) == (0.3, 0.4)


def test_amplitudes_at_counts_a_point_exactly_at_V_once_and_reaches_the_curves_ends():
    # a fold: 0.1 -> 0.3 -> 0.2 (V maximum at 0.3), stable everywhere
    curve = _curve([0.1, 0.3, 0.2], [1.0, 2.0, 3.0], [1, 1, 1])
    np.testing.assert_allclose(amplitudes_at(curve, 0.3), [2.0])
    np.testing.assert_allclose(amplitudes_at(curve, 0.2), [1.5, 3.0])
    np.testing.assert_allclose(amplitudes_at(curve, 0.1), [1.0])


def test_passes_through_measures_in_the_given_scales():
    curve = _curve([0.1, 0.5, 0.9], [0.0, 0.1, 0.2], [1, 1, 1])
    assert curve.passes_through(0.3, 0.05, V_scale=1.0, amp_scale=0.5)
    assert not curve.passes_through(0.3, 0.2, V_scale=1.0, amp_scale=0.5)
