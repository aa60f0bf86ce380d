"""One AUTO run, and one continuation both ways from a label: the step every curve,
locus and doubled branch is made of.

`RunContext` carries what every run of one call shares (the model, its parameter
values, the directory of AUTO's files, the progress sink, the ledger of runs, the
workers); `run_constants` is the run step (write the constants, run AUTO, count the
run), `read_run` reads a run as a curve of its own points, and `within_stops` cuts it
at the first point outside the run's stops.  `both_ways` continues from one restart
orbit in one or two directions, the variants passed in as data (`Ways`: the constants,
the run names, the reader and cut rule, the settling step), in the manner of AUTO's own
``run(... DS='-')`` pairs and of scipy's `OdeSolver`, one driver with its options.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ..analysis.resonance import ResonanceCurve, resonance_curve, slice_run
from ..fortfiles import read_fort7, read_fort9
from ..progress import Say, quiet
from ..runner import RunResult, run_auto
from .constants import AutoConstants, write_constants
from .model import Model

# At most this many re-runs for one curve (a stretch where the curve zig-zags at the
# scale of the steps could otherwise ask for many): the rest is reported unresolved.
MAX_RERUNS = 60


@dataclass
class Ledger:
    """What the AUTO runs of one curve cost: every run counts (the honest total).
    `seconds` adds up the runs' own wall times (re-runs in parallel overlap)."""

    runs: int = 0
    seconds: float = 0.0
    reruns: int = 0
    names: list = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def add(self, result: RunResult) -> None:
        with self.lock:
            self.runs += 1
            self.seconds += result.seconds
            self.names.append(result.name)

    def take_rerun(self) -> bool:
        """Count one more re-run; False when the curve's budget (MAX_RERUNS) is spent."""
        with self.lock:
            if self.reruns >= MAX_RERUNS:
                return False
            self.reruns += 1
            return True

    def cost(self) -> dict:
        """The ``cost`` record of events.json."""
        return {"auto_runs": self.runs, "reruns": self.reruns, "auto_seconds": self.seconds}

    def raw_files(self, raw: Path) -> dict:
        """``{"b.NAME": path, "s.NAME": ..., "d.NAME": ...}`` of every run counted, where AUTO wrote them."""
        return {f"{kind}.{r}": raw / f"{kind}.{r}" for r in self.names for kind in "bsd"
                if (raw / f"{kind}.{r}").is_file()}


@dataclass(frozen=True)
class RunContext:
    """What every AUTO run of one call shares: the model and its (validated) parameter
    values, the directory of AUTO's files, the progress sink, the ledger, how many
    re-runs may go in parallel (None: one per core), and the orbits' period in crank
    turns (a doubled branch's)."""

    model: Model
    params: dict
    raw: Path
    say: Say = quiet
    ledger: Ledger = field(default_factory=Ledger)
    workers: int | None = None
    turns: int = 1

    @property
    def modal_rates(self) -> tuple[float, ...]:
        """Each elastic mode's r_k times the orbits' period in crank turns: its pair of
        multipliers turns by ``2 pi rate / V`` per orbit (`Model.modal_rates`)."""
        return tuple(self.turns * r for r in self.model.modal_rates(self.params))

    def tell(self, message: str) -> None:
        """A progress line about this model: ``[name] message``."""
        self.say(f"[{self.model.name}] {message}")

    def with_(self, **changes) -> "RunContext":
        return replace(self, **changes)


def run_constants(ctx: RunContext, constants: AutoConstants, name: str, restart: Path | None = None) -> RunResult:
    """The run step: ``c.in.NAME`` written (atomically) into the context's directory,
    AUTO run there (its files ``b./s./d.NAME``), the run counted in the ledger."""
    result = run_auto(ctx.model.executable, write_constants(constants, ctx.raw / f"c.in.{name}"), ctx.raw, name,
                      restart=restart)
    ctx.ledger.add(result)
    return result


def read_run(ctx: RunContext, result: RunResult, source: str | None = None) -> ResonanceCurve:
    """One AUTO run as a curve of its own points, its labels as candidate events."""
    model = ctx.model
    return resonance_curve(model.name, ctx.params, read_fort7(result.b), read_fort9(result.d),
                           continuation=model.continuation, amplitude=model.amplitude,
                           source=source or result.name)


# AUTO locates a stop to its own tolerance: the 2- and 3-mode sweeps end at V_max + 9e-8.
STOP_PAD = 1e-6


def _stops(constants: AutoConstants) -> tuple[float, float, float, float]:
    """The run's stops: (lowest and highest UZSTOP of the continued parameter, the
    amplitude stop (inf without one), the pad in V)."""
    cont = constants.ICP[0]
    lo, hi = min(constants.UZSTOP[cont]), max(constants.UZSTOP[cont])
    amax = min((v for k, values in constants.UZSTOP.items() if k != cont for v in values), default=np.inf)
    return lo, hi, amax, STOP_PAD * max(1.0, abs(hi))


