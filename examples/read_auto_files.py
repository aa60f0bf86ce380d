"""AUTO's own files behind a curve, read with the package's readers.

    python examples/read_auto_files.py [OUT]

A curve computed with ``out=`` keeps every AUTO run's raw files in OUT/curve/raw/, under
the names AUTO's command line interface gives them: b.NAME (fort.7, the bifurcation
diagram), s.NAME (fort.8, the labelled solutions), d.NAME (fort.9, the diagnostics with
the Floquet multipliers), and c.in.NAME (the constants, AUTO's fort.2).  This script
reads the sweep's files with `fm.read_fort7`, `fm.read_fort8`, `fm.read_fort9` and
`fm.read_constants`, follows the curve's first fold through all three by its label, and
draws the fold's orbit and the multipliers along the sweep into OUT/auto_files.png.
OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import numpy as np

import flexmech_auto as fm
from flexmech_auto.analysis.stability import nontrivial
from flexmech_auto.fortfiles import solution_by_label


def main(out: Path) -> None:
    c = fm.curve("slider_crank", R1=0.04, M=2, mu1=0.085, V_min=0.1, V_max=1.35, out=out / "curve")
    raw = out / "curve" / "raw"
    print("AUTO runs of the curve:", ", ".join(sorted(p.name[2:] for p in raw.glob("b.*"))))

    # the constants AUTO read (fort.2): keyword format, parameters by name
    k = fm.read_constants(raw / "c.in.sweep")
    print(f"c.in.sweep: ICP = {list(k['ICP'])}, IRS = {k['IRS']!r}, NTST = {k['NTST']}, NCOL = {k['NCOL']}, "
          f"DSMAX = {k['DSMAX']:g}, NMX = {k['NMX']}, NPR = {k['NPR']}, UZSTOP = {dict(k['UZSTOP'])}")

    # fort.7: one row per continuation step
    branch = fm.read_fort7(raw / "b.sweep")[0]
    print(f"b.sweep: branch {branch.number} (negative: periodic orbits), {len(branch)} points, "
          f"{int(branch.stable.sum())} stable (PT < 0); columns {list(branch.columns)}")
    special = [(name, int(lab)) for name, lab in zip(branch.type_names, branch.lab) if name not in ("", "RG")]
    print("  special points (type, label):", ", ".join(f"{name} {lab}" for name, lab in special))

    # the curve's first fold: which run located it, under which label
    e = c.events[0]
    print(f"the curve's first event: {e.type} at V = {e.V:.6f}, label {e.label} of run {e.source!r}")
    row = branch.index_of_label(e.label) if e.source == "sweep" else None
    if row is not None:
        print(f"  b.{e.source}, row {row}: V = {branch.column('V')[row]:.6f}, "
              f"AMPLITUDE = {branch.column('AMPLITUDE')[row]:.6f}, type {branch.type_names[row]}")

    # fort.8: the whole orbit of a labelled point, on AUTO's mesh
    solution = solution_by_label(fm.read_fort8(raw / f"s.{e.source}"), e.label)
    gamma = solution.u[:, 0]                 # U(1) = gamma, the rod's mid-span deflection / L
    print(f"  s.{e.source}, label {e.label}: {solution.header.NTPL} mesh points (NTST {solution.header.NTST} x NCOL "
          f"{solution.header.NCOL} + 1), period PAR(11) = {solution.parameter(11):.6f} (2 pi), "
          f"max |gamma| on the mesh = {np.abs(gamma).max():.6f}")

    # fort.9: the Floquet multipliers of the same point
    point = fm.read_fort9(raw / f"d.{e.source}").by_label(e.label)
    print(f"  d.{e.source}, label {e.label}: multipliers " + ", ".join(f"{z:.6g}" for z in point.multipliers)
          + f"; AUTO counts {point.n_stable} inside the unit circle")

    # every point of fort.7 has its multipliers in fort.9, found by (BR, PT)
    diagnostics = fm.read_fort9(raw / "d.sweep")
    # (the trivial multiplier 1 of the autonomous system dropped: `nontrivial`)
    largest = np.array([np.abs(nontrivial(diagnostics.find(branch.number, pt).multipliers)).max() for pt in branch.pt])

    import matplotlib
    matplotlib.use("Agg")                   # files only, no window
    import matplotlib.pyplot as plt         # here, not at the top: --help stays quick
    fig, (left, right) = plt.subplots(1, 2, figsize=(10.0, 3.8))
    left.plot(solution.t * solution.parameter(11), gamma, color="C0")
    left.set_xlabel("crank angle u over one period [rad]")
    left.set_ylabel("gamma = mid-span deflection / L")
    left.set_title(f"s.{e.source}: the orbit at the fold (label {e.label}, V = {e.V:.4f})", fontsize=9)
    V = branch.column("V")
    right.plot(V[~branch.stable], largest[~branch.stable], ".", ms=2.5, color="C3", label="unstable (PT > 0 in b.sweep)")
    right.plot(V[branch.stable], largest[branch.stable], ".", ms=2.5, color="C2", label="stable (PT < 0)")
    right.axhline(1.0, color="0.4", lw=0.8)
    right.set_xlabel("crank speed V")
    right.set_ylabel("largest non-trivial |multiplier|")
    right.set_title("d.sweep: multipliers of every point of b.sweep", fontsize=9)
    right.legend(fontsize=8)
    for ax in (left, right):
        ax.grid(alpha=0.3)
    fig.savefig(out / "auto_files.png", dpi=100, bbox_inches="tight")
    print(f"wrote {out / 'auto_files.png'}")
    print(f"wrote {raw / 'b.sweep'}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-auto-files-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
