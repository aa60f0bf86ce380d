"""The `flexmech` command: a thin layer over the Python API (`flexmech_auto.api`).

Where do high-speed flexible mechanisms lose stability?  Resonance curves of the
periodic orbits of crank-driven mechanisms with a flexible link, with every fold (jump)
and flip (period doubling) located by AUTO-07p, and the stability boundaries they make
in the crank length - crank speed plane (Beale & Lee 1996).

    flexmech curve slider_crank --set R1=0.04 --set M=2 --set mu1=0.085 --out my_curve
    flexmech boundaries slider_crank --set M=2 --set mu1=0.085 --R1 0.01:0.25 --out my_map
    flexmech cascade slider_crank --set M=9.2 --set mu1=0.085 --set R1=0.087 --V-min 0.25 --V-max 0.45 --out c
    flexmech simulate slider_crank --set M=9.2 --set R1=0.087 --V 0.30:0.40:0.0005 --out sim
    flexmech build-auto          (AUTO-07p from public source, for an installed package)
    flexmech info                (the AUTO install in use)

Parameters are non-dimensional (paper eq. 34): R1 = crank / rod length, V = crank
speed / the rod's first bending frequency, M = slider (or follower) mass / rod mass,
mu1 the modal damping (eq. 35), F the gas force.
"""

# (This docstring is the description of `flexmech --help`; the commands are in `commands`.)
from __future__ import annotations

import argparse

from .. import __version__
from . import commands
from .rig import add_rig_arguments
from .safe_speeds import add_safe_speeds_parser


