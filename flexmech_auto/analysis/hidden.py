"""Crossings of the unit circle that can hide inside one step of a run: the criterion
that sends a stretch with no count change back to AUTO with smaller steps (issue 19).

Between two orbits of a run with the same multiplier counts (`stability.count`), a
multiplier may have gone out of the unit circle and back.  The counts cannot show it;
the trend of the multipliers can.  A complex pair cannot pass through the real axis
without meeting there and splitting into two real multipliers (a Krein collision); the
reals separate, their product stays about ``|z|**2``, and one of them may leave through
-1 (+1) and come back before they meet again.  The whole real interval, and a flip (fold)
zone inside it, can lie within one step (slider-crank M = 1.5, mu1 = 0.0395, R1 = 0.09, F =
0.015: a zone 0.613305-0.616725 inside a sweep step of 0.0098 in V).  The eigenvalues
themselves are no good to follow there (their angle has a square-root singularity at the
collision), but the characteristic polynomial of the monodromy matrix is smooth in the
parameters.  Along the run, with t the distance travelled in (V, amplitude), three
quantities are watched, each >= 0 at orbits of equal counts:

* ``q- = |prod (1 + z)|`` over the non-trivial multipliers: |det(I + M)| on them, zero
  exactly where a multiplier is -1 (a flip);
* ``q+ = |prod (1 - z)|``: zero where one is +1 (a fold or branch point; a complex pair
  passing +1 is a resonance V = r_k / n of a mode, whose loop a step can jump);
* ``||z| - 1|`` of the complex multiplier nearest the circle (a torus).

The step from orbit i to i + 1 hides a zero of such a quantity q when the parabola
through q at the orbits around it (i - 1 .. i + 2, least squares; three orbits at an end
of the run) has its vertex inside the step and its minimum there below DEPTH times the
parabola's own rise over one step (a dt**2): a zero, or a minimum too shallow for the
step to tell from one.  Near a collision q is a parabola in the detuning (the
multipliers of a weakly excited mode: q- = (1 - rho)**2 + rho (delta**2 - eps**2), a
zone where eps > (1 - rho) / sqrt(rho)), so a zone of width w is a minimum of -a (w /
dt)**2 / 4: DEPTH = 0.05 flags every zone, and every passage of a pair through the axis
whose minimum is within 5 % of the step's scale.  Smaller steps settle it: the margin
shrinks with dt**2 and a minimum that is not below zero stops being flagged.  A step
where a complex pair turns by more than MAX_TURN (radians) is aliased (the pair goes
round faster than the run samples it, at low V) and is not judged: no verdict there.

A model with many modes has a pair for every mode, all of them at about |z| = exp(-pi
mu1), mode k's turning by 2 pi r_k / V per crank turn (`codegen.modal`): by 2 pi r_k
|1/V_i - 1/V_(i+1)| over a step, a radian or more for the higher modes.  Their factors
make q- and q+ oscillate faster than a parabola through four orbits can follow, and
nearest-neighbour pairing (which would say "aliased") matches one mode's pair with
another's on the same circle.  Given the modes' `rates` (r_k times the orbit's crank
turns), the pair of a mode that turns by more than FOLLOW_TURN in a step of the window is
looked for: the pair whose angle lies within MATCH_TOL of ``2 pi r / V + delta`` on every
orbit of the window (one offset delta for the window, folded into the upper half plane).
A pair that turns so is free, not excited: a parametric excitation strong enough for a
zone bends the angle of its pair away from the free one by more than MATCH_TOL within
0.6 rad of the axis (a damped Mathieu oscillator at |z| = 0.766 and the first excitation
with a zone: 0.07 rad there, 0.14 at 0.45 rad, 0.33 at the zone's edge), and over a window
that spans 3 FOLLOW_TURN the pair comes that near the axis wherever it can cross it inside
the window.  Free pairs are left out of q-, q+ and ||z| - 1| on the window, and the other
modes' trend is judged without them.  A free pair cannot reach -1 or leave the circle
without being excited, but the orbits on either side of a resonance V = r_k / n whose
loop the step jumped are free (four_bar_2flex S3 = 3 at V = r / 4): where its angle 2 pi
r / V + delta passes 0 inside the step, turning by at most MAX_TURN, it is judged by the
parabola rule on its own factor, exactly, ``(1 - rho)**2 < DEPTH rho turn**2`` (a lightly
damped pair, rho = 0.969: every such step from 0.14 rad; the rod's higher modes at rho =
0.766: from 1.2 rad).  A fast mode whose pair is not free (excited, or
split on the real axis) stays in.  The lowest mode is never left out: the runs' steps are
chosen for it, and its pair is judged as before by the parabola through its samples (with
the exact rule below, the slider-crank M = 5, mu1 = 0.05, R1 = 0.1 re-swept two passages
of its single mode through +1 at low V, 9 AUTO runs where 7 settle it).  On the slider-crank with 3 modes (M = 2, mu1 = 0.085,
R1 = 0.04) the free pairs of modes 2 and 3 follow 2 pi k**2 / V within 0.003 rad after
the offset, mode 1's pair (excited) is 0.3 rad off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import stability

# Multipliers smaller than this are no candidates (the oscillator's radial one, 3.5e-6).
TINY = 1e-3
# A step hides a zero when the parabola's minimum inside it lies below this times its rise
# over one step (module docstring).
DEPTH = 0.05
# A complex pair that turns by more than this per step (radians) is not sampled finely
# enough: no verdict on that step.
MAX_TURN = 1.5
# A mode that turns by more than this in a step of the window (radians) has its pair looked
# for; a pair is free when its angle lies within MATCH_TOL (radians) of the mode's free
# turning on every orbit of the window (one offset for the window; module docstring).
FOLLOW_TURN = 0.5
MATCH_TOL = 0.05
# What `Hidden.why` says of each kind of step (settle re-sweeps a passage through +1: a
# resonance V = r_k / n whose loop the step may have jumped).
NEGATIVE_AXIS = "a multiplier can reach -1 within the step (the trend of |prod (1 + z)|)"
POSITIVE_AXIS = "a multiplier can reach +1 within the step (the trend of |prod (1 - z)|)"
DIP = "a complex pair can leave the unit circle within the step (the trend of ||z| - 1|)"


@dataclass(frozen=True)
class Hidden:
    """A step of a run (orbits `lo` and `lo` + 1) inside which a crossing can hide: `kind`
    the event it would be (``PD``, ``LP``, ``TR``), `why` which quantity says so."""

    lo: int
    kind: str
    why: str

    @property
    def hi(self) -> int:
        return self.lo + 1


def through_zero(t: np.ndarray, q: list, i: int) -> bool:
    """Whether q (>= 0 where known, None where not) can pass through 0 between samples i
    and i + 1 at positions t: the parabola through the samples i - 1 .. i + 2 has its
    vertex inside the step and its minimum there below DEPTH a dt**2 (module docstring)."""
    idx = [j for j in range(i - 1, i + 3) if 0 <= j < len(q) and q[j] is not None]
    if q[i] is None or q[i + 1] is None or len(idx) < 3 or not t[i + 1] > t[i]:
        return False
    dt = t[i + 1] - t[i]
    x = (t[idx] - t[i]) / dt                       # the step is 0 .. 1
    if len(set(np.round(x, 12))) < 3:
        return False
    a, b, c = np.polyfit(x, np.asarray([q[j] for j in idx], float), 2)
    if not a > 0:
        return False
    vertex = -b / (2 * a)
    return bool(0.0 < vertex < 1.0 and c - b * b / (4 * a) < DEPTH * a)


def _candidates(multipliers) -> np.ndarray | None:
    """An orbit's non-trivial multipliers that can cross (None without multipliers)."""
    if multipliers is None:
        return None
    z = stability.nontrivial(multipliers)
    return z[np.abs(z) > TINY]


