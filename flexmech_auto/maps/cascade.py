"""Period-doubling cascades: the period-1 curve, the branches born at its flips, theirs,
down to period 2^levels (paper section 4.1.2: "a period doubling cascade near 780 rpm").

At every confirmed period doubling (PD) of a branch of period p crank turns, AUTO
switches to the period-doubled branch (ISW = -1 at the PD label, IPS = 2; AUTO doubles
PERIOD) and continues it (`continuation.run.both_ways`, the driver of every curve and
locus) with DS > 0; the other sign of DS starts the other arm of the pitchfork the flip
is on the doubled orbit, the same orbits shifted by p turns, and runs only where the
first gives nothing.  Each branch goes through the same settling step as a period-1 curve
(`continuation.settle.settle`: every stability change counted from the Floquet
multipliers of the whole period-2p orbit, located by AUTO, confirmed by the
multipliers).  A doubled branch whose flips both lie on its parent (a "bubble") returns
to the parent at its other flip; it is cut there, since AUTO would go on around the same
orbits shifted by p turns.  Each orbit is computed once: a PD that lies on a branch
already found (from its other end) starts nothing new.

A way whose orbits begin to repeat after half their period (`analysis.retrace`: the
branch ran into an orbit of lower period, now traversed twice, at one of that orbit's
flips, or the switch did not take) is cut where they begin, and a branch that does so
from its start is dropped; the reason is recorded (cascade.json "retraced", "dropped").
A change before a way's first saved orbit is re-run from the switch point.

The sequences of successive flips, their Feigenbaum ratios and accumulation speeds, and
the files, are `maps.cascade_record`'s.

On strongly unstable branches (multipliers in the hundreds) a fold is often followed,
within one step and at the same speed to 1e-6, by a flip: past the fold the pair of real
multipliers (+1 and 0.42 at the fold) meets inside the circle, turns complex, and splits
again on the negative axis, one of them leaving through -1.  Both are located and kept.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..analysis.geometry import segment_distances
from ..analysis.resonance import Event, RejectedLabel, ResonanceCurve, slice_run
from ..analysis.retrace import Retrace, half_period_gap, retrace_cut
from ..continuation.constants import AutoConstants, sweep_constants
from ..continuation.curve import DEFAULT_AMP_MAX, compute_curve
from ..continuation.model import Model, prepare_model
from ..continuation.relocate import Restart
from ..continuation.run import Ledger, RunContext, Ways, both_ways, read_run, run_constants, within_stops
from ..continuation.settle import settle
from ..continuation.store import write_curve_outputs
from ..fortfiles import ParseError, read_fort8
from ..progress import Say, quiet, to_stderr
from ..runner import AutoError, AutoInstall, RunResult
from .cascade_record import (FEIGENBAUM_DELTA, Sequence, feigenbaum_sequences, unresolved_changes,  # noqa: F401
                             write_cascade_outputs)

# Collocation intervals per crank turn of the orbit: a period-2^k orbit gets 2^k times
# the period-1 curve's mesh (NTST 40), up to MAX_NTST.
NTST_PER_TURN = 40
MAX_NTST = 320
# A branch passing within this of a flip of its parent (in V, and in the amplitude over
# amp_max) has come back to its parent there; a flip within it of a branch lies on it.
RETURN_TOL = 1e-3
# The sweeps' largest step in V: the default's 0.01, or a 40th of a narrow window.
STEPS_PER_WINDOW = 40
# Points of a branch's start not looked at for its return (its own flip is left out of
# that test, and a period-4 bubble of M = 2, R1 = 0.04 returns after three points).
RETURN_SKIP = 0
# Steps of one branch run (it may also end at the sweep's stops): first
# BRANCH_STEPS_PER_CROSSING times the steps of one crossing of the window at DSMAX, then,
# while a run spends them with nothing cut, BRANCH_NMX_GROWTH times more, up to BRANCH_NMX.
BRANCH_NMX = 1500
BRANCH_STEPS_PER_CROSSING = 1
BRANCH_NMX_GROWTH = 4
# The first step from the flip is DSMAX over this (AUTO lengthens its steps from there):
# the change of the counts from the parent's orbit at the flip (run twice) to the
# branch's first orbit is the branch's birth, not an event, so a flip of the branch
# within a full first step would go unseen (the M = 9.2 rig's period-8 flip at
# V = 0.3374, 1.1e-3 from its birth at 0.33637, within the wide window's first step of
# 0.005).
FIRST_STEP_FRACTION = 16
# Orbits of a branch's run this close to its flip (V, and the amplitude over amp_max) are
# the flip's orbit still, their multiplier near +1 (the parent's -1, squared) on either
# side of the circle: a change of the counts among them is the branch's birth (the M =
# 9.2 rig's period-2 branch on DSMAX / 2: a "fold" between two orbits at V = 0.348054;
# on the wide window, R1 = 0.087, the period-4 branch of the flip at V = 0.281366: eight
# "folds" and "branch points" within 7e-5 of it).  A flip that close to the branch's
# birth is the birth, to the 1e-4 a flip is located to.
BIRTH_TOL = 1e-4
# Newton iterations with a fresh Jacobian on the doubled branches (AUTO's NWTN; its ITNW
# is 7): AUTO's Floquet multipliers come from the last Jacobian it built, and with the
# default NWTN = 3 a step that needs 5 or 6 iterations leaves them off by up to 2.6e-2
# on the period-4 bubble of M = 2, R1 = 0.04 (tests/test_cascade_slider_crank.py);
# with a fresh one each time they match scipy's monodromy to 4e-5, at the same cost.
NEWTON_FULL = 7


@dataclass(frozen=True)
class Branch:
    """One branch of the cascade: periodic orbits of `period` crank turns.

    `number` 0 is the period-1 curve; `parent` the number of the branch whose flip
    `origin` (an Event of the parent) it was switched from; `curve` its points, events
    (confirmed, with counts) and AUTO's raw files; `out` its directory; `way` the run
    it was continued by from the flip (``switch.fw``, or ``switch.bw`` where that one
    gave nothing); `ends_at` the
    parent's flips where it came back to its parent and was cut; `retraced` why a way of
    it was cut where its orbits began to repeat after half their period (or why it was
    dropped); `meets` where a way met an orbit of half its period at no located flip of
    the parent, and ended there."""

    number: int
    period: int
    parent: int | None
    origin: Event | None
    curve: ResonanceCurve
    out: Path
    way: str | None = None
    ends_at: tuple = ()          # the parent's flips the branch came back to (a bubble's far end)
    retraced: tuple = ()         # (run name, reason) of each way cut where it retraces a lower period
    meets: tuple = ()            # (run name, V) of each way cut where it met a lower-period orbit


@dataclass(frozen=True)
class Cascade:
    branches: list[Branch]
    sequences: list[Sequence]
    # (branch, parent, flip): a flip of `parent` that lies on `branch`, found from its other end
    links: list = field(default_factory=list)
    # (parent, flip, period, reason): flips whose doubled "branch" only retraced the parent
    dropped: list = field(default_factory=list)


def _dsmax(V_min: float, V_max: float) -> float:
    """The sweeps' largest step in V: the curves' 0.01, or STEPS_PER_WINDOW of a narrow window."""
    return min(0.01, (V_max - V_min) / STEPS_PER_WINDOW)


def _ntst(period: int) -> int:
    return min(NTST_PER_TURN * period, MAX_NTST)


def _near(curve: ResonanceCurve, V: float, amplitude: float, amp_scale: float, tol: float) -> int | None:
    """The first point of `curve` after which its polyline passes within `tol` of (V,
    amplitude), V as it is (non-dimensional, of order 1) and the amplitude over
    `amp_scale`: a test of the polyline, not of its points, so that it holds for any
    step; None where it does not pass there."""
    x, y = np.asarray(curve.V, float), np.asarray(curve.amplitude, float) / amp_scale
    hit = np.flatnonzero(segment_distances(x, y, (V, amplitude / amp_scale)) <= tol)
    return int(hit[0]) if len(hit) else None


def _returns(run: ResonanceCurve, flips: list[Event], amp_scale: float, skip: int) -> tuple[int, Event] | None:
    """The last point (after the first `skip`) before the branch meets a flip of its
    parent: the branch has come back to its parent there, and beyond it AUTO runs on
    along the parent's orbits, doubled."""
    hits = []
    for e in flips:
        k = _near(slice_run(run, skip, len(run.V)), e.V, e.amplitude, amp_scale, RETURN_TOL)
        if k is not None:
            hits.append((skip + k, e))       # the step's start: its end is the parent's orbit again
    return min(hits, key=lambda h: h[0]) if hits else None


