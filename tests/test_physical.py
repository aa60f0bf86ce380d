"""Physical <-> non-dimensional conversions (flexmech_auto.physical), checked on the
M = 9.2 apparatus of Beale & Lee (1996) sec. 4.1.2 and on exact round trips.

The paper's printed numbers used below are copied into flexmech_auto.physical.EXPERIMENT
with their source; this file reads no file of the paper.
"""
import doctest
import importlib
import math
import pkgutil

import numpy as np
import pytest

from flexmech_auto import physical
from flexmech_auto.physical import (
    EXPERIMENT, EXPERIMENT_EVENTS, PAPER_DAMPING_RATIO, PAPER_M_PRINTED, PAPER_MU1,
    PAPER_MU1_PAIRING_V, SliderCrankRig, UnitError, convert, damping_ratio_from_mu1,
    from_si, mu1_from_damping_ratio, nondimensional_force, paper_experiment_rig,
    physical_force, rpm_from_V, to_si, V_from_rpm,
)

# Handbook values for wrought aluminium (6061-T6 class): E = 10.0e6 psi (68.9 GPa),
# density 0.0975 lb/in^3 (2699 kg/m^3).
ALUMINIUM_E_PSI = 10.0e6
ALUMINIUM_DENSITY_LB_IN3 = 0.0975


@pytest.fixture(scope="module")
def rig():
    return paper_experiment_rig()


def test_module_doctests_pass():
    # the package and each of its modules (units, nondimensional, rig, experiment)
    modules = [physical] + [importlib.import_module(f"{physical.__name__}.{m.name}")
                            for m in pkgutil.iter_modules(physical.__path__)]
    results = [doctest.testmod(m) for m in modules]
    assert sum(r.attempted for r in results) >= 6 and sum(r.failed for r in results) == 0


# --- the sec. 4.1.2 apparatus --------------------------------------------------------------
def test_experiment_mass_ratio_is_9_24_which_the_paper_prints_as_9_2(rig):
    # M = Ms / (mbar L) = 0.478 / (0.0045 * 11.5) = 9.2367; the paper rounds to 2 digits.
    assert rig.mass_ratio == pytest.approx(0.478 / (0.0045 * 11.5), rel=1e-12)
    assert rig.mass_ratio == pytest.approx(9.2367, abs=5e-5)
    assert round(rig.mass_ratio, 1) == PAPER_M_PRINTED


def test_experiment_crank_ratios_match_paper_to_3_significant_digits(rig):
    # R1 = a / 11.5 in: 0.010870, 0.021739, 0.043478, 0.086957; printed 0.0109, 0.0217,
    # 0.0435, 0.087 (the last to 2 digits; to 3 it is 0.0870).
    assert len(rig.crank_ratios) == 4
    for R1, printed in zip(rig.crank_ratios, EXPERIMENT["R1_printed"]):
        assert float(f"{R1:.3g}") == pytest.approx(printed, abs=1e-12)
    assert rig.crank_ratio(0.25, "in") == pytest.approx(0.25 / 11.5, rel=1e-12)
    assert rig.crank_ratio(25.4, "mm") == pytest.approx(1.0 / 11.5, rel=1e-12)


def test_experiment_speed_ratio_is_rpm_over_2280_at_38_hz(rig):
    assert rig.first_frequency == pytest.approx(38.0, rel=1e-12)   # from_frequency reproduces f1
    rpm = np.array([690.0, 994.0, 1075.0, 1908.0])
    np.testing.assert_allclose(rig.V_from_rpm(rpm), rpm / 2280.0, rtol=1e-12)
    np.testing.assert_allclose(V_from_rpm(rpm, 38.0), rpm / 2280.0, rtol=1e-12)
    assert rig.rpm_from_V(1.0) == pytest.approx(2280.0, rel=1e-12)
    assert rig.V_from_speed(38.0, "Hz") == pytest.approx(1.0, rel=1e-12)
    assert rig.V_from_speed(2 * math.pi * 38.0, "rad/s") == pytest.approx(1.0, rel=1e-12)


