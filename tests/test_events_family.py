"""Every event of a fixed, seeded family of curves checked on its own (issue 9).

The full family: 20 slider-cranks drawn with numpy.random.default_rng(SEED) -- M
log-uniform in [0.5, 10], mu1 in [0.02, 0.15], R1 in [0.01, 0.3], F in [-0.05, 0.03], V in
[0.1, 1.35] -- then 5 four-bars from the same generator: R1 in [0.01, 0.12], R3 in [0.5,
1], R4 in [0.7, 1.1] (around the paper's 0.7 and 0.9), M log-uniform in [1, 4], mu1 in
[0.01, 0.05], V in [0.2, 1.35]; a draw `validate` refuses (a four-bar that is no Grashof
crank-rocker or cannot assemble) is drawn again.  Values are rounded to 4 decimals so
that a case can be re-run by hand from its test id.  And the issue's own reproducer,
slider-crank M = 5, mu1 = 0.05, R1 = 0.1, F = 0, with the default amp_max = 0.5.

By default (`make test`) the file checks five cases of that draw, chosen for the corners
they cover, with the same ids and values as in the full family, and the reproducer: 6
curves.  DEFAULT names them: sc00 (M = 6.78, F > 0: 11 events, the longest fine run, a
fold and a flip 2e-7 apart in V), sc02 (a light slider, M = 0.54, with F < 0), sc03 (a
light slider, M = 0.51, at R1 = 0.295 near the top of the range), sc07 (low damping,
mu1 = 0.032, F < 0: the most events, 12) and fb00 (a four-bar, mu1 = 0.036).
FLEXMECH_EVENTS_FAMILY=full checks all 26 (a verification run: 265 CPU-s of jobs, where
the first 8 slider-cranks, 2 four-bars and the reproducer took 121 of them).

The family's curves stop at AMP_MAX = 0.3 instead of 0.5: the fine runs dominate the cost,
and below 0.3 they take 40 % less time (measured when they were DSMAX/10 runs); the
reproducer keeps 0.5.

For each parameter set, once (module fixture, the cases spread over a process pool):

* the curve with the pipeline's defaults (`base`: DSMAX 0.01, NTST 40) and with FINE
  sweep constants (DSMAX/4 = 0.0025, NTST 80; the re-runs scale from them): their events
  agree one to one, by type, in order of V, within V_TOL = 1e-4.  An event's V is
  AUTO's Newton solution of its test function on the mesh, so the mesh matters more than
  the step: over the default family the base and fine runs differ by at most 7.2e-6 in V
  (sc06), and the fine run agrees with a DSMAX/10 one within 8e-7 (issue9, fb04).  The
  check fails on a coarser curve: issue9 on NTST 20 misses two folds (V = 0.2131 and
  0.3012) and leaves 9 changes unresolved.
  Only events inside the comparison domain count (V_min < V < V_max and amplitude <
  amp_max on the curve that has it); an event left without a partner is excused only at
  the domain's edge -- within V_TOL of V_min or V_max, or within EDGE_AMP = 1e-3 of
  amp_max (matched events differ in amplitude by at most 1.1e-4: the amplitude is a
  maximum over the mesh) -- where the other run may stop just short of it;
* neither curve has an unresolved stability change;
* every event of the base curve: AUTO's orbits one step h either side of it (see
  tests/floquet_sides.py for the choice of h) have monodromy matrices, integrated by
  scipy from the same compiled FUNC, whose multipliers outside the unit circle, counted
  by side, equal AUTO's counts there; between the two sides the counts change by exactly
  one crossing (`stability.crossings`), of the event's kind; and both side orbits lie
  nearer the event than half its distance (in V and amplitude) to any other event, so
  the step passes no other one.
"""
from __future__ import annotations

import math
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context

import numpy as np
import pytest
from floquet_sides import CaseResult, library, run_curve, run_sides

from flexmech_auto.analysis import stability
from flexmech_auto.analysis.stability import LABEL_TOL, Counts
from flexmech_auto.catalog import catalog_entry
from flexmech_auto.continuation.curve import DEFAULT_AMP_MAX

pytestmark = [pytest.mark.auto, pytest.mark.slow]

