"""Tests of the hand-written C support library csrc/ (fm_linalg.c, fm_newton.c,
fm_partition.c: every file that generated models link, flexmech_auto.codegen.support.CSRC_SOURCES).

The library is compiled into a shared object in a temporary directory and called through
ctypes; numbers are compared with numpy.linalg.solve, scipy.optimize.root, the
closed-form slider-crank loop closure and the partitioning formulas of Beale & Lee (1996)
section 3 written out in numpy.  Skipped, with a message, when no C compiler is found
(nothing of the project builds without one); every other build failure fails.
"""

import ctypes
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
CSRC = REPO / "csrc"
LIB_SOURCES = (CSRC / "fm_linalg.c", CSRC / "fm_newton.c", CSRC / "fm_partition.c")
HARNESS = Path(__file__).resolve().parent / "csrc_harness.c"

# Status codes, as in csrc/fm_support.h.
FM_OK, FM_SINGULAR, FM_NO_CONVERGENCE, FM_NOT_FINITE = 0, 1, 2, 3

# Mirrors of the named constants in fm_support.h (checked against the header below).
FM_NEWTON_TOL = 1e-12
FM_NEWTON_STEP_TOL = 1e-10
FM_NEWTON_MAXITER = 20

# The flags a generated model is held to (STYLE.md section 3 / fm_support.h).
WARNING_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic")

c_double_p = ctypes.POINTER(ctypes.c_double)
c_int_p = ctypes.POINTER(ctypes.c_int)
CONSTRAINT_FN = ctypes.CFUNCTYPE(None, ctypes.c_int, c_double_p, ctypes.c_void_p,
                                 c_double_p, c_double_p)
# fm_support.h: fm_dpsi_fn(cfg, tq, tu, dpsi) and fm_dsys_fn(cfg, tq, tu, tqd, dA, db).
DPSI_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, c_double_p, ctypes.c_double, c_double_p)
DSYS_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, c_double_p, ctypes.c_double, c_double_p,
                           c_double_p, c_double_p)


class FmPartition(ctypes.Structure):
    """Mirror of fm_support.h's FmPartition."""
    _fields_ = [("n_q", ctypes.c_int), ("n_indep", ctypes.c_int), ("m", ctypes.c_int),
                ("Phi_q", c_double_p), ("Phi_u", c_double_p),
                ("J", c_double_p), ("ipiv_J", c_int_p),
                ("A", c_double_p), ("ipiv_A", c_int_p)]