def within_stops(run: ResonanceCurve, constants: AutoConstants) -> ResonanceCurve:
    """The run up to its first point outside the run's stops (UZSTOP in V and the
    amplitude).  AUTO stops there only when it locates the stop: where its secant
    iterations do not converge within ITMX it notes a "possible special point" and runs
    on (seen: a four-bar sweep past V_min = 0.2 into negative speeds)."""
    lo, hi, amax, pad = _stops(constants)
    outside = np.flatnonzero((run.V < lo - pad) | (run.V > hi + pad) | (run.amplitude > amax * (1 + STOP_PAD)))
    return run if len(outside) == 0 else slice_run(run, 0, int(outside[0]))


def reached_stop(run: ResonanceCurve, constants: AutoConstants) -> bool:
    """Whether the run (uncut) got to one of its stops: a point after its first beyond
    UZSTOP in V or the amplitude (`within_stops` cuts there), or its last point at one,
    to STOP_PAD.  A sweep on from such a run's end has nothing left to sweep (issue 19: an
    S3 = 1e3 follow-on run of 436 s started past the amplitude stop)."""
    if len(run.V) < 2:
        return False
    if len(within_stops(run, constants).V) < len(run.V):
        return True
    lo, hi, amax, pad = _stops(constants)
    V, amp = float(run.V[-1]), float(run.amplitude[-1])
    return bool(V <= lo + pad or V >= hi - pad or amp >= amax * (1 - STOP_PAD))


@dataclass(frozen=True)
class Way:
    """One direction of a continuation: its sign of DS, its run's name and AUTO result,
    what the reader and cut rule made of it (`run`: a curve, or the columns of a locus),
    the names of every run it is made of (its re-runs and restarts included), and what
    the cut rule noted (the flip a doubled branch returned to)."""

    sign: int
    name: str
    result: RunResult
    run: Any
    names: tuple = ()
    note: Any = None


@dataclass(frozen=True)
class Ways:
    """A continuation from one restart orbit, as data: the constants (DS gets each way's
    sign), the restart file, the run name of each sign, the signs in the order they run,
    the reader (`read(ctx, result, constants) -> run or None`, the cut rule included,
    optionally returning ``(run, note)``) and the settling step (`settle(ctx, run,
    result, constants) -> (run, names)`, None: the run as read).

    `parallel`: the ways need nothing from each other and run side by side (the caller
    says so when it has a core to spare).  `what` names the thing for progress lines (a
    piece, a branch); `clip_ds` keeps the first step within DSMAX; `failures` are the
    errors that end one way, said, rather than the call."""

    constants: AutoConstants
    restart: Path | None
    names: dict
    signs: Sequence[int] = (+1, -1)
    read: Callable | None = None
    settle: Callable | None = None
    parallel: bool = False
    what: str = "piece"
    clip_ds: bool = False
    failures: tuple = ()

    def first_step(self, sign: int) -> float:
        """DS of the way of `sign`: the constants' own DS with that sign; with `clip_ds`,
        never past DSMAX (AUTO takes DS as its first step even above DSMAX)."""
        ds = min(abs(self.constants.DS), self.constants.DSMAX) if self.clip_ds else abs(self.constants.DS)
        return sign * ds


def read_curve(ctx: RunContext, result: RunResult, constants: AutoConstants) -> ResonanceCurve:
    """The default reader: the run as a curve, cut at its stops."""
    return within_stops(read_run(ctx, result), constants)


def _one_way(ctx: RunContext, ways: Ways, sign: int) -> Way | None:
    name = ways.names[sign]
    c = ways.constants.with_(DS=ways.first_step(sign))
    try:
        result = run_constants(ctx, c, name, restart=ways.restart)
        if result.stopped:
            ctx.tell(f"  {name}: {result.stopped}; the {ways.what} ends at the last good point")
        read = (ways.read or read_curve)(ctx, result, c)
        note = None
        if isinstance(read, tuple):
            read, note = read
        if read is None:
            return None
        names: tuple = (name,)
        if ways.settle is not None:
            read, used = ways.settle(ctx, read, result, c)
            names = tuple(used)
    except ways.failures as err:
        ctx.tell(f"  {name}: AUTO failed: {str(err).splitlines()[0]}")
        return None
    return Way(sign, name, result, read, names, note)


def both_ways(ctx: RunContext, ways: Ways) -> list[Way | None]:
    """Every way of `ways`, in the order of its signs: each run from the restart orbit
    with its sign of DS, read and cut, then settled; None for a way the reader dropped
    (or that failed with one of `ways.failures`, said)."""
    signs = list(ways.signs)
    if ways.parallel and len(signs) > 1:
        with ThreadPoolExecutor(max_workers=len(signs)) as pool:     # each waits on its own AUTO process
            return list(pool.map(lambda s: _one_way(ctx, ways, s), signs))
    return [_one_way(ctx, ways, s) for s in signs]

