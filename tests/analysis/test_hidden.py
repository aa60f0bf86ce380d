"""The criterion for a crossing hidden inside one step (analysis/hidden.py), on synthetic
runs: a complex pair through the negative or positive real axis between two orbits where
it is complex, a real multiplier dipping through -1, and what is not one."""
import numpy as np

from flexmech_auto.analysis.events import account_run
from flexmech_auto.analysis.hidden import (MAX_TURN, NEGATIVE_AXIS, POSITIVE_AXIS, hidden_crossings, through_zero,
                                           watched)
from flexmech_auto.analysis.resonance import Event, ResonanceCurve
from flexmech_auto.analysis.stability import count

OSC = 3.5e-6


def _mults(*z):
    return np.array([1.0, *z, OSC], complex)


def _pair(rho, theta):
    return _mults(rho * np.exp(1j * theta), rho * np.exp(-1j * theta))


def _run(mults, labels=(), dV=0.01):
    n = len(mults)
    V = 0.6 + dV * np.arange(n)
    amp = np.full(n, 0.05)
    events = [Event(kind, V[i], amp[i], mults[i], i, "sweep", 0, 10 + i) for kind, i in labels]
    return ResonanceCurve("toy", {"R1": 0.1}, V, amp, np.array([count(m).unstable == 0 for m in mults]),
                          np.ones(n, int), np.arange(1, n + 1), list(mults), events)


def _hidden(run):
    return hidden_crossings(run.V, run.amplitude, run.multipliers, run.counts)


def test_through_zero_asks_the_parabola_through_the_step_and_its_neighbours():
    t = np.arange(5.0)
    dip = lambda m: [(x - 2.5) ** 2 + m for x in t]
    assert through_zero(t, dip(-0.05), 2)                     # a zero inside the step
    assert not through_zero(t, dip(0.3), 2)                   # a minimum 0.3 a dt**2 above 0
    assert through_zero(t, dip(0.02), 2)                      # too shallow to tell (DEPTH = 0.05)
    assert not through_zero(t, [(x - 1.2) ** 2 - 0.01 for x in t], 2)     # the vertex in another step
    assert not through_zero(t, [None, 0.05, 0.01, None, None], 1)         # two samples: no verdict


def test_watched_quantities_are_the_characteristic_polynomial_at_minus_and_plus_one():
    q_minus, q_plus, gap = watched(_pair(0.887, 2.6))
    z = 0.887 * np.exp(2.6j)
    assert np.isclose(q_minus, abs(1 + z) ** 2) and np.isclose(q_plus, abs(1 - z) ** 2)
    assert np.isclose(gap, 1 - 0.887)
    # real multipliers: the product's factors, no complex pair
    assert np.isclose(watched(_mults(-0.9, -0.5))[0], 0.1 * 0.5) and watched(_mults(-0.9, -0.5))[2] is None


def _collision(rho, eps, deltas, axis=-1):
    """A weakly excited mode's pair near a collision on the real axis at `axis`, at
    detunings `deltas`: complex rho exp(+-i phi), phi = sqrt(delta**2 - eps**2) from the
    axis, outside the real interval |delta| < eps; the reals axis * rho exp(+-sigma),
    sigma = sqrt(eps**2 - delta**2), inside it."""
    out = []
    for d in deltas:
        if abs(d) > eps:
            phi = np.sqrt(d * d - eps * eps)
            out.append(_pair(rho, np.pi - phi if axis < 0 else phi))
        else:
            sigma = np.sqrt(eps * eps - d * d)
            out.append(_mults(axis * rho * np.exp(sigma), axis * rho * np.exp(-sigma)))
    return out


def test_slider_crank_reproducers_sweep_orbits_around_its_flip_zone_flag_the_step_that_hides_it():
    # the sweep of slider-crank M = 1.5, mu1 = 0.0395, R1 = 0.09, F = 0.015 (issue 19)
    # around its flip zone 0.613305-0.616725: no count change, nothing within 0.03 of -1
    V = [0.591028, 0.600843, 0.610630, 0.620382, 0.630088, 0.639735]
    amp = [0.03619, 0.03782, 0.03964, 0.04165, 0.04386, 0.04629]
    m = [_pair(abs(z), np.angle(z)) for z in (-0.7764 + 0.4277j, -0.8526 + 0.2441j)] + \
        [_mults(-0.9631, -0.8174), _mults(-0.9298, -0.8476)] + \
        [_pair(abs(z), np.angle(z)) for z in (-0.8484 + 0.2634j, -0.7707 + 0.4432j)]
    run = _run(m)
    run = type(run)(run.model, run.parameters, np.array(V), np.array(amp), run.stable, run.branch, run.point,
                    run.multipliers, [])
    assert [(h.lo, h.kind, h.why) for h in _hidden(run)] == [(2, "PD", NEGATIVE_AXIS)]
    (c,) = account_run(run).pending
    assert (c.kind, c.lo, c.hi, c.near_kind) == ("near", 2, 3, "PD")


def test_a_flip_zone_between_two_orbits_where_the_pair_is_complex_is_flagged():
    # rho = 0.887, eps = 0.2 > (1 - rho) / sqrt(rho) = 0.12: a zone; the sweep's orbits at
    # detunings -0.75, -0.25, 0.25, 0.75 all complex (-0.877 +- 0.133i next to the step)
    run = _run(_collision(0.887, 0.2, (-1.25, -0.75, -0.25, 0.25, 0.75, 1.25)))
    assert [(h.lo, h.kind) for h in _hidden(run)] == [(2, "PD")]


