"""Event bookkeeping on synthetic runs (no AUTO): multipliers counted by side of the unit
circle, crossings, AUTO labels confirmed or rejected, stepped-over changes left pending."""
import numpy as np
import pytest

from flexmech_auto.analysis import stability
from flexmech_auto.analysis.events import account_run, fold_overshoot, merge_events
from flexmech_auto.analysis.resonance import Event, ResonanceCurve
from flexmech_auto.analysis.stability import Counts, count, crossings

OSC = 3.5e-6        # the forcing oscillator's radial multiplier, exp(-4 pi)


def _mults(*z):
    """An orbit's multipliers as AUTO writes them: the trivial 1 first, the oscillator's last."""
    return np.array([1.0, *z, OSC], complex)


def _run(V, amp, mults, labels=()):
    n = len(V)
    stable = [count(m).unstable == 0 for m in mults]
    events = [Event(kind, V[i], amp[i], mults[i], i, "sweep", 0, 10 + i) for kind, i in labels]
    return ResonanceCurve("toy", {"R1": 0.1}, np.array(V, float), np.array(amp, float), np.array(stable),
                          np.ones(n, int), np.arange(1, n + 1), list(mults), events)


def test_counts_leave_out_the_trivial_and_the_oscillator_multiplier():
    assert count(_mults(0.8 + 0.1j, 0.8 - 0.1j)) == Counts(0, 0, 0)
    assert count(_mults(2.0, 0.3)) == Counts(1, 0, 0)
    assert count(_mults(-3.2, -0.2)) == Counts(0, 1, 0)
    assert count(_mults(1.1 + 0.5j, 1.1 - 0.5j)) == Counts(0, 0, 1)
    # a multiplier at +1 within AUTO's tolerance (1 + 1e-5) is on the circle, not outside
    assert count(_mults(1.0 + 5e-6, 0.5)) == Counts(0, 0, 0)


def test_crossings_one_per_unit_change_and_none_for_a_collision_outside():
    assert crossings(Counts(0, 0, 0), Counts(0, 1, 0)) == [("PD", 1)]
    assert crossings(Counts(1, 1, 0), Counts(0, 0, 0)) == [("LP", -1), ("PD", -1)]
    assert crossings(Counts(0, 0, 0), Counts(0, 0, 1)) == [("TR", 1)]
    # a complex pair outside meeting on the real axis (two reals > 1): no crossing
    assert crossings(Counts(0, 0, 1), Counts(2, 0, 0)) == []
    assert crossings(Counts(0, 2, 0), Counts(0, 0, 1)) == []


def test_slider_crank_flip_then_fold_in_one_step_leaves_both_pending():
    # the issue's case (M = 5, mu1 = 0.05, R1 = 0.1, V = 0.61-0.62): a multiplier at -3.2
    # comes back through -1 and a real one leaves through +1 between two points, and AUTO's
    # "LP" there has its critical multiplier at 0.264
    V = [0.600, 0.610, 0.6181, 0.6179, 0.613]
    amp = [0.030, 0.0349, 0.0379, 0.0401, 0.0447]
    m = [_mults(-3.5, -0.2), _mults(-3.17, -0.23), _mults(0.40 + 0.77j, 0.40 - 0.77j), _mults(0.264, 2.84),
         _mults(0.11, 6.8)]
    acc = account_run(_run(V, amp, m, labels=[("LP", 3)]))
    assert acc.events == []
    (rej,) = acc.rejected
    assert "0.264" in rej.reason and "tolerance" in rej.reason
    kinds = sorted((c.kind, c.lo) for c in acc.pending)
    assert kinds == [("LP", 2), ("PD", 1)]


def test_a_fold_label_at_the_turning_point_is_confirmed_with_its_counts():
    V = [0.70, 0.75, 0.80, 0.78, 0.74]
    amp = [0.1, 0.15, 0.2, 0.25, 0.3]
    m = [_mults(0.8, 0.7), _mults(0.95, 0.7), _mults(1.0 + 2e-6, 0.7), _mults(1.2, 0.7), _mults(1.5, 0.7)]
    acc = account_run(_run(V, amp, m, labels=[("LP", 2)]))
    (e,) = acc.events
    assert (e.counts_before, e.counts_after) == (Counts(0, 0, 0), Counts(1, 0, 0))
    assert e.check_distance < 1e-5 and acc.pending == [] and acc.rejected == []


