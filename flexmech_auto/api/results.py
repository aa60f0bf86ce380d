"""The results the API's calls return (`Curve`, `BoundaryMap`, `CascadeMap`): plain
records over the core's own (`analysis.resonance.ResonanceCurve`,
`maps.boundaries.Boundaries`, `maps.cascade`'s branches), each with the ``plot()`` of the
matching `flexmech` command's figure.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.boundaries import BoundaryPoint, Locus
from ..analysis.resonance import Event, RejectedLabel, ResonanceCurve, Unresolved
from ..analysis.zones import Band
from ..catalog import catalog_entry
from ..maps.boundaries import Boundaries


@dataclass(frozen=True)
class Curve:
    """One resonance curve (paper Figs. 4 and 8): the periodic orbits of the crank-driven
    mechanism against the crank speed V, with their stability and every event.

    Attributes
    ----------
    data : ResonanceCurve
        The curve itself: arrays `V`, `amplitude` (``max |gamma|`` over the orbit, the
        rod's mid-span deflection / L), `stable`, `piece`, the Floquet multipliers, and
        AUTO's raw files (`raw`, empty when computed with ``out=None``).
    out : Path or None
        The directory holding ``curve.csv``, ``multipliers.csv``, ``events.json``,
        ``curve.png`` (CLI) and AUTO's files in ``raw/``.
    """

    data: ResonanceCurve
    out: Path | None = None

    @property
    def model(self) -> str:
        return self.data.model

    @property
    def parameters(self) -> dict:
        """Parameter values of the curve by name (V excepted: it is swept)."""
        try:
            swept = catalog_entry(self.data.model).continuation
        except ValueError:      # a model of no catalog: the crank speed is V
            swept = "V"
        return {k: v for k, v in self.data.parameters.items() if k != swept}

    @property
    def events(self) -> list[Event]:
        """Folds (LP, jumps), flips (PD, period doublings) and tori (TR), in order along
        the curve, each located by AUTO and confirmed by the Floquet multipliers."""
        return list(self.data.events)

    @property
    def rejected(self) -> list[RejectedLabel]:
        """AUTO labels the multipliers contradict, with the reason."""
        return list(self.data.rejected)

    @property
    def unresolved(self) -> list[Unresolved]:
        """Stability changes no AUTO run could locate, with their bracket."""
        return list(self.data.unresolved)

    @property
    def V(self) -> np.ndarray:
        return self.data.V

    @property
    def amplitude(self) -> np.ndarray:
        return self.data.amplitude

    @property
    def stable(self) -> np.ndarray:
        return self.data.stable

    def plot(self, ax=None, label: str | None = None, color=None):
        """Amplitude against V, stable orbits solid and unstable dashed, events marked
        (paper Fig. 4).  Draws on `ax` (default: a new pyplot figure); returns the Axes."""
        from ..plotting import EVENT_MARKERS, draw_curve, legend_for_events

        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(7.5, 5.0))
        label = label or ", ".join(f"{k} = {v:g}" for k, v in self.parameters.items())
        # one colour of matplotlib's cycle per curve drawn on these axes
        drawn = getattr(ax, "_flexmech_curves", 0)
        ax._flexmech_curves = drawn + 1
        draw_curve(ax, self.data, color or f"C{drawn % 10}", label)
        legend_for_events(ax, sorted({e.type for e in self.events}, key=list(EVENT_MARKERS).index))
        ax.set_xlabel("crank speed V")
        ax.set_ylabel(r"amplitude max$|\gamma|$")
        ax.legend(fontsize=8)
        return ax


@dataclass(frozen=True)
class BoundaryMap:
    """Stability boundaries in the plane of V and one parameter, `parameter` (paper
    Figs. 5 and 9: R1; any other, S3, M, ..., alike).

    Attributes
    ----------
    loci : list of Locus
        AUTO's two-parameter continuations (ISW=2) of folds (LP), flips (PD) and tori
        (TR), each with its arrays `p` (the parameter), `V` and `amplitude`.
    points : list of BoundaryPoint
        The folds, flips and tori of every curve, labelled J1, P2, ... along each as the
        paper does (T1, T2, ... for tori), each at its curve's value `p`.
    bands : list of Band
        The instability zones, each between the two loci that bound it.
    curves : list of Curve
        The seed curves, the curves added between the loci's crossings and any sweep.
    seeds, fills : tuple of float
        The parameter's values of the seed curves and of the added ones.
    missed : list of BoundaryPoint
        Events of a cross-checking sweep that lay on no seed locus.
    out : Path or None
    """

    loci: list[Locus]
    points: list[BoundaryPoint]
    bands: list[Band]
    curves: list[Curve]
    seeds: tuple
    fills: tuple
    missed: list[BoundaryPoint]
    out: Path | None = None
    result: Boundaries | None = None     # maps.boundaries' own record (cases, raw files)

    @property
    def parameter(self) -> str:     # the parameter the map runs over (R1, S3, M, ...)
        return self.result.parameter

    def plot(self, ax=None, label_at: float | None = None):
        """The zones shaded between their loci, the loci and the curves' events (paper
        Fig. 5).  Draws on `ax` (default: a new pyplot figure); returns the Axes."""
        from ..plotting import draw_boundaries

        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(7.5, 5.5))
        draw_boundaries(ax, self.result, self.bands, label_at=label_at)
        return ax


@dataclass(frozen=True)
class CascadeMap:
    """A period-doubling cascade: the period-1 curve and the branches born at its flips,
    theirs, ... (`maps.cascade.compute_cascade`).

    Attributes
    ----------
    branches : list of cascade.Branch
        Each with its `period` in crank turns, its `parent` branch, the flip it was born
        at (`origin`) and its curve (points, confirmed events).
    sequences : list of cascade.Sequence
        Successive flips down each line of descent, with the Feigenbaum ratios and the
        estimated accumulation speed.
    out : Path or None
    dropped : list
        (parent branch number, flip, period, reason) of each flip whose doubled branch
        only retraced its parent's orbits (`analysis.retrace`).  Every branch's unresolved
        changes are in its ``curve.unresolved`` (and at the top of ``cascade.json``).
    """

    branches: list
    sequences: list
    links: list
    out: Path | None = None
    dropped: list = field(default_factory=list)    # (parent, flip, period, why): doubled branches that only retraced

    def plot(self, ax=None):
        """Amplitude against V of every branch, coloured by period; returns the Axes."""
        from ..plotting import draw_cascade

        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(7.5, 5.0))
        draw_cascade(ax, self.branches)
        ax.set_xlabel("crank speed V")
        ax.set_ylabel(r"amplitude max$|\gamma|$")
        ax.legend(fontsize=8)
        return ax
