"""four_bar_2flex with a stiff follower against the rigid four_bar: the paper's Fig. 8
four-bar (section 4.2: R1 = 0.04, R3 = 0.7, R4 = 0.9, M = 2, mu1 = 0.01) whose follower is
flexible too, S3 = EI3 / EI.  The follower's first mode has r = sqrt(S3 / (M R3**3)) times
the coupler's frequency (38.2 at S3 = 1e3, 120.7 at 1e4), i.e. r / V oscillations per
crank turn: 28 to 380 (S3 = 1e3), 89 to 1200 (S3 = 1e4) over Fig. 8's V = 0.1-1.35, on
AUTO's NTST * NCOL = 160 collocation points of the default mesh.

What was measured (scratch runs with NTST 40 to 1280, scipy monodromy matrices, Newton
shooting, time integration; the tests below check the cheap parts again):

* The follower's multipliers AUTO reports at NTST 40 are the Gauss-Legendre collocation's,
  not the mechanism's: for a damped mode ``exp(u lambda)``, lambda = -mu1 / 2 + i r / V,
  NCOL = 4 collocation gives the (4,4) Pade approximant R of exp on each mesh interval,
  and ``|prod_j R(2 pi h_j lambda)|`` -> 1 when an interval holds more than a few
  oscillations.  AUTO's follower modulus equals that product on AUTO's own mesh to 1e-4
  (0.99931 at V = 0.14, S3 = 1e3; 0.99993 at S3 = 1e4) where scipy gives
  exp(-pi mu1) = 0.96907; the coupler's multipliers agree with scipy to 1e-3.
* S3 = 1e3: below amplitude 0.45 the curve and its three folds are four_bar's (folds within
  6e-5 in V and amplitude, the curve within 2e-4).  Above amplitude 0.455, on the upper
  branch of the main resonance (V = 0.451-0.482), the model has narrow features of its
  own, found alike with NTST 320 and 640 (events within 2e-5 in V) and confirmed by
  scipy: at each follower resonance a fold pair (dV ~ 5e-5, the follower's amplitude up
  by 30%) and a Neimark-Sacker interval ~2e-4 wide where the follower's multiplier pair
  (|mu| = 0.94, turning once per dV ~ 2.4e-3) meets the coupler's (|mu| = 0.992, arg 0.2)
  and one pair leaves the unit circle (|mu| up to 1.07); time integration at V = 0.4706
  grows a perturbation 900-fold in 100 turns onto a torus.  With NTST 40 (two follower
  oscillations per interval there) AUTO's follower multipliers are wrong in modulus
  (0.90-1.0) and argument, its sweeps stop converging at amplitude 0.47 (MX) and it
  reports 8 TRs and ~55 unresolved count changes at V = 0.4682-0.4689: on none of those 8
  orbits has scipy a multiplier on the unit circle (largest |mu| 0.976-0.992; AUTO's
  critical multiplier at V = 0.46889 is -0.46 + 0.89i, scipy's nearest -0.14 + 0.93i).
  The cluster is numerical, next to one of the model's real intervals (0.468002-0.468297
  with NTST 640 and 1280).  NTST >= 4 r / V (four intervals per follower oscillation)
  gives AUTO's multipliers to 1e-3 of scipy's; NTST = 2 r / V (160 at V = 0.47) does not
  (arguments off by 1-2 rad).
* S3 = 1e4: the sweeps run (4 s at NTST 40) to the amplitude stop, no overflow or NaN
  (no FLOWKM warning, every multiplier finite); the folds are four_bar's to 1e-5 in V and
  2e-5 in amplitude.  Its
  8 TRs, 2 PDs and 1 BP (measured before the settling re-ran count changes; the sweeps now
  label 2 TRs and 1 BP and have 8 TR and 6 LP count changes no label explains) are the
  follower pair, at |mu| = 0.9993-1.0000 in AUTO: scipy refutes all 11 on AUTO's orbits (closure <= 1e-4; largest |mu| 0.992, the coupler's;
  0.971 at the BP, V = 1.323), and its follower pair (0.94) passes the coupler's with no
  interaction (both moduli constant to 1e-4).  With NTST 1280 the curve has four_bar's
  three folds and nothing else (75 s).

So the comparison with four_bar below uses amp_max = 0.45: the whole V range of Fig. 8 and
its amplitudes up to 0.45 of its 0.5; above 0.455 the flexible follower's own (physical)
features make the event lists differ, though the curve itself stays within 2e-4 of
four_bar's up to 0.5 when resolved (NTST 320/640).
"""
import math
from collections import Counter

