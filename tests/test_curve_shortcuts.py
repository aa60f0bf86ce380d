"""Shortcuts of a resonance curve that must not change its result (issue 10): a curve the
sweep from V_min finds whole (it reaches V_max below the amplitude stop) skips the
further seed homotopies, and its events, rejected labels and unresolved changes are
those of the same curve with every seed run (`seed_all=True`, the former way)."""
import json

import pytest

from flexmech_auto.continuation.curve import compute_curve

pytestmark = [pytest.mark.auto, pytest.mark.slow]

CASES = [
    # (model, parameters, V_min, V_max, amp_max): the paper's Fig. 4 curve (whole), a
    # curve whose peaks pass amp_max (in pieces: the seeds run), a four-bar (Fig. 8)
    ("slider_crank", {"R1": 0.04, "M": 2.0, "mu1": 0.085}, 0.1, 1.35, 0.5),
    ("slider_crank", {"R1": 0.2, "M": 2.0, "mu1": 0.085}, 0.1, 1.35, 0.3),
    ("four_bar", {"R1": 0.08, "R3": 0.7, "R4": 0.9, "M": 2.0, "mu1": 0.01}, 0.2, 1.35, 0.5),
]


def _result(curve):
    return ([(e.type, e.V, e.amplitude, e.label) for e in curve.events],
            [(r.type, r.V, r.reason) for r in curve.rejected],
            [(u.kind, u.V) for u in curve.unresolved])


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-R1={c[1]['R1']}-amp_max={c[4]}")
def test_curve_found_whole_skips_the_further_seeds_and_keeps_every_event(case, auto_install, tmp_path):
    model, values, V_min, V_max, amp_max = case
    fast = compute_curve(model, values, V_min, V_max, tmp_path / "fast", amp_max=amp_max, install=auto_install,
                         progress=None)
    full = compute_curve(model, values, V_min, V_max, tmp_path / "full", amp_max=amp_max, install=auto_install,
                         progress=None, seed_all=True)
    assert _result(fast) == _result(full)
    whole = fast.n_pieces == 1 and fast.V[0] == pytest.approx(V_min) and fast.V[-1] == pytest.approx(V_max, abs=1e-6)
    ran = {p.name for p in (tmp_path / "fast" / "raw").glob("b.homotopy*")}
    assert (ran == {"b.homotopy"}) == whole, f"homotopies run: {sorted(ran)}"
    assert len({p.name for p in (tmp_path / "full" / "raw").glob("b.homotopy*")}) == 5
    cost = json.loads((tmp_path / "fast" / "events.json").read_text())["cost"]
    assert cost["auto_runs"] <= json.loads((tmp_path / "full" / "events.json").read_text())["cost"]["auto_runs"]
