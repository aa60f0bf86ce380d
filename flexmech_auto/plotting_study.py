"""Figures of several panels for the studies (`flexmech_auto.studies`): resonance curves
overlaid panel by panel, and boundary maps side by side on the same axes.  Draws with
`plotting`'s functions; never runs AUTO.  Every function writes one image atomically."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
from matplotlib.figure import Figure

from .plotting import AMPLITUDE_LABEL, EVENT_MARKERS, draw_boundaries, draw_curve, legend_for_events, save_figure


def plot_curve_panels(panels, path: Path, title: str, ncols: int = 2) -> Path:
    """One panel per entry of `panels`, each ``(panel title, [(curve, label), ...])``:
    the curves overlaid in the colours of matplotlib's cycle (the same label, the same
    colour, in every panel), stable orbits solid, unstable dashed, events marked.  The
    first curve of a panel is drawn widest and the last narrowest, on top, so that
    curves that coincide stay visible, with dashes of one length."""
    n = max(len(panels), 1)
    ncols = min(ncols, n)
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(6.5 * ncols, 4.6 * nrows + 0.4), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    cycle = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    colours: dict = {}
    for ax, (panel_title, drawn) in zip(axes.flat, panels):
        for k, (curve, label) in enumerate(drawn):
            colour = colours.setdefault(label, cycle[len(colours) % len(cycle)])
            before = len(ax.lines)
            # dashes of one length at any width: the dashes of curves that coincide
            # line up, and an unstable stretch stays dashed however many are drawn
            with matplotlib.rc_context({"lines.scale_dashes": False}):
                draw_curve(ax, curve, colour, label)
            widen = 1.0 + 2.0 * (len(drawn) - 1 - k) / max(len(drawn) - 1, 1)
            for line in ax.lines[before:]:
                if line.get_linestyle() != "None":
                    line.set_linewidth(line.get_linewidth() * widen)
        legend_for_events(ax, sorted({e.type for c, _ in drawn for e in c.events}, key=list(EVENT_MARKERS).index))
        ax.set_title(panel_title)
        ax.set_xlabel("non-dimensional crank speed V")
        ax.set_ylabel(AMPLITUDE_LABEL, fontsize=8)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    fig.suptitle(title)
    return save_figure(fig, path)


def plot_boundary_panels(maps, path: Path, title: str, label_at: float | None = None,
                         V_range: tuple | None = None, p_range: tuple | None = None) -> Path:
    """`plotting.draw_boundaries` of every map of `maps`, each ``(panel title,
    boundaries, bands)``, side by side on the same axes of V and the maps' parameter
    (`V_range` and `p_range` when given, else all that is drawn), with one legend below."""
    n = max(len(maps), 1)
    fig = Figure(figsize=(5.6 * n, 6.4), layout="constrained")
    axes = fig.subplots(1, n, squeeze=False, sharex=True, sharey=True)[0]
    limits = []
    for ax, (panel_title, boundaries, bands) in zip(axes, maps):
        draw_boundaries(ax, boundaries, bands, label_at)
        ax.set_title(panel_title, fontsize=10)
        limits.append((ax.get_xlim(), ax.get_ylim()))
    handles, labels = axes[0].get_legend_handles_labels()
    for ax in axes:
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    for ax in axes[1:]:
        ax.set_ylabel("")
    if limits:
        axes[0].set_xlim(V_range or (min(x[0][0] for x in limits), max(x[0][1] for x in limits)))
        axes[0].set_ylim(p_range or (min(x[1][0] for x in limits), max(x[1][1] for x in limits)))
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8, frameon=False)
    fig.suptitle(title)
    return save_figure(fig, path)
