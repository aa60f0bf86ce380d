"""The modes study's case and its results: the paper's Fig. 4 slider-crank (section
4.1.1) with its speed range and amplitude stop, the boundary maps drawn side by side,
and the dataclasses `studies.modes.run_modes_study` returns (`ModesStudy`, with a
`BoundaryCase` per map).  Shared by the study and its report (`studies.modes_report`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..maps.boundaries import Boundaries
from ..reference import SLIDER_CRANK_F, SLIDER_CRANK_MU1

BASE_MODEL = "slider_crank"
# The Fig. 4 study of studies.paper.slider_crank_study.
VALUES = {"M": 2.0, "mu1": SLIDER_CRANK_MU1, "F": SLIDER_CRANK_F}
V_MIN, V_MAX, AMP_MAX = 0.1, 1.35, 0.5
# The boundary maps (the Makefile's `boundaries` target, default seeds, no sweep).
BOUNDARY_R1 = (0.01, 0.25)
BOUNDARY_V = (0.2, 1.4)
# (modes, kinematics) of the maps drawn side by side; the first is the reference.
BOUNDARY_MAPS = ((1, "simplified"), (2, "simplified"), (1, "exact"))


@dataclass(frozen=True)
class BoundaryCase:
    """One boundary map of the study: its model, maps.boundaries' result, its bands, and
    the wall time it took."""

    label: str
    model: str
    boundaries: Boundaries
    bands: list
    seconds: float
    off_locus: int          # events of its curves on no locus
    on_loci: dict = field(default_factory=dict)    # `loci_events`


@dataclass
class ModesStudy:
    """What `run_modes_study` computed and wrote.

    `curves` maps (model, R1) to its curve; `groups` R1 to its EventGroups over the mode
    counts; `kinematics` (R1, n_modes) to the simplified-exact KinematicsPairs; `maps`
    the boundary maps by label (the first the 1-mode reference) and `offsets` each other
    map's LocusOffsets against it (and `offsets_back` the reference's against each);
    `problems` every unresolved change, early end and failed case; `timings` seconds by
    step; `files` what was written."""

    out: Path
    R1_values: tuple
    modes: tuple
    exact_modes: tuple
    curves: dict
    groups: dict
    kinematics: dict
    maps: dict
    offsets: dict
    offsets_back: dict
    duplicates: dict
    problems: list
    summary: str
    timings: dict
    files: dict = field(default_factory=dict)
