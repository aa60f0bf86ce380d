"""A mechanism in physical units: `Rig`, every part's quantity in SI by name, the damping
and the crank's speed range, read from a TOML or JSON file (`load_rig`) or built in code.

The quantities are named by part, as the mechanism names them
(``ParameterTable.dimensions``, recorded by `flexmech_auto.mechanisms.parts`):

============================  ===========================================================
``crank.length``              the crank O-A
``<link>.length``             a link by its angle's name (``phi`` the slider-crank's rod,
                              ``phi2`` the four-bar's coupler, ``phi3`` its follower)
``<link>.EI``                 a flexible link's bending stiffness [N m^2] (from ``E`` and
                              ``I``, or ``E``, ``width`` and ``thickness`` in a file)
``<link>.mass_per_length``    a flexible link's mass per length [kg/m] (from ``density``
                              and ``area``, or ``density``, ``width`` and ``thickness``)
``<link>.mass``               a rigid link's mass [kg]; ``.center`` (its centre of mass
                              over its length) and ``.inertia`` [kg m^2] about it
``slider.mass``               the slider's mass [kg]
``slider.force``              its force [N] (> 0 compresses the link)
``slider.offset``             its line's offset [m]
``pivot.x``, ``pivot.y``      the rocker's ground pivot [m]
============================  ===========================================================

A file (TOML, or JSON of the same shape); a number is in SI, a string is ``"value
unit"`` with a unit of `UNITS`::

    name = "my four-bar"
    rpm = [200, 2400]            # the crank's speed range
    damping_ratio = 0.02         # every mode of every flexible link (or per link, per mode)
    reference_rpm = 1200         # where the damping ratio (and a force) is matched
    # mu1 = 0.01                 # or the paper's convention: a constant mu1 as it is
    [crank]
    length = "40 mm"
    [links.phi2]                 # the flexible coupler
    length = "250 mm"
    E = "70 GPa"
    width = "12 mm"
    thickness = "3 mm"
    density = "2700 kg/m^3"
    [links.phi3]                 # the rigid follower
    length = "175 mm"
    mass = "0.05 kg"
    [pivot]
    x = "225 mm"
    [parameters]                 # non-dimensional values set as they are (optional)

Pure data and arithmetic (the standard library's tomllib and json); no model is run.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from .units import UnitError, to_si

# The keys of a file's part tables, and the quantity each value is.
_FLEXIBLE = {"length": "length", "EI": "bending stiffness", "E": "pressure", "I": "second moment of area",
             "width": "length", "thickness": "length", "mass_per_length": "mass per length", "density": "density",
             "area": "area", "damping_ratio": None}
_RIGID = {"length": "length", "mass": "mass", "center": None, "inertia": "moment of inertia"}
_PARTS = {"crank": {"length": "length"}, "slider": {"mass": "mass", "force": "force", "offset": "length"},
          "pivot": {"x": "length", "y": "length"}}
_TOP = ("name", "rpm", "reference_rpm", "mu1", "damping_ratio", "crank", "links", "slider", "pivot", "parameters")


@dataclass(frozen=True)
class Rig:
    """A mechanism in physical units: every part's quantity in SI by name.

    Attributes
    ----------
    quantities : dict
        ``{"crank.length": 0.04, "phi2.EI": 1.89, ...}`` [SI]; the names of the module's
        table.
    damping_ratio : dict
        Per flexible link, the damping ratio of each of its modes (``{"phi2": (0.02,)}``);
        ``"*"`` for every mode of every link.
    mu1 : float or None
        A constant ``mu1`` as it is: the paper's convention (its damping ratio then
        grows with speed, ``zeta = mu1 V / 2``).
    rpm : (float, float) or None
        The crank's speed range [rev/min].
    reference_rpm : float or None
        The speed where a speed-dependent group is matched: ``mu1 = 2 zeta / V`` from a
        damping ratio, ``F = P / (mbar L**2 omega**2)`` from a force.
    parameters : dict
        Non-dimensional values set as they are, in place of what the quantities give
        (the paper computes with M = 9.2 where its masses give 9.237).
    name, source : str
        What the rig is, and the file it was read from.
    """

    quantities: dict
    damping_ratio: dict = field(default_factory=dict)
    mu1: float | None = None
    rpm: tuple | None = None
    reference_rpm: float | None = None
    parameters: dict = field(default_factory=dict)
    name: str = ""
    source: str = ""

    def __post_init__(self):
        where = f"rig {self.source or self.name or ''}".rstrip()
        q = {}
        for key, value in dict(self.quantities).items():
            q[str(key)] = _finite(value, f"{where}: {key}")
        object.__setattr__(self, "quantities", q)
        zeta = {}
        for link, ratios in dict(self.damping_ratio).items():
            ratios = tuple(_finite(z, f"{where}: damping_ratio of {link}") for z in (
                ratios if isinstance(ratios, (list, tuple)) else (ratios,)))
            if not ratios or not all(0.0 <= z < 1.0 for z in ratios):
                raise ValueError(f"{where}: damping_ratio of {link} = {list(ratios)}: each in [0, 1)")
            zeta[str(link)] = ratios
        object.__setattr__(self, "damping_ratio", zeta)
        if self.mu1 is not None:
            mu1 = _finite(self.mu1, f"{where}: mu1")
            if mu1 < 0:
                raise ValueError(f"{where}: mu1 = {mu1:g}: mu1 >= 0")
            object.__setattr__(self, "mu1", mu1)
        if self.rpm is not None:
            try:
                lo, hi = (float(x) for x in self.rpm)
            except (TypeError, ValueError):
                raise ValueError(f"{where}: rpm is the crank's speed range [a, b] in rev/min, got "
                                 f"{self.rpm!r}") from None
            if not 0 < lo < hi < math.inf:
                raise ValueError(f"{where}: rpm = [{lo:g}, {hi:g}]: the range needs 0 < a < b")
            object.__setattr__(self, "rpm", (lo, hi))
        if self.reference_rpm is not None:
            ref = _finite(self.reference_rpm, f"{where}: reference_rpm")
            if not ref > 0:
                raise ValueError(f"{where}: reference_rpm = {ref:g}: a crank speed > 0 rev/min")
            object.__setattr__(self, "reference_rpm", ref)
        object.__setattr__(self, "parameters", {str(k): _finite(v, f"{where}: parameters.{k}")
                                                for k, v in dict(self.parameters).items()})

    def to_dict(self) -> dict:
        """The rig as plain data (SI), for events.json."""
        return {"name": self.name, "source": self.source, "quantities": dict(self.quantities),
                "damping_ratio": {k: list(v) for k, v in self.damping_ratio.items()}, "mu1": self.mu1,
                "rpm": None if self.rpm is None else list(self.rpm), "reference_rpm": self.reference_rpm,
                "parameters": dict(self.parameters)}

    @classmethod
    def from_dict(cls, d: dict) -> "Rig":
        """Inverse of `to_dict`."""
        return cls(d["quantities"], d.get("damping_ratio") or {}, d.get("mu1"), d.get("rpm"),
                   d.get("reference_rpm"), d.get("parameters") or {}, d.get("name", ""), d.get("source", ""))


def _finite(value, what: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{what}: {value!r} is not a number")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: {value!r} is not a number") from None
    if not math.isfinite(x):
        raise ValueError(f"{what}: {value!r} is not finite")
    return x


def quantity(value, kind: str | None, what: str) -> float:
    """A file's value in SI: a number as it is, or a string ``"value unit"`` whose unit is
    one of `UNITS`' `kind` (None: a pure number)."""
    if isinstance(value, str):
        number, _, unit = value.strip().partition(" ")
        unit = unit.strip()
        x = _finite(number, what)
        if not unit:
            return x
        if kind is None:
            raise ValueError(f"{what}: {value!r} takes no unit (a pure number)")
        try:
            return float(to_si(x, unit, kind))
        except UnitError as err:
            raise ValueError(f"{what}: {value!r}: {err}") from None
    return _finite(value, what)