SEED = 9                  # the number
AMP_MAX = 0.3
# The sweep's DSMAX 0.01 / 4 on twice its mesh, the sweep's NMX and NPR scaled with it
# (the same number of V steps and labels every 0.05 of arclength).
FINE = {"DSMAX": 0.0025, "NTST": 80, "NMX": 12000, "NPR": 20}
FINE_TEXT = "DSMAX/4, NTST 80"
V_TOL = 1e-4
EDGE_AMP = 1e-3
# The same event twice: same type, V within V_TOL and amplitude within this, relative.
DUPLICATE_AMP = 1e-3
WORKERS = min(2, os.cpu_count() or 1)


@dataclass(frozen=True)
class Case:
    name: str
    model: str
    values: dict
    V_min: float
    V_max: float
    amp_max: float = AMP_MAX

    @property
    def id(self) -> str:
        return f"{self.name}-" + ",".join(f"{k}={v:g}" for k, v in self.values.items())


def _mechanism(name: str):
    entry = catalog_entry(name)
    return entry.build(**entry.kwargs)


def draw_family(seed: int = SEED, n_slider_crank: int = 20, n_four_bar: int = 5) -> list[Case]:
    """The family, the same on every run (one generator, slider-cranks first)."""
    rng = np.random.default_rng(seed)
    log_uniform = lambda lo, hi: float(np.exp(rng.uniform(np.log(lo), np.log(hi))))
    cases = []
    for model, n, draw, V_range in (
            ("slider_crank", n_slider_crank,
             lambda: {"M": log_uniform(0.5, 10.0), "mu1": rng.uniform(0.02, 0.15), "R1": rng.uniform(0.01, 0.3),
                      "F": rng.uniform(-0.05, 0.03)}, (0.1, 1.35)),
            ("four_bar", n_four_bar,
             lambda: {"R1": rng.uniform(0.01, 0.12), "R3": rng.uniform(0.5, 1.0), "R4": rng.uniform(0.7, 1.1),
                      "M": log_uniform(1.0, 4.0), "mu1": rng.uniform(0.01, 0.05)}, (0.2, 1.35))):
        mechanism = _mechanism(model)
        prefix = {"slider_crank": "sc", "four_bar": "fb"}[model]
        k = 0
        while k < n:
            values = {name: round(float(v), 4) for name, v in draw().items()}
            try:
                mechanism.validate(values)
            except ValueError:
                continue                 # deterministic: the next draw of the same generator
            cases.append(Case(f"{prefix}{k:02d}", model, values, *V_range))
            k += 1
    return cases


REPRODUCER = Case("issue9", "slider_crank", {"M": 5.0, "mu1": 0.05, "R1": 0.1, "F": 0.0}, 0.1, 1.35, DEFAULT_AMP_MAX)
# The default family: cases of the full draw (ids and values kept), for their corners.
DEFAULT = ("sc00", "sc02", "sc03", "sc07", "fb00")
FAMILY_ENV = "FLEXMECH_EVENTS_FAMILY"


def family_cases(size: str) -> list[Case]:
    """The cases checked: `size` "full" (all of `draw_family`) or "" (those DEFAULT names);
    the reproducer in both."""
    if size not in ("", "full"):
        raise ValueError(f"{FAMILY_ENV} must be 'full' or unset, not {size!r}")
    drawn = draw_family()
    if size == "":
        drawn = [c for c in drawn if c.name in DEFAULT]
    return drawn + [REPRODUCER]


CASES = family_cases(os.environ.get(FAMILY_ENV, ""))
SLIDER_CRANK = [c for c in CASES if c.model == "slider_crank"]
FOUR_BAR = [c for c in CASES if c.model == "four_bar"]
ids = lambda case: case.id


