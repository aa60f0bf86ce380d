"""Issue 12: the generated FUNC's modal accelerations against an independent derivation.

The package derives its equations from energies it writes itself (`mechanisms`, with the
helpers of `mechanisms.base`) and Lagrange's equations it forms itself (`eom`).  Here each
mechanism is derived again from its physical description alone, on a different path:

* kinematics with `sympy.physics.mechanics`: an inertial frame N, the floating frame of
  each flexible link (``orientnew`` about N.z by its angle), the crank pin and pivots as
  Points, the position of a point of a flexible link at distance x along its chord,
  ``crank pin + (x - u_s(x)) e1 + v(x) e2`` (u_s only for exact kinematics), and its
  velocity by differentiating that position vector in N (``Vector.dt(N)``);
* kinetic energy as ``1/2 int rho |r'|**2 dx`` over the span with `sympy.integrate`; the
  slider as a `Particle`; a rigid follower as a uniform rod integrated over its length;
* strain energy ``EI/2 int v_XX**2 dX`` in the scaled variables;
* loop closure from the vector loop, its N.x and N.y components;
* the gas force on the slider through LagrangesMethod's ``forcelist``; the modal damping as
  generalized forces ``-dD/dq'`` of a Rayleigh dissipation function
  ``D = mu1/2 int rho (dv/du|_frame)**2 dx`` (a damping force per unit length
  proportional to the link's mass and its deflection rate), added to the forcing;
* `LagrangesMethod(L, q, hol_coneqs=...)`, its ``mass_matrix_full`` / ``forcing_full``
  solved numerically for (q', q'', multipliers).

At a numeric state the dependent coordinates come from scipy's ``fsolve`` on the loop
from the rigid linkage's assembly (computed here by triangle geometry), the dependent
speeds from the time-differentiated loop.  The compiled FUNC of the package's own C
(`derive_eom` + `render_c`, called through `NativeFunc`) must give the same modal
accelerations to 1e-9 (relative and absolute).

Scaled variables (as the package documents them): lengths over the reference flexible
link's length L, time the crank angle u, energies over mbar L**3 omega**2,
EI / (mbar L**4 omega**2) = 1 / (pi**4 V**2).

Models: slider_crank with 1, 2, 3 modes and exact kinematics (1, 2 modes); four_bar
(ccw/cw crank, open/crossed branch, 2 modes, exact kinematics); four_bar_2flex (1, 2 modes,
exact kinematics).  Twelve seeded random states each: R1 in (0.01, 0.3) for the
slider-crank, F in (-2, 2); Grashof crank-rockers (R1, R3, R4) from GEOMETRIES; V in
(0.2, 1.5), M in (0.5, 10), mu1 in (0, 0.2), S3 in (1, 100); u in (-pi, pi); modal
amplitudes in (-0.05, 0.05), modal speeds in (-0.5, 0.5).  One more test checks that the
comparison can tell the exact kinematics from the simplified one.  Run with ``-s`` to
see the worst differences (about 1e-15 relative when written).
"""

from __future__ import annotations

import functools
import time as _time
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize
import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, Particle, Point, ReferenceFrame, dynamicsymbols

# every test compiles the package's C against AUTO's auto_f2c.h
pytestmark = pytest.mark.auto

ROOT = Path(__file__).resolve().parents[1]
CSRC = ROOT / "csrc"

TOL = 1e-9
t = dynamicsymbols._t                      # the crank angle u is the (scaled) time
x = sp.Symbol("x", real=True)              # position along a link's chord, over L
s = sp.Symbol("s", real=True)              # integration variable of the foreshortening
U_PLAIN = sp.Symbol("u_crank")             # t in the lambdified expressions

# Grashof crank-rockers (R1, R3, R4): Fig. 8 and Fig. 10 of the paper, and one more.
GEOMETRIES = [(0.04, 0.7, 0.9), (0.08, 0.7, 0.9), (0.06, 0.5, 0.90714), (0.1, 0.9, 1.0)]

# ---------------------------------------------------------------------------------------
# The reference derivation
# ---------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def _exponential_integral(term, variable, lower, upper):
    return sp.integrate(term, (variable, lower, upper))