def _table(doc, key: str, where: str) -> dict:
    table = doc.get(key, {})
    if not isinstance(table, dict):
        raise ValueError(f"{where}: {key} is a table of values, got {table!r}")
    return table


def _known(table: dict, allowed, where: str) -> None:
    unknown = [k for k in table if k not in allowed]
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(unknown)}; known: {', '.join(allowed)}")


def _flexible(name: str, spec: dict, where: str, out: dict) -> tuple:
    """A flexible link's length, EI and mass per length from a file's table (E and I, or a
    rectangular section, for EI; density and area, or the section, for the mass per
    length); returns its damping ratios."""
    v = {k: quantity(x, _FLEXIBLE[k], f"{where}: links.{name}.{k}") for k, x in spec.items() if k != "damping_ratio"}
    if "length" in v:
        out[f"{name}.length"] = v["length"]
    section = v["width"] * v["thickness"] if "width" in v and "thickness" in v else None
    if "EI" in v:
        if "E" in v or "I" in v:
            raise ValueError(f"{where}: links.{name}: give EI, or E with I (or width and thickness), not both")
        out[f"{name}.EI"] = v["EI"]
    elif "E" in v:
        if "I" in v:
            inertia = v["I"]
        elif section is not None:
            inertia = v["width"] * v["thickness"] ** 3 / 12.0   # bending in the thin direction
        else:
            raise ValueError(f"{where}: links.{name}: E needs I, or width and thickness")
        out[f"{name}.EI"] = v["E"] * inertia
    if "mass_per_length" in v:
        if "density" in v:
            raise ValueError(f"{where}: links.{name}: give mass_per_length, or density with area "
                             "(or width and thickness), not both")
        out[f"{name}.mass_per_length"] = v["mass_per_length"]
    elif "density" in v:
        area = v.get("area", section)
        if area is None:
            raise ValueError(f"{where}: links.{name}: density needs area, or width and thickness")
        out[f"{name}.mass_per_length"] = v["density"] * area
    zeta = spec.get("damping_ratio")
    return () if zeta is None else tuple(zeta) if isinstance(zeta, (list, tuple)) else (zeta,)