def test_experiment_events_are_data_with_sources_and_tolerances(rig):
    assert len(EXPERIMENT_EVENTS) == 7
    assert {e.type for e in EXPERIMENT_EVENTS} == {"LP", "PD"}
    for event in EXPERIMENT_EVENTS:
        assert "sec. 4.1.2" in event.source
        assert event.rpm_low <= event.rpm_high
        assert event.crank_length_in in EXPERIMENT["crank_lengths_in"]
        assert float(f"{rig.crank_ratio(event.crank_length_in, 'in'):.3g}") == pytest.approx(event.R1_printed)
    loose = [e for e in EXPERIMENT_EVENTS if e.rel_tol > 2e-3]
    assert [(e.crank_length_in, e.type, e.rpm_low) for e in loose] == [(1.0, "PD", 780.0)]
    assert loose[0].rel_tol == 0.03
    pd_range = next(e for e in EXPERIMENT_EVENTS if e.rpm_low != e.rpm_high)
    assert pd_range.V_range() == pytest.approx((1400 / 2280, 1467 / 2280), rel=1e-12)
    jump_125 = EXPERIMENT_EVENTS[0]
    assert jump_125.agrees(1908 * (1 + 1.9e-3)) and not jump_125.agrees(1908 * (1 + 2.1e-3))


# --- section and material vs the printed / measured values -------------------------------
def test_aluminium_section_mass_per_length_and_first_frequency_vs_paper():
    # Nominal section 0.75 x 0.0603 in with handbook aluminium:
    #   mbar = 0.75 * 0.0603 * 0.0975 = 0.0044094 lb/in  (paper: 0.0045, 2.0 % more);
    #   f1 = (pi / 2 L^2) sqrt(E b t^3 / 12 / mbar) = 41.14 Hz  (paper, measured: 38 Hz).
    # What this checks: the formulas give these numbers (1e-3, independent arithmetic
    # below), and the nominal estimate lies within 10 % above the measured 38 Hz.  The
    # 8.3 % gap is larger than the scatter of E and density of aluminium alloys (~2-3 %
    # in f1); compliant pins, joint mass or a thinner-than-nominal strip (f1 ~ t) would
    # each lower the measured value -- the paper gives no reason, so the rig of sec. 4.1.2
    # (paper_experiment_rig) is built from the measured 38 Hz, not from the section.
    sec = SliderCrankRig.from_section(
        11.5, 0.75, 0.0603, ALUMINIUM_E_PSI, ALUMINIUM_DENSITY_LB_IN3, 0.478,
        crank_lengths=EXPERIMENT["crank_lengths_in"], damping_ratio=0.02,
        length_unit="in", modulus_unit="psi", density_unit="lb/in^3", mass_unit="lb")
    mbar_lb_in = from_si(sec.mass_per_length, "lb/in")
    assert mbar_lb_in == pytest.approx(0.75 * 0.0603 * 0.0975, rel=1e-12)
    assert mbar_lb_in == pytest.approx(0.00441, abs=5e-6)
    assert mbar_lb_in / EXPERIMENT["mass_per_length_lb_per_in"] - 1 == pytest.approx(-0.0201, abs=5e-4)
    # independent arithmetic in inch-lbf units: EI [lbf in^2], mbar [lbf s^2 / in^2]
    EI_lbf_in2 = 10.0e6 * 0.75 * 0.0603**3 / 12
    mbar_slug = 0.75 * 0.0603 * 0.0975 / 386.08858     # lb/in divided by g0 in in/s^2
    f1_check = math.pi / (2 * 11.5**2) * math.sqrt(EI_lbf_in2 / mbar_slug)
    assert sec.first_frequency == pytest.approx(f1_check, rel=1e-6)
    assert sec.first_frequency == pytest.approx(41.14, rel=1e-3)
    assert 0.0 < sec.first_frequency / EXPERIMENT["first_frequency_hz"] - 1 < 0.10
    # 69 GPa instead of 10.0e6 psi (68.95 GPa) moves f1 by 0.04 %
    sec69 = SliderCrankRig.from_section(11.5 * 25.4, 0.75 * 25.4, 0.0603 * 25.4, 69.0, 2698.79, 0.2168,
                                        length_unit="mm", modulus_unit="GPa")
    assert sec69.first_frequency == pytest.approx(sec.first_frequency, rel=1e-3)
    # the section gives M = 9.43 instead of 9.24 (lighter rod)
    assert sec.mass_ratio == pytest.approx(9.426, abs=1e-3)


