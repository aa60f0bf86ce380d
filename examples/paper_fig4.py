"""Paper Fig. 4: three resonance curves of the slider-crank on one axes, and the events
the paper reports next to the computed ones.

    python examples/paper_fig4.py [OUT]

Beale & Lee (1996), section 4.1.1: M = 2, mu1 = 0.085, F = 0, crank lengths R1 = 0.04,
0.08 and 0.2.  The curves are computed in memory (``out=None``: AUTO runs in a temporary
directory, only the parsed curves are kept); the figure goes to OUT/fig4.png and the
comparison with the paper's speeds to OUT/fig4_events.csv.  OUT defaults to a new
temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import flexmech_auto as fm
from flexmech_auto.analysis.paper import compare_with_paper
from flexmech_auto.reference import SLIDER_CRANK_M2

CRANK_LENGTHS = (0.04, 0.08, 0.2)


def main(out: Path) -> None:
    curves = [fm.curve("slider_crank", R1=R1, M=2, mu1=0.085, F=0, V_min=0.1, V_max=1.35) for R1 in CRANK_LENGTHS]

    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    for c in curves:
        c.plot(ax=ax)                       # one colour per curve, one legend entry per event type
    ax.axhline(0.15, color="0.6", lw=0.8, ls=":")
    ax.text(0.11, 0.153, "beam-theory limit (paper)", fontsize=7, color="0.4")   # amplitudes above 0.15
    ax.set_title("Slider-crank resonance curves, M = 2, mu1 = 0.085 (paper Fig. 4)")
    ax.set_ylim(0, 0.5)
    ax.grid(alpha=0.3)
    fig.savefig(out / "fig4.png", dpi=100, bbox_inches="tight")

    for c in curves:
        print(f"R1 = {c.parameters['R1']:g}: " + ", ".join(f"{e.type} {e.V:.4f}" for e in c.events))
    print("the speeds the paper reports (sec. 4.1.1), against the k-th event of that type along the curve:")
    print(f"{'R1':>5}  {'event':6} {'paper V':>8} {'computed V':>11} {'difference':>11}")
    rows = ["R1,type,order,paper_V,computed_V,difference"]
    for c in curves:
        for row in compare_with_paper(c.data, SLIDER_CRANK_M2):
            p = row.paper
            computed = "not found" if row.computed_V is None else f"{row.computed_V:.5f}"
            diff = "" if row.error is None else f"{row.error:+.1e}"
            print(f"{p.R1:5g}  {p.type} #{p.order} {p.V:8.4f} {computed:>11} {diff:>11}")
            rows.append(f"{p.R1:g},{p.type},{p.order},{p.V},{row.computed_V},{row.error}")
    (out / "fig4_events.csv").write_text("\n".join(rows) + "\n")
    print(f"wrote {out / 'fig4.png'}")
    print(f"wrote {out / 'fig4_events.csv'}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-fig4-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
