"""`flexmech simulate` against the continuation: the slider-crank integrated over crank
turns (csrc/fm_integrate.c, DOP853 on the compiled FUNC) next to AUTO's own orbits.

Two cases, each an AUTO curve computed here (`compute_curve`, NTST 40) with the
period-doubled branch switched onto at a flip (ISW = -1, NTST 80), and one simulation
up and down over a grid of speeds and AUTO's compared orbits (200 turns per speed, 60
dropped; the grid in steps of `step` at the features below, of 2 steps between them):

* A: M = 2, mu1 = 0.085, R1 = 0.04 (paper Fig. 4), V 0.50 ... 1.15, step 0.01 (0.02 over
  0.84 - 1.04): a lower branch that folds at V = 0.8034 (the jump up), an upper branch
  that folds at V = 0.5252 (the jump down; the two coexist between: hysteresis), a
  supercritical flip at V = 1.0714 with a stable period-2 orbit beyond it, period 4 by
  V = 1.15.
* B: the issue's M = 9.2, R1 = 0.087, V 0.30 ... 0.385, step 0.0025 (0.005 over 0.31 -
  0.34 and 0.37 - 0.38): the fold at V = 0.3027 (jump up), a flip at V = 0.3480 into
  chaos (the exponent goes positive), then periods 8, 4, 2 and a flip back to period 1
  at V = 0.3657, a fold at V = 0.3810 past which no bounded motion is left (the
  mechanism stops assembling).

Checked: where AUTO has exactly one stable period-1 orbit the Poincare point is AUTO's
gamma(0), gamma'(0) to 1e-6 (measured: 1e-8 .. 2e-7); on AUTO's stable period-2 orbits
with no stable period-1 orbit beside them the simulation has exactly their 2 points
(B's period-2 branch from the flip at 0.348 is subcritical and also has stable stretches
at V = 0.322 - 0.331, beside the stable period-1 orbit the sweeps follow); the sweeps jump
within a step of AUTO's folds (A: 0.01, B: 0.0025, the grid's step there); the exponent
is ln|mu| / k of AUTO's multipliers on stable orbits (negative, to 0.02), rises to 0 at
the period-1 -> period-2 flips (on a fine sweep across them: the rise is narrower than
the case's step) and crosses 0 within a step of B's flip into chaos.  The orbits
compared are those that contract fast enough for 200 turns (`MAX_MU`).
"""
from pathlib import Path

import numpy as np
import pytest

from flexmech_auto.continuation.constants import sweep_constants
from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.continuation.constants import write_constants
from flexmech_auto.runner import run_auto
from flexmech_auto.simulation import (PERIOD_TOL, PERIOD_WINDOW, Sweep, TurnIntegrator, auto_orbits, compute_simulation,
                                      integrator_library, jumps, period_of, set_distance)

TOL = 1e-6               # the issue's: Poincare points against AUTO's gamma(0), gamma'(0)
# 200 turns per speed, the first 60 dropped; the exponent is the mean over the other 140.
# That mean is off ln|mu| by up to ln(kappa) / 140 where a complex pair makes the tangent's
# norm oscillate by a factor kappa (measured: 0.016 on A's period-2 orbits, 0.019 with 120
# turns recorded, 0.04 with 60): the tolerance 0.02 of the comparison needs the 140.  The
# 60 dropped keep most of a period-4 transient out of the mean (B at V = 0.35748, just past
# its period-2 branch's doubling at 0.3566, from period 4 at 0.355: off by 0.001 - 0.009
# with 60 dropped, 0.008 - 0.021 with 40, as rounding in the tolerances changes the escape).
TURNS, TRANSIENT = 200, 60
# DOP853's tolerances: a 300-turn run at rtol 1e-9 is within 1.3e-10 of one at 1e-13
# (bench/README-simulate.md), far below TOL and PERIOD_TOL, and 20 % cheaper than at the
# default 1e-10.
RTOL, ATOL = 1e-9, 1e-11
# AUTO orbits compared point by point are those whose transient, |mu|^(k / turns) after k
# turns from an offset of at most OFFSET (the previous speed's attractor to the orbit's
# points, measured: up to 0.08), has fallen below PERIOD_TOL / 10 by the turn where
# period_of's window of PERIOD_WINDOW + 2 points starts: |mu|^(1/turns) < MAX_MU = 0.9075
# (the same orbits as the 0.9 on |mu| of the 300 turns before; with 150 turns B's V = 0.35725,
# |mu| = 0.896 a turn, was still on its way from period 4, as this bound says).
OFFSET = 0.1
MAX_MU = (PERIOD_TOL / 10 / OFFSET) ** (1 / (TURNS - PERIOD_WINDOW - 2))
# The fine sweeps across the period-1 -> period-2 flips: offsets in fine steps, turns, dropped.
FLIP_OFFSETS, FLIP_TURNS, FLIP_TRANSIENT = (-8, -2, -1, 1, 2, 8), 400, 150


