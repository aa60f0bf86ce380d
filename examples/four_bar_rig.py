"""A four-bar linkage in physical units: millimetres, grams, GPa and rpm in, rpm and mm out.

    python examples/four_bar_rig.py [OUT]

examples/four_bar_rig.toml describes the linkage as built: a 10 mm crank, an aluminium
coupler 250 mm long and 12 mm x 3 mm (the flexible link), a rigid 175 mm follower of
48.6 g, the follower's pivot 225 mm from the crank's, a damping ratio of 0.005 at
6650 rpm, speeds from 600 to 8000 rpm.  `fm.model_rig` maps it onto the model's
non-dimensional parameters (the paper's Fig. 8 proportions: R1 = 0.04, R3 = 0.7, R4 = 0.9,
M = 2) and says where each came from; `fm.curve(..., rig=...)` computes the curve in
rpm, writes the mapping into OUT/curve/events.json and rpm and mm columns beside V and
the amplitude in OUT/curve/curve.csv, and the figure OUT/four_bar_rpm.png has rpm and mm
as its second axes.  OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import flexmech_auto as fm

RIG = Path(__file__).resolve().parent / "four_bar_rig.toml"


def main(out: Path) -> None:
    rig = fm.model_rig("four_bar", RIG)
    print(f"reference link {rig.reference}: L = {rig.length * 1e3:g} mm, EI = {rig.bending_stiffness:.4g} N m^2, "
          f"mbar = {rig.mass_per_length:.4g} kg/m; first frequency {rig.first_frequency:.2f} Hz, so "
          f"V = rpm / {rig.rpm_from_V(1.0):.1f}")
    for name, value in rig.parameters.items():
        print(f"  {name} = {value:.6g}   <- {rig.sources[name]}")
    for note in rig.notes:
        print(f"  note: {note}")
    c = fm.curve("four_bar", rig=RIG, out=out / "curve")
    for e in c.events:
        print(f"{e.type} at {rig.rpm_from_V(e.V):7.1f} rpm (V = {e.V:.5f}), coupler deflection "
              f"{rig.deflection_mm(e.amplitude):.2f} mm, damping ratio there {rig.parameters['mu1'] * e.V / 2:.4f}")
    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    from flexmech_auto.plotting_rig import physical_axes
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    c.plot(ax=ax, label="four_bar_rig.toml")
    physical_axes(ax, rig)
    ax.set_ylim(0, 0.4)
    ax.grid(alpha=0.3)
    fig.savefig(out / "four_bar_rpm.png", dpi=100, bbox_inches="tight")
    print(f"wrote {out / 'four_bar_rpm.png'}")
    print(f"wrote {out / 'curve' / 'curve.csv'}")
    print(f"wrote {out / 'curve' / 'events.json'}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-four-bar-rig-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
