"""Four-bar with a flexible coupler (paper section 4.2, Figs. 8 and 10; mu1 = 0.01,
counter-clockwise crank, open assembly).  The paper gives figures and four statements,
no numbers (flexmech_auto.reference.FOUR_BAR_STATEMENTS): each is checked on the
computed curves; where one holds only in part, the test says where, by a rule.

The two statements about amplitudes are checked on a speed grid fixed in advance, every
0.05 from V = 0.2 to 1.3 (GRID), and on amplitudes from an independent evaluation: time
integration of the same compiled FUNC (tests/time_domain.py, with the package's DOP853 in
C, csrc/fm_integrate.c, at rtol 1e-10; the amplitudes from scipy's dense output of each
orbit found), a slow run-up of the crank speed that uses no AUTO output.  The run-up's orbit at each grid speed is first matched
with the AUTO curve (it is the curve's lowest stable orbit there, and agrees with the
curve's own points to the bounds derived at `_check_curve_against_run_up`).

Where it holds (on GRID, from the run-up):
  * "the larger crank induces a larger bending response" (Fig. 8): at all 17 grid speeds
    where both cranks have a stable period-1 orbit; R1 = 0.08 has none at V = 0.65
    (inside its period-doubling zone 0.6464-0.6502) and from 1.10 on (past its flip at
    1.0586).
  * "a response that amplifies with followers of larger length" (Fig. 10,
    R3 = 0.5 < 0.7 < 0.964286): at 9 of the 23 grid speeds only (0.70-0.80 and
    1.05-1.30).  The order is reversed at 7 (0.35, 0.45-0.55 around the 1:2
    superharmonic resonance, 0.85-0.95 on the main resonance's upper branch) and mixed at
    the other 7.
"""
import numpy as np
import pytest
from floquet_check import check_multipliers
from time_domain import TimeDomain, curvature_at_maximum, flip_only

from flexmech_auto.continuation.constants import PERIODIC_DEFAULTS
from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.reference import FOUR_BAR_FIG8, FOUR_BAR_FIG10

pytestmark = [pytest.mark.auto, pytest.mark.slow]

# The rule: every 0.05 from 0.2 to 1.3 (23 speeds), chosen before looking at any curve.
GRID = tuple(round(0.2 + 0.05 * k, 2) for k in range(23))

# Bounds of `_check_curve_against_run_up`.
# AUTO's AMPLITUDE is the largest |gamma| over the NTST * NCOL + 1 collocation mesh
# points (getp "MAX", AUTO-07p src/support.f90 RMXUPS), never between them: it falls short
# of the orbit's maximum by at most |gamma''(u*)| (d/2)^2 / 2 for a mesh spacing d at the
# maximum u*.  The mesh adapts (IAD = 3); its spacing next to the maximum measured on the
# labelled orbits of these curves (fort.8) is at most 1.7 times the uniform 2 pi / 160, so
# the bound takes d = 2 * 2 pi / (NTST * NCOL).  (Measured shortfall: at most half of it.)
MESH_SPACING = 2 * 2 * np.pi / (PERIODIC_DEFAULTS["NTST"] * PERIODIC_DEFAULTS["NCOL"])
# The other way, AUTO's amplitude may exceed the time-domain maximum by its collocation
# error (NTST = 40, NCOL = 4): measured at most 1.5e-5 relative (fig. 8, R1 = 0.04,
# V = 1.25); twice that.  The time-domain side is accurate to ~2e-8 (DOP853 at rtol 1e-10:
# every run-up amplitude within 1.6e-8 relative of rtol 1e-11's, measured; 20001 samples
# of the dense output).
COLLOCATION_TOL = 3e-5
# DOP853's relative tolerance of the run-ups (atol a hundredth of it: with a tenth, the
# amplitudes of the smallest orbits, O(0.002), move by up to 1.3e-7 relative)
RUN_UP_RTOL = 1e-10


