"""Equations of motion from `derive_eom` checked against hand derivations: the slider-crank
equations (35)-(39) of Beale & Lee 1996 as given (clean, with the corrected Lambda2
coefficient of (36)) in the project's reading notes, eq. (13) for the constraint
acceleration term, and reductions between model variants."""

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

from flexmech_auto.eom import EquationsOfMotion, derive_eom
from flexmech_auto.mechanisms import slider_crank

pi = sp.pi
u = sp.Symbol("u")
R1, V, M, mu1, F = sp.symbols("R1 V M mu1 F")
gamma, phi, S = sp.symbols("gamma phi S")
gamma_d, phi_d, S_d = sp.symbols("gamma_d phi_d S_d")
gamma_dd, phi_dd, S_dd = sp.symbols("gamma_dd phi_dd S_dd")
Lambda1, Lambda2 = sp.symbols("Lambda1 Lambda2")

# --- Beale & Lee 1996, eqs. (35)-(39), typed from the reading notes (not derived) --------
ell = 1 - pi**2 * gamma**2 / 4
EQ35 = (gamma_dd + mu1 * gamma_d + (2 / pi) * phi_dd + pi**2 * gamma * sp.sin(phi) * Lambda1
        + pi**2 * gamma * sp.cos(phi) * Lambda2 - phi_d**2 * gamma + gamma / V**2
        + (4 / pi) * R1 * sp.sin(phi - u))
EQ36 = (gamma_dd + pi * gamma * gamma_d * phi_d + (pi / 3 + pi * gamma**2 / 2) * phi_dd
        - pi * ell * sp.cos(phi) * Lambda1 + pi * ell * sp.sin(phi) * Lambda2
        + 2 * gamma * R1 * sp.cos(phi - u) + (pi / 2) * R1 * sp.sin(phi - u))
EQ37 = M * S_dd - F - Lambda2
EQ38 = R1 * sp.sin(u) + ell * sp.sin(phi)
EQ39 = S + ell * sp.cos(phi) + R1 * sp.cos(u) - (1 + R1)
# Row factors (NOTES: "(35) is (29) divided by 1/2 mbar L^2 omega^2, (36) is (30) divided
# by mbar L^3 omega^2 / pi"); in scaled units: gamma row / (1/2), phi row / (1/pi), S row / 1.
ROW_FACTORS = (sp.Rational(1, 2), 1 / pi, 1)


def trig_identity_zero(expr):
    """Decide a trigonometric-polynomial identity: rewritten with exp(i x) it expands to 0."""
    return sp.expand(sp.expand(expr).rewrite(sp.exp)) == 0


def numerically_zero(expr, n_points=20, tol=1e-12, seed=1996):
    """Evaluate at random points of order 1; max |expr| < tol (absolute, double precision)."""
    syms = sorted(expr.free_symbols, key=str)
    f = sp.lambdify(syms, expr)
    rng = random.Random(seed)
    return max(abs(f(*[rng.uniform(-1.5, 1.5) for _ in syms])) for _ in range(n_points)) < tol


@pytest.fixture(scope="module")
def eom1() -> EquationsOfMotion:
    return derive_eom(slider_crank())


@pytest.fixture(scope="module")
def eom2() -> EquationsOfMotion:
    return derive_eom(slider_crank(n_modes=2))


def test_slider_crank_eom_symbols_and_order(eom1):
    assert eom1.time == u
    assert eom1.independent == (gamma,) and eom1.dependent == (phi, S)
    assert eom1.coordinates == (gamma, phi, S)
    assert eom1.speeds == (gamma_d, phi_d, S_d)
    assert eom1.accelerations == (gamma_dd, phi_dd, S_dd)
    assert eom1.multipliers == (Lambda1, Lambda2)
    assert eom1.parameter_symbols == (R1, V, M, mu1, F)
    assert eom1.mass_matrix.shape == (3, 3) and eom1.forcing.shape == (3, 1)
    assert eom1.constraints.shape == (2, 1) and eom1.constraint_jacobian.shape == (2, 3)
    assert eom1.constraint_time_derivative.shape == (2, 1) and eom1.gamma_rhs.shape == (2, 1)
    assert list(eom1.assembly_guess) == [phi, S]


@pytest.mark.parametrize("row, paper", [(0, EQ35), (1, EQ36), (2, EQ37)],
                         ids=["eq35_gamma", "eq36_phi", "eq37_S"])