def _watched(z: np.ndarray | None) -> tuple[float, float, float | None] | None:
    if z is None or z.size == 0:
        return None
    pairs = z[np.abs(z.imag) > stability.REAL_TOL]
    return (float(abs(np.prod(1 + z))), float(abs(np.prod(1 - z))),
            float(np.min(np.abs(np.abs(pairs) - 1.0))) if pairs.size else None)


def watched(multipliers) -> tuple[float, float, float | None] | None:
    """(q-, q+, the complex pairs' ||z| - 1|) of one orbit (module docstring); None
    without multipliers, the third None without a complex pair."""
    return _watched(_candidates(multipliers))


def _upper(z: np.ndarray) -> np.ndarray:
    return z[z.imag > stability.REAL_TOL]


def _turn(za: np.ndarray | None, zb: np.ndarray | None) -> float:
    """The largest angle by which a complex pair of candidates za turns to its nearest
    one of zb (0 without pairs)."""
    if za is None or zb is None:
        return 0.0
    ua, ub = _upper(za), _upper(zb)
    if ua.size == 0 or ub.size == 0:
        return 0.0
    return float(max(abs(np.angle(ub[int(np.argmin(np.abs(ub - z)))] / z)) for z in ua))


def _fold(theta: np.ndarray) -> np.ndarray:
    """The angle in [0, pi] of the upper member of the pair exp(+-i theta)."""
    return np.arccos(np.cos(theta))


def _follow(V: np.ndarray, pairs: list, rate: float) -> tuple[list[int], float] | None:
    """The index, on each orbit of a window (speeds `V`, upper-half-plane multipliers
    `pairs`), of the pair that turns at the predicted `rate`, and its offset: the one
    offset that puts a pair within MATCH_TOL of ``2 pi rate / V + offset`` on every orbit,
    tried from every pair of every orbit, the best kept (module docstring); None where
    none does."""
    if any(p.size == 0 for p in pairs):
        return None
    phase = 2 * np.pi * rate / V
    angles = [np.angle(p) for p in pairs]
    best, best_err = None, MATCH_TOL
    for j, a in enumerate(angles):
        for delta in np.r_[a, -a] - phase[j]:     # the upper member at +theta or -theta
            d = [np.abs(x - w) for x, w in zip(angles, _fold(phase + delta))]
            picks = [int(np.argmin(x)) for x in d]
            err = max(float(x[k]) for x, k in zip(d, picks))
            if err < best_err:
                best, best_err = (picks, float(delta)), err
    return best


