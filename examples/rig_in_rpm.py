"""Paper Fig. 6: the slider-crank apparatus of section 4.1.2 (M = 9.2) in physical units,
crank speed in rpm against the rod's mid-span deflection in inches.

    python examples/rig_in_rpm.py [OUT]

`fm.paper_experiment_rig()` is the apparatus as a `SliderCrankRig` (an 11.5 in aluminium
rod, 38 Hz, a 0.478 lb piston, cranks of 0.125 to 1 in); it converts between rpm and V,
crank lengths and R1, deflections and gamma.  Each crank's resonance curve is computed
with `fm.curve` from its R1, up to the figure's top (a mid-span deflection of 0.2 L,
`AMP_MAX`), drawn in rpm and inches into OUT/fig6_rpm.png, and its events are printed in
rpm next to the speeds the paper reports.  OUT defaults to a new
temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import numpy as np

import flexmech_auto as fm
from flexmech_auto.physical import (EXPERIMENT_EVENTS, INCH, PAPER_M_PRINTED, PAPER_MU1,
                                    PAPER_MU1_PAIRING_V)

RPM_MAX = 2300.0
AMP_MAX = 0.2                 # the figure's top: the curves stop there


def runs(c):
    """(indices, stable) of the stretches of curve `c` with one stability, piece by piece;
    neighbouring stretches share their end point so that the drawn line has no gap."""
    piece = c.data.piece
    for k in np.unique(piece):
        idx = np.flatnonzero(piece == k)
        stable = c.stable[idx]
        cuts = np.flatnonzero(stable[1:] != stable[:-1]) + 1
        for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(idx)]):
            yield idx[a:min(b + 1, len(idx))], bool(stable[a])


def main(out: Path) -> None:
    rig = fm.paper_experiment_rig()
    print(f"rod L = {rig.length / INCH:g} in, first frequency f1 = {rig.first_frequency:.4g} Hz, so "
          f"V = rpm / {rig.rpm_from_V(1.0):.6g}")
    print(f"mass ratio M = Ms / (mbar L) = {rig.mass_ratio:.4f} (the paper prints {PAPER_M_PRINTED:g} and computes "
          f"with it)")
    print(f"damping ratio {rig.damping_ratio:g} is mu1 = 2 zeta / V = {rig.mu1(PAPER_MU1_PAIRING_V):.4f} only at "
          f"V = {PAPER_MU1_PAIRING_V:.4f}; the paper uses mu1 = {PAPER_MU1:g} at every speed")

    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    for k, (crank, R1) in enumerate(zip(rig.crank_lengths, rig.crank_ratios)):
        c = fm.curve("slider_crank", R1=R1, M=PAPER_M_PRINTED, mu1=PAPER_MU1, F=0.0, V_min=0.1, amp_max=AMP_MAX,
                     V_max=rig.V_from_rpm(RPM_MAX))
        rpm, inches = rig.rpm_from_V(c.V), rig.deflection(c.amplitude, "in")
        for idx, stable in runs(c):
            ax.plot(rpm[idx], inches[idx], color=f"C{k}", ls="-" if stable else "--", lw=1.6 if stable else 1.0,
                    label=f"crank {crank / INCH:g} in (R1 = {R1:.4f})" if idx[0] == 0 else None)
        for e in c.events:
            ax.plot(rig.rpm_from_V(e.V), rig.deflection(e.amplitude, "in"), "v" if e.type == "LP" else "s",
                    color="tab:red" if e.type == "LP" else "tab:blue", mfc="none")
        computed = ", ".join(f"{e.type} {rig.rpm_from_V(e.V):.1f}" for e in c.events)
        paper = ", ".join(f"{e.type} {e.rpm_low:g}" + (f"-{e.rpm_high:g}" if e.rpm_high != e.rpm_low else "")
                          for e in EXPERIMENT_EVENTS if abs(e.crank_length_in - crank / INCH) < 1e-9)
        print(f"crank {crank / INCH:g} in (R1 = {R1:.5f})\n  computed [rpm]: {computed}\n  paper [rpm]:    {paper}")
    ax.plot([], [], "v", color="tab:red", mfc="none", ls="none", label="LP: jump")
    ax.plot([], [], "s", color="tab:blue", mfc="none", ls="none", label="PD: period doubling")
    ax.set_xlabel("crank speed [rpm]")
    ax.set_ylabel("mid-span rod deflection [in]")
    ax.set_ylim(0, rig.deflection(AMP_MAX, "in"))
    ax.set_title("The M = 9.2 apparatus of section 4.1.2 (paper Fig. 6), analytical curves")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.savefig(out / "fig6_rpm.png", dpi=100, bbox_inches="tight")
    print(f"wrote {out / 'fig6_rpm.png'}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-rig-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
