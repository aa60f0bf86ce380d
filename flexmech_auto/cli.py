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
from __future__ import annotations

import argparse
import gc
import sys
import threading
from pathlib import Path

from . import __version__
from .runner import AutoError, AutoInstall


def _parse_sets(items: list[str]) -> dict[str, float]:
    values = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--set takes NAME=VALUE, got {item!r}")
        try:
            values[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--set {name.strip()}: {value!r} is not a number") from None
    return values


def _cmd_info(args: argparse.Namespace) -> int:
    install = AutoInstall.locate(args.auto_dir)
    print(f"flexmech-auto {__version__}")
    print(f"AUTO-07p: {install.root} (found via {install.source}); header: {install.include_dir}")
    return 0


def _cmd_build_auto(args: argparse.Namespace) -> int:
    from .autobuild import AutoBuildError, build_auto

    try:
        prefix = build_auto(args.prefix, jobs=args.jobs, force=args.force,
                            progress=lambda m: print(f"flexmech: {m}", file=sys.stderr, flush=True))
    except AutoBuildError as err:
        print(f"flexmech: error: {err}", file=sys.stderr)
        return 2
    print(prefix)
    return 0


def _cmd_generate(args: argparse.Namespace) -> int:
    from .catalog import CATALOG
    from .generate import write_model

    names = sorted(CATALOG) if args.all else args.models
    if not names:
        raise ValueError(f"name a model or pass --all; known models: {', '.join(sorted(CATALOG))}")
    for name in names:
        for path in write_model(name, args.root):
            print(path)
    return 0


def _plotting_ahead() -> threading.Thread:
    """Import matplotlib and warm its fonts in a thread, while AUTO runs: about 0.2 s of a
    warm `flexmech curve` that the user no longer waits for (bench/README.md, "Changes and
    what they saved").  Join it before plotting."""
    def warm():
        try:
            from .plotting import warm_up
            warm_up()
        except Exception:   # the figure is drawn (and any error shown) in the main thread
            pass
    thread = threading.Thread(target=warm, name="flexmech-plotting", daemon=True)
    thread.start()
    return thread


def _cmd_curve(args: argparse.Namespace) -> int:
    from .api import curve as compute

    values = _parse_sets(args.set)
    out = Path(args.out)
    plotting = _plotting_ahead()
    result = compute(args.model, V_min=args.V_min, V_max=args.V_max, amp_max=args.amp_max, out=out, modes=args.modes,
                     kinematics=args.kinematics, progress=True, auto_dir=args.auto_dir, **values)
    curve = result.data
    plotting.join()
    from .plotting import plot_resonance_curves

    title = f"{curve.model}: " + ", ".join(f"{k} = {v:g}" for k, v in curve.parameters.items() if k != "V")
    plot_resonance_curves([curve], out / "curve.png", title)
    for e in curve.events:
        print(f"{e.type:3s} V = {e.V:.6f}  amplitude = {e.amplitude:.5f}  ({e.source})")
    if curve.rejected:
        print(f"{len(curve.rejected)} AUTO labels or count changes rejected by the multipliers (events.json: rejected)")
    _warn_unresolved(curve)
    print(f"wrote {out / 'curve.csv'}, {out / 'events.json'}, {out / 'curve.png'}; AUTO's files in {out / 'raw'}")
    return 0


def _warn_unresolved(curve, where: str = "") -> None:
    """Every stability change no AUTO run could locate, as a warning with its bracket."""
    for u in curve.unresolved:
        what = "the continuation turned back without a fold" if u.kind == "reversal" else f"a {u.kind} (count change " \
            f"{u.counts_before} -> {u.counts_after})"
        print(f"flexmech: warning:{where} {what} between V = {u.V[0]:.6g} and {u.V[1]:.6g} "
              f"(amplitude {u.amplitude[0]:.4g} to {u.amplitude[1]:.4g}) was not located: {u.reason}", file=sys.stderr)


def _parse_range(text: str) -> tuple[float, float]:
    """``a:b`` -> (a, b), the crank-length range of a boundary map."""
    parts = text.split(":")
    try:
        nums = [float(x) for x in parts]
    except ValueError:
        raise ValueError(f"--R1 takes a range a:b, got {text!r}") from None
    if len(nums) == 3:
        raise ValueError(f"--R1 takes the range a:b (got {text!r}); for curves every STEP across it, "
                         f"add --sweep STEP")
    if len(nums) != 2 or not 0 < nums[0] < nums[1]:
        raise ValueError(f"--R1 takes a range a:b with 0 < a < b, got {text!r}")
    return nums[0], nums[1]


def _cmd_boundaries(args: argparse.Namespace) -> int:
    from .api import boundaries as compute

    values = _parse_sets(args.set)
    lo, hi = _parse_range(args.R1)
    seed_R1 = None
    if args.seed_R1:
        try:
            seed_R1 = [float(x) for x in args.seed_R1.split(",")]
        except ValueError:
            raise ValueError(f"--seed-R1 takes crank lengths separated by commas, got {args.seed_R1!r}") from None
        outside = [r for r in seed_R1 if not lo <= r <= hi]
        if outside:
            raise ValueError(f"--seed-R1 {outside} outside the --R1 range {lo:g}:{hi:g}")
    elif args.seeds < 1:
        raise ValueError(f"--seeds takes a number of seed curves >= 1, got {args.seeds}")
    if args.sweep is not None and not args.sweep > 0:
        raise ValueError(f"--sweep takes a step > 0, got {args.sweep}")
    out = Path(args.out)
    plotting = _plotting_ahead()
    result = compute(args.model, R1=(lo, hi), V_min=args.V_min, V_max=args.V_max, seeds=args.seeds, seed_R1=seed_R1,
                     sweep=args.sweep, amp_max=args.amp_max, out=out, modes=args.modes, kinematics=args.kinematics, workers=args.workers,
                     scheduler=args.scheduler, progress=True, auto_dir=args.auto_dir, **values)
    plotting.join()
    from .plotting import plot_boundaries

    name = args.model + ("" if args.modes is None else f", {args.modes} modes") + (
        "" if args.kinematics is None else f", {args.kinematics} kinematics")
    title = f"{name}: instability zones, " + ", ".join(f"{k} = {v:g}" for k, v in values.items())
    plot_boundaries(result.result, result.bands, out / "boundaries.png", title, label_R1=args.label_R1)
    for c in result.curves:
        _warn_unresolved(c.data, f" R1 = {c.parameters.get('R1', float('nan')):g}:")
    failed = [c for c in result.result.cases if c.status == "failed"]
    print(f"{len(result.curves)} curves ({len(result.seeds)} seeds: " + ", ".join(f"{r:g}" for r in result.seeds)
          + (f"; {len(result.fills)} added between the loci's crossings" if result.fills else "")
          + f"), {len(result.points)} events, {len(result.loci)} loci; wrote {out / 'loci.csv'}, "
          f"{out / 'sweep_events.csv'}, {out / 'boundaries.png'}")
    if args.sweep is not None:
        print(f"cross-check sweep every {args.sweep:g}: {len(result.missed)} of its events on no locus of the seed "
              "curves" + (" (each seeded a locus of its own): " + ", ".join(
                  f"{p.label} at R1 = {p.R1:g}, V = {p.V:.5g}" for p in result.missed) if result.missed else ""))
    if failed:
        print(f"{len(failed)} cases failed: " + "; ".join(f"R1 = {c.R1:g}: {c.message}" for c in failed), file=sys.stderr)
        return 1
    return 0


def _cmd_cascade(args: argparse.Namespace) -> int:
    from .api import cascade as compute

    values = _parse_sets(args.set)
    out = Path(args.out)
    plotting = _plotting_ahead()
    result = compute(args.model, V_min=args.V_min, V_max=args.V_max, levels=args.levels, amp_max=args.amp_max,
                     out=out, modes=args.modes, kinematics=args.kinematics, progress=True, auto_dir=args.auto_dir, **values)
    plotting.join()
    from .plotting import plot_cascade

    title = f"{args.model}: period-doubling cascade, " + ", ".join(f"{k} = {v:g}" for k, v in values.items())
    plot_cascade(result.branches, out / "cascade.png", title)
    for b in result.branches:
        origin = "" if b.origin is None else f" from the flip at V = {b.origin.V:.6f} of branch {b.parent}"
        print(f"branch {b.number}: period {b.period}{origin}; " + (", ".join(
            f"{e.type} V = {e.V:.6f}" for e in b.curve.events) or "no events"))
        _warn_unresolved(b.curve, f" branch {b.number}:")
    for seq in result.sequences:
        ratios = ", ".join(f"{d:.4g}" for d in seq.deltas) or "none (two flips)"
        print(f"flips of periods {'-'.join(str(p) for p in seq.periods)} at V = "
              + ", ".join(f"{v:.6f}" for v in seq.V) + f"; Feigenbaum ratios {ratios}; accumulation near V = "
              f"{seq.V_accumulation:.6f} (delta {seq.delta_used:.4g})")
    print(f"wrote {out / 'events.json'}, {out / 'cascade.json'}, {out / 'cascade.png'}, a directory per branch")
    return 0


def _parse_speeds(text: str) -> list[float]:
    """``a:b:step`` -> a, a + step, ... up to b (b included when on the grid); ``a,b,c`` -> those."""
    try:
        if ":" in text:
            a, b, step = (float(x) for x in text.split(":"))
        else:
            speeds = [float(x) for x in text.split(",") if x.strip()]
            if not speeds or min(speeds) <= 0:
                raise ValueError
            return speeds
    except ValueError:
        raise ValueError(f"--V takes a:b:step (e.g. 0.30:0.40:0.0005) or speeds a,b,c > 0; got {text!r}") from None
    if not (0 < a < b and step > 0):
        raise ValueError(f"--V a:b:step needs 0 < a < b and step > 0; got {text!r}")
    n = int((b - a) / step + 1e-9)
    return [round(a + k * step, 12) for k in range(n + 1)]


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .api import simulate
    from .simulation import jumps

    values = _parse_sets(args.set)
    speeds = _parse_speeds(args.V)
    out = Path(args.out)
    directions = ("up", "down") if args.direction == "both" else (args.direction,)
    plotting = _plotting_ahead()
    sim = simulate(args.model, V=speeds, turns=args.turns, transient=args.transient, directions=directions,
                   modes=args.modes, kinematics=args.kinematics,
                   workers=args.workers, curves=args.curve, overlay=not args.no_auto, out=out, progress=True,
                   auto_dir=args.auto_dir, **values)
    plotting.join()
    from .plotting_time import plot_bifurcation

    plot_bifurcation(sim, out / "bifurcation.png")
    for d, sw in sim.sweeps.items():
        for a, b in jumps(sw):
            print(f"{d:4s} jump between V = {a:.6g} and {b:.6g}")
        chaotic = sw.V[sw.lyapunov > 0]
        if chaotic.size:
            print(f"{d:4s} positive Lyapunov exponent at {chaotic.size} speeds, V = {chaotic.min():.6g} ... "
                  f"{chaotic.max():.6g}")
        failed = sw.V[sw.status != 0]
        if failed.size:
            print(f"{d:4s} no bounded motion (the mechanism cannot assemble) at {failed.size} speeds, "
                  f"V = {failed.min():.6g} ... {failed.max():.6g}")
    for e in sim.events:
        print(f"AUTO {e.type:3s} V = {e.V:.6f}")
    print(f"wrote {out / 'poincare.csv'}, {out / 'lyapunov.csv'}, {out / 'auto_poincare.csv'}, "
          f"{out / 'simulation.json'}, {out / 'bifurcation.png'} ({sim.seconds:.1f} s)")
    return 0


def _report_study(study) -> int:
    """A study's unresolved changes as warnings, its table, and the files it wrote."""
    for label, curve in study.curves:
        _warn_unresolved(curve, f" {label}:")
    print(study.text)
    print("wrote " + ", ".join(str(p) for p in study.files))
    return 0


def _cmd_experiment(args: argparse.Namespace) -> int:
    from .studies.experiment import experiment_study

    return _report_study(experiment_study(Path(args.out), M=args.M, cascade_levels=args.cascade_levels,
                                          install=AutoInstall.locate(args.auto_dir), workers=args.workers))


def _cmd_four_bar_study(args: argparse.Namespace) -> int:
    """Paper section 4.2: Fig. 8 (R1 = 0.04, 0.08), Fig. 9 (R1-V boundaries), Fig. 10 (R3)."""
    from .studies.paper import four_bar_study

    return _report_study(four_bar_study(Path(args.out), install=AutoInstall.locate(args.auto_dir),
                                        workers=args.workers))


def _cmd_modes_study(args: argparse.Namespace) -> int:
    """Issue 12: the slider-crank of Fig. 4 with 1-4 bending modes and exact kinematics."""
    from .studies.modes import run_modes_study

    install = AutoInstall.locate(args.auto_dir)
    study = run_modes_study(Path(args.out), install=install, workers=args.workers,
                            boundaries=not args.no_boundaries,
                            progress=lambda m: print(m, file=sys.stderr, flush=True))
    for (name, R1), curve in study.curves.items():
        _warn_unresolved(curve, f" {name}, R1 = {R1:g}:")
    print(study.summary)
    print("wrote " + ", ".join(str(p) for p in study.files.values()))
    return 0


def _cmd_follower_study(args: argparse.Namespace) -> int:
    """Issue 12: the Fig. 8 four-bar with a flexible follower, S3 = 1, 3, 10 (or --S3)."""
    from .studies.flexible_follower import run_flexible_follower_study

    try:
        S3 = [float(x) for x in args.S3.split(",")]
    except ValueError:
        raise ValueError(f"--S3 takes stiffness ratios separated by commas, got {args.S3!r}") from None
    if not S3 or min(S3) <= 0:
        raise ValueError(f"--S3 takes stiffness ratios EI3/EI > 0, got {args.S3!r}")
    study = run_flexible_follower_study(args.out, install=AutoInstall.locate(args.auto_dir), workers=args.workers,
                                        S3_values=S3, boundaries=not args.no_boundaries,
                                        progress=lambda m: print(m, file=sys.stderr))
    text = study.files["events_md"].read_text()
    print(text.split("## Events against", 1)[0].rstrip())
    print("wrote " + ", ".join(str(p) for p in study.files.values()))
    return 0


def _cmd_slider_crank_study(args: argparse.Namespace) -> int:
    """Paper section 4.1: Fig. 4 (M = 2) against the paper's speeds."""
    from .studies.paper import slider_crank_study

    return _report_study(slider_crank_study(Path(args.out), install=AutoInstall.locate(args.auto_dir)))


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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="flexmech", description=__doc__.split("\n", 1)[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"flexmech-auto {__version__}")
    parser.add_argument("--auto-dir", default=None,
                        help="an AUTO-07p build to use (default: $AUTO_DIR, then a checkout's `make auto` build, "
                             "then `flexmech build-auto`'s in the user's data directory, then Debian's)")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("info", help="show the AUTO install in use")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("build-auto", help="build AUTO-07p v0.9.3 from public source (PyPI) for this user")
    p.add_argument("--prefix", default=None, help="where to build it (default: the user's data directory, "
                   "where the package looks for it)")
    p.add_argument("--jobs", type=int, default=None, help="parallel make jobs (default: the cores)")
    p.add_argument("--force", action="store_true", help="build again even where a build is found")
    p.set_defaults(func=_cmd_build_auto)

    p = sub.add_parser("generate", help="write the generated AUTO model directories")
    p.add_argument("models", nargs="*", help="catalog models, or path/to/file.py:function for a mechanism of your own")
    p.add_argument("--all", action="store_true", help="every model of the catalog")
    p.add_argument("--root", default="auto_models", help="where model directories go (default auto_models)")
    p.set_defaults(func=_cmd_generate)

    p = sub.add_parser("curve", help="one resonance curve: curve.csv, multipliers.csv, events.json, curve.png, "
                                     "AUTO's files")
    _study_arguments(p, 0.1, 1.35, "the sweep and its re-runs")
    p.add_argument("--out", required=True, help="the curve's directory (created)")
    p.set_defaults(func=_cmd_curve)

    p = sub.add_parser("boundaries", help="R1-V stability boundaries (paper Fig. 5): AUTO's loci from a few seed "
                                          "curves, the zones between them; loci.csv, sweep_events.csv, boundaries.png")
    _study_arguments(p, 0.2, 1.4, "curves")
    p.add_argument("--R1", default="0.01:0.25", help="the crank-length range a:b of the map (default 0.01:0.25)")
    p.add_argument("--seeds", type=int, default=4,
                   help="seed curves spread over the range, whose events start the loci (default 4)")
    p.add_argument("--seed-R1", dest="seed_R1", default=None, metavar="R1,R1,...",
                   help="the seed curves' crank lengths instead of --seeds")
    p.add_argument("--sweep", type=float, default=None, metavar="STEP",
                   help="also a curve every STEP over the range, to cross-check the loci (e.g. 0.01)")
    p.add_argument("--workers", type=int, default=None, help="curves in parallel (default: the number of cores)")
    p.add_argument("--scheduler", default=None, help="a dask.distributed scheduler address (optional extra 'dask')")
    p.add_argument("--label-R1", dest="label_R1", type=float, default=0.15, help="label the events of this curve")
    p.add_argument("--out", required=True, help="the map's directory (created)")
    p.set_defaults(func=_cmd_boundaries)

    p = sub.add_parser("simulate", help="time-domain check: Poincare points and Lyapunov exponents over a speed "
                       "sweep up and down, over AUTO's orbits (bifurcation.png)")
    p.add_argument("model")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="a model parameter (repeatable)")
    p.add_argument("--V", required=True, metavar="A:B:STEP", help="crank speeds, a:b:step or a,b,c")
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
    p.add_argument("--out", required=True, help="the simulation's directory (created)")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("cascade", help="period-doubling cascade: the period-1 curve and the branches born at its "
                                       "flips, down to period 2^levels; events.json, cascade.json, cascade.png")
    _study_arguments(p, 0.1, 1.35, "branches")
    p.add_argument("--levels", type=int, default=3, help="down to period 2^levels (default 3: period 8)")
    p.add_argument("--out", required=True, help="the cascade's directory (created)")
    p.set_defaults(func=_cmd_cascade)

    p = sub.add_parser("experiment", help="the M = 9.2 apparatus of sec. 4.1.2 in rpm and inches (paper Fig. 6)")
    p.add_argument("--out", default="results/experiment")
    p.add_argument("--M", type=float, default=None, help="mass ratio (default: the paper's 9.2)")
    p.add_argument("--cascade-levels", dest="cascade_levels", type=int, default=0, metavar="N",
                   help="also the 1 in crank's period-doubling cascade near 780 rpm, down to period 2^N (default: none)")
    p.add_argument("--workers", type=int, default=None)
    p.set_defaults(func=_cmd_experiment)

    p = sub.add_parser("four-bar-study", help="the paper's section 4.2: Figs. 8, 9 and 10")
    p.add_argument("--out", default="results/four_bar")
    p.add_argument("--workers", type=int, default=None)
    p.set_defaults(func=_cmd_four_bar_study)

    p = sub.add_parser("modes-study", help="the slider-crank of Fig. 4 with 1-4 bending modes and exact kinematics "
                                           "(issue 12): modes_events.csv/.md, modes_curves.png, modes_boundaries.png")
    p.add_argument("--out", default="results/slider_crank/modes", help="the study's directory (default "
                   "results/slider_crank/modes)")
    p.add_argument("--workers", type=int, default=None, help="curves in parallel (default: one per core)")
    p.add_argument("--no-boundaries", dest="no_boundaries", action="store_true",
                   help="skip the three R1-V maps (most of the run time)")
    p.set_defaults(func=_cmd_modes_study)

    p = sub.add_parser("follower-study", help="the four-bar of Fig. 8 with a flexible follower (S3 = EI3/EI): "
                                              "curves and boundaries against the rigid follower's")
    p.add_argument("--out", required=True, help="the study's directory (created)")
    p.add_argument("--S3", default="1,3,10", help="follower stiffness ratios EI3/EI, comma-separated (default 1,3,10)")
    p.add_argument("--no-boundaries", dest="no_boundaries", action="store_true", help="curves only")
    p.add_argument("--workers", type=int, default=None, help="curves in parallel (default: one per core)")
    p.set_defaults(func=_cmd_follower_study)

    p = sub.add_parser("slider-crank-study", help="the paper's Fig. 4 (section 4.1.1) with a table against the paper")
    p.add_argument("--out", default="results/slider_crank")
    p.set_defaults(func=_cmd_slider_crank_study)
    return parser


def command() -> int:
    """The `flexmech` console script: `main`, then a quick exit.

    Every result is written (atomically) by then.  Freezing the heap spares the
    interpreter's final garbage collection over matplotlib's objects: 0.07 s of a 0.8 s
    `flexmech curve` (bench/README.md, "Changes and what they saved")."""
    code = main()
    sys.stdout.flush()
    gc.freeze()
    return code


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (AutoError, ValueError) as err:
        print(f"flexmech: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:          # e.g. an --out that cannot be created: a file in the way, no permission
        where = f" {err.filename}" if err.filename else ""
        print(f"flexmech: error: cannot write{where}: {err.strerror or err}", file=sys.stderr)
        return 2
