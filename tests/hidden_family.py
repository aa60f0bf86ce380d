"""Narrow flip zones of a seeded slider-crank family, found by the pipeline and by a dense
scipy referee (issue 19, item 2): shared by tests/test_hidden_zones.py (a few cases) and
bench/hidden_zones.py (the whole family).

The family: light sliders and low damping, gas forces of both signs, around the issue's
reproducer (M = 1.5, mu1 = 0.0395, R1 = 0.09, F = 0.015, a zone 3.4e-3 wide) where a
flip zone of the rod's parametric resonance opens and closes: drawn with
numpy.random.default_rng(SEED), M log-uniform in [1.4, 2.5], mu1 uniform in [0.03, 0.04],
R1 uniform in [0.08, 0.11], |F| uniform in [0.005, 0.02] with the sign alternating (even
cases F > 0, odd F < 0); values rounded to 4 decimals.  Where the excitation beats the
damping there is a zone, of any width down to 0 near the threshold.  Each curve is
compared over the window `WINDOW` of V around the resonance, on its first piece (from
the window's lower end).

The referee does not use the pipeline's events: AUTO continues the same piece with
DSMAX = REF_DSMAX, NTST 80 and every orbit kept (refine=False: nothing located), only as
a dense path of starting guesses; on each orbit scipy integrates the monodromy matrix of
the same compiled FUNC (tests/floquet_sides.py) and counts the real multipliers beyond
-1.  Each change of that count along the path is a flip, bisected in V by Newton
shooting (tests/shooting.py) to BISECT_TOL.  A zone narrower than the path's step in V
can escape the referee too: its resolution is REF_DSMAX (steps in V at most that).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from floquet_sides import library
from shooting import crank_turn, n_beyond_minus_one, shoot, start_of

from flexmech_auto.continuation.curve import compute_curve
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.fortfiles import read_fort8
from flexmech_auto.native import NativeFunc

SEED = 19
WINDOW = (0.55, 0.7)
REF_DSMAX = 4e-4
# The referee's monodromy matrices along the path: DOP853 at this rtol (counts only; each
# flip is then bisected by shooting at tests/shooting.py's default 1e-11).
REF_RTOL = 1e-9
BISECT_TOL = 1e-7
# The pipeline's flip and the referee's are the same one within this in V (the pipeline
# locates on NTST 80, the referee shoots exactly).
MATCH_TOL = 1e-4


@dataclass(frozen=True)
class Case:
    name: str
    values: dict
    window: tuple = WINDOW

    @property
    def id(self) -> str:
        return f"{self.name}-" + ",".join(f"{k}={v:g}" for k, v in self.values.items())


# The zone closes as the damping rises: the reproducer with mu1 raised towards the
# threshold (F > 0) and its mirror with the gas force reversed (F < 0), over a window
# around the zone.  Measured 2026-12-21 by the referee below: mu1 = 0.0395, 0.041,
# 0.0412, 0.0413 -> zones 3.42e-3, 1.48e-3, 9.50e-4, 5.03e-4 wide (none at 0.0415);
# F = -0.015, mu1 = 0.0395, 0.0405, 0.041 -> 4.20e-3, 2.94e-3, 2.01e-3 at V = 0.652 (none at
# 0.042).
THRESHOLD = [Case(f"th{k}", {"M": 1.5, "mu1": mu1, "R1": 0.09, "F": F}, window) for k, (mu1, F, window) in enumerate((
    (0.0395, 0.015, (0.60, 0.63)), (0.041, 0.015, (0.60, 0.63)), (0.0412, 0.015, (0.60, 0.63)),
    (0.0413, 0.015, (0.60, 0.63)), (0.0395, -0.015, (0.63, 0.67)), (0.0405, -0.015, (0.63, 0.67)),
    (0.041, -0.015, (0.63, 0.67))))]


def draw_family(n: int, seed: int = SEED) -> list[Case]:
    """The family's first n cases (the same on every run)."""
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(n):
        M = float(np.exp(rng.uniform(np.log(1.4), np.log(2.5))))
        mu1, R1, F = rng.uniform(0.03, 0.04), rng.uniform(0.08, 0.11), rng.uniform(0.005, 0.02)
        values = {"M": M, "mu1": mu1, "R1": R1, "F": F if k % 2 == 0 else -F}
        cases.append(Case(f"lz{k:02d}", {key: round(float(v), 4) for key, v in values.items()}))
    return cases


