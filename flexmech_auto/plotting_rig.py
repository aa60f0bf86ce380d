"""Figures in a rig's physical units and the safe-speeds figure (matplotlib only): the
second axes in rpm and mm beside V and the amplitude (`physical_axes`), a curve or a
cascade with them, and `plot_safe_speeds`, one page: the curve with each stable orbit in
its colour, and below it the orbits, the sweeps up and down with their jumps and flips,
and the hysteresis, against the crank speed.  Takes analysis objects; writes one image
atomically through `plotting.save_figure`."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from .plotting import AMPLITUDE_LABEL, EVENT_MARKERS, draw_cascade, draw_curve, legend_for_events, save_figure

SAFE_COLOR = "#cdeccd"
UNSAFE_COLOR = "#f6d2d2"
HYSTERESIS_COLOR = "#f3e3a6"
ORBIT_COLORS = ("tab:green", "tab:purple", "tab:olive", "tab:cyan", "tab:brown", "tab:pink")


def physical_axes(ax, mapping, x: bool = True, y: bool = True) -> None:
    """Second axes on `ax` (V along x, an amplitude over L along y): the crank speed in rpm
    on top, the deflection in mm on the right (`physical.RigMapping`)."""
    if x:
        k = mapping.rpm_from_V(1.0)
        top = ax.secondary_xaxis("top", functions=(lambda v: v * k, lambda r: r / k))
        top.set_xlabel("crank speed [rpm]")
    if y:
        m = mapping.deflection_mm(1.0)
        right = ax.secondary_yaxis("right", functions=(lambda g: g * m, lambda d: d / m))
        right.set_ylabel(f"deflection of {mapping.reference} [mm]")


def _finish(fig, ax, path: Path, title: str, xlabel: str, ylabel: str) -> Path:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return save_figure(fig, path)


def plot_curve_physical(curves, path: Path, title: str, mapping, labels=None) -> Path:
    """Resonance curves against V with the rig's rpm and mm as second axes."""
    fig = Figure(figsize=(7.5, 5.2))
    ax = fig.subplots()
    for k, curve in enumerate(curves):
        draw_curve(ax, curve, f"C{k % 10}", labels[k] if labels else None)
    legend_for_events(ax, sorted({e.type for c in curves for e in c.events}, key=list(EVENT_MARKERS).index))
    physical_axes(ax, mapping)
    return _finish(fig, ax, path, title, "non-dimensional crank speed V", AMPLITUDE_LABEL)


def plot_cascade_physical(branches, path: Path, title: str, mapping) -> Path:
    """A cascade's branches against V with the rig's rpm and mm as second axes."""
    fig = Figure(figsize=(7.5, 5.2))
    ax = fig.subplots()
    draw_cascade(ax, branches)
    physical_axes(ax, mapping)
    return _finish(fig, ax, path, title, "non-dimensional crank speed V", AMPLITUDE_LABEL)


def _x(result, mapping):
    """(scale from V to the figure's speed, its label)."""
    if mapping is None:
        return 1.0, "non-dimensional crank speed V"
    return mapping.rpm_from_V(1.0), "crank speed [rpm]"


