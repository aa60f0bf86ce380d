"""Mechanisms built from parts (`flexmech_auto.mechanisms.parts`).

The paper's slider-crank and four-bar are now built from parts; the hand-written factories
they replaced are kept in tests/reference_mechanisms/ as the reference.  Issue 12 asks for
the same equations (FUNC at random states equal to 1e-12) and the same events; the events
follow from identical C, which is checked byte for byte.
"""
import numpy as np
import pytest
import sympy as sp

from flexmech_auto.codegen.auto_c import layout_of, render_c
from flexmech_auto.catalog import catalog_entry
from flexmech_auto.eom import derive_eom
from flexmech_auto.mechanisms import four_bar, four_bar_2flex, parts, slider_crank
from flexmech_auto.mechanisms.parts import Crank, FlexibleLink, GroundPivot, RigidLink, Slider, parameter, single_loop
from flexmech_auto.native import NativeFunc, build_shared_library
from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from reference_mechanisms.hand_four_bar import four_bar as hand_four_bar
from reference_mechanisms.hand_slider_crank import slider_crank as hand_slider_crank

# (catalog-like name, parts-built factory call, hand-written factory call)
VARIANTS = [
    ("slider_crank", lambda: slider_crank(), lambda: hand_slider_crank()),
    ("slider_crank_2mode", lambda: slider_crank(2), lambda: hand_slider_crank(2)),
    ("slider_crank_3mode", lambda: slider_crank(3), lambda: hand_slider_crank(3)),
    ("slider_crank_exact", lambda: slider_crank(kinematics="exact"),
     lambda: hand_slider_crank(kinematics="exact")),
    ("four_bar", lambda: four_bar(), lambda: hand_four_bar()),
    ("four_bar_cw", lambda: four_bar(direction=-1), lambda: hand_four_bar(direction=-1)),
    ("four_bar_crossed", lambda: four_bar(branch="crossed"), lambda: hand_four_bar(branch="crossed")),
    ("four_bar_2mode", lambda: four_bar(2), lambda: hand_four_bar(2)),
]


@pytest.mark.parametrize("name, built, hand", VARIANTS, ids=[v[0] for v in VARIANTS])
def test_paper_mechanisms_from_parts_have_the_hand_written_energies_constraints_and_assembly(name, built, hand):
    a, b = built(), hand()
    assert a.coordinate_names == b.coordinate_names
    assert a.parameter_names == b.parameter_names and a.defaults == b.defaults
    assert [p.range_text for p in a.parameters] == [p.range_text for p in b.parameters]
    for field in ("kinetic_energy", "potential_energy"):
        assert sp.expand(getattr(a, field) - getattr(b, field)) == 0, field
    for x, y in zip(a.generalized_forces + a.holonomic_constraints + a.assembly_guess,
                    b.generalized_forces + b.holonomic_constraints + b.assembly_guess):
        assert x == y


SPEC_VARIANTS = ["slider_crank", "slider_crank_3mode", "slider_crank_exact", "four_bar", "four_bar_crossed"]


@pytest.mark.parametrize("name", SPEC_VARIANTS)
def test_paper_mechanisms_from_parts_generate_the_hand_written_c(name):
    # Byte-identical C: the same AUTO runs, hence the same events (issue 12).
    entry = catalog_entry(name)
    hand = {v[0]: v[2] for v in VARIANTS}[name]()
    texts = [render_c(derive_eom(mech), entry.spec) for mech in (entry.build(**entry.kwargs), hand)]
    assert texts[0] == texts[1]


