"""A rig in physical units on a model's runs: its mapping onto the model's parameters
(`model_rig`, from the model's cached part dimensions), the API's ``rig=`` and ``rpm=``
(`with_rig`), and the mapping written beside the results (`write_rig`): a ``rig`` entry in
every events.json under the output, with each event in rpm and mm, and ``rpm`` and
``*_mm`` columns beside V and the amplitudes in its CSV files.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import os
import re
from pathlib import Path

from ..atomic import write_text_atomic
from ..catalog import model_name
from ..physical import Rig, RigMapping, load_rig, map_rig, rig_from_dict
from ..runner import AutoInstall
from .model import prepare_model
from .store import add_rig

# The CSV columns that are the reference link's deflection over L (a curve's amplitude,
# a Poincare point's gamma): each gets a column in mm beside it.
_DEFLECTION = re.compile(r"^(amplitude|gamma\d*)$")


def as_rig(rig) -> Rig:
    """A `Rig` from a rig, a file path (TOML or JSON) or a dict of a file's content."""
    if isinstance(rig, Rig):
        return rig
    if isinstance(rig, (str, os.PathLike)):
        return load_rig(rig)
    if isinstance(rig, dict):
        return rig_from_dict(rig)
    raise ValueError(f"rig takes a Rig, a rig file (.toml or .json) or a dict, got {type(rig).__name__}")


def model_rig(name: str, rig, install: AutoInstall | None = None, free=()) -> RigMapping:
    """`rig` on the parameters of model `name` (the catalog's name, its modes and kinematics
    included), through the part dimensions of the model's cached table (`prepare_model`);
    `free` the parameters a map ranges over."""
    rig = as_rig(rig)
    table = prepare_model(name, install).parameters
    return map_rig(rig, name, table.dimensions, table.defaults.items(), free)


def with_rig(speeds: str = "range", mapped: bool = False):
    """The API's ``rig=`` and ``rpm=`` on a call ``func(model, **kwargs)``.

    With ``rig`` (a `Rig`, a file or a dict), its mapping sets every parameter the call
    does not give itself (a given one wins, and events.json says so), and the crank's
    speeds come in rpm: ``rpm=(a, b)`` (default the rig's range) for V_min and V_max when
    `speeds` is ``"range"``, ``rpm=[r1, r2, ...]`` for V when it is ``"list"``.  For a
    map (`mapped`), its own parameter (``over=(NAME, a, b)``, else R1) is not taken from
    the rig.  The results get the mapping (`write_rig`) when they have a directory."""
    def wrap(func):
        @functools.wraps(func)
        def call(model, *args, rig=None, rpm=None, **kwargs):
            if rig is None:
                if rpm is not None:
                    raise ValueError("rpm= gives crank speeds in rev/min, which need a rig (rig=FILE) to convert; "
                                     "without one give V")
                return func(model, *args, **kwargs)
            over = kwargs.get("over")
            free = () if not mapped else ("R1",) if over is None else (over[0] if isinstance(over, (tuple, list))
                                                                       else over,)
            name = model_name(model, kwargs.get("modes"), kwargs.get("kinematics"))
            mapping = model_rig(name, rig, AutoInstall.locate(kwargs.get("auto_dir")), free)
            given = {k: kwargs[k] for k in mapping.parameters if k in kwargs}
            for k, v in mapping.parameters.items():
                kwargs.setdefault(k, v)
            if speeds == "range":
                if rpm is not None and ("V_min" in kwargs or "V_max" in kwargs):
                    raise ValueError("give the crank's speeds once: rpm=(a, b) or V_min/V_max, not both")
                if rpm is not None or not ("V_min" in kwargs or "V_max" in kwargs):
                    kwargs["V_min"], kwargs["V_max"] = mapping.V_range(None if rpm is None else _pair(rpm))
            elif rpm is not None:
                if kwargs.get("V") is not None:
                    raise ValueError("give the crank's speeds once: rpm=[...] or V=[...], not both")
                kwargs["V"] = [float(mapping.V_from_rpm(float(r))) for r in rpm]
            result = func(model, *args, **kwargs)
            if kwargs.get("out") is not None:
                write_rig(Path(kwargs["out"]), mapping, given)
            return result
        call.__doc__ = (call.__doc__ or "") + RIG_DOC
        return call
    return wrap


