"""Slider-crank `Mechanism` (Beale & Lee 1996, section 4.1): energies, constraints,
assembly guess and parameter validation, checked against the paper's formulas typed in
here (eq. numbers from the paper; clean forms from the project's reading notes)."""

import math
import random

import pytest
import sympy as sp

from flexmech_auto.mechanisms import Mechanism, Parameter, slider_crank

u, xi = sp.symbols("u xi")
R1, V, M, mu1, F = sp.symbols("R1 V M mu1 F")
# plain symbols standing for the coordinates and speeds (the mechanism uses functions of u)
g, gd, ph, phd, sd = sp.symbols("g g_d ph ph_d s_d")


def as_symbols(mech, expr):
    """Replace q(u) -> symbol, q'(u) -> symbol_d in a mechanism expression."""
    out = {}
    for qf in mech.coordinates:
        n = qf.func.__name__
        out[sp.Derivative(qf, u)] = sp.Symbol(n + "_d")
        out[qf] = sp.Symbol(n)
    return sp.sympify(expr).xreplace(out)


def expands_to_zero(expr):
    """Trigonometric polynomial identity test: rewritten with exp(i x), it expands to 0."""
    return sp.expand(sp.expand(expr).rewrite(sp.exp)) == 0


@pytest.fixture(scope="module")
def one_mode():
    return slider_crank()


def test_slider_crank_coordinates_and_parameters_use_the_auto_names(one_mode):
    assert one_mode.coordinate_names == ("gamma", "phi", "S")
    assert [q.func.__name__ for q in one_mode.independent] == ["gamma"]
    assert one_mode.parameter_names == ("R1", "V", "M", "mu1", "F")
    # defaults: section 4.1.1 (R1 = 0.04, M = 2, mu1 = 0.085, F = 0)
    assert one_mode.defaults == {"R1": 0.04, "V": 0.5, "M": 2.0, "mu1": 0.085, "F": 0.0}
    assert one_mode.time == u
    two = slider_crank(n_modes=2)
    assert two.coordinate_names == ("gamma1", "gamma2", "phi", "S")
    assert two.name != one_mode.name


def test_slider_crank_kinetic_energy_equals_integral_of_eq_25(one_mode):
    # Eq. (24)-(25), scaled by mbar L^3 omega^2: rod velocity in frame components
    # (R1 sin(phi-u) - gamma sin(pi xi) phi', R1 cos(phi-u) + xi phi' + gamma' sin(pi xi)),
    # plus the slider's M S'^2 / 2.  Integrated here with plain sympy.integrate.
    mode = sp.sin(sp.pi * xi)
    v1 = R1 * sp.sin(ph - u) - g * mode * phd
    v2 = R1 * sp.cos(ph - u) + xi * phd + gd * mode
    T_paper = sp.integrate(sp.expand((v1**2 + v2**2) / 2), (xi, 0, 1)) + M * sd**2 / 2
    T = as_symbols(one_mode, one_mode.kinetic_energy).subs(
        {sp.Symbol("gamma"): g, sp.Symbol("gamma_d"): gd, sp.Symbol("phi"): ph,
         sp.Symbol("phi_d"): phd, sp.Symbol("S_d"): sd})
    assert expands_to_zero(T - T_paper)


def test_slider_crank_foreshortening_kinematics_adds_the_foreshortening_velocity():
    # With foreshortening in the kinematics the rod point is (xi - w) e1 + v e2 with
    # w(xi) = int_0^xi v_x^2/2 (eq. 2, 23), so the frame velocity gains -w' on e1 and
    # -w phi' on e2.  Computed here independently from eq. (23) and compared; dropping
    # those two terms (w -> 0) gives back eq. (25), i.e. the default energy.
    mech = slider_crank(kinematics="exact")
    default = slider_crank()
    mode = sp.sin(sp.pi * xi)
    w = sp.integrate((g * sp.diff(mode, xi))**2 / 2, (xi, 0, xi))
    w_dot = sp.diff(w, g) * gd
    v1 = R1 * sp.sin(ph - u) - g * mode * phd - w_dot
    v2 = R1 * sp.cos(ph - u) + (xi - w) * phd + gd * mode
    T_fs = sp.integrate(sp.expand((v1**2 + v2**2) / 2), (xi, 0, 1)) + M * sd**2 / 2
    rename = {sp.Symbol("gamma"): g, sp.Symbol("gamma_d"): gd, sp.Symbol("phi"): ph,
              sp.Symbol("phi_d"): phd, sp.Symbol("S_d"): sd}
    T_mech = as_symbols(mech, mech.kinetic_energy).subs(rename)
    T_default = as_symbols(default, default.kinetic_energy).subs(rename)
    assert expands_to_zero(T_mech - T_fs)
    extra = sp.expand(T_mech - T_default)
    assert extra != 0
    # every extra term carries the foreshortening, i.e. at least gamma^2 or gamma gamma'
    assert extra.subs({g: 0}) == 0
    # the constraints and potential do not depend on the option
    assert mech.holonomic_constraints == default.holonomic_constraints
    assert mech.potential_energy == default.potential_energy