@pytest.mark.parametrize("name", ["slider_crank_exact", "four_bar_crossed"])
def test_paper_mechanisms_from_parts_have_the_hand_written_func_to_1e12(name, auto_install, tmp_path):
    # FUNC compiled from both at 20 seeded random states: equal to 1e-12 (issue 12).  With
    # byte-identical C this holds by construction; it is kept as the check should
    # the printing of the two ever part.
    entry = catalog_entry(name)
    hand = {v[0]: v[2] for v in VARIANTS}[name]()
    texts = {tag: render_c(derive_eom(mech), entry.spec)
             for tag, mech in (("parts", entry.build(**entry.kwargs)), ("hand", hand))}
    eom = derive_eom(hand)
    layout = layout_of(eom)
    funcs = {}
    for tag, text in texts.items():
        src = tmp_path / tag / f"{name}.c"
        src.parent.mkdir()
        src.write_text(text)
        lib = build_shared_library(src, tmp_path / tag, install=auto_install,
                                   extra_sources=[CSRC / s for s in CSRC_SOURCES], include_dirs=[CSRC])
        funcs[tag] = NativeFunc(lib, layout.ndim, layout.npar)
    rng = np.random.default_rng(12)
    n_i = (layout.ndim - 2) // 2
    for _ in range(20):
        par = np.zeros(layout.npar)
        values = {"R1": rng.uniform(0.01, 0.15), "V": rng.uniform(0.2, 1.5), "M": rng.uniform(0.5, 10),
                  "mu1": rng.uniform(0, 0.2), "F": rng.uniform(-1, 1), "R3": 0.7, "R4": 0.9}
        for pname, slot in layout.parameters:
            par[slot] = values[pname]
        crank = rng.uniform(-np.pi, np.pi)
        state = np.r_[rng.uniform(-0.05, 0.05, n_i), rng.uniform(-0.5, 0.5, n_i), np.sin(crank), np.cos(crank)]
        np.testing.assert_allclose(funcs["parts"](state, par), funcs["hand"](state, par), rtol=1e-12, atol=1e-12)


def test_four_bar_2flex_stiff_follower_has_the_rigid_follower_energies_at_zero_deflection():
    # eta = eta' = 0: the flexible follower's kinetic energy is the slender rod's
    # M R3**2 phi3'**2 / 6 of four_bar, its chord R3, its strain energy zero.
    flex, rigid = four_bar_2flex(), four_bar()
    eta = flex.independent[1]
    still = {sp.Derivative(eta, flex.time): 0}
    T = flex.kinetic_energy.subs(still).subs(eta, 0)
    assert sp.expand(T - rigid.kinetic_energy) == 0
    assert [c.subs(eta, 0) for c in flex.holonomic_constraints] == list(rigid.holonomic_constraints)
    assert flex.potential_energy.subs(eta, 0) == rigid.potential_energy
    assert flex.coordinate_names == ("gamma", "eta", "phi2", "phi3")
    assert flex.parameter_names == ("R1", "V", "M", "mu1", "R3", "R4", "S3")


def test_four_bar_2flex_follower_mode_frequency_is_sqrt_S3_over_M_R3_cubed():
    # Follower mode j: modal mass M/2 (mass per length M/R3 over R3, times 1/2), modal
    # stiffness S3 j**4 / (2 R3**3 V**2), so its frequency over the coupler's is
    # j**2 sqrt(S3 / (M R3**3)) -- the number the docstring quotes.
    mech = four_bar_2flex(2)
    S3, M, R3, V = (mech.parameter(n).symbol for n in ("S3", "M", "R3", "V"))
    etas = mech.independent[2:]
    U = mech.potential_energy
    for j, eta in enumerate(etas, start=1):
        stiffness = sp.diff(U, eta, 2)
        mass = -mech.generalized_forces[1 + j] / mech.parameter("mu1").symbol / sp.Derivative(eta, mech.time)
        assert sp.simplify(mass - M / 2) == 0
        assert sp.simplify(stiffness / mass * V**2 - j**4 * S3 / (M * R3**3)) == 0