@functools.lru_cache(maxsize=None)
def _shape_integral(shape, variable, lower, upper):
    """int_lower^upper shape d(variable) for a product of powers of the variable and of sin
    and cos of multiples of it: written with exp(i c x) (no trigonometric identities
    needed), each x**p exp(i c x) integrated once by sympy.integrate, then back to real
    sin/cos (the imaginary parts cancel exactly; an upper limit x is real)."""
    total = sp.S.Zero
    for term in sp.Add.make_args(sp.expand(shape.rewrite(sp.exp))):
        coeff, atom = term.as_independent(variable, as_Add=False)
        total += coeff * _exponential_integral(atom, variable, lower, upper)
    total = sp.expand(sp.expand_complex(sp.expand(total)))
    assert not total.has(sp.I, sp.Piecewise, sp.Integral, sp.exp, sp.re, sp.im), (shape, total)
    return total


def span_integral(expr, lower, upper, variable=x):
    """int_lower^upper expr d(variable) with sympy.integrate, term by term after expansion
    (the coordinates, speeds and parameters are constants along the span)."""
    by_shape: dict = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, shape = term.as_independent(variable, as_Add=False)
        by_shape[shape] = by_shape.get(shape, sp.S.Zero) + coeff
    return sp.Add(*[coeff * _shape_integral(shape, variable, lower, upper)
                    for shape, coeff in by_shape.items()])


def flexible_link(frame_parent, origin, angle, length, amplitudes, exact=False, name="B"):
    """A pinned-pinned flexible link of chord `length` (unstrained) from the Point `origin`,
    its floating frame at `angle` from frame_parent.x.

    Returns (frame, deflection v(x), position vector of the point at x from `origin`,
    chord |origin -> far pin| with foreshortening)."""
    frame = frame_parent.orientnew(name, "Axis", (angle, frame_parent.z))
    v = sum((a * sp.sin(k * sp.pi * x / length) for k, a in enumerate(amplitudes, 1)), sp.S.Zero)
    slope = v.diff(x)
    if exact:   # axial shortening u_s(x) = int_0^x v_x**2 / 2 of the point at x
        shortening = span_integral((slope**2 / 2).subs(x, s), 0, x, variable=s)
    else:       # the paper's simplification: kept only in the loop closure
        shortening = sp.S.Zero
    position = (x - shortening) * frame.x + v * frame.y
    chord = length - span_integral(slope**2 / 2, 0, length)
    assert v.subs(x, length) == 0 and v.subs(x, 0) == 0
    return frame, v, position, chord


def kinetic_energy_of_span(N, O, origin_point, position, density, length):
    """1/2 int_0^length density |d/du (r_origin + position)|**2 dx, r's derivative taken in N."""
    r = origin_point.pos_from(O) + position
    velocity = r.dt(N)
    return span_integral(density * velocity.dot(velocity) / 2, 0, length)


def strain_energy(v, length, stiffness_ratio, V):
    """EI'/2 int v_XX**2 dX over mbar L**3 omega**2, EI' = stiffness_ratio EI:
    stiffness_ratio / (2 pi**4 V**2) int_0^length v_xx**2 dx."""
    return stiffness_ratio * span_integral(v.diff(x, 2)**2, 0, length) / (2 * sp.pi**4 * V**2)


def dissipation(v, length, density, mu1):
    """Rayleigh function of a damping force -mu1 density dv/du per unit length (relative
    to the floating frame): D = mu1/2 int density (dv/du)**2 dx."""
    return mu1 * span_integral(density * v.diff(t)**2, 0, length) / 2


