"""Newton shooting on the crank-turn (stroboscopic) map with scipy, and the Floquet
multipliers of the orbit it converges to: a referee for AUTO's collocation that shares
only the compiled FUNC (tests/floquet_sides.py's `Jacobian`) with it.

The reduced system (the independent coordinates and speeds, the forcing oscillator held
on its circle x_s = sin u, y_c = cos u) is periodic in the crank angle u: an orbit is a
fixed point y0 = P(y0) of the map over one turn, its multipliers the eigenvalues of the
monodromy matrix dP/dy0 (none trivial).  Used by tests/hidden_family.py (the referee of
tests/test_hidden_zones.py and bench/hidden_zones.py) and tests/test_four_bar_2flex_stiff.py
(the stiff follower's multipliers, the events scipy refutes, the torus of S3 = 1e3).
"""
from __future__ import annotations

import math

import numpy as np
from floquet_sides import Jacobian
from scipy.integrate import solve_ivp


def crank_turn(func, par, y0, u0: float, rtol: float = 1e-11):
    """One crank turn of the state and the variational equations from angle u0, DOP853 at
    `rtol`: (monodromy matrix, closure P(y0) - y0)."""
    n = len(y0)
    jacobian = Jacobian(func, np.asarray(par, float))

    def rhs(u, z):
        f, J = jacobian(z[:n], u)
        return np.concatenate((f[:n], (J[:n, :n] @ z[n:].reshape(n, n)).ravel()))

    sol = solve_ivp(rhs, (u0, u0 + 2 * np.pi), np.r_[np.asarray(y0, float), np.eye(n).ravel()], method="DOP853",
                    rtol=rtol, atol=rtol * 1e-2)
    if not sol.success:
        raise RuntimeError(f"solve_ivp: {sol.message}")
    z = sol.y[:, -1]
    return z[n:].reshape(n, n), z[:n] - np.asarray(y0, float)


def shoot(func, par, y0, u0: float, tol: float = 1e-10, iterations: int = 8, rtol: float = 1e-11):
    """Newton on the crank-turn map from y0: (the orbit's state at u0, its monodromy
    matrix, the closure residual max |P(y) - y|)."""
    y = np.array(y0, float)
    for _ in range(iterations):
        M, r = crank_turn(func, par, y, u0, rtol)
        if np.max(np.abs(r)) < tol:
            return y, M, float(np.max(np.abs(r)))
        y = y - np.linalg.solve(M - np.eye(len(y)), r)
    M, r = crank_turn(func, par, y, u0, rtol)
    return y, M, float(np.max(np.abs(r)))


def start_of(solution, n: int):
    """(PAR, state at the first mesh point, its crank angle) of an AUTO solution of a model
    with n reduced states (the oscillator's x_s, y_c follow them)."""
    u = solution.u[0]
    return np.array(solution.par, float), u[:n].copy(), float(math.atan2(u[n], u[n + 1]))


def n_beyond_minus_one(multipliers) -> int:
    """Real multipliers < -1 among a monodromy matrix's eigenvalues (numpy returns a real
    eigenvalue of a real matrix with imaginary part 0)."""
    mu = np.asarray(multipliers, complex)
    return int(np.sum((np.abs(mu.imag) <= 1e-12) & (mu.real < -1)))