@pytest.fixture(scope="module")
def family(auto_install, tmp_path_factory):
    """{case name: floquet_sides.CaseResult}: base curve, fine curve, side checks.

    Jobs for a process pool of WORKERS: every fine curve first (the longest), then every
    base curve, and each base curve's side checks as soon as it is done."""
    out = tmp_path_factory.mktemp("events_family")
    libs = {m: str(library(m, out / "lib", auto_install)) for m in sorted({c.model for c in CASES})}
    root = str(auto_install.root)
    start = time.perf_counter()
    curves, sides, errors = {}, {}, {c.name: [] for c in CASES}
    seconds, cpu = {c.name: {} for c in CASES}, {c.name: {} for c in CASES}
    # forkserver, not fork: this process may have threads (numpy's BLAS, earlier tests'),
    # and a fork of a threaded process may deadlock (Python >= 3.12 warns of it); the jobs
    # are module-level functions of floquet_sides, importable in a fresh worker
    with ProcessPoolExecutor(max_workers=WORKERS, mp_context=get_context("forkserver")) as pool:
        jobs = {}
        for which, overrides in (("fine", FINE), ("base", None)):
            for c in CASES:
                jobs[pool.submit(run_curve, c.model, c.values, c.V_min, c.V_max, c.amp_max, overrides,
                                 str(out / c.name / which), root)] = (c, which)
        while jobs:
            done = next(as_completed(jobs))
            case, which = jobs.pop(done)
            if which == "sides":
                sides[case.name], seconds[case.name]["sides"], cpu[case.name]["sides"] = done.result()
                continue
            curve, seconds[case.name][which], cpu[case.name][which], error = done.result()
            curves[case.name, which] = curve
            if error:
                errors[case.name].append(f"{which} curve: {error}")
            elif which == "base":
                jobs[pool.submit(run_sides, case.model, curve.events, str(out / case.name / "base" / "raw"),
                                 libs[case.model], str(out / case.name / "sides"), (case.V_min, case.V_max),
                                 root)] = (case, "sides")
    results = {c.name: CaseResult(c.name, curves[c.name, "base"], curves[c.name, "fine"], sides.get(c.name, ()),
                                  seconds[c.name], cpu[c.name], "\n".join(errors[c.name])) for c in CASES}
    total_cpu = sum(sum(v.values()) for v in cpu.values())
    print(f"\nevents family ({os.environ.get(FAMILY_ENV) or 'default'}): {len(CASES)} cases in "
          f"{time.perf_counter() - start:.1f} s on {WORKERS} workers, {total_cpu:.0f} CPU-s in the jobs ({out})")
    for c in CASES:
        print("  " + _summary(c, results[c.name]))
    return results


def _summary(case: Case, result) -> str:
    if result.error:
        return f"{case.id}: ERROR {result.error.splitlines()[0]}"
    pairs, only_base, only_fine = match_events(case, result.base, result.fine)
    worst_dV = max((abs(a.V - b.V) for a, b in pairs), default=0.0)
    worst_check = max((e.check_distance for e in result.base.events), default=0.0)
    found = [s for s in result.sides if not s.error]
    agree = sum(s.minus.auto_counts == s.minus.scipy_counts and s.plus.auto_counts == s.plus.scipy_counts
                for s in found)
    difference = max((max(s.minus.difference, s.plus.difference) for s in found), default=0.0)
    h = max((s.h for s in found), default=0.0)
    secs = ", ".join(f"{k} {v:.1f} s ({result.cpu.get(k, 0.0):.1f} CPU-s)" for k, v in result.seconds.items())
    return (f"{case.id}: {len(result.base.events)} events (fine {len(result.fine.events)}), {len(pairs)} matched, "
            f"worst |dV| {worst_dV:.1e}, unmatched {len(only_base)}/{len(only_fine)}, unresolved "
            f"{len(result.base.unresolved)}/{len(result.fine.unresolved)}, worst check_distance {worst_check:.1e}, "
            f"scipy agrees on {agree}/{len(result.sides)} (largest step {h:.2g}, AUTO - scipy {difference:.1e}); {secs}")


def _result(family, case: Case):
    result = family[case.name]
    assert not result.error, f"{case.id}: {result.error}"
    return result


# -- one to one against the finer run -------------------------------------------------

def _kind(event_type: str) -> str:
    """The crossing an event makes: folds and branch points both cross +1."""
    return "LP" if event_type in ("LP", "BP") else event_type


def comparable(case: Case, event) -> bool:
    return case.V_min < event.V < case.V_max and event.amplitude < case.amp_max


def at_edge(case: Case, event) -> bool:
    """Right at the comparison domain's edge, where the other run may stop short of it."""
    return (min(event.V - case.V_min, case.V_max - event.V) <= V_TOL
            or case.amp_max - event.amplitude <= EDGE_AMP)


