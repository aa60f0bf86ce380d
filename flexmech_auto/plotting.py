"""Figures like the paper's (matplotlib only).  Takes analysis objects; never runs AUTO,
never parses files, never generates code.  Every function writes one image atomically."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import numpy as np
# Figures drawn on their own Agg canvas (no pyplot, no backend state): a tenth of a
# second less for every `flexmech curve`, and safe in worker processes.
from matplotlib.figure import Figure

from .analysis.resonance import EVENT_MEANING, ResonanceCurve

EVENT_MARKERS = {"LP": ("v", "tab:red"), "PD": ("s", "tab:blue"), "TR": ("D", "tab:green"), "BP": ("x", "k")}


def _runs(mask: np.ndarray):
    """(start, stop) index pairs of runs of equal values, each overlapping the next by one
    point so that the drawn line has no gaps at a change of stability."""
    edges = np.flatnonzero(mask[1:] != mask[:-1]) + 1
    starts = np.r_[0, edges]
    stops = np.r_[edges, len(mask)]
    for a, b in zip(starts, stops):
        yield a, min(b + 1, len(mask)), bool(mask[a])


def draw_curve(ax, curve: ResonanceCurve, color, label: str, x_scale: float = 1.0, y_scale: float = 1.0) -> None:
    """Stable orbits solid, unstable dashed, events marked (paper Fig. 4 style)."""
    first = True
    for k in range(curve.n_pieces):
        idx = np.flatnonzero(curve.piece == k)      # pieces are drawn apart, never joined
        V, amp, stable_k = curve.V[idx], curve.amplitude[idx], curve.stable[idx]
        for a, b, stable in _runs(stable_k):
            ax.plot(V[a:b] * x_scale, amp[a:b] * y_scale, color=color,
                    ls="-" if stable else "--", lw=1.6 if stable else 1.0, label=label if first else None)
            first = False
    for e in curve.events:
        marker, ecolor = EVENT_MARKERS.get(e.type, ("o", "k"))
        ax.plot(e.V * x_scale, e.amplitude * y_scale, marker=marker, color=ecolor, ms=6, mfc="none", mew=1.5)


def _legend_for_events(ax, kinds) -> None:
    for kind in kinds:
        marker, color = EVENT_MARKERS[kind]
        ax.plot([], [], marker=marker, color=color, ls="none", mfc="none", mew=1.5, label=f"{kind}: {EVENT_MEANING[kind]}")
    ax.plot([], [], color="0.3", ls="-", label="stable period-1")
    ax.plot([], [], color="0.3", ls="--", lw=1.0, label="unstable period-1")


def save_figure(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{os.getpid()}{path.suffix}")
    fig.savefig(tmp, dpi=150, bbox_inches="tight")
    os.replace(tmp, path)
    return path


def plot_resonance_curves(curves: list[ResonanceCurve], path: Path, title: str, labels: list[str] | None = None,
                          beam_limit: float | None = 0.15) -> Path:
    """Amplitude max|gamma| vs V for several curves on one axes (paper Fig. 4)."""
    fig = Figure(figsize=(7.5, 5.0))
    ax = fig.subplots()
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, curve in enumerate(curves):
        label = labels[k] if labels else ", ".join(f"{n} = {v:g}" for n, v in curve.parameters.items() if n == "R1")
        draw_curve(ax, curve, colors[k % len(colors)], label)
    kinds = sorted({e.type for c in curves for e in c.events}, key=list(EVENT_MARKERS).index)
    _legend_for_events(ax, kinds)
    if beam_limit is not None:
        ax.axhline(beam_limit, color="0.6", lw=0.8, ls=":")
        ax.text(ax.get_xlim()[0], beam_limit, " beam-theory limit (paper: amplitudes > 0.15)", va="bottom",
                fontsize=7, color="0.4")
    ax.set_xlabel("non-dimensional crank speed V  (crank speed / first natural frequency)")
    ax.set_ylabel(r"amplitude  max$|\gamma|$  (mid-span deflection / L)")
    ax.set_title(title)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return save_figure(fig, path)


ZONE_COLORS = {"jump": "#f4a6a6", "period doubling": "#a6c8f4", "mixed": "#d0d0d0"}
LOCUS_COLORS = {"LP": "tab:red", "PD": "tab:blue"}


def plot_boundaries(boundaries, zones, path: Path, title: str, label_R1: float | None = None) -> Path:
    """Instability zones in the (V, R1) plane (paper Fig. 5): loci as lines (J: folds,
    P: period doublings), sweep events as markers, unstable stretches of each sweep
    curve shaded by kind, and the events of the curve nearest `label_R1` labelled."""
    fig = Figure(figsize=(7.5, 5.5))
    ax = fig.subplots()
    R1s = sorted({z.R1 for z in zones} | {p.R1 for p in boundaries.points})
    step = (R1s[-1] - R1s[0]) / max(len(R1s) - 1, 1) if len(R1s) > 1 else 0.01
    for z in zones:
        ax.fill_between([z.V_low, z.V_high], z.R1 - step / 2, z.R1 + step / 2, color=ZONE_COLORS[z.kind], lw=0)
    for locus in boundaries.loci:
        ax.plot(locus.V, locus.R1, color=LOCUS_COLORS[locus.type], lw=1.4)
    for kind, marker in (("LP", "v"), ("PD", "s")):
        pts = [p for p in boundaries.points if p.type == kind]
        ax.plot([p.V for p in pts], [p.R1 for p in pts], marker, color=LOCUS_COLORS[kind], mfc="none", ms=4, ls="none")
    if label_R1 is not None and boundaries.points:
        nearest = min(R1s, key=lambda r: abs(r - label_R1))
        for p in boundaries.points:
            if p.R1 == nearest:
                ax.annotate(p.label, (p.V, p.R1), textcoords="offset points", xytext=(3, 4), fontsize=7)
    for kind, color in ZONE_COLORS.items():
        ax.fill_between([], [], [], color=color, label=f"{kind} zone (unstable period-1)")
    ax.plot([], [], color=LOCUS_COLORS["LP"], label="J: fold (jump) locus, AUTO ISW=2")
    ax.plot([], [], color=LOCUS_COLORS["PD"], label="P: period-doubling locus, AUTO ISW=2")
    ax.plot([], [], "v", color="0.3", mfc="none", ls="none", label="sweep events")
    ax.set_xlabel("non-dimensional crank speed V")
    ax.set_ylabel("non-dimensional crank length R1 = a / L")
    ax.set_title(title)
    ax.set_xlim(min(z.V_low for z in zones) * 0.95 if zones else None)
    ax.set_ylim(0, R1s[-1] + step)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    return save_figure(fig, path)


def plot_experiment(cases, rig, path: Path, title: str) -> Path:
    """Resonance curves in physical units (paper Fig. 6): crank speed in rpm against the
    rod's mid-span deflection in inches (gamma L: the one mode is 1 at mid-span)."""
    fig = Figure(figsize=(7.5, 5.0))
    ax = fig.subplots()
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    to_rpm = rig.rpm_from_V(1.0)
    to_in = rig.deflection(1.0, "in")
    for k, case in enumerate(cases):
        draw_curve(ax, case.curve, colors[k % len(colors)], f"crank {case.crank_length_in:g} in (R1 = {case.R1:.4f})",
                   x_scale=to_rpm, y_scale=to_in)
    _legend_for_events(ax, sorted({e.type for c in cases for e in c.curve.events}, key=list(EVENT_MARKERS).index))
    ax.set_xlabel("crank speed [rpm]")
    ax.set_ylabel("mid-span rod deflection [in]")
    ax.set_title(title)
    ax.set_ylim(0, 0.15 * to_in * 1.4)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    return save_figure(fig, path)
