"""One resonance curve: the slider-crank of Beale & Lee (1996), Fig. 4, at R1 = 0.04.

    python examples/one_curve.py [OUT]

`fm.curve` computes the periodic orbits of the crank-driven mechanism against the crank
speed V, with their stability and every fold (LP, a jump) and flip (PD, a period
doubling), into OUT/curve/ (curve.csv, multipliers.csv, events.json, AUTO's raw files in
raw/).  The script prints the events, reads the curve back with `fm.load_curve` and draws
it into OUT/one_curve.png.  OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import flexmech_auto as fm


def main(out: Path) -> None:
    # Paper section 4.1.1: slider mass M = 2 rod masses, modal damping mu1 = 0.085, no gas
    # force; crank length R1 = a / L = 0.04; crank speeds V from 0.1 to 1.35.
    c = fm.curve("slider_crank", R1=0.04, M=2, mu1=0.085, V_min=0.1, V_max=1.35, out=out / "curve")
    print(f"{len(c.V)} periodic orbits for V in [{c.V.min():.3f}, {c.V.max():.3f}], "
          f"{int(c.stable.sum())} of them stable")
    print("events along the curve (multipliers outside the unit circle before -> after, (+1 side, -1 side, pairs)):")
    for e in c.events:
        print(f"  {e.type}  V = {e.V:.4f}  amplitude = {e.amplitude:.4f}  {e.counts_before} -> {e.counts_after}")
    print(f"{len(c.rejected)} AUTO labels rejected, {len(c.unresolved)} stability changes unresolved")

    back = fm.load_curve(out / "curve")     # the same curve, from the files just written
    assert [(e.type, e.V) for e in back.events] == [(e.type, e.V) for e in c.events]

    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    c.plot(ax=ax)
    ax.set_title("slider-crank, M = 2, mu1 = 0.085, R1 = 0.04 (paper Fig. 4)")
    ax.grid(alpha=0.3)
    fig.savefig(out / "one_curve.png", dpi=100, bbox_inches="tight")
    for name in ("curve/curve.csv", "curve/events.json", "one_curve.png"):
        print(f"wrote {out / name}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-one-curve-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