def find_c_compiler():
    """Return the path of a C compiler ($CC, cc, gcc or clang), or None."""
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def compile_c(compiler, sources, output, extra_flags=()):
    cmd = [compiler, "-std=c99", "-O2", "-I", str(CSRC), *extra_flags,
           *map(str, sources), "-o", str(output), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def cc():
    compiler = find_c_compiler()
    if compiler is None:
        pytest.skip("no C compiler found ($CC, cc, gcc, clang): csrc/ tests need one")
    return compiler


@pytest.fixture(scope="module")
def lib(cc, tmp_path_factory):
    """The two library files plus the slider-crank harness as one shared object."""
    out = tmp_path_factory.mktemp("csrc") / "libfm_test.so"
    compile_c(cc, (*LIB_SOURCES, HARNESS), out, ("-shared", "-fPIC"))
    so = ctypes.CDLL(str(out))
    so.fm_lu_factor.argtypes = (ctypes.c_int, c_double_p, c_int_p)
    so.fm_lu_factor.restype = ctypes.c_int
    so.fm_lu_solve.argtypes = (ctypes.c_int, c_double_p, c_int_p, c_double_p)
    so.fm_lu_solve.restype = None
    so.fm_gauss_solve.argtypes = (ctypes.c_int, c_double_p, c_double_p, c_int_p)
    so.fm_gauss_solve.restype = ctypes.c_int
    so.fm_newton_constraints.argtypes = (ctypes.c_int, c_double_p, CONSTRAINT_FN,
                                         ctypes.c_void_p, c_double_p, c_int_p, c_int_p)
    so.fm_newton_constraints.restype = ctypes.c_int
    so.fm_status_name.argtypes = (ctypes.c_int,)
    so.fm_status_name.restype = ctypes.c_char_p
    so.harness_slider_crank_newton.argtypes = (ctypes.c_double, ctypes.c_double,
                                               ctypes.c_double, c_double_p, c_int_p,
                                               c_double_p)
    so.harness_slider_crank_newton.restype = ctypes.c_int
    part_p = ctypes.POINTER(FmPartition)
    so.fm_dependent_velocities.argtypes = (part_p, c_double_p)
    so.fm_dependent_velocities.restype = ctypes.c_int
    so.fm_augment_constraints.argtypes = (part_p, c_double_p)
    so.fm_augment_constraints.restype = None
    so.fm_partition_tangent.argtypes = (part_p, c_double_p, DPSI_FN, DSYS_FN, ctypes.c_void_p,
                                        c_double_p, c_double_p, ctypes.c_double, c_double_p, c_double_p)
    so.fm_partition_tangent.restype = None
    return so


def ptr(array, ctype=ctypes.c_double):
    return array.ctypes.data_as(ctypes.POINTER(ctype))


def gauss_solve(lib, a, b):
    """Call fm_gauss_solve on copies of a (row-major) and b; return (status, x)."""
    a = np.ascontiguousarray(a, dtype=np.float64).copy()   # C order == row-major
    x = np.array(b, dtype=np.float64)
    ipiv = np.zeros(len(x), dtype=np.intc)
    status = lib.fm_gauss_solve(len(x), ptr(a), ptr(x), ptr(ipiv, ctypes.c_int))
    return status, x


def scaled_error(x, x_true, rtol):
    """max|x - x_true| / (rtol * max|x_true|): below 1 means "agrees to rtol" (normwise)."""
    return np.max(np.abs(x - x_true)) / (rtol * max(np.max(np.abs(x_true)), 1e-300))


def well_conditioned(rng, n):
    """Q1 diag(s) Q2 with s in [1, 2]: cond <= 2, and not diagonally dominant, so the
    pivoting path is exercised."""
    q1, _ = np.linalg.qr(rng.standard_normal((n, n)))
    q2, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return q1 @ np.diag(rng.uniform(1.0, 2.0, n)) @ q2


# ----------------------------------------------------------------------------- build


def test_library_sources_are_the_ones_models_link():
    from flexmech_auto.codegen.support import CSRC_SOURCES

    assert sorted(p.name for p in LIB_SOURCES) == sorted(CSRC_SOURCES)
    # csrc/fm_integrate.c (the time integration of flexmech_auto.simulation) goes only
    # into the models' shared libraries, never into AUTO's executables
    assert sorted(p.name for p in CSRC.glob("*.c")) == sorted(CSRC_SOURCES + ("fm_integrate.c",))


def test_csrc_compiles_warning_free_as_pedantic_c99(cc, tmp_path):
    # The generated models include fm_support.h and link these files: no warnings allowed.
    for src in LIB_SOURCES:
        proc = subprocess.run([cc, *WARNING_FLAGS, "-c", str(src), "-o",
                               str(tmp_path / (src.stem + ".o"))],
                              capture_output=True, text=True)
        assert proc.returncode == 0 and proc.stderr == "", f"{src.name}:\n{proc.stderr}"


def test_turn_integrator_compiles_warning_free_as_pedantic_c99(cc, tmp_path, auto_install):
    # csrc/fm_integrate.c calls the model's FUNC through auto_f2c.h's `user`
    src = CSRC / "fm_integrate.c"
    proc = subprocess.run([cc, *WARNING_FLAGS, f"-I{CSRC}", f"-I{auto_install.include_dir}", "-c", str(src), "-o",
                           str(tmp_path / "fm_integrate.o")], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr


def test_header_names_the_tolerances_this_file_mirrors():
    header = (CSRC / "fm_support.h").read_text()
    assert f"#define FM_NEWTON_TOL      {FM_NEWTON_TOL:g}" in header
    assert f"#define FM_NEWTON_STEP_TOL {FM_NEWTON_STEP_TOL:g}" in header
    assert f"#define FM_NEWTON_MAXITER {FM_NEWTON_MAXITER}" in header
    assert "ROW-MAJOR" in header and "column-major" in header


def test_status_names_match_the_enum(lib):
    names = [lib.fm_status_name(s).decode() for s in range(4)]
    assert names == ["FM_OK", "FM_SINGULAR", "FM_NO_CONVERGENCE", "FM_NOT_FINITE"]
    assert lib.fm_status_name(99).decode() == "FM_UNKNOWN_STATUS"


# ------------------------------------------------------------------------ linear algebra


@pytest.mark.parametrize("n", range(1, 13))
def test_gauss_solve_matches_numpy_on_well_conditioned_matrices(lib, n):
    # cond(A) <= 2, so backward-stable LU gives ~n*eps relative error; rtol 1e-12 (normwise)
    # leaves a factor ~400 for n = 12.
    rng = np.random.default_rng(1000 + n)
    a = well_conditioned(rng, n)
    b = rng.standard_normal(n)
    status, x = gauss_solve(lib, a, b)
    assert status == FM_OK
    assert scaled_error(x, np.linalg.solve(a, b), rtol=1e-12) < 1


def test_gauss_solve_pivots_past_a_zero_diagonal(lib):
    # Without row interchanges the first pivot is exactly 0.
    a = np.array([[0.0, 2.0, 1.0],
                  [1.0, 0.0, 3.0],
                  [4.0, 1.0, 0.0]])
    b = np.array([1.0, -2.0, 0.5])
    status, x = gauss_solve(lib, a, b)
    assert status == FM_OK
    assert scaled_error(x, np.linalg.solve(a, b), rtol=1e-12) < 1

    # A permutation matrix: every diagonal entry zero.
    perm = np.eye(6)[[3, 0, 5, 1, 2, 4]]
    status, x = gauss_solve(lib, perm, np.arange(1.0, 7.0))
    assert status == FM_OK
    assert scaled_error(x, perm.T @ np.arange(1.0, 7.0), rtol=1e-15) < 1


def test_gauss_solve_matches_numpy_on_slider_crank_saddle_point_system(lib):
    # The augmented system of eq. 14 (Beale & Lee 1996) for 3 coordinates and 2 constraints:
    #   [ M  -A^T ] [q''   ]   [F    ]
    #   [ A   0   ] [lambda] = [gamma],   M SPD 3x3, A 2x3 full rank.
    # The zero 2x2 block makes pivoting mandatory.  rtol 1e-12 normwise (cond ~ 1e2 here).
    rng = np.random.default_rng(14)
    g = rng.standard_normal((3, 3))
    m = g @ g.T + 3.0 * np.eye(3)
    a = rng.standard_normal((2, 3))
    assert np.linalg.matrix_rank(a) == 2
    k = np.block([[m, -a.T], [a, np.zeros((2, 2))]])
    rhs = rng.standard_normal(5)
    status, x = gauss_solve(lib, k, rhs)
    assert status == FM_OK
    assert scaled_error(x, np.linalg.solve(k, rhs), rtol=1e-12) < 1


def test_lu_factor_once_solves_several_right_hand_sides(lib):
    rng = np.random.default_rng(7)
    a = well_conditioned(rng, 5)
    lu = a.copy()
    ipiv = np.zeros(5, dtype=np.intc)
    assert lib.fm_lu_factor(5, ptr(lu), ptr(ipiv, ctypes.c_int)) == FM_OK
    for _ in range(3):
        b = rng.standard_normal(5)
        x = b.copy()
        lib.fm_lu_solve(5, ptr(lu), ptr(ipiv, ctypes.c_int), ptr(x))
        assert scaled_error(x, np.linalg.solve(a, b), rtol=1e-12) < 1


def test_gauss_solve_reports_singular_matrices(lib):
    # Third row = first + second: singular in exact arithmetic; after rounding the last
    # pivot is 0 or ~eps, below the n*eps*max|a| threshold either way.
    rank2 = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.5], [5.0, 7.0, 9.5]])
    assert gauss_solve(lib, rank2, np.ones(3))[0] == FM_SINGULAR
    assert gauss_solve(lib, np.zeros((4, 4)), np.ones(4))[0] == FM_SINGULAR
    # A saddle-point system whose constraint rows are dependent (A rank 1).
    m = np.diag([2.0, 3.0, 4.0])
    a = np.array([[1.0, 2.0, 0.5], [2.0, 4.0, 1.0]])
    k = np.block([[m, -a.T], [a, np.zeros((2, 2))]])
    assert gauss_solve(lib, k, np.ones(5))[0] == FM_SINGULAR


