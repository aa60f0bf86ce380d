"""Unresolved changes that flicker (analysis/flicker.py): the counts flipping back and
forth at one sharp fold are reported once, with how many changes the record stands for;
changes that do not flicker stay as they are.  Synthetic records shaped like the M = 9.2
rig's period-2 branch on the issue-20 wide window (187 LP changes within V 0.2565693 -
0.2565916), no AUTO."""
from flexmech_auto.analysis.flicker import FLICKER_MIN, merged
from flexmech_auto.analysis.resonance import Unresolved
from flexmech_auto.analysis.stability import Counts

IN, OUT = Counts(0, 0, 0), Counts(1, 0, 0)


def _u(v, before, after, kind="LP", w=2e-7):
    return Unresolved(kind, (v, v + w), (0.1868, 0.1868), before, after, "switch.fw.r3.1.1.1.1",
                      "still pending after 5 rounds (DSMAX = 1.53e-07)")


def test_rig_period_2_fold_flicker_is_one_unresolved_change_saying_how_many():
    flips = [_u(0.2565693 + 1.2e-7 * k, OUT if k % 2 else IN, IN if k % 2 else OUT) for k in range(187)]
    far = _u(0.4164, IN, OUT, kind="PD")
    (one, other) = merged(flips + [far])
    assert other == far
    assert one.kind == "LP" and one.V[0] == flips[0].V[0] and one.V[1] == flips[-1].V[1]
    assert (one.counts_before, one.counts_after) == (IN, OUT)
    assert one.reason.startswith("187 count changes (94 out, 93 in) back and forth within V = 0.2565693")


def test_changes_one_way_or_too_few_or_apart_are_kept_each():
    one_way = [_u(0.30 + 1e-6 * k, IN, OUT) for k in range(6)]
    assert merged(one_way) == one_way                                 # no way back: not a flicker
    few = [_u(0.30 + 1e-6 * k, IN if k % 2 else OUT, OUT if k % 2 else IN) for k in range(FLICKER_MIN - 1)]
    assert merged(few) == few
    apart = [_u(0.30 + 0.01 * k, IN if k % 2 else OUT, OUT if k % 2 else IN) for k in range(6)]
    assert merged(apart) == apart                                     # 0.01 apart: distinct changes
    mixed = [_u(0.30 + 1e-6 * k, IN if k % 2 else OUT, OUT if k % 2 else IN, kind="LP" if k < 3 else "PD")
             for k in range(6)]
    assert merged(mixed) == mixed                                     # 3 and 3 of two kinds
