"""Floquet multipliers counted by the side of the unit circle they lie on, and the
crossings of the circle between two orbits (paper section 3: a multiplier leaving
through +1 is a fold or branch point, through -1 a flip, a complex pair a torus).

A periodic orbit of the autonomous extended system (the crank drive made autonomous by
the oscillator, AUTO demo `frc`) always has one multiplier 1: the trivial one, along
the orbit (the clock's phase).  AUTO's FLOWKM returns it first; `nontrivial` drops the
multiplier closest to 1, which is the same one.  The oscillator's radial multiplier,
exp(-4 pi) ~ 3.5e-6, lies deep inside and never counts.

Pure functions of multiplier arrays: no files, no AUTO.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# A multiplier lies outside the unit circle when |z| > 1 + COUNT_TOL: AUTO's own
# tolerance for its stability count (src/periodic.f90, FNSPBV, tol = 1e-5), so that our
# counts agree with AUTO's stable flag (the sign of PT) wherever the two can be compared.
COUNT_TOL = 1e-5
# A multiplier with |Im z| <= this is real (fort.9 prints 6 significant digits; AUTO's
# FLOWKM returns exact zeros for real multipliers).
REAL_TOL = 1e-10
# An AUTO label is accepted only when its critical multiplier lies within LABEL_TOL of
# where its type puts it: |z - 1| for LP and BP, |z + 1| for PD, ||z| - 1| for TR.
# Measured: the paper's events at amplitudes <= 0.15 lie within 9e-5 of it, the accepted
# labels of the whole regression family (tests/test_events_family.py with
# FLEXMECH_EVENTS_FAMILY=full) within 8.4e-3 (sc19: NTST 40's multipliers near sharp
# large-amplitude folds); the false labels of the issue are 0.06
# (0.988 +- 0.058i), 0.14 (the "17 times" fold) and 0.74 (0.264) away.  A label just
# outside is not lost: its count change is re-run and located on a finer mesh.
LABEL_TOL = 1e-2
# Where each event type puts its critical multiplier.
TARGET = {"LP": 1.0, "BP": 1.0, "PD": -1.0}
# The count each kind of crossing changes, and the name of the event it makes.
KIND_OF_COUNT = {"n_plus": "LP", "n_minus": "PD", "n_complex": "TR"}


@dataclass(frozen=True)
class Counts:
    """Non-trivial Floquet multipliers outside the unit circle, by side.

    n_plus: real, > 1 (left through +1); n_minus: real, < -1 (through -1); n_complex:
    complex-conjugate pairs (each pair counted once)."""

    n_plus: int
    n_minus: int
    n_complex: int

    @property
    def unstable(self) -> int:
        """How many multipliers lie outside (a pair counts twice)."""
        return self.n_plus + self.n_minus + 2 * self.n_complex

    def as_tuple(self) -> tuple[int, int, int]:
        return (self.n_plus, self.n_minus, self.n_complex)

    def __str__(self) -> str:
        return f"(+{self.n_plus}, -{self.n_minus}, c{self.n_complex})"


def nontrivial(multipliers) -> np.ndarray:
    """The multipliers without the trivial one (the one closest to 1)."""
    m = np.asarray(multipliers, dtype=complex)
    if m.size == 0:
        return m
    return np.delete(m, int(np.argmin(np.abs(m - 1.0))))


def count(multipliers) -> Counts | None:
    """`Counts` of one orbit's multipliers (None when AUTO wrote none for it)."""
    m = nontrivial(multipliers)
    if m.size == 0:
        return None
    out = m[np.abs(m) > 1.0 + COUNT_TOL]
    real = np.abs(out.imag) <= REAL_TOL
    return Counts(int(np.sum(real & (out.real > 0))), int(np.sum(real & (out.real < 0))),
                  int(np.sum(~real)) // 2)


def crossings(before: Counts, after: Counts) -> list[tuple[str, int]]:
    """The crossings of the unit circle that take `before` to `after`: (kind, direction),
    kind ``LP`` (+1), ``PD`` (-1) or ``TR`` (a complex pair), direction +1 when leaving.

    A complex pair outside the circle may meet on the real axis and split into two real
    multipliers on one side (or the reverse) without any crossing: n_complex changes by
    one and n_plus (or n_minus) by two the other way, the number outside stays.  Such
    collisions are taken out first; every change left is one crossing per unit."""
    dp = after.n_plus - before.n_plus
    dm = after.n_minus - before.n_minus
    dc = after.n_complex - before.n_complex
    for _ in range(abs(dc)):
        if dc < 0 and dp >= 2:
            dc, dp = dc + 1, dp - 2
        elif dc < 0 and dm >= 2:
            dc, dm = dc + 1, dm - 2
        elif dc > 0 and dp <= -2:
            dc, dp = dc - 1, dp + 2
        elif dc > 0 and dm <= -2:
            dc, dm = dc - 1, dm + 2
    out = []
    for kind, d in (("LP", dp), ("PD", dm), ("TR", dc)):
        out += [(kind, 1 if d > 0 else -1)] * abs(d)
    return out


def critical(kind: str, multipliers) -> complex | None:
    """The non-trivial multiplier that makes an event of type `kind`: the one nearest +1
    (LP, BP), -1 (PD), or, for TR, the complex one nearest the unit circle."""
    m = nontrivial(multipliers)
    m = m[np.abs(m) > 1e-3]          # the oscillator's ~3.5e-6 is no candidate
    if kind == "TR":
        m = m[np.abs(m.imag) > REAL_TOL]
    if m.size == 0:
        return None
    return complex(m[int(np.argmin([distance(kind, z) for z in m]))])


def distance(kind: str, z: complex | None) -> float:
    """How far `z` is from where an event of type `kind` puts its critical multiplier."""
    if z is None:
        return float("nan")
    if kind in TARGET:
        return abs(z - TARGET[kind])
    return abs(abs(z) - 1.0)