def test_singularity_threshold_is_relative_to_the_matrix_scale(lib):
    # The criterion is n*eps*max|a|: scaling a matrix changes neither verdict.
    rng = np.random.default_rng(3)
    a = well_conditioned(rng, 4)
    b = rng.standard_normal(4)
    for scale in (1e-200, 1e200):
        status, x = gauss_solve(lib, scale * a, b)
        assert status == FM_OK
        assert scaled_error(x, np.linalg.solve(a, b) / scale, rtol=1e-12) < 1
    rank2 = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.5], [5.0, 7.0, 9.5]])
    assert gauss_solve(lib, 1e-200 * rank2, np.ones(3))[0] == FM_SINGULAR


def test_gauss_solve_reports_nan_and_inf_as_not_finite(lib):
    a = np.eye(3)
    a[1, 2] = np.nan
    assert gauss_solve(lib, a, np.ones(3))[0] == FM_NOT_FINITE
    assert gauss_solve(lib, np.eye(3), np.array([1.0, np.inf, 0.0]))[0] == FM_NOT_FINITE


# --------------------------------------------------------------- constraint Newton

GAMMA = 0.05                                     # first-mode amplitude (paper's gamma)
R1 = 0.2                                         # crank length / rod length
ROD = 1.0 - math.pi ** 2 * GAMMA ** 2 / 4.0      # foreshortened rod length l
CRANK_ANGLES = (0.0, 0.3, 1.0, math.pi / 2, 2.5, math.pi, 4.0, 5.5)


