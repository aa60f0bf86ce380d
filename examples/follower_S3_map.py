"""A four-bar follower's S3-V map: how stiff the flexible follower must be to keep a speed
range free of period doubling (the Fig. 8 four-bar, R1 = 0.04, R3 = 0.7, R4 = 0.9, M = 2,
mu1 = 0.01, with a flexible follower of stiffness S3 = EI3 / EI).

    python examples/follower_S3_map.py [OUT]

`fm.boundaries("four_bar_2flex", over=("S3", 3.0, 3.5))` maps the zones over the
follower's bending stiffness S3 in a window of crank speeds near V = 0.65, where a
period-doubling zone of the follower's parametric resonance (V = 2 r / n, r =
sqrt(S3 / (M R3**3)) its first mode's frequency over the coupler's) closes as the
follower stiffens: two seed curves, AUTO's loci of their flips (and of any folds and
tori) continued in (V, S3), curves added where the loci's arrangement changes, zones
followed along the loci.  Above the top of the flip locus no curve of the window has a
flip.  The files go to OUT/map/ (columns and directories named S3), the figure to
OUT/S3_map.png.  OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import flexmech_auto as fm


def main(out: Path) -> None:
    b = fm.boundaries("four_bar_2flex", over=("S3", 3.0, 3.5), seeds=2, R1=0.04, R3=0.7, R4=0.9, M=2, mu1=0.01,
                      V_min=0.62, V_max=0.70, amp_max=0.3, out=out / "map")
    print(f"{len(b.curves)} curves (seeds at S3 = {', '.join(f'{s:g}' for s in b.seeds)}; added at "
          f"{', '.join(f'{s:.4g}' for s in b.fills) or 'none'}), {len(b.points)} events, {len(b.loci)} loci:")
    for locus in b.loci:
        print(f"  locus {locus.number} ({locus.type}) from {locus.seed.label} of S3 = {locus.seed.p:g}: "
              f"S3 {locus.p.min():.3f} .. {locus.p.max():.3f}, V {locus.V.min():.4f} .. {locus.V.max():.4f}")
    kinds = sorted({band.kind for band in b.bands})
    print(f"{len(b.bands)} zones: " + ", ".join(f"{sum(band.kind == k for band in b.bands)} {k}" for k in kinds))
    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    b.plot(ax=ax, label_at=b.seeds[0])
    ax.set_title("Four-bar with a flexible follower: instability zones over its stiffness S3")
    fig.savefig(out / "S3_map.png", dpi=100, bbox_inches="tight")
    for name in ("map/loci.csv", "map/sweep_events.csv", "S3_map.png"):
        print(f"wrote {out / name}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-S3-map-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
