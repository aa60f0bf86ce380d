"""Render an AUTO-07p C user file (all six hooks) from a model's equations of motion.

The file is a sequence of blocks in the order of AUTO's demo C files: the top comment and
includes, the enums of U, PAR and q, the loop closure that the Newton solve calls, the two
tangent callbacks of dfdu, FUNC (the paper's partitioned subroutine, Beale & Lee 1996
section 3, one block per step), STPNT, the unused BCND, ICND and FOPT, and PVLS.  Each
block is one small function that fills its fragment of C, ``templates/<block>.c.in``,
with the lines it prints from the equations; `render_body` lists the blocks and
`render_c` adds the header.  What every model shares (FM_PI, FM_FAILED_RESIDUAL, `fail`)
is hand-written C in csrc/fm_support.h, which each model includes.

Rendering is pure and byte-reproducible: same equations, same bytes; the header carries a
content hash, never a timestamp.  Nothing here touches disk.
"""

from __future__ import annotations

import hashlib
import re
from functools import cached_property, lru_cache
from importlib import resources
from string import Template
from typing import Mapping

import sympy as sp

from .layout import ModelLayout, make_layout
from .spec import ModelSpec  # noqa: F401  (re-exported: the catalog's and the tests' name for it)
from .printer import AutoCCodePrinter, c_identifier

GENERATOR_VERSION = "0.1.0"
# Name of the crank-angle local in C (the model's time symbol u clashes with AUTO's u[]).
CRANK_ANGLE = "crank_angle"


def layout_of(eom) -> ModelLayout:
    """The model's slots in AUTO's U and PAR arrays."""
    return make_layout(
        tuple(str(s) for s in eom.independent),
        tuple(str(s) for s in eom.speeds[: len(eom.independent)]),
        tuple(p.name for p in eom.parameters),
    )


# ------------------------------------------------------------------------- names, printing


def _enum_name(prefix: str, name: str) -> str:
    """``U_GAMMA``, ``P_R1``: enum constants are upper case, so no C name can clash."""
    return prefix + re.sub(r"[^0-9A-Za-z_]", "_", name).upper()


def _u(name: str) -> str:
    return _enum_name("U_", name)


def _p(name: str) -> str:
    return _enum_name("P_", name)


def _q(symbol) -> str:
    return _enum_name("Q_", str(symbol))


def _c_names(eom) -> dict:
    """The C spelling of every model symbol (the crank angle, q, q', Lambda, parameters)."""
    local: dict[sp.Symbol, str] = {eom.time: CRANK_ANGLE}
    for sym in tuple(eom.coordinates) + tuple(eom.speeds) + tuple(eom.multipliers):
        local[sym] = c_identifier(str(sym))
    for p in eom.parameters:
        local[p.symbol] = c_identifier(p.name)
    if len(set(local.values())) != len(local):
        raise ValueError(f"model symbols collide in C: {sorted(local.values())}")
    return local


def _cse_block(assignments: list[tuple[str, sp.Expr]], local: Mapping[sp.Symbol, str], indent: str = "    ",
               zeroed: tuple[str, ...] = ()) -> str:
    """Common subexpressions ``cse_k`` then ``target = expr;`` lines (deterministic), in a
    block scope of their own (targets are array elements declared outside it).

    Targets in the arrays named by `zeroed` are already zero: their zero entries are skipped.
    """
    targets = [t for t, _ in assignments]
    exprs = [e for _, e in assignments]
    # cse symbols named per block keep the C readable and the ordering canonical.
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("cse_"), order="canonical")
    printer = AutoCCodePrinter({**local, **{s: str(s) for s, _ in subs}})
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


def _along(expr, variables, tangents) -> sp.Expr:
    """The directional derivative sum_v (d expr / d v) t_v."""
    return sum((sp.diff(expr, v) * t for v, t in zip(variables, tangents)), sp.Integer(0))


