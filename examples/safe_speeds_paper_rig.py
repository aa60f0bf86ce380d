"""The safe speeds of the paper's rig: where the M = 9.2 apparatus of section 4.1.2 runs on
a stable orbit, in rpm.

    python examples/safe_speeds_paper_rig.py [OUT]

`fm.paper_rig(0.5)` is the apparatus with its 0.5 in crank as a general rig (the 11.5 in
rod, 38 Hz, the paper's M = 9.2 and constant mu1 = 0.085, 228 to 2300 rpm).  Its curve is
computed in rpm into OUT/curve, and `fm.safe_speeds` reads it: the speed ranges where a
stable orbit exists and which orbit each is on, what a slow run-up and run-down meet (the
jump, the flips), and the hysteresis between them, into OUT/safe_speeds.md, .json and the
one-page figure OUT/safe_speeds.png.  OUT defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import flexmech_auto as fm


def main(out: Path) -> None:
    rig = fm.paper_rig(0.5)
    fm.curve("slider_crank", rig=rig, out=out / "curve")
    report = fm.safe_speeds(out / "curve", out=out)
    print(report.text)
    for path in report.files:
        print(f"wrote {path}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="flexmech-safe-speeds-"))
    out.mkdir(parents=True, exist_ok=True)
    main(out)
