"""Paper Figs. 8 and 10: resonance curves of the four-bar linkage with a flexible coupler.

    python examples/four_bar_curves.py [OUT]

Beale & Lee (1996), section 4.2.  Fig. 8, the crank length: R1 = 0.04 and 0.08 with a
follower R3 = 0.7, ground R4 = 0.9, follower mass M = 2 coupler masses, mu1 = 0.01.
Fig. 10, the follower length: R3 = 0.5, 0.7 and 0.964286 with R1 = 0.06, R4 = 0.90714,
M = 0.8143.  The model `four_bar` turns its crank counter-clockwise and assembles open
(the follower pin above the ground line).  The figures go to OUT/fig8.png and
OUT/fig10.png.  OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import flexmech_auto as fm

FIG8 = dict(R3=0.7, R4=0.9, M=2.0, mu1=0.01)
FIG10 = dict(R1=0.06, R4=0.90714, M=0.8143, mu1=0.01)


def figure(curves, vary: str, title: str, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    for c in curves:
        c.plot(ax=ax, label=f"{vary} = {c.parameters[vary]:g}")
        print(f"{vary} = {c.parameters[vary]:g}: " + ", ".join(f"{e.type} {e.V:.4f}" for e in c.events))
    ax.set_title(title)
    ax.set_ylim(0, 0.5)
    ax.grid(alpha=0.3)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    print(f"wrote {path}")


def main(out: Path) -> None:
    fig8 = [fm.curve("four_bar", R1=R1, **FIG8, V_min=0.1, V_max=1.35) for R1 in (0.04, 0.08)]
    figure(fig8, "R1", "Four-bar, R3 = 0.7, R4 = 0.9, M = 2, mu1 = 0.01 (paper Fig. 8)", out / "fig8.png")
    fig10 = [fm.curve("four_bar", R3=R3, **FIG10, V_min=0.1, V_max=1.35) for R3 in (0.5, 0.7, 0.964286)]
    figure(fig10, "R3", "Four-bar, R1 = 0.06, R4 = 0.90714, M = 0.8143 (paper Fig. 10)", out / "fig10.png")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-four-bar-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