def slider_crank_closed_form(u, r1=R1, rod=ROD):
    """phi = -asin(R1 sin u / l),  S = 1 + R1 - l cos phi - R1 cos u."""
    phi = -math.asin(r1 * math.sin(u) / rod)
    return np.array([phi, 1.0 + r1 - rod * math.cos(phi) - r1 * math.cos(u)])


def slider_crank_newton(lib, u, guess, r1=R1, gamma=GAMMA):
    """Run the C Newton on the C slider-crank callback; return (status, x, evals, residuals)."""
    x = np.array(guess, dtype=np.float64)
    iterations = ctypes.c_int(-1)
    residuals = np.full(64, np.nan)
    status = lib.harness_slider_crank_newton(u, r1, gamma, ptr(x), ctypes.byref(iterations),
                                             ptr(residuals))
    return status, x, iterations.value, residuals[:max(iterations.value, 0)]


@pytest.mark.parametrize("u", CRANK_ANGLES)
def test_slider_crank_newton_matches_closed_form_and_scipy_root(lib, u):
    # Rigid slider-crank loop closure, x = (phi, S); gamma = 0.05, R1 = 0.2.
    # Start every angle from (phi, S) = (0, 1); S enters Phi linearly, so its guess is free.
    from scipy.optimize import root

    exact = slider_crank_closed_form(u)
    status, x, evals, _ = slider_crank_newton(lib, u, [0.0, 1.0])
    assert status == FM_OK
    assert np.max(np.abs(x - exact)) <= 1e-13          # absolute, lengths ~ 1

    def phi(xv):
        return [R1 * math.sin(u) + ROD * math.sin(xv[0]),
                xv[1] + ROD * math.cos(xv[0]) + R1 * math.cos(u) - (1.0 + R1)]

    def jac(xv):
        return [[ROD * math.cos(xv[0]), 0.0], [-ROD * math.sin(xv[0]), 1.0]]

    # xtol is MINPACK's relative step tolerance; 1e-13 is the tightest it reliably reports
    # as success here (at 1e-14 it stops at rounding level but calls that a failure).
    sol = root(phi, [0.0, 1.0], jac=jac, method="hybr", options={"xtol": 1e-13})
    assert sol.success
    assert np.max(np.abs(x - sol.x)) <= 1e-13
    assert evals <= 6                                   # guess is within ~0.2 rad


@pytest.mark.parametrize("u", CRANK_ANGLES)
def test_slider_crank_newton_converges_quadratically_from_1e_3_perturbation(lib, u):
    # Cost budget: from the exact solution perturbed by 1e-3 in both coordinates, at most
    # 5 evaluations (expected 1e-3 -> 1e-6 -> 1e-12 -> rounding), and each residual is
    # bounded by C * (previous residual)^2 with C = 10 until rounding level (1e-14) is hit.
    exact = slider_crank_closed_form(u)
    status, x, evals, residuals = slider_crank_newton(lib, u, exact + 1e-3)
    assert status == FM_OK
    assert evals <= 5
    assert np.max(np.abs(x - exact)) <= 1e-13
    for r_prev, r_next in zip(residuals, residuals[1:]):
        if r_prev > 1e-7:   # below this r_prev^2 is under rounding; only ask r_next ~ eps
            assert r_next <= 10.0 * r_prev ** 2
        else:
            assert r_next <= 1e-14


def test_slider_crank_newton_from_exact_solution_takes_one_evaluation(lib):
    exact = slider_crank_closed_form(1.0)
    status, x, evals, _ = slider_crank_newton(lib, 1.0, exact)
    assert (status, evals) == (FM_OK, 1)
    assert np.max(np.abs(x - exact)) <= 1e-15


@pytest.mark.parametrize("guess", [(-1.0, 1.0), (-1.5, 1.0), (0.0, 1.0), (2.0, 0.0),
                                   (-math.pi / 2 + 1e-3, 1.2)])
def test_slider_crank_that_cannot_assemble_is_never_reported_ok(lib, guess):
    # Crank longer than the rod (R1 = 1.2 > l ~ 0.994) at u = pi/2 needs
    # sin(phi) = -R1/l < -1: no real configuration exists.
    status, x, evals, _ = slider_crank_newton(lib, math.pi / 2, guess, r1=1.2)
    assert status in (FM_NO_CONVERGENCE, FM_SINGULAR)
    assert 1 <= evals <= FM_NEWTON_MAXITER


def test_slider_crank_at_its_dead_point_reports_singular(lib):
    # R1 = l, u = pi/2: the rod stands at phi = -pi/2, where dPhi1/dphi = l cos(phi) = 0.
    status, _, evals, _ = slider_crank_newton(lib, math.pi / 2, [-math.pi / 2, 1.0 + ROD],
                                              r1=ROD)
    assert (status, evals) == (FM_SINGULAR, 1)