def match_events(case: Case, base, fine):
    """Events of the two curves paired by type in order of V, a pair within V_TOL:
    (pairs, base events without a partner, fine events without one)."""
    pairs, only_base, only_fine = [], [], []
    for kind in sorted({e.type for e in base.events + fine.events}):
        b = sorted((e for e in base.events if e.type == kind and comparable(case, e)), key=lambda e: e.V)
        f = sorted((e for e in fine.events if e.type == kind and comparable(case, e)), key=lambda e: e.V)
        i = j = 0
        while i < len(b) or j < len(f):
            if i < len(b) and j < len(f) and abs(b[i].V - f[j].V) <= V_TOL:
                pairs.append((b[i], f[j]))
                i, j = i + 1, j + 1
            elif j >= len(f) or (i < len(b) and b[i].V < f[j].V):
                only_base.append(b[i])
                i += 1
            else:
                only_fine.append(f[j])
                j += 1
    return pairs, only_base, only_fine


def _describe(event, other_curve) -> str:
    """An event without a partner, and what the other curve has near it."""
    near = [u for u in other_curve.unresolved
            if min(u.V) - V_TOL <= event.V <= max(u.V) + V_TOL and _kind(u.kind) == _kind(event.type)]
    rejected = [r for r in other_curve.rejected if r.type == event.type and abs(r.V - event.V) <= V_TOL]
    text = (f"{event.type} at V = {event.V:.7f}, amplitude {event.amplitude:.4f} (run {event.source}, "
            f"check_distance {event.check_distance:.1e})")
    if near:
        text += f"; the other curve lists it unresolved: {near[0].reason}"
    if rejected:
        text += f"; the other curve rejected a label there: {rejected[0].reason}"
    return text


def _check_same_events(family, case: Case):
    result = _result(family, case)
    pairs, only_base, only_fine = match_events(case, result.base, result.fine)
    missing = [e for e in only_base if not at_edge(case, e)]
    extra = [e for e in only_fine if not at_edge(case, e)]
    assert all(abs(a.V - b.V) <= V_TOL for a, b in pairs)
    assert not missing and not extra, (
        f"{case.id}: the finer run ({FINE_TEXT}) does not give the same events:\n"
        + "".join(f"  only in the base curve: {_describe(e, result.fine)}\n" for e in missing)
        + "".join(f"  only in the finer curve: {_describe(e, result.base)}\n" for e in extra))


@pytest.mark.parametrize("case", SLIDER_CRANK, ids=ids)
def test_slider_crank_finer_run_finds_the_same_events(family, case):
    _check_same_events(family, case)


@pytest.mark.parametrize("case", FOUR_BAR, ids=ids)
def test_four_bar_finer_run_finds_the_same_events(family, case):
    _check_same_events(family, case)


# -- nothing unresolved ---------------------------------------------------------------

def _check_nothing_unresolved(family, case: Case):
    result = _result(family, case)
    lines = []
    for which, curve in (("base", result.base), ("fine", result.fine)):
        seen = {}
        for u in curve.unresolved:
            key = (u.kind, tuple(round(v, 9) for v in u.V))
            seen.setdefault(key, []).append(u)
        for (kind, V), us in seen.items():
            lines.append(f"  {which}: {kind} between V = {V[0]:.9g} and {V[1]:.9g}, counts {us[0].counts_before} -> "
                         f"{us[0].counts_after} (listed {len(us)} times, first by {us[0].source}): {us[0].reason}")
    assert not lines, f"{case.id}: unresolved stability changes:\n" + "\n".join(lines)


@pytest.mark.parametrize("case", SLIDER_CRANK, ids=ids)
def test_slider_crank_curve_leaves_no_stability_change_unresolved(family, case):
    _check_nothing_unresolved(family, case)


@pytest.mark.parametrize("case", FOUR_BAR, ids=ids)
def test_four_bar_curve_leaves_no_stability_change_unresolved(family, case):
    _check_nothing_unresolved(family, case)


# -- scipy monodromy either side of every event ---------------------------------------