def test_slider_crank_one_mode_rows_equal_beale_lee_eqs_35_36_37(eom1, row, paper):
    # Derived Lagrange row divided by its factor minus the printed equation: exactly 0
    # (symbolic), and < 1e-12 at random points (numeric fallback, double precision).
    diff = eom1.lagrange_residuals()[row] / ROW_FACTORS[row] - paper
    assert trig_identity_zero(diff)
    assert numerically_zero(diff)


def test_slider_crank_one_mode_constraints_equal_beale_lee_eqs_38_39(eom1):
    for derived, paper in zip(eom1.constraints, (EQ38, EQ39)):
        assert sp.expand(derived - paper) == 0


def test_slider_crank_gas_force_compresses_the_rod(eom1):
    # Eq. (37) with the slider at rest: the rod pushes back on the slider with -Lambda2 = F.
    assert sp.solve(eom1.lagrange_residuals()[2].subs(S_dd, 0), Lambda2) == [-F]


@pytest.mark.parametrize("variant", [dict(n_modes=1), dict(n_modes=2),
                                     dict(n_modes=1, kinematics="exact")],
                         ids=["1mode", "2modes", "1mode_exact"])
def test_slider_crank_gamma_rhs_is_second_derivative_of_constraints(variant):
    # Eq. (13): along any trajectory q(u), d^2 Phi / du^2 = Phi_q q'' - g.
    eom = derive_eom(slider_crank(**variant))
    funcs = [sp.Function(f"traj_{q}")(u) for q in eom.coordinates]
    on_traj = {}
    for q, qd, qdd, f in zip(eom.coordinates, eom.speeds, eom.accelerations, funcs):
        on_traj.update({q: f, qd: f.diff(u), qdd: f.diff(u, 2)})
    phi_traj = eom.constraints.xreplace({q: f for q, f in zip(eom.coordinates, funcs)})
    lhs = phi_traj.diff(u, 2)
    qdd = sp.Matrix(eom.accelerations)
    rhs = (eom.constraint_jacobian * qdd - eom.gamma_rhs).xreplace(on_traj)
    assert (lhs - rhs).applyfunc(sp.expand) == sp.zeros(eom.n_constraints, 1)
    # and Phi_u is the explicit u-derivative: d Phi/du = Phi_q q' + Phi_u
    vel = (eom.constraint_jacobian * sp.Matrix(eom.speeds)
           + eom.constraint_time_derivative).xreplace(on_traj)
    assert (phi_traj.diff(u) - vel).applyfunc(sp.expand) == sp.zeros(eom.n_constraints, 1)


@pytest.mark.parametrize("variant", [dict(n_modes=1), dict(n_modes=2),
                                     dict(n_modes=1, kinematics="exact")],
                         ids=["1mode", "2modes", "1mode_exact"])
def test_slider_crank_mass_matrix_is_hessian_of_kinetic_energy(variant):
    # M_ij = d^2 T / dq_i' dq_j' (T quadratic in the speeds): symmetric, and positive
    # definite at the default parameters in a deflected state.
    mech = slider_crank(**variant)
    eom = derive_eom(mech)
    to_sym = {}
    for qf, q, qd in zip(mech.coordinates, eom.coordinates, eom.speeds):
        to_sym[sp.Derivative(qf, u)] = qd
        to_sym[qf] = q
    T = mech.kinetic_energy.xreplace(to_sym)
    hess = sp.hessian(T, eom.speeds)
    assert (eom.mass_matrix - hess).applyfunc(sp.expand) == sp.zeros(eom.n_coordinates)
    assert eom.mass_matrix == eom.mass_matrix.T
    state = {q: 0.05 for q in eom.independent}
    state.update({phi: -0.03, R1: 0.04, M: 2.0})
    assert eom.mass_matrix.subs(state).evalf().is_positive_definite


def test_slider_crank_augmented_system_is_regular_at_rigid_assembly(eom1):
    # [[M, -Phi_q^T], [Phi_q, 0]] at gamma = 0, the rigid assembly, u = 1, defaults.
    vals = {p.symbol: p.default for p in eom1.parameters}
    state = {gamma: 0, u: 1.0}
    state.update({q: e.subs(vals).subs(state) for q, e in eom1.assembly_guess.items()})
    A = eom1.augmented_matrix().subs(vals).subs(state).evalf()
    assert A.shape == (5, 5)
    assert abs(A.det()) > 1e-3


