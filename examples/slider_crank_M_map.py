"""A slider-crank's M-V map: where the jump and the flip of paper section 4.1.1 go as the
slider gets heavier (R1 = 0.04, mu1 = 0.085, M = 1 .. 10).

    python examples/slider_crank_M_map.py [OUT]

`fm.boundaries(..., over=("M", 1, 10))` is the map of paper Fig. 5 with the slider mass M
in the place of the crank length R1: seed curves at four masses, AUTO's loci of their
folds, flips and tori continued in (V, M), curves added where the loci's arrangement
changes, zones followed along the loci.  The M = 2 curve of the paper (its jump at
V = 0.8034 and its flip at 1.0714) is computed on its own and its events read off the
loci.  The files go to OUT/map/ (columns and directories named M), the figure to
OUT/M_map.png.  OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import numpy as np

import flexmech_auto as fm


def speeds_at(locus, p):
    """The speeds where a locus crosses the parameter's value p (its polyline)."""
    P, V = locus.p, locus.V
    i = np.flatnonzero((np.minimum(P[:-1], P[1:]) <= p) & (p <= np.maximum(P[:-1], P[1:])) & (P[:-1] != P[1:]))
    return V[i] + (p - P[i]) / (P[i + 1] - P[i]) * (V[i + 1] - V[i])


def main(out: Path) -> None:
    b = fm.boundaries("slider_crank", over=("M", 1, 10), R1=0.04, mu1=0.085, V_min=0.6, V_max=1.2, out=out / "map")
    print(f"{len(b.curves)} curves (seeds at M = {', '.join(f'{m:g}' for m in b.seeds)}; added at "
          f"{', '.join(f'{m:.4g}' for m in b.fills) or 'none'}), {len(b.points)} events, {len(b.loci)} loci:")
    for locus in b.loci:
        print(f"  locus {locus.number} ({locus.type}) from {locus.seed.label} of M = {locus.seed.p:g}: "
              f"M {locus.p.min():.3f} .. {locus.p.max():.3f}, V {locus.V.min():.4f} .. {locus.V.max():.4f}")
    c = fm.curve("slider_crank", R1=0.04, M=2, mu1=0.085, V_min=0.6, V_max=1.2)
    print("the M = 2 curve's events on the loci:")
    for e in c.events:
        near = [v for l in b.loci if l.type == e.type for v in speeds_at(l, 2.0)]
        if near:
            v = min(near, key=lambda v: abs(v - e.V))
            print(f"  {e.type} V = {e.V:.6f}: the nearest {e.type} locus crosses M = 2 at V = {v:.6f}")
    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    b.plot(ax=ax, label_at=2.125)
    ax.axhline(2.0, color="k", lw=0.6)
    ax.set_title("Slider-crank instability zones over the slider mass M (R1 = 0.04, mu1 = 0.085)")
    fig.savefig(out / "M_map.png", dpi=100, bbox_inches="tight")
    for name in ("map/loci.csv", "map/sweep_events.csv", "M_map.png"):
        print(f"wrote {out / name}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-M-map-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