def saved_gaps(run: ResonanceCurve, solutions: Path) -> list[tuple[int, float]]:
    """(index in `run`, `half_period_gap`) of every orbit of the solutions file that is a
    point of the run; none where the file cannot be read."""
    try:
        saved = read_fort8(solutions, allow_empty=True)
    except (OSError, ParseError):
        return []
    out = []
    for sol in saved:
        hits = np.flatnonzero(run.point == sol.point)
        if len(hits):
            out.append((int(hits[0]), half_period_gap(sol.t, sol.u, sol.header.NCOL)))
    return out


@dataclass(frozen=True)
class Cut:
    """What the cut rule of a doubled branch's run noted: the parent's flip it returned
    to (or None), and where it began to retrace a lower period (or None)."""

    returned: Event | None = None
    retrace: Retrace | None = None


def _switch_cut(parent: "Branch", flip: Event, amp_scale: float, restart: Path, dropped: dict):
    """The cut rule of a doubled branch as a reader: the run within the sweep's stops,
    less its first point, cut where its orbits begin to repeat after half their period
    (`analysis.retrace`) and where it returns to its parent; with a `Cut` saying which.
    None for a run that retraces from its start (the switch did not take): its `Retrace`
    goes into `dropped` under the run's name.

    A run that spent its NMX steps with nothing cut is run again from `restart` with
    BRANCH_NMX_GROWTH times the steps, up to BRANCH_NMX, under the same name (AUTO takes
    the same steps, so the files are the longer run's): most branches end within a few
    crossings of the window, and past a return AUTO would run on along orbits already
    found for the rest of a long budget."""

    def cut(ctx: RunContext, result: RunResult, constants: AutoConstants):
        whole = read_run(ctx, result)
        run = within_stops(whole, constants)
        stopped = len(run.V) < len(whole.V)
        # the first point is the parent's orbit at its flip, run twice: its multipliers are
        # the parent's squared (its -1 now a second +1), and the change from it to the next
        # orbit is the branch's birth, not an event of the branch
        run = slice_run(run, 1, len(run.V))
        # and so are the orbits the first short steps find still at the flip (their
        # multiplier near +1, the parent's -1 squared, on either side of the circle)
        run = slice_run(run, _leaves(run, flip, amp_scale, BIRTH_TOL), len(run.V))
        # the orbits still next to the flip are the parent's, doubled, to within the gap
        # of their birth: the test starts where the run has left the flip
        away = _leaves(run, flip, amp_scale, RETURN_TOL)
        retrace = retrace_cut(run, [(k, g) for k, g in saved_gaps(run, result.s) if k >= away]) if len(run.V) else None
        # its own flip left out: near it the branch is still its parent's orbit, doubled;
        # a return up to the first orbit that repeats after half its period ends the branch
        parent_flips = [e for e in parent.curve.events if e.type == "PD" and e is not flip]
        limit = len(run.V) if retrace is None else retrace.at + 1
        back = _returns(slice_run(run, 0, limit), parent_flips, amp_scale, skip=RETURN_SKIP)
        if back is not None:
            k, returned = back
            ctx.tell(f"  {result.name} returns to its parent at the flip at V = {returned.V:.6g}: cut there")
            keep = k + 1 if retrace is None else min(k + 1, max(retrace.keep, 1))
            return (slice_run(run, 0, keep), Cut(returned, retrace)), True
        if retrace is not None:
            ctx.tell(f"  {result.name}: {retrace.reason}; " + ("cut there" if retrace.keep >= 2 else "dropped"))
            run = slice_run(run, 0, retrace.keep)
        if len(run.V) < 2:
            if retrace is not None:
                dropped[result.name] = retrace
            return None, True
        ran_out = not stopped and retrace is None and len(whole.point) and int(whole.point.max()) >= constants.NMX
        return (run, Cut(None, retrace)), not ran_out

    def read(ctx: RunContext, result: RunResult, constants: AutoConstants):
        got, done = cut(ctx, result, constants)
        while not done and constants.NMX < BRANCH_NMX:
            constants = constants.with_(NMX=min(BRANCH_NMX, BRANCH_NMX_GROWTH * constants.NMX))
            ctx.tell(f"  {result.name} spent its steps with nothing cut: again with NMX = {constants.NMX}")
            result = run_constants(ctx, constants, result.name, restart=restart)
            got, done = cut(ctx, result, constants)
        return got

    return read