import numpy as np
import pytest
from shooting import crank_turn, shoot, start_of

from flexmech_auto.continuation.constants import PERIODIC_DEFAULTS
from flexmech_auto.fortfiles import read_fort8, read_fort9, solution_by_label
from flexmech_auto.native import NativeFunc, build_shared_library
from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.reference import FOUR_BAR_FIG8

pytestmark = [pytest.mark.auto, pytest.mark.slow]

R1 = 0.04
FIXED = {**FOUR_BAR_FIG8["fixed"], "R1": R1}       # R3 = 0.7, R4 = 0.9, M = 2, mu1 = 0.01
V_MIN, V_MAX = 0.1, 1.35                            # Fig. 8's speeds (examples/four_bar_curves.py)
# Below this the S3 = 1e3 model has no feature of its own (its first, a Neimark-Sacker
# interval at V = 0.4819, is at amplitude 0.4549 with NTST 320, 640 and 1280).
AMP_MAX_RIGID = 0.45
# The claims of docs/api/models.rst ("A stiff follower") and of this docstring, each the
# tolerance of the test that backs it (tests/test_docs_claims.py checks that the page
# quotes these numbers).  Measured 2026-12-21 with NTST 40 (the default mesh), both ways
# matched:
FOLD_TOL_1E3 = 6e-5          # S3 = 1e3, its three folds: 5.64e-5 in V, 5.35e-5 in amplitude
CURVE_TOL_1E3 = 2e-4         # S3 = 1e3, each curve's points to the other's polyline: 1.79e-4
FOLD_TOL_1E4_V = 1e-5        # S3 = 1e4, its three folds: 5.6e-6 in V
FOLD_TOL_1E4_AMP = 2e-5      #   and 1.45e-5 in amplitude
N_INDEP = 2                                          # gamma1, eta1


def follower_ratio(S3, values=FIXED):
    """The follower's first natural frequency over the coupler's (four_bar_2flex docstring)."""
    return math.sqrt(S3 / (values["M"] * values["R3"] ** 3))


@pytest.fixture(scope="module")
def model(auto_install):
    return prepare_model("four_bar_2flex", auto_install)


@pytest.fixture(scope="module")
def func(model, auto_install, tmp_path_factory):
    lib = build_shared_library(model.source, tmp_path_factory.mktemp("so"), install=auto_install,
                               extra_sources=[CSRC / s for s in CSRC_SOURCES], include_dirs=[CSRC])
    return NativeFunc(lib, model.layout.ndim, model.layout.npar)


@pytest.fixture(scope="module")
def curves(auto_install, tmp_path_factory):
    out = tmp_path_factory.mktemp("stiff")

    def run(name, amp_max, refine=True, **extra):
        # NTST pinned to the default mesh: these tests are about what AUTO makes of it (and
        # stay fast should the pipeline choose a finer mesh for a stiff mode)
        return compute_curve(name, {**FIXED, **extra}, V_MIN, V_MAX, out / f"{name}_{extra}_{amp_max}",
                             amp_max=amp_max, install=auto_install, progress=None, refine=refine,
                             sweep_overrides={"NTST": PERIODIC_DEFAULTS["NTST"]})

    return {
        "rigid": run("four_bar", AMP_MAX_RIGID),
        "rigid_0.5": run("four_bar", 0.5),
        "S3=1e3": run("four_bar_2flex", AMP_MAX_RIGID, S3=1e3),
        # S3 = 1e4's sweeps alone (refine=False: its labels confirmed against its counts,
        # nothing re-run): the settling would re-run its 14 unexplained count changes on
        # NTST 80 (relocate.REFINE_NTST), 60 re-runs and some 100 s, which is neither the
        # default mesh these tests are about nor a mesh that resolves the follower
        "S3=1e4": run("four_bar_2flex", 0.5, refine=False, S3=1e4),
    }