def grid(*pieces):
    """Speeds from pieces (start, stop, step), each with both ends."""
    return np.unique(np.round(np.concatenate([np.linspace(a, b, int(round((b - a) / h)) + 1)
                                              for a, b, h in pieces]), 10))


# step: the grid's step at the features (folds, flips, the end of bounded motion), the
# tolerance of the claims "within a step"; 2 steps elsewhere.  clear: how far a compared
# orbit stays from every event of the curve.  V: the range of the AUTO orbits compared.
CASE_A = dict(values={"M": 2.0, "mu1": 0.085, "R1": 0.04}, V=(0.50, 1.15), step=0.01, clear=0.01, flip=1.0714,
              grid=grid((0.50, 0.84, 0.01), (0.84, 1.04, 0.02), (1.04, 1.15, 0.01)))
CASE_B = dict(values={"M": 9.2, "R1": 0.087}, V=(0.30, 0.40), step=0.0025, clear=0.005, flip=0.3480,
              grid=grid((0.30, 0.31, 0.0025), (0.31, 0.34, 0.005), (0.34, 0.37, 0.0025), (0.37, 0.38, 0.005),
                        (0.38, 0.385, 0.0025)))


def period_doubled(model, curve_dir: Path, event, V_range, work: Path):
    """AUTO's period-2 branch from the flip `event` of a curve (ISW = -1 at its label:
    AUTO doubles the period), NTST 80, a label every 2 steps."""
    c = sweep_constants(model.layout, "V", *V_range, 0.5, irs=event.label)
    c = c.with_(ISW=-1, NPR=2, NMX=200, DS=0.002, DSMAX=0.002, NTST=80)
    work.mkdir(parents=True, exist_ok=True)
    return run_auto(model.executable, write_constants(c, work / "c.pd"), work, "pd",
                    restart=Path(curve_dir) / "raw" / f"s.{event.source}")


def stable_stretches(curve, V: float) -> int:
    """How many stable stretches of the AUTO curve (period 1) pass through speed V."""
    n = 0
    for k in range(len(curve.V) - 1):
        if curve.piece[k] == curve.piece[k + 1] and curve.stable[k] and curve.stable[k + 1]:
            lo, hi = sorted((curve.V[k], curve.V[k + 1]))
            n += lo <= V < hi          # half-open: an orbit of the curve ends one stretch
    return n


