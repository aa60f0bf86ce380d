"""Period-doubling cascades: the period-1 curve, the branches born at its flips, theirs,
down to period 2^levels (paper section 4.1.2: "a period doubling cascade near 780 rpm").

At every confirmed period doubling (PD) of a branch of period p crank turns, AUTO
switches to the period-doubled branch (ISW = -1 at the PD label, IPS = 2; AUTO doubles
PERIOD) and continues it both ways (`continuation.run.both_ways`, the driver of every
curve and locus).  Each branch goes through the same settling step as a period-1 curve
(`continuation.settle.settle`: every stability change counted from the Floquet
multipliers of the whole period-2p orbit, located by AUTO, confirmed by the
multipliers).  A doubled branch whose flips both lie on its parent (a "bubble") returns
to the parent at its other flip; it is cut there, since AUTO would go on around the same
orbits shifted by p turns.  Each orbit is computed once: a PD that lies on a branch
already found (from its other end) starts nothing new, and the second way from a PD,
which is the first way's orbits shifted by p turns, is kept only where it is not.

For each sequence of successive flips V_1 (period 1 -> 2), V_2 (2 -> 4), ..., the
Feigenbaum ratios delta_k = (V_k - V_{k-1}) / (V_{k+1} - V_k) and the accumulation speed
V_inf = V_n + (V_n - V_{n-1}) / (delta - 1) (with the last measured delta, or Feigenbaum's
4.669 when one ratio cannot be formed) estimate where the periodic orbits give way to
chaos; a line whose flips close in on one speed is a cascade proper (`Sequence.converging`).

On strongly unstable branches (multipliers in the hundreds) a fold is often followed,
within one step and at the same speed to 1e-6, by a flip: past the fold the pair of real
multipliers (+1 and 0.42 at the fold) meets inside the circle, turns complex, and splits
again on the negative axis, one of them leaving through -1.  Both are located and kept.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..analysis.geometry import segment_distances
from ..analysis.resonance import Event, ResonanceCurve, join_runs, slice_run
from ..atomic import write_text_atomic
from ..continuation.constants import AutoConstants, sweep_constants
from ..continuation.curve import DEFAULT_AMP_MAX, compute_curve
from ..continuation.model import Model, prepare_model
from ..continuation.run import Ledger, RunContext, Ways, both_ways, read_run, within_stops
from ..continuation.settle import settle
from ..continuation.store import write_curve_outputs
from ..progress import Say, quiet, to_stderr
from ..runner import AutoError, AutoInstall, RunResult

FEIGENBAUM_DELTA = 4.669201609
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
# Steps of one branch run (it may also end at the sweep's stops).
BRANCH_NMX = 1500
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
    (confirmed, with counts) and AUTO's raw files; `out` its directory; `both_ways`
    whether the second way from the flip found orbits the first had not; `ends_at` the
    parent's flips where it came back to its parent and was cut."""

    number: int
    period: int
    parent: int | None
    origin: Event | None
    curve: ResonanceCurve
    out: Path
    both_ways: bool = False
    ends_at: tuple = ()          # the parent's flips the branch came back to (a bubble's far end)


@dataclass(frozen=True)
class Sequence:
    """Successive flips V_1 (period 1 -> 2), V_2 (2 -> 4), ... down one line of descent,
    with the Feigenbaum ratios and the estimated accumulation speed."""

    periods: tuple
    V: tuple
    deltas: tuple
    V_accumulation: float
    delta_used: float

    @property
    def converging(self) -> bool:
        """A cascade proper: three flips or more, moving one way in V, each gap shorter
        than the one before (every ratio > 1; Feigenbaum's limit is 4.669)."""
        steps = np.diff(self.V)
        return len(self.V) >= 3 and bool(np.all(steps > 0) or np.all(steps < 0)) and all(d > 1 for d in self.deltas)


@dataclass(frozen=True)
class Cascade:
    branches: list[Branch]
    sequences: list[Sequence]
    # (branch, parent, flip): a flip of `parent` that lies on `branch`, found from its other end
    links: list = field(default_factory=list)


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


