"""Rigs in physical units on the models' parameters (flexmech_auto.physical.map_rig),
checked against conversions done by hand and against the models' own equations: each
model's kinetic and strain energy (flexmech_auto.mechanisms, SymPy), evaluated at the
mapped parameters, equals the physical energy written here in SI over mbar L**3 omega**2.
No AUTO runs (tests/test_rig_curve.py runs the curves).
"""
import math
from dataclasses import replace

import numpy as np
import pytest
import sympy as sp

from flexmech_auto.mechanisms.four_bar import four_bar
from flexmech_auto.mechanisms.four_bar_2flex import four_bar_2flex
from flexmech_auto.mechanisms.slider_crank import slider_crank
from flexmech_auto.physical import (EXPERIMENT, PAPER_M_PRINTED, PAPER_MU1, Rig, load_rig, map_rig,
                                    paper_experiment_rig, paper_rig, rig_from_dict)
from flexmech_auto.physical.units import INCH

EXAMPLE_RIG = __import__("pathlib").Path(__file__).resolve().parent.parent / "examples" / "four_bar_rig.toml"

# The example four-bar by hand (examples/four_bar_rig.toml), SI.
L, b, t, E, rho = 0.250, 12e-3, 3e-3, 70e9, 2700.0
EI, MBAR = E * b * t**3 / 12, rho * b * t
A1, A3, A4, M3 = 0.010, 0.175, 0.225, 0.0486
F1 = (math.pi / L) ** 2 * math.sqrt(EI / MBAR) / (2 * math.pi)       # pinned-pinned first frequency [Hz]


@pytest.fixture(scope="module")
def mechanisms():
    return {"slider_crank": slider_crank(), "four_bar": four_bar(), "four_bar_2flex": four_bar_2flex()}


def mapped(mech, rig, free=()):
    table = mech.parameter_table()
    return map_rig(rig, mech.name, table.dimensions, table.defaults.items(), free)


def test_paper_rig_through_the_general_description_is_the_experiments_numbers_bit_for_bit(mechanisms):
    # studies/experiment.py computes with these: R1 = a / L of SliderCrankRig, M = 9.2 set
    # (the masses' 9.2367 noted), mu1 = 0.085, F = 0, and V = rpm / 2280 with the same f1.
    old = paper_experiment_rig()
    for crank, R1 in zip(EXPERIMENT["crank_lengths_in"], old.crank_ratios):
        m = mapped(mechanisms["slider_crank"], paper_rig(crank))
        assert m.parameters == {"R1": R1, "M": PAPER_M_PRINTED, "mu1": PAPER_MU1, "F": 0.0}
        assert m.first_frequency == old.first_frequency
        for rpm in (690.0, 833.8, 2300.0):
            assert m.V_from_rpm(rpm) == old.V_from_rpm(rpm)
        assert m.rpm_from_V(0.36) == old.rpm_from_V(0.36)
        assert any("slider.mass gives M = 9.23671" in n for n in m.notes), m.notes
    # without the set M, the masses' own ratio
    m = mapped(mechanisms["slider_crank"], replace(paper_rig(1.0), parameters={}))
    assert m.parameters["M"] == pytest.approx(old.mass_ratio, rel=1e-14)


def test_four_bar_rig_in_mm_maps_to_the_hand_conversion(mechanisms):
    m = mapped(mechanisms["four_bar"], load_rig(EXAMPLE_RIG))
    assert m.reference == "phi2"
    assert m.parameters["R1"] == pytest.approx(A1 / L, rel=1e-14)
    assert m.parameters["R3"] == pytest.approx(A3 / L, rel=1e-14)
    assert m.parameters["R4"] == pytest.approx(A4 / L, rel=1e-14)
    assert m.parameters["M"] == pytest.approx(M3 / (MBAR * L), rel=1e-14)
    assert m.first_frequency == pytest.approx(F1, rel=1e-14)
    # V = omega / omega1; mu1 = 2 zeta / V at the reference speed
    assert m.V_from_rpm(6650.0) == pytest.approx(6650.0 / 60.0 / F1, rel=1e-14)
    assert m.parameters["mu1"] == pytest.approx(2 * 0.005 / (6650.0 / 60.0 / F1), rel=1e-14)
    assert m.deflection_mm(0.1) == pytest.approx(25.0, rel=1e-14)
    # the damping ratio the constant mu1 stands for grows with speed: zeta = mu1 V / 2
    (mode,) = m.damping
    assert mode.at_rpm[6650.0] == pytest.approx(0.005, rel=1e-14)
    assert mode.at_rpm[600.0] == pytest.approx(0.005 * 600 / 6650, rel=1e-12)


def _energies_at(mech, params, V):
    """The model's kinetic and potential energy with its parameters and V substituted."""
    subs = {p.symbol: params[p.name] for p in mech.parameters if p.name in params}
    subs[next(p.symbol for p in mech.parameters if p.name == "V")] = V
    return mech.kinetic_energy.subs(subs), mech.potential_energy.subs(subs)