def test_bending_stiffness_from_frequency_round_trips(rig):
    # EI = mbar (2 L^2 f1 / pi)^2 and back: f1 = 38 Hz exactly.  For the apparatus
    # EI = 0.34237 N m^2 = 119.30 lbf in^2, i.e. E = 8.71e6 psi on the nominal section
    # (handbook aluminium is 10.0e6 psi: the same 38 vs 40.7 Hz gap seen at mbar = 0.0045).
    EI = physical.bending_stiffness_from_frequency(rig.length, rig.mass_per_length, 38.0)
    assert physical.first_frequency_hz(rig.length, EI, rig.mass_per_length) == pytest.approx(38.0, rel=1e-14)
    assert rig.bending_stiffness == pytest.approx(EI, rel=1e-14)
    assert rig.bending_stiffness == pytest.approx(0.34237, rel=1e-4)
    assert from_si(rig.bending_stiffness, "lbf in^2") == pytest.approx(119.30, rel=1e-4)
    E_implied_psi = from_si(rig.bending_stiffness, "lbf in^2") / (0.75 * 0.0603**3 / 12)
    assert E_implied_psi == pytest.approx(8.706e6, rel=1e-3)
    again = SliderCrankRig.from_stiffness(rig.length, rig.bending_stiffness, rig.mass_per_length,
                                          rig.slider_mass)
    assert again.first_frequency == pytest.approx(38.0, rel=1e-14)
    # a frequency given in rpm gives the same rig
    rpm_rig = SliderCrankRig.from_frequency(11.5, 0.0045, 2280.0, 0.478, length_unit="in",
                                            mass_per_length_unit="lb/in", frequency_unit="rpm",
                                            mass_unit="lb")
    assert rpm_rig.bending_stiffness == pytest.approx(rig.bending_stiffness, rel=1e-14)


# --- units ------------------------------------------------------------------------------
def test_unknown_unit_error_names_the_unit_and_the_known_ones():
    with pytest.raises(UnitError, match="'inch'") as err:
        convert(1.0, "inch", "mm")
    assert "in" in str(err.value) and "mm" in str(err.value) and "psi" in str(err.value)
    with pytest.raises(UnitError, match="'furlong'"):
        to_si(1.0, "furlong")
    with pytest.raises(UnitError, match="'kg'.*mass.*length"):
        convert(1.0, "in", "kg")
    with pytest.raises(UnitError, match="'lbf'"):
        SliderCrankRig.from_frequency(11.5, 0.0045, 38.0, 0.478, mass_unit="lbf")
    assert issubclass(UnitError, ValueError)


def test_unit_round_trips_and_exact_definitions():
    assert convert(1.0, "in", "mm") == pytest.approx(25.4, rel=1e-15)
    x = np.linspace(0.1, 500.0, 7)
    np.testing.assert_allclose(convert(convert(x, "mm", "in"), "in", "mm"), x, rtol=1e-15)
    np.testing.assert_allclose(convert(convert(x, "lb", "kg"), "kg", "lb"), x, rtol=1e-15)
    assert convert(1.0, "lb", "kg") == 0.45359237
    assert convert(1.0, "psi", "Pa") == pytest.approx(6894.757293168, rel=1e-12)
    assert convert(10.0e6, "psi", "GPa") == pytest.approx(68.948, rel=1e-4)
    assert convert(60.0, "rpm", "Hz") == pytest.approx(1.0, rel=1e-15)
    assert convert(1.0, "Hz", "rad/s") == pytest.approx(2 * math.pi, rel=1e-15)
    assert convert(1.0, "lbf", "N") == pytest.approx(4.4482216152605, rel=1e-13)