def _study_arguments(p: argparse.ArgumentParser, V_min: float, V_max: float, what: str) -> None:
    """The options curve, boundaries and cascade share: the model, its parameters, the
    speed range (with these defaults), the amplitude stop of `what` and the modes."""
    p.add_argument("model")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="a model parameter (repeatable)")
    p.add_argument("--V-min", dest="V_min", type=float, default=V_min, help=f"lowest crank speed V (default {V_min:g})")
    p.add_argument("--V-max", dest="V_max", type=float, default=V_max, help=f"highest crank speed V (default {V_max:g})")
    p.add_argument("--amp-max", dest="amp_max", type=float, default=0.5,
                   help=f"{what} stop where max|gamma| passes this (default 0.5)")
    p.add_argument("--modes", type=int, default=None, metavar="N",
                   help="bending modes on each flexible link (default: the model's own; the paper's is 1)")
    p.add_argument("--kinematics", choices=("simplified", "exact"), default=None,
                   help="exact: keep the foreshortening velocity of the flexible links in the kinetic energy "
                        "(default: the model's own; the paper's is simplified)")
    add_rig_arguments(p)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="flexmech", description=__doc__.split("\n", 1)[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"flexmech-auto {__version__}")
    parser.add_argument("--auto-dir", default=None,
                        help="an AUTO-07p build to use (default: $AUTO_DIR, then a checkout's `make auto` build, "
                             "then `flexmech build-auto`'s in the user's data directory, then Debian's)")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("info", help="show the AUTO install in use")
    p.set_defaults(func=commands.info_command)

    p = sub.add_parser("build-auto", help="build AUTO-07p v0.9.3 from public source (PyPI) for this user")
    p.add_argument("--prefix", default=None, help="where to build it (default: the user's data directory, "
                   "where the package looks for it)")
    p.add_argument("--jobs", type=int, default=None, help="parallel make jobs (default: the cores)")
    p.add_argument("--force", action="store_true", help="build again even where a build is found")
    p.set_defaults(func=commands.build_auto_command)

    p = sub.add_parser("generate", help="write the generated AUTO model directories")
    p.add_argument("models", nargs="*", help="catalog models, or path/to/file.py:function for a mechanism of your own")
    p.add_argument("--all", action="store_true", help="every model of the catalog")
    p.add_argument("--root", default="auto_models", help="where model directories go (default auto_models)")
    p.set_defaults(func=commands.generate_command)

    p = sub.add_parser("curve", help="one resonance curve: curve.csv, multipliers.csv, events.json, curve.png, "
                                     "AUTO's files")
    _study_arguments(p, 0.1, 1.35, "the sweep and its re-runs")
    p.add_argument("--out", required=True, help="the curve's directory (created)")
    p.set_defaults(func=commands.curve_command)

    p = sub.add_parser("boundaries", help="p-V stability boundaries over a parameter p (R1 by default: paper Fig. 5): "
                                          "AUTO's loci from a few seed curves, the zones between them; loci.csv, "
                                          "sweep_events.csv, boundaries.png")
    _study_arguments(p, 0.2, 1.4, "curves")
    p.add_argument("--over", nargs=2, metavar=("NAME", "A:B"), default=None,
                   help="the map's parameter (any of the model's: S3, M, ...) and its range (default: R1, --R1)")
    p.add_argument("--R1", default=None, help="the crank-length range a:b of an R1 map (default 0.01:0.25)")
    p.add_argument("--seeds", type=int, default=4,
                   help="seed curves spread over the range, whose events start the loci (default 4)")
    p.add_argument("--seed-at", dest="seed_at", default=None, metavar="P,P,...",
                   help="the seed curves' values of the map's parameter instead of --seeds")
    p.add_argument("--seed-R1", dest="seed_R1", default=None, metavar="R1,R1,...",
                   help="the seed curves' crank lengths (an R1 map) instead of --seeds")
    p.add_argument("--sweep", type=float, default=None, metavar="STEP",
                   help="also a curve every STEP over the range, to cross-check the loci (e.g. 0.01)")
    p.add_argument("--workers", type=int, default=None, help="curves in parallel (default: the number of cores)")
    p.add_argument("--scheduler", default=None, help="a dask.distributed scheduler address (optional extra 'dask')")
    p.add_argument("--label-at", dest="label_at", type=float, default=None,
                   help="label the events of the curve nearest this value (default: R1 = 0.15 on an R1 map, "
                        "else the middle seed)")
    p.add_argument("--label-R1", dest="label_R1", type=float, default=0.15, help=argparse.SUPPRESS)
    p.add_argument("--out", required=True, help="the map's directory (created)")
    p.set_defaults(func=commands.boundaries_command)

    p = sub.add_parser("simulate", help="time-domain check: Poincare points and Lyapunov exponents over a speed "
                       "sweep up and down, over AUTO's orbits (bifurcation.png)")
    p.add_argument("model")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="a model parameter (repeatable)")
    p.add_argument("--V", default=None, metavar="A:B:STEP", help="crank speeds, a:b:step or a,b,c (or --rpm with --rig)")
    p.add_argument("--turns", type=int, default=300, help="crank turns per speed (default 300)")
    p.add_argument("--transient", type=int, default=100, help="of which dropped before recording (default 100)")
    p.add_argument("--direction", choices=("both", "up", "down"), default="both",
                   help="sweep the speeds up, down or both (default; each from the last state of the speed before)")
    p.add_argument("--workers", type=int, default=None, help="threads (default: one per direction, up to the cores)")
    p.add_argument("--curve", action="append", metavar="DIR",
                   help="AUTO results to draw under the points: a flexmech curve or cascade directory "
                        "(repeatable; default: a curve over the speeds is computed into OUT/curve)")
    p.add_argument("--no-auto", dest="no_auto", action="store_true", help="no AUTO overlay")
    p.add_argument("--modes", type=int, default=None, metavar="N", help="bending modes on each flexible link")
    p.add_argument("--kinematics", choices=("simplified", "exact"), default=None,
                   help="exact: keep the foreshortening velocity in the kinetic energy")
    add_rig_arguments(p, "list")
    p.add_argument("--out", required=True, help="the simulation's directory (created)")
    p.set_defaults(func=commands.simulate_command)

    p = sub.add_parser("cascade", help="period-doubling cascade: the period-1 curve and the branches born at its "
                                       "flips, down to period 2^levels; events.json, cascade.json, cascade.png")
    _study_arguments(p, 0.1, 1.35, "branches")
    p.add_argument("--levels", type=int, default=3, help="down to period 2^levels (default 3: period 8)")
    p.add_argument("--out", required=True, help="the cascade's directory (created)")
    p.set_defaults(func=commands.cascade_command)

    add_safe_speeds_parser(sub, _study_arguments)

    p = sub.add_parser("experiment", help="the M = 9.2 apparatus of sec. 4.1.2 in rpm and inches (paper Fig. 6)")
    p.add_argument("--out", default="results/experiment")
    p.add_argument("--M", type=float, default=None, help="mass ratio (default: the paper's 9.2)")
    p.add_argument("--cascade-levels", dest="cascade_levels", type=int, default=0, metavar="N",
                   help="also the 1 in crank's period-doubling cascade near 780 rpm, down to period 2^N (default: none)")
    p.add_argument("--workers", type=int, default=None)
    p.set_defaults(func=commands.experiment_command)

    p = sub.add_parser("four-bar-study", help="the paper's section 4.2: Figs. 8, 9 and 10")
    p.add_argument("--out", default="results/four_bar")
    p.add_argument("--workers", type=int, default=None)
    p.set_defaults(func=commands.four_bar_study_command)

    p = sub.add_parser("modes-study", help="the slider-crank of Fig. 4 with 1-4 bending modes and exact kinematics "
                                           "(issue 12): modes_events.csv/.md, modes_curves.png, modes_boundaries.png")
    p.add_argument("--out", default="results/slider_crank/modes", help="the study's directory (default "
                   "results/slider_crank/modes)")
    p.add_argument("--workers", type=int, default=None, help="curves in parallel (default: one per core)")
    p.add_argument("--no-boundaries", dest="no_boundaries", action="store_true",
                   help="skip the three R1-V maps (most of the run time)")
    p.set_defaults(func=commands.modes_study_command)

    p = sub.add_parser("follower-study", help="the four-bar of Fig. 8 with a flexible follower (S3 = EI3/EI): "
                                              "curves and boundaries against the rigid follower's")
    p.add_argument("--out", required=True, help="the study's directory (created)")
    p.add_argument("--S3", default="1,3,10", help="follower stiffness ratios EI3/EI, comma-separated (default 1,3,10)")
    p.add_argument("--no-boundaries", dest="no_boundaries", action="store_true", help="curves only")
    p.add_argument("--workers", type=int, default=None, help="curves in parallel (default: one per core)")
    p.set_defaults(func=commands.follower_study_command)

    p = sub.add_parser("slider-crank-study", help="the paper's Fig. 4 (section 4.1.1) with a table against the paper")
    p.add_argument("--out", default="results/slider_crank")
    p.set_defaults(func=commands.slider_crank_study_command)
    return parser