class Reference:
    """LagrangesMethod's equations of one mechanism, evaluated numerically.

    names : the package's names of the independent coordinates (in `independent` order);
    rigid_guess(angle, pvals) -> start of fsolve for the dependent coordinates.
    """

    def __init__(self, label, L, independent, dependent, holonomic, D, parameters, names,
                 rigid_guess, forcelist=None, frame=None):
        self.label = label
        self.names = tuple(names)
        self.parameters = tuple(parameters)
        self.rigid_guess = rigid_guess
        q = list(independent) + list(dependent)
        self.n, self.n_ind, self.m = len(q), len(independent), len(dependent)
        qd = [c.diff(t) for c in q]
        lm = LagrangesMethod(L, q, hol_coneqs=holonomic, forcelist=forcelist, frame=frame)
        lm.form_lagranges_equations()
        full_mass = lm.mass_matrix_full
        full_forcing = lm.forcing_full.copy()
        for i, speed in enumerate(qd):                      # the damping's -dD/dq'
            full_forcing[self.n + i] += -sp.diff(D, speed)

        # q(u), q'(u), q''(u), u -> plain symbols, then numpy functions
        qs = sp.symbols(f"q0:{self.n}")
        qds = sp.symbols(f"qd0:{self.n}")
        plain = {}
        for c, cd, a, ad in zip(q, qd, qs, qds):
            plain[c.diff(t, 2)] = sp.Symbol("unused_acceleration")
            plain[cd] = ad
            plain[c] = a
        plain[t] = U_PLAIN

        def numeric(expr):
            expr = sp.Matrix(expr).xreplace(plain)
            assert not expr.atoms(sp.Derivative, sp.core.function.AppliedUndef), expr
            assert "unused_acceleration" not in {str(z) for z in expr.free_symbols}
            return sp.lambdify([U_PLAIN, *qs, *qds, *parameters], expr, modules="numpy", cse=True)

        phi = sp.Matrix(holonomic)
        dep_syms = sp.Matrix(qs[self.n_ind:])
        phi_plain = phi.xreplace(plain)
        self._phi = numeric(phi)
        self._phi_dep = numeric(phi_plain.jacobian(dep_syms))
        coneqs = lm.coneqs.xreplace(plain)                  # d Phi / du, linear in q'
        self._coneqs = numeric(coneqs)
        self._coneqs_dep = numeric(coneqs.jacobian(sp.Matrix(qds[self.n_ind:])))
        self._mass = numeric(full_mass)
        self._forcing = numeric(full_forcing)
        self.derivation_seconds = float("nan")

    def accelerations(self, angle, q_ind, qd_ind, pvals):
        """The independent coordinates' second derivatives at (u, q_ind, q_ind')."""
        par = [pvals[str(p)] for p in self.parameters]
        zeros = np.zeros(self.m)

        def args(q_dep, qd_dep=zeros):
            return [angle, *q_ind, *q_dep, *qd_ind, *qd_dep, *par]

        guess = np.asarray(self.rigid_guess(angle, pvals), float)
        residual = lambda z: np.ravel(self._phi(*args(z))).astype(float)
        jacobian = lambda z: np.array(self._phi_dep(*args(z)), float)
        q_dep, info, ier, msg = scipy.optimize.fsolve(residual, guess, fprime=jacobian,
                                                      xtol=1e-12, full_output=True)
        assert ier == 1, msg
        for _ in range(2):                                  # polish to rounding level
            q_dep = q_dep - np.linalg.solve(jacobian(q_dep), residual(q_dep))
        assert np.max(np.abs(residual(q_dep))) < 1e-14
        assert np.max(np.abs(q_dep - guess)) < 0.25         # the rigid assembly's branch
        # Phi' = J_dep qd_dep + (rest) = 0, linear in the dependent speeds
        rest = np.ravel(self._coneqs(*args(q_dep))).astype(float)
        J = np.array(self._coneqs_dep(*args(q_dep)), float)
        qd_dep = np.linalg.solve(J, -rest)
        assert np.max(np.abs(self._coneqs(*args(q_dep, qd_dep)))) < 1e-12
        A = np.array(self._mass(*args(q_dep, qd_dep)), float)
        b = np.ravel(self._forcing(*args(q_dep, qd_dep))).astype(float)
        y = np.linalg.solve(A, b)                            # (q', q'', multipliers)
        assert np.allclose(y[: self.n], np.r_[qd_ind, qd_dep], rtol=1e-12, atol=1e-12)
        return y[self.n: self.n + self.n_ind]


def modal_names(prefix, n_modes):
    return [prefix] if n_modes == 1 else [f"{prefix}{k}" for k in range(1, n_modes + 1)]


# -- slider-crank ---------------------------------------------------------------------