class _Model:
    """One model's equations, spec and C names, checked once, and the symbolic pieces
    that more than one block prints (computed once, on first use)."""

    def __init__(self, eom, spec: ModelSpec):
        self.eom, self.spec = eom, spec
        self.local = _c_names(eom)
        self.layout = layout_of(eom)
        self.indep, self.dep = tuple(eom.independent), tuple(eom.dependent)
        self.coords, self.speeds = tuple(eom.coordinates), tuple(eom.speeds)
        self.params = tuple(eom.parameters)
        self.n_i, self.n_d, self.n_q = len(self.indep), len(self.dep), len(self.coords)
        self.n_con = len(eom.constraints)
        if self.coords != self.indep + self.dep:
            raise ValueError("eom.coordinates must be the independent coordinates followed by the dependent ones")
        if self.n_con != self.n_d:
            raise ValueError(f"{self.n_con} constraints for {self.n_d} dependent coordinates: "
                             "the partitioning needs as many")

    @cached_property
    def closure(self) -> tuple[sp.Matrix, sp.Matrix]:
        """Phi and dPhi/dq_dep."""
        phi = sp.Matrix(self.eom.constraints)
        return phi, phi.jacobian(sp.Matrix(self.dep))

    @cached_property
    def context_symbols(self) -> list:
        """What the loop closure reads besides q_dep: crank angle, q_indep, parameters used."""
        phi, jac_dep = self.closure
        return _used(list(phi) + list(jac_dep), [self.eom.time] + list(self.indep) + [p.symbol for p in self.params])

    @cached_property
    def velocity_assignments(self) -> list[tuple[str, sp.Expr]]:
        """Phi_q and Phi_u (step 1b)."""
        phi_q = sp.Matrix(self.eom.constraint_jacobian)
        phi_u = sp.Matrix(self.eom.constraint_time_derivative)
        rows = [(f"Phi_q[{i * self.n_q + j}]", phi_q[i, j]) for i in range(self.n_con) for j in range(self.n_q)]
        return rows + [(f"Phi_u[{i}]", phi_u[i]) for i in range(self.n_con)]

    @cached_property
    def system_assignments(self) -> list[tuple[str, sp.Expr]]:
        """M, Q and g of eq. 14 (step 2; the Phi_q blocks come from fm_augment_constraints)."""
        n_q, n_con = self.n_q, self.n_con
        mass, forcing, g = (sp.Matrix(self.eom.mass_matrix), sp.Matrix(self.eom.forcing),
                            sp.Matrix(self.eom.gamma_rhs))
        rows = [(f"A[{i * (n_q + n_con) + j}]", mass[i, j]) for i in range(n_q) for j in range(n_q)]
        rows += [(f"b[{i}]", forcing[i]) for i in range(n_q)]
        return rows + [(f"b[{n_q + i}]", g[i]) for i in range(n_con)]

    @cached_property
    def tangents(self) -> tuple[list, list, sp.Symbol]:
        """The tangent symbols t_q, t_q' and t_u of the dfdu callbacks."""
        return [sp.Symbol(f"t_{s}") for s in self.coords], [sp.Symbol(f"t_{s}") for s in self.speeds], sp.Symbol("t_u")

    @cached_property
    def tangent_local(self) -> dict:
        """`local` with the tangent symbols, which print as themselves."""
        t_q, t_qd, t_u = self.tangents
        return {**self.local, **{t: str(t) for t in t_q + t_qd + [t_u]}}


# ------------------------------------------------------------------------- the file's blocks
# Each block fills its fragment, templates/<block>.c.in: the fixed C text with ${slot}s,
# one slot per line of generated code (an empty slot leaves an empty line).


@lru_cache(maxsize=None)
def _fragment(name: str) -> Template:
    text = resources.files(__package__).joinpath("templates").joinpath(f"{name}.c.in").read_text()
    return Template(text.removesuffix("\n"))


def _fill(fragment: str, /, **slots) -> str:
    return _fragment(fragment).substitute(slots)


def _top(m: _Model) -> str:
    return _fill("top", description=m.spec.description.strip().replace("\n", "\n * "))


def _csrc_for_the_clui(m: _Model) -> str:
    return _fill("csrc_for_the_clui", name=m.spec.name)


def _state_enum(m: _Model) -> str:
    slots = [f"    {_u(n)} = {i},".ljust(30) + f"/* U({i + 1}) */" for i, n in enumerate(m.layout.state[:-2])]
    slots += [f"    U_XS = {2 * m.n_i},".ljust(30) + "/* oscillator, sin(crank angle) on its circle */",
              f"    U_YC = {2 * m.n_i + 1},".ljust(30) + "/* oscillator, cos(crank angle) on its circle */"]
    return _fill("state_enum", slots="\n".join(slots), ndim=m.layout.ndim)


def _parameter_enum(m: _Model) -> str:
    slots = [f"    {_p(name)} = {slot},".ljust(30) + f"/* PAR({slot + 1}): {p.description} */"
             for p, (name, slot) in zip(m.params, m.layout.parameters)]
    slots += [f"    {_p(out.name)} = {out.slot},".ljust(30) + f"/* PAR({out.slot + 1}): output, {out.description} */"
              for out in m.layout.outputs]
    return _fill("parameter_enum", slots="\n".join(slots))


def _coordinate_enum(m: _Model) -> str:
    return _fill("coordinate_enum", slots="\n".join(f"    {_q(s)} = {i}," for i, s in enumerate(m.coords)),
                 n_q=m.n_q, n_indep=m.n_i, n_con=m.n_con)