def test_four_bar_2flex_rig_matches_its_own_energies(mechanisms):
    # A flexible steel follower 175 mm, 10 x 4 mm, on the example's coupler.
    mech = mechanisms["four_bar_2flex"]
    b3, t3, E3, rho3 = 10e-3, 4e-3, 200e9, 7850.0
    EI3, mbar3 = E3 * b3 * t3**3 / 12, rho3 * b3 * t3
    rig = rig_from_dict({"crank": {"length": "10 mm"}, "pivot": {"x": "225 mm"}, "mu1": 0.01,
                         "links": {"phi2": {"length": "250 mm", "E": "70 GPa", "width": "12 mm", "thickness": "3 mm",
                                            "density": "2700 kg/m^3"},
                                   "phi3": {"length": "175 mm", "E": "200 GPa", "width": "10 mm",
                                            "thickness": "4 mm", "density": "7850 kg/m^3"}}})
    m = mapped(mech, rig)
    assert m.parameters["S3"] == pytest.approx(EI3 / EI, rel=1e-14)
    assert m.parameters["M"] == pytest.approx(mbar3 * A3 / (MBAR * L), rel=1e-13)      # from M / R3 = mbar3 / mbar
    # The follower's first pinned-pinned mode over the coupler's, by hand
    w3 = (math.pi / A3) ** 2 * math.sqrt(EI3 / mbar3) / ((math.pi / L) ** 2 * math.sqrt(EI / MBAR))
    assert [d.frequency_ratio for d in m.damping if d.link == "phi3"] == [pytest.approx(w3, rel=1e-12)]
    # The model's strain energy at gamma = g, eta = h (the linkage's angles any) against
    # the physical beams': U = EI pi^4 g^2 / (4 L) + EI3 pi^4 L^2 h^2 / (4 a3^3), with
    # v = L g sin(pi x / L) and v3 = L h sin(pi x / a3), over mbar L^3 omega^2.
    rpm = 3000.0
    omega = 2 * math.pi * rpm / 60
    T, U = _energies_at(mech, m.parameters, float(m.V_from_rpm(rpm)))
    g, h = 0.013, -0.021
    state = {sp.Function("gamma")(sp.Symbol("u")): g, sp.Function("eta")(sp.Symbol("u")): h}
    physical_U = EI * math.pi**4 * g**2 / (4 * L) + EI3 * math.pi**4 * L**2 * h**2 / (4 * A3**3)
    assert float(U.subs(state)) == pytest.approx(physical_U / (MBAR * L**3 * omega**2), rel=1e-12)
    # The follower turning about its pivot, undeformed: T = (1/2) (mbar3 a3^3 / 3) phi3dot^2
    u = sp.Symbol("u")
    phi3 = sp.Function("phi3")(u)
    zero = {sp.Derivative(f(u), u): 0 for f in (sp.Function("gamma"), sp.Function("eta"), sp.Function("phi2"))}
    zero.update({sp.Function("gamma")(u): 0, sp.Function("eta")(u): 0})
    coefficient = sp.expand(T.subs(zero)).coeff(sp.Derivative(phi3, u), 2)
    assert float(coefficient) == pytest.approx(mbar3 * A3**3 / 6 / (MBAR * L**3), rel=1e-12)


def test_four_bar_rigid_follower_kinetic_energy_matches_the_mapped_mass(mechanisms):
    mech = mechanisms["four_bar"]
    m = mapped(mech, load_rig(EXAMPLE_RIG))
    T, U = _energies_at(mech, m.parameters, 0.5)
    u = sp.Symbol("u")
    zero = {sp.Derivative(sp.Function(n)(u), u): 0 for n in ("gamma", "phi2")}
    zero[sp.Function("gamma")(u)] = 0
    coefficient = sp.expand(T.subs(zero)).coeff(sp.Derivative(sp.Function("phi3")(u), u), 2)
    # a slender rod of mass m3 about its end: (1/2) m3 a3^2 / 3, over mbar L^3
    assert float(coefficient) == pytest.approx(M3 * A3**2 / 6 / (MBAR * L**3), rel=1e-12)
    # the coupler's strain energy gives V: gamma^2 / (4 V^2) = EI pi^4 gamma^2 / (4 L) / (mbar L^3 omega^2)
    V = 0.5
    omega = 2 * math.pi * m.rpm_from_V(V) / 60
    g = 0.02
    assert float(U.subs(sp.Function("gamma")(u), g)) == pytest.approx(
        EI * math.pi**4 * g**2 / (4 * L) / (MBAR * L**3 * omega**2), rel=1e-12)


