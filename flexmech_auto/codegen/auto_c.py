"""Render an AUTO-07p C user file (all six hooks) from a model's equations of motion.

FUNC implements the paper's partitioned subroutine exactly (Beale & Lee 1996, section 3;
see templates/body.c.in).  Rendering is pure and byte-reproducible: same equations, same
bytes; the header carries a content hash, never a timestamp.  Only `write.py` touches disk.
"""

from __future__ import annotations

import hashlib
import re
from importlib import resources
from typing import Mapping

import sympy as sp

from .layout import ModelLayout, make_layout
from .spec import ModelSpec  # noqa: F401  (re-exported: the catalog's and the tests' name for it)
from .printer import AutoCCodePrinter, c_identifier

GENERATOR_VERSION = "0.1.0"
# Name of the crank-angle local in C (the model's time symbol u clashes with AUTO's u[]).
CRANK_ANGLE = "crank_angle"


def _template(name: str) -> str:
    return resources.files(__package__).joinpath("templates").joinpath(name).read_text()


def layout_of(eom) -> ModelLayout:
    """The model's slots in AUTO's U and PAR arrays."""
    return make_layout(
        tuple(str(s) for s in eom.independent),
        tuple(str(s) for s in eom.speeds[: len(eom.independent)]),
        tuple(p.name for p in eom.parameters),
    )


def _enum_name(prefix: str, name: str) -> str:
    """``U_GAMMA``, ``P_R1``: enum constants are upper case, so no C name can clash."""
    return prefix + re.sub(r"[^0-9A-Za-z_]", "_", name).upper()


class _Names:
    """The C spelling of every model symbol, and the enum names of their slots."""

    def __init__(self, eom):
        self.eom = eom
        self.local: dict[sp.Symbol, str] = {eom.time: CRANK_ANGLE}
        for sym in tuple(eom.coordinates) + tuple(eom.speeds) + tuple(eom.multipliers):
            self.local[sym] = c_identifier(str(sym))
        for p in eom.parameters:
            self.local[p.symbol] = c_identifier(p.name)
        if len(set(self.local.values())) != len(self.local):
            raise ValueError(f"model symbols collide in C: {sorted(self.local.values())}")

    def printer(self, extra: Mapping[sp.Symbol, str] = ()) -> AutoCCodePrinter:
        names = dict(self.local)
        names.update(extra)
        return AutoCCodePrinter(names)


def _cse_block(assignments: list[tuple[str, sp.Expr]], names: _Names, indent: str = "    ",
               zeroed: tuple[str, ...] = ()) -> str:
    """Common subexpressions ``cse_k`` then ``target = expr;`` lines (deterministic), in a
    block scope of their own (targets are array elements declared outside it).

    Targets in the arrays named by `zeroed` are already zero: their zero entries are skipped.
    """
    targets = [t for t, _ in assignments]
    exprs = [e for _, e in assignments]
    # cse symbols named per block keep the C readable and the ordering canonical.
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("cse_"), order="canonical")
    extra = {s: str(s) for s, _ in subs}
    printer = names.printer(extra)
    lines = [f"{indent}const double {s} = {printer.doprint(e)};" for s, e in subs]
    lines += [f"{indent}{t} = {printer.doprint(e)};" for t, e in zip(targets, reduced)
              if not (e == 0 and t.split("[")[0] in zeroed)]
    if not subs:
        return "\n".join(lines)
    inner = "\n".join("    " + line for line in lines)
    return f"{indent}{{\n{inner}\n{indent}}}"


def _used(exprs, symbols) -> list:
    free = set().union(*(sp.sympify(e).free_symbols for e in exprs)) if exprs else set()
    return [s for s in symbols if s in free]