def _assembly_context(m: _Model) -> str:
    return _fill("assembly_context", fields="\n".join(f"    double {m.local[s]};" for s in m.context_symbols))


def _loop_closure(m: _Model) -> str:
    phi, jac_dep = m.closure
    n_d = m.n_d
    assignments = [(f"res[{i}]", e) for i, e in enumerate(phi)]
    assignments += [(f"jac[{i * n_d + j}]", jac_dep[i, j]) for i in range(n_d) for j in range(n_d)]
    unpack = [f"    const double {m.local[s]} = ctx->{m.local[s]};" for s in m.context_symbols]
    unpack += [f"    const double {m.local[s]} = x[{j}];" for j, s in enumerate(m.dep)]
    return _fill("loop_closure", unpack="\n".join(unpack), body=_cse_block(assignments, m.local))


def _configuration(m: _Model) -> str:
    return _fill("configuration", fields="\n".join(f"    double {m.local[p.symbol]};" for p in m.params))


def _unpack_configuration(m: _Model, exprs, with_speed_tangents: bool) -> str:
    """The locals of a tangent callback: what of the Configuration and the tangent `exprs` use."""
    local, (t_q, t_qd, t_u) = m.local, m.tangents
    used = set().union(*(sp.sympify(e).free_symbols for e in exprs))
    lines = [f"    const double {local[v]} = c->q[{_q(v)}];" for v in m.coords if v in used]
    lines += [f"    const double {local[v]} = c->qd[{_q(q)}];" for q, v in zip(m.coords, m.speeds) if v in used]
    if m.eom.time in used:
        lines.append(f"    const double {CRANK_ANGLE} = c->crank_angle;")
    lines += [f"    const double {local[p.symbol]} = c->{local[p.symbol]};" for p in m.params if p.symbol in used]
    lines += [f"    const double t_{v} = tq[{_q(v)}];" for v, t in zip(m.coords, t_q) if t in used]
    lines.append("    const double t_u = tu;" if t_u in used else "    (void)tu;")
    if with_speed_tangents:
        lines += [f"    const double t_{v} = tqd[{_q(q)}];" for q, v, t in zip(m.coords, m.speeds, t_qd) if t in used]
    return "\n".join(lines)


def _velocity_constraint_derivative(m: _Model) -> str:
    """d psi along (tq, tu), psi = Phi_q q' + Phi_u: the velocity constraint's change."""
    t_q, _, t_u = m.tangents
    psi = sp.Matrix(m.eom.constraint_jacobian) * sp.Matrix(m.speeds) + sp.Matrix(m.eom.constraint_time_derivative)
    dpsi = [_along(e, list(m.coords) + [m.eom.time], t_q + [t_u]) for e in psi]
    return _fill("velocity_constraint_derivative", unpack=_unpack_configuration(m, dpsi, False),
                 body=_cse_block([(f"dpsi[{i}]", e) for i, e in enumerate(dpsi)], m.tangent_local))


def _system_derivative(m: _Model) -> str:
    """eq. 14's A and b along (tq, tu, tqd)."""
    t_q, t_qd, t_u = m.tangents
    positions, t_positions = list(m.coords) + [m.eom.time], t_q + [t_u]
    aug_a, aug_b = m.eom.augmented_matrix(), m.eom.augmented_rhs()
    n_aug = m.n_q + m.n_con
    d_a = [_along(aug_a[i, j], positions, t_positions) for i in range(n_aug) for j in range(n_aug)]
    d_b = [_along(e, positions + list(m.speeds), t_positions + t_qd) for e in aug_b]
    assignments = [(f"dA[{k}]", e) for k, e in enumerate(d_a)] + [(f"db[{i}]", e) for i, e in enumerate(d_b)]
    return _fill("system_derivative", unpack=_unpack_configuration(m, d_a + d_b, True),
                 body=_cse_block(assignments, m.tangent_local, zeroed=("dA",)))


# ---- FUNC, one block per part: AUTO's state in, steps 1a, 1b, 2 and 3, then dfdu


def _func_state(m: _Model) -> str:
    local, indep, speeds, state = m.local, m.indep, m.speeds, m.layout.state
    return _fill(
        "func_state",
        state="\n".join(f"    const double {local[indep[k]]} = u[{_u(state[k])}], "
                        f"{local[speeds[k]]} = u[{_u(state[m.n_i + k])}];" for k in range(m.n_i)),
        parameters="\n".join(f"    const double {local[p.symbol]} = par[{_p(p.name)}];" for p in m.params),
        fill_q="\n".join(f"    q[{_q(indep[k])}] = {local[indep[k]]}; qd[{_q(indep[k])}] = {local[speeds[k]]};"
                         for k in range(m.n_i)),
    )