def test_a_fold_label_short_of_the_turning_point_is_rejected_and_its_change_pending():
    V = [0.70, 0.75, 0.80, 0.81, 0.74]          # the turn is past the label at 0.80
    amp = [0.1, 0.15, 0.2, 0.25, 0.3]
    m = [_mults(0.8, 0.7), _mults(0.95, 0.7), _mults(0.999, 0.7), _mults(1.2, 0.7), _mults(1.5, 0.7)]
    run = _run(V, amp, m, labels=[("LP", 2)])
    assert fold_overshoot(run, 2) == pytest.approx(0.01 / 0.80)
    acc = account_run(run)
    assert acc.events == [] and "turning point" in acc.rejected[0].reason
    assert [(c.kind, c.lo) for c in acc.pending] == [("LP", 2)]


def test_a_flip_label_on_target_without_a_count_change_is_a_pending_pair():
    # a narrow period-doubling zone stepped over: stable, a PD label at -0.998, stable
    V = [0.60, 0.62, 0.64]
    m = [_mults(-0.9, 0.2), _mults(-0.998, 0.2), _mults(-0.9, 0.2)]
    acc = account_run(_run(V, [0.1, 0.1, 0.1], m, labels=[("PD", 1)]))
    (pair,) = acc.pending
    assert pair.kind == "pair" and (pair.lo, pair.hi) == (0, 2) and acc.events == []


def test_a_fold_label_with_a_complex_multiplier_where_the_run_turns_back_is_a_reversal():
    # the four-bar fault: the continuation reverses at an "LP" whose multiplier is
    # 0.94 +- 0.04i; the points after it retrace the ones before
    V = [0.50, 0.52, 0.54, 0.56, 0.54, 0.52, 0.50]
    amp = [0.10, 0.11, 0.12, 0.13, 0.12, 0.11, 0.10]
    z = _mults(0.94 + 0.04j, 0.94 - 0.04j)
    acc = account_run(_run(V, amp, [z] * 7, labels=[("LP", 3)]))
    assert acc.reversal == 3 and acc.events == [] and "from +1" in acc.rejected[0].reason


def test_the_same_fold_met_by_a_sweep_and_a_rerun_is_kept_once():
    a = Event("LP", 0.8034051, 0.21, np.zeros(0, complex), 5, "sweep")
    b = Event("LP", 0.8034081, 0.2101, np.zeros(0, complex), 5, "sweep.r1", between=True)
    c = Event("PD", 0.8034052, 0.2101, np.zeros(0, complex), 5, "sweep.r1", between=True)
    assert merge_events([a, b, c]) == [a, c]


def test_label_tolerance_separates_the_issues_false_labels_from_located_ones():
    # located events of AUTO lie within 1e-4 of the circle point; the issue's false labels
    # are 0.14 (complex 0.94 +- 0.30i ... 0.86) to 0.74 (0.264) away
    for z in (0.264, 0.86, 1.14, 0.94 + 0.30j, 0.94 + 0.04j):
        assert stability.distance("LP", z) > stability.LABEL_TOL
    assert stability.distance("PD", -1.00007) < stability.LABEL_TOL


def test_a_curve_with_its_events_rejected_labels_and_unresolved_changes_survives_disk(tmp_path):
    # write_curve_outputs then load_curve: points, multipliers (hence counts), the events
    # with their counts either side, the rejected labels and the unresolved brackets
    from flexmech_auto.analysis.resonance import RejectedLabel, Unresolved
    from flexmech_auto.continuation.store import load_curve, write_curve_outputs
    V = [0.70, 0.75, 0.80, 0.78, 0.74]
    m = [_mults(0.8, 0.7), _mults(0.95, 0.7), _mults(1.0 + 2e-6, 0.7), _mults(1.2, 0.7), _mults(1.5, 0.7)]
    run = _run(V, [0.1, 0.15, 0.2, 0.25, 0.3], m, labels=[("LP", 2)])
    acc = account_run(run)
    rejected = [RejectedLabel("PD", 0.77, 0.22, "sweep", 12, "critical multiplier 0.5 is 1.5 from -1", -0.5 + 0j)]
    unresolved = [Unresolved("PD", (0.78, 0.74), (0.25, 0.3), Counts(1, 0, 0), Counts(1, 1, 0), "sweep.r1", "why")]
    curve = run.with_events(acc.events, rejected, unresolved)
    write_curve_outputs(curve, tmp_path, request={"x": 1})
    back = load_curve(tmp_path)
    np.testing.assert_array_equal(back.V, curve.V)
    assert back.counts == curve.counts and list(back.stable) == list(curve.stable)
    assert [(e.type, e.V, e.counts_before, e.counts_after) for e in back.events] == \
        [(e.type, e.V, e.counts_before, e.counts_after) for e in curve.events]
    assert back.rejected == rejected and back.unresolved == unresolved
    header = (tmp_path / "curve.csv").read_text().splitlines()[0]
    assert header == "V,amplitude,stable,n_plus,n_minus,n_complex,branch,point,piece"