def test_two_mode_slider_crank_with_gamma2_zero_reduces_to_one_mode(eom1, eom2):
    # gamma2 = gamma2' = gamma2'' = 0 and gamma1 -> gamma: the gamma1, phi, S rows and
    # both constraints are the one-mode ones (the gamma2 row is the coupling, not checked).
    g1, g2 = eom2.independent
    g1d, g2d = eom2.speeds[:2]
    g1dd, g2dd = eom2.accelerations[:2]
    restrict = {g2: 0, g2d: 0, g2dd: 0, g1: gamma, g1d: gamma_d, g1dd: gamma_dd}
    rows2 = eom2.lagrange_residuals().xreplace(restrict)
    rows1 = eom1.lagrange_residuals()
    for i2, i1 in ((0, 0), (2, 1), (3, 2)):
        assert sp.expand(rows2[i2] - rows1[i1]) == 0
    assert (eom2.constraints.xreplace(restrict) - eom1.constraints).applyfunc(sp.expand) \
        == sp.zeros(2, 1)
    assert (eom2.gamma_rhs.xreplace(restrict) - eom1.gamma_rhs).applyfunc(sp.expand) \
        == sp.zeros(2, 1)


def test_two_mode_slider_crank_second_mode_is_damped_by_mu1_and_sixteen_times_stiffer(eom2):
    # gamma2 row divided by the modal mass 1/2, with the rod frame at rest (phi' = phi'' = 0,
    # R1 = 0, no constraint forces): gamma2'' + mu1 gamma2' + 2^4 gamma2 / V^2 (mode 2 of a
    # pinned-pinned beam: frequency ratio 2^2, stiffness ratio 2^4).
    g2, g2d, g2dd = eom2.independent[1], eom2.speeds[1], eom2.accelerations[1]
    at_rest = {phi_d: 0, phi_dd: 0, S_dd: 0, eom2.accelerations[0]: 0,
               Lambda1: 0, Lambda2: 0, R1: 0}
    row = sp.expand(2 * eom2.lagrange_residuals()[1].xreplace(at_rest))
    assert sp.expand(row - (g2dd + mu1 * g2d + 16 * g2 / V**2)) == 0


def test_slider_crank_foreshortening_kinematics_changes_only_the_inertia_terms(eom1):
    # The option changes T only: its rows differ from (35)-(37) by terms that vanish when
    # the foreshortening (gamma^2, gamma gamma') vanishes, i.e. at gamma = 0 the rows agree
    # (their difference is O(gamma)), while the difference itself is nonzero.
    eom_fs = derive_eom(slider_crank(kinematics="exact"))
    diff = (eom_fs.lagrange_residuals() - eom1.lagrange_residuals()).applyfunc(sp.expand)
    assert diff != sp.zeros(3, 1)
    assert diff.subs(gamma, 0).applyfunc(sp.expand) == sp.zeros(3, 1)
    assert diff[2] == 0        # the slider row is untouched
    assert eom_fs.constraints == eom1.constraints and eom_fs.gamma_rhs == eom1.gamma_rhs


_FINGERPRINT = (
    "import hashlib, sympy as sp\n"
    "from flexmech_auto.eom import derive_eom\n"
    "from flexmech_auto.mechanisms import slider_crank\n"
    "e = derive_eom(slider_crank(n_modes=2))\n"
    "parts = [e.mass_matrix, e.forcing, e.constraints, e.constraint_jacobian,\n"
    "         e.constraint_time_derivative, e.gamma_rhs, list(e.assembly_guess.items())]\n"
    "print(hashlib.sha256(''.join(sp.srepr(p) for p in parts).encode()).hexdigest())\n"
)


def test_slider_crank_eom_generation_is_deterministic_across_hash_seeds():
    # Same input -> byte-identical expressions, whatever PYTHONHASHSEED is.
    root = Path(__file__).resolve().parents[1]
    procs = []
    for seed in ("0", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed, PYTHONPATH=str(root))
        procs.append(subprocess.Popen([sys.executable, "-c", _FINGERPRINT], env=env,
                                      cwd=root, stdout=subprocess.PIPE, text=True))
    digests = [p.communicate(timeout=120)[0].strip() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert digests[0] == digests[1] and len(digests[0]) == 64