def test_four_bar_follower_pair_through_plus_one_at_a_resonance_is_a_hidden_fold():
    # V = r / n: the follower pair (rho = 0.969) splits on the positive axis
    run = _run(_collision(0.969, 0.1, (-0.75, -0.45, -0.15, 0.15, 0.45, 0.75), axis=+1))
    assert [(h.lo, h.kind, h.why) for h in _hidden(run)] == [(2, "LP", POSITIVE_AXIS)]
    (c,) = account_run(run).pending
    assert c.why == POSITIVE_AXIS and (c.lo, c.hi) == (2, 3)


def test_a_pair_passing_the_axis_clear_of_minus_one_or_aliased_hides_nothing():
    # no excitation (eps = 0): |1 + z|**2 >= (1 - rho)**2 = 0.04, far above DEPTH a dt**2
    assert _hidden(_run(_collision(0.8, 0.0, (-1.25, -0.75, -0.25, 0.25, 0.75, 1.25)))) == []
    # a pair deep inside, excited, still far from -1
    assert _hidden(_run(_collision(0.54, 0.2, (-1.25, -0.75, -0.25, 0.25, 0.75, 1.25)))) == []
    # a pair turning by more than MAX_TURN a step is not followed (no verdict)
    turn = MAX_TURN + 0.2
    shown = [abs(np.angle(np.exp(1j * (2.0 + turn * k)))) for k in range(5)]
    assert _hidden(_run([_pair(0.95, a) for a in shown])) == []


def test_a_real_multiplier_dipping_through_minus_one_within_a_step_is_a_hidden_flip():
    d = lambda m: [0.02 * (x - 2.5) ** 2 + m for x in range(6)]         # |1 + z| at the orbits
    (h,) = _hidden(_run([_mults(-1 + x, 0.3) for x in d(-0.002)]))
    assert (h.lo, h.kind) == (2, "PD")
    # a multiplier coming to 0.01 of -1 and turning away is not
    assert _hidden(_run([_mults(-1 + x, 0.3) for x in d(0.01)])) == []


def test_a_hidden_step_next_to_a_label_of_its_kind_is_left_to_the_label():
    m = [_mults(-1 + x, 0.3) for x in (0.123, 0.043, 0.003, 0.003, 0.043)] + [_mults(-1.0 - 2e-6, 0.3),
                                                                              _mults(-1.3, 0.3)]
    run = _run(m, labels=[("PD", 5)])
    assert any(h.lo == 2 and h.kind == "PD" for h in _hidden(run))
    acc = account_run(run)
    assert not any(c.kind == "near" for c in acc.pending)


def _free(rho, rate, V, offset=0.3):
    """The unexcited pair of a mode with free rate `rate` at the speeds V: rho exp(+-i
    (2 pi rate / V + offset))."""
    return [rho * np.exp(1j * (2 * np.pi * rate / v + offset)) for v in V]


def _with(run_mults, extra):
    """Each orbit's multipliers with one more pair."""
    return [np.r_[m, z, np.conj(z)] for m, z in zip(run_mults, extra)]


def test_slider_crank_higher_modes_turning_freely_are_left_out_and_the_first_modes_zone_still_found():
    # A rod's modes 2 and 3 (r = 4 and 9, |z| = exp(-pi mu1) = 0.766) turn by 2 pi r dV /
    # V**2 = 0.55-0.70 and 1.2-1.6 rad a step over V = 0.6-0.65 (FOLLOW_TURN 0.5): their
    # factors of |prod (1 +- z)| make the parabola test flag steps where nothing crosses.
    # Given the modes' rates they are recognized as free and left out; mode 1's zone (rho
    # = 0.887, eps = 0.2) is found, and nothing else.
    zone = _collision(0.887, 0.2, (-1.25, -0.75, -0.25, 0.25, 0.75, 1.25))
    V = 0.6 + 0.01 * np.arange(len(zone))
    rates = (1.0, 4.0, 9.0)

    def higher(mults):
        return _run(_with(_with(mults, _free(0.766, 4.0, V, 0.3)), _free(0.766, 9.0, V, 1.3)))

    free_only = higher([_mults() for _ in zone])
    assert [(h.lo, h.kind) for h in _hidden(free_only)] == [(0, "LP"), (2, "PD")]     # without the rates
    assert hidden_crossings(free_only.V, free_only.amplitude, free_only.multipliers, free_only.counts,
                            rates=rates) == []
    both = higher(zone)
    assert [(h.lo, h.kind) for h in hidden_crossings(both.V, both.amplitude, both.multipliers, both.counts,
                                                    rates=rates)] == [(2, "PD")]
    # the account takes the rates too
    assert [(c.lo, c.near_kind) for c in account_run(both, rates=rates).pending] == [(2, "PD")]


def test_a_fast_modes_pair_that_does_not_turn_freely_stays_in():
    # a pair colliding on the negative axis (its angle near pi, not turning at 2 pi 4 / V),
    # given as a fast mode's (r = 4: 0.55-0.70 rad a step): excited, not free, so it stays
    # in and its zone is found as without the rates (were it left out, nothing would be)
    zone = _run(_collision(0.887, 0.2, (-1.25, -0.75, -0.25, 0.25, 0.75, 1.25)))
    assert [(h.lo, h.kind) for h in hidden_crossings(zone.V, zone.amplitude, zone.multipliers, zone.counts,
                                                    rates=(0.2, 4.0))] == [(2, "PD")]
