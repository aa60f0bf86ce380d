"""The period-doubling cascade of the M = 9.2 rig's 1 in crank (paper section 4.1.2: "a
period-doubling cascade is expected" near 780 rpm), as `make slider_crank` computes it:
`studies.experiment.experiment_cascade`'s window, 700 to 860 rpm of the 38 Hz rod, R1 =
1 / 11.5, M = 9.2, mu1 = 0.085, levels 3 (periods 1 to 8).  One cascade, computed once
for the module.

Checked against what the cascade does not compute itself:

* every flip on the branches of periods 1, 2, 4 and 8 has a multiplier at -1 by scipy's
  monodromy over the branch's p crank turns at AUTO's event orbit (EVENT_ORBIT_TOL);
* every branch's period is twice its parent's: AUTO's PERIOD (PAR(11)) is 2 pi per crank
  turn on every orbit, and scipy from AUTO's t = 0 state closes after p turns but not
  after p / 2 (no branch retraces a lower-period orbit); nothing was cut or dropped as
  retraced, nothing is unresolved;
* the Feigenbaum ratios are those of the events' own speeds;
* the speeds are those of a finer run of the same branches (`FINE`: the same cascade with
  DSMAX / 4 and twice the mesh per turn), within FINER_V_TOL.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from floquet_sides import ATOL, RTOL, Jacobian, library
from scipy.integrate import solve_ivp

from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.fortfiles import read_fort7, read_fort8
from flexmech_auto.maps.cascade import compute_cascade
from flexmech_auto.native import NativeFunc
from flexmech_auto.physical import PAPER_M_PRINTED, PAPER_MU1, paper_experiment_rig
from flexmech_auto.studies.experiment import CASCADE_RPM

RIG = paper_experiment_rig()
VALUES = {"M": PAPER_M_PRINTED, "mu1": PAPER_MU1, "F": 0.0, "R1": RIG.crank_ratios[-1]}
V_MIN, V_MAX = (RIG.V_from_rpm(r) for r in CASCADE_RPM)
TWO_PI = 2.0 * math.pi

# A flip's multiplier at AUTO's event orbit, from scipy over the branch's turns: within
# this of -1 (the package's LABEL_TOL is 1e-2; the event orbits are located to EPSS).
EVENT_ORBIT_TOL = 1e-3
# AUTO prints PERIOD with 11 significant digits.
PERIOD_RTOL = 1e-9
# scipy from AUTO's t = 0 state: closes after the orbit's p turns to CLOSED (measured
# 1.1e-8 at most); after p / 2 turns misses its start by OPEN or more (a retraced orbit
# would close there too, to CLOSED; measured 3.1e-4 at the least, on the period-4
# branch's first saved orbit next to its flip, where the two halves part like the root
# of the distance).
CLOSED, OPEN = 1e-6, 1e-4
ORBITS_CHECKED = 8
# Every flip within this (in V) of the same flip of a finer run of the same branches
# (the 1e-4: 0.23 rpm at 38 Hz).
FINER_V_TOL = 1e-4
# The flips of every branch (V, by the branch's period) from the finer run: the same
# cascade with STEPS_PER_WINDOW 80, NTST_PER_TURN 80 and MAX_NTST 640 (DSMAX / 2 and twice
# the mesh), measured 2026-12-21; the cascade's own run differs from it by 6e-7 at most.
FINE = {1: (0.3480540216, 0.3656909860), 2: (0.3318944973, 0.3565820691), 4: (0.3363728002, 0.3529529995),
        8: (0.3374404849, 0.3519246216)}
# The converging sequence of successive flips, periods 1-2-4-8, of the finer run.
FINE_SEQUENCE = (0.3656909860, 0.3565820691, 0.3529529995, 0.3519246216)


@pytest.fixture(scope="module")
def cascade(auto_install, tmp_path_factory):
    return compute_cascade("slider_crank", VALUES, V_MIN, V_MAX, tmp_path_factory.mktemp("rig_cascade"), levels=3,
                           install=auto_install, progress=None)


@pytest.fixture(scope="module")
def func(auto_install, tmp_path_factory) -> NativeFunc:
    model = prepare_model("slider_crank", auto_install)
    return NativeFunc(library("slider_crank", tmp_path_factory.mktemp("rig_lib"), auto_install), model.layout.ndim,
                      model.layout.npar)


def turns_monodromy(func: NativeFunc, solution, turns: int):
    """scipy's monodromy of the reduced system (gamma, gamma'; the oscillator on its
    circle) over `turns` crank turns from AUTO's t = 0 state and crank angle, DOP853 at
    floquet_sides' RTOL / ATOL: (matrix, the state after each whole turn)."""
    n = func.ndim - 2
    jacobian = Jacobian(func, solution.par)
    u0 = math.atan2(solution.u[0, n], solution.u[0, n + 1])

    def rhs(u, z):
        f, J = jacobian(z[:n], u)
        return np.concatenate((f[:n], (J[:n, :n] @ z[n:].reshape(n, n)).ravel()))

    ends = u0 + TWO_PI * np.arange(turns + 1)
    sol = solve_ivp(rhs, (u0, ends[-1]), np.r_[solution.u[0, :n], np.eye(n).ravel()], method="DOP853", rtol=RTOL,
                    atol=ATOL, t_eval=ends)
    assert sol.success, sol.message
    return sol.y[n:, -1].reshape(n, n), sol.y[:n].T


def _event_solution(branch, event):
    return next(s for s in read_fort8(branch.curve.raw[f"s.{event.source}"]) if s.label == event.label)