def _check_sides(family, case: Case):
    result = _result(family, case)
    events = result.base.events
    assert len(result.sides) == len(events)
    problems = []
    for k, (event, side) in enumerate(zip(events, result.sides)):
        where = f"{event.type} at V = {event.V:.7f}, amplitude {event.amplitude:.4f} (run {event.source})"
        if side.error:
            problems.append(f"{where}: {side.error}")
            continue
        for name, s in (("DS < 0", side.minus), ("DS > 0", side.plus)):
            if s.auto_counts != s.scipy_counts:
                problems.append(f"{where}, side {name} (h = {side.h:g}, V = {s.V:.8f}): AUTO counts "
                                f"{Counts(*s.auto_counts)}, scipy {Counts(*s.scipy_counts)}; multipliers AUTO "
                                f"{np.round(s.auto_multipliers, 5)}, scipy {np.round(s.scipy_multipliers, 5)}")
        minus, plus = Counts(*side.minus.auto_counts), Counts(*side.plus.auto_counts)
        crossed = stability.crossings(minus, plus)
        if [c[0] for c in crossed] != [_kind(event.type)]:
            problems.append(f"{where}: counts {minus} (DS < 0) and {plus} (DS > 0, h = {side.h:g}) make the "
                            f"crossings {crossed}, not one {_kind(event.type)}")
        others = [o for j, o in enumerate(events) if j != k and o.piece == event.piece]
        nearest = min((math.hypot(o.V - event.V, o.amplitude - event.amplitude) for o in others), default=math.inf)
        reach = max(math.hypot(s.V - event.V, s.amplitude - event.amplitude) for s in (side.minus, side.plus))
        if not reach < nearest / 2:
            problems.append(f"{where}: a side orbit (h = {side.h:g}) lies {reach:.2g} from it, the nearest other "
                            f"event {nearest:.2g}: the step may pass another event")
    assert not problems, f"{case.id}:\n  " + "\n  ".join(problems)


@pytest.mark.parametrize("case", SLIDER_CRANK, ids=ids)
def test_slider_crank_events_cross_the_unit_circle_in_scipy_monodromy(family, case):
    _check_sides(family, case)


@pytest.mark.parametrize("case", FOUR_BAR, ids=ids)
def test_four_bar_events_cross_the_unit_circle_in_scipy_monodromy(family, case):
    _check_sides(family, case)


# -- each event once, on its critical multiplier --------------------------------------

def _duplicates(curve) -> list:
    out = []
    for i, a in enumerate(curve.events):
        for b in curve.events[i + 1:]:
            if (a.type == b.type and abs(a.V - b.V) <= V_TOL
                    and abs(a.amplitude - b.amplitude) <= DUPLICATE_AMP * max(a.amplitude, b.amplitude)):
                out.append(f"{a.type} at V = {a.V:.7f} ({a.source}) and V = {b.V:.7f} ({b.source})")
    return out


def _check_each_event_once(family, case: Case):
    result = _result(family, case)
    assert _duplicates(result.base) == [] and _duplicates(result.fine) == []


def _check_on_critical_multiplier(family, case: Case):
    result = _result(family, case)
    far = [f"{e.type} at V = {e.V:.7f}: {e.check_distance:.3g}" for e in result.base.events + result.fine.events
           if not e.check_distance <= LABEL_TOL]
    assert far == [], far


@pytest.mark.parametrize("case", SLIDER_CRANK, ids=ids)
def test_slider_crank_curve_lists_each_event_once(family, case):
    _check_each_event_once(family, case)


@pytest.mark.parametrize("case", FOUR_BAR, ids=ids)
def test_four_bar_curve_lists_each_event_once(family, case):
    _check_each_event_once(family, case)


@pytest.mark.parametrize("case", SLIDER_CRANK, ids=ids)
def test_slider_crank_events_sit_on_their_critical_multiplier(family, case):
    _check_on_critical_multiplier(family, case)


@pytest.mark.parametrize("case", FOUR_BAR, ids=ids)
def test_four_bar_events_sit_on_their_critical_multiplier(family, case):
    _check_on_critical_multiplier(family, case)


# -- the reproducer -----------------------------------------------------------

def test_slider_crank_m5_mu005_r01_flips_between_v061_and_v062(family):
    # Issue 9: the period doubling near V = 0.615 that a coarse step can step over.
    result = _result(family, REPRODUCER)
    assert any(0.61 < e.V < 0.62 for e in result.base.events_of("PD"))
    assert all(e.check_distance <= 1e-2 for e in result.base.events)
    assert _duplicates(result.base) == []
    assert result.base.unresolved == []