def _leaves(run: ResonanceCurve, flip: Event, amp_scale: float, tol: float) -> int:
    """The first point of a doubled branch's run farther than `tol` from the flip it was
    born at (V, and the amplitude over `amp_scale`); len(run.V) where none is."""
    d = np.hypot(run.V - flip.V, (run.amplitude - flip.amplitude) / amp_scale)
    far = np.flatnonzero(d > tol)
    return int(far[0]) if len(far) else len(run.V)


AT_FLIP = ("the multiplier at +1 of the flip the branch is born at or returns to (the parent's -1, squared), "
           "not a fold or branch point of the branch: within RETURN_TOL of that flip")


def at_its_flips(curve: ResonanceCurve, flips: list, amp_scale: float) -> ResonanceCurve:
    """The branch without the folds and branch points (events, and +1 changes left
    unresolved) within RETURN_TOL of the flips it is born at or returns to, rejected
    (AT_FLIP): there the doubled orbit's multiplier is at +1, and on a strongly unstable
    branch its side of the circle is beyond the multipliers' accuracy (the wide window's
    period-4 branch of the flip at V = 0.281366: eight such labels within 7e-5 of it; its
    period-8 branch of V = 0.336231: a fold and a branch point at its parent's flip)."""
    def near(V, a):
        return any(np.hypot(V - f.V, (a - f.amplitude) / amp_scale) <= RETURN_TOL for f in flips)

    plus_one = [e for e in curve.events if e.type in ("LP", "BP") and near(e.V, e.amplitude)]
    gone = [u for u in curve.unresolved if u.kind in ("LP", "BP") and near(u.V[0], u.amplitude[0])
            and near(u.V[1], u.amplitude[1])]
    if not plus_one and not gone:
        return curve
    rejected = [RejectedLabel.of(e, AT_FLIP) for e in plus_one] + [
        RejectedLabel(u.kind, u.V[0], u.amplitude[0], u.source, 0, AT_FLIP + " (a change of the counts)") for u in gone]
    return curve.with_events([e for e in curve.events if all(e is not x for x in plus_one)],
                             list(curve.rejected) + rejected, [u for u in curve.unresolved if u not in gone])


