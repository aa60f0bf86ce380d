"""Paper Fig. 5: the instability zones of the slider-crank (M = 2) in the plane of crank
length R1 and crank speed V.

    python examples/boundary_map.py [OUT]

`fm.boundaries` computes two seed curves over R1 = 0.01 .. 0.25 (at R1 = 0.07 and 0.15),
lets AUTO continue each of their folds and flips in (V, R1) (two-parameter continuation,
ISW = 2), adds curves where the loci cross, turn or end between two curves, and follows
each instability zone between the loci that bound it.  Its files go to OUT/map/ (loci.csv, sweep_events.csv,
a directory per curve, AUTO's locus runs in loci/), the figure to OUT/boundaries.png.
The script numbers the events of the seed curve at R1 = 0.15 as the paper does (J for
a jump, P for a period doubling).  OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import flexmech_auto as fm
from flexmech_auto.analysis.boundaries import label_events
from flexmech_auto.reference import SLIDER_CRANK_M2_R1_015_ORDER


def main(out: Path) -> None:
    b = fm.boundaries("slider_crank", M=2, mu1=0.085, R1=(0.01, 0.25), V_min=0.2, V_max=1.4, seed_R1=[0.07, 0.15],
                      out=out / "map")
    print(f"seed curves at R1 = {', '.join(f'{r:g}' for r in b.seeds)}; "
          f"{len(b.fills)} curves added where the loci's arrangement changes: {', '.join(f'{r:.4g}' for r in b.fills)}")
    print(f"{len(b.points)} folds and flips on {len(b.curves)} curves, {len(b.loci)} loci:")
    for locus in b.loci:
        print(f"  locus {locus.number} ({locus.type}) from {locus.seed.label} of R1 = {locus.seed.p:g}: "
              f"R1 {locus.p.min():.4f} .. {locus.p.max():.4f}, V {locus.V.min():.4f} .. {locus.V.max():.4f}")
    kinds = sorted({band.kind for band in b.bands})
    print(f"{len(b.bands)} zones followed along their loci: "
          + ", ".join(f"{sum(band.kind == k for band in b.bands)} {k}" for k in kinds))

    # The paper's check on this map (sec. 4.1.1): along the curve at R1 = 0.15 (a seed),
    # from low to high speed, the events come in the order J1-J2-P3-P4-J5-J6-P7.
    c = next(c for c in b.curves if c.parameters["R1"] == 0.15)
    order = [p.label for p in label_events(c.data, "R1")]
    paper = [f"{'J' if t == 'LP' else 'P'}{k}" for k, t in enumerate(SLIDER_CRANK_M2_R1_015_ORDER, start=1)]
    print(f"R1 = 0.15: {'-'.join(order)} (paper: {'-'.join(paper)})")

    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    b.plot(ax=ax, label_at=0.15)
    ax.set_title("Slider-crank instability zones, M = 2, mu1 = 0.085 (paper Fig. 5)")
    fig.savefig(out / "boundaries.png", dpi=100, bbox_inches="tight")
    for name in ("map/loci.csv", "map/sweep_events.csv", "boundaries.png"):
        print(f"wrote {out / name}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-boundaries-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