@pytest.mark.parametrize("offset", [1e-1, 1e-3, 1e-6])
def test_slider_crank_at_its_dead_point_is_located_to_sqrt_eps_or_rejected(lib, offset):
    # R1 = l, u = pi/2 is a double root at phi = -pi/2: Phi1 = l (1 + sin phi) ~ l e^2 / 2,
    # so Phi rounds to 0 once e < sqrt(2 eps) ~ 2e-8 and no test on Phi or on the step can
    # place phi closer than that.  Newton (linear here) may stop anywhere in that band;
    # what it must not do is call a looser position assembled.  Bound: 1e-7 rad.
    status, x, _, _ = slider_crank_newton(lib, math.pi / 2,
                                          [-math.pi / 2 + offset, 1.0 + ROD], r1=ROD)
    if status == FM_OK:
        assert abs(x[0] + math.pi / 2) <= 1e-7
    else:
        assert status in (FM_NO_CONVERGENCE, FM_SINGULAR)


@pytest.mark.parametrize("margin", [1e-4, 1e-6, 1e-8])
def test_slider_crank_close_to_its_dead_point_still_converges(lib, margin):
    # R1 = l - margin: a simple root 1.4e-2 .. 1.4e-4 rad from the dead point, J ill-conditioned
    # (|J^-1| up to ~7e3).  Error budget |J^-1| * rounding(Phi) ~ 1e-12; evaluations <= 10.
    r1 = ROD - margin
    phi = -math.asin(r1 / ROD)
    status, x, evals, _ = slider_crank_newton(lib, math.pi / 2, [phi + 1e-3, 1.0], r1=r1)
    assert status == FM_OK
    assert abs(x[0] - phi) <= 1e-11
    assert evals <= 10


def test_constraint_newton_reports_nan_input_as_not_finite(lib):
    # NaN initial guess (e.g. a NaN state from AUTO): rejected before any evaluation.
    status, _, evals, _ = slider_crank_newton(lib, 1.0, [np.nan, 1.0])
    assert (status, evals) == (FM_NOT_FINITE, 0)
    # NaN independent coordinate: Phi itself is NaN at the first evaluation.
    status, _, evals, _ = slider_crank_newton(lib, float("nan"), [0.0, 1.0])
    assert (status, evals) == (FM_NOT_FINITE, 1)


def test_constraint_newton_reports_inf_jacobian_from_a_python_callback_as_not_finite(lib):
    # Any fm_constraint_fn works, including a ctypes one; an Inf in J must not reach the LU.
    def callback(m, x, ctx, phi, jac):
        for i in range(m):
            phi[i] = x[i] - 1.0
            for j in range(m):
                jac[i * m + j] = float(i == j)
        jac[0] = math.inf

    fn = CONSTRAINT_FN(callback)
    m = 3
    x = np.zeros(m)
    work = np.zeros(m * m + m)
    ipiv = np.zeros(m, dtype=np.intc)
    iterations = ctypes.c_int(-1)
    status = lib.fm_newton_constraints(m, ptr(x), fn, None, ptr(work),
                                       ptr(ipiv, ctypes.c_int), ctypes.byref(iterations))
    assert (status, iterations.value) == (FM_NOT_FINITE, 1)


def test_constraint_newton_with_a_python_callback_solves_a_coupled_system(lib):
    # Phi = (x0^2 + x1^2 - 1, x1 - x0^3, x2 - x0 x1): unit circle meets the cubic.
    def callback(m, x, ctx, phi, jac):
        x0, x1, x2 = x[0], x[1], x[2]
        phi[0], phi[1], phi[2] = x0 * x0 + x1 * x1 - 1.0, x1 - x0 ** 3, x2 - x0 * x1
        rows = ((2 * x0, 2 * x1, 0.0), (-3 * x0 * x0, 1.0, 0.0), (-x1, -x0, 1.0))
        for i in range(3):
            for j in range(3):
                jac[i * 3 + j] = rows[i][j]

    from scipy.optimize import root

    def residual(v):
        return [v[0] ** 2 + v[1] ** 2 - 1, v[1] - v[0] ** 3, v[2] - v[0] * v[1]]

    fn = CONSTRAINT_FN(callback)
    x = np.array([0.8, 0.5, 0.0])
    work = np.zeros(12)
    ipiv = np.zeros(3, dtype=np.intc)
    status = lib.fm_newton_constraints(3, ptr(x), fn, None, ptr(work),
                                       ptr(ipiv, ctypes.c_int), None)   # iterations may be NULL
    assert status == FM_OK
    sol = root(residual, [0.8, 0.5, 0.0], method="hybr", options={"xtol": 1e-13})
    assert sol.success
    ref = sol.x
    assert np.max(np.abs(x - ref)) <= 1e-13
    assert np.max(np.abs(residual(x))) <= FM_NEWTON_TOL