def rig_from_dict(doc: dict, source: str = "") -> Rig:
    """A `Rig` from a file's content (the module's layout)."""
    where = f"rig {source}".rstrip()
    if not isinstance(doc, dict):
        raise ValueError(f"{where}: a rig is a table of parts, got {type(doc).__name__}")
    _known(doc, _TOP, where)
    quantities, damping = {}, {}
    for part, allowed in _PARTS.items():
        table = _table(doc, part, where)
        _known(table, allowed, f"{where}: {part}")
        for key, value in table.items():
            quantities[f"{part}.{key}"] = quantity(value, allowed[key], f"{where}: {part}.{key}")
    for name, spec in _table(doc, "links", where).items():
        if not isinstance(spec, dict):
            raise ValueError(f"{where}: links.{name} is a table of the link's values, got {spec!r}")
        flexible = any(k in spec for k in ("EI", "E", "I", "mass_per_length", "density", "area", "width",
                                           "thickness", "damping_ratio"))
        if flexible:
            _known(spec, _FLEXIBLE, f"{where}: links.{name}")
            zeta = _flexible(name, spec, where, quantities)
            if zeta:
                damping[name] = zeta
        else:
            _known(spec, _RIGID, f"{where}: links.{name}")
            for key, value in spec.items():
                quantities[f"{name}.{key}"] = quantity(value, _RIGID[key], f"{where}: links.{name}.{key}")
    if "damping_ratio" in doc:
        damping.setdefault("*", doc["damping_ratio"])
    rpm = doc.get("rpm")
    ref = doc.get("reference_rpm")
    return Rig(quantities, damping, doc.get("mu1"), rpm, None if ref is None else quantity(ref, None,
               f"{where}: reference_rpm"), _table(doc, "parameters", where), str(doc.get("name", "")), source)


def load_rig(path) -> Rig:
    """A `Rig` from a TOML (``.toml``) or JSON file; a one-line ValueError naming the file
    and the key for anything it cannot read."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ValueError(f"rig {path}: cannot be read: {err.strerror or err}") from None
    if path.suffix == ".json":
        try:
            doc = json.loads(text)
        except ValueError as err:
            raise ValueError(f"rig {path}: not valid JSON: {err}") from None
    else:
        import tomllib

        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"rig {path}: not valid TOML: {err}") from None
    return rig_from_dict(doc, str(path))
