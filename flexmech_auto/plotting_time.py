"""The time-domain figure of `flexmech simulate`: ``bifurcation.png``.

Top: the simulated Poincare points (the first independent coordinate at u = 0 mod
2 pi after the transient, every recorded turn, sweeping up and down) over the AUTO
orbits' own Poincare points (every labelled orbit of period 1, 2, 4 ... turns of the
curves or cascades given, stable filled, unstable hollow), with AUTO's folds and flips
marked.  Bottom: the largest Lyapunov exponent per crank turn, both directions.

Takes a `flexmech_auto.simulation.Simulation` (duck-typed: this module imports no
simulation code); a matplotlib Figure without pyplot, written by `plotting.save_figure`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .plotting import save_figure

SWEEP_STYLE = {"up": dict(color="tab:blue", marker="^", label="simulated, V up"),
               "down": dict(color="tab:red", marker="v", label="simulated, V down")}
EVENT_STYLE = {"LP": dict(color="tab:green", ls="--"), "PD": dict(color="tab:purple", ls=":"),
               "TR": dict(color="tab:orange", ls="-."), "BP": dict(color="0.5", ls="-.")}


def bifurcation_figure(sim, title: str | None = None, coordinate: int = 0) -> Figure:
    """The Poincare points of `sim` over its AUTO orbits, and the Lyapunov exponents."""
    fig = Figure(figsize=(8.0, 7.0))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2.2, 1.0]})
    name = sim.state[coordinate]
    speeds = np.concatenate([sw.V for sw in sim.sweeps.values()])
    pad = 0.02 * max(float(np.ptp(speeds)), 1e-3)
    lo, hi = float(speeds.min()) - pad, float(speeds.max()) + pad
    inside = lambda V: lo <= V <= hi
    # AUTO's orbits first, so that the simulated points lie over them
    for stable, style in ((False, dict(facecolors="none", edgecolors="0.6", s=16, lw=0.7,
                                       label="AUTO orbit, unstable")),
                          (True, dict(c="k", s=10, label="AUTO orbit, stable"))):
        pts = [(o.V, p[coordinate]) for o in sim.auto if bool(o.stable) == stable and inside(o.V)
               for p in o.points]
        if pts:
            V, g = np.array(pts).T
            top.scatter(V, g, marker="o", zorder=2 if stable else 1, **style)
    for d, sw in sim.sweeps.items():
        st = SWEEP_STYLE.get(d, dict(color="C2", marker=".", label=d))
        V = np.repeat(sw.V, sw.points.shape[1])
        g = sw.points[:, :, coordinate].ravel()
        ok = np.isfinite(g)
        top.scatter(V[ok], g[ok], s=3, marker=st["marker"], color=st["color"], alpha=0.5, lw=0, zorder=3,
                    label=st["label"])
        ok = np.isfinite(sw.lyapunov)
        bottom.plot(sw.V[ok], sw.lyapunov[ok], marker=st["marker"], ms=3, lw=0.8, color=st["color"],
                    label=st["label"])
    bottom.axhline(0.0, color="k", lw=0.6)
    bottom.set_xlim(lo, hi)
    seen = set()
    for e in (e for e in sim.events if inside(e.V)):
        style = EVENT_STYLE.get(e.type, dict(color="0.5", ls=":"))
        for ax in (top, bottom):
            ax.axvline(e.V, lw=0.8, alpha=0.8, label=None if (e.type in seen or ax is bottom) else
                       f"AUTO {e.type}", **style)
        seen.add(e.type)
    top.set_ylabel(f"{name} at u = 0 mod 2$\\pi$")
    bottom.set_ylabel("largest Lyapunov\nexponent per turn")
    bottom.set_xlabel("V (crank speed / first bending frequency)")
    top.legend(fontsize=7, loc="best", markerscale=2)
    bottom.legend(fontsize=7, loc="best")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    if title is None:
        title = (f"{sim.model}: " + ", ".join(f"{k} = {v:g}" for k, v in sim.parameters.items())
                 + f"\n{sim.turns} turns per speed, the first {sim.transient} dropped")
    top.set_title(title, fontsize=9)
    return fig


def plot_bifurcation(sim, path: str | Path, title: str | None = None) -> Path:
    """``bifurcation.png`` (or `path`) of a simulation, written atomically."""
    return save_figure(bifurcation_figure(sim, title), Path(path))