# ------------------------------------------------------- partitioning (fm_partition.c)
# Sizes as the four-bar's (3 coordinates: gamma, phi2, phi3; 1 independent; 2 constraints)
# and a larger case; Phi_q random with a well-conditioned dependent block.

PARTITION_SIZES = [(3, 1, 2), (5, 2, 3), (4, 4, 0)]


class Partition:
    """An FmPartition with numpy-owned arrays (kept alive as attributes)."""

    def __init__(self, rng, n_q, n_indep, m):
        self.n_q, self.n_indep, self.m = n_q, n_indep, m
        self.Phi_q = rng.standard_normal((m, n_q))
        if m:
            self.Phi_q[:, n_indep:] = well_conditioned(rng, m)
        self.Phi_u = rng.standard_normal(m)
        self.J = np.full(max(m * m, 1), np.nan)
        self.ipiv_J = np.zeros(max(m, 1), dtype=np.intc)
        na = n_q + m
        self.A = np.full(na * na, np.nan)
        self.ipiv_A = np.zeros(na, dtype=np.intc)
        self.struct = FmPartition(n_q, n_indep, m, ptr(self.Phi_q), ptr(self.Phi_u), ptr(self.J),
                                  ptr(self.ipiv_J, ctypes.c_int), ptr(self.A), ptr(self.ipiv_A, ctypes.c_int))

    def dependent_block(self):
        return self.Phi_q[:, self.n_indep:]


@pytest.mark.parametrize("sizes", PARTITION_SIZES, ids=str)
def test_dependent_velocities_solve_the_velocity_constraints(lib, sizes):
    # Step 1b (sec. 3): J qd_dep = -(Phi_u + Phi_q[:, indep] qd_indep), J = Phi_q[:, dep];
    # against numpy to 1e-12 (cond(J) <= 2); J is left as its LU factors.
    n_q, n_indep, m = sizes
    rng = np.random.default_rng(100 + n_q)
    p = Partition(rng, n_q, n_indep, m)
    qd = np.r_[rng.standard_normal(n_indep), np.full(m, np.nan)]
    assert lib.fm_dependent_velocities(ctypes.byref(p.struct), ptr(qd)) == FM_OK
    if m == 0:
        return
    want = np.linalg.solve(p.dependent_block(), -(p.Phi_u + p.Phi_q[:, :n_indep] @ qd[:n_indep]))
    assert scaled_error(qd[n_indep:], want, rtol=1e-12) < 1
    # the residual of the velocity constraint Phi_q qd + Phi_u = 0 itself
    assert np.max(np.abs(p.Phi_q @ qd + p.Phi_u)) <= 1e-13
    # J now holds LU factors that fm_lu_solve can use for another right-hand side
    b = rng.standard_normal(m)
    x = b.copy()
    lib.fm_lu_solve(m, ptr(p.J), ptr(p.ipiv_J, ctypes.c_int), ptr(x))
    assert scaled_error(x, np.linalg.solve(p.dependent_block(), b), rtol=1e-12) < 1


def test_dependent_velocities_report_a_dead_point_as_singular(lib):
    # Two dependent columns equal: the dependent coordinates are not determined.
    p = Partition(np.random.default_rng(5), 3, 1, 2)
    p.Phi_q[:, 2] = p.Phi_q[:, 1]
    qd = np.array([0.3, 0.0, 0.0])
    assert lib.fm_dependent_velocities(ctypes.byref(p.struct), ptr(qd)) == FM_SINGULAR


@pytest.mark.parametrize("sizes", PARTITION_SIZES, ids=str)
def test_augment_constraints_writes_exactly_the_constraint_blocks_of_eq_14(lib, sizes):
    # [ M  -Phi_q^T ; Phi_q  0 ]: the two off-diagonal blocks are written, the caller's M
    # block and the zero block are left as they were (sentinels here).
    n_q, n_indep, m = sizes
    p = Partition(np.random.default_rng(200 + n_q), n_q, n_indep, m)
    na = n_q + m
    sentinel = np.arange(na * na, dtype=float).reshape(na, na) + 0.25
    p.A[:] = sentinel.ravel()
    lib.fm_augment_constraints(ctypes.byref(p.struct), ptr(p.A))
    A = p.A.reshape(na, na)
    assert np.array_equal(A[n_q:, :n_q], p.Phi_q)
    assert np.array_equal(A[:n_q, n_q:], -p.Phi_q.T)
    assert np.array_equal(A[:n_q, :n_q], sentinel[:n_q, :n_q])
    assert np.array_equal(A[n_q:, n_q:], sentinel[n_q:, n_q:])


