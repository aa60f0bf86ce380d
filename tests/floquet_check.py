"""Floquet multipliers of AUTO against a monodromy matrix from scipy time integration of
the same compiled FUNC (shared by the slider-crank and four-bar tests)."""
import numpy as np
from scipy.integrate import solve_ivp

from flexmech_auto.fortfiles import read_fort8, read_fort9
from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.native import NativeFunc, build_shared_library


def monodromy(func, par, state0, u0, n_indep):
    """Monodromy of the independent coordinates over one crank turn (oscillator on its
    circle), by central differences (h = 1e-6) of DOP853 solutions (rtol 1e-12)."""
    n = 2 * n_indep

    def rhs(u, y):
        return func(np.r_[y, np.sin(u), np.cos(u)], par)[:n]

    def flow(y0):
        return solve_ivp(rhs, (u0, u0 + 2 * np.pi), y0, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]

    h = 1e-6
    return np.column_stack([(flow(state0 + h * e) - flow(state0 - h * e)) / (2 * h) for e in np.eye(n)])


def check_multipliers(model_name, curve, auto_install, tmp_path, atol=1e-4):
    """On one stable and one unstable labelled orbit of `curve`'s first sweep run, AUTO's
    non-trivial multipliers equal the monodromy eigenvalues to `atol`; returns the count."""
    model = prepare_model(model_name, auto_install)
    lib = build_shared_library(model.source, tmp_path, install=auto_install,
                               extra_sources=[CSRC / s for s in CSRC_SOURCES], include_dirs=[CSRC])
    func = NativeFunc(lib, model.layout.ndim, model.layout.npar)
    n_indep = (model.layout.ndim - 2) // 2
    diag = {(d.branch, d.point): d.multipliers for d in read_fort9(curve.raw["d.sweep"])}
    checked = {True: 0, False: 0}
    for sol in read_fort8(curve.raw["s.sweep"]):
        mult = np.asarray(diag[(abs(sol.branch), abs(sol.point))])
        nontrivial = mult[(np.abs(mult - 1) > 1e-3) & (np.abs(mult) > 1e-3)]
        if len(nontrivial) != 2 * n_indep:
            continue
        stable = bool(np.all(np.abs(nontrivial) < 1))
        if checked[stable]:
            continue
        u0 = np.arctan2(sol.u[0, 2 * n_indep], sol.u[0, 2 * n_indep + 1])
        eig = np.linalg.eigvals(monodromy(func, np.asarray(sol.par, float), sol.u[0, :2 * n_indep].copy(), u0, n_indep))
        key = lambda z: (round(z.real, 3), round(z.imag, 3))
        np.testing.assert_allclose(sorted(eig, key=key), sorted(nontrivial, key=key), atol=atol)
        checked[stable] += 1
        if all(checked.values()):
            break
    assert all(checked.values()), f"found no stable and unstable labelled orbits to check: {checked}"
    return sum(checked.values())