def doubled_branch(model: Model, params: dict, parent: Branch, flip: Event, number: int, where: Path,
                   V_min: float, V_max: float, amp_max: float, say: Say, workers: int | None = None
                   ) -> tuple[Branch | None, int, str | None]:
    """The branch of period 2p born at the flip `flip` of `parent` (period p), continued
    from it (its re-runs `workers` at a time), written to `where`; the AUTO runs it took;
    and, for a branch dropped because its orbits only retrace the parent's, why.  None
    where AUTO could not switch there or the switch did not take."""
    period = 2 * parent.period
    raw = where / "raw"
    raw.mkdir(parents=True, exist_ok=True)
    amp_scale = amp_max
    dsmax = _dsmax(V_min, V_max)
    c_base = sweep_constants(model.layout, model.continuation, V_min, V_max, amp_max, irs=flip.label).with_(
        NTST=_ntst(period), NMX=min(BRANCH_NMX, int(BRANCH_STEPS_PER_CROSSING * (V_max - V_min) / dsmax) + 1),
        DSMAX=dsmax, DS=dsmax / FIRST_STEP_FRACTION, NWTN=NEWTON_FULL)
    # each branch has its own budget of re-runs, run `workers` at a time (one per core)
    ctx = RunContext(model, params, raw, say, Ledger(), workers=workers, turns=period)
    switch = Restart(Path(parent.curve.raw[f"s.{flip.source}"]), flip.label, {"ISW": -1})
    dropped: dict = {}

    def way(sign: int):
        [w] = both_ways(ctx, Ways(
            c_base.with_(IRS=flip.label, ISW=-1), switch.solutions, {+1: "switch.fw", -1: "switch.bw"}, signs=(sign,),
            read=_switch_cut(parent, flip, amp_scale, switch.solutions, dropped),
            # a change before the run's first saved orbit is re-run from the switch point
            settle=lambda ctx, run, result, c: settle(ctx, run, result, c.with_(ISW=1), seed=switch),
            what="branch", failures=(AutoError,)))
        return w

    # The two signs of DS at the flip start the two arms of the pitchfork the flip is on
    # the doubled orbit: one orbit, shifted by p turns (the M = 9.2 rig's branches: both
    # ways the same speeds, the second never kept).  The second runs only where the first
    # gives nothing.
    ways = [way(+1)]
    if ways[0] is None:
        ways = [way(-1)]
    own = ctx.ledger
    if ways[0] is None:
        reason = "; ".join(f"{name}: {r.reason}" for name, r in sorted(dropped.items()))
        ctx.tell(f"  branch {number}: " + (f"dropped, it only retraces its parent ({reason})" if dropped
                                           else "AUTO could not switch at the flip"))
        return None, own.runs, reason or None
    ends = tuple(w.note.returned for w in ways if w.note.returned is not None)
    curve = at_its_flips(ways[0].run, [flip, *ends], amp_scale)
    curve = replace(curve, raw=own.raw_files(raw))
    write_curve_outputs(curve, where, continuation=model.continuation, amplitude=model.amplitude,
                        origin=model.entry.spec.origin, conventions=model.conventions,
                        request={"period": period, "parent": parent.number, "flip_V": flip.V}, cost=own.cost())
    # a way cut where it went on along a lower-period orbit; one that only met such an
    # orbit (a bubble's far end, its parent's flip unlocated or a grandparent's) ended there
    # (where it returned to its parent first, that is where it ends)
    cut_by = [w for w in ways if w.note.retrace is not None and w.note.returned is None]
    retraced = tuple((w.name, w.note.retrace.reason) for w in cut_by if w.note.retrace.stretch) \
        + tuple((name, r.reason) for name, r in sorted(dropped.items()))
    meets = tuple((w.name, w.note.retrace.V) for w in cut_by if not w.note.retrace.stretch)
    branch = Branch(number, period, parent.number, flip, curve, where, ways[0].name, ends, retraced, meets)
    return branch, own.runs, None