@pytest.mark.parametrize("sizes", PARTITION_SIZES, ids=str)
@pytest.mark.parametrize("direction", ["q_indep", "qd_indep", "u"])
def test_partition_tangent_matches_the_formulas_of_section_3(lib, sizes, direction):
    # Derivative of z = (q'', Lambda) along one direction of (q_indep, q_indep', u), with
    # linear stand-ins for the model's directional derivatives:
    #   dpsi(tq, tu) = P tq + p_u tu,   dA(tq, tu, tqd) = sum_k tq_k G_k + tu G_u,
    #   db(tq, tu, tqd) = B tq + C tqd + b_u tu.
    # Expected (fm_partition.c):
    #   tq_dep  = -J^-1 (Phi_q,indep tq_indep + Phi_u tu)
    #   tqd_dep = -J^-1 (dpsi(tq, tu) + Phi_q,indep tqd_indep)
    #   dz      =  A^-1 (db - dA z),
    # against numpy to 1e-12 normwise (J and A well conditioned).
    n_q, n_indep, m = sizes
    rng = np.random.default_rng(300 + 10 * n_q + len(direction))
    p = Partition(rng, n_q, n_indep, m)
    na = n_q + m
    qd = np.r_[rng.standard_normal(n_indep), np.zeros(m)]
    assert lib.fm_dependent_velocities(ctypes.byref(p.struct), ptr(qd)) == FM_OK
    A = well_conditioned(rng, na)
    A_lu = A.copy()
    assert lib.fm_lu_factor(na, ptr(A_lu), ptr(p.ipiv_A, ctypes.c_int)) == FM_OK
    p.A[:] = A_lu.ravel()
    P, p_u = rng.standard_normal((m, n_q)), rng.standard_normal(m)
    G, G_u = rng.standard_normal((n_q, na, na)), rng.standard_normal((na, na))
    B, C, b_u = rng.standard_normal((na, n_q)), rng.standard_normal((na, n_q)), rng.standard_normal(na)
    seen = {}

    def dpsi(cfg, tq, tu, out):
        v = np.ctypeslib.as_array(tq, (n_q,)).copy()
        seen["tq"] = v
        r = P @ v + p_u * tu
        for i in range(m):
            out[i] = r[i]

    def dsys(cfg, tq, tu, tqd, dA, db):
        v = np.ctypeslib.as_array(tq, (n_q,)).copy()
        w = np.ctypeslib.as_array(tqd, (n_q,)).copy()
        seen["tqd"] = w
        assert np.all(np.ctypeslib.as_array(dA, (na * na,)) == 0.0)    # zeroed for the callee
        dA_m = np.tensordot(v, G, axes=1) + tu * G_u
        r = B @ v + C @ w + b_u * tu
        for k in range(na * na):
            dA[k] = dA_m.flat[k]
        for k in range(na):
            db[k] = r[k]

    tq, tqd, tu = np.zeros(n_q), np.zeros(n_q), 0.0
    if direction == "q_indep":
        tq[n_indep - 1] = 1.0
    elif direction == "qd_indep":
        tqd[n_indep - 1] = 1.0
    else:
        tu = 1.0
    tq_in, tqd_in = tq.copy(), tqd.copy()
    z = rng.standard_normal(na)
    dz = np.full(na, np.nan)
    work = np.full(m + na * na, np.nan)
    dpsi_c, dsys_c = DPSI_FN(dpsi), DSYS_FN(dsys)
    lib.fm_partition_tangent(ctypes.byref(p.struct), ptr(z), dpsi_c, dsys_c, None,
                             ptr(tq), ptr(tqd), tu, ptr(dz), ptr(work))

    Jd, Pi = p.dependent_block(), p.Phi_q[:, :n_indep]
    want_tq = np.r_[tq_in[:n_indep], -np.linalg.solve(Jd, Pi @ tq_in[:n_indep] + p.Phi_u * tu)] if m else tq_in
    want_tqd_dep = -np.linalg.solve(Jd, P @ want_tq + p_u * tu + Pi @ tqd_in[:n_indep]) if m else np.zeros(0)
    want_tqd = np.r_[tqd_in[:n_indep], want_tqd_dep]
    want_dz = np.linalg.solve(A, B @ want_tq + C @ want_tqd + b_u * tu - (np.tensordot(want_tq, G, axes=1) + tu * G_u) @ z)
    assert scaled_error(tq, want_tq, rtol=1e-12) < 1
    assert scaled_error(tqd, want_tqd, rtol=1e-12) < 1
    assert np.array_equal(seen["tq"], tq) and np.array_equal(seen["tqd"], tqd)   # completed before the calls
    assert scaled_error(dz, want_dz, rtol=1e-12) < 1


