"""The generated C user files: byte-reproducible, warning-free, and their FUNC equal to an
independent numpy evaluation of the same equations (paper section 3 steps 1-3)."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize
import sympy as sp

from flexmech_auto.codegen.auto_c import layout_of
from flexmech_auto.catalog import CATALOG, catalog_entry
from flexmech_auto.generate import render_model_files
from flexmech_auto.eom import derive_eom
from flexmech_auto.native import NativeFunc, build_shared_library
from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_committed_auto_models_equal_a_fresh_generation(name):
    # `make check-generated` in test form: auto_models/NAME/ is exactly what the generator writes.
    fresh = render_model_files(name)
    committed = ROOT / "auto_models" / name
    assert sorted(p.name for p in committed.iterdir()) == sorted(fresh)
    for fname, text in fresh.items():
        assert (committed / fname).read_text() == text, f"auto_models/{name}/{fname} is stale: run `make models`"


def test_generation_is_deterministic_across_processes():
    # A fresh interpreter (another hash seed) renders the same bytes.
    code = "from flexmech_auto.generate import render_model_files as r; import sys; sys.stdout.write(r('slider_crank')['slider_crank.c'])"
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                           env={**os.environ, "PYTHONHASHSEED": seed}, check=True).stdout for seed in ("1", "2")]
    assert runs[0] == runs[1] == render_model_files("slider_crank")["slider_crank.c"]


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_generated_c_compiles_without_warnings(name, auto_install, tmp_path):
    src = ROOT / "auto_models" / name / f"{name}.c"
    proc = subprocess.run(["cc", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-Wall", "-Wextra", "-Wno-missing-field-initializers",
                           "-O2", "-c", str(src), f"-I{auto_install.include_dir}", f"-I{CSRC}", "-o", str(tmp_path / "m.o")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "warning" not in proc.stderr, proc.stderr


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_shared_helpers_come_from_fm_support_h(name):
    # FM_PI, FM_FAILED_RESIDUAL and fail() are hand-written once, in csrc/fm_support.h,
    # which every model includes; no generated model carries its own copy.
    text = (ROOT / "auto_models" / name / f"{name}.c").read_text()
    assert '#include "fm_support.h"' in text
    for definition in ("#define FM_PI", "#define FM_FAILED_RESIDUAL", "static int fail(", "snprintf("):
        assert definition not in text, definition
    assert text.count("return fail(") == 3          # steps 1a, 1b and 2
    header = (CSRC / "fm_support.h").read_text()
    for definition in ("#define FM_PI ", "#define FM_FAILED_RESIDUAL 1e20", "static inline int fail("):
        assert header.count(definition) == 1, definition


# The independent (modal) coordinates each catalog model carries in AUTO's state.
MODAL_COORDINATES = {"four_bar": "gamma", "four_bar_cw": "gamma", "four_bar_crossed": "gamma",
                     "four_bar_2flex": "gamma = eta", "slider_crank": "gamma", "slider_crank_2mode": "gamma1 = gamma2"}


def test_every_catalog_model_has_its_modal_coordinates_listed():
    assert sorted(MODAL_COORDINATES) == sorted(CATALOG)


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_newton_start_comment_names_the_models_own_modal_coordinates(name):
    # Step 1a starts from the rigid assembly: every independent coordinate of the model at
    # 0 (the follower's eta too, both modes of slider_crank_2mode), not just "gamma".
    text = (ROOT / "auto_models" / name / f"{name}.c").read_text()
    for k, coordinate in enumerate(MODAL_COORDINATES[name].split(" = ")):
        assert f"    U_{coordinate.upper()} = {k}," in text         # U(k+1) is that coordinate
    assert f"rigid mechanism's assembly ({MODAL_COORDINATES[name]} = 0) ---- */" in text


# Parameter ranges for random states, per parameter name (a four-bar's R1 stays a
# Grashof crank for R3, R4 in these ranges).
RANDOM_RANGES = {"R1": (0.01, 0.3), "V": (0.2, 1.5), "M": (0.5, 10), "mu1": (0, 0.2), "F": (-1, 1),
                 "R3": (0.6, 0.95), "R4": (0.85, 1.0), "S3": (0.5, 100)}


def _random_parameters(eom, rng):
    values = {p.name: rng.uniform(*RANDOM_RANGES[p.name]) for p in eom.parameters}
    if "R3" in values:   # keep the four-bar a crank-rocker: the crank the shortest link
        values["R1"] = min(values["R1"], 0.15)
    return values


def _compiled_func(name, layout, auto_install, tmp_path):
    """The committed auto_models/NAME/NAME.c's FUNC, compiled with csrc/ and loaded."""
    lib = build_shared_library(ROOT / "auto_models" / name / f"{name}.c", tmp_path, install=auto_install,
                               extra_sources=[CSRC / s for s in CSRC_SOURCES], include_dirs=[CSRC])
    return NativeFunc(lib, layout.ndim, layout.npar)


