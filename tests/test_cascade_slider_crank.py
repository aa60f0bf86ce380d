"""Period-doubling cascades (flexmech_auto/cascade.py) checked independently, on a cheap
slider-crank: M = 2, mu1 = 0.085, R1 = 0.04, V from 0.1 to 1.35 (paper Fig. 4's lowest
R1), levels = 3.

What the cascade finds there (measured with AUTO 0.9.3; the first test pins it): the
period-1 curve (branch 0) with folds at V = 0.803405 and 0.525209 and one flip at V =
1.071391; the period-2 branch (1) born there, with flips at V = 1.146947 (it loses
stability) and 1.184604 (regains it) and a fold at 1.201075; and the period-4 branch (2)
born at 1.146947: a short stable bubble that comes back to branch 1 at its other flip,
1.184604 (a link, not a branch of its own).

The issue's checks, each against something the cascade did not compute itself:

* twice the period: AUTO's PERIOD on every point of a branch of period 2p is twice the
  parent's at the flip (the drive fixes it: 2 pi per crank turn), and scipy's
  integration from AUTO's orbit at every point of the branch closes after 2p crank
  turns but not after p (`replay`: the branch's run again, a label at every step);
* the multipliers of the period-2 orbits, from next to the branch's birth along the
  whole branch, equal the eigenvalues of scipy's monodromy matrix over two crank turns
  (1e-4, relative to max(1, |z|)): at the cascade's labelled orbits, and at every step
  of the branch's run again with full Newton (`full_newton`); the period-4 bubble's over
  four turns;
* every flip of the period-2^k branches (k >= 1) is one: its critical multiplier at -1,
  its counts changing by one crossing of -1, scipy's monodromy over 2^k turns at the
  event orbit at -1, and at AUTO's orbits one step either side one multiplier inside,
  then outside (the side steps of tests/floquet_sides.py);
* the period-4 bubble computed again from its other end (`doubled_branch` at branch 1's
  flip 1.184604) is the same bubble: in (V, amplitude) as `passes_through` measures it,
  in its events, and -- since the bubble's amplitude differs from its parent's by less
  than that tolerance -- in its orbits' Poincare points at one speed;
* and `feigenbaum_sequences` on synthetic branches (no AUTO).

Two checks found faults in flexmech_auto/cascade.py, since fixed there:

* the multipliers the cascade kept for its doubled branches: AUTO's, written where a
  step's Newton needed more than NWTN = 3 iterations, were those of the Jacobian of the
  3rd iteration (the chord iterations after it do not refactor it): up to 2.6e-2 off on
  the bubble, 1.9e-4 at one point of branch 1; the branches now run with NWTN = ITNW;
* the bubble from its other end kept, as its last point, the first point past its
  return: branch 1's period-2 orbit run twice (V = 1.1446479, below the flip 1.146947
  where the bubble ends); a branch is now cut at the start of the step that passes the
  flip.

Multipliers, normalised the same way in every comparison: AUTO's fort.9 holds NDIM = 4
of them for the extended system (gamma, gamma', and the drive's oscillator x_s, y_c):
FLOWKM's first one is the trivial 1 (src/periodic.f90: "The algorithm in FLOWKM causes
the first multiplier to be closest to z=1"), and the oscillator's radial one is
exp(-2 T), 1.2e-11 for T = 4 pi; the other two are compared, nearest first, with the two
eigenvalues of scipy's 2 x 2 monodromy of (gamma, gamma') over the orbit's 2^k turns
(the crank angle u as time, the oscillator held on its circle: that reduced system is
periodic in u and has no trivial multiplier; tests/floquet_sides.py), the difference
over max(1, |z|) of scipy's largest (`relative_difference`).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from floquet_sides import MARGIN, RTOL, ATOL, SIDE_NTST, _step, clearance, count_reduced, ladder, library
from scipy.integrate import solve_ivp

from flexmech_auto.analysis import stability
from flexmech_auto.analysis.geometry import polyline_distance
from flexmech_auto.analysis.resonance import Event, ResonanceCurve
from flexmech_auto.analysis.stability import LABEL_TOL, Counts
from flexmech_auto.maps.cascade import (FEIGENBAUM_DELTA, RETURN_TOL, Branch, compute_cascade, doubled_branch,
                                   feigenbaum_sequences)
from flexmech_auto.fortfiles import read_constants, read_fort7, read_fort8, read_fort9, write_constants
from flexmech_auto.native import NativeFunc
from flexmech_auto.continuation.curve import DEFAULT_AMP_MAX
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.runner import run_auto

VALUES = {"M": 2.0, "mu1": 0.085, "R1": 0.04}
V_MIN, V_MAX = 0.1, 1.35
AMP_MAX = DEFAULT_AMP_MAX               # compute_cascade's default, 0.5
V_SCALE, AMP_SCALE = V_MAX - V_MIN, AMP_MAX     # as the cascade measures distances
TWO_PI = 2.0 * math.pi

# AUTO's multipliers against scipy's: the 1e-4.
MULTIPLIER_TOL = 1e-4
# AUTO prints PERIOD and PAR(11) with 11 significant digits (b.: ES, s.: ES19.10): the
# issue's 1e-9, relative.
PERIOD_RTOL = 1e-9
# A collocation orbit (NTST 40 per turn, NCOL 4) follows scipy's integration of the same
# FUNC from its t = 0 state to 2.5e-7 over the whole orbit, and closes after its 2p
# turns to 1.6e-7 (measured, every point of branches 1 and 2; the worst at the amplitude
# stop, |z| = 6.6); after p turns it misses by 9.5e-3 or more (branch 2's last point, next
# to its return) and 1.9e-2 on branch 1.  Closed: within CLOSED; not closed: beyond OPEN.
CLOSED, OPEN = 1e-6, 1e-3
# The same event from both ends: type and V (the events family's V_TOL, and the issue's).
EVENT_V_TOL = 1e-4
# Both ends: points within this of the other branch (V over V_MAX - V_MIN, amplitude
# over amp_max: `ResonanceCurve.passes_through`'s default measure and tolerance).
SAME_BRANCH_TOL = 2e-3
# An orbit of a re-run of a branch lies on the cascade's polyline of it within this (V
# over V_MAX - V_MIN, amplitude over amp_max): the chord of steps of 0.01 in V (measured).
ON_BRANCH_TOL = 2e-4
# Poincare points of the same orbit computed along two continuations: AUTO's orbits are
# good to 2.5e-7 (above), measured 1.4e-7 apart; the bubble's points two turns apart
# differ by >= 9.5e-3 (above), so its parent's orbit would be far outside.
POINCARE_TOL = 1e-5
# A flip's multiplier at AUTO's event orbit, from scipy: within this of -1 (the issue's).
EVENT_ORBIT_TOL = 1e-3
# The pinned events: V within EVENT_V_TOL of the values measured when this file was written.
PERIOD_1_EVENTS = [("LP", 0.803405), ("LP", 0.525209), ("PD", 1.071391)]
PERIOD_2_EVENTS = [("PD", 1.146947), ("PD", 1.184604), ("LP", 1.201075)]


def auto_test(f):
    """Needs AUTO, and takes seconds (the whole file: 25 s on 2 cores, most of it scipy)."""
    return pytest.mark.auto(pytest.mark.slow(f))


# -- fixtures -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("cascade_slider_crank")


@pytest.fixture(scope="module")
def cascade(auto_install, work):
    return compute_cascade("slider_crank", VALUES, V_MIN, V_MAX, work / "cascade", levels=3, install=auto_install,
                           progress=None)


@pytest.fixture(scope="module")
def model(auto_install):
    return prepare_model("slider_crank", auto_install)


@pytest.fixture(scope="module")
def func(model, auto_install, work) -> NativeFunc:
    """The model's FUNC (the same C AUTO links) as a shared library, through ctypes."""
    return NativeFunc(library("slider_crank", work / "lib", auto_install), model.layout.ndim, model.layout.npar)


