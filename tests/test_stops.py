"""Where a run meets its stops (continuation/run.py): `within_stops` cuts a run at its
first point past UZSTOP; `reached_stop` says a bridge re-run got to a stop, so that no
sweep goes on from its end (issue 19: a four_bar_2flex S3 = 1e3 follow-on run of 436 s
started after its bridge had passed the amplitude stop).  Synthetic runs, no AUTO."""
import numpy as np

from flexmech_auto.analysis.resonance import ResonanceCurve
from flexmech_auto.continuation.run import reached_stop, within_stops
from flexmech_auto.continuation.constants import AutoConstants

C = AutoConstants(NDIM=4, ICP=("V", "PERIOD"), unames={}, parnames={}, NPAR=16,
                  UZSTOP={"V": (0.1, 1.35), "max_gamma": (0.5,)})


def _run(V, amp):
    n = len(V)
    return ResonanceCurve("toy", {}, np.asarray(V, float), np.asarray(amp, float), np.ones(n, bool),
                          np.ones(n, int), np.arange(1, n + 1), [np.array([1.0 + 0j])] * n, [])


def test_a_bridge_that_runs_past_the_amplitude_stop_reached_it_and_is_cut_there():
    run = _run([0.50, 0.51, 0.52, 0.53], [0.40, 0.47, 0.53, 0.58])
    assert reached_stop(run, C)
    assert list(within_stops(run, C).V) == [0.50, 0.51]


def test_a_bridge_that_ends_at_a_speed_stop_reached_it():
    assert reached_stop(_run([1.30, 1.33, 1.35 + 5e-8], [0.1, 0.1, 0.1]), C)       # AUTO's located stop
    assert reached_stop(_run([0.14, 0.12, 0.1], [0.1, 0.1, 0.1]), C)                  # downward


def test_a_bridge_inside_its_stops_or_starting_at_one_did_not_reach_a_stop():
    assert not reached_stop(_run([0.50, 0.51, 0.52], [0.40, 0.45, 0.49]), C)
    # a bridge from the seed at V_min going up: its first point at the stop is where it began
    assert not reached_stop(_run([0.1, 0.11, 0.12], [0.01, 0.01, 0.01]), C)