def slider_crank_reference(n_modes, exact=False):
    """Crank pin A = R1 (cos u, sin u); rod frame e1 at phi (A towards B); slider pin B on
    N.x at X = 1 + R1 - S with mass M; gas force -F N.x on the slider (F > 0 compresses)."""
    R1, V, M, mu1, F = sp.symbols("R1 V M mu1 F", real=True)
    gammas = dynamicsymbols(" ".join(f"gam{k}" for k in range(1, n_modes + 1)), seq=True)
    phi, S = dynamicsymbols("phi S")
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)
    A = O.locatenew("A", R1 * sp.cos(t) * N.x + R1 * sp.sin(t) * N.y)
    E, v, rod_point, chord = flexible_link(N, A, phi, 1, gammas, exact=exact)
    B = O.locatenew("B", (1 + R1 - S) * N.x)
    B.set_vel(N, B.pos_from(O).dt(N))
    slider = Particle("slider", B, M)
    T = kinetic_energy_of_span(N, O, A, rod_point, 1, 1) + slider.kinetic_energy(N)
    U = strain_energy(v, 1, 1, V)
    loop = A.pos_from(O) + chord * E.x - B.pos_from(O)
    holonomic = [loop.dot(N.x), loop.dot(N.y)]

    def rigid_guess(angle, p):
        ph = -np.arcsin(p["R1"] * np.sin(angle))
        return [ph, 1 + p["R1"] - p["R1"] * np.cos(angle) - np.cos(ph)]

    return Reference(f"slider_crank n_modes={n_modes}{' exact' if exact else ''}", T - U,
                     gammas, [phi, S], holonomic, dissipation(v, 1, 1, mu1), (R1, V, M, mu1, F),
                     modal_names("gamma", n_modes), rigid_guess, forcelist=[(B, -F * N.x)], frame=N)


# -- four-bars ----------------------------------------------------------------------------

def rigid_four_bar_assembly(angle, r1, r3, r4, direction, above):
    """Rigid four-bar by circle intersection: B at distance 1 from the crank pin
    A = r1 (cos(d u), sin(d u)) and r3 from O4 = (r4, 0), above or below the ground line.
    Returns (phi2, phi3) = angles of B - A and B - O4."""
    A = r1 * np.array([np.cos(direction * angle), np.sin(direction * angle)])
    D = np.array([r4, 0.0]) - A
    dist = np.hypot(*D)
    along = (1 + dist**2 - r3**2) / (2 * dist)
    half = np.sqrt(1 - along**2)
    unit = D / dist
    normal = np.array([-unit[1], unit[0]])
    for sign in (1, -1):
        B = A + along * unit + sign * half * normal
        if (B[1] > 0) == above:
            return [np.arctan2(*(B - A)[::-1]), np.arctan2(B[1], B[0] - r4)]
    raise AssertionError("no assembly on the asked side")


def four_bar_reference(n_modes=1, direction=1, branch="open", exact=False):
    """Coupler: flexible, length 1, from the crank pin A = R1 (cos(d u), sin(d u)), frame at
    phi2.  Follower: uniform rigid rod O4 -> B, O4 = (R4, 0), length R3, mass M, at phi3."""
    R1, V, M, mu1, R3, R4 = sp.symbols("R1 V M mu1 R3 R4", positive=True)
    gammas = dynamicsymbols(" ".join(f"gam{k}" for k in range(1, n_modes + 1)), seq=True)
    phi2, phi3 = dynamicsymbols("phi2 phi3")
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)
    A = O.locatenew("A", R1 * sp.cos(direction * t) * N.x + R1 * sp.sin(direction * t) * N.y)
    E2, v, coupler_point, chord = flexible_link(N, A, phi2, 1, gammas, exact=exact, name="E2")
    O4 = O.locatenew("O4", R4 * N.x)
    E3 = N.orientnew("E3", "Axis", (phi3, N.z))
    T = (kinetic_energy_of_span(N, O, A, coupler_point, 1, 1)
         + kinetic_energy_of_span(N, O, O4, x * E3.x, M / R3, R3))
    U = strain_energy(v, 1, 1, V)
    loop = A.pos_from(O) + chord * E2.x - (O4.pos_from(O) + R3 * E3.x)
    holonomic = [loop.dot(N.x), loop.dot(N.y)]
    above = branch == "open"

    def rigid_guess(angle, p):
        return rigid_four_bar_assembly(angle, p["R1"], p["R3"], p["R4"], direction, above)

    return Reference(f"four_bar n_modes={n_modes} direction={direction} branch={branch}"
                     f"{' exact' if exact else ''}", T - U, gammas,
                     [phi2, phi3], holonomic, dissipation(v, 1, 1, mu1), (R1, V, M, mu1, R3, R4),
                     modal_names("gamma", n_modes), rigid_guess)