def _switch_cut(parent: "Branch", flip: Event, amp_scale: float):
    """The cut rule of a doubled branch as a reader: the run within the sweep's stops,
    less its first point, cut where it returns to its parent; with the flip it returned
    to (or None)."""

    def read(ctx: RunContext, result: RunResult, constants: AutoConstants):
        run = within_stops(read_run(ctx, result), constants)
        # the first point is the parent's orbit at its flip, run twice: its multipliers are
        # the parent's squared (its -1 now a second +1), and the change from it to the next
        # orbit is the branch's birth, not an event of the branch
        run = slice_run(run, 1, len(run.V))
        if len(run.V) < 2:
            return None
        # its own flip left out: near it the branch is still its parent's orbit, doubled
        parent_flips = [e for e in parent.curve.events if e.type == "PD" and e is not flip]
        back = _returns(run, parent_flips, amp_scale, skip=RETURN_SKIP)
        if back is None:
            return run, None
        k, returned = back
        ctx.tell(f"  {result.name} returns to its parent at the flip at V = {returned.V:.6g}: cut there")
        return slice_run(run, 0, k + 1), returned

    return read


def _merge_ways(first: ResonanceCurve, second: ResonanceCurve | None, amp_scale):
    """The branch from both ways: the second way joined (reversed, before the first) where
    it is not the first's orbits again; whether it was kept."""
    if second is None or len(second.V) < 2:
        return first, False
    if all(_near(first, v, a, amp_scale, RETURN_TOL) is not None for v, a in zip(second.V, second.amplitude)):
        return first, False
    return join_runs([(second, True), (first, False)]), True


def doubled_branch(model: Model, params: dict, parent: Branch, flip: Event, number: int, where: Path,
                   V_min: float, V_max: float, amp_max: float, say: Say, workers: int | None = None
                   ) -> tuple[Branch | None, int]:
    """The branch of period 2p born at the flip `flip` of `parent` (period p), both ways
    from it (the two ways run side by side), written to `where`; and the AUTO runs it
    took.  None where AUTO could not switch there."""
    period = 2 * parent.period
    raw = where / "raw"
    raw.mkdir(parents=True, exist_ok=True)
    amp_scale = amp_max
    dsmax = _dsmax(V_min, V_max)
    c_base = sweep_constants(model.layout, model.continuation, V_min, V_max, amp_max, irs=flip.label).with_(
        NTST=_ntst(period), NMX=BRANCH_NMX, DSMAX=dsmax, DS=dsmax, NWTN=NEWTON_FULL)
    # each branch has its own budget of re-runs; its re-runs one at a time (the two ways
    # run side by side instead)
    ctx = RunContext(model, params, raw, say, Ledger(), workers=1)
    ways = both_ways(ctx, Ways(
        c_base.with_(IRS=flip.label, ISW=-1), Path(parent.curve.raw[f"s.{flip.source}"]),
        {+1: "switch.fw", -1: "switch.bw"}, signs=(+1, -1), read=_switch_cut(parent, flip, amp_scale),
        settle=lambda ctx, run, result, c: settle(ctx, run, result, c.with_(ISW=1)),
        parallel=(workers or os.cpu_count() or 1) > 1, what="branch", failures=(AutoError,)))
    own = ctx.ledger
    first = ways[0].run if ways[0] else None
    second = ways[1].run if ways[1] else None
    if first is None and second is None:
        ctx.tell(f"  branch {number}: AUTO could not switch at the flip")
        return None, own.runs
    if first is None:
        first, second = second, None
    curve, both = _merge_ways(first, second, amp_scale)
    curve = replace(curve, raw=own.raw_files(raw))
    write_curve_outputs(curve, where, continuation=model.continuation, amplitude=model.amplitude,
                        origin=model.entry.spec.origin, conventions=model.conventions,
                        request={"period": period, "parent": parent.number, "flip_V": flip.V}, cost=own.cost())
    ends = tuple(w.note for w in ways if w and w.note is not None)
    return Branch(number, period, parent.number, flip, curve, where, both, ends), own.runs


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
    links, runs = [], 0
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
        branch, cost = doubled_branch(model, params, parent, flip, number, out / f"branch{number}_period{period}",
                                      V_min, V_max, amp_max, say, workers)
        runs += cost
        if branch is None:
            continue
        branches.append(branch)
        curve = branch.curve
        say(f"[{name}]   branch {number}: {len(curve.V)} points, " + ", ".join(
            f"{e.type} at V = {e.V:.6g}" for e in curve.events) + ("" if curve.events else "no events"))
        queue += [(branch, e) for e in curve.events if e.type == "PD"]
    sequences = feigenbaum_sequences(branches, links)
    write_cascade_outputs(branches, sequences, links, out, cost={"seconds": time.perf_counter() - wall,
                                                                 "auto_runs": runs})
    say(f"[{name}] {len(branches)} branches (periods {sorted({b.period for b in branches})}), "
        f"{len(sequences)} sequences of flips; {runs} AUTO runs for the branches, the call "
        f"{time.perf_counter() - wall:.1f} s")
    return Cascade(branches, sequences, links)