def test_rpm_V_round_trip():
    rpm = np.array([100.0, 690.0, 1400.0, 1467.0, 3000.0])
    np.testing.assert_allclose(rpm_from_V(V_from_rpm(rpm, 41.3), 41.3), rpm, rtol=1e-15)
    V = np.linspace(0.05, 1.5, 9)
    np.testing.assert_allclose(physical.V_from_omega(physical.omega_from_V(V, 38.0), 38.0), V, rtol=1e-15)


def test_deflection_is_gamma_times_rod_length(rig):
    # gamma = 0.01 on the 11.5 in rod is 0.115 in = 2.921 mm of mid-span deflection
    assert rig.deflection(0.01, "in") == pytest.approx(0.115, rel=1e-12)
    assert rig.deflection(0.01, "mm") == pytest.approx(2.921, rel=1e-12)
    assert rig.gamma(rig.deflection(0.037, "mm"), "mm") == pytest.approx(0.037, rel=1e-14)


# --- force scaling (corrected: mbar L^2 omega^2) -----------------------------------------
def test_force_scale_is_mbar_L2_omega2_and_round_trips(rig):
    # at V = 1 (2280 rpm): mbar L^2 omega^2 = 0.080361 kg/m * (0.2921 m)^2 * (2 pi 38 /s)^2
    #                                     = 390.87 N  (87.87 lbf)
    omega = 2 * math.pi * 38.0
    scale = rig.mass_per_length * rig.length**2 * omega**2
    assert rig.force_scale(1.0) == pytest.approx(scale, rel=1e-12)
    assert scale == pytest.approx(390.87, rel=1e-4)
    assert rig.nondimensional_force(scale, 1.0) == pytest.approx(1.0, rel=1e-12)
    assert rig.nondimensional_force(from_si(scale, "lbf"), 1.0, unit="lbf") == pytest.approx(1.0, rel=1e-12)
    # scales as V^2 and round-trips
    assert rig.force_scale(0.5) == pytest.approx(scale / 4, rel=1e-12)
    assert rig.physical_force(rig.nondimensional_force(12.5, 0.7), 0.7) == pytest.approx(12.5, rel=1e-14)
    P = np.array([-3.0, 0.0, 2.0, 40.0])
    np.testing.assert_allclose(
        physical_force(nondimensional_force(P, 0.8, 0.3, 120.0), 0.8, 0.3, 120.0), P, rtol=1e-15, atol=0)
    # the printed scaling mbar L omega^2 differs by the factor L (it has units kg/s^2, not N)
    printed = rig.mass_per_length * rig.length * omega**2
    assert scale / printed == pytest.approx(rig.length, rel=1e-12)


# --- damping ratio vs mu1 ----------------------------------------------------------------
def test_mu1_damping_ratio_relation_from_the_linear_rod_equation():
    # Linear part of eq. (35): gamma'' + mu1 gamma' + gamma / V^2 = 0 (' = d/du).  Its
    # eigenvalues lambda give the damping ratio zeta = -Re(lambda) / |lambda|; check it
    # equals mu1 V / 2 for several (mu1, V), independently of the closed form.
    for mu1 in (0.01, 0.085, 0.3):
        for V in (0.2, 0.4706, 1.0, 1.3):
            lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-1.0 / V**2, -mu1]]))[0]
            assert -lam.real / abs(lam) == pytest.approx(damping_ratio_from_mu1(mu1, V), rel=1e-12)
            assert abs(lam) == pytest.approx(1.0 / V, rel=1e-12)   # natural frequency 1/V in u-time
            assert mu1_from_damping_ratio(damping_ratio_from_mu1(mu1, V), V) == pytest.approx(mu1, rel=1e-15)