@pytest.mark.parametrize("n_modes", [1, 2, 3])
def test_slider_crank_tip_foreshortening_and_bending_energy_per_mode(n_modes):
    # u_s(L)/L = (pi^2/4) sum k^2 gamma_k^2 (NOTES: pi^2 q1^2/(4L) for one mode), and
    # U = sum k^4 gamma_k^2 / (4 V^2) - F S: mode k has scaled frequency k^2 / V.
    mech = slider_crank(n_modes=n_modes)
    gammas = [sp.Symbol(q.func.__name__) for q in mech.independent]
    ell = 1 - sp.pi**2 / 4 * sum((k + 1)**2 * gk**2 for k, gk in enumerate(gammas))
    Phi1 = as_symbols(mech, mech.holonomic_constraints[0])
    phi = sp.Symbol("phi")
    assert sp.expand(Phi1 - (R1 * sp.sin(u) + ell * sp.sin(phi))) == 0
    U = as_symbols(mech, mech.potential_energy)
    U_expected = sum((k + 1)**4 * gk**2 for k, gk in enumerate(gammas)) / (4 * V**2) \
        - F * sp.Symbol("S")
    assert sp.expand(U - U_expected) == 0
    # modal damping: -mu1 * (modal mass 1/2) * gamma_k'
    for gk, Q in zip(gammas, mech.generalized_forces):
        assert sp.expand(as_symbols(mech, Q) + mu1 * sp.Symbol(f"{gk}_d") / 2) == 0
    assert mech.generalized_forces[n_modes:] == (0, 0)


def test_slider_crank_rigid_assembly_guess_closes_the_loop_at_R1_zero(one_mode):
    # R1 = 0, gamma = 0: the rod lies on the X axis, phi = 0, S = 0; Phi = 0 exactly.
    sub = {one_mode.independent[0]: 0}
    sub.update(dict(zip(one_mode.dependent, one_mode.assembly_guess)))
    for c in one_mode.holonomic_constraints:
        assert sp.simplify(c.subs(sub).subs(R1, 0)) == 0
    assert [e.subs(R1, 0) for e in one_mode.assembly_guess] == [0, 0]


def test_slider_crank_rigid_assembly_guess_closes_the_loop_at_random_crank_angles(one_mode):
    # gamma = 0, random u in [0, 2 pi) and R1 in [0, 0.99): |Phi| < 1e-12 (double precision).
    sub = {one_mode.independent[0]: 0}
    sub.update(dict(zip(one_mode.dependent, one_mode.assembly_guess)))
    residual = sp.lambdify((u, R1), [c.subs(sub) for c in one_mode.holonomic_constraints])
    rng = random.Random(1996)
    for _ in range(200):
        vals = residual(rng.uniform(0, 2 * math.pi), rng.uniform(0, 0.99))
        assert max(abs(x) for x in vals) < 1e-12
    # symbolically as well: Phi with the guess simplifies to 0 for every u and R1 < 1
    for c in one_mode.holonomic_constraints:
        assert sp.simplify(sp.expand_trig(c.subs(sub))) == 0


def test_slider_crank_rejects_crank_longer_than_rod(one_mode):
    with pytest.raises(ValueError, match=r"R1.*\(0, 1\)"):
        one_mode.validate({"R1": 1.2})


@pytest.mark.parametrize("name, value, range_text", [
    ("V", 0.0, "(0, inf)"), ("M", -1.0, "(0, inf)"), ("mu1", -0.01, "[0, inf)"),
    ("F", math.nan, "(-inf, inf)"), ("R1", -0.1, "(0, 1)"), ("R1", 0.0, "(0, 1)"),
])
def test_slider_crank_parameter_out_of_range_names_parameter_and_range(one_mode, name,
                                                                         value, range_text):
    with pytest.raises(ValueError) as err:
        one_mode.validate({name: value})
    assert name in str(err.value) and range_text in str(err.value)


def test_slider_crank_unknown_parameter_lists_known_names(one_mode):
    with pytest.raises(ValueError) as err:
        one_mode.validate({"omega": 3.0})
    msg = str(err.value)
    assert "omega" in msg
    for known in ("R1", "V", "M", "mu1", "F"):
        assert known in msg


def test_slider_crank_validate_completes_with_defaults(one_mode):
    values = one_mode.validate({"V": 0.8034, "F": -0.3})
    assert values == {"R1": 0.04, "V": 0.8034, "M": 2.0, "mu1": 0.085, "F": -0.3}
    assert one_mode.parameter("mu1").range_text == "[0, inf)"
    with pytest.raises(ValueError, match="known parameters"):
        one_mode.parameter("R2")


def test_mechanism_rejects_inconsistent_declarations(one_mode):
    import dataclasses
    with pytest.raises(ValueError, match="one entry per coordinate"):
        dataclasses.replace(one_mode, generalized_forces=(0,))
    with pytest.raises(ValueError, match="as many holonomic constraints"):
        dataclasses.replace(one_mode, holonomic_constraints=one_mode.holonomic_constraints[:1])
    with pytest.raises(ValueError, match="undeclared symbols"):
        dataclasses.replace(one_mode, potential_energy=one_mode.potential_energy + sp.Symbol("k"))
    with pytest.raises(ValueError, match="duplicate parameter"):
        dataclasses.replace(one_mode, parameters=one_mode.parameters + one_mode.parameters[:1])
    with pytest.raises(ValueError, match="outside"):
        Parameter("R1", R1, 2.0, "crank", "a / L", lower=0.0, upper=1.0)
    assert isinstance(one_mode, Mechanism)
    with pytest.raises(ValueError, match="n_modes"):
        slider_crank(n_modes=0)