def _labelled_orbits(model, branch):
    """AUTO's saved orbits of the branch that are points of its curve (V and amplitude to 1e-9)."""
    iV, iA = model.layout.parameter_slot("V"), model.layout.parameter_slot(model.layout.amplitude_name)
    out, seen = [], set()
    for key, path in sorted(branch.curve.raw.items()):
        if key.startswith("s."):
            for s in read_fort8(path, allow_empty=True):
                at = np.flatnonzero((np.abs(branch.curve.V - s.par[iV]) <= 1e-9)
                                    & (np.abs(branch.curve.amplitude - s.par[iA]) <= 1e-9))
                if at.size and int(at[0]) not in seen:
                    seen.add(int(at[0]))
                    out.append(s)
    return out


def _flips(cascade):
    return [(b, e) for b in cascade.branches if b.period <= 8 for e in b.curve.events_of("PD")]


@pytest.mark.auto
@pytest.mark.slow
def test_rig_cascade_has_branches_of_periods_1_to_8_each_twice_its_parent(cascade):
    periods = sorted(b.period for b in cascade.branches)
    assert periods == [1, 2, 4, 8], periods              # one branch each: the others are links
    by_number = {b.number: b for b in cascade.branches}
    for b in cascade.branches[1:]:
        parent = by_number[b.parent]
        assert b.period == 2 * parent.period
        # the drive fixes the period: AUTO's PERIOD is 2 pi per crank turn on every point
        for key, path in b.curve.raw.items():
            if key.startswith("b."):
                for br in read_fort7(path):
                    T = br.column("PERIOD")
                    assert np.allclose(T, TWO_PI * b.period, rtol=PERIOD_RTOL, atol=0), (b.number, key)
    assert cascade.dropped == []
    assert all(b.curve.unresolved == [] for b in cascade.branches), \
        [(b.number, u) for b in cascade.branches for u in b.curve.unresolved]


@pytest.mark.auto
@pytest.mark.slow
def test_rig_cascade_no_branch_retraces_a_lower_period(cascade, func, auto_install):
    """scipy from AUTO's t = 0 state of every saved orbit on a doubled branch: closes after
    the branch's p turns, misses its start after p / 2 (a retraced orbit would not)."""
    model = prepare_model("slider_crank", auto_install)
    lines = []
    for b in cascade.branches[1:]:
        orbits = _labelled_orbits(model, b)
        assert orbits, f"branch {b.number}: no saved orbit on its curve"
        # at most ORBITS_CHECKED of them, spread along the branch, its first and last among them
        orbits = [orbits[k] for k in sorted({round(x) for x in np.linspace(0, len(orbits) - 1, ORBITS_CHECKED)})]
        closed, split = [], []
        for s in orbits:
            _, strobe = turns_monodromy(func, s, b.period)
            closed.append(float(np.max(np.abs(strobe[-1] - strobe[0]))))
            split.append(float(np.max(np.abs(strobe[b.period // 2] - strobe[0]))))
        assert max(closed) <= CLOSED and min(split) >= OPEN, (b.number, closed, split)
        lines.append(f"branch {b.number} (period {b.period}): {len(orbits)} orbits close after {b.period} turns "
                     f"to {max(closed):.1e}, miss by >= {min(split):.1e} after {b.period // 2}")
    print("\n" + "\n".join(lines))


@pytest.mark.auto
@pytest.mark.slow
def test_rig_cascade_every_flip_is_at_minus_one_by_scipy_monodromy_over_its_turns(cascade, func):
    flips = _flips(cascade)
    assert len(flips) >= 7, [(b.number, e.V) for b, e in flips]
    worst = 0.0
    for b, e in flips:
        eig = np.linalg.eigvals(turns_monodromy(func, _event_solution(b, e), b.period)[0])
        z = complex(eig[int(np.argmin(np.abs(eig + 1)))])
        worst = max(worst, abs(z + 1))
        assert abs(z + 1) <= EVENT_ORBIT_TOL, (b.number, b.period, e.V, eig)
    print(f"\n{len(flips)} flips on periods 1-8: scipy's multiplier within {worst:.1e} of -1")


@pytest.mark.auto
@pytest.mark.slow
def test_rig_cascade_flips_ratios_and_accumulation_are_the_finer_runs(cascade):
    converging = [s for s in cascade.sequences if s.converging]
    assert len(converging) == 1, [(s.periods, s.V) for s in cascade.sequences]
    [seq] = converging
    assert seq.periods == (1, 2, 4, 8)
    # the flips are the events of the branches themselves, each the one its child was born at
    events = {round(e.V, 12) for b in cascade.branches for e in b.curve.events_of("PD")}
    assert all(round(v, 12) in events for v in seq.V)
    V = np.array(seq.V)
    # the ratios and the accumulation speed from those speeds
    deltas = [(V[k] - V[k - 1]) / (V[k + 1] - V[k]) for k in (1, 2)]
    assert seq.deltas == pytest.approx(deltas, rel=1e-12)
    assert seq.V_accumulation == pytest.approx(V[-1] + (V[-1] - V[-2]) / (deltas[-1] - 1), rel=1e-12)
    # every flip where the finer run of the same branches has it
    assert np.max(np.abs(V - FINE_SEQUENCE)) <= FINER_V_TOL, (V, FINE_SEQUENCE)
    worst = 0.0
    for b in cascade.branches:
        mine = sorted(e.V for e in b.curve.events_of("PD"))
        assert len(mine) == len(FINE[b.period]), (b.number, b.period, mine)
        worst = max(worst, float(np.max(np.abs(np.array(mine) - sorted(FINE[b.period])))))
    assert worst <= FINER_V_TOL
    rpm = RIG.rpm_from_V(V)
    print(f"\nflips {np.round(rpm, 2)} rpm, ratios {np.round(deltas, 3)}, accumulation "
          f"{RIG.rpm_from_V(seq.V_accumulation):.2f} rpm; every flip within {worst:.1e} in V of the finer run")