def test_paper_damping_pairing_holds_only_at_V_0_47():
    # "damping ratio = 0.02 (mu1 = 0.085 in equations (35))", sec. 4.1.2.
    # mu1 = 2 zeta / V reproduces 0.085 at V = 0.04 / 0.085 = 0.470588 (1072.9 rpm at 38 Hz).
    assert PAPER_MU1_PAIRING_V == pytest.approx(0.470588, abs=1e-6)
    assert rpm_from_V(PAPER_MU1_PAIRING_V, 38.0) == pytest.approx(1072.94, abs=0.01)
    assert mu1_from_damping_ratio(PAPER_DAMPING_RATIO, PAPER_MU1_PAIRING_V) == pytest.approx(PAPER_MU1, rel=1e-14)
    # 0.085 printed to 2 digits means [0.0845, 0.0855): V in (0.4678, 0.4734], 1066.6-1079.3 rpm,
    # which contains the 0.25 in crank's jump speed 1075 rpm (2 zeta / V = 0.08484) ...
    assert round(mu1_from_damping_ratio(0.02, V_from_rpm(1075.0, 38.0)), 3) == 0.085
    # ... but no other reported speed: at 690-1908 rpm mu1 = 2 zeta / V runs 0.132 to 0.048.
    others = [e.rpm_low for e in EXPERIMENT_EVENTS if e.rpm_low != 1075.0]
    assert all(round(mu1_from_damping_ratio(0.02, V_from_rpm(r, 38.0)), 3) != 0.085 for r in others)
    assert mu1_from_damping_ratio(0.02, V_from_rpm(690.0, 38.0)) == pytest.approx(0.1322, abs=1e-4)
    assert mu1_from_damping_ratio(0.02, V_from_rpm(1908.0, 38.0)) == pytest.approx(0.0478, abs=1e-4)
    # speed-independent conventions do not give 0.085 (to the printed 2 digits):
    zeta = PAPER_DAMPING_RATIO
    for name, mu1 in {"zeta": zeta, "2 zeta (= value at V = 1)": 2 * zeta, "4 zeta": 4 * zeta,
                      "2 pi zeta (log decrement)": 2 * math.pi * zeta, "pi zeta": math.pi * zeta}.items():
        assert round(mu1, 3) != 0.085, name
    # with the paper's constant mu1 = 0.085, the damping ratio is 0.0425 V: 0.013 at 690 rpm,
    # 0.036 at 1908 rpm; zeta = 0.02 only at V = 0.4706.
    assert damping_ratio_from_mu1(PAPER_MU1, V_from_rpm(690.0, 38.0)) == pytest.approx(0.01286, abs=1e-5)
    assert damping_ratio_from_mu1(PAPER_MU1, V_from_rpm(1908.0, 38.0)) == pytest.approx(0.03557, abs=1e-5)


def test_rig_mu1_uses_its_damping_ratio(rig):
    assert rig.damping_ratio == 0.02
    assert rig.mu1(PAPER_MU1_PAIRING_V) == pytest.approx(0.085, rel=1e-14)
    np.testing.assert_allclose(rig.mu1(np.array([0.5, 1.0])), [0.08, 0.04], rtol=1e-15)


# --- validation -------------------------------------------------------------------------
@pytest.mark.parametrize("field, value", [("length", 0.0), ("bending_stiffness", -1.0),
                                          ("mass_per_length", float("nan")), ("slider_mass", -0.1)])
def test_rig_rejects_non_positive_inputs(field, value):
    kwargs = dict(length=0.3, bending_stiffness=0.35, mass_per_length=0.8, slider_mass=0.2)
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        SliderCrankRig(**kwargs)


def test_rig_rejects_crank_not_shorter_than_rod_and_bad_damping():
    with pytest.raises(ValueError, match="R1"):
        SliderCrankRig(0.3, 0.35, 0.8, 0.2, crank_lengths=(0.1, 0.3))
    with pytest.raises(ValueError, match="damping_ratio"):
        SliderCrankRig(0.3, 0.35, 0.8, 0.2, damping_ratio=-0.01)
    single = SliderCrankRig(0.3, 0.35, 0.8, 0.2, crank_lengths=0.03)
    assert single.crank_ratios == pytest.approx((0.1,))
    assert SliderCrankRig(0.3, 0.35, 0.8, 0.2).crank_ratios == ()