@dataclass
class Comparison:
    """One case: the pipeline's flips and the referee's in the window, matched."""

    case: Case
    pipeline: list = field(default_factory=list)        # V of the pipeline's PD events
    referee: list = field(default_factory=list)         # V of the referee's flips
    unresolved: list = field(default_factory=list)      # the pipeline's unresolved changes there
    seconds: dict = field(default_factory=dict)

    @property
    def pairs(self) -> list:
        """Each referee flip with the nearest pipeline flip within MATCH_TOL (or None)."""
        return [(v, min((p for p in self.pipeline if abs(p - v) <= MATCH_TOL), key=lambda p: abs(p - v),
                        default=None)) for v in self.referee]

    @property
    def missed(self) -> list:
        return [v for v, p in self.pairs if p is None]

    @property
    def spurious(self) -> list:
        return [p for p in self.pipeline if not any(abs(p - v) <= MATCH_TOL for v in self.referee)]

    @property
    def worst_dV(self) -> float:
        return max((abs(v - p) for v, p in self.pairs if p is not None), default=0.0)

    @property
    def zones(self) -> list:
        """The referee's flip zones (consecutive flips, out then back): (start, end)."""
        r = sorted(self.referee)
        return list(zip(r[::2], r[1::2]))

    @property
    def found_zones(self) -> list:
        """Widths of the referee's zones whose two flips the pipeline has (MATCH_TOL)."""
        return [b - a for a, b in self.zones if a not in self.missed and b not in self.missed]

    def summary(self) -> str:
        return (f"{self.case.id}: referee flips {[round(v, 6) for v in self.referee]}, pipeline "
                f"{[round(v, 6) for v in self.pipeline]}, missed {len(self.missed)}, spurious {len(self.spurious)}, "
                f"worst |dV| {self.worst_dV:.1e}, zones {[f'{b - a:.2e}' for a, b in self.zones]}, "
                f"unresolved {len(self.unresolved)}; " + ", ".join(f"{k} {v:.1f} s" for k, v in self.seconds.items()))


def compare(case: Case, out: Path, install=None) -> Comparison:
    """The pipeline's curve over the case's window and the referee's flips on its first piece."""
    model = prepare_model("slider_crank", install)
    n = model.layout.ndim - 2
    v_slot = model.layout.parameter_slot("V")
    lo, hi = case.window
    result = Comparison(case)
    t = time.perf_counter()
    curve = compute_curve("slider_crank", case.values, lo, hi, out / "pipeline", install=install, progress=None,
                          n_seeds=1)
    result.seconds["pipeline"] = time.perf_counter() - t
    result.pipeline = sorted(e.V for e in curve.events if e.type == "PD" and e.piece == 0 and lo < e.V < hi)
    result.unresolved = [u for u in curve.unresolved if u.piece == 0]
    t = time.perf_counter()
    fine = compute_curve("slider_crank", case.values, lo, hi, out / "path", install=install, progress=None,
                         n_seeds=1, refine=False,
                         sweep_overrides={"DSMAX": REF_DSMAX, "NPR": 1, "NMX": 50000, "NTST": 80})
    path = sorted(read_fort8(fine.raw["s.sweep"]), key=lambda s: s.point)     # the first piece, every orbit
    func = NativeFunc(library("slider_crank", out / "lib", install), model.layout.ndim, model.layout.npar)
    counts = [n_beyond_minus_one(np.linalg.eigvals(crank_turn(func, *start_of(s, n), rtol=REF_RTOL)[0])) for s in path]
    result.seconds["referee path"] = time.perf_counter() - t
    t = time.perf_counter()
    for a, b, ka, kb in zip(path, path[1:], counts, counts[1:]):
        if ka != kb:
            result.referee.append(_bisect(func, a, float(b.par[v_slot]), ka, n, v_slot))
    result.seconds["referee bisection"] = time.perf_counter() - t
    return result


def _bisect(func, a, Vb: float, ka: int, n: int, v_slot: int) -> float:
    """The flip between orbit a (count ka) and speed Vb, by Newton shooting to BISECT_TOL."""
    par, y, u0 = start_of(a, n)
    Va = float(par[v_slot])
    while abs(Vb - Va) > BISECT_TOL:
        Vm = 0.5 * (Va + Vb)
        p = par.copy()
        p[v_slot] = Vm
        ym, M, residual = shoot(func, p, y, u0, tol=1e-10)
        if not residual < 1e-8:
            return math.nan
        if n_beyond_minus_one(np.linalg.eigvals(M)) == ka:
            Va, y = Vm, ym
        else:
            Vb = Vm
    return 0.5 * (Va + Vb)