def four_bar_2flex_reference(n_modes=1, exact=False):
    """As `four_bar_reference`, but the follower O4 -> B is flexible: chord R3, modes
    eta_k sin(k pi x / R3), mass per length M / R3, stiffness S3 EI, its point
    O4 + R(phi3) (x, v3(x)); loop A + l2 e1(phi2) = O4 + l3 e1(phi3)."""
    R1, V, M, mu1, R3, R4, S3 = sp.symbols("R1 V M mu1 R3 R4 S3", positive=True)
    gammas = dynamicsymbols(" ".join(f"gam{k}" for k in range(1, n_modes + 1)), seq=True)
    etas = dynamicsymbols(" ".join(f"eta{k}" for k in range(1, n_modes + 1)), seq=True)
    phi2, phi3 = dynamicsymbols("phi2 phi3")
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)
    A = O.locatenew("A", R1 * sp.cos(t) * N.x + R1 * sp.sin(t) * N.y)
    O4 = O.locatenew("O4", R4 * N.x)
    E2, v2, coupler_point, chord2 = flexible_link(N, A, phi2, 1, gammas, exact=exact, name="E2")
    E3, v3, follower_point, chord3 = flexible_link(N, O4, phi3, R3, etas, exact=exact, name="E3")
    T = (kinetic_energy_of_span(N, O, A, coupler_point, 1, 1)
         + kinetic_energy_of_span(N, O, O4, follower_point, M / R3, R3))
    U = strain_energy(v2, 1, 1, V) + strain_energy(v3, R3, S3, V)
    D = dissipation(v2, 1, 1, mu1) + dissipation(v3, R3, M / R3, mu1)
    loop = A.pos_from(O) + chord2 * E2.x - (O4.pos_from(O) + chord3 * E3.x)
    holonomic = [loop.dot(N.x), loop.dot(N.y)]

    def rigid_guess(angle, p):
        return rigid_four_bar_assembly(angle, p["R1"], p["R3"], p["R4"], 1, True)

    return Reference(f"four_bar_2flex n_modes={n_modes}{' exact' if exact else ''}", T - U, list(gammas) + list(etas),
                     [phi2, phi3], holonomic, D, (R1, V, M, mu1, R3, R4, S3),
                     modal_names("gamma", n_modes) + modal_names("eta", n_modes), rigid_guess)


# ---------------------------------------------------------------------------------------
# The package's compiled FUNC
# ---------------------------------------------------------------------------------------

class CompiledFunc:
    """The package's generated C for `mech`, compiled and called through NativeFunc."""

    def __init__(self, mech, install, work: Path):
        from flexmech_auto.codegen.auto_c import ModelSpec, layout_of, render_c
        from flexmech_auto.eom import derive_eom
        from flexmech_auto.native import NativeFunc, build_shared_library
        from flexmech_auto.codegen.support import CSRC_SOURCES

        eom = derive_eom(mech)
        spec = ModelSpec(name=mech.name, origin=mech.origin, start={}, start_note="",
                         description=mech.description)
        work.mkdir(parents=True, exist_ok=True)
        src = work / f"{mech.name}.c"
        src.write_text(render_c(eom, spec))
        lib = build_shared_library(src, work, install=install,
                                   extra_sources=[CSRC / n for n in CSRC_SOURCES], include_dirs=[CSRC])
        self.layout = layout_of(eom)
        self.func = NativeFunc(lib, self.layout.ndim, self.layout.npar)
        self.state_slot = {n: i for i, n in enumerate(self.layout.state)}

    def __call__(self, angle, names, q_ind, qd_ind, pvals):
        """(speeds, accelerations) FUNC returns for the named independent coordinates."""
        y = np.zeros(self.layout.ndim)
        for name, value, speed in zip(names, q_ind, qd_ind):
            y[self.state_slot[name]] = value
            y[self.state_slot[name + "_d"]] = speed
        y[self.state_slot["xs"]], y[self.state_slot["yc"]] = np.sin(angle), np.cos(angle)
        par = np.zeros(self.layout.npar)
        for name, slot in self.layout.parameters:
            par[slot] = pvals[name]
        f = self.func(y, par)
        return (np.array([f[self.state_slot[n]] for n in names]),
                np.array([f[self.state_slot[n + "_d"]] for n in names]))


# ---------------------------------------------------------------------------------------
# Random states and the comparison
# ---------------------------------------------------------------------------------------

