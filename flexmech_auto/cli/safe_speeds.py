"""``flexmech safe-speeds``: the safe speeds (`fm.safe_speeds`, `studies.safe_speeds`) of
a curve the command computes, with the curve's options (``--rig``/``--rpm`` included), or
of one computed before (``--curve DIR``); ``--simulate`` confirms them with the simulated
sweeps up and down.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .rig import speed_options


def add_safe_speeds_parser(sub, study_arguments) -> None:
    """``flexmech safe-speeds``: of a curve it computes (the curve's options) or of one
    computed before (``--curve DIR``)."""
    p = sub.add_parser("safe-speeds", help="the speed ranges where a stable orbit exists, which orbit, the jumps "
                                           "going up and down with their hysteresis, the flips: safe_speeds.md, "
                                           ".json, .png (in rpm with --rig)")
    study_arguments(p, 0.1, 1.35, "the sweep and its re-runs")
    p.add_argument("--curve", default=None, metavar="DIR",
                   help="a curve computed before (flexmech curve's --out) instead of MODEL's (give MODEL as -)")
    p.add_argument("--simulate", action="store_true",
                   help="confirm with the simulated sweeps up and down of the same equations (OUT/simulation)")
    p.add_argument("--speeds", type=int, default=121, help="simulated speeds over the range (default 121)")
    p.add_argument("--turns", type=int, default=200, help="crank turns per simulated speed (default 200)")
    p.add_argument("--transient", type=int, default=100, help="of which dropped (default 100)")
    p.add_argument("--workers", type=int, default=None, help="threads of the simulation (default one per direction)")
    p.add_argument("--out", required=True, help="the directory (created)")
    p.set_defaults(func=safe_speeds_command)


def safe_speeds_command(args: argparse.Namespace) -> int:
    import numpy as np

    from ..studies.safe_speeds import safe_speeds
    from .commands import parse_sets, plotting_ahead

    out = Path(args.out)
    if args.speeds < 3:
        raise ValueError(f"--speeds takes a number of simulated speeds >= 3, got {args.speeds}")
    if args.curve is not None:
        if args.model not in (None, "-"):
            raise ValueError("give MODEL (its curve is computed) or --curve DIR with MODEL as -, not both")
        if args.set:
            raise ValueError("--set changes the parameters of a curve to compute; --curve DIR is computed already")
        curve_dir, rig = Path(args.curve), args.rig
    else:
        from ..api import curve as compute

        values = parse_sets(args.set)
        plotting_ahead()
        compute(args.model, amp_max=args.amp_max, out=out / "curve", modes=args.modes, kinematics=args.kinematics,
                progress=True, auto_dir=args.auto_dir, **speed_options(args), **values)
        curve_dir, rig = out / "curve", None
    speeds = None
    if args.simulate:
        from ..continuation.store import load_curve

        c = load_curve(curve_dir)
        speeds = np.linspace(float(np.min(c.V)), float(np.max(c.V)), args.speeds)
    report = safe_speeds(curve_dir, rig=rig, out=out, simulate=args.simulate, speeds=speeds, turns=args.turns,
                         transient=args.transient, workers=args.workers, auto_dir=args.auto_dir, progress=True)
    print(report.text)
    print("wrote " + ", ".join(str(p) for p in report.files))
    return 0