def build_case(case, tmp: Path):
    model = prepare_model("slider_crank")
    lo, hi = case["V"]
    curve = compute_curve("slider_crank", case["values"], lo - 0.02, hi + 0.02, tmp / "curve", progress=None)
    flip = min((e for e in curve.events if e.type == "PD"), key=lambda e: abs(e.V - case["flip"]))
    period_doubled(model, tmp / "curve", flip, (lo, hi), tmp / "pd")
    params = model.parameters.validate(dict(case["values"]))
    orbits = [o for o in auto_orbits([curve, tmp / "pd"], model.layout, params) if lo <= o.V <= hi]
    events = [e for e in curve.events if lo <= e.V <= hi]
    # the compared orbits: stable, contracting enough (MAX_MU a turn), clear of every event
    clear = lambda V: all(abs(V - e.V) > case["clear"] for e in curve.events)
    # period 1: where it is the only stable period-1 orbit; period 2: where there is no
    # stable period-1 orbit beside it (B has stable period-2 orbits at V = 0.322 - 0.331
    # next to its stable period-1 orbit: a sweep along period 1 never sees them)
    p1 = [o for o in orbits if o.turns == 1 and o.stable and o.max_multiplier ** (1 / o.turns) < MAX_MU and clear(o.V)
          and stable_stretches(curve, o.V) == 1]
    p2 = [o for o in orbits if o.turns == 2 and o.stable and o.max_multiplier ** (1 / o.turns) < MAX_MU and clear(o.V)
          and stable_stretches(curve, o.V) == 0]
    speeds = np.unique(np.concatenate([case["grid"], [o.V for o in p1 + p2]]))
    sim = compute_simulation("slider_crank", case["values"], speeds, tmp / "sim", turns=TURNS, transient=TRANSIENT, rtol=RTOL, atol=ATOL,
                             workers=2, curve_dirs=[tmp / "curve", tmp / "pd"], progress=None)
    return dict(curve=curve, events=events, p1=p1, p2=p2, sim=sim, step=case["step"], dir=tmp, values=case["values"])


@pytest.fixture(scope="module")
def case_a(tmp_path_factory):
    return build_case(CASE_A, tmp_path_factory.mktemp("simulate-a"))


@pytest.fixture(scope="module")
def case_b(tmp_path_factory):
    return build_case(CASE_B, tmp_path_factory.mktemp("simulate-b"))


def _at(sweep: Sweep, V: float) -> int:
    k = int(np.argmin(np.abs(sweep.V - V)))
    assert abs(sweep.V[k] - V) < 1e-12
    return k


def compared(c, orbits):
    """(orbit, direction, sweep, index) of every AUTO orbit and sweep whose state there
    continues the previous speed's.  After a failure (no bounded motion: B above the fold
    at V = 0.381, where the down sweep starts) a sweep starts again from the run-up's
    state at the next speed (or from rest where the run-up had none), which need not
    continue the previous speed's orbit.  Those speeds are not compared."""
    out = []
    for o in orbits:
        for d, sw in c["sim"].sweeps.items():
            k = _at(sw, o.V)
            if k == 0 or sw.status[k - 1] == 0:
                out.append((o, d, sw, k))
    return out


# ---- fast: the integrator and the analysis of points --------------------------------

@pytest.mark.auto
def test_c_dop853_takes_scipys_steps_on_one_slider_crank_turn():
    """csrc/fm_integrate.c has scipy's DOP853 coefficients, step control and first step:
    on one turn from rest it makes the same FUNC calls and lands on the same state."""
    from scipy.integrate import solve_ivp

    from flexmech_auto.native import NativeFunc

    model = prepare_model("slider_crank")
    lay = model.layout
    lib = integrator_library(model)
    par = np.zeros(lay.npar)
    for k, v in {"M": 2.0, "mu1": 0.085, "R1": 0.04, "F": 0.0, "V": 0.7}.items():
        par[lay.parameter_slot(k)] = v
    integ = TurnIntegrator(lib, lay, rtol=1e-11, atol=1e-13)
    y, stats = np.zeros(2), np.zeros(3, np.int64)
    status, points, _ = integ.turns(par, y, 1, stats=stats)
    f = NativeFunc(lib, lay.ndim, lay.npar)
    sol = solve_ivp(lambda u, z: f(np.array([z[0], z[1], np.sin(u), np.cos(u)]), par)[:2], (0.0, 2 * np.pi),
                    np.zeros(2), method="DOP853", rtol=1e-11, atol=1e-13)
    assert status == 0
    assert stats[0] == sol.nfev and stats[1] == len(sol.t) - 1
    assert np.max(np.abs(points[0] - sol.y[:, -1])) < 1e-14


