"""What a generated C file needs besides the equations (`ModelSpec`).  Plain data, no
SymPy: the catalog, and with it a warm pipeline call, reads it without deriving anything."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping


@dataclass(frozen=True)
class ModelSpec:
    """What the C file needs besides the equations: its name, origin and start point.

    Attributes
    ----------
    name : str
        Model (and file) name, e.g. ``slider_crank``.
    origin : str
        The call that builds the mechanism, for the header.
    start : mapping name -> value
        Parameter values of STPNT that differ from the defaults (the homotopy start,
        e.g. ``{"R1": 0.0}`` where gamma = 0 is an exact periodic orbit).
    start_note : str
        One line saying why STPNT's state is an exact solution.
    description : str
        One paragraph on the model, for the file's top comment.
    """

    name: str
    origin: str
    start: Mapping[str, float]
    start_note: str
    description: str