def _drop_pair(z: np.ndarray, upper: complex) -> np.ndarray:
    """Candidates `z` less the pair (upper, conj(upper))."""
    keep = np.ones(z.size, bool)
    for target in (upper, np.conj(upper)):
        keep[int(np.argmin(np.where(keep, np.abs(z - target), np.inf)))] = False
    return z[keep]


@dataclass(frozen=True)
class _Free:
    """A free pair on a window: its mode's rate, its offset, its modulus on each orbit."""

    rate: float
    offset: float
    moduli: tuple

    def resonance_in(self, V: np.ndarray, j: int) -> bool:
        """Whether the pair passes +1 (a resonance V = rate / n) between orbits j and
        j + 1 of the window, turning by at most MAX_TURN there, with a minimum of |1 -
        z|**2 (``(1 - rho)**2``) below DEPTH times its rise over the step (``rho turn**2``):
        the parabola rule, on the free pair's own factor (module docstring)."""
        theta = 2 * np.pi * self.rate / V[j:j + 2] + self.offset
        turn = abs(float(theta[1] - theta[0]))
        rho = float(np.mean(self.moduli[j:j + 2]))
        return (np.floor(theta[0] / (2 * np.pi)) != np.floor(theta[1] / (2 * np.pi)) and turn <= MAX_TURN
                and (1 - rho) ** 2 < DEPTH * rho * turn ** 2)


def _without_free(V: np.ndarray, zs: list, rates) -> tuple[list, list[_Free]]:
    """The candidates of a window's orbits less the free pairs of the modes that turn by
    more than FOLLOW_TURN in one of its steps, and those pairs (module docstring)."""
    step = float(np.max(np.abs(np.diff(1.0 / V))))
    # the lowest mode is judged as ever, by the parabola through its samples: the run's
    # steps are chosen for it (module docstring)
    fast = sorted((r for r in sorted(rates)[1:] if 2 * np.pi * r * step > FOLLOW_TURN), reverse=True)
    if not fast or any(z is None for z in zs):
        return zs, []
    free = []
    for rate in fast:
        pairs = [_upper(z) for z in zs]
        found = _follow(V, pairs, rate)
        if found is not None:
            picks, offset = found
            free.append(_Free(rate, offset, tuple(float(abs(p[k])) for p, k in zip(pairs, picks))))
            zs = [_drop_pair(z, p[k]) for z, p, k in zip(zs, pairs, picks)]
    return zs, free


def hidden_crossings(V, amplitude, multipliers, counts, rates=()) -> list[Hidden]:
    """Every step of a run (arrays in run order; `counts` from `stability.count`, None
    where AUTO wrote no multipliers) with the same counts at both ends inside which a
    crossing of the unit circle can hide (module docstring).  `rates`: each mode's r_k
    times the orbit's crank turns (`codegen.modal`), to leave out the pairs of the modes
    a step samples too coarsely.  A step that can hide a +1 crossing says so first
    (settle re-sweeps those), then -1, then a torus."""
    V, amplitude = np.asarray(V, float), np.asarray(amplitude, float)
    n = len(V)
    if n < 2:
        return []
    t = np.r_[0.0, np.cumsum(np.hypot(np.diff(V), np.diff(amplitude)))]
    z_all = [_candidates(m) for m in multipliers]
    why = {"LP": POSITIVE_AXIS, "PD": NEGATIVE_AXIS, "TR": DIP}
    out = []
    for i in range(n - 1):
        if counts[i] is None or counts[i] != counts[i + 1]:
            continue                              # a count change is pending on its own
        lo, hi = max(i - 1, 0), min(i + 3, n)     # the orbits `through_zero` looks at
        zs, free = _without_free(V[lo:hi], z_all[lo:hi], rates) if rates else (z_all[lo:hi], [])
        if any(f.resonance_in(V[lo:hi], i - lo) for f in free):
            out.append(Hidden(i, "LP", POSITIVE_AXIS))
            continue
        if max(_turn(zs[k], zs[k + 1]) for k in range(min(i - lo + 2, len(zs) - 1))) > MAX_TURN:
            continue                              # aliased: no verdict
        w = [_watched(z) for z in zs]
        for k, kind in ((1, "LP"), (0, "PD"), (2, "TR")):
            if through_zero(t[lo:hi], [None if x is None else x[k] for x in w], i - lo):
                out.append(Hidden(i, kind, why[kind]))
                break
    return out