@pytest.mark.auto
def test_slider_crank_tangent_grows_by_the_largest_floquet_multiplier_per_turn():
    """The variational equations with FUNC's own dfdu: on a stable period-1 orbit the
    mean ln growth of the tangent per turn is ln of the largest |eigenvalue| of the
    monodromy matrix, here from central differences of the flow (tests/time_domain.py)."""
    from time_domain import TimeDomain

    from flexmech_auto.runner import AutoInstall
    import tempfile

    values = {"M": 2.0, "mu1": 0.085, "R1": 0.04, "F": 0.0}
    model = prepare_model("slider_crank")
    lay = model.layout
    integ = TurnIntegrator(integrator_library(model), lay)
    par = np.zeros(lay.npar)
    for k, v in {**values, "V": 0.6}.items():
        par[lay.parameter_slot(k)] = v
    y, v = np.zeros(2), np.array([1.0, 0.0])
    integ.turns(par, y, 150, record=False)
    _, _, growth = integ.turns(par, y, 300, tangent=v)
    with tempfile.TemporaryDirectory() as cache:
        td = TimeDomain("slider_crank", values, AutoInstall.locate(), cache)
        orbit = td.newton(0.6, y)
    mu = np.max(np.abs(orbit.multipliers))
    assert mu < 1
    # a complex pair: the growth per turn oscillates, its mean converges as 1/turns
    assert abs(np.mean(growth) - np.log(mu)) < 5e-3


def test_period_of_points_and_jumps_of_a_sweep():
    """Periods from recorded points, and jumps as centroid steps that stand out."""
    rng = np.random.default_rng(1)
    fixed = np.tile([0.01, -0.2], (50, 1))
    two = np.array([[0.01, -0.2], [0.03, 0.1]] * 25)
    decaying = np.array([[0.01 + 0.9 ** k * (-1) ** k, 0.0] for k in range(50)])
    assert period_of(fixed) == 1 and period_of(two) == 2 and period_of(decaying) == 0
    assert period_of(rng.normal(size=(50, 2))) == 0
    V = np.arange(0.5, 0.6, 0.01)
    level = np.where(V < 0.555, 0.01 + 0.01 * (V - 0.5), 0.2)
    pts = np.repeat(np.column_stack([level, -level])[:, None, :], 4, axis=1)
    sweep = Sweep("up", V, pts, np.full(len(V), -0.2), np.ones(len(V), int), np.zeros(len(V), int))
    assert jumps(sweep) == [(pytest.approx(0.55), pytest.approx(0.56))]
    assert set_distance(two[:2], two[1::-1]) == 0.0


# ---- against AUTO ----------------------------------------------------------------------

@pytest.mark.auto
@pytest.mark.slow
@pytest.mark.parametrize("case", ["case_a", "case_b"])
def test_slider_crank_poincare_points_converge_to_autos_period1_orbit(case, request):
    c = request.getfixturevalue(case)
    assert len(c["p1"]) >= 3, "too few AUTO orbits to compare with"
    worst = 0.0
    pairs = compared(c, c["p1"])
    # every orbit is met by at least the up sweep; in A by both
    assert {o.V for o, d, _, _ in pairs if d == "up"} == {o.V for o in c["p1"]}
    assert case == "case_b" or len(pairs) == 2 * len(c["p1"])
    for o, d, sw, k in pairs:
        assert sw.status[k] == 0 and sw.period[k] == 1, (d, o.V, sw.status[k], sw.period[k])
        err = float(np.max(np.abs(sw.last[k] - o.points[0])))
        assert err < TOL, f"{d} V = {o.V}: |P - gamma(0)| = {err:.2e}"
        worst = max(worst, err)
    print(f"{case}: {len(c['p1'])} AUTO period-1 orbits, {len(pairs)} comparisons, "
          f"worst |P - (gamma(0), gamma'(0))| = {worst:.2e}")