def compute_cascade(name: str, values: dict, V_min: float, V_max: float, out: str | os.PathLike, *,
                    levels: int = 3, amp_max: float = DEFAULT_AMP_MAX, install: AutoInstall | None = None,
                    progress: Say | None = to_stderr, workers: int | None = None) -> Cascade:
    """The period-1 curve of catalog model `name` and its period-doubled branches down to
    period 2^levels, in `out` (``period1/``, ``branchN_periodP/``, ``events.json``,
    ``cascade.json``).

    Raises
    ------
    ValueError
        For a parameter outside its range, or levels outside 1..5.
    """
    if isinstance(levels, bool) or not isinstance(levels, int) or not 1 <= levels <= 5:
        raise ValueError(f"levels must be an integer from 1 to 5 (period 2 to 32), got {levels!r}")
    say = progress or quiet
    wall = time.perf_counter()
    out = Path(out)
    install = install or AutoInstall.locate()
    dsmax = _dsmax(V_min, V_max)
    base = compute_curve(name, values, V_min, V_max, out / "period1", amp_max=amp_max, install=install,
                         progress=progress, workers=workers,
                         sweep_overrides={"DSMAX": dsmax, "DS": dsmax} if dsmax < 0.01 else None)
    model = prepare_model(name, install)
    params = model.parameters.validate(dict(values))
    amp_scale = amp_max
    branches = [Branch(0, 1, None, None, base, out / "period1")]
    queue = [(branches[0], e) for e in base.events if e.type == "PD"]
    links, dropped, runs = [], [], 0
    while queue:
        parent, flip = queue.pop(0)
        period = 2 * parent.period
        if period > 2 ** levels:
            continue
        known = next((b for b in branches if b.period == period
                      and (any(flip is e for e in b.ends_at)
                           or _near(b.curve, flip.V, flip.amplitude, amp_scale, RETURN_TOL) is not None)), None)
        if known is not None:
            say(f"[{name}] the flip at V = {flip.V:.6g} (period {parent.period}) lies on branch {known.number}: "
                f"not continued again")
            links.append((known.number, parent.number, flip))
            continue
        number = len(branches)
        say(f"[{name}] branch {number}: period {period}, from the flip at V = {flip.V:.6g} of branch {parent.number}")
        branch, cost, why = doubled_branch(model, params, parent, flip, number, out / f"branch{number}_period{period}",
                                           V_min, V_max, amp_max, say, workers)
        runs += cost
        if branch is None:
            if why is not None:
                dropped.append((parent.number, flip, period, why))
            continue
        branches.append(branch)
        curve = branch.curve
        say(f"[{name}]   branch {number}: {len(curve.V)} points, " + ", ".join(
            f"{e.type} at V = {e.V:.6g}" for e in curve.events) + ("" if curve.events else "no events"))
        queue += [(branch, e) for e in curve.events if e.type == "PD"]
    sequences = feigenbaum_sequences(branches, links)
    write_cascade_outputs(branches, sequences, links, out, cost={"seconds": time.perf_counter() - wall,
                                                                 "auto_runs": runs}, dropped=dropped)
    say(f"[{name}] {len(branches)} branches (periods {sorted({b.period for b in branches})}), "
        f"{len(sequences)} sequences of flips; {runs} AUTO runs for the branches, the call "
        f"{time.perf_counter() - wall:.1f} s")
    return Cascade(branches, sequences, links, dropped)