RIG_DOC = """
    Physical units: ``rig=`` (a rig file, TOML or JSON, a `physical.Rig` or a dict) sets the
    parameters from the mechanism's lengths, sections, masses and damping
    (`physical.map_rig`; a parameter given here wins), and ``rpm=`` gives the crank's speeds
    in rev/min (default the rig's range); the mapping goes into every events.json of
    `out`, with rpm and mm columns beside V and the amplitudes in its CSV files.
"""


def _pair(rpm) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in rpm)
    except (TypeError, ValueError):
        raise ValueError(f"rpm takes the crank's speed range (a, b) in rev/min, got {rpm!r}") from None
    if not 0 < lo < hi:
        raise ValueError(f"rpm takes a range (a, b) with 0 < a < b rev/min, got {rpm!r}")
    return lo, hi


def rig_block(mapping: RigMapping, events: list, given: dict | None = None) -> dict:
    """What events.json records of a rig: the mapping (`RigMapping.to_dict`), the parameters
    the call gave in its place, and every event in rpm, mm and damping ratio."""
    block = mapping.to_dict()
    block["given_instead"] = {k: float(v) for k, v in (given or {}).items()}
    mu1 = mapping.parameters.get("mu1")
    block["events"] = [{"type": e["type"], "V": e["V"], "rpm": float(mapping.rpm_from_V(e["V"])),
                        "amplitude": e["amplitude"], "deflection_mm": float(mapping.deflection_mm(e["amplitude"])),
                        "damping_ratio": None if mu1 is None else mu1 * e["V"] / 2.0}
                       for e in events if "V" in e and "amplitude" in e]
    return block


def write_rig(out: Path, mapping: RigMapping, given: dict | None = None) -> None:
    """The mapping beside the results in `out`: a ``rig`` entry in every events.json
    below it (`store.add_rig`), ``rpm`` and ``*_mm`` columns in every CSV file with a V
    column (AUTO's raw files left alone)."""
    out = Path(out)
    for path in sorted(out.rglob("events.json")):
        if "raw" in path.relative_to(out).parts:
            continue
        try:
            events = json.loads(path.read_text()).get("events", [])
        except (OSError, ValueError):
            continue
        add_rig(path.parent, rig_block(mapping, events if isinstance(events, list) else [], given))
    for path in sorted(out.rglob("*.csv")):
        if "raw" not in path.relative_to(out).parts:
            physical_columns(path, mapping)


def physical_columns(path: Path, mapping: RigMapping) -> bool:
    """``rpm`` after the ``V`` column and ``<column>_mm`` after each deflection column
    (`_DEFLECTION`) of the CSV file `path`, rewritten atomically (columns of an earlier
    rig replaced); False for a file without a V column."""
    rows = list(csv.reader(io.StringIO(path.read_text())))
    if not rows or "V" not in rows[0]:
        return False
    header = rows[0]
    derived = {k for k, h in enumerate(header) if h == "rpm" or (h.endswith("_mm") and _DEFLECTION.match(h[:-3]))
               or h == "deflection_mm"}
    new = []
    for row in rows:
        if len(row) != len(header):
            return False
        out_row = []
        for k, (h, cell) in enumerate(zip(header, row)):
            if k in derived:
                continue
            out_row.append(cell)
            if h == "V" or _DEFLECTION.match(h):
                if row is header:
                    out_row.append("rpm" if h == "V" else "deflection_mm" if h == "amplitude" else f"{h}_mm")
                else:
                    out_row.append(_scaled(cell, mapping.rpm_from_V if h == "V" else mapping.deflection_mm))
        new.append(out_row)
    text = io.StringIO()
    csv.writer(text, lineterminator="\n").writerows(new)
    write_text_atomic(path, text.getvalue())
    return True


def _scaled(cell: str, scale) -> str:
    try:
        return repr(float(scale(float(cell))))
    except ValueError:
        return ""


def rig_of(out) -> RigMapping | None:
    """The rig mapping a result directory's events.json records (None without one)."""
    try:
        doc = json.loads((Path(out) / "events.json").read_text())
    except (OSError, ValueError):
        return None
    block = doc.get("rig") if isinstance(doc, dict) else None
    return None if not block else RigMapping.from_dict(block)