class PartitionedReference:
    """Paper section 3 in numpy, from the same symbolic equations: Newton (scipy) on Phi for
    the dependent coordinates, their velocities from Phi_q q' = -Phi_u, then eq. 14 by
    numpy.linalg.solve.  Shares nothing with the generated C but the sympy equations."""

    def __init__(self, eom):
        self.eom = eom
        q, qd = list(eom.coordinates), list(eom.speeds)
        params = [p.symbol for p in eom.parameters]
        args = [eom.time] + q + qd + params
        lam = lambda expr: sp.lambdify(args, expr, modules="numpy")
        self.phi = lam(sp.Matrix(eom.constraints))
        self.phi_q = lam(sp.Matrix(eom.constraint_jacobian))
        self.phi_u = lam(sp.Matrix(eom.constraint_time_derivative))
        self.mass = lam(sp.Matrix(eom.mass_matrix))
        self.forcing = lam(sp.Matrix(eom.forcing))
        self.g = lam(sp.Matrix(eom.gamma_rhs))
        self.n_i, self.n_d = len(eom.independent), len(eom.dependent)

    def accelerations(self, u, q_i, qd_i, params):
        n_i, n_d = self.n_i, self.n_d
        zeros = np.zeros(n_i + n_d)

        def args(q, qd):
            return [u, *q, *qd, *params]

        rigid = [sp.lambdify([self.eom.time] + [p.symbol for p in self.eom.parameters], self.eom.assembly_guess[d])
                 for d in self.eom.dependent]
        guess = np.array([g(u, *params) for g in rigid], float)   # the rigid assembly, as FUNC starts

        def residual(x):
            return np.asarray(self.phi(*args(np.r_[q_i, x], zeros)), float).ravel()
        x = scipy.optimize.fsolve(residual, guess, xtol=1e-13)
        q = np.r_[q_i, x]
        J = np.asarray(self.phi_q(*args(q, zeros)), float)
        rhs = -np.asarray(self.phi_u(*args(q, zeros)), float).ravel() - J[:, :n_i] @ qd_i
        qd = np.r_[qd_i, np.linalg.solve(J[:, n_i:], rhs)]
        M = np.asarray(self.mass(*args(q, qd)), float)
        A = np.block([[M, -J.T], [J, np.zeros((n_d, n_d))]])
        b = np.r_[np.asarray(self.forcing(*args(q, qd)), float).ravel(), np.asarray(self.g(*args(q, qd)), float).ravel()]
        return np.linalg.solve(A, b)[:n_i]


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_generated_func_equals_independent_numpy_partitioning(name, auto_install, tmp_path):
    # 50 random states and parameters in the physical range: gamma'' from the compiled
    # FUNC against PartitionedReference, to 1e-10 relative (absolute 1e-10 near zero).
    entry = catalog_entry(name)
    eom = derive_eom(entry.build(**entry.kwargs))
    layout = layout_of(eom)
    func = _compiled_func(name, layout, auto_install, tmp_path)
    ref = PartitionedReference(eom)
    rng = np.random.default_rng(7)
    n_i = len(eom.independent)
    for _ in range(50):
        params = _random_parameters(eom, rng)
        values = [params[p.name] for p in eom.parameters]
        crank = rng.uniform(-np.pi, np.pi)
        q_i, qd_i = rng.uniform(-0.2, 0.2, n_i), rng.uniform(-0.5, 0.5, n_i)
        par = np.zeros(layout.npar)
        for (pname, slot) in layout.parameters:
            par[slot] = params[pname]
        state = np.r_[q_i, qd_i, np.sin(crank), np.cos(crank)]
        f = func(state, par)
        np.testing.assert_allclose(f[:n_i], qd_i, rtol=0, atol=0)
        np.testing.assert_allclose(f[n_i:2 * n_i], ref.accelerations(crank, q_i, qd_i, values), rtol=1e-10, atol=1e-10)
        # on its circle the oscillator turns at unit speed: (xs, yc)' = (yc, -xs)
        np.testing.assert_allclose(f[2 * n_i:], [np.cos(crank), -np.sin(crank)], atol=1e-14)


def test_func_reports_a_mechanism_that_cannot_assemble(auto_install, tmp_path):
    # R1 > 1: at crank angle pi/2 the loop cannot close; FUNC answers with the huge
    # residual FM_FAILED_RESIDUAL (AUTO's Newton then fails and halves the step), never
    # with numbers that look like a solution, and never with NaN.
    layout = layout_of(derive_eom(catalog_entry("slider_crank").build(n_modes=1)))
    func = _compiled_func("slider_crank", layout, auto_install, tmp_path)
    par = np.zeros(layout.npar)
    par[layout.parameter_slot("R1")], par[layout.parameter_slot("V")], par[layout.parameter_slot("M")] = 1.5, 0.5, 2.0
    f = func(np.array([0.0, 0.0, 1.0, 0.0]), par)
    assert np.all(f == 1e20)


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_generated_analytic_dfdu_matches_central_differences(name, auto_install, tmp_path):
    # JAC=-1: FUNC's own dfdu (total derivatives through the partition) against central
    # differences of FUNC, h = 1e-6, at 20 random states off the oscillator's circle too;
    # the difference is truncation and rounding, < 1e-7 absolute on entries of order one
    # (scaled by the largest entry: a stiff follower, S3 up to 100, has entries ~ 40).
    entry = catalog_entry(name)
    eom = derive_eom(entry.build(**entry.kwargs))
    layout = layout_of(eom)
    func = _compiled_func(name, layout, auto_install, tmp_path)
    rng = np.random.default_rng(11)
    n_i = (layout.ndim - 2) // 2
    for _ in range(20):
        par = np.zeros(layout.npar)
        for pname, value in _random_parameters(eom, rng).items():
            par[layout.parameter_slot(pname)] = value
        crank, radius = rng.uniform(-np.pi, np.pi), rng.uniform(0.9, 1.1)
        state = np.r_[rng.uniform(-0.2, 0.2, n_i), rng.uniform(-0.5, 0.5, n_i), radius * np.sin(crank), radius * np.cos(crank)]
        f, dfdu = func.jacobian(state, par)
        np.testing.assert_array_equal(f, func(state, par))
        h = 1e-6
        numeric = np.column_stack([(func(state + h * e, par) - func(state - h * e, par)) / (2 * h) for e in np.eye(layout.ndim)])
        np.testing.assert_allclose(dfdu, numeric, rtol=0, atol=1e-7 * max(1.0, np.abs(numeric).max()))
