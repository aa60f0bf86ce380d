"""The natural frequencies of a model's elastic coordinates, kept as plain text that a
warm call evaluates without SymPy: how fast each mode's pair of Floquet multipliers turns
along a sweep in V, and where its resonances V = r_k / n lie (issue 19).

With the rigid motion frozen (the dependent coordinates at their assembly guess at
``u = 0``, every speed zero) and the elastic coordinates ``q_e`` at zero, the linearized
equations of the elastic coordinates are ``M_ee q_e'' + K_ee q_e = 0`` in crank-angle time
``u`` (eq. 11 with the forcing's Jacobian ``K_ee = -d forcing_e / d q_e``).  Their
frequencies ``omega_k`` (per radian of crank) are the square roots of the eigenvalues of
``M_ee^-1 K_ee``.  Every stiffness is scaled by ``1 / V**2`` (energies over ``mbar L**3
omega**2``, `mechanisms.base`), so ``omega_k = r_k / V`` with ``r_k`` the mode's frequency
over the reference link's first one: the slider-crank's pinned-pinned rod ``r_k = k**2``,
the Fig. 8 four-bar's follower ``sqrt(S3 / (M R3**3))``.  Over one crank turn, mode k's
pair of multipliers is about ``exp(-pi mu1) exp(+-2 pi i r_k / V)``.

This is an estimate for bookkeeping, not a result: the axial load of the links (gas force,
inertia) and the rigid motion's centrifugal terms shift the frequencies by amounts of
order ``R1**2`` and ``F``; the multipliers themselves come from AUTO.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

__all__ = ["ModalFrequencies", "modal_frequencies"]

# The name of the crank-speed parameter every stiffness is scaled by (mechanisms.parts).
SPEED = "V"


@dataclass(frozen=True)
class ModalFrequencies:
    """``M_ee`` and ``K_ee`` of a model (module docstring) as Python expressions in its
    parameter names (``math`` functions), row by row."""

    mass: tuple[tuple[str, ...], ...]
    stiffness: tuple[tuple[str, ...], ...]

    def rates(self, values: Mapping[str, float]) -> tuple[float, ...]:
        """``r_k`` of every mode, ascending: mode k's frequency in crank-angle time times
        V (its resonances at ``V = r_k / n``), at the parameter values `values` (V
        itself set to 1).  Empty where the matrices cannot be evaluated there; a mode
        whose stiffness is not positive (a buckled link) is left out."""
        scope = {k: float(v) for k, v in values.items()}
        scope[SPEED] = 1.0
        try:
            m = np.array([[_evaluate(e, scope) for e in row] for row in self.mass])
            k = np.array([[_evaluate(e, scope) for e in row] for row in self.stiffness])
            w2 = np.linalg.eigvals(np.linalg.solve(m, k))
        except (ArithmeticError, ValueError, NameError, TypeError, np.linalg.LinAlgError):
            return ()
        w2 = np.real(w2[np.abs(np.imag(w2)) <= 1e-9 * np.maximum(np.abs(w2), 1.0)])
        return tuple(sorted(math.sqrt(x) for x in w2 if np.isfinite(x) and x > 0))


def _evaluate(expr: str, scope: dict) -> float:
    return float(eval(expr, {"__builtins__": {}, "math": math}, scope))  # noqa: S307 (our own printed text)


def modal_frequencies(eom) -> ModalFrequencies:
    """The `ModalFrequencies` of equations of motion `eom` (`flexmech_auto.eom`): the
    elastic block of the mass matrix and of the forcing's Jacobian, the rigid motion
    frozen at ``u = 0`` (module docstring), printed by `sympy.pycode`."""
    import sympy as sp  # the cold path only

    n = len(eom.independent)
    frozen = {**{q: 0 for q in eom.independent}, **{s: 0 for s in eom.speeds}, **eom.assembly_guess}
    names = {p.symbol: sp.Symbol(p.name) for p in eom.parameters}

    def text(expr) -> str:
        expr = sp.sympify(expr).xreplace(frozen).xreplace({eom.time: 0}).xreplace(names)
        return sp.pycode(expr, fully_qualified_modules=True)

    mass = tuple(tuple(text(eom.mass_matrix[i, j]) for j in range(n)) for i in range(n))
    stiffness = tuple(tuple(text(-sp.diff(eom.forcing[i], eom.independent[j])) for j in range(n))
                      for i in range(n))
    return ModalFrequencies(mass, stiffness)
