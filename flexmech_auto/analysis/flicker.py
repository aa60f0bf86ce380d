"""Unresolved changes that flicker: the counts flipping back and forth at one sharp turn
of a branch, reported once (issue 20).

At a sharp fold of a doubled branch the multipliers of orbits 1e-7 apart in V can differ
by more than their distance to the circle (the collocation is ill-conditioned there), so
the counts change at every few orbits and every re-run finds more changes than it
settles.  Each is a true statement about the multipliers AUTO gave, but one hundred and
eighty of them say one thing: here the counts cannot be settled.  Pure: no AUTO, no files.
"""

from __future__ import annotations

import numpy as np

from .resonance import Unresolved


# Unresolved changes of one kind whose brackets lie within this of each other (relative
# to V), FLICKER_MIN or more of them and both ways, are one change reported once: the
# counts flip back and forth at a sharp fold where neighbouring orbits' multipliers differ
# by more than their distance to the circle (the M = 9.2 rig's period-2 branch on the wide
# window: 187 LP changes, 96 out and 91 in, within V 0.2565693-0.2565916, the pair's
# trace jumping by 0.04 between orbits 5e-7 apart; issue 20).
FLICKER_SPAN = 2e-4
FLICKER_MIN = 4


def merged(records: list[Unresolved]) -> list[Unresolved]:
    """`records` with each flicker (module constants above) as one `Unresolved` over its
    whole extent, its reason saying how many changes it stands for; the rest as they are,
    in their order."""
    def near(a: Unresolved, b: Unresolved) -> bool:
        return a.kind == b.kind and a.piece == b.piece and \
            min(b.V) - max(a.V) <= FLICKER_SPAN * max(abs(min(b.V)), 1e-3)

    countable = sorted((u for u in records if u.kind in ("LP", "PD", "TR") and u.counts_before is not None),
                       key=lambda u: (u.kind, u.piece, min(u.V)))
    groups: list[list[Unresolved]] = []
    for u in countable:
        if groups and near(groups[-1][-1], u):
            groups[-1].append(u)
        else:
            groups.append([u])
    replaced: dict[int, Unresolved | None] = {}    # id of a record -> its merged record, None: dropped
    for g in groups:
        ways = {(u.counts_before, u.counts_after) for u in g}
        if len(g) < FLICKER_MIN or not any((b, a) in ways for a, b in ways):
            continue
        lo, hi = min(g, key=lambda u: min(u.V)), max(g, key=lambda u: max(u.V))
        out = sum(1 for u in g if u.counts_after.unstable > u.counts_before.unstable)
        reason = (f"{len(g)} count changes ({out} out, {len(g) - out} in) back and forth within V = "
                  f"{min(lo.V):.7g} - {max(hi.V):.7g}: the multipliers of neighbouring orbits differ there by more "
                  f"than their distance to the circle, and smaller steps do not settle them ({lo.reason})")
        replaced.update({id(u): None for u in g[1:]})
        replaced[id(g[0])] = Unresolved(lo.kind, (min(lo.V), max(hi.V)),
                                        (lo.amplitude[int(np.argmin(lo.V))], hi.amplitude[int(np.argmax(hi.V))]),
                                        lo.counts_before, hi.counts_after, lo.source, reason, lo.piece)
    kept = (replaced.get(id(u), u) for u in records)
    return [u for u in kept if u is not None]