def render_body(eom, spec: ModelSpec) -> str:
    """Everything of the C file below its header."""
    names = _Names(eom)
    layout = layout_of(eom)
    indep = tuple(eom.independent)
    dep = tuple(eom.dependent)
    coords = tuple(eom.coordinates)
    speeds = tuple(eom.speeds)
    n_i, n_d, n_q = len(indep), len(dep), len(coords)
    if coords != indep + dep:
        raise ValueError("eom.coordinates must be the independent coordinates followed by the dependent ones")
    n_con = len(eom.constraints)
    if n_con != n_d:
        raise ValueError(f"{n_con} constraints for {n_d} dependent coordinates: the partitioning needs as many")
    params = tuple(eom.parameters)
    local = names.local

    state_enum = "\n".join(
        f"    {_enum_name('U_', n)} = {i},".ljust(30) + f"/* U({i + 1}) */" for i, n in enumerate(layout.state[:-2])
    )
    state_enum += f"\n    U_XS = {2 * n_i},".ljust(31) + "/* oscillator, sin(crank angle) on its circle */"
    state_enum += f"\n    U_YC = {2 * n_i + 1},".ljust(31) + "/* oscillator, cos(crank angle) on its circle */"
    par_lines = []
    for p, (pname, slot) in zip(params, layout.parameters):
        par_lines.append(f"    {_enum_name('P_', pname)} = {slot},".ljust(30) + f"/* PAR({slot + 1}): {p.description} */")
    for out in layout.outputs:
        par_lines.append(f"    {_enum_name('P_', out.name)} = {out.slot},".ljust(30) + f"/* PAR({out.slot + 1}): output, {out.description} */")
    par_lines.append("    P_PERIOD = 10".ljust(30) + "/* PAR(11): AUTO's slot for the period of a periodic orbit */")
    q_enum = "\n".join(f"    {_enum_name('Q_', str(s))} = {i}," for i, s in enumerate(coords))

    # --- loop closure (Newton callback): Phi and dPhi/dq_dep at x = q_dep -------------
    phi = sp.Matrix(eom.constraints)
    jac_dep = phi.jacobian(sp.Matrix(dep))
    closure_exprs = list(phi) + list(jac_dep)
    ctx_syms = _used(closure_exprs, [eom.time] + list(indep) + [p.symbol for p in params])
    ctx_fields = "\n".join(f"    double {local[s]};" for s in ctx_syms)
    closure_unpack = "\n".join(f"    const double {local[s]} = ctx->{local[s]};" for s in ctx_syms)
    closure_unpack += "\n" + "\n".join(f"    const double {local[s]} = x[{j}];" for j, s in enumerate(dep))
    closure_assign = [(f"res[{i}]", e) for i, e in enumerate(phi)]
    closure_assign += [(f"jac[{i * n_d + j}]", jac_dep[i, j]) for i in range(n_d) for j in range(n_d)]
    closure_body = _cse_block(closure_assign, names)

    # --- FUNC ----------------------------------------------------------------------------
    func_unpack_state = "\n".join(
        f"    const double {local[indep[k]]} = u[{_enum_name('U_', layout.state[k])}], "
        f"{local[speeds[k]]} = u[{_enum_name('U_', layout.state[n_i + k])}];"
        for k in range(n_i)
    )
    func_unpack_par = "\n".join(f"    const double {local[p.symbol]} = par[{_enum_name('P_', p.name)}];" for p in params)
    func_fill_indep = "\n".join(
        f"    q[{_enum_name('Q_', str(indep[k]))}] = {local[indep[k]]}; qd[{_enum_name('Q_', str(indep[k]))}] = {local[speeds[k]]};"
        for k in range(n_i)
    )
    ctx_fill = "\n".join(f"    ctx.{local[s]} = {local[s]};" for s in ctx_syms)
    guess_map = dict(eom.assembly_guess)
    guess = _cse_block([(f"x[{j}]", guess_map[s]) for j, s in enumerate(dep)], names)

    phi_q = sp.Matrix(eom.constraint_jacobian)
    phi_u = sp.Matrix(eom.constraint_time_derivative)
    velocity_assign = [(f"Phi_q[{i * n_q + j}]", phi_q[i, j]) for i in range(n_con) for j in range(n_q)]
    velocity_assign += [(f"Phi_u[{i}]", phi_u[i]) for i in range(n_con)]
    velocity_block = "    for (int k = 0; k < N_CON * N_Q; ++k) Phi_q[k] = 0.0;\n" + _cse_block(velocity_assign, names, zeroed=("Phi_q",))

    mass = sp.Matrix(eom.mass_matrix)
    forcing = sp.Matrix(eom.forcing)
    g = sp.Matrix(eom.gamma_rhs)
    system_assign = [(f"A[{i * (n_q + n_con) + j}]", mass[i, j]) for i in range(n_q) for j in range(n_q)]
    system_assign += [(f"b[{i}]", forcing[i]) for i in range(n_q)]
    system_assign += [(f"b[{n_q + i}]", g[i]) for i in range(n_con)]
    system_block = _cse_block(system_assign, names, zeroed=("A",))

    # named locals only for the dependent coordinates and speeds the later blocks use
    later = [e for _, e in velocity_assign + system_assign]
    unpack_dep = "\n".join(f"    const double {local[s]} = q[{_enum_name('Q_', str(s))}];" for s in _used(later, dep))
    unpack_dep_speeds = "\n".join(
        f"    const double {local[sd]} = qd[{_enum_name('Q_', str(s))}];"
        for s, sd in zip(dep, speeds[n_i:]) if sd in set(_used([e for _, e in system_assign], [sd]))
    )
    step3 = "\n".join(
        f"    f[{_enum_name('U_', layout.state[k])}] = {local[speeds[k]]};\n"
        f"    f[{_enum_name('U_', layout.state[n_i + k])}] = b[{_enum_name('Q_', str(indep[k]))}];   /* {indep[k]}'' */"
        for k in range(n_i)
    )

    # --- dfdu: directional derivatives of psi = Phi_q q' + Phi_u and of eq. 14's A, b --------
    tangent_q = [sp.Symbol(f"t_{s}") for s in coords]
    tangent_qd = [sp.Symbol(f"t_{s}") for s in speeds]
    t_u = sp.Symbol("t_u")
    positions = list(coords) + [eom.time]
    t_positions = tangent_q + [t_u]
    psi = phi_q * sp.Matrix(speeds) + phi_u
    dpsi = [sum((sp.diff(e, v) * t for v, t in zip(positions, t_positions)), sp.Integer(0)) for e in psi]
    aug_a = eom.augmented_matrix()
    aug_b = eom.augmented_rhs()
    n_aug = n_q + n_con
    d_a = [sum((sp.diff(aug_a[i, j], v) * t for v, t in zip(positions, t_positions)), sp.Integer(0))
           for i in range(n_aug) for j in range(n_aug)]
    d_b = [sum((sp.diff(e, v) * t for v, t in zip(positions + list(speeds), t_positions + tangent_qd)), sp.Integer(0))
           for e in aug_b]
    tangent_names = {t: str(t) for t in tangent_q + tangent_qd + [t_u]}
    names.local.update(tangent_names)

    def unpack_configuration(exprs, with_speed_tangents):
        used = set().union(*(sp.sympify(e).free_symbols for e in exprs))
        lines = [f"    const double {local[v]} = c->q[{_enum_name('Q_', str(v))}];" for v in coords if v in used]
        lines += [f"    const double {local[v]} = c->qd[{_enum_name('Q_', str(q))}];" for q, v in zip(coords, speeds) if v in used]
        if eom.time in used:
            lines.append(f"    const double {CRANK_ANGLE} = c->crank_angle;")
        lines += [f"    const double {local[p.symbol]} = c->{local[p.symbol]};" for p in params if p.symbol in used]
        lines += [f"    const double t_{v} = tq[{_enum_name('Q_', str(v))}];" for v, t in zip(coords, tangent_q) if t in used]
        if t_u in used:
            lines.append("    const double t_u = tu;")
        else:
            lines.append("    (void)tu;")
        if with_speed_tangents:
            lines += [f"    const double t_{v} = tqd[{_enum_name('Q_', str(q))}];" for q, v, t in zip(coords, speeds, tangent_qd) if t in used]
        return "\n".join(lines)

    dpsi_body = unpack_configuration(dpsi, False) + "\n" + _cse_block(
        [(f"dpsi[{i}]", e) for i, e in enumerate(dpsi)], names)
    dsys_body = unpack_configuration(d_a + d_b, True) + "\n" + _cse_block(
        [(f"dA[{k}]", e) for k, e in enumerate(d_a)] + [(f"db[{i}]", e) for i, e in enumerate(d_b)],
        names, zeroed=("dA",))
    cfg_fields = "\n".join(f"    double {local[p.symbol]};" for p in params)
    cfg_fill = "\n".join(
        ["    for (int k = 0; k < N_Q; ++k) { cfg.q[k] = q[k]; cfg.qd[k] = qd[k]; }",
         "    cfg.crank_angle = crank_angle;"]
        + [f"    cfg.{local[p.symbol]} = {local[p.symbol]};" for p in params])

    # --- STPNT and PVLS --------------------------------------------------------------------
    values = {p.name: float(spec.start.get(p.name, p.default)) for p in params}
    unknown = set(spec.start) - set(values)
    if unknown:
        raise ValueError(f"start values for unknown parameters {sorted(unknown)}; known: {list(values)}")
    stpnt_par = "\n".join(f"    par[{_enum_name('P_', n)}] = {values[n]!r};" for n in values)
    stpnt_state = "\n".join(
        f"    u[{_enum_name('U_', n)}] = 0.0;" for n in layout.state[: 2 * n_i]
    )
    pvls = []
    for out in layout.outputs:
        idx = f"{_enum_name('U_', out.coordinate)} + 1"
        if out.kind == "max":
            pvls.append(f"    par[{_enum_name('P_', out.name)}] = getp(\"MAX\", {idx}, u);")
        elif out.kind == "min":
            pvls.append(f"    par[{_enum_name('P_', out.name)}] = getp(\"MIN\", {idx}, u);")
    for out in layout.outputs:
        if out.kind == "amplitude":
            mx = _enum_name("P_", f"MAX_{out.coordinate}")
            mn = _enum_name("P_", f"MIN_{out.coordinate}")
            pvls.append(f"    par[{_enum_name('P_', out.name)}] = fmax(par[{mx}], -par[{mn}]);")

    return _template("body.c.in").format(
        name=spec.name,
        description=spec.description.strip().replace("\n", "\n * "),
        state_enum=state_enum,
        ndim=layout.ndim,
        par_enum="\n".join(par_lines),
        q_enum=q_enum,
        n_q=n_q,
        n_indep=n_i,
        n_con=n_con,
        ctx_fields=ctx_fields,
        closure_unpack=closure_unpack,
        closure_body=closure_body,
        first_indep=str(indep[0]),
        func_unpack_state=func_unpack_state,
        func_unpack_par=func_unpack_par,
        func_fill_indep=func_fill_indep,
        ctx_fill=ctx_fill,
        guess=guess,
        unpack_dep=unpack_dep,
        velocity_block=velocity_block,
        unpack_dep_speeds=unpack_dep_speeds,
        system_block=system_block,
        step3=step3,
        start_note=spec.start_note,
        stpnt_par=stpnt_par,
        stpnt_state=stpnt_state,
        pvls_body="\n".join(pvls),
        cfg_fields=cfg_fields,
        cfg_fill=cfg_fill,
        dpsi_body=dpsi_body,
        dsys_body=dsys_body,
    )


def render_c(eom, spec: ModelSpec) -> str:
    """The whole C user file: header (with the body's sha256) and body."""
    body = render_body(eom, spec)
    digest = hashlib.sha256(body.encode()).hexdigest()
    return _template("model.c.in").format(
        name=spec.name, version=GENERATOR_VERSION, origin=spec.origin, content_hash=digest, body=body
    )