@pytest.fixture(scope="module")
def fig8(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("fig8")
    return {R1: compute_curve("four_bar", {**FOUR_BAR_FIG8["fixed"], "R1": R1}, 0.1, 1.35, out / f"R1_{R1}",
                              install=auto_install, progress=None) for R1 in FOUR_BAR_FIG8["R1"]}


@pytest.fixture(scope="module")
def fig10(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("fig10")
    return {R3: compute_curve("four_bar", {**FOUR_BAR_FIG10["fixed"], "R3": R3}, 0.1, 1.35, out / f"R3_{R3}",
                              install=auto_install, progress=None) for R3 in FOUR_BAR_FIG10["R3"]}


def _run_up(values, auto_install, cache):
    # the C integrator: the same amplitudes as scipy's DOP853 through a Python callback
    # (measured on R1 = 0.08 at every grid speed: 4e-11 relative), some 30 times faster;
    # at rtol 1e-10 (RUN_UP_RTOL) and in substeps of 0.025: the same orbits as at rtol 1e-11
    # in substeps of 0.01 (amplitudes within 1.6e-8 relative on all five run-ups), for
    # some 30 % less CPU (the five run-ups 24 s against 33 s, load 2-3)
    td = TimeDomain("four_bar", values, auto_install, cache, integrator="c", rtol=RUN_UP_RTOL, atol=RUN_UP_RTOL / 100)
    return td, dict(zip(GRID, td.sweep_up(GRID, substep=0.025)))


@pytest.fixture(scope="module")
def fig8_run_up(auto_install, tmp_path_factory):
    """{R1: (TimeDomain, {V: Orbit})}: the time-domain run-up through GRID."""
    cache = tmp_path_factory.mktemp("fig8_td")
    return {R1: _run_up({**FOUR_BAR_FIG8["fixed"], "R1": R1}, auto_install, cache) for R1 in FOUR_BAR_FIG8["R1"]}


@pytest.fixture(scope="module")
def fig10_run_up(auto_install, tmp_path_factory):
    cache = tmp_path_factory.mktemp("fig10_td")
    return {R3: _run_up({**FOUR_BAR_FIG10["fixed"], "R3": R3}, auto_install, cache) for R3 in FOUR_BAR_FIG10["R3"]}


def _stable_stretches(curve, V):
    """[(interpolated amplitude, i)] of every stable stretch (points i, i + 1, one piece)
    of the curve that spans V, sorted by amplitude (as amplitudes_at, with the index).
    An AUTO event's own orbit ends a stable stretch: its multiplier sits on the circle,
    and its count may already say the other side."""
    on_event = {e.index for e in curve.events if not e.between}
    ok = lambda j: curve.stable[j] or j in on_event
    out = []
    for i in range(len(curve.V) - 1):
        if curve.piece[i] != curve.piece[i + 1] or not (ok(i) and ok(i + 1)) or not (curve.stable[i] or curve.stable[i + 1]):
            continue
        v0, v1 = curve.V[i], curve.V[i + 1]
        if v0 != v1 and min(v0, v1) <= V <= max(v0, v1):
            t = (V - v0) / (v1 - v0)
            out.append((curve.amplitude[i] + t * (curve.amplitude[i + 1] - curve.amplitude[i]), i))
    return sorted(out)


def _period_doubling_zones(curve):
    """(start, end) of each stretch between successive flips in V (the last open-ended)."""
    pds = sorted(e.V for e in curve.events_of("PD"))
    return [(pds[k], pds[k + 1] if k + 1 < len(pds) else np.inf) for k in range(0, len(pds), 2)]


def _check_curve_against_run_up(curve, td, orbits):
    """At each grid speed: where the run-up's orbit is stable, it lies on the curve's
    lowest stable stretch there, and at both ends of that stretch (continuation points,
    |dV| <= DSMAX = 0.01) the time-domain orbit of the same branch has the curve's
    amplitude a_AUTO:  -COLLOCATION_TOL a <= a_time - a_AUTO <= |gamma''| d^2 / 8 +
    COLLOCATION_TOL a  (d = MESH_SPACING).  Where the run-up's orbit lost stability
    through -1 only, V lies in one of the curve's period-doubling zones.
    Returns the problems (empty when all agree) and the largest shortfall / bound."""
    problems, worst = [], 0.0
    for V, orbit in orbits.items():
        if not orbit.stable:
            zones = _period_doubling_zones(curve)
            if not (flip_only(orbit.multipliers) and any(lo < V < hi for lo, hi in zones)):
                problems.append(f"V = {V}: run-up orbit unstable {orbit.multipliers}, curve's PD zones {zones}")
            continue
        stretches = _stable_stretches(curve, V)
        if not stretches:
            problems.append(f"V = {V}: run-up orbit stable (amplitude {orbit.amplitude:.6f}), curve has none")
            continue
        k = int(np.argmin([abs(a - orbit.amplitude) for a, _ in stretches]))
        if k != 0:
            problems.append(f"V = {V}: run-up amplitude {orbit.amplitude:.6f} is not the lowest stable one "
                            f"{[round(a, 6) for a, _ in stretches]}")
        i = stretches[k][1]
        for j in (i, i + 1):
            there = td.follow(orbit, float(curve.V[j]))
            if there is None:
                problems.append(f"V = {V}: lost the branch on the way to point {j} (V = {curve.V[j]})")
                continue
            shortfall = there.amplitude - curve.amplitude[j]
            bound = curvature_at_maximum(td, there) * MESH_SPACING ** 2 / 8
            slack = COLLOCATION_TOL * there.amplitude
            worst = max(worst, shortfall / bound)
            if not -slack <= shortfall <= bound + slack:
                problems.append(f"V = {V}, point {j} (V = {curve.V[j]:.6f}): time domain {there.amplitude:.8f}, "
                                f"AUTO {curve.amplitude[j]:.8f}, mesh bound {bound:.2e}")
    return problems, worst


def _jump_fold_is_softening(curve):
    """At the fold of largest V, is the stable orbit that arrives there the smaller one?
    Softening: the resonance peak leans to lower speeds, so on increasing speed the lower
    branch ends at this fold and the response jumps up.  (Hardening: the upper branch
    ends there and the response jumps down.)"""
    lp = max(curve.events_of("LP"), key=lambda e: e.V)
    i = lp.index
    sides = [j for j in (i - 3, i + 4) if 0 <= j < len(curve.V) and curve.piece[j] == curve.piece[i]]
    stable = [j for j in sides if curve.stable[j]]
    unstable = [j for j in sides if not curve.stable[j]]
    assert stable and unstable, "the fold has no stable and unstable neighbours"
    return curve.amplitude[stable[0]] < curve.amplitude[unstable[0]]


@pytest.mark.parametrize("fig, key", [("fig8", 0.04), ("fig8", 0.08), ("fig10", 0.5), ("fig10", 0.7), ("fig10", 0.964286)])
def test_four_bar_jumps_have_a_softening_character(fig, key, request):
    curve = request.getfixturevalue(fig)[key]
    assert _jump_fold_is_softening(curve)


def test_four_bar_r1_008_has_a_period_doubling_boundary(fig8):
    # Fig. 8/9: a period-doubling boundary.  It shows on the R1 = 0.08 curve (below the
    # amplitude limit 0.5); the R1 = 0.04 curve has none in 0.1 <= V <= 1.35.
    assert len(fig8[0.08].events_of("PD")) >= 1
    assert len(fig8[0.04].events_of("PD")) == 0


@pytest.mark.parametrize("fig, key", [("fig8", 0.04), ("fig8", 0.08), ("fig10", 0.5), ("fig10", 0.7), ("fig10", 0.964286)])
def test_four_bar_curve_matches_time_integration_at_every_grid_speed(fig, key, request):
    curve = request.getfixturevalue(fig)[key]
    td, orbits = request.getfixturevalue(fig + "_run_up")[key]
    problems, worst = _check_curve_against_run_up(curve, td, orbits)
    assert not problems, "\n".join(problems)
    # and the bound is not vacuous: the largest shortfall reaches a sizeable part of it
    # (measured 0.33-0.5 of it, i.e. 1.3-2.0 x |gamma''| h^2 / 8 for the uniform spacing h)
    assert worst > 0.1


def test_four_bar_larger_crank_gives_larger_coupler_response_at_every_grid_speed(fig8_run_up):
    # Fig. 8: at a given V the R1 = 0.08 coupler bends more than the R1 = 0.04 one.  Compared
    # on GRID wherever both run-ups are on a stable period-1 orbit: everywhere but inside
    # R1 = 0.08's period-doubling zone (V = 0.65) and past its flip at V = 1.0586.
    small, large = (fig8_run_up[R1][1] for R1 in FOUR_BAR_FIG8["R1"])
    compared = [V for V in GRID if small[V].stable and large[V].stable]
    assert compared == [V for V in GRID if V != 0.65 and V < 1.1]
    wrong = [(V, small[V].amplitude, large[V].amplitude) for V in compared
             if not large[V].amplitude > small[V].amplitude]
    assert not wrong


def test_four_bar_longer_follower_amplifies_response_at_only_9_of_23_grid_speeds(fig10_run_up):
    # Fig. 10: "a response that amplifies with followers of larger length", R3 = 0.5, 0.7,
    # 0.964286.  On GRID (every run-up orbit there is stable) the order holds at 9 speeds,
    # is reversed at 7 and mixed at 7: the statement holds on the lower branch just below the
    # main resonance's jump and above V = 1.05, and fails elsewhere.  Recorded, so that a
    # change of the model shows.
    runs = [fig10_run_up[R3][1] for R3 in FOUR_BAR_FIG10["R3"]]
    assert all(run[V].stable for run in runs for V in GRID)
    verdict = {}
    for V in GRID:
        a = [run[V].amplitude for run in runs]
        # each verdict is far from the evaluation's accuracy (~2e-8 relative): every
        # neighbouring pair differs by more than 1e-4 relative
        assert min(abs(a[1] - a[0]) / a[1], abs(a[2] - a[1]) / a[2]) > 1e-4, (V, a)
        verdict[V] = "holds" if a[0] < a[1] < a[2] else "reversed" if a[0] > a[1] > a[2] else "mixed"
    assert [V for V in GRID if verdict[V] == "holds"] == [0.7, 0.75, 0.8, 1.05, 1.1, 1.15, 1.2, 1.25, 1.3]
    assert [V for V in GRID if verdict[V] == "reversed"] == [0.35, 0.45, 0.5, 0.55, 0.85, 0.9, 0.95]
    assert [V for V in GRID if verdict[V] == "mixed"] == [0.2, 0.25, 0.3, 0.4, 0.6, 0.65, 1.0]


def test_four_bar_floquet_multipliers_match_scipy_monodromy(fig8, auto_install, tmp_path):
    assert check_multipliers("four_bar", fig8[0.04], auto_install, tmp_path) == 2


def test_four_bar_events_say_their_piece(fig8):
    # The R1 = 0.08 curve leaves amp <= 0.5 and comes back: several pieces, each event
    # tagged with its own, and every piece's points kept apart.
    curve = fig8[0.08]
    assert curve.n_pieces >= 2
    assert {e.piece for e in curve.events} <= set(range(curve.n_pieces))
    assert len({e.piece for e in curve.events}) >= 2


def test_four_bar_conventions_clockwise_equals_crossed_by_mirror_symmetry(fig8, auto_install, tmp_path):
    # Reflecting the linkage in the ground line turns a counter-clockwise crank on the
    # crossed branch into a clockwise crank on the open one: the two curves must agree
    # (to the continuation's accuracy, 1e-6), while both differ from the default
    # (counter-clockwise, open) at the 1e-3 level, as issue 6 warns.  The two are
    # computed over V = 0.4 - 1.0 (half the work of 0.1 - 1.35), which holds every event
    # of the default's curve on 0.1 - 1.35 and every one of the clockwise curve's there
    # (measured: the same four folds, V = 0.440182, 0.474986, 0.493478, 0.819899).
    values = {**FOUR_BAR_FIG8["fixed"], "R1": 0.04}
    cw = compute_curve("four_bar_cw", values, 0.4, 1.0, tmp_path / "cw", install=auto_install, progress=None)
    crossed = compute_curve("four_bar_crossed", values, 0.4, 1.0, tmp_path / "x", install=auto_install, progress=None)
    ccw = fig8[0.04]       # compute_curve("four_bar", values, 0.1, 1.35, ...), the fixture's own call
    assert all(0.4 < e.V < 1.0 for e in ccw.events) and [e.type for e in cw.events] == ["LP"] * 4
    assert [e.type for e in cw.events] == [e.type for e in crossed.events]
    np.testing.assert_allclose([e.V for e in cw.events], [e.V for e in crossed.events], rtol=1e-6)
    jump_ccw = max(e.V for e in ccw.events_of("LP"))
    jump_cw = max(e.V for e in cw.events_of("LP"))
    assert 1e-5 < abs(jump_cw - jump_ccw) / jump_ccw < 1e-2


def test_four_bar_r1_008_narrow_period_doubling_zone_is_resolved_as_a_pair(fig8):
    # Near V = 0.65 a complex pair of multipliers (|z| = 0.97) meets the real axis, one
    # multiplier passes -1 and comes back within two steps: AUTO locates one flip and the
    # orbits on both sides are stable.  The pipeline re-runs the stretch with smaller steps
    # and reports the zone's two ends (measured: 0.64636 and 0.65024).
    pds = [e.V for e in fig8[0.08].events_of("PD") if 0.6 < e.V < 0.7]
    assert len(pds) == 2 and pds[0] < pds[1] and pds[1] - pds[0] < 0.01