def plot_safe_speeds(curve, result, path: Path, title: str, mapping=None) -> Path:
    """One page: above, the curve with each stable orbit in its colour and the safe ranges
    shaded; below, a row per orbit, the sweep up, the sweep down (each interval on its
    orbit, its jumps and flips marked) and the hysteresis, in rpm with a rig, else V."""
    xs, xlabel = _x(result, mapping)
    ys = 1.0 if mapping is None else mapping.deflection_mm(1.0)
    fig = Figure(figsize=(8.27, 10.0))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2.0, 1.3]})
    lo, hi = result.V_range
    for a, b in result.unsafe:
        top.axvspan(a * xs, b * xs, color=UNSAFE_COLOR, lw=0)
    for s in result.safe:
        top.axvspan(s.V_low * xs, s.V_high * xs, color=SAFE_COLOR, lw=0)
    draw_curve(top, curve, "0.55", "computed orbits", x_scale=xs, y_scale=ys)
    for o in result.orbits:
        idx = o.points()
        top.plot(curve.V[idx] * xs, curve.amplitude[idx] * ys, color=ORBIT_COLORS[(o.number - 1) % len(ORBIT_COLORS)],
                 lw=2.6, label=f"stable orbit {o.number}")
    legend_for_events(top, sorted({e.type for e in curve.events}, key=list(EVENT_MARKERS).index))
    top.set_ylabel(AMPLITUDE_LABEL if mapping is None else f"deflection of {mapping.reference} [mm]")
    top.set_ylim(bottom=0)
    top.grid(alpha=0.3)
    top.legend(fontsize=7, loc="best")
    top.set_title(title, fontsize=10)
    rows = [(f"orbit {o.number}", [(o.V_low, o.V_high, o.number, ())]) for o in result.orbits]
    rows += [(name, [(st.V_low, st.V_high, st.orbit, st.candidates) for st in result.paths[d]])
             for name, d in (("run-up", "up"), ("run-down", "down"))]
    for y, (name, spans) in enumerate(reversed(rows)):
        for a, b, k, candidates in spans:
            color = "0.88" if k is None else ORBIT_COLORS[(k - 1) % len(ORBIT_COLORS)]
            bottom.barh(y, (b - a) * xs, left=a * xs, height=0.55, color=color, edgecolor="0.3", lw=0.5,
                        hatch="//" if k is None and candidates else None)
            text = str(k) if k is not None else ("?" + ",".join(map(str, candidates)) if candidates else "")
            if text and (b - a) > 0.05 * (hi - lo):
                bottom.text(0.5 * (a + b) * xs, y, text, ha="center", va="center", fontsize=7)
        direction = {"run-up": "up", "run-down": "down"}.get(name)
        for t in (result.up if direction == "up" else result.down if direction == "down" else ()):
            mark = {"jump": "^" if direction == "up" else "v", "flip": "s", "torus": "D"}.get(t.kind)
            if mark:
                bottom.plot(t.V * xs, y + 0.42, mark, color=EVENT_MARKERS[{"jump": "LP", "flip": "PD", "torus": "TR"}[
                    t.kind]][1], ms=6, mfc="none", mew=1.4)
    for h in result.hysteresis:
        bottom.axvspan(h.V_low * xs, h.V_high * xs, color=HYSTERESIS_COLOR, lw=0, zorder=0)
    bottom.set_yticks(range(len(rows)), [name for name, _ in reversed(rows)], fontsize=8)
    bottom.set_ylim(-0.7, len(rows) - 0.2)
    bottom.set_xlim(lo * xs, hi * xs)
    bottom.set_xlabel(xlabel)
    bottom.grid(alpha=0.3, axis="x")
    bottom.plot([], [], "s", color=HYSTERESIS_COLOR, ms=8, label="hysteresis loop")
    bottom.plot([], [], "s", color="0.88", ms=8, label="off the period-1 orbits (hatched: ?k, orbit k stable there)")
    bottom.legend(fontsize=7, loc="lower right")
    if mapping is not None:
        k = mapping.rpm_from_V(1.0)
        v = top.secondary_xaxis("top", functions=(lambda r: r / k, lambda v: v * k))
        v.set_xlabel("non-dimensional crank speed V")
    return save_figure(fig, path)


def plot_boundaries_physical(boundaries, bands, path: Path, title: str, mapping, label_at=None) -> Path:
    """A boundary map (`plotting.draw_boundaries`, V along x) with the crank speed in rpm
    as its second x axis."""
    from .plotting import draw_boundaries

    fig = Figure(figsize=(7.5, 5.8))
    ax = fig.subplots()
    draw_boundaries(ax, boundaries, bands, label_at)
    physical_axes(ax, mapping, y=False)
    ax.set_title(title, fontsize=10)
    return save_figure(fig, path)


def plot_bifurcation_physical(sim, path: Path, mapping, title: str | None = None) -> Path:
    """A simulation's figure (`plotting_time.bifurcation_figure`) with rpm on top and the
    Poincare coordinate in mm on the right (the reference link's deflection over L)."""
    from .plotting_time import bifurcation_figure

    fig = bifurcation_figure(sim, title)
    top, bottom = fig.axes[:2]
    physical_axes(top, mapping, x=True, y=sim.state[0].startswith("gamma"))
    return save_figure(fig, path)