def test_every_parameter_must_be_covered_and_the_error_names_the_quantity(mechanisms):
    rig = load_rig(EXAMPLE_RIG)
    no_mass = replace(rig, quantities={k: v for k, v in rig.quantities.items() if k != "phi3.mass"})
    with pytest.raises(ValueError, match=r"leaves parameter M uncovered: give phi3\.mass or phi3\.inertia"):
        mapped(mechanisms["four_bar"], no_mass)
    no_pivot = replace(rig, quantities={k: v for k, v in rig.quantities.items() if k != "pivot.x"})
    with pytest.raises(ValueError, match=r"leaves parameter R4 uncovered: give pivot\.x"):
        mapped(mechanisms["four_bar"], no_pivot)
    with pytest.raises(ValueError, match=r"has no phi9\.length; its quantities: crank\.length"):
        mapped(mechanisms["four_bar"], replace(rig, quantities={**rig.quantities, "phi9.length": 0.1}))
    # a follower that is no slender rod contradicts the model's inertia M R3**2 / 12
    with pytest.raises(ValueError, match=r"phi3\.inertia .* the model fixes it at M\*R3\*\*2/12"):
        mapped(mechanisms["four_bar"], replace(rig, quantities={**rig.quantities, "phi3.inertia": 1e-3}))
    # no damping at all
    with pytest.raises(ValueError, match="no damping: give mu1"):
        mapped(mechanisms["four_bar"], replace(rig, damping_ratio={}))
    # a map over R1 takes R1 from its range, not from the rig
    m = mapped(mechanisms["four_bar"], rig, free=("R1",))
    assert "R1" not in m.parameters and any("crank.length not used" in n for n in m.notes)


def test_rig_file_units_are_the_si_numbers(tmp_path):
    path = tmp_path / "rig.json"
    path.write_text('{"crank": {"length": 0.01}, "links": {"phi2": {"length": 0.25, "EI": 1.89, '
                    '"mass_per_length": 0.0972}, "phi3": {"length": 0.175, "mass": 0.0486}}, "pivot": {"x": 0.225}, '
                    '"mu1": 0.01, "rpm": [600, 8000]}')
    si = load_rig(path)
    toml = load_rig(EXAMPLE_RIG)
    for key, value in si.quantities.items():
        assert toml.quantities[key] == pytest.approx(value, rel=1e-12), key
    bad = tmp_path / "bad.toml"
    bad.write_text('[links.phi2]\nlength = "250 Mm"\n')
    with pytest.raises(ValueError, match=r"links\.phi2\.length: '250 Mm': unknown unit 'Mm'"):
        load_rig(bad)
    bad.write_text('[links.phi2]\nlenght = "250 mm"\nEI = 1.0\n')
    with pytest.raises(ValueError, match=r"unknown key\(s\) lenght"):
        load_rig(bad)


def test_damping_ratio_per_mode_is_matched_on_the_reference_mode_and_the_rest_reported():
    # slider_crank_2mode: mu1 per modal mass on both modes; mode 2's frequency is 4 times
    # mode 1's, so at one mu1 its damping ratio is a quarter of mode 1's.
    mech = slider_crank(n_modes=2)
    rig = replace(paper_experiment_rig().as_rig(0.5 * INCH, reference_rpm=1000.0),
                  damping_ratio={"phi": (0.02, 0.02)})
    m = mapped(mech, rig)
    modes = {d.mode: d for d in m.damping}
    assert modes[2].frequency_ratio == pytest.approx(4.0, rel=1e-14)
    assert modes[1].at_rpm[1000.0] == pytest.approx(0.02, rel=1e-14)
    assert modes[2].at_rpm[1000.0] == pytest.approx(0.005, rel=1e-14)
    assert any(n.startswith("phi mode 2: damping ratio 0.005 at 1000 rpm, not the rig's 0.02") for n in m.notes)
    assert m.parameters["mu1"] == pytest.approx(2 * 0.02 / (1000.0 / 2280.0), rel=1e-12)
    assert isinstance(Rig.from_dict(m.rig.to_dict()), Rig) and np.isfinite(m.first_frequency)


def test_a_users_mechanism_maps_from_its_own_parts():
    # examples/my_crank_rocker.py: a rigid coupler "R2" of mass "M2", the flexible
    # follower phi3 (the reference link), pivots R4 apart; everything over the follower.
    from flexmech_auto.mechanisms.user import load_mechanism

    path = EXAMPLE_RIG.parent / "my_crank_rocker.py"
    mech = load_mechanism(str(path), "build")
    rig = rig_from_dict({"crank": {"length": "40 mm"}, "pivot": {"x": "280 mm"}, "mu1": 0.02,
                         "links": {"phi2": {"length": "300 mm", "mass": "30 g"},
                                   "phi3": {"length": "250 mm", "EI": "1.2 N m^2", "mass_per_length": "0.1 kg/m"}}})
    m = mapped(mech, rig)
    assert m.reference == "phi3"
    assert m.parameters == pytest.approx({"R1": 0.04 / 0.25, "R2": 0.3 / 0.25, "M2": 0.03 / (0.1 * 0.25),
                                          "R4": 0.28 / 0.25, "mu1": 0.02}, rel=1e-14)
    assert m.first_frequency == pytest.approx(math.pi / (2 * 0.25**2) * math.sqrt(1.2 / 0.1), rel=1e-14)
