"""A rig in physical units mapped onto a model's non-dimensional parameters: `map_rig`
and its result `RigMapping` (the parameters, how each was found, the speed and
deflection scales, the damping of every mode), written into events.json.

The mapping comes from the model's own parts (``ParameterTable.dimensions``): each part's
quantity there is an expression in the parameters of that quantity over its scale, the
scales being those of Beale & Lee 1996, eq. (34), on the *reference* flexible link (the
one whose length, mass per length and stiffness are 1: the slider-crank's rod, the
four-bar's coupler; ``L``, ``mbar``, ``EI``):

=======================  =============================  ================================
kind                     scale                          e.g.
=======================  =============================  ================================
length                   ``L``                          ``crank.length / L = R1``
mass                     ``mbar L``                     ``slider.mass / (mbar L) = M``
mass per length          ``mbar``                       ``phi3.mass_per_length / mbar
                                                        = M / R3`` (four_bar_2flex)
bending stiffness        ``EI``                         ``phi3.EI / EI = S3``
moment of inertia        ``mbar L**3``                  ``phi3.inertia = M R3**2 / 12``
force                    ``mbar L**2 omega**2``         ``slider.force = F`` (at
                                                        `Rig.reference_rpm`)
=======================  =============================  ================================

and the speed ``V = omega / omega1``, ``omega1 = (pi / L)**2 sqrt(EI / mbar)`` (so
``V**2 = mbar L**4 omega**2 / (pi**4 EI)``, the strain energy's ``1 / (2 pi**4 V**2)``).

Damping.  The model damps every mode of every flexible link with one ``mu1`` per modal
mass (eq. 35's ``mu1 gamma'``), in crank-angle time.  Mode ``k`` of link ``j`` (length
``a_j``, mass per length ``m_j``, stiffness ``s_j``, each over the reference's) has the
modal mass ``m_j a_j / 2`` and stiffness ``s_j k**4 / (2 a_j**3 V**2)``, so its natural
frequency over the crank speed is ``w_jk / V`` with ``w_jk = k**2 sqrt(s_j / m_j) / a_j**2``
(its pinned-pinned frequency over the reference's first) and its damping ratio is
``zeta_jk = mu1 V / (2 w_jk)``: for the reference's first mode ``mu1 = 2 zeta / V``.  A
constant ``mu1`` (the paper's convention, `Rig.mu1`) is a damping ratio that grows with
speed; a rig's damping ratio becomes the constant ``mu1 = 2 zeta / V_ref`` exact at
`Rig.reference_rpm` only, and the mapping gives the ratio each mode has at the ends of the
speed range (`RigMapping.damping`).  Curves are continued at one constant mu1: a constant
damping ratio at every speed is no parameter of one curve.

Pure arithmetic on plain data: nothing of the package but `physical` is imported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .nondimensional import first_frequency_hz, rpm_from_V, V_from_rpm
from .rig_description import Rig

# A quantity the model fixes (the reference link's length 1, a constant centre of mass)
# and the rig gives too must agree to this (relative).
CONSISTENCY_TOL = 1e-9
# A parameter found from a quantity by Newton's method (an expression that is not the
# parameter itself, e.g. M / R3 = m3 / mbar) is solved to this (relative residual).
SOLVE_TOL = 1e-13
_MATH = {name: getattr(math, name) for name in ("sqrt", "sin", "cos", "tan", "pi", "exp", "log", "atan2", "hypot")}
_SPEED_DEPENDENT = ("force",)


@dataclass(frozen=True)
class ModeDamping:
    """One mode's damping: link, mode number, its frequency over the reference's first
    (``w``), the rig's damping ratio (None: not given) and the model's at the two ends of
    the speed range and at the reference speed (``zeta = mu1 V / (2 w)``)."""

    link: str
    mode: int
    frequency_ratio: float
    given: float | None
    at_rpm: dict

    def to_dict(self) -> dict:
        return {"link": self.link, "mode": self.mode, "frequency_ratio": self.frequency_ratio, "given": self.given,
                "model": {f"{k:g}": v for k, v in self.at_rpm.items()}}


@dataclass(frozen=True)
class RigMapping:
    """A `Rig` on a model's parameters.

    Attributes
    ----------
    model : str
    parameters : dict
        Every parameter of the model but the speed V (and the map's own, `free`).
    sources : dict
        For each parameter, how it was found (the quantity and its value, or "set").
    length, mass_per_length, bending_stiffness : float
        The reference link's ``L`` [m], ``mbar`` [kg/m], ``EI`` [N m^2].
    reference : str
        The reference link's name.
    first_frequency : float
        ``f1`` [Hz] of the reference link, pinned-pinned: ``V = rpm / (60 f1)``.
    rpm : (float, float) or None
        The rig's speed range [rev/min].
    damping : tuple of ModeDamping
    notes : tuple of str
        What the model does not represent as the rig gives it (a mode's damping ratio, a
        quantity overridden by a set parameter, a speed-dependent group).
    rig : Rig
    """

    model: str
    parameters: dict
    sources: dict
    length: float
    mass_per_length: float
    bending_stiffness: float
    reference: str
    first_frequency: float
    rpm: tuple | None
    damping: tuple = ()
    notes: tuple = ()
    rig: Rig | None = field(default=None, compare=False)

    def V_from_rpm(self, rpm):
        """``V = rpm / (60 f1)``."""
        return V_from_rpm(rpm, self.first_frequency)

    def rpm_from_V(self, V):
        """Crank speed ``60 f1 V`` [rev/min]."""
        return rpm_from_V(V, self.first_frequency)

    def deflection_mm(self, gamma):
        """``gamma L`` in millimetres: the reference link's modal deflection (its mid-span
        deflection for one mode) for an amplitude ``gamma`` (over L)."""
        return gamma * self.length * 1e3

    def V_range(self, rpm=None) -> tuple[float, float]:
        """``(V_min, V_max)`` of a speed range [rpm] (default the rig's)."""
        rpm = rpm if rpm is not None else self.rpm
        if rpm is None:
            raise ValueError(f"rig {self.rig.source if self.rig else ''}: no speed range: give rpm = [a, b] in the "
                             "rig or --rpm a:b")
        return float(self.V_from_rpm(rpm[0])), float(self.V_from_rpm(rpm[1]))

    def to_dict(self) -> dict:
        """Plain data for events.json: the scales, every parameter with its source, the
        damping of every mode, the notes, the rig itself."""
        return {"model": self.model, "parameters": dict(self.parameters), "sources": dict(self.sources),
                "reference_link": self.reference, "length_m": self.length, "mass_per_length_kg_per_m":
                self.mass_per_length, "bending_stiffness_N_m2": self.bending_stiffness,
                "first_frequency_hz": self.first_frequency, "rpm_per_V": self.rpm_from_V(1.0),
                "mm_per_gamma": self.deflection_mm(1.0), "rpm": None if self.rpm is None else list(self.rpm),
                "damping": [d.to_dict() for d in self.damping], "notes": list(self.notes),
                "rig": None if self.rig is None else self.rig.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "RigMapping":
        """Inverse of `to_dict` (the damping kept as plain data)."""
        damping = tuple(ModeDamping(m["link"], m["mode"], m["frequency_ratio"], m["given"],
                                    {float(k): v for k, v in m["model"].items()}) for m in d.get("damping", []))
        return cls(d["model"], d["parameters"], d["sources"], d["length_m"], d["mass_per_length_kg_per_m"],
                   d["bending_stiffness_N_m2"], d["reference_link"], d["first_frequency_hz"],
                   None if d.get("rpm") is None else tuple(d["rpm"]), damping, tuple(d.get("notes", [])),
                   None if d.get("rig") is None else Rig.from_dict(d["rig"]))


def _names(expression: str, names) -> set:
    """The parameter names an expression uses."""
    code = compile(expression, "<dimension>", "eval")
    return {n for n in code.co_names if n in names}


def _evaluate(expression: str, values: dict) -> float:
    return float(eval(expression, {"__builtins__": {}, **_MATH}, dict(values)))  # noqa: S307


def _solve(expression: str, name: str, target: float, values: dict, start: float, what: str) -> float:
    """The value of parameter `name` that gives `expression` the value `target` (the others
    in `values`): the parameter itself where the expression is its name, else Newton's
    method from `start` (the parameter's default)."""
    if expression.strip() == name:
        return target
    x = start if start != 0 else 1.0
    for _ in range(60):
        f = _evaluate(expression, {**values, name: x}) - target
        if abs(f) <= SOLVE_TOL * max(1.0, abs(target)):
            return x
        h = 1e-7 * max(1.0, abs(x))
        slope = (_evaluate(expression, {**values, name: x + h}) - _evaluate(expression, {**values, name: x - h})) / (2 * h)
        if slope == 0 or not math.isfinite(slope):
            break
        x -= f / slope
    raise ValueError(f"{what}: no value of {name} gives {expression} = {target:.6g}")


def _reference(dims: dict, where: str) -> str:
    flexible = [q[: -len(".EI")] for q, (kind, _) in dims.items() if kind == "bending stiffness"]
    for link in flexible:
        if all(dims[f"{link}.{k}"][1].strip() == "1" for k in ("length", "mass_per_length", "EI")):
            return link
    raise ValueError(f"{where}: the model has no reference flexible link (length, mass per length and stiffness 1) "
                     "to scale by")


def map_rig(rig: Rig, model: str, dimensions, parameters, free=()) -> RigMapping:
    """`rig` on the parameters of `model`.

    Parameters
    ----------
    dimensions : tuple
        The model's ``ParameterTable.dimensions``: ``(quantity, kind, expression)``.
    parameters : sequence of (name, default)
        The model's parameters in order.
    free : sequence of str
        Parameters a map ranges over (its R1 range): not taken from the rig.

    Raises
    ------
    ValueError
        One line naming the rig and what is wrong: a quantity the model has not, a
        parameter no quantity of the rig covers (naming the quantities that would), a
        quantity that contradicts what the model fixes, no damping.
    """
    where = f"rig {rig.source or rig.name}".rstrip() + f" on {model}"
    if dimensions is None:
        raise ValueError(f"{where}: the model records no part dimensions (it is not built from "
                         "flexmech_auto.mechanisms.parts): give its parameters with --set")
    dims = {q: (kind, expr) for q, kind, expr in dimensions}
    defaults = dict(parameters)
    unknown = [q for q in rig.quantities if q not in dims or dims[q][0] == "modes"]
    if unknown:
        known = ", ".join(q for q, (kind, _) in dims.items() if kind != "modes")
        raise ValueError(f"{where}: the model has no {', '.join(unknown)}; its quantities: {known}")
    bad = [k for k in rig.parameters if k not in defaults or k == "V"]
    if bad:
        raise ValueError(f"{where}: parameters.{bad[0]} is no parameter of the model but V; its parameters: "
                         f"{', '.join(n for n in defaults if n != 'V')}")
    ref = _reference(dims, where)
    missing = [f"{ref}.{k}" for k in ("length", "mass_per_length", "EI") if f"{ref}.{k}" not in rig.quantities]
    if missing:
        raise ValueError(f"{where}: the reference link {ref} scales every quantity: give {', '.join(missing)}")
    L, mbar, EI = (rig.quantities[f"{ref}.{k}"] for k in ("length", "mass_per_length", "EI"))
    for name, value in (("length", L), ("mass_per_length", mbar), ("EI", EI)):
        if not value > 0:
            raise ValueError(f"{where}: {ref}.{name} = {value:g} must be > 0")
    f1 = float(first_frequency_hz(L, EI, mbar))
    omega_ref = None if rig.reference_rpm is None else 2 * math.pi * rig.reference_rpm / 60.0
    scale = {"length": L, "mass": mbar * L, "mass per length": mbar, "bending stiffness": EI,
             "moment of inertia": mbar * L**3, "ratio": 1.0}
    if omega_ref is not None:
        scale["force"] = mbar * L**2 * omega_ref**2
    free = set(free)
    values = {k: v for k, v in rig.parameters.items() if k not in free}
    sources = {k: "set by the rig (parameters)" for k in values}
    notes = []
    pending = []
    for q, value in rig.quantities.items():
        kind, expr = dims[q]
        if kind in _SPEED_DEPENDENT and kind not in scale:
            if value != 0:
                raise ValueError(f"{where}: {q} = {value:g} N depends on the speed in the model's units "
                                 f"(F = P / (mbar L**2 omega**2)): give reference_rpm, where it is matched")
            pending.append((q, expr, 0.0))
            continue
        pending.append((q, expr, value / scale[kind]))
    names = set(defaults) - {"V"}
    unknowns = names - set(values) - free - {"mu1"}
    progress = True
    # parameters given by a quantity of their own (R1 = crank.length / L) first
    pending.sort(key=lambda item: (item[1].strip() not in names, len(item[1])))
    while pending and progress:
        progress = False
        for item in list(pending):
            q, expr, target = item
            used = _names(expr, names)
            if used & free:
                pending.remove(item)
                notes.append(f"{q} not used: {', '.join(sorted(used & free))} is the map's range")
                continue
            open_ = used & (unknowns - set(values))
            if len(open_) > 1:
                continue
            pending.remove(item)
            progress = True
            if open_:
                (p,) = open_
                values[p] = _solve(expr, p, target, values, defaults[p], f"{where}: {q}")
                sources[p] = f"{q} = {rig.quantities[q]:.10g} (SI) -> {expr} = {target:.10g}"
                continue
            have = _evaluate(expr, values)
            if abs(have - target) > CONSISTENCY_TOL * max(1.0, abs(target)):
                overridden = sorted(used & set(rig.parameters))
                if not overridden:
                    raise ValueError(f"{where}: {q} = {rig.quantities[q]:.6g} (SI) is {target:.6g} over its scale, "
                                     f"but the model fixes it at {expr} = {have:.6g}")
                notes.append(f"{q} gives {expr} = {target:.6g}; {', '.join(overridden)} set instead "
                             f"({expr} = {have:.6g})")
    uncovered = sorted(unknowns - set(values))
    if uncovered:
        p = uncovered[0]
        using = [q for q, (kind, expr) in dims.items() if kind != "modes" and p in _names(expr, names)]
        raise ValueError(f"{where}: the rig leaves parameter {p} uncovered: give "
                         + (" or ".join(using) if using else "it") + " (or set it under [parameters])")
    mu1, damping, more = _damping(rig, dims, values, ref, f1, free, where)
    if mu1 is not None:
        values["mu1"], sources["mu1"] = mu1
    notes += more
    if "force" in scale and any(dims[q][0] == "force" and v for q, v in rig.quantities.items()):
        notes.append(f"forces are matched at {rig.reference_rpm:g} rpm: F = P / (mbar L**2 omega**2) is constant "
                     "along a curve, so the force it stands for grows as omega**2")
    ordered = {n: values[n] for n in defaults if n in values}
    return RigMapping(model, ordered, {n: sources[n] for n in ordered}, L, mbar, EI, ref, f1, rig.rpm,
                      tuple(damping), tuple(notes), rig)


def _damping(rig: Rig, dims: dict, values: dict, ref: str, f1: float, free: set, where: str):
    """((mu1, source) or None, every mode's `ModeDamping`, notes)."""
    notes = []

    def given(link: str, k: int) -> float | None:
        """The rig's damping ratio of mode k of `link` (its own list, else every link's)."""
        ratios = rig.damping_ratio.get(link) or rig.damping_ratio.get("*") or ()
        return ratios[k - 1] if k <= len(ratios) else ratios[-1] if link not in rig.damping_ratio and ratios \
            else None

    mu1 = None
    if "mu1" in free:
        pass
    elif "mu1" in values:
        mu1 = (values["mu1"], "set by the rig (parameters)")
    elif rig.mu1 is not None:
        mu1 = (rig.mu1, "the rig's mu1 as it is (the paper's constant-mu1 convention)")
    else:
        zeta = given(ref, 1)
        if zeta is None or rig.reference_rpm is None:
            raise ValueError(f"{where}: no damping: give mu1 (a constant mu1, the paper's convention), or "
                             f"damping_ratio (of {ref}'s first mode at least) with reference_rpm, where "
                             "mu1 = 2 zeta / V matches it")
        V_ref = V_from_rpm(rig.reference_rpm, f1)
        mu1 = (2.0 * zeta / V_ref, f"2 zeta / V = 2 ({zeta:g}) / {V_ref:.6g}: {ref}'s first mode's damping ratio "
                                   f"at {rig.reference_rpm:g} rpm")
    speeds = [r for r in (*(rig.rpm or ()), rig.reference_rpm) if r is not None]
    modes = []
    links = [q[: -len(".modes")] for q, (kind, _) in dims.items() if kind == "modes"]
    for link in links:
        a, m, s = (_evaluate(dims[f"{link}.{k}"][1], values) for k in ("length", "mass_per_length", "EI"))
        for k in range(1, int(dims[f"{link}.modes"][1]) + 1):
            w = k**2 * math.sqrt(s / m) / a**2
            at = {} if mu1 is None else {r: mu1[0] * V_from_rpm(r, f1) / (2 * w) for r in speeds}
            z = given(link, k)
            modes.append(ModeDamping(link, k, w, z, at))
            if z is not None and mu1 is not None and rig.reference_rpm is not None:
                have = at[rig.reference_rpm]
                if abs(have - z) > CONSISTENCY_TOL * max(z, 1e-12):
                    notes.append(f"{link} mode {k}: damping ratio {have:.4g} at {rig.reference_rpm:g} rpm, not the "
                                 f"rig's {z:g} (one mu1 per modal mass on every mode: zeta = mu1 V / (2 w), w = "
                                 f"{w:.4g})")
    if mu1 is not None:
        notes.append("mu1 is constant along a curve: the damping ratio it stands for grows with speed, "
                     "zeta = mu1 V / (2 w) (see damping)")
    return mu1, modes, notes
