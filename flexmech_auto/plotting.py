"""Figures like the paper's (matplotlib only).  Takes analysis objects; never runs AUTO,
never parses files, never generates code.  Every function writes one image atomically."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
# Figures drawn on their own Agg canvas (no pyplot, no backend state): a tenth of a
# second less for every `flexmech curve`, and safe in worker processes.
from matplotlib.figure import Figure

from .analysis.resonance import EVENT_MEANING, ResonanceCurve
from .atomic import write_atomic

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


def legend_for_events(ax, kinds, orbits: str = "period-1") -> None:
    """Legend entries for the event markers of `kinds` and the two line styles (stable
    and unstable `orbits`), each once on an axes however many curves are drawn on it."""
    have = {line.get_label() for line in ax.get_lines()}
    for kind in kinds:
        marker, color = EVENT_MARKERS[kind]
        label = f"{kind}: {EVENT_MEANING[kind]}"
        if label not in have:
            ax.plot([], [], marker=marker, color=color, ls="none", mfc="none", mew=1.5, label=label)
    for label, style, width in ((f"stable {orbits}", "-", 1.6), (f"unstable {orbits}", "--", 1.0)):
        if label not in have:
            ax.plot([], [], color="0.3", ls=style, lw=width, label=label)


AMPLITUDE_LABEL = r"amplitude  max$|\gamma|$  (mid-span deflection / L)"


def warm_up() -> None:
    """Draw a small PNG in memory with the fonts, the mathtext and the PNG writer of the
    real figures.

    Called from a thread while AUTO runs (`flexmech curve`): matplotlib's imports, its
    font files, its mathtext parser and Pillow then cost the user nothing
    (bench/README.md)."""
    import io

    fig = Figure(figsize=(2.0, 1.5))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], "v-", label="LP")
    ax.set_title("V")
    ax.set_ylabel(AMPLITUDE_LABEL)
    ax.legend(fontsize=8)
    ax.text(0, 0, "x", fontsize=7)
    fig.savefig(io.BytesIO(), dpi=150, format="png")


def fixed_margins(fig, title: str) -> None:
    """Margins for a 7.5 in wide figure with one axes, its axis labels and `title`: the
    figure is then drawn once, where ``bbox_inches="tight"`` draws it twice (0.15 against
    0.08 s for a curve's PNG; bench/README.md, "Changes and what they saved")."""
    lines = title.count("\n") + 1
    height = fig.get_figheight()
    fig.subplots_adjust(left=0.095, right=0.975, bottom=0.5 / height, top=1 - (0.25 + 0.2 * lines) / height)


# zlib level of the PNGs: 1 writes a curve's figure in about 0.6 of the default's (6)
# time, for files about a third larger (80 against 60 KiB)
PNG_COMPRESS_LEVEL = 1


def save_figure(fig, path: Path, tight: bool = True) -> Path:
    """Write `fig` to `path` atomically (a temporary file, then a rename), at 150 dpi;
    trimmed to its artists when `tight`, else as laid out (`fixed_margins`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    kind = path.suffix.lstrip(".") or "png"
    extra = {"pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL}} if kind == "png" else {}
    write_atomic(path, lambda tmp: fig.savefig(tmp, format=kind, dpi=150, bbox_inches="tight" if tight else None,
                                               **extra))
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
    legend_for_events(ax, kinds)
    if beam_limit is not None:
        ax.axhline(beam_limit, color="0.6", lw=0.8, ls=":")
        ax.text(ax.get_xlim()[0], beam_limit, " beam-theory limit (paper: amplitudes > 0.15)", va="bottom",
                fontsize=7, color="0.4")
    return _finish_amplitude_figure(fig, ax, path, title,
                                    "non-dimensional crank speed V  (crank speed / first natural frequency)",
                                    AMPLITUDE_LABEL)


def _finish_amplitude_figure(fig, ax, path: Path, title: str, xlabel: str, ylabel: str) -> Path:
    """Labels, title, amplitudes from 0, grid and legend of an amplitude-against-speed
    figure, laid out with `fixed_margins` and written to `path`."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fixed_margins(fig, title)
    return save_figure(fig, path, tight=False)


ZONE_COLORS = {"jump": "#f4a6a6", "period doubling": "#a6c8f4", "torus": "#a6e0b0", "mixed": "#d0d0d0"}
LOCUS_COLORS = {"LP": "tab:red", "PD": "tab:blue", "TR": "tab:green"}
# The events of a map, their markers and the words of their loci in the legend.
LOCUS_MARKERS = {"LP": "v", "PD": "s", "TR": "D"}
LOCUS_WORDS = {"LP": "J: fold (jump) locus", "PD": "P: period-doubling locus", "TR": "T: torus locus"}


def _label_offsets(points) -> list[tuple[int, int]]:
    """Offsets (in points) of the labels of events along one curve: above right, and
    alternately below where a neighbour is nearer than a label's width in V."""
    if not points:
        return []
    order = sorted(range(len(points)), key=lambda k: points[k].V)
    span = max(p.V for p in points) - min(p.V for p in points) or 1.0
    offsets = [(3, 4)] * len(points)
    up = True
    for prev, k in zip(order, order[1:]):
        up = not up if points[k].V - points[prev].V < 0.035 * span else True
        offsets[k] = (3, 4) if up else (3, -10)
    return offsets


def plot_boundaries(boundaries, bands, path: Path, title: str, label_at: float | None = None) -> Path:
    """`draw_boundaries` on a figure of its own, with `title`, written to `path`."""
    fig = Figure(figsize=(7.5, 5.5))
    ax = fig.subplots()
    draw_boundaries(ax, boundaries, bands, label_at)
    ax.set_title(title)
    return save_figure(fig, path)


def draw_boundaries(ax, boundaries, bands, label_at: float | None = None) -> None:
    """Instability zones in the plane of V and the map's parameter p
    (`boundaries.parameter`, named on the axis by `boundaries.label`; paper Fig. 5: R1):
    loci as lines (J: folds, P: period doublings, T: tori), each zone shaded by kind
    between the loci that bound it (`analysis.zones.follow_zones`), the seed curves'
    values of p as thin lines with their events, the events of the further curves as
    small markers, and the events of the curve nearest `label_at` labelled."""
    for band in bands:
        ax.fill_betweenx(band.p, band.V_low, band.V_high, color=ZONE_COLORS[band.kind], lw=0)
    for locus in boundaries.loci:
        ax.plot(locus.V, locus.p, color=LOCUS_COLORS[locus.type], lw=1.4)
    seeds = set(getattr(boundaries, "seeds", ()) or ())
    for r in sorted(seeds):
        ax.axhline(r, color="0.55", lw=0.6, ls=":")
    for kind, marker in LOCUS_MARKERS.items():
        seeded = [p for p in boundaries.points if p.type == kind and (not seeds or p.p in seeds)]
        swept = [p for p in boundaries.points if p.type == kind and seeds and p.p not in seeds]
        ax.plot([p.V for p in seeded], [p.p for p in seeded], marker, color=LOCUS_COLORS[kind], mfc="none", ms=5,
                mew=1.3, ls="none")
        ax.plot([p.V for p in swept], [p.p for p in swept], marker, color=LOCUS_COLORS[kind], mfc="none", ms=3,
                mew=0.7, alpha=0.8, ls="none")
    values = sorted({p.p for p in boundaries.points} | seeds)
    if label_at is not None and values:
        nearest = min(values, key=lambda r: abs(r - label_at))
        on_curve = [p for p in boundaries.points if p.p == nearest]
        for p, offset in zip(on_curve, _label_offsets(on_curve)):
            ax.annotate(p.label, (p.V, p.p), textcoords="offset points", xytext=offset, fontsize=7)
    drawn = {b.kind for b in bands} | {"jump", "period doubling", "mixed"}
    for kind, color in ZONE_COLORS.items():
        if kind in drawn:
            ax.fill_between([], [], [], color=color, label=f"{kind} zone (unstable period-1)")
    for kind in LOCUS_MARKERS:
        if kind != "TR" or any(x.type == kind for x in list(boundaries.loci) + list(boundaries.points)):
            ax.plot([], [], color=LOCUS_COLORS[kind], label=f"{LOCUS_WORDS[kind]}, AUTO ISW=2")
    if seeds:
        ax.plot([], [], "v", color="0.3", mfc="none", ms=5, ls=":", lw=0.6, label="seed curves and their events")
        if any(p.p not in seeds for p in boundaries.points):
            fills = set(getattr(boundaries, "fills", ()) or ())
            kinds = {"fill" if p.p in fills else "sweep" for p in boundaries.points if p.p not in seeds}
            words = {"fill": "curves added between the loci's crossings", "sweep": "the cross-check sweep"}
            ax.plot([], [], "v", color="0.3", mfc="none", ms=3, ls="none",
                    label="events of " + " and ".join(words[k] for k in sorted(kinds)))
    else:
        ax.plot([], [], "v", color="0.3", mfc="none", ls="none", label="sweep events")
    ax.set_xlabel("non-dimensional crank speed V")
    ax.set_ylabel(boundaries.label or boundaries.parameter)
    V_low = [float(np.min(b.V_low)) for b in bands] + [float(np.min(l.V)) for l in boundaries.loci]
    if V_low:
        ax.set_xlim(min(V_low) * 0.95, None)
    top = [float(np.max(b.p)) for b in bands] + [float(np.max(l.p)) for l in boundaries.loci] + values
    bottom = [float(np.min(b.p)) for b in bands] + [float(np.min(l.p)) for l in boundaries.loci] + values
    if top:
        # from 0 for a parameter from near 0 (Fig. 5's R1, M from 1 to 10), else from the
        # lowest value drawn
        near_zero = 0 <= min(bottom) <= 0.15 * max(top)
        # a map of one value of its parameter (one seed, no locus): a band around it
        span = max(top) - min(bottom) or 0.1 * abs(max(top)) or 0.1
        low = 0.0 if near_zero else min(bottom) - 0.03 * span
        ax.set_ylim(low, max(top) + 0.03 * max(max(top) - low, span))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")


PERIOD_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def draw_cascade(ax, branches, x_scale: float = 1.0, y_scale: float = 1.0) -> None:
    """Amplitude against V of every branch of a cascade (`cascade.Branch`), coloured by
    its period in crank turns, stable orbits solid and unstable dashed, events marked."""
    seen = set()
    for b in sorted(branches, key=lambda b: b.period):
        color = PERIOD_COLORS[min(int(np.log2(b.period)), len(PERIOD_COLORS) - 1)]
        label = None if b.period in seen else f"period {b.period}"
        seen.add(b.period)
        draw_curve(ax, b.curve, color, label, x_scale=x_scale, y_scale=y_scale)
    legend_for_events(ax, sorted({e.type for b in branches for e in b.curve.events}, key=list(EVENT_MARKERS).index),
                      orbits="orbits")


def plot_cascade(branches, path: Path, title: str, x_scale: float = 1.0, y_scale: float = 1.0,
                 xlabel: str = "non-dimensional crank speed V", ylabel: str = AMPLITUDE_LABEL,
                 marks: tuple = ()) -> Path:
    """`draw_cascade` on a figure of its own, written to `path`; `marks` are (x, text)
    pairs drawn as vertical lines (e.g. a speed the paper reports)."""
    fig = Figure(figsize=(7.5, 5.0))
    ax = fig.subplots()
    draw_cascade(ax, branches, x_scale, y_scale)
    for x, text in marks:
        ax.axvline(x, color="0.4", lw=0.8, ls=":")
        ax.text(x, 0.02, f" {text}", transform=ax.get_xaxis_transform(), va="bottom", fontsize=7, color="0.3")
    return _finish_amplitude_figure(fig, ax, path, title, xlabel, ylabel)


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
    legend_for_events(ax, sorted({e.type for c in cases for e in c.curve.events}, key=list(EVENT_MARKERS).index))
    ax.set_xlabel("crank speed [rpm]")
    ax.set_ylabel("mid-span rod deflection [in]")
    ax.set_title(title)
    ax.set_ylim(0, 0.15 * to_in * 1.4)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    return save_figure(fig, path)