def _only(cascade, period: int) -> Branch:
    found = [b for b in cascade.branches if b.period == period]
    assert len(found) == 1, f"{len(found)} branches of period {period}: {[b.number for b in cascade.branches]}"
    return found[0]


@pytest.fixture(scope="module")
def other_end(cascade, model, work):
    """The period-4 bubble again, from branch 1's flip where the cascade found it returns."""
    b1, b2 = _only(cascade, 2), _only(cascade, 4)
    far = [e for e in b1.curve.events_of("PD") if e is not b2.origin]
    assert len(far) == 1, [e.V for e in b1.curve.events_of("PD")]
    params = model.parameters.validate(dict(VALUES))
    branch, _, _ = doubled_branch(model, params, parent=b1, flip=far[0], number=99, where=work / "other_end",
                               V_min=V_MIN, V_max=V_MAX, amp_max=AMP_MAX, say=lambda m: None)
    assert branch is not None, "doubled_branch could not switch at the flip"
    return branch


def _doubled(cascade) -> list[Branch]:
    return [b for b in cascade.branches if b.parent is not None]


def _parent(cascade, branch: Branch) -> Branch:
    return next(b for b in cascade.branches if b.number == branch.parent)


def _rerun(model, parent: Branch, branch: Branch, run: str, where: Path, **changes):
    """The branch's run `run` (``switch.fw``: AUTO's switch at the parent's flip) again,
    from the same restart file with its own constants file, changed by `changes`:
    [(solution, AUTO's multipliers)] of its labelled orbits."""
    c = read_constants(branch.out / "raw" / f"c.in.{run}")
    assert c["IRS"] == branch.origin.label and c["ISW"] == -1
    c = c.replace(**changes)
    where.mkdir(parents=True, exist_ok=True)
    r = run_auto(model.executable, write_constants(c, where / f"c.in.{run}"), where, run,
                 restart=Path(parent.curve.raw[f"s.{branch.origin.source}"]))
    d = read_fort9(r.d)
    return [(s, np.asarray(d.by_label(s.label).multipliers, complex)) for s in read_fort8(r.s)]