def random_states(seed, n_states, n_ind, draw_parameters):
    rng = np.random.default_rng(seed)
    for _ in range(n_states):
        pvals = draw_parameters(rng)
        yield (rng.uniform(-np.pi, np.pi), rng.uniform(-0.05, 0.05, n_ind),
               rng.uniform(-0.5, 0.5, n_ind), pvals)


def slider_crank_parameters(rng):
    return {"R1": rng.uniform(0.01, 0.3), "V": rng.uniform(0.2, 1.5), "M": rng.uniform(0.5, 10),
            "mu1": rng.uniform(0, 0.2), "F": rng.uniform(-2, 2)}


def four_bar_parameters(rng, stiffness=False):
    r1, r3, r4 = GEOMETRIES[rng.integers(len(GEOMETRIES))]
    p = {"R1": r1, "R3": r3, "R4": r4, "V": rng.uniform(0.2, 1.5), "M": rng.uniform(0.5, 10),
         "mu1": rng.uniform(0, 0.2)}
    if stiffness:
        p["S3"] = rng.uniform(1, 100)
    return p


def compare(func, ref, states):
    """FUNC's speeds must be the state's, its accelerations the reference's to TOL."""
    worst_abs = worst_rel = 0.0
    count = 0
    for angle, q_ind, qd_ind, pvals in states:
        speeds, acc = func(angle, ref.names, q_ind, qd_ind, pvals)
        expected = ref.accelerations(angle, q_ind, qd_ind, pvals)
        np.testing.assert_array_equal(speeds, qd_ind)
        np.testing.assert_allclose(acc, expected, rtol=TOL, atol=TOL,
                                   err_msg=f"{ref.label} at u={angle}, q={q_ind}, q'={qd_ind}, {pvals}")
        diff = np.abs(acc - expected)
        worst_abs = max(worst_abs, float(diff.max()))
        worst_rel = max(worst_rel, float((diff / np.maximum(np.abs(expected), 1e-300)).max()))
        count += 1
    assert count > 0
    print(f"\n{ref.label}: {count} states, worst |FUNC - reference| = {worst_abs:.2e}, "
          f"relative {worst_rel:.2e} (reference derived in {ref.derivation_seconds:.1f} s)")


# ---------------------------------------------------------------------------------------
# Fixtures: each reference derived and each C file compiled once per module
# ---------------------------------------------------------------------------------------

BUILDERS = {"slider_crank": slider_crank_reference, "four_bar": four_bar_reference,
            "four_bar_2flex": four_bar_2flex_reference}


@functools.lru_cache(maxsize=None)
def reference(kind, **options) -> Reference:
    """The reference model, derived once per module (energies, LagrangesMethod, lambdify)."""
    t0 = _time.perf_counter()
    ref = BUILDERS[kind](**options)
    ref.derivation_seconds = _time.perf_counter() - t0
    return ref


@pytest.fixture(scope="module")
def compiled(auto_install, tmp_path_factory):
    """compiled(mech) -> CompiledFunc, one build per model name."""
    work = tmp_path_factory.mktemp("derivation_independent")
    built: dict[str, CompiledFunc] = {}

    def get(mech):
        if mech.name not in built:
            built[mech.name] = CompiledFunc(mech, auto_install, work / mech.name)
        return built[mech.name]

    return get


def four_bar_2flex_mechanism(n_modes, kinematics):
    """The package's two-flexible-link four-bar; a failure (not a skip) while it is missing."""
    try:
        from flexmech_auto.mechanisms import four_bar_2flex
    except ImportError as err:
        pytest.fail(f"flexmech_auto.mechanisms.four_bar_2flex is not available yet: {err}")
    if kinematics == "simplified":
        return four_bar_2flex(n_modes=n_modes)
    return four_bar_2flex(n_modes=n_modes, kinematics=kinematics)


# ---------------------------------------------------------------------------------------
# Slider-crank
# ---------------------------------------------------------------------------------------

def check_slider_crank(compiled, n_modes, kinematics, seed, n_states=12):
    from flexmech_auto.mechanisms import slider_crank

    func = compiled(slider_crank(n_modes=n_modes, kinematics=kinematics))
    ref = reference("slider_crank", n_modes=n_modes, exact=kinematics == "exact")
    compare(func, ref, random_states(seed, n_states, n_modes, slider_crank_parameters))


def test_slider_crank_one_mode_func_equals_lagranges_method_derivation(compiled):
    check_slider_crank(compiled, 1, "simplified", seed=1201)


