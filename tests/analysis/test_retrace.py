"""Retraced orbits (analysis/retrace.py) on synthetic fort.8 orbits and runs (no AUTO):
an orbit of half the period traversed twice repeats after half its period, a genuine
doubled orbit does not, and a doubled branch's run is cut where its orbits begin to."""
import numpy as np
import pytest

from flexmech_auto.analysis.resonance import Event, ResonanceCurve
from flexmech_auto.analysis.retrace import (RETRACE_TOL, collocation_values, half_period_gap, retrace_cut,
                                            retraces)

NCOL = 4


def _mesh(ntst: int, seed: int = 0) -> np.ndarray:
    """A fort.8 mesh: NTST uneven intervals (as AUTO adapts them), NCOL equal parts each."""
    rng = np.random.default_rng(seed)
    ends = np.r_[0.0, np.cumsum(rng.uniform(0.5, 1.5, ntst))]
    ends /= ends[-1]
    inner = [ends[k] + (ends[k + 1] - ends[k]) * np.arange(NCOL) / NCOL for k in range(ntst)]
    return np.r_[np.concatenate(inner), 1.0]


def test_collocation_values_reproduce_a_polynomial_of_degree_ncol_on_each_interval():
    t = _mesh(7)
    u = np.c_[t ** 4 - 2 * t, 3 * t ** 3]
    s = np.linspace(0, 1, 101)
    assert np.max(np.abs(collocation_values(t, u, NCOL, s) - np.c_[s ** 4 - 2 * s, 3 * s ** 3])) < 1e-12


def test_collocation_values_refuse_a_mesh_that_is_not_ntst_times_ncol_plus_one():
    with pytest.raises(ValueError, match="NTST \\* NCOL \\+ 1"):
        collocation_values(np.linspace(0, 1, 10), np.zeros((10, 2)), NCOL, [0.5])


def test_an_orbit_of_half_the_period_traversed_twice_retraces_and_a_doubled_one_does_not():
    t = _mesh(160)
    # a period-4 orbit drawn over 8 turns (scaled time: two identical halves), on an
    # uneven mesh that is not symmetric about t = 1/2
    twice = np.c_[np.sin(2 * np.pi * 8 * t) + 0.3 * np.cos(2 * np.pi * 2 * t), np.cos(2 * np.pi * 8 * t),
                  np.sin(2 * np.pi * 8 * t)]
    # only the interpolation error of degree-4 pieces, 20 to a period of the fastest component
    assert half_period_gap(t, twice, NCOL) < RETRACE_TOL / 10 and retraces(t, twice, NCOL)
    # a period-8 orbit born from it: a subharmonic of relative size 1e-2 (the rig's
    # period-8 orbits one step from their flip: 1.8e-2) breaks the halves
    genuine = twice + np.c_[3e-2 * np.sin(2 * np.pi * t), np.zeros_like(t), np.zeros_like(t)]
    gap = half_period_gap(t, genuine, NCOL)
    assert gap == pytest.approx(6e-2 / np.ptp(genuine[:, 0]), rel=1e-3) and not retraces(t, genuine, NCOL)
    assert gap > 10 * RETRACE_TOL


def _run(n: int, labels=()) -> ResonanceCurve:
    V = np.linspace(0.3, 0.4, n)
    events = [Event(kind, float(V[i]), 0.1, np.array([1.0, 1.0], complex), i) for kind, i in labels]
    # one multiplier outside through -1 along the genuine stretch, inside after a +1 crossing
    mult = [np.array([1.0, -1.5 if i < 7 else 0.5, 0.2, 0.0], complex) for i in range(n)]
    return ResonanceCurve("toy", {}, V, np.full(n, 0.1), np.ones(n, bool), np.ones(n, int), np.arange(1, n + 1),
                          mult, events)


def test_a_run_is_cut_at_the_label_where_it_meets_the_retraced_orbit():
    run = _run(12, labels=[("PD", 2), ("BP", 6)])
    cut = retrace_cut(run, [(0, 0.05), (4, 0.02), (9, 1e-9), (11, 2e-5)])
    assert cut.keep == 6 and cut.V == pytest.approx(run.V[9]) and cut.genuine_gap == 0.02 and cut.stretch
    assert "repeat after half their period" in cut.reason


def test_a_run_that_only_meets_an_orbit_of_half_the_period_is_cut_there_not_retraced():
    # a bubble's far end: one saved orbit at the meeting, genuine ones after it again
    run = _run(12, labels=[("BP", 6)])
    cut = retrace_cut(run, [(0, 0.05), (4, 0.02), (6, 4e-4), (11, 0.04)])
    assert cut.keep == 6 and not cut.stretch and "meets an orbit of half the period" in cut.reason


def test_without_a_label_a_run_is_cut_at_the_crossing_and_else_after_its_last_genuine_orbit():
    # multipliers: -1.5 up to point 6, 0.5 from 7 (n_minus 1 -> 0 is no +1 crossing)
    run = _run(12)
    assert retrace_cut(run, [(0, 0.05), (4, 0.02), (9, 1e-9)]).keep == 5
    assert retrace_cut(run, [(0, 0.05), (9, 0.02)]) is None


def test_a_run_that_retraces_from_its_first_saved_orbit_keeps_nothing():
    assert retrace_cut(_run(12), [(4, 1e-10), (9, 1e-9)]).keep == 0