def _func_step1a(m: _Model) -> str:
    """Newton on the loop closure from the rigid assembly: every independent coordinate 0."""
    guess = dict(m.eom.assembly_guess)
    later = [e for _, e in m.velocity_assignments + m.system_assignments]
    return _fill(
        "func_step1a",
        modal_coordinates=" = ".join(str(s) for s in m.indep),
        context="\n".join(f"    ctx.{m.local[s]} = {m.local[s]};" for s in m.context_symbols),
        guess=_cse_block([(f"x[{j}]", guess[s]) for j, s in enumerate(m.dep)], m.local),
        # named locals only for the dependent coordinates the later steps use
        dependent="\n".join(f"    const double {m.local[s]} = q[{_q(s)}];" for s in _used(later, m.dep)),
    )


def _func_step1b(m: _Model) -> str:
    system = [e for _, e in m.system_assignments]
    # named locals only for the dependent speeds step 2 uses
    speeds = [f"    const double {m.local[sd]} = qd[{_q(s)}];"
              for s, sd in zip(m.dep, m.speeds[m.n_i:]) if _used(system, [sd])]
    return _fill("func_step1b", velocity=_cse_block(m.velocity_assignments, m.local, zeroed=("Phi_q",)),
                 dependent_speeds="\n".join(speeds))


def _func_step2(m: _Model) -> str:
    return _fill("func_step2", system=_cse_block(m.system_assignments, m.local, zeroed=("A",)))


def _func_step3(m: _Model) -> str:
    state = m.layout.state
    return _fill("func_step3", derivatives="\n".join(
        f"    f[{_u(state[k])}] = {m.local[m.speeds[k]]};\n"
        f"    f[{_u(state[m.n_i + k])}] = b[{_q(m.indep[k])}];   /* {m.indep[k]}'' */" for k in range(m.n_i)))


def _func_dfdu(m: _Model) -> str:
    return _fill("func_dfdu", parameters="\n".join(f"    cfg.{m.local[p.symbol]} = {m.local[p.symbol]};"
                                                   for p in m.params))


FUNC_PARTS = (_func_state, _func_step1a, _func_step1b, _func_step2, _func_step3, _func_dfdu)


def _func(m: _Model) -> str:
    return _fill("func", parts="\n\n".join(part(m) for part in FUNC_PARTS))


# ---- the other hooks


def _stpnt(m: _Model) -> str:
    values = {p.name: float(m.spec.start.get(p.name, p.default)) for p in m.params}
    unknown = set(m.spec.start) - set(values)
    if unknown:
        raise ValueError(f"start values for unknown parameters {sorted(unknown)}; known: {list(values)}")
    return _fill("stpnt", start_note=m.spec.start_note,
                 parameters="\n".join(f"    par[{_p(name)}] = {value!r};" for name, value in values.items()),
                 state="\n".join(f"    u[{_u(n)}] = 0.0;" for n in m.layout.state[: 2 * m.n_i]))


def _unused_hooks(m: _Model) -> str:
    """BCND, ICND and FOPT, which a periodic-orbit continuation does not call."""
    return _fill("unused_hooks")


def _pvls(m: _Model) -> str:
    """max and min of each independent coordinate by getp, then its amplitude from them."""
    outputs = m.layout.outputs
    lines = [f'    par[{_p(out.name)}] = getp("{out.kind.upper()}", {_u(out.coordinate)} + 1, u);'
             for out in outputs if out.kind in ("max", "min")]
    for out in (out for out in outputs if out.kind == "amplitude"):
        largest, smallest = _p(f"MAX_{out.coordinate}"), _p(f"MIN_{out.coordinate}")
        lines.append(f"    par[{_p(out.name)}] = fmax(par[{largest}], -par[{smallest}]);")
    return _fill("pvls", measures="\n".join(lines))


# The C file below its header, block by block, a blank line between two blocks.
BLOCKS = (_top, _csrc_for_the_clui, _state_enum, _parameter_enum, _coordinate_enum, _assembly_context,
          _loop_closure, _configuration, _velocity_constraint_derivative, _system_derivative, _func, _stpnt,
          _unused_hooks, _pvls)


def render_body(eom, spec: ModelSpec) -> str:
    """Everything of the C file below its header."""
    m = _Model(eom, spec)
    return "\n\n".join(block(m) for block in BLOCKS) + "\n"


def render_c(eom, spec: ModelSpec) -> str:
    """The whole C user file: header (with the body's sha256) and body."""
    body = render_body(eom, spec)
    digest = hashlib.sha256(body.encode()).hexdigest()
    return _fill("model", name=spec.name, version=GENERATOR_VERSION, origin=spec.origin, content_hash=digest,
                 body=body) + "\n"