def test_slider_crank_two_modes_func_equals_lagranges_method_derivation(compiled):
    check_slider_crank(compiled, 2, "simplified", seed=1202)


def test_slider_crank_three_modes_func_equals_lagranges_method_derivation(compiled):
    check_slider_crank(compiled, 3, "simplified", seed=1203)


def test_slider_crank_exact_kinematics_func_equals_lagranges_method_derivation(compiled):
    # the rod point at (x - u_s(x)) e1 + v e2, u_s(x) = int_0^x v_x**2 / 2
    check_slider_crank(compiled, 1, "exact", seed=1204)


def test_slider_crank_exact_kinematics_two_modes_func_equals_lagranges_method_derivation(compiled):
    check_slider_crank(compiled, 2, "exact", seed=1206)


def test_slider_crank_exact_and_simplified_kinematics_differ_beyond_the_tolerance(compiled):
    # The comparison tells the two kinematics apart: the simplified FUNC is NOT the exact
    # derivation (the foreshortening velocity changes gamma'' far above 1e-9).
    from flexmech_auto.mechanisms import slider_crank

    func = compiled(slider_crank(n_modes=1))
    exact = reference("slider_crank", n_modes=1, exact=True)
    for angle, q_ind, qd_ind, pvals in random_states(1205, 6, 1, slider_crank_parameters):
        _, acc = func(angle, exact.names, q_ind, qd_ind, pvals)
        gap = abs(acc[0] - exact.accelerations(angle, q_ind, qd_ind, pvals)[0])
        assert gap > 1e3 * TOL * max(1.0, abs(acc[0])), (angle, q_ind, qd_ind, pvals, gap)


# ---------------------------------------------------------------------------------------
# Four-bar with a flexible coupler and a rigid follower
# ---------------------------------------------------------------------------------------

def check_four_bar(compiled, seed, n_modes=1, n_states=12, kinematics="simplified", **variant):
    from flexmech_auto.mechanisms import four_bar

    options = dict(variant, kinematics=kinematics) if kinematics != "simplified" else variant
    func = compiled(four_bar(n_modes=n_modes, **options))
    ref = reference("four_bar", n_modes=n_modes, exact=kinematics == "exact", **variant)
    compare(func, ref, random_states(seed, n_states, n_modes, four_bar_parameters))


def test_four_bar_func_equals_lagranges_method_derivation(compiled):
    check_four_bar(compiled, seed=1211)


def test_four_bar_clockwise_crank_func_equals_lagranges_method_derivation(compiled):
    check_four_bar(compiled, seed=1212, direction=-1)


def test_four_bar_crossed_branch_func_equals_lagranges_method_derivation(compiled):
    check_four_bar(compiled, seed=1213, branch="crossed")


def test_four_bar_clockwise_crossed_func_equals_lagranges_method_derivation(compiled):
    check_four_bar(compiled, seed=1214, direction=-1, branch="crossed")


def test_four_bar_two_modes_func_equals_lagranges_method_derivation(compiled):
    check_four_bar(compiled, seed=1215, n_modes=2)


def test_four_bar_exact_kinematics_func_equals_lagranges_method_derivation(compiled):
    check_four_bar(compiled, seed=1216, kinematics="exact")


# ---------------------------------------------------------------------------------------
# Four-bar with a flexible coupler and a flexible follower
# ---------------------------------------------------------------------------------------

def check_four_bar_2flex(compiled, n_modes, seed, n_states=12, kinematics="simplified"):
    func = compiled(four_bar_2flex_mechanism(n_modes, kinematics))
    ref = reference("four_bar_2flex", n_modes=n_modes, exact=kinematics == "exact")
    compare(func, ref, random_states(seed, n_states, 2 * n_modes,
                                     functools.partial(four_bar_parameters, stiffness=True)))


def test_four_bar_2flex_one_mode_func_equals_lagranges_method_derivation(compiled):
    check_four_bar_2flex(compiled, 1, seed=1221)


def test_four_bar_2flex_two_modes_func_equals_lagranges_method_derivation(compiled):
    check_four_bar_2flex(compiled, 2, seed=1222)


def test_four_bar_2flex_exact_kinematics_func_equals_lagranges_method_derivation(compiled):
    # both links' points at (x - u_s(x)) e1 + v e2 in their floating frames
    check_four_bar_2flex(compiled, 1, seed=1223, kinematics="exact")