def test_offset_slider_crank_from_parts_closes_its_loop_and_checks_its_reach():
    # A user's own slider-crank: a rod of length 1.2 L, the slider line 0.1 L above the
    # crank pivot; the rigid assembly closes the loop over a turn on both branches.
    for branch in ("right", "left"):
        mech = single_loop("offset", [FlexibleLink("phi", length=1.2)], Slider(mass="M", offset=0.1),
                           [parameter("M", 1.0, "slider mass", lower=0.0)], branch=branch)
        values = mech.validate({"R1": 0.3})
        u = mech.time
        rigid = {q: 0 for q in mech.independent}
        guess = dict(zip(mech.dependent, mech.assembly_guess))
        res = sp.lambdify([u, *[p.symbol for p in mech.parameters]],
                          [c.subs(rigid).subs(guess) for c in mech.holonomic_constraints])
        for angle in np.linspace(0, 2 * np.pi, 13):
            assert np.max(np.abs(res(angle, *values.values()))) < 1e-13
        # S = 0 at the outer dead centre (crank and rod in line, away from O), S > 0 elsewhere
        S = sp.lambdify([u, *[p.symbol for p in mech.parameters]], mech.assembly_guess[1])
        dead = np.arctan2(0.1, np.sqrt(1.5**2 - 0.1**2))
        if branch == "right":
            assert abs(S(dead, *values.values())) < 1e-12
        assert min(S(a, *values.values()) for a in np.linspace(0, 2 * np.pi, 50)) > -1e-12
    with pytest.raises(ValueError, match=r"a1 \+ \|e\| < a2.*a1 \+ \|e\| = 1.2 >= a2 = 1.2"):
        mech.validate({"R1": 1.1})


def test_crank_rocker_with_flexible_follower_only_validates_grashof_with_its_own_lengths():
    # The follower is the reference link (length 1), the coupler rigid and longer.
    mech = single_loop("rocker", [RigidLink("phi2", "R2", mass="M2"), FlexibleLink("phi3")], GroundPivot("R4"),
                       [parameter("R2", 1.4, "coupler", lower=0.0), parameter("M2", 1.0, "coupler mass", lower=0.0),
                        parameter("R4", 1.3, "ground", lower=0.0)])
    assert mech.coordinate_names == ("gamma", "phi2", "phi3")
    mech.validate({"R1": 0.2})
    with pytest.raises(ValueError, match=r"a2 = R2 = 1.4.*crank cannot turn fully"):
        mech.validate({"R1": 0.95})


@pytest.mark.parametrize("links, end, match", [
    ([FlexibleLink("phi"), RigidLink("psi", 1.0)], Slider(), "a slider end takes one link"),
    ([FlexibleLink("phi")], GroundPivot(0.9), "a ground-pivot end takes two links"),
    ([RigidLink("phi", 1.0)], Slider(), "at least one link must be flexible"),
    ([FlexibleLink("phi", length="R7")], Slider(), "R7, which is no parameter"),
    ([FlexibleLink("phi", modes=0)], Slider(), "modes must be a positive integer"),
    ([FlexibleLink("phi", kinematics="full")], Slider(), "kinematics must be one of"),
])
def test_parts_that_do_not_make_a_single_loop_are_refused_with_the_reason(links, end, match):
    with pytest.raises(ValueError, match=match):
        single_loop("bad", links, end, [])


def test_parts_refuse_an_unknown_branch_and_a_bad_crank_direction():
    with pytest.raises(ValueError, match=r"branch must be one of \('open', 'crossed'\)"):
        single_loop("bad", [FlexibleLink("a"), RigidLink("b", 0.7)], GroundPivot(0.9), [], branch="left")
    with pytest.raises(ValueError, match="direction is 1"):
        single_loop("bad", [FlexibleLink("a")], Slider(), [], crank=Crank(2))


def test_parts_add_the_crank_speed_and_damping_parameters_when_missing():
    mech = single_loop("rod", [FlexibleLink("phi")], Slider(), [])
    assert mech.parameter_names == ("R1", "V", "mu1")
    assert mech.parameter("R1").range_text == parts.crank_parameter().range_text == "(0, inf)"