def _nontrivial(multipliers):
    m = np.asarray(multipliers)
    return m[(np.abs(m - 1) > 1e-3) & (np.abs(m) > 1e-3)]


def _polyline_distance(points, curve):
    """Largest distance in (V, amplitude) from `points` to the polyline of `curve`'s pieces."""
    segments = []
    for p in np.unique(curve.piece):
        xy = np.c_[curve.V, curve.amplitude][curve.piece == p]
        segments.append((xy[:-1], xy[1:]))
    A = np.vstack([a for a, _ in segments])
    AB = np.vstack([b for _, b in segments]) - A
    L2 = np.maximum((AB ** 2).sum(1), 1e-300)
    worst = 0.0
    for P in points:
        t = np.clip(((P - A) * AB).sum(1) / L2, 0, 1)
        worst = max(worst, float(np.sqrt(((A + t[:, None] * AB - P) ** 2).sum(1)).min()))
    return worst


def _matched(events, others):
    """Each event of `events` with the event of the same type nearest in V in `others`."""
    pairs = []
    for e in events:
        same = [o for o in others if o.type == e.type]
        assert same, f"no {e.type} to match {e.type} at V = {e.V:.6g}, amplitude {e.amplitude:.5g}"
        pairs.append((e, min(same, key=lambda o: abs(o.V - e.V))))
    return pairs


# ---------------------------------------------------------------------------------------
# (a) S3 = 1e3 reproduces four_bar, below amplitude 0.45
# ---------------------------------------------------------------------------------------

def test_four_bar_with_S3_1e3_follower_has_the_rigid_four_bars_folds_within_6e_5(curves):
    rigid, flex = curves["rigid"], curves["S3=1e3"]
    assert Counter(e.type for e in flex.events) == Counter(e.type for e in rigid.events) == Counter(LP=3)
    assert not flex.unresolved, flex.unresolved
    # matched both ways: every event has its counterpart, none is left over; each within
    # FOLD_TOL_1E3 in V and in amplitude (measured 5.64e-5 and 5.35e-5, the fold at 0.8196)
    for e, o in _matched(rigid.events, flex.events) + _matched(flex.events, rigid.events):
        assert abs(e.V - o.V) <= FOLD_TOL_1E3 and abs(e.amplitude - o.amplitude) <= FOLD_TOL_1E3, (e, o)


def test_four_bar_with_S3_1e3_follower_has_the_rigid_four_bars_curve_within_2e_4(curves):
    rigid, flex = curves["rigid"], curves["S3=1e3"]
    # the same extent: V_min to V_max, up to the amplitude stop (no sweep stopped short)
    for c in (rigid, flex):
        assert c.V.min() <= V_MIN + 1e-9 and c.V.max() >= V_MAX - 1e-6
        assert c.amplitude.max() >= AMP_MAX_RIGID * (1 - 1e-6)
    # each curve's points within CURVE_TOL_1E3 of the other's polyline (measured 1.79e-4
    # both ways: chords of the rigid curve's steps at its bends)
    assert _polyline_distance(np.c_[flex.V, flex.amplitude], rigid) <= CURVE_TOL_1E3
    assert _polyline_distance(np.c_[rigid.V, rigid.amplitude], flex) <= CURVE_TOL_1E3


# ---------------------------------------------------------------------------------------
# (b) S3 = 1e4: what AUTO does with a follower mode it cannot resolve
# ---------------------------------------------------------------------------------------

def test_four_bar_with_S3_1e4_follower_runs_fig8_with_finite_multipliers_and_the_rigid_folds(curves):
    flex, rigid = curves["S3=1e4"], curves["rigid_0.5"]
    # the whole of Fig. 8: V_min to V_max and the amplitude stop 0.5 (no MX short of it)
    assert flex.V.min() <= V_MIN + 1e-9 and flex.V.max() >= V_MAX - 1e-6
    assert flex.amplitude.max() >= 0.5 * (1 - 1e-6)
    # no overflow: every multiplier finite (FLOWKM marks an infinite one CMPLX(HUGE, HUGE)
    # and writes a NOTE to fort.9), never a NaN
    for m in flex.multipliers:
        assert np.all(np.isfinite(m)) and np.all(np.abs(m) < 1e10)
    for key, path in flex.raw.items():
        if key.startswith("d."):
            assert "FLOWKM" not in path.read_text(), f"{path}: FLOWKM warning"
    # the three folds are four_bar's, matched both ways, within FOLD_TOL_1E4_V in V and
    # FOLD_TOL_1E4_AMP in amplitude (measured 5.6e-6 and 1.45e-5)
    assert len(flex.events_of("LP")) == 3
    rigid_folds, flex_folds = rigid.events_of("LP"), flex.events_of("LP")
    for e, o in _matched(rigid_folds, flex_folds) + _matched(flex_folds, rigid_folds):
        assert abs(e.V - o.V) <= FOLD_TOL_1E4_V and abs(e.amplitude - o.amplitude) <= FOLD_TOL_1E4_AMP, (e, o)


