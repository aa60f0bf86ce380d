"""An independent evaluation of resonance curves: time integration (scipy DOP853) of the
same compiled FUNC that AUTO continues, using no AUTO output at all.

The drive is put on its circle (oscillator state = (sin u, cos u), u the crank angle), so
the independent coordinates and their speeds obey a 2 pi-periodic ODE in u.  A period-1
orbit is a fixed point of the stroboscopic map P(y) = y(2 pi), y = y(0); it is found by
Newton's method on P(y) - y, with the Jacobian of P (the monodromy matrix, whose
eigenvalues are the orbit's non-trivial Floquet multipliers) by central differences of
the flow, and its amplitude is max |gamma| over the turn from the integrator's dense
output (AUTO's is the maximum over the collocation mesh, NTST * NCOL + 1 = 161 points).

`sweep_up` is a slow run-up of the crank speed, as an experiment does it: each speed
starts from the previous speed's orbit; where Newton finds no stable orbit next to it
(past a fold, or where it lost stability), the state is integrated forward turn by turn
until it settles on an attractor (the jump), then polished by Newton.

Two integrators of the same equations, chosen per `TimeDomain` (`integrator=`):

* ``"scipy"`` (the default): scipy's DOP853 through a Python callback of FUNC; the
  monodromy by central differences of 2n + 1 flows integrated together;
* ``"c"``: the package's DOP853 in C (csrc/fm_integrate.c, `flexmech_auto.simulation`:
  scipy's coefficients and step-size control, checked against scipy step by step in
  tests/test_simulate_slider_crank.py) over whole turns, at the same tolerances; the
  monodromy column by column from the variational equations with FUNC's own dfdu (the
  state's steps do not depend on the tangent: it is not in the error norm).  The
  amplitude and the curvature at the maximum still come from scipy's dense output of the
  one orbit, computed only when asked for: the Newton iterations, the settling turns and
  the run-ups' steps (the bulk of the work) run in C: R1 = 0.08's run-up of Fig. 8 took
  10 s against 5.3 min with scipy (one after the other on the same loaded machine, load 5-8).
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.integrate import solve_ivp

from flexmech_auto.native import build_shared_library
from flexmech_auto.codegen.support import CSRC, CSRC_SOURCES
from flexmech_auto.continuation.model import prepare_model
from flexmech_auto.simulation import STATUS_NAMES, TurnIntegrator, integrator_library

TWO_PI = 2.0 * np.pi
RTOL, ATOL = 1e-11, 1e-13        # DOP853's default tolerances here (TimeDomain's rtol, atol)
FIXED_POINT_TOL = 1e-10          # Newton's stop: max|P(y) - y| below this
FD_STEP = 1e-6                   # central differences of the flow (as tests/floquet_check.py)
AMPLITUDE_SAMPLES = 20001        # dense-output samples of gamma over a turn (see Orbit)
JUMP_RESOLUTION = 1e-4           # how close sweep_up comes to a fold before it jumps
# A jump's transient can be chaotic: at the fold of Fig. 8's R1 = 0.08 curve near V = 0.754,
# of 40 starts 1e-9 apart (relative) 33 run into a configuration where the four-bar stops
# assembling, 6 land on the upper period-1 branch and 1 on no period-1 orbit (measured).
# `settle` starts again from y0 (1 + SETTLE_NUDGE k), k = 1, 2, ..., up to SETTLE_STARTS
# starts, instead of depending on which side of that divide the rounding puts the first.
SETTLE_NUDGE = 1e-9
SETTLE_STARTS = 64


@dataclass(frozen=True, eq=False)
class Orbit:
    """A period-1 orbit found by time integration.

    state: y at u = 0; amplitude: max |gamma| over the turn, from DOP853's 7th-order dense
    output sampled at 20001 points (spacing 2 pi / 20000: for a harmonic of order k <= 3
    and amplitude A the sampled maximum is short by at most A (3 pi / 20000)^2 / 2, about
    1e-7 A); multipliers: eigenvalues of the monodromy matrix.  With the C integrator the
    amplitude is computed when first asked for, from scipy's dense output of this orbit's
    turn (`dense`)."""

    V: float
    state: np.ndarray
    multipliers: np.ndarray
    known_amplitude: float | None = field(default=None, repr=False)
    time_domain: "TimeDomain | None" = field(default=None, repr=False)

    @property
    def stable(self) -> bool:
        return bool(np.all(np.abs(self.multipliers) < 1.0))

    @cached_property
    def dense(self):
        """(u, y(u)) over the turn at AMPLITUDE_SAMPLES points: scipy's DOP853 (the TimeDomain's rtol, atol)
        from `state`, its dense output sampled."""
        td = self.time_domain
        td.par[td.V_slot] = self.V
        sol = solve_ivp(lambda u, y: td.func(y, u), (0.0, TWO_PI), self.state, method="DOP853",
                        rtol=td.rtol, atol=td.atol, dense_output=True)
        u = np.linspace(0.0, TWO_PI, AMPLITUDE_SAMPLES)
        return u, sol.sol(u)

    @cached_property
    def amplitude(self) -> float:
        if self.known_amplitude is not None:
            return self.known_amplitude
        return float(np.max(np.abs(self.dense[1][self.time_domain.gamma])))


class _Func:
    """FUNC of the compiled user file through ctypes, with fixed buffers (the same binding
    as flexmech_auto.native.NativeFunc, minus its per-call allocations: the integrations
    here call it some 10^6 times)."""

    def __init__(self, library, ndim: int, par: np.ndarray):
        dbl = ctypes.POINTER(ctypes.c_double)
        func_t = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_int, dbl, ctypes.c_void_p, dbl, ctypes.c_int, dbl, dbl, dbl)

        class UserFunctionList(ctypes.Structure):
            _fields_ = [("func", func_t)]

        self._lib = ctypes.CDLL(str(library))
        self._func = UserFunctionList.in_dll(self._lib, "user").func
        self.ndim = ndim
        self.par = par
        self.u = np.zeros(ndim)
        self.f = np.zeros(ndim)
        self._dfdu = np.zeros(ndim * ndim)
        self._dfdp = np.zeros(ndim * len(par))
        self._args = [p.ctypes.data_as(dbl) for p in (self.u, self.par, self.f, self._dfdu, self._dfdp)]

    def __call__(self, y, angle) -> np.ndarray:
        """f of the independent part at state y and crank angle `angle`."""
        n = self.ndim - 2
        self.u[:n] = y
        self.u[n], self.u[n + 1] = np.sin(angle), np.cos(angle)
        pu, ppar, pf, pj, pp = self._args
        self._func(self.ndim, pu, None, ppar, 0, pf, pj, pp)
        return self.f[:n].copy()


class TimeDomain:
    """A model's FUNC integrated over crank turns at fixed parameter `values` and speed V."""

    def __init__(self, model_name: str, values: dict, auto_install, cache_dir, integrator: str = "scipy",
                 rtol: float = RTOL, atol: float = ATOL):
        if integrator not in ("scipy", "c"):
            raise ValueError(f"integrator {integrator!r}: 'scipy' or 'c'")
        model = prepare_model(model_name, auto_install)
        if integrator == "c":
            # one library: FUNC, csrc/ and the turn integrator (fm_integrate.c)
            lib = integrator_library(model, auto_install, cache_dir)
        else:
            lib = build_shared_library(model.source, cache_dir, install=auto_install,
                                       extra_sources=[CSRC / s for s in CSRC_SOURCES], include_dirs=[CSRC])
        layout = model.layout
        self.integrator = integrator
        self.rtol, self.atol = rtol, atol        # DOP853's tolerances, both integrators
        self.n = layout.ndim - 2                 # independent coordinates and their speeds
        self.par = np.zeros(layout.npar)
        for name, value in values.items():
            self.par[layout.parameter_slot(name)] = value
        self.V_slot = layout.parameter_slot("V")
        self.gamma = layout.state.index("gamma")
        self.func = _Func(lib, layout.ndim, self.par)
        self.turns = TurnIntegrator(lib, layout, rtol=rtol, atol=atol) if integrator == "c" else None

    def _c_turns(self, V, y0, turns: int, tangent=None, record: bool = False):
        """`turns` turns in C from y0 at speed V, the step size chosen afresh (as scipy does
        at every call): (end state, points or None, the tangent after the last turn times
        its growth, or None)."""
        self.par[self.V_slot] = V
        y = np.array(y0, dtype=float)
        v = None if tangent is None else np.array(tangent, dtype=float)
        status, points, growth = self.turns.turns(self.par, y, turns, tangent=v, h=np.zeros(1), record=record)
        if status != 0 or not np.all(np.isfinite(y)):
            raise RuntimeError(f"integration failed at V = {V}: {STATUS_NAMES.get(status, status)}")
        return y, points, None if v is None else v * np.exp(growth[-1])

    def _solve(self, V, y0, rhs, dense=False):
        self.par[self.V_slot] = V
        sol = solve_ivp(rhs, (0.0, TWO_PI), y0, method="DOP853", rtol=self.rtol, atol=self.atol, dense_output=dense)
        if sol.status != 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise RuntimeError(f"integration failed at V = {V}: {sol.message}")
        return sol

    def map(self, V: float, y0) -> np.ndarray:
        """The stroboscopic map P(y0) = y(2 pi)."""
        if self.integrator == "c":
            return self._c_turns(V, y0, 1)[0]
        return self._solve(V, np.asarray(y0, float), lambda u, y: self.func(y, u)).y[:, -1]

    def map_and_monodromy(self, V: float, y0, dense: bool = False):
        """P(y0), dP/dy and the solution (dense if asked; None with the C integrator).
        scipy: dP/dy by central differences of 2n perturbed flows, integrated together with
        y0's so that they share the steps.  C: column j from the variational equations
        with the tangent e_j (y0's steps are the same for every column)."""
        if self.integrator == "c":
            ends, columns = [], []
            for e in np.eye(self.n):
                end, _, column = self._c_turns(V, y0, 1, tangent=e)
                ends.append(end)
                columns.append(column)
            return ends[0], np.column_stack(columns), None
        n, h = self.n, FD_STEP
        starts = [y0] + [y0 + s * h * e for e in np.eye(n) for s in (1.0, -1.0)]

        def rhs(u, Y):
            return np.concatenate([self.func(Y[k * n:(k + 1) * n], u) for k in range(2 * n + 1)])

        sol = self._solve(V, np.concatenate(starts), rhs, dense)
        end = sol.y[:, -1].reshape(2 * n + 1, n)
        mono = np.column_stack([(end[1 + 2 * j] - end[2 + 2 * j]) / (2 * h) for j in range(n)])
        return end[0], mono, sol

    def newton(self, V: float, y0, max_iter: int = 12, max_step: float | None = None) -> Orbit | None:
        """The fixed point of P near y0 by Newton's method; None when Newton does not
        converge, or moves farther than `max_step` from y0 (it heads for another orbit)."""
        y0 = np.asarray(y0, float)
        y = y0.copy()
        for _ in range(max_iter):
            try:
                p, mono, sol = self.map_and_monodromy(V, y, dense=True)
            except RuntimeError:             # stepped to where the mechanism cannot assemble
                return None
            r = p - y
            if np.max(np.abs(r)) < FIXED_POINT_TOL:
                if sol is None:              # the C integrator: the amplitude when asked for
                    return Orbit(V, y, np.linalg.eigvals(mono), time_domain=self)
                g = sol.sol(np.linspace(0.0, TWO_PI, AMPLITUDE_SAMPLES))[self.gamma]
                return Orbit(V, y, np.linalg.eigvals(mono), float(np.max(np.abs(g))), self)
            try:
                y = y + np.linalg.solve(mono - np.eye(self.n), -r)
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(y)) or (max_step is not None and np.max(np.abs(y - y0)) > max_step):
                return None
        return None

    def settle(self, V: float, y0, max_turns: int = 4000, check_every: int = 10) -> Orbit:
        """The period-1 attractor that y0 runs into at speed V: integrate turn by turn and,
        every `check_every` turns once a turn moves the stroboscopic point by less than 2 %
        of its size, try Newton from there, accepting a stable orbit within 30 turns'
        motion of it.  A transient that runs into a configuration where the mechanism stops
        assembling, or reaches no period-1 orbit within `max_turns`, is started again from
        y0 (1 + SETTLE_NUDGE k), k = 1, 2, ... (SETTLE_STARTS starts in all; a raise if none
        settles)."""
        y0 = np.asarray(y0, float)
        for k in range(SETTLE_STARTS):
            try:
                return self._settle_once(V, y0 * (1.0 + SETTLE_NUDGE * k), max_turns, check_every)
            except RuntimeError as err:
                failure = err
        raise RuntimeError(f"{failure} (and from {SETTLE_STARTS - 1} nudged starts)")

    def _settle_once(self, V: float, y0, max_turns: int, check_every: int) -> Orbit:
        y = np.asarray(y0, float).copy()
        if self.integrator == "c":           # check_every turns a call: the same checks at the same turns
            for _ in range(check_every, max_turns + 1, check_every):
                _, points, _ = self._c_turns(V, y, check_every, record=True)
                step = np.max(np.abs(points[-1] - (points[-2] if check_every > 1 else y)))
                y = points[-1].copy()
                if step < 0.02 * np.max(np.abs(y)):
                    orbit = self.newton(V, y, max_step=max(30.0 * step, 1e-9))
                    if orbit is not None and orbit.stable:
                        return orbit
            raise RuntimeError(f"no period-1 steady state within {max_turns} turns at V = {V}")
        for turn in range(1, max_turns + 1):
            y_next = self.map(V, y)
            step = np.max(np.abs(y_next - y))
            y = y_next
            if turn % check_every == 0 and step < 0.02 * np.max(np.abs(y)):
                orbit = self.newton(V, y, max_step=max(30.0 * step, 1e-9))
                if orbit is not None and orbit.stable:
                    return orbit
        raise RuntimeError(f"no period-1 steady state within {max_turns} turns at V = {V}")

    def _next(self, orbit: Orbit, prev: Orbit | None, V: float) -> Orbit | None:
        """Newton at speed V from the secant prediction through `prev` and `orbit` (or from
        `orbit` alone); None unless it converges within 25 % of the state's size."""
        guess = orbit.state
        if prev is not None:
            guess = orbit.state + (orbit.state - prev.state) * (V - orbit.V) / (orbit.V - prev.V)
        return self.newton(V, guess, max_step=0.25 * max(np.max(np.abs(orbit.state)), 1e-6))

    def follow(self, orbit: Orbit, V: float, substep: float = 0.0025, min_step: float = 1e-7) -> Orbit | None:
        """The same branch's orbit at speed V (either side of orbit.V), by Newton in steps of
        at most `substep`, halved where Newton fails (a sharp superharmonic peak, such as
        the 1:4 one at V = 0.25, moves the orbit by 30 % within dV = 5e-4); None when the
        step falls below `min_step` (the branch ends: a fold)."""
        prev, h = None, substep
        while orbit.V != V:
            v = V if abs(V - orbit.V) <= h else orbit.V + np.sign(V - orbit.V) * h
            nxt = self._next(orbit, prev, v)
            if nxt is None:
                h /= 2
                if h < min_step:
                    return None
                continue
            prev, orbit, h = orbit, nxt, min(2 * h, substep)
        return orbit

    def _advance(self, orbit: Orbit, prev: Orbit | None, V: float) -> tuple[Orbit, Orbit | None]:
        """One step of `sweep_up` from `orbit` to speed V: (new orbit, its predecessor for
        the next secant, None after a jump)."""
        def kept(o):
            return o is not None and (o.stable or flip_only(o.multipliers))

        nxt = self._next(orbit, prev, V)
        if kept(nxt):
            return nxt, orbit
        # Past the end of this branch (a fold): approach it in halving steps to within
        # JUMP_RESOLUTION, as an infinitely slow run-up would, and let the state there
        # settle just past it; then go on to V.
        hi = V
        while hi - orbit.V > JUMP_RESOLUTION:
            mid = 0.5 * (orbit.V + hi)
            m = self._next(orbit, prev, mid)
            if kept(m):
                prev, orbit = orbit, m
            else:
                hi = mid
        landed = self.settle(hi, orbit.state)
        if hi == V:
            return landed, None
        nxt = self.follow(landed, V)
        if not kept(nxt):
            nxt = self.settle(V, landed.state)
        return nxt, None

    def sweep_up(self, speeds, substep: float = 0.01) -> list[Orbit]:
        """The period-1 response on a slow increase of the crank speed through `speeds`
        (ascending), in steps of at most `substep`.  At the first speed: the orbit Newton
        reaches from rest (y = 0: a small forced response, where rest settles).  Then each
        step continues the previous orbit by Newton from a secant prediction; the orbit it
        finds is kept if stable, and also if it lost stability through -1 only (a flip: the
        response period-doubles, and the period-1 orbit is followed, unstable, until it
        regains stability).  Where Newton finds no orbit (past a fold) or one unstable
        through +1 (the middle branch of a fold), the fold is approached to within
        JUMP_RESOLUTION and the state there left to settle just past it: the jump.
        (Where the jump lands depends on the state it starts from: on the four-bar of
        Fig. 8 at R1 = 0.08, a step from V = 0.75 straight to 0.76 lands on a period-5
        orbit, a start at the fold on the upper period-1 branch.)  Returns the orbit at
        each of `speeds`; a landing that is no period-1 orbit raises."""
        speeds = [float(v) for v in speeds]
        orbit = self.newton(speeds[0], np.zeros(self.n), max_step=1.0)
        if orbit is None or not orbit.stable:
            orbit = self.settle(speeds[0], np.zeros(self.n))
        out, prev = [orbit], None
        for target in speeds[1:]:
            n_steps = max(1, int(np.ceil((target - orbit.V) / substep - 1e-9)))
            for V in np.linspace(orbit.V, target, n_steps + 1)[1:]:
                orbit, prev = self._advance(orbit, prev, V)
            out.append(orbit)
        return out


def flip_only(multipliers) -> bool:
    """Every multiplier outside the unit circle is real and below -1 (a period doubling)."""
    z = np.asarray(multipliers)
    out = z[np.abs(z) >= 1.0]
    return out.size > 0 and bool(np.all((np.abs(out.imag) < 1e-9) & (out.real < -1.0)))


def curvature_at_maximum(td: TimeDomain, orbit: Orbit) -> float:
    """|gamma''| where |gamma| is largest on the orbit (gamma'' from FUNC at that state):
    what decides how far a maximum taken over sample points can fall short of the true one."""
    u, y = orbit.dense                                   # scipy's dense output of the turn
    td.par[td.V_slot] = orbit.V
    k = int(np.argmax(np.abs(y[td.gamma])))
    speed = td.n // 2 + td.gamma                      # state = (coordinates, their speeds)
    return float(abs(td.func(y[:, k], u[k])[speed]))
