"""Four-bar `Mechanism` with a flexible coupler (Beale & Lee 1996, section 4.2): rigid
assembly against circle-intersection kinematics computed here in numpy, energies against
hand formulas (slender-rod follower, rigid-bar coupler), eq. (13) for the constraint
acceleration term, Grashof validation, the exact trivial orbit at R1 = 0, and the
generated C (renders, compiles, FUNC agrees with a numpy partitioning)."""

import functools
import random
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize
import sympy as sp

from flexmech_auto.codegen.auto_c import ModelSpec, layout_of, render_c
from flexmech_auto.eom import derive_eom
from flexmech_auto.mechanisms import slider_crank
from flexmech_auto.mechanisms.four_bar import check_four_bar, four_bar

ROOT = Path(__file__).resolve().parents[1]
CSRC = ROOT / "csrc"

u = sp.Symbol("u")
R1, V, M, mu1, R3, R4 = sp.symbols("R1 V M mu1 R3 R4")
gamma, phi2, phi3 = sp.symbols("gamma phi2 phi3")
gamma_d, phi2_d, phi3_d = sp.symbols("gamma_d phi2_d phi3_d")

# Section 4.2 geometries: Fig. 8 (R1 = 0.04, 0.08; R3 = 0.7; R4 = 0.9) and Fig. 10
# (R1 = 0.06; R4 = 0.90714; R3 = 0.5, 0.7, 0.964286).
GEOMETRIES = [(0.04, 0.7, 0.9), (0.08, 0.7, 0.9),
              (0.06, 0.5, 0.90714), (0.06, 0.7, 0.90714), (0.06, 0.964286, 0.90714)]
GEOMETRY_IDS = [f"R1={a}-R3={b}-R4={c}" for a, b, c in GEOMETRIES]
VARIANTS = [dict(), dict(direction=-1), dict(branch="crossed"), dict(direction=-1, branch="crossed")]
VARIANT_IDS = ["ccw-open", "cw-open", "ccw-crossed", "cw-crossed"]


def as_symbols(mech, expr):
    """Replace q(u) -> symbol q, q'(u) -> symbol q_d in a mechanism expression."""
    out = {}
    for qf in mech.coordinates:
        n = qf.func.__name__
        out[sp.Derivative(qf, u)] = sp.Symbol(n + "_d")
        out[qf] = sp.Symbol(n)
    return sp.sympify(expr).xreplace(out)


def expands_to_zero(expr):
    """Trigonometric polynomial identity test: rewritten with exp(i x), it expands to 0."""
    return sp.expand(sp.expand(expr).rewrite(sp.exp)) == 0