# --------------------------------------------------------------- failure reporting

REPORT_LINE = ("flexmech: constraint Newton did not converge (mechanism cannot assemble) "
               "at u=1.5708, gamma=0.05 (further failures are not reported)")


def test_report_failure_prints_one_line_however_often_it_is_called(cc, tmp_path):
    exe = tmp_path / "report_twice"
    compile_c(cc, (*LIB_SOURCES, HARNESS), exe, ("-DFM_HARNESS_MAIN",))
    proc = subprocess.run([str(exe)], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 0
    assert proc.stdout == ""
    assert proc.stderr.splitlines() == [REPORT_LINE]


def test_report_failure_prints_one_line_from_eight_threads(cc, tmp_path):
    # AUTO calls FUNC from OpenMP threads: 8 threads x 100 calls must still give one line.
    # A compile failure here fails the test (AUTO itself needs threads: it is built with OpenMP).
    exe = tmp_path / "report_threads"
    compile_c(cc, (*LIB_SOURCES, HARNESS), exe,
              ("-DFM_HARNESS_MAIN", "-DFM_HARNESS_THREADS", "-D_POSIX_C_SOURCE=200809L", "-pthread"))
    proc = subprocess.run([str(exe)], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 0
    assert proc.stderr.splitlines() == [REPORT_LINE]


# --------------------------------------------- what every generated model shares

# A model-like translation unit: AUTO's auto_f2c.h, then fm_support.h (in a generated model's
# order; WRAPPER keeps auto_f2c.h from referring to AUTO hooks this program lacks), calling
# the header's fail() as FUNC's three failure exits do.
FAIL_PROGRAM = r"""
#include <math.h>
#include <stdio.h>
#define WRAPPER   /* auto_f2c.h: no `user` table (this program has no AUTO hooks) */
#include "auto_f2c.h"
#include "fm_support.h"

int main(void)
{
    enum { NDIM = 4 };
    double q[2] = {0.05, -0.3}, f[NDIM], dfdu[NDIM * NDIM];
    for (int k = 0; k < NDIM * NDIM; ++k) dfdu[k] = 7.0;
    int rc0 = fail("step A failed", FM_SINGULAR, 1.5, q, f, NDIM, 0, dfdu);   /* no dfdu asked */
    for (int i = 0; i < NDIM; ++i) if (f[i] != FM_FAILED_RESIDUAL) return 10;
    for (int k = 0; k < NDIM * NDIM; ++k) if (dfdu[k] != 7.0) return 11;
    int rc1 = fail("step B failed", FM_NOT_FINITE, 2.0, q, f, NDIM, 1, dfdu);  /* dfdu asked */
    for (int k = 0; k < NDIM * NDIM; ++k) if (dfdu[k] != 0.0) return 12;
    if (rc0 != 1 || rc1 != 1) return 13;
    if (FM_FAILED_RESIDUAL != 1e20 || !isfinite(FM_FAILED_RESIDUAL)) return 14;
    if (fabs(FM_PI - 4.0 * atan(1.0)) > 1e-15 || FM_TWO_PI != 2.0 * FM_PI) return 15;
    return 0;
}
"""


def test_header_fail_answers_auto_with_a_huge_finite_residual_and_reports_once(cc, tmp_path, auto_install):
    # fail() fills AUTO's ndim right-hand sides with FM_FAILED_RESIDUAL, zeroes dfdu only
    # when AUTO asked for it, returns 1, and reports the first failure only.
    src = tmp_path / "fail_program.c"
    src.write_text(FAIL_PROGRAM)
    exe = tmp_path / "fail_program"
    proc = compile_c(cc, (*LIB_SOURCES, src), exe, (*WARNING_FLAGS[1:], f"-I{auto_install.include_dir}"))
    assert proc.stderr == "", proc.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0
    assert run.stderr.splitlines() == ["flexmech: step A failed FM_SINGULAR at crank angle u = 1.5, U(1) = 0.05 "
                                       "(further failures are not reported)"]


def test_header_is_warning_free_after_auto_f2c_h_even_where_fail_is_unused(cc, tmp_path, auto_install):
    # fail() is static inline: a translation unit that includes both headers but never
    # fails (or a library file, which never sees auto_f2c.h) gets no unused-function warning.
    src = tmp_path / "unused.c"
    src.write_text('#define WRAPPER\n#include "auto_f2c.h"\n#include "fm_support.h"\nint unused(void) { return FM_OK; }\n')
    proc = subprocess.run([cc, *WARNING_FLAGS, f"-I{CSRC}", f"-I{auto_install.include_dir}", "-c", str(src),
                           "-o", str(tmp_path / "unused.o")], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