@pytest.mark.auto
@pytest.mark.slow
@pytest.mark.parametrize("case", ["case_a", "case_b"])
def test_slider_crank_settles_on_exactly_the_two_points_of_autos_period2_orbit(case, request):
    c = request.getfixturevalue(case)
    assert len(c["p2"]) >= 2, "too few stable period-2 AUTO orbits to compare with"
    pairs = compared(c, c["p2"])
    assert len(pairs) == 2 * len(c["p2"])
    worst = 0.0
    for o, d, sw, k in pairs:
        assert sw.period[k] == 2, (d, o.V, sw.period[k])
        dist = set_distance(sw.attractor(k), o.points)
        assert dist < TOL, f"{d} V = {o.V}: the attractor lies {dist:.2e} from AUTO's 2 points"
        # and the 2 points are distinct: not a period-1 orbit counted twice
        assert np.max(np.abs(o.points[0] - o.points[1])) > 100 * TOL
        worst = max(worst, dist)
    print(f"{case}: {len(c['p2'])} AUTO period-2 orbits, worst distance {worst:.2e}")


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_sweeps_jump_within_a_step_of_autos_folds(case_a, case_b):
    # A: the jump up at the lower branch's fold, the jump down at the upper branch's
    a, step = case_a, case_a["step"]
    folds = sorted(e.V for e in a["events"] if e.type == "LP")
    assert len(folds) == 2
    up, down = jumps(a["sim"].sweep("up")), jumps(a["sim"].sweep("down"))
    assert len(up) == 1 and len(down) == 1, (up, down)
    assert min(up[0]) - step <= folds[1] <= max(up[0]) + step
    assert min(down[0]) - step <= folds[0] <= max(down[0]) + step
    # hysteresis: between the folds the two sweeps are on different branches
    sw_up, sw_down = a["sim"].sweep("up"), a["sim"].sweep("down")
    between = [V for V in sw_up.V if folds[0] + step < V < folds[1] - step]
    assert all(np.max(np.abs(sw_up.last[_at(sw_up, V)] - sw_down.last[_at(sw_down, V)])) > 0.01 for V in between)
    # B: the jump up at V = 0.3027, and past the fold at V = 0.3810 no bounded motion:
    # the first speed where the mechanism fails to assemble lies within a step of it
    b, step = case_b, case_b["step"]
    folds = sorted(e.V for e in b["events"] if e.type == "LP")
    sw = b["sim"].sweep("up")
    up = jumps(sw)
    assert any(min(j) - step <= folds[0] <= max(j) + step for j in up), (up, folds)
    failed = sw.V[sw.status != 0]
    assert len(failed) and folds[-1] < failed[0] <= folds[-1] + step, (failed, folds)


def across_flip(c, flip, direction, step):
    """A fine sweep across `flip` in steps of `step`, from the case sweep's state at its
    last speed before the flip (so on the same branch), 400 turns, 150 dropped."""
    sw = c["sim"].sweep(direction)
    before = np.flatnonzero(sw.V < flip if direction == "up" else sw.V > flip)[-1]
    offsets = step * np.array(FLIP_OFFSETS)
    sim = compute_simulation("slider_crank", c["values"], flip + offsets, None, turns=FLIP_TURNS, transient=FLIP_TRANSIENT,
                             directions=(direction,), y0=sw.last[before], rtol=RTOL, atol=ATOL, progress=None)
    return sim.sweep(direction)