def wrap(angle):
    """Angle difference folded into [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def rigid_four_bar(crank_angles, r1, r3, r4, above=True):
    """Rigid four-bar positions by circle intersection (independent of the mechanism):
    A = r1 (cos c, sin c); B at distance 1 from A and r3 from O4 = (r4, 0), on the side of
    the ground line asked for.  Returns phi2 = angle of B - A, phi3 = angle of B - O4."""
    c = np.asarray(crank_angles, float)
    A = np.stack([r1 * np.cos(c), r1 * np.sin(c)], axis=-1)
    O4 = np.array([r4, 0.0])
    D = O4 - A
    dist = np.linalg.norm(D, axis=-1)
    along = (1 + dist**2 - r3**2) / (2 * dist)          # from A along D to the chord
    half_chord = np.sqrt(1 - along**2)
    unit = D / dist[:, None]
    normal = np.stack([-unit[:, 1], unit[:, 0]], axis=-1)
    candidates = [A + along[:, None] * unit + sign * half_chord[:, None] * normal
                  for sign in (1, -1)]
    wanted = (candidates[0][:, 1] > 0) == above           # the candidate on the asked side
    B = np.where(wanted[:, None], candidates[0], candidates[1])
    assert np.all((B[:, 1] > 0) == above)
    assert np.allclose(np.linalg.norm(B - A, axis=-1), 1) and \
        np.allclose(np.linalg.norm(B - O4, axis=-1), r3)
    return np.arctan2(B[:, 1] - A[:, 1], B[:, 0] - A[:, 0]), np.arctan2(B[:, 1], B[:, 0] - r4)


@functools.lru_cache(maxsize=None)
def built(n_modes=1, direction=1, branch="open"):
    """`four_bar` once per variant for the whole module (it takes ~0.5 s)."""
    return four_bar(n_modes=n_modes, direction=direction, branch=branch)


@functools.lru_cache(maxsize=None)
def rigid_guess_and_residual(mech):
    """Numpy functions of (u, R1, R3, R4): the assembly guess and Phi at gamma = 0."""
    guess = sp.lambdify((u, R1, R3, R4), list(mech.assembly_guess), modules="numpy")
    at_guess = {q: 0 for q in mech.independent}
    at_guess.update(dict(zip(mech.dependent, mech.assembly_guess)))
    residual = sp.lambdify((u, R1, R3, R4),
                           [c.subs(at_guess) for c in mech.holonomic_constraints], modules="numpy")
    return guess, residual


@pytest.fixture(scope="module")
def one_mode():
    return built()


@pytest.fixture(scope="module")
def eom1(one_mode):
    return derive_eom(one_mode)


def test_four_bar_coordinates_and_parameters_use_the_auto_names(one_mode):
    assert one_mode.geometry[0] == "four_bar"          # validate applies check_four_bar
    assert one_mode.name == "four_bar"
    assert one_mode.coordinate_names == ("gamma", "phi2", "phi3")
    assert one_mode.parameter_names == ("R1", "V", "M", "mu1", "R3", "R4")
    # defaults: Fig. 8 (R1 = 0.04, R3 = 0.7, R4 = 0.9, M = 2) and mu1 = 0.01 (section 4.2)
    assert one_mode.defaults == {"R1": 0.04, "V": 0.5, "M": 2.0, "mu1": 0.01, "R3": 0.7, "R4": 0.9}
    assert one_mode.time == u
    assert "four_bar(n_modes=1, direction=1, branch='open')" in one_mode.origin
    names = {built(**kw).name for kw in VARIANTS} | {built(n_modes=2).name}
    assert names == {"four_bar", "four_bar_cw", "four_bar_crossed", "four_bar_cw_crossed",
                     "four_bar_2mode"}
    assert built(n_modes=2).coordinate_names == ("gamma1", "gamma2", "phi2", "phi3")
    assert "clockwise (angle -u)" in built(direction=-1).description
    assert "crossed" in built(branch="crossed").description


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_modes=0), "n_modes"), (dict(direction=0), "direction"),
    (dict(direction=True), "direction"), (dict(branch="up"), "branch"),
])
def test_four_bar_rejects_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        four_bar(**kwargs)


@pytest.mark.parametrize("variant", VARIANTS, ids=VARIANT_IDS)
@pytest.mark.parametrize("geometry", GEOMETRIES, ids=GEOMETRY_IDS)
def test_four_bar_rigid_assembly_guess_closes_the_loop_and_matches_circle_intersection(variant,
                                                                                       geometry):
    # gamma = 0, 50 crank angles over a turn: |Phi| < 1e-12 at the guess, and the guess
    # equals the circle-intersection kinematics (B above the ground line for the open
    # branch, below for the crossed one; crank at +u or -u) to 1e-12 rad.
    mech = built(**variant)
    guess, residual = rigid_guess_and_residual(mech)
    r1, r3, r4 = geometry
    us = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    res = np.array(residual(us, r1, r3, r4), float)
    assert np.max(np.abs(res)) < 1e-12
    p2, p3 = (np.asarray(g, float) for g in guess(us, r1, r3, r4))
    sign = variant.get("direction", 1)
    above = variant.get("branch", "open") == "open"
    ref2, ref3 = rigid_four_bar(sign * us, r1, r3, r4, above=above)
    assert np.max(np.abs(wrap(p2 - ref2))) < 1e-12
    assert np.max(np.abs(wrap(p3 - ref3))) < 1e-12
    # the branch's side of the ground line, without wrapping: phi3 in (0, pi) or (-pi, 0)
    assert np.all((p3 > 0) & (p3 < np.pi)) if above else np.all((p3 < 0) & (p3 > -np.pi))


@pytest.mark.parametrize("variant", VARIANTS, ids=VARIANT_IDS)
@pytest.mark.parametrize("geometry", GEOMETRIES + [(0.5, 0.7, 0.9)], ids=GEOMETRY_IDS + ["R1=0.5"])
def test_four_bar_assembly_guess_is_smooth_and_periodic_over_two_turns(variant, geometry):
    # 4001 crank angles over [-2 pi, 2 pi]: no jump between neighbours larger than a smooth
    # curve allows (|dphi/du| * step, with |dphi/du| bounded by a central difference of
    # the guess itself), and the values repeat after a turn (the follower rocks, the
    # coupler does not wind).
    mech = built(**variant)
    guess, _ = rigid_guess_and_residual(mech)
    us = np.linspace(-2 * np.pi, 2 * np.pi, 4001)
    step = us[1] - us[0]
    for values in guess(us, *geometry):
        values = np.asarray(values, float)
        assert np.all(np.isfinite(values))
        jumps = np.abs(np.diff(values))
        assert np.max(jumps) < 10 * step          # smooth: |phi'| < 10 for these cranks
        assert np.max(np.abs(values[:2001] - values[2000:])) < 1e-12


def test_four_bar_constraint_newton_converges_from_rigid_guess_with_deflection(one_mode):
    # gamma = 0.05 (l = 1 - pi^2 gamma^2 / 4): plain Newton on Phi(phi2, phi3) from the
    # rigid guess converges to 1e-13 in <= 5 iterations at every one of 50 crank angles,
    # staying on the branch (within 0.05 rad of the guess).
    eom = derive_eom(one_mode)
    vals = {R1: 0.08, R3: 0.7, R4: 0.9, gamma: 0.05}
    phi = sp.lambdify((u, phi2, phi3), list(eom.constraints.subs(vals)))
    jac = sp.lambdify((u, phi2, phi3), eom.constraint_jacobian[:, 1:].subs(vals))
    guess, _ = rigid_guess_and_residual(one_mode)
    for angle in np.linspace(0, 2 * np.pi, 50, endpoint=False):
        x0 = np.array(guess(angle, 0.08, 0.7, 0.9), float)
        x = x0.copy()
        for iteration in range(1, 6):
            x = x - np.linalg.solve(np.array(jac(angle, *x), float), np.array(phi(angle, *x), float))
            if np.max(np.abs(phi(angle, *x))) < 1e-13:
                break
        assert np.max(np.abs(phi(angle, *x))) < 1e-13 and iteration <= 5
        assert np.max(np.abs(x - x0)) < 0.05


def test_four_bar_constraints_are_the_vector_loop_dotted_with_i_and_j(one_mode):
    ell = 1 - sp.pi**2 * gamma**2 / 4
    Phi = [as_symbols(one_mode, c) for c in one_mode.holonomic_constraints]
    assert sp.expand(Phi[0] - (R1 * sp.cos(u) + ell * sp.cos(phi2) - R4 - R3 * sp.cos(phi3))) == 0
    assert sp.expand(Phi[1] - (R1 * sp.sin(u) + ell * sp.sin(phi2) - R3 * sp.sin(phi3))) == 0
    cw = built(direction=-1)
    Phi_cw = [as_symbols(cw, c) for c in cw.holonomic_constraints]
    assert sp.expand(Phi_cw[1] - (-R1 * sp.sin(u) + ell * sp.sin(phi2) - R3 * sp.sin(phi3))) == 0


def test_four_bar_follower_kinetic_energy_is_slender_rod_about_its_pivot(one_mode):
    # m3 a3^2/12 about the centre + m3 (a3/2)^2 = m3 a3^2 / 3 about O4; scaled by
    # mbar L^3 omega^2: T3 = (1/2) M (R3^2 / 3) phi3'^2, uncoupled from the other speeds.
    T = as_symbols(one_mode, one_mode.kinetic_energy)
    T3 = sp.expand(T - T.subs(phi3_d, 0))
    assert sp.expand(T3 - M * R3**2 / 3 * phi3_d**2 / 2) == 0


@pytest.mark.parametrize("direction", [1, -1])
def test_four_bar_rigid_coupler_has_rigid_bar_kinetic_energy(direction):
    # gamma = gamma' = 0: the coupler is a rigid bar of unit mass and length, centre
    # G = A + e1 / 2: T = |G'|^2 / 2 + (1/12) phi2'^2 / 2 (Koenig), typed here by hand.
    mech = built(direction=direction)
    T = as_symbols(mech, mech.kinetic_energy).subs(phi3_d, 0).subs({gamma: 0, gamma_d: 0})
    c = direction * u
    G = sp.Matrix([R1 * sp.cos(c) + sp.cos(phi2) / 2, R1 * sp.sin(c) + sp.sin(phi2) / 2])
    G_dot = G.diff(u) + G.diff(phi2) * phi2_d
    T_bar = G_dot.dot(G_dot) / 2 + phi2_d**2 / 24
    assert expands_to_zero(T - T_bar)


def test_four_bar_strain_energy_and_damping_as_the_slider_crank(one_mode):
    assert sp.expand(as_symbols(one_mode, one_mode.potential_energy) - gamma**2 / (4 * V**2)) == 0
    Q = [as_symbols(one_mode, f) for f in one_mode.generalized_forces]
    assert sp.expand(Q[0] + mu1 * gamma_d / 2) == 0 and Q[1:] == [0, 0]
    two = built(n_modes=2)
    g1, g2 = sp.symbols("gamma1 gamma2")
    assert sp.expand(as_symbols(two, two.potential_energy) - (g1**2 + 16 * g2**2) / (4 * V**2)) == 0


def test_four_bar_coupler_rows_equal_the_slider_crank_rod_rows(eom1):
    # Same coupler model as the slider-crank's rod (same T, U, damping): the gamma and
    # phi2 rows of M and F equal the slider-crank's gamma and phi rows (phi -> phi2).
    sc = derive_eom(slider_crank())
    rename = {sp.Symbol("phi"): phi2, sp.Symbol("phi_d"): phi2_d}
    for i in range(2):
        for j in range(2):
            assert sp.expand(eom1.mass_matrix[i, j] - sc.mass_matrix[i, j].xreplace(rename)) == 0
        assert sp.expand(eom1.forcing[i] - sc.forcing[i].xreplace(rename)) == 0
    assert eom1.mass_matrix[2, :] == sp.Matrix([[0, 0, M * R3**2 / 3]])
    assert eom1.forcing[2] == 0


@pytest.mark.parametrize("variant", [dict(), dict(n_modes=2), dict(direction=-1, branch="crossed")],
                         ids=["1mode", "2modes", "cw-crossed"])
def test_four_bar_mass_matrix_is_symmetric_positive_definite_hessian(variant):
    # M_ij = d^2 T / dq_i' dq_j', symmetric; positive definite at 20 random states
    # (deflections up to 0.2, any angles, M and R3 in the physical range).
    mech = built(**variant)
    eom = derive_eom(mech)
    T = as_symbols(mech, mech.kinetic_energy)
    hess = sp.hessian(T, eom.speeds)
    assert (eom.mass_matrix - hess).applyfunc(sp.expand) == sp.zeros(eom.n_coordinates)
    assert eom.mass_matrix == eom.mass_matrix.T
    f = sp.lambdify(list(eom.coordinates) + [u, M, R3, R1], eom.mass_matrix)
    rng = np.random.default_rng(1996)
    n_i = len(eom.independent)
    for _ in range(20):
        state = list(rng.uniform(-0.2, 0.2, n_i)) + list(rng.uniform(-np.pi, np.pi, 2))
        A = np.array(f(*state, rng.uniform(0, 2 * np.pi), rng.uniform(0.1, 10),
                       rng.uniform(0.3, 1.5), rng.uniform(0, 0.3)), float)
        assert np.all(np.linalg.eigvalsh(A) > 0)


@pytest.mark.parametrize("variant", [dict(), dict(n_modes=2), dict(direction=-1)],
                         ids=["1mode", "2modes", "cw"])
def test_four_bar_gamma_rhs_is_second_derivative_of_constraints(variant):
    # Eq. (13): along any trajectory q(u), d^2 Phi / du^2 = Phi_q q'' - g, and
    # d Phi / du = Phi_q q' + Phi_u.
    eom = derive_eom(built(**variant))
    funcs = [sp.Function(f"traj_{q}")(u) for q in eom.coordinates]
    on_traj = {}
    for q, qd, qdd, f in zip(eom.coordinates, eom.speeds, eom.accelerations, funcs):
        on_traj.update({q: f, qd: f.diff(u), qdd: f.diff(u, 2)})
    phi_traj = eom.constraints.xreplace({q: f for q, f in zip(eom.coordinates, funcs)})
    rhs = (eom.constraint_jacobian * sp.Matrix(eom.accelerations) - eom.gamma_rhs).xreplace(on_traj)
    assert (phi_traj.diff(u, 2) - rhs).applyfunc(sp.expand) == sp.zeros(2, 1)
    vel = (eom.constraint_jacobian * sp.Matrix(eom.speeds)
           + eom.constraint_time_derivative).xreplace(on_traj)
    assert (phi_traj.diff(u) - vel).applyfunc(sp.expand) == sp.zeros(2, 1)


@pytest.mark.parametrize("n_modes", [1, 2])
def test_four_bar_at_rest_with_zero_crank_is_an_equilibrium(n_modes):
    # R1 = 0: Phi does not depend on u (Phi_u = 0), so gamma = gamma' = 0 gives dependent
    # speeds 0; then forcing = 0 and g = 0 for ANY (phi2, phi3), so q'' = 0, Lambda = 0
    # solves eq. 14: gamma = 0 is an exact (constant, hence 2 pi-periodic) orbit, the
    # homotopy start in R1 (as the slider-crank's).
    eom = derive_eom(built(n_modes=n_modes))
    rest = {R1: 0, **{q: 0 for q in eom.independent}, **{qd: 0 for qd in eom.speeds}}
    assert eom.constraint_time_derivative.subs(R1, 0) == sp.zeros(2, 1)
    assert eom.forcing.subs(rest).applyfunc(sp.expand) == sp.zeros(eom.n_coordinates, 1)
    assert eom.gamma_rhs.subs(rest).applyfunc(sp.expand) == sp.zeros(2, 1)
    # and the constraints' gamma columns vanish at gamma = 0: no constraint force bends
    # the coupler, whatever Lambda is
    assert eom.constraint_jacobian[:, :n_modes].subs(rest) == sp.zeros(2, n_modes)


def test_four_bar_augmented_system_is_regular_at_rigid_assembly(eom1):
    vals = {p.symbol: p.default for p in eom1.parameters}
    A = sp.lambdify((u, phi2, phi3), eom1.augmented_matrix().subs(vals).subs(gamma, 0))
    guess = sp.lambdify(u, [e.subs(vals) for e in eom1.assembly_guess.values()])
    for angle in np.linspace(0, 2 * np.pi, 12, endpoint=False):
        assert abs(np.linalg.det(np.array(A(angle, *guess(angle)), float))) > 1e-3


# --- validation -------------------------------------------------------------------------

LENGTH_NAMES = ("a1 = R1", "L = 1", "a3 = R3", "a4 = R4")


@pytest.mark.parametrize("values, what", [
    ({"R1": 0.65}, "Grashof"),                       # s + l = 1.65 > p + q = 1.6
    ({"R1": 0.8}, "shortest link"),                  # a3 = 0.7 < a1
    ({"R1": 0.2, "R3": 0.25}, "Grashof"),            # triple rocker: 1.2 > 1.15
    ({"R1": 0.04, "R3": 0.1, "R4": 3.0}, "cannot assemble"),
    ({"R1": 0.04, "R3": 0.5, "R4": 1.54}, "cannot assemble"),   # l = s + p + q exactly
    ({"R1": 0.2, "R3": 0.5, "R4": 0.7}, "change-point"),      # 0.2 + 1 = 0.5 + 0.7
])
def test_four_bar_validate_rejects_crank_that_cannot_turn_naming_the_lengths(one_mode, values, what):
    with pytest.raises(ValueError) as err:
        one_mode.validate(values)
    msg = str(err.value)
    assert what in msg
    for name in LENGTH_NAMES:
        assert name in msg
    full = {"R3": 0.7, "R4": 0.9, **values}
    with pytest.raises(ValueError, match=what):
        check_four_bar(full["R1"], full["R3"], full["R4"])


def test_four_bar_validate_accepts_the_paper_geometries_and_a_long_crank(one_mode):
    for r1, r3, r4 in GEOMETRIES:
        assert one_mode.validate({"R1": r1, "R3": r3, "R4": r4})["R3"] == r3
    # R1 = 0.5 with R3 = 0.7, R4 = 0.9 is still a crank-rocker (1.5 < 1.6)
    assert one_mode.validate({"R1": 0.5})["R1"] == 0.5
    # parameter ranges are still checked first, with the base class's message
    with pytest.raises(ValueError, match=r"R3.*\(0, inf\)"):
        one_mode.validate({"R3": -0.7})
    with pytest.raises(ValueError, match=r"R1.*\(0, inf\)"):
        one_mode.validate({"R1": 0.0})
    with pytest.raises(ValueError, match="known parameters"):
        one_mode.validate({"F": 0.0})


def test_four_bar_grashof_check_agrees_with_full_turn_assembly_at_random_geometries(one_mode):
    # Exact criterion, from the triangle A-B-O4: the crank turns fully (and the linkage
    # never folds) iff |1 - R3| < |O4 - A| < 1 + R3 at every crank angle, i.e. at
    # |O4 - A| = |R4 - R1| and R4 + R1.  check_four_bar accepts exactly those with
    # R4 > R1 (the ones whose assembly guess is defined: drag links are rejected), and
    # for the accepted ones the guess closes the loop at 24 crank angles.
    guess, residual = rigid_guess_and_residual(one_mode)
    rng = random.Random(42)
    accepted = 0
    for _ in range(400):
        r1, r3, r4 = rng.uniform(0.01, 1.2), rng.uniform(0.05, 2.0), rng.uniform(0.05, 2.0)
        turns = abs(1 - r3) < r4 - r1 and r4 + r1 < 1 + r3
        try:
            check_four_bar(r1, r3, r4)
            ok = True
        except ValueError:
            ok = False
        assert ok == turns, (r1, r3, r4)
        if ok:
            accepted += 1
            us = np.linspace(0, 2 * np.pi, 24, endpoint=False)
            assert np.max(np.abs(np.array(residual(us, r1, r3, r4), float))) < 1e-12
    assert accepted > 40


# --- generated C ------------------------------------------------------------------------

def _spec(mech):
    return ModelSpec(name=mech.name, origin=mech.origin, start={"R1": 0.0, "V": 0.1},
                     start_note="gamma = 0 is an exact periodic orbit at R1 = 0 (the crank does "
                     "not move the linkage);\n * a homotopy in R1 carries it to the requested crank.",
                     description=mech.description)


@pytest.mark.parametrize("variant", [dict(), dict(direction=-1, branch="crossed")],
                         ids=["ccw-open", "cw-crossed"])
def test_four_bar_c_file_renders_and_compiles_without_warnings(variant, auto_install, tmp_path):
    mech = built(**variant)
    text = render_c(derive_eom(mech), _spec(mech))
    assert "acos(" in text and "atan2(" in text
    src = tmp_path / f"{mech.name}.c"
    src.write_text(text)
    proc = subprocess.run(["cc", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-Wall", "-Wextra",
                           "-Wno-missing-field-initializers", "-c", str(src),
                           f"-I{auto_install.include_dir}", f"-I{CSRC}", "-o", str(tmp_path / "m.o")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "warning" not in proc.stderr, proc.stderr


def test_four_bar_compiled_func_equals_numpy_partitioning(auto_install, tmp_path):
    # FUNC (Newton from the rigid guess, eq. 14 by Gaussian elimination) against scipy's
    # fsolve from the same guess and numpy.linalg.solve, at 20 random states of the
    # Fig. 8 / 10 geometries; and f = 0 at the R1 = 0 rest state (the exact orbit).
    from flexmech_auto.native import NativeFunc, build_shared_library
    from flexmech_auto.codegen.support import CSRC_SOURCES

    mech = built()
    eom = derive_eom(mech)
    src = tmp_path / "four_bar.c"
    src.write_text(render_c(eom, _spec(mech)))
    lib = build_shared_library(src, tmp_path, install=auto_install,
                               extra_sources=[CSRC / name for name in CSRC_SOURCES],
                               include_dirs=[CSRC])
    layout = layout_of(eom)
    func = NativeFunc(lib, layout.ndim, layout.npar)

    q, qd = list(eom.coordinates), list(eom.speeds)
    params = [p.symbol for p in eom.parameters]
    args = [u] + q + qd + params
    lam = lambda e: sp.lambdify(args, sp.Matrix(e), modules="numpy")
    phi, phi_q, phi_u = lam(eom.constraints), lam(eom.constraint_jacobian), lam(eom.constraint_time_derivative)
    mass, forcing, g = lam(eom.mass_matrix), lam(eom.forcing), lam(eom.gamma_rhs)
    guess = sp.lambdify([u] + params, list(eom.assembly_guess.values()), modules="numpy")

    def reference(angle, gam, gam_d, values):
        zeros = np.zeros(3)
        x = scipy.optimize.fsolve(
            lambda x: np.ravel(phi(angle, gam, *x, *zeros, *values)).astype(float),
            guess(angle, *values), xtol=1e-13)
        qv = np.r_[gam, x]
        J = np.array(phi_q(angle, *qv, *zeros, *values), float)
        rhs = -np.ravel(phi_u(angle, *qv, *zeros, *values)) - J[:, 0] * gam_d
        qdv = np.r_[gam_d, np.linalg.solve(J[:, 1:], rhs)]
        A = np.block([[np.array(mass(angle, *qv, *qdv, *values), float), -J.T], [J, np.zeros((2, 2))]])
        b = np.r_[np.ravel(forcing(angle, *qv, *qdv, *values)), np.ravel(g(angle, *qv, *qdv, *values))]
        return np.linalg.solve(A, b.astype(float))[0]

    def call(angle, gam, gam_d, pvals):
        par = np.zeros(layout.npar)
        for name, slot in layout.parameters:
            par[slot] = pvals[name]
        return func(np.array([gam, gam_d, np.sin(angle), np.cos(angle)]), par)

    rng = np.random.default_rng(8)
    for k in range(20):
        r1, r3, r4 = GEOMETRIES[k % len(GEOMETRIES)]
        pvals = {"R1": r1, "V": rng.uniform(0.2, 1.5), "M": rng.uniform(0.5, 10),
                 "mu1": rng.uniform(0, 0.2), "R3": r3, "R4": r4}
        angle, gam, gam_d = rng.uniform(-np.pi, np.pi), rng.uniform(-0.1, 0.1), rng.uniform(-0.5, 0.5)
        f = call(angle, gam, gam_d, pvals)
        values = [pvals[p.name] for p in eom.parameters]
        assert f[0] == gam_d
        np.testing.assert_allclose(f[1], reference(angle, gam, gam_d, values), rtol=1e-10, atol=1e-10)

    rest = call(1.234, 0.0, 0.0, {**mech.defaults, "R1": 0.0})
    np.testing.assert_allclose(rest[:2], 0.0, atol=1e-15)