def _replay(model, func, parent: Branch, b: Branch, where: Path) -> list[dict]:
    """Every point of branch `b` with its orbit: the branch's runs again with the same
    constants but a label at every step (NPR = 1; nothing else changes, so AUTO takes the
    same steps: each point of the curve is found again, V and amplitude to 1e-9, with
    the same multipliers), and scipy's monodromy over the branch's turns:
    [dict(V, stored, counts, scipy, closed, split)], `closed` how far the orbit misses
    its start after its turns, `split` after half of them."""
    n = model.layout.ndim - 2
    runs = sorted(k[2:] for k in b.curve.raw if k.startswith("b."))
    assert set(runs) <= {"switch.fw", "switch.bw"}, runs          # no re-runs on this case
    solutions = []
    for run in runs:
        solutions += _rerun(model, parent, b, run, where, NPR=1, NMX=int(max(b.curve.point)) + 1)
    points = []
    for k in range(len(b.curve.V)):
        match = [(s, m) for s, m in solutions if abs(s.par[slot(model, "V")] - b.curve.V[k]) <= 1e-9
                 and abs(s.par[slot(model, model.layout.amplitude_name)] - b.curve.amplitude[k]) <= 1e-9]
        assert match, f"branch {b.number}: point {k} (V = {b.curve.V[k]}) not found again"
        s, m = match[0]
        stored = np.asarray(b.curve.multipliers[k], complex)
        # the same run: the same numbers, to the 1e-6 that full Newton's last iterations
        # still move them between a run that labels every step and one that does not
        assert np.allclose(m, stored, rtol=0, atol=1e-6), (b.number, k, m, stored)
        M, strobe = orbit_monodromy(func, s, n, b.period)
        points.append(dict(V=float(b.curve.V[k]), stored=stored, counts=b.curve.counts[k],
                           scipy=np.linalg.eigvals(M), closed=float(np.max(np.abs(strobe[-1] - strobe[0]))),
                           split=float(np.max(np.abs(strobe[b.period // 2] - strobe[0])))))
    return points


@pytest.fixture(scope="module")
def replay(cascade, model, func, work):
    """`_replay` of every doubled branch of the cascade: {branch number: points}."""
    return {b.number: _replay(model, func, _parent(cascade, b), b, work / "replay" / str(b.number))
            for b in _doubled(cascade)}


@pytest.fixture(scope="module")
def other_end_replay(cascade, other_end, model, func, work):
    return _replay(model, func, _only(cascade, 2), other_end, work / "replay" / "other_end")


@pytest.fixture(scope="module")
def full_newton(cascade, model, func, work):
    """The first run of each doubled branch again with full Newton (NWTN = ITNW: a fresh
    Jacobian at every Newton iteration, so that FLOWKM's multipliers are those of the
    converged orbit), up to the cascade's last point of it, a label at every step:
    {branch number: [(name, solution, AUTO's multipliers, scipy's over the branch's
    turns)]}, every orbit on the cascade's branch (within ON_BRANCH_TOL)."""
    n = model.layout.ndim - 2
    out, worst = {}, 0.0
    for b in _doubled(cascade):
        solutions = _rerun(model, _parent(cascade, b), b, "switch.fw", work / "full_newton" / str(b.number), NPR=1,
                           NWTN=read_constants(b.out / "raw" / "c.in.switch.fw")["ITNW"],
                           NMX=int(max(b.curve.point)) + 1)
        V, amp = _with_origin(b)
        rows = []
        for s, m in solutions[1:]:            # the first: the parent's orbit at the flip, run twice
            p = np.array([s.par[slot(model, "V")] / V_SCALE, s.par[slot(model, model.layout.amplitude_name)] / AMP_SCALE])
            if s.par[slot(model, "V")] > max(b.curve.V.max(), b.origin.V) or s.par[slot(model, "V")] < min(
                    b.curve.V.min(), b.origin.V):
                continue                      # past where the cascade cut the branch
            d = polyline_distance(V, amp, p)
            worst = max(worst, d)
            assert d <= ON_BRANCH_TOL, (b.number, s.label, p, d)
            rows.append((f"branch {b.number} step {s.point}", s, m,
                         np.linalg.eigvals(orbit_monodromy(func, s, n, b.period)[0])))
        out[b.number] = rows
    print(f"\nfull Newton: every orbit within {worst:.1e} of the cascade's branch")
    return out


# -- helpers --------------------------------------------------------------------------

def monodromy(func: NativeFunc, par, y0, u0: float, n: int, turns: int):
    """floquet_sides.monodromy over `turns` crank turns: the variational equations of the
    independent coordinates and speeds (FUNC's own dfdu, the oscillator on its circle)
    from crank angle u0 to u0 + 2 pi turns, DOP853 at floquet_sides' RTOL/ATOL.  Returns
    (monodromy matrix, the state after each whole turn: shape (turns + 1, n))."""
    par = np.asarray(par, float)

    def rhs(u, z):
        f, J = func.jacobian(np.r_[z[:n], math.sin(u), math.cos(u)], par)
        return np.r_[f[:n], (J[:n, :n] @ z[n:].reshape(n, n)).ravel()]

    z0 = np.r_[np.asarray(y0, float), np.eye(n).ravel()]
    ends = u0 + TWO_PI * np.arange(turns + 1)
    sol = solve_ivp(rhs, (u0, ends[-1]), z0, method="DOP853", rtol=RTOL, atol=ATOL, t_eval=ends)
    assert sol.success, sol.message
    return sol.y[n:, -1].reshape(n, n), sol.y[:n].T


def orbit_monodromy(func, solution, n: int, turns: int):
    """`monodromy` of one AUTO solution from its t = 0 state and crank angle."""
    u0 = math.atan2(solution.u[0, n], solution.u[0, n + 1])
    return monodromy(func, solution.par, solution.u[0, :n], u0, n, turns)


def auto_nontrivial(multipliers) -> np.ndarray:
    """AUTO's multipliers without FLOWKM's first (the trivial 1, checked) and the
    oscillator's radial exp(-2 T) (the smallest): the two comparable with scipy's."""
    m = np.asarray(multipliers, complex)
    assert abs(m[0] - 1) < 1e-3, f"FLOWKM's first multiplier {m[0]} is not the trivial 1"
    m = m[1:]
    return np.delete(m, int(np.argmin(np.abs(m))))


def paired_difference(a, b) -> float:
    """Largest |a_i - b_j| over the multipliers paired nearest first (as floquet_sides.Side)."""
    a, b = list(a), list(b)
    assert len(a) == len(b), (a, b)
    worst = 0.0
    for z in a:
        k = int(np.argmin([abs(z - w) for w in b]))
        worst = max(worst, abs(z - b.pop(k)))
    return worst


def relative_difference(auto, scipy) -> float:
    """`paired_difference` over max(1, |z|) of scipy's largest: fort.9 prints 6
    significant digits, and FLOWKM's error grows with the multipliers' spread (3.9e-5
    of |z| = 6.64 at the amplitude stop, the same on NTST 80, 160 and 320)."""
    return paired_difference(auto, scipy) / max(1.0, float(np.max(np.abs(scipy))))


def slot(model, name: str) -> int:
    return model.layout.parameter_slot(name)


def solutions_on_curve(model, branch: Branch):
    """AUTO's labelled orbits (all s-files behind the branch) that are points of the
    branch's curve (V and amplitude equal to a point's to 1e-9): [(run, solution)]."""
    out, seen = [], set()
    for key, path in sorted(branch.curve.raw.items()):
        if not key.startswith("s."):
            continue
        for s in read_fort8(path, allow_empty=True):
            V, amp = s.par[slot(model, "V")], s.par[slot(model, model.layout.amplitude_name)]
            at = np.flatnonzero((np.abs(branch.curve.V - V) <= 1e-9) & (np.abs(branch.curve.amplitude - amp) <= 1e-9))
            if at.size and int(at[0]) not in seen:          # the second way may repeat the first's orbits
                seen.add(int(at[0]))
                out.append((key[2:], s))
    return out


def multipliers_of(raw_dir: Path, run: str, solution) -> np.ndarray:
    return np.asarray(read_fort9(Path(raw_dir) / f"d.{run}").by_label(solution.label).multipliers, complex)


def event_solution(branch: Branch, event: Event):
    return next(s for s in read_fort8(branch.curve.raw[f"s.{event.source}"]) if s.label == event.label)


def critical_minus_one(eig) -> complex:
    eig = np.asarray(eig, complex)
    return complex(eig[int(np.argmin(np.abs(eig + 1)))])


# -- what the cascade finds -----------------------------------------------------------

@auto_test
def test_slider_crank_cascade_finds_a_period_2_branch_and_a_period_4_bubble(cascade):
    """The cascade's shape on this case (regression of the facts the other tests check)."""
    branches = {b.number: b for b in cascade.branches}
    b0, b1, b2 = branches[0], _only(cascade, 2), _only(cascade, 4)
    assert sorted(b.period for b in cascade.branches) == [1, 2, 4]      # nothing of period 8: the bubble has no flip
    for b, expected in ((b0, PERIOD_1_EVENTS), (b1, PERIOD_2_EVENTS), (b2, [])):
        got = sorted((e.type, e.V) for e in b.curve.events)
        assert [t for t, _ in got] == [t for t, _ in sorted(expected)], (b.number, got)
        # V_TOL of tests/test_events_family.py (a finer AUTO run finds the same events within it)
        assert all(abs(v - w) <= EVENT_V_TOL for (_, v), (_, w) in zip(got, sorted(expected))), (b.number, got)
        assert b.curve.unresolved == [], (b.number, b.curve.unresolved)
    # born at the flips of their parents (the Event objects themselves)
    assert b1.parent == 0 and any(b1.origin is e for e in b0.curve.events_of("PD"))
    assert b2.parent == b1.number and any(b2.origin is e for e in b1.curve.events_of("PD"))
    assert abs(b2.origin.V - 1.146947) <= EVENT_V_TOL
    # branch 1's other flip lies on the bubble: a link, not a new branch
    [(n, parent, flip)] = cascade.links
    assert (n, parent) == (b2.number, b1.number) and any(flip is e for e in b1.curve.events_of("PD"))
    assert abs(flip.V - 1.184604) <= EVENT_V_TOL
    # the one sequence of successive flips, period 1 -> 2 -> (4): Feigenbaum's delta used
    [seq] = cascade.sequences
    assert seq.periods == (1, 2) and seq.V == (b1.origin.V, b2.origin.V) and seq.deltas == ()
    assert seq.delta_used == FEIGENBAUM_DELTA
    assert seq.V_accumulation == pytest.approx(b2.origin.V + (b2.origin.V - b1.origin.V) / (FEIGENBAUM_DELTA - 1),
                                               rel=1e-15)


# -- twice the period -----------------------------------------------------------------

@auto_test
def test_slider_crank_doubled_branches_have_exactly_twice_the_parent_period(cascade, model, replay):
    branches = {b.number: b for b in cascade.branches}
    for b in cascade.branches:
        if b.parent is None:
            continue
        parent = branches[b.parent]
        parent_T = event_solution(parent, b.origin).parameter(11)       # PAR(11): the period
        # the drive fixes the period: 2 pi per crank turn (11 printed digits)
        assert parent_T == pytest.approx(TWO_PI * parent.period, rel=PERIOD_RTOL)
        rows = 0
        for key, path in b.curve.raw.items():
            if key.startswith("b."):
                for br in read_fort7(path):
                    T = br.column("PERIOD")
                    rows += len(T)
                    # every point AUTO computed for the branch, also past where it was cut
                    assert np.all(np.abs(T - 2 * parent_T) <= PERIOD_RTOL * 2 * parent_T), (b.number, key, T)
            elif key.startswith("s."):
                for s in read_fort8(path, allow_empty=True):
                    assert s.parameter(11) == pytest.approx(2 * parent_T, rel=PERIOD_RTOL), (b.number, key, s.label)
        assert rows >= len(b.curve.V)
        # and the orbits are of 2p turns, not p turns run twice: scipy from AUTO's t = 0
        # state of every point's orbit closes after 2p turns, not after p
        for p in replay[b.number]:
            assert p["closed"] <= CLOSED and p["split"] >= OPEN, (b.number, p["V"], p["closed"], p["split"])
        print(f"\nbranch {b.number} (period {b.period}): PERIOD = 2 x {parent_T!r} on {rows} points; orbits close "
              f"after {b.period} turns to {max(p['closed'] for p in replay[b.number]):.1e}, after {b.period // 2} "
              f"miss by >= {min(p['split'] for p in replay[b.number]):.1e}")


# -- multipliers ----------------------------------------------------------------------

def _check_multipliers(points, what: str) -> float:
    """Every (name, solution, AUTO's multipliers, scipy's) of `points`: the worst
    relative difference, asserted within MULTIPLIER_TOL."""
    worst, report = 0.0, []
    for name, s, mult, eig in points:
        d = relative_difference(auto_nontrivial(mult), eig)
        worst = max(worst, d)
        report.append(f"{name} V = {s.par[1]:.6f}: AUTO {np.round(auto_nontrivial(mult), 6)} "
                      f"scipy {np.round(eig, 6)} |diff| / max(1, |z|) {d:.1e}")
    print(f"\n{what}: {len(points)} orbits, worst |AUTO - scipy| / max(1, |z|) = {worst:.1e}")
    assert worst <= MULTIPLIER_TOL, what + "\n" + "\n".join(report)
    return worst


@auto_test
def test_slider_crank_period_2_multipliers_equal_scipy_monodromy_over_two_turns(cascade, model, func, full_newton):
    """AUTO's multipliers of period-2 orbits against scipy over two crank turns: (a) the
    cascade's labelled orbits of branch 1 as it stored them (every 5th step: across both
    flips, the fold and the unstable upper part to the amplitude stop); (b) every step of
    the branch's first run again, from its birth at the parent's flip, with full Newton
    (NWTN = ITNW; see `full_newton`): its orbits lie on the cascade's branch."""
    b1 = _only(cascade, 2)
    n = model.layout.ndim - 2
    labelled = [(f"{run} label {s.label}", s, multipliers_of(b1.out / "raw", run, s),
                 np.linalg.eigvals(orbit_monodromy(func, s, n, 2)[0])) for run, s in solutions_on_curve(model, b1)]
    assert len(labelled) >= 15
    _check_multipliers(labelled, "period 2, the cascade's labelled orbits")          # measured 3.9e-5
    replayed = full_newton[b1.number]
    assert len(replayed) >= 20 and replayed[0][1].par[1] - b1.origin.V < 0.01       # from next to the birth
    _check_multipliers(replayed, "period 2, every step with full Newton")          # measured 3.1e-5


@auto_test
def test_slider_crank_period_4_multipliers_equal_scipy_monodromy_over_four_turns(cascade, model, func, full_newton):
    """The bubble's first run again with full Newton: every step up to where the cascade
    cut it, against scipy over four crank turns; all inside the unit circle, as the
    cascade's counts say of every point of the bubble."""
    b2 = _only(cascade, 4)
    assert all(c == Counts(0, 0, 0) for c in b2.curve.counts)
    replayed = full_newton[b2.number]
    assert len(replayed) >= 3          # the full-Newton run takes its own steps: 3 up to the cascade's last point
    _check_multipliers(replayed, "period 4, every step with full Newton")           # measured 5.3e-7
    for name, s, mult, eig in replayed:
        assert count_reduced(eig) == Counts(0, 0, 0) and clearance(eig) >= MARGIN, (name, eig)


@auto_test
def test_slider_crank_cascade_counts_equal_scipy_monodromy_at_every_point(cascade, replay):
    """The counts the cascade keeps (from AUTO's multipliers as written) at every point of
    the period-2 and period-4 branches equal scipy's over 2 and 4 turns at the same
    orbits (`replay`)."""
    for number, points in replay.items():
        assert points
        for p in points:
            assert p["counts"] == count_reduced(p["scipy"]), (number, p["V"], p["stored"], p["scipy"])


@auto_test
def test_slider_crank_cascade_stores_multipliers_equal_to_scipy_monodromy(cascade, replay):
    """The multipliers the cascade keeps at every point of the period-2 and period-4
    branches (AUTO's fort.9 of its own runs) against scipy over 2 and 4 turns, to the
    issue's 1e-4 (relative to max(1, |z|), as above)."""
    bad = []
    for number, points in replay.items():
        for p in points:
            d = relative_difference(auto_nontrivial(p["stored"]), p["scipy"])
            if not d <= MULTIPLIER_TOL:
                bad.append(f"branch {number} V = {p['V']:.6f}: AUTO {np.round(auto_nontrivial(p['stored']), 6)} "
                           f"scipy {np.round(p['scipy'], 6)}: {d:.1e}")
    assert not bad, "\n".join(bad)


# -- every flip of the doubled branches -----------------------------------------------

def _side_checks(model, func, branch: Branch, event: Event, work: Path):
    """floquet_sides.check_event_sides for an orbit of `branch.period` turns: AUTO's
    steps of h either side of the event (SIDE_NTST = 160 intervals per crank turn, h the
    smallest of the ladder at which AUTO's counts differ with every multiplier MARGIN off
    the circle), and scipy's monodromy of each over `branch.period` turns."""
    n = model.layout.ndim - 2
    work.mkdir(parents=True, exist_ok=True)
    restart = Path(branch.curve.raw[f"s.{event.source}"])
    others = [o for o in branch.curve.events if o is not event]
    nearest = min((math.hypot(o.V - event.V, o.amplitude - event.amplitude) for o in others), default=math.inf)
    for h in ladder(nearest):
        steps = [_step(model, event, restart, SIDE_NTST * branch.period, h, sign, (V_MIN, V_MAX), work)
                 for sign in (-1, 1)]
        auto = [stability.nontrivial(s[3]) for s in steps]
        if min(clearance(m) for m in auto) >= MARGIN and stability.count(steps[0][3]) != stability.count(steps[1][3]):
            break
    else:
        return None
    sides = []
    for (V, amp, solution, multipliers), m in zip(steps, auto):
        eig = np.linalg.eigvals(orbit_monodromy(func, solution, n, branch.period)[0])
        sides.append(dict(V=V, amplitude=amp, h=h, auto_counts=stability.count(multipliers), scipy_counts=count_reduced(eig),
                          scipy=eig, difference=paired_difference(auto_nontrivial(multipliers), eig)))
    return sides


@auto_test
def test_slider_crank_flips_of_doubled_branches_cross_minus_one_in_scipy_monodromy(cascade, model, func, work):
    n = model.layout.ndim - 2
    flips = [(b, e) for b in cascade.branches if b.period >= 2 for e in b.curve.events_of("PD")]
    assert len(flips) == 2, [(b.number, e.V) for b, e in flips]        # branch 1's two; the bubble has none
    lines = []
    for b, e in flips:
        where = f"branch {b.number} (period {b.period}) PD at V = {e.V:.6f}"
        # AUTO's own label: critical multiplier at -1 (LABEL_TOL, the package's acceptance)
        assert e.check_distance <= LABEL_TOL, (where, e.critical_multiplier)
        # its counts: n_minus changes by one, nothing else (stability.crossings)
        assert stability.crossings(e.counts_before, e.counts_after) in ([("PD", 1)], [("PD", -1)]), \
            (where, e.counts_before, e.counts_after)
        assert abs(e.counts_after.n_minus - e.counts_before.n_minus) == 1
        # scipy at AUTO's event orbit: a multiplier at -1 (the 1e-3)
        eig = np.linalg.eigvals(orbit_monodromy(func, event_solution(b, e), n, b.period)[0])
        z = critical_minus_one(eig)
        assert abs(z + 1) <= EVENT_ORBIT_TOL, (where, eig)
        # scipy either side of it: one side inside, the other outside, by one crossing of -1
        sides = _side_checks(model, func, b, e, work / f"sides_{b.number}_{e.label}")
        assert sides is not None, f"{where}: no side step of the ladder gives orbits of different counts"
        minus, plus = sides
        for s in sides:
            assert s["auto_counts"] == s["scipy_counts"], (where, s)    # AUTO's counts = scipy's, each side
        assert stability.crossings(minus["scipy_counts"], plus["scipy_counts"]) in ([("PD", 1)], [("PD", -1)]), \
            (where, minus["scipy_counts"], plus["scipy_counts"])
        radii = sorted(abs(critical_minus_one(s["scipy"])) for s in sides)
        assert radii[0] < 1 < radii[1], (where, radii)
        # the side orbits lie nearer this flip than half the distance to any other event
        others = [o for o in b.curve.events if o is not e]
        nearest = min(math.hypot(o.V - e.V, o.amplitude - e.amplitude) for o in others)
        assert max(math.hypot(s["V"] - e.V, s["amplitude"] - e.amplitude) for s in sides) < nearest / 2
        lines.append(f"{where}: scipy at the event {z:.6f}; h = {minus['h']:g}: |z| {radii[0]:.5f} / {radii[1]:.5f}, "
                     f"AUTO - scipy {max(s['difference'] for s in sides):.1e}")
    print("\n" + "\n".join(lines))


# -- the period-4 bubble from both ends ---------------------------------------------

def _with_origin(b: Branch):
    """The branch's points in (V / V_SCALE, amplitude / AMP_SCALE), its origin first and
    the flip it came back to last: the cascade drops the parent's doubled orbit from
    both ends of a branch (there the multipliers are the parent's squared), but the
    branch runs from the one flip to the other."""
    ends = list(b.ends_at)
    V = np.r_[b.origin.V, b.curve.V, [e.V for e in ends]] / V_SCALE
    amp = np.r_[b.origin.amplitude, b.curve.amplitude, [e.amplitude for e in ends]] / AMP_SCALE
    return V, amp


def _poincare(func, solution, n: int, turns: int) -> np.ndarray:
    """The orbit's states at the `turns` crank angles u0 + 2 pi k (scipy from AUTO's
    t = 0 state), shape (turns, n)."""
    return orbit_monodromy(func, solution, n, turns)[1][:turns]


def _set_distance(p, q) -> float:
    """Max difference of two orbits' Poincare points, over the best of the cyclic shifts
    (a period-4 orbit is the same orbit whichever of its 4 turns AUTO starts on)."""
    return min(float(np.max(np.abs(np.roll(p, k, axis=0) - q))) for k in range(len(p)))


def _continue_to(model, branch: Branch, run: str, solution, V_target: float, where: Path, tag: str,
                 solutions: Path | None = None):
    """AUTO from a labelled orbit of `branch` (in the s-file `solutions`, default the
    branch's own of `run`), along it towards V_target (the sign of DS from the orbit's
    direction of V in the s-file), with the branch's own constants, stopped at V =
    V_target (UZSTOP); the orbit there."""
    c = read_constants(branch.out / "raw" / f"c.in.{run}")
    toward = np.sign((V_target - solution.par[slot(model, "V")]) * solution.rldot[0])
    assert toward != 0, (tag, solution.rldot)
    # (the step of the branch's sweep, not its shortened first step from the flip)
    c = c.replace(IRS=solution.label, ISW=1, DS=toward * abs(c["DSMAX"]), NMX=200, NPR=1000,
                  UZSTOP={"V": [V_target]})
    r = run_auto(model.executable, write_constants(c, where / f"c.in.{tag}"), where, tag,
                 restart=Path(solutions) if solutions is not None else Path(branch.curve.raw[f"s.{run}"]))
    end = read_fort8(r.s)[-1]
    # AUTO locates the stop to its EPSS = 1e-6 (measured 1.4e-7: the orbit there moves by
    # 1e-7, within POINCARE_TOL)
    assert end.type_name == "UZ" and abs(end.par[slot(model, "V")] - V_target) <= 1e-6, (tag, end.type_name,
                                                                                          end.par[slot(model, "V")])
    return end


@auto_test
def test_slider_crank_period_4_bubble_is_the_same_from_both_ends(cascade, other_end, model, func, work):
    b1, a = _only(cascade, 2), _only(cascade, 4)
    b = other_end
    assert b.period == 4 and b.parent == b1.number
    starts = sorted((a.origin.V, b.origin.V))
    assert [round(v, 4) for v in starts] == [1.1469, 1.1846]
    # each ends where the other starts: it came back to branch 1 at the other's flip, and
    # its last orbit (the start of the step that passed the flip) lies within a step
    # (DSMAX 0.01 in V) of it
    for x, y in ((a, b), (b, a)):
        assert any(e is y.origin for e in x.ends_at), (x.number, [e.V for e in x.ends_at], y.origin.V)
        assert abs(x.curve.V[-1] - y.origin.V) <= 0.01 + 1e-9, (x.number, x.curve.V[-1], y.origin.V)
    # every point of each within SAME_BRANCH_TOL of the other (passes_through's measure)
    worst = (0.0, ())
    for x, y in ((a, b), (b, a)):
        yV, yA = _with_origin(y)
        for p in zip(*_with_origin(x)):
            d = polyline_distance(yV, yA, np.array(p))
            worst = max(worst, (d, (x.number, round(p[0] * V_SCALE, 7))))
            assert d <= SAME_BRANCH_TOL, (x.number, p[0] * V_SCALE, p[1] * AMP_SCALE, d)
    # the same events (type, V within 1e-4), one to one
    ea, eb = (sorted((e.type, e.V) for e in x.curve.events) for x in (a, b))
    assert [t for t, _ in ea] == [t for t, _ in eb] and all(abs(u - v) <= EVENT_V_TOL for (_, u), (_, v) in zip(ea, eb))
    # the same orbits: the bubble's amplitude differs from branch 1's by < 4e-4 (within
    # SAME_BRANCH_TOL * amp_max = 1e-3), so compare Poincare points at one speed: a
    # labelled orbit of each, and AUTO continued along the other to that speed
    n = model.layout.ndim - 2
    where = work / "both_ends"
    where.mkdir()

    def labelled(x):
        """A labelled orbit of x's curve: AUTO's own, or (a bubble of a few steps has
        none) its first run again with a label at every step."""
        found = solutions_on_curve(model, x)
        if found:
            return (*found[0], None)
        again = _rerun(model, b1, x, "switch.fw", where / f"labelled_{x.number}", NPR=1, NMX=len(x.curve.V) + 2)
        for sol, _ in again:
            V, amp = sol.par[slot(model, "V")], sol.par[slot(model, model.layout.amplitude_name)]
            if np.any((np.abs(x.curve.V - V) <= 1e-9) & (np.abs(x.curve.amplitude - amp) <= 1e-9)):
                return "switch.fw", sol, where / f"labelled_{x.number}" / "s.switch.fw"
        raise AssertionError(f"branch {x.number}: no orbit of its curve found again")

    run_a, sa, file_a = labelled(a)
    run_b, sb, file_b = labelled(b)
    gaps = []
    for (x, run_x, sx, fx), (y, run_y, sy, fy) in (((a, run_a, sa, file_a), (b, run_b, sb, file_b)),
                                                    ((b, run_b, sb, file_b), (a, run_a, sa, file_a))):
        # x's orbit at y's labelled speed, continued along x
        there = _continue_to(model, x, run_x, sx, float(sy.par[slot(model, "V")]), where, f"{x.number}_to_{y.number}",
                             solutions=fx)
        px, py = _poincare(func, there, n, 4), _poincare(func, sy, n, 4)
        gap = _set_distance(px, py)
        split = float(np.max(np.abs(py[0] - py[2])))       # a period-2 orbit would have py[0] == py[2]
        gaps.append(gap)
        assert gap <= POINCARE_TOL and split >= OPEN, (x.number, y.number, gap, split, px, py)
    print(f"\nbubble from both ends: worst distance {worst[0]:.1e} (of {SAME_BRANCH_TOL:g}; branch, V: {worst[1]}), "
          f"Poincare points "
          f"{max(gaps):.1e} apart")


@auto_test
def test_slider_crank_period_4_bubble_from_its_other_end_has_only_period_4_orbits(other_end, other_end_replay):
    """Every point of the bubble computed from branch 1's flip at 1.184604 is an orbit of
    4 crank turns: scipy from AUTO's t = 0 state closes after 4 turns, not after 2 (as
    the cascade's own branches, `test_..._twice_the_parent_period`)."""
    bad = [f"V = {p['V']:.7f}: closes after 4 turns to {p['closed']:.1e}, after 2 to {p['split']:.1e}"
           for p in other_end_replay if not (p["closed"] <= CLOSED and p["split"] >= OPEN)]
    assert not bad, "\n".join(bad)


# -- Feigenbaum ratios on synthetic branches (no AUTO) --------------------------------

def _synthetic(number: int, period: int, parent: int | None, origin: Event | None, V, flips: list[int]) -> Branch:
    V = np.asarray(V, float)
    amp = 0.05 + 0.01 * np.arange(len(V))
    events = [Event("PD", float(V[i]), float(amp[i]), np.array([1.0, -1.0, 0.3, 0.0], complex), i) for i in flips]
    curve = ResonanceCurve("synthetic", {}, V, amp, np.ones(len(V), bool), np.ones(len(V), int),
                           np.arange(1, len(V) + 1), [np.zeros(0, complex)] * len(V), events)
    return Branch(number, period, parent, origin, curve, Path("."))


def test_feigenbaum_sequences_of_three_and_two_successive_flips():
    V1, V2, V3 = 1.0, 1.2, 1.25
    b0 = _synthetic(0, 1, None, None, [0.8, 0.9, V1, 1.1, 1.2], [2])
    f1 = b0.curve.events[0]
    # period 2 from V1: a flip at V2 near its origin, another far along it (a bubble's
    # other end): the next of the cascade is the one nearer the origin along the branch
    b1 = _synthetic(1, 2, 0, f1, [V1 + 0.01, 1.1, V2, 1.3, 1.4, 1.45], [2, 5])
    f2 = b1.curve.events[0]
    assert f2.V == V2
    b2 = _synthetic(2, 4, 1, f2, [V2 + 0.01, 1.22, V3, 1.3], [2])
    [seq] = feigenbaum_sequences([b0, b1, b2])
    delta = (V2 - V1) / (V3 - V2)                      # 4.0
    assert seq.periods == (1, 2, 4) and seq.V == (V1, V2, V3)
    assert seq.deltas == pytest.approx((delta,), rel=1e-15) and seq.delta_used == pytest.approx(delta, rel=1e-15)
    # V_inf: the remaining steps (V3 - V2) (1/delta + 1/delta^2 + ...) = (V3 - V2) / (delta - 1)
    assert seq.V_accumulation == pytest.approx(V3 + (V3 - V2) / (delta - 1), rel=1e-15)    # 1.2666...
    # two flips only: Feigenbaum's delta
    [seq2] = feigenbaum_sequences([b0, b1])
    assert seq2.periods == (1, 2) and seq2.V == (V1, V2) and seq2.deltas == ()
    assert seq2.delta_used == FEIGENBAUM_DELTA == pytest.approx(4.669201609, abs=1e-9)
    assert seq2.V_accumulation == pytest.approx(V2 + (V2 - V1) / (FEIGENBAUM_DELTA - 1), rel=1e-15)
    # one flip and nothing born from it: no sequence
    assert feigenbaum_sequences([b0]) == []