@pytest.mark.auto
@pytest.mark.slow
def test_slider_crank_lyapunov_exponent_negative_on_stable_orbits_and_zero_at_flips(case_a, case_b):
    for c in (case_a, case_b):
        # on every compared stable orbit: ln|mu| / k of AUTO's multipliers, < 0
        for o, d, sw, k in compared(c, c["p1"] + c["p2"]):
            lam = sw.lyapunov[k]
            assert lam < 0, (d, o.V, lam)
            assert abs(lam - np.log(o.max_multiplier) / o.turns) < 0.02, (d, o.V, lam, o.max_multiplier)
    # the flips from period 1 to period 2 (A at V = 1.0714, B back at V = 0.3657): a
    # multiplier at -1, the exponent rises to 0 there from both sides.  The rise is
    # narrow (B: from -0.26 a step of 0.0025 away to -0.04 at 2e-4; A: -0.04 at 2e-3),
    # so it is followed on a sweep of finer steps across AUTO's flip (A 2.5e-4, B 2.5e-5):
    # the exponent climbs towards it from either side and is largest on the two speeds
    # next to it (there the transient decays slowest: up to +0.005 measured).
    for c, V, fine in ((case_a, 1.0714, 2.5e-4), (case_b, 0.3657, 2.5e-5)):
        flip = min((e.V for e in c["events"] if e.type == "PD"), key=lambda x: abs(x - V))
        for d in ("up", "down"):
            sw = across_flip(c, flip, d, fine)
            lam = dict(zip(np.round((sw.V - flip) / fine).astype(int), sw.lyapunov))
            assert all(np.isfinite(list(lam.values()))) and max(lam.values()) < 0.01, (d, flip, lam)
            for side in (-1, 1):
                assert lam[8 * side] < lam[2 * side] < -1e-3 and lam[1 * side] > -0.03, (d, flip, side, lam)
            assert max(lam, key=lam.get) in (-1, 1), (d, flip, lam)
    # B: the subcritical flip at V = 0.3480 goes into chaos: the exponent crosses 0,
    # from negative to positive within a step of the flip, both ways (down, the chaos
    # holds on to V = 0.3475, below the flip: the hysteresis of a subcritical flip)
    flip = min((e.V for e in case_b["events"] if e.type == "PD"), key=lambda x: abs(x - 0.348))
    step = case_b["step"]
    for d, sw in case_b["sim"].sweeps.items():
        lam = sw.lyapunov
        order = np.argsort(sw.V)
        V, lam = sw.V[order], lam[order]
        crossings = [V[k] for k in range(len(V) - 1) if lam[k] < 0 < lam[k + 1] and V[k] - step <= flip <= V[k + 1] + step]
        assert crossings, (d, flip, list(zip(V, lam)))
        assert np.max(lam[(V > flip) & (V < flip + 2 * step)]) > 0.05, d


@pytest.mark.auto
@pytest.mark.slow
def test_simulate_writes_poincare_points_exponents_and_the_figure(case_a):
    import csv

    from flexmech_auto.plotting_time import plot_bifurcation

    out = case_a["dir"] / "sim"
    rows = list(csv.DictReader(open(out / "poincare.csv")))
    sim = case_a["sim"]
    assert len(rows) == sum(sw.points.shape[0] * sw.points.shape[1] for sw in sim.sweeps.values())
    assert set(rows[0]) == {"direction", "V", "turn", "gamma", "gamma_d"}
    lyap = list(csv.DictReader(open(out / "lyapunov.csv")))
    assert len(lyap) == sum(len(sw.V) for sw in sim.sweeps.values())
    png = plot_bifurcation(sim, out / "bifurcation.png")
    assert png.stat().st_size > 20000
    # any directory of AUTO's files serves for the overlay (a cascade's period1/ and
    # branchN_periodP/): the case's whole directory gives the same orbits
    model = prepare_model("slider_crank")
    params = model.parameters.validate(dict(case_a["values"]))
    whole = auto_orbits([case_a["dir"]], model.layout, params)
    parts = auto_orbits([case_a["dir"] / "curve", case_a["dir"] / "pd"], model.layout, params)
    assert [(o.V, o.turns) for o in whole] == [(o.V, o.turns) for o in parts]
