"""Paper Fig. 9, in a window: the instability zones of the four-bar with a flexible coupler
in the (R1, V) plane (R3 = 0.7, R4 = 0.9, M = 2, mu1 = 0.01, as Fig. 8), R1 = 0.01 .. 0.12
and V = 0.35 .. 0.70.

    python examples/four_bar_boundaries.py [OUT]

The same call as the slider-crank's map (examples/boundary_map.py), for the model
`four_bar`: two seed curves, AUTO's loci of their folds and flips, curves added where the
loci's arrangement changes, zones followed along the loci.  The window of speeds keeps
the example quick; the whole figure, V = 0.2 .. 1.35 with four seed curves, is
``flexmech boundaries four_bar --set R3=0.7 --set R4=0.9 --set M=2 --set mu1=0.01
--R1 0.01:0.12 --V-min 0.2 --V-max 1.35`` (110 AUTO runs against the window's 30).  The
files go to OUT/map/, the figure to OUT/fig9.png.  OUT defaults to a new temporary
directory.
"""
import argparse
import tempfile
from pathlib import Path

import flexmech_auto as fm


def main(out: Path) -> None:
    b = fm.boundaries("four_bar", R3=0.7, R4=0.9, M=2, mu1=0.01, R1=(0.01, 0.12), V_min=0.35, V_max=0.70,
                      seeds=2, out=out / "map")
    print(f"{len(b.curves)} curves (seeds at R1 = {', '.join(f'{r:g}' for r in b.seeds)}; added at "
          f"{', '.join(f'{r:.4g}' for r in b.fills)}), {len(b.points)} folds and flips, {len(b.loci)} loci:")
    for locus in b.loci:
        print(f"  locus {locus.number} ({locus.type}) from {locus.seed.label} of R1 = {locus.seed.p:g}: "
              f"R1 {locus.p.min():.4f} .. {locus.p.max():.4f}, V {locus.V.min():.4f} .. {locus.V.max():.4f}")
    kinds = sorted({band.kind for band in b.bands})
    print(f"{len(b.bands)} zones: " + ", ".join(f"{sum(band.kind == k for band in b.bands)} {k}" for k in kinds))
    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    b.plot(ax=ax, label_at=0.08)
    ax.set_title("Four-bar instability zones, R3 = 0.7, R4 = 0.9, M = 2 (paper Fig. 9, V 0.35-0.70)")
    fig.savefig(out / "fig9.png", dpi=100, bbox_inches="tight")
    for name in ("map/loci.csv", "map/sweep_events.csv", "fig9.png"):
        print(f"wrote {out / name}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-four-bar-map-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