def feigenbaum_sequences(branches: list[Branch], links: list = ()) -> list[Sequence]:
    """Every line of descent of two or more successive flips, from each period-1 flip
    down, with its ratios and accumulation estimate.

    A flip of a branch of period p belongs to the branch of period 2p it was switched to,
    or, for the far end of a "bubble", to the branch that came back to it (`links`:
    (branch number, parent number, flip)).  The next flip of the line is the one of that
    branch nearest to it along the branch."""
    by_number = {b.number: b for b in branches}
    child_of = {}
    for b in branches:
        if b.origin is not None:
            child_of[(b.parent, id(b.origin))] = b
    for number, parent, flip in links:
        child_of.setdefault((parent, id(flip)), by_number[number])

    def successor(child: Branch, flip: Event) -> Event | None:
        flips = [e for e in child.curve.events if e.type == "PD"]
        if not flips:
            return None
        V, amp = child.curve.V, child.curve.amplitude
        scale_V, scale_a = max(float(np.ptp(V)), 1e-12), max(float(np.ptp(amp)), 1e-12)
        start = int(np.argmin(np.hypot((V - flip.V) / scale_V, (amp - flip.amplitude) / scale_a)))
        steps = np.r_[0.0, np.cumsum(np.hypot(np.diff(V) / scale_V, np.diff(amp) / scale_a))]
        return min(flips, key=lambda e: abs(steps[e.index] - steps[start]))

    def paths(branch: Branch, flip: Event, trail):
        trail = trail + [(branch.period, flip.V)]
        child = child_of.get((branch.number, id(flip)))
        nxt = successor(child, flip) if child is not None else None
        if nxt is None:
            yield trail
        else:
            yield from paths(child, nxt, trail)

    out = []
    root = branches[0]
    for flip in (e for e in root.curve.events if e.type == "PD"):
        for trail in paths(root, flip, []):
            if len(trail) < 2:
                continue
            V = [v for _, v in trail]
            deltas = tuple((V[k] - V[k - 1]) / (V[k + 1] - V[k]) for k in range(1, len(V) - 1)
                           if V[k + 1] != V[k])
            delta = deltas[-1] if deltas else FEIGENBAUM_DELTA
            V_inf = V[-1] + (V[-1] - V[-2]) / (delta - 1) if delta != 1 else float("nan")
            out.append(Sequence(tuple(p for p, _ in trail), tuple(V), deltas, float(V_inf), float(delta)))
    return out


def write_cascade_outputs(branches: list[Branch], sequences: list[Sequence], links: list, out: Path,
                          cost: dict | None = None) -> None:
    """``events.json`` (every event of every branch, with `period` and the parent flip)
    and ``cascade.json`` (the branches, the sequences of flips, their Feigenbaum ratios
    and accumulation speeds), atomically."""
    events = []
    for b in branches:
        for e in b.curve.events:
            events.append({**e.to_dict(), "period": b.period, "branch": b.number,
                           "parent": None if b.parent is None else {"branch": b.parent, "V": b.origin.V,
                                                                    "amplitude": b.origin.amplitude}})
    doc = {"events": events, "branches": [
        {"branch": b.number, "period": b.period, "parent": b.parent,
         "from_flip_V": None if b.origin is None else b.origin.V, "points": int(len(b.curve.V)),
         "V_range": [float(np.min(b.curve.V)), float(np.max(b.curve.V))], "dir": os.path.relpath(b.out, out),
         "second_way_kept": b.both_ways} for b in branches],
        "links": [{"branch": n, "parent": p, "flip_V": f.V} for n, p, f in links],
        "sequences": [{"periods": list(s.periods), "V": list(s.V), "feigenbaum_ratios": list(s.deltas),
                       "delta_used": s.delta_used, "V_accumulation": s.V_accumulation} for s in sequences],
        "feigenbaum_delta": FEIGENBAUM_DELTA, "cost": cost or {}}
    write_text_atomic(out / "events.json", json.dumps({"events": events}, indent=2) + "\n")
    write_text_atomic(out / "cascade.json", json.dumps(doc, indent=2) + "\n")