def _pade44(z):
    """The (4,4) Pade approximant of exp: Gauss-Legendre collocation with NCOL = 4 points
    on a linear mode, over one mesh interval."""
    c = [math.factorial(8 - j) * math.factorial(4) / (math.factorial(8) * math.factorial(j) * math.factorial(4 - j))
         for j in range(5)]
    return sum(cj * z ** j for j, cj in enumerate(c)) / sum(cj * (-z) ** j for j, cj in enumerate(c))


@pytest.mark.parametrize("S3", [1e3, 1e4])
def test_four_bar_2flex_follower_multipliers_of_auto_are_its_collocations_and_scipys_are_exp_minus_pi_mu1(
        curves, model, func, S3):
    # On the orbits of small amplitude (< 0.02, V = 0.14-0.44: the follower nearly
    # uncoupled), AUTO's follower pair has the modulus that NCOL = 4 Gauss collocation gives
    # the damped mode lambda = -mu1/2 + i r/V on AUTO's own mesh, prod_j |R(2 pi h_j lambda)|
    # (measured: within 1.4e-4, 0.9928-0.99993); scipy's four multipliers all have
    # exp(-pi mu1) = 0.96907 (measured within 4e-5); AUTO's coupler pair is scipy's.  The
    # prediction uses the file's mesh: with a mesh that resolves the mode it gives 0.969 too.
    curve = curves["S3=1e3" if S3 == 1e3 else "S3=1e4"]
    mu1 = FIXED["mu1"]
    diag = {(d.branch, d.point): d for d in read_fort9(curve.raw["d.sweep"])}
    v_slot = model.layout.parameter_slot("V")
    small = [s for s in read_fort8(curve.raw["s.sweep"]) if s.par[v_slot] < 0.45
             and max(abs(s.u[:, 0])) < 0.02 and s.label > 1]
    assert len(small) >= 3
    for sol in small[::3]:
        par, y0, u0 = start_of(sol, 2 * N_INDEP)
        V = par[v_slot]
        auto = _nontrivial(diag[(sol.branch, sol.point)].multipliers)
        assert len(auto) == 2 * N_INDEP
        M, closure = crank_turn(func, par, y0, u0, rtol=1e-9)
        assert np.max(np.abs(closure)) < 1e-7
        scipy_mu = np.linalg.eigvals(M)
        np.testing.assert_allclose(np.abs(scipy_mu), math.exp(-math.pi * mu1), atol=1e-3)
        lam = complex(-mu1 / 2, math.sqrt((follower_ratio(S3) / V) ** 2 - mu1 ** 2 / 4))
        h = np.diff(sol.t[::sol.header.NCOL])
        assert len(h) == sol.header.NTST
        predicted = float(np.prod([abs(_pade44(2 * np.pi * hj * lam)) for hj in h]))
        coupler = [z for z in auto if np.min(np.abs(scipy_mu - z)) < 1e-3]
        assert len(coupler) >= 2, (V, auto, scipy_mu)
        follower = sorted(auto, key=lambda z: abs(abs(z) - predicted))[:2]
        assert all(abs(abs(z) - predicted) < 5e-4 for z in follower), (V, auto, predicted)


class ShootingFailed(RuntimeError):
    """Newton shooting did not close the orbit: no verdict on the event (not the expected
    failure of the xfail below, which is scipy refuting an event)."""


def _confirmed(func, event, curve, margin=5e-3):
    """Whether scipy finds, on the exact orbit next to the event's AUTO orbit, the
    multiplier the event claims: |mu| = 1 (TR), +1 (BP, LP) or -1 (PD), within `margin`."""
    sol = solution_by_label(read_fort8(curve.raw[f"s.{event.source}"]), event.label)
    par, y0, u0 = start_of(sol, 2 * N_INDEP)
    _, M, residual = shoot(func, par, y0, u0, tol=1e-7, rtol=1e-9)
    if not residual < 1e-7:
        raise ShootingFailed(f"{event.type} at V = {event.V:.6g}: closure {residual:.3g} after Newton")
    mu = np.linalg.eigvals(M)
    if event.type == "TR":
        return bool(np.min(np.abs(np.abs(mu[np.abs(mu.imag) > 1e-6]) - 1), initial=np.inf) < margin)
    target = -1.0 if event.type == "PD" else 1.0
    return bool(np.min(np.abs(mu - target)) < margin)


# raises=AssertionError: only scipy refuting an event is the expected failure; a crash
# (shooting that does not close, a missing file, a LinAlgError) fails the run.
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "NTST 40 puts 121/V = 89-1200 follower oscillations on 160 collocation points: AUTO's follower pair "
    "sits at |mu| >= 0.999 (scipy: 0.94-0.97) and the sweeps' 2 TRs and 1 BP are that pair; the pipeline "
    "neither resolves the mode (NTST >= 4 r / V) nor moves such events to `rejected` yet"))
def test_four_bar_with_S3_1e4_follower_reports_only_torus_and_branch_points_that_scipy_confirms(curves, func):
    curve = curves["S3=1e4"]
    for e in curve.events:
        if e.type in ("TR", "BP", "PD"):
            assert _confirmed(func, e, curve), f"scipy refutes {e.type} at V = {e.V:.6g} ({e.source}, label {e.label})"


# ---------------------------------------------------------------------------------------
# The S3 = 1e3 model's own Neimark-Sacker interval on the upper branch is physical
# ---------------------------------------------------------------------------------------

# The orbit at the crank angle U0 of the upper branch at V = 0.4706 and 0.4704 (amplitude
# 0.469), found by Newton shooting continued from an AUTO orbit at V = 0.472 in steps of
# 5e-5 (closure 2e-15 and 8e-12): a starting point only; the test converges it again.
U0 = -0.24891311903647886
UPPER_BRANCH = {
    0.4706: (0.37337957740246464, 7.281378658045125e-05, -0.23622160272160014, 0.009716390180658716),
    0.4704: (0.3710959841597116, 5.264150571456762e-05, -0.23600424729941333, -0.0013847325949891702),
}


def test_four_bar_with_S3_1e3_follower_loses_stability_on_a_torus_where_its_and_the_couplers_multipliers_meet(
        model, func):
    # AUTO with NTST 320 and 640 has a TR pair at V = 0.470506 / 0.470713 (amplitude 0.469);
    # scipy, on the exact orbit: inside, a complex pair at |mu| = 1.047 (arg 0.18) and its
    # partner at 0.891, product 0.932 = 0.9921 * 0.9396 (Liouville: the coupler's and the
    # follower's moduli outside the interval); just outside it, at V = 0.4704, all inside.
    layout = model.layout
    moduli = {}
    for V, y0 in UPPER_BRANCH.items():
        par = np.zeros(layout.npar)
        for name, value in {**FIXED, "S3": 1e3, "V": V, "PERIOD": 2 * np.pi}.items():
            par[layout.parameter_slot(name)] = value
        y, M, residual = shoot(func, par, np.array(y0), U0)
        assert residual < 1e-9 and abs(y[0] - y0[0]) < 1e-4     # the same orbit, converged
        mu = np.linalg.eigvals(M)
        moduli[V] = np.sort(np.abs(mu))[::-1]
        assert np.all(np.abs(mu.imag) > 1e-3)                    # two complex pairs
    assert moduli[0.4706][0] == pytest.approx(1.047, abs=5e-3)
    assert moduli[0.4704][0] == pytest.approx(0.9926, abs=1e-3)
    assert np.prod(moduli[0.4706]) == pytest.approx(np.prod(moduli[0.4704]), rel=1e-3)
