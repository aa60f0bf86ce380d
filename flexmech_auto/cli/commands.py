"""The `flexmech` commands: each takes the parsed arguments, calls the API or a study,
prints what it found (warnings on stderr) and returns the exit code.  Argument checks
that need no work run first, so that bad input gets its one-line error before AUTO runs.
"""
from __future__ import annotations

import argparse
import sys
import threading
from pathlib import Path

from .. import __version__
from ..progress import to_stderr
from ..runner import AutoInstall
from .rig import mapping_of, plot_curve, speed_options


def parse_sets(items: list[str]) -> dict[str, float]:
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


def info_command(args: argparse.Namespace) -> int:
    install = AutoInstall.locate(args.auto_dir)
    print(f"flexmech-auto {__version__}")
    print(f"AUTO-07p: {install.root} (found via {install.source}); header: {install.include_dir}")
    return 0


def build_auto_command(args: argparse.Namespace) -> int:
    from ..autobuild import AutoBuildError, build_auto

    try:
        prefix = build_auto(args.prefix, jobs=args.jobs, force=args.force,
                            progress=lambda m: print(f"flexmech: {m}", file=sys.stderr, flush=True))
    except AutoBuildError as err:
        print(f"flexmech: error: {err}", file=sys.stderr)
        return 2
    print(prefix)
    return 0


def generate_command(args: argparse.Namespace) -> int:
    from ..catalog import CATALOG
    from ..generate import write_model

    names = sorted(CATALOG) if args.all else args.models
    if not names:
        raise ValueError(f"name a model or pass --all; known models: {', '.join(sorted(CATALOG))}")
    for name in names:
        for path in write_model(name, args.root):
            print(path)
    return 0


def plotting_ahead() -> threading.Thread:
    """Import matplotlib and warm its fonts in a thread, while AUTO runs: about 0.2 s of a
    warm `flexmech curve` that the user no longer waits for (bench/README.md, "Changes and
    what they saved").  Join it before plotting."""
    def warm():
        try:
            from ..plotting import warm_up
            warm_up()
        except Exception:   # the figure is drawn (and any error shown) in the main thread
            pass
    thread = threading.Thread(target=warm, name="flexmech-plotting", daemon=True)
    thread.start()
    _WARMING.append(thread)
    return thread


# The warm-up threads started and not yet joined: `finish_plotting` joins them, so that no
# command returns (on an error too) while one is still importing matplotlib.  A daemon
# thread left inside that import at interpreter exit can abort the process (SIGABRT,
# "terminate called without an active exception": 5 of 130 error exits under load).
_WARMING: list[threading.Thread] = []


def finish_plotting() -> None:
    """Join every warm-up thread this process started (called by `cli.main` on its way out)."""
    while _WARMING:
        _WARMING.pop().join()


def curve_command(args: argparse.Namespace) -> int:
    from ..api import curve as compute

    values = parse_sets(args.set)
    out = Path(args.out)
    plotting = plotting_ahead()
    result = compute(args.model, **speed_options(args), amp_max=args.amp_max, out=out, modes=args.modes,
                     kinematics=args.kinematics, progress=True, auto_dir=args.auto_dir, **values)
    curve = result.data
    plotting.join()
    title = f"{curve.model}: " + ", ".join(f"{k} = {v:g}" for k, v in curve.parameters.items() if k != "V")
    plot_curve(curve, out, title)
    rig = mapping_of(args)
    for e in curve.events:
        print(f"{e.type:3s} V = {e.V:.6f}  amplitude = {e.amplitude:.5f}  ({e.source})" + ("" if rig is None else
              f"  {float(rig.rpm_from_V(e.V)):.1f} rpm, {float(rig.deflection_mm(e.amplitude)):.3g} mm"))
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


def _parse_range(text: str, option: str = "--R1") -> tuple[float, float]:
    """``a:b`` -> (a, b), the range of a boundary map's parameter given by `option`."""
    parts = text.split(":")
    try:
        nums = [float(x) for x in parts]
    except ValueError:
        raise ValueError(f"{option} takes a range a:b, got {text!r}") from None
    if len(nums) == 3:
        raise ValueError(f"{option} takes the range a:b (got {text!r}); for curves every STEP across it, "
                         f"add --sweep STEP")
    if len(nums) != 2 or not nums[0] < nums[1]:
        raise ValueError(f"{option} takes a range a:b with a < b, got {text!r}")
    return nums[0], nums[1]


def _seeds(text: str, option: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(f"{option} takes values separated by commas, got {text!r}") from None


def boundaries_command(args: argparse.Namespace) -> int:
    from ..api import boundaries as compute

    values = parse_sets(args.set)
    if args.over is not None:
        name, text = args.over
        if args.R1 is not None:
            raise ValueError(f"--R1 gives the range of an R1 map; with --over {name}, give R1 as --set R1=VALUE")
        over, R1 = (name, *_parse_range(text, f"--over {name}")), None
        if name == "R1":
            over, R1 = None, over[1:]
    else:
        over, R1 = None, _parse_range(args.R1 or "0.01:0.25")
    name, (lo, hi) = (over[0], over[1:]) if over else ("R1", R1)
    if R1 is not None and "R1" in values:
        raise ValueError("R1 is the map's parameter: give its range as --R1 a:b, not --set R1=VALUE")
    request = {**values, "R1": R1} if R1 is not None else values
    option, seed_text = ("--seed-at", args.seed_at) if args.seed_at or not args.seed_R1 else ("--seed-R1", args.seed_R1)
    seed_at = _seeds(seed_text, option) if seed_text else None
    if args.seed_R1 and (args.seed_at or over is not None):
        raise ValueError(f"--seed-R1 gives the seeds of an R1 map (this one is over {name}): give --seed-at")
    if seed_at is not None and any(not lo <= r <= hi for r in seed_at):
        raise ValueError(f"{option} {[r for r in seed_at if not lo <= r <= hi]} outside the range of {name} "
                         f"{lo:g}:{hi:g}")
    if seed_at is None and args.seeds < 1:
        raise ValueError(f"--seeds takes a number of seed curves >= 1, got {args.seeds}")
    if args.sweep is not None and not args.sweep > 0:
        raise ValueError(f"--sweep takes a step > 0, got {args.sweep}")
    out = Path(args.out)
    plotting = plotting_ahead()
    result = compute(args.model, over=over, **speed_options(args), seeds=args.seeds, seed_at=seed_at,
                     sweep=args.sweep, amp_max=args.amp_max, out=out, modes=args.modes, kinematics=args.kinematics,
                     workers=args.workers, scheduler=args.scheduler, progress=True, auto_dir=args.auto_dir, **request)
    plotting.join()
    from ..plotting import plot_boundaries

    p = result.parameter
    label = args.label_at if args.label_at is not None else args.label_R1 if over is None else \
        result.seeds[len(result.seeds) // 2]
    model = args.model + ("" if args.modes is None else f", {args.modes} modes") + (
        "" if args.kinematics is None else f", {args.kinematics} kinematics")
    title = f"{model}: instability zones over {p}, " + ", ".join(f"{k} = {v:g}" for k, v in values.items())
    plot_boundaries(result.result, result.bands, out / "boundaries.png", title, label_at=label)
    rig = mapping_of(args, free=(p,))
    if rig is not None:          # the same map with the crank speed in rpm as a second axis
        from ..plotting_rig import plot_boundaries_physical

        plot_boundaries_physical(result.result, result.bands, out / "boundaries.png", title, rig)
    for c in result.curves:
        _warn_unresolved(c.data, f" {p} = {c.parameters.get(p, float('nan')):g}:")
    failed = [c for c in result.result.cases if c.status == "failed"]
    print(f"{len(result.curves)} curves ({len(result.seeds)} seeds: {p} = " + ", ".join(f"{r:g}" for r in result.seeds)
          + (f"; {len(result.fills)} added between the loci's crossings" if result.fills else "")
          + f"), {len(result.points)} events, {len(result.loci)} loci; wrote {out / 'loci.csv'}, "
          f"{out / 'sweep_events.csv'}, {out / 'boundaries.png'}")
    if args.sweep is not None:
        print(f"cross-check sweep every {args.sweep:g}: {len(result.missed)} of its events on no locus of the seed "
              "curves" + (" (each seeded a locus of its own): " + ", ".join(
                  f"{q.label} at {p} = {q.p:g}, V = {q.V:.5g}" for q in result.missed) if result.missed else ""))
    if failed:
        print(f"{len(failed)} cases failed: " + "; ".join(f"{p} = {c.p:g}: {c.message}" for c in failed),
              file=sys.stderr)
        return 1
    return 0


def cascade_command(args: argparse.Namespace) -> int:
    from ..api import cascade as compute

    values = parse_sets(args.set)
    out = Path(args.out)
    plotting = plotting_ahead()
    result = compute(args.model, **speed_options(args), levels=args.levels, amp_max=args.amp_max,
                     out=out, modes=args.modes, kinematics=args.kinematics, progress=True, auto_dir=args.auto_dir, **values)
    plotting.join()
    from ..plotting import plot_cascade

    title = f"{args.model}: period-doubling cascade, " + ", ".join(f"{k} = {v:g}" for k, v in values.items())
    rig = mapping_of(args)
    if rig is None:
        plot_cascade(result.branches, out / "cascade.png", title)
    else:
        from ..plotting_rig import plot_cascade_physical

        plot_cascade_physical(result.branches, out / "cascade.png", title, rig)

    def speed(V: float) -> str:
        return f"V = {V:.6f}" + ("" if rig is None else f" ({rig.rpm_from_V(V):.1f} rpm)")

    # what is not settled first: every change no AUTO run located, with its branch and period
    unresolved = [(b, u) for b in result.branches for u in b.curve.unresolved]
    if unresolved:
        print(f"{len(unresolved)} stability changes not located (cascade.json \"unresolved\"):")
        for b, u in unresolved:
            print(f"  branch {b.number} (period {b.period}): {u.kind} between {speed(u.V[0])} and {speed(u.V[1])}: "
                  f"{u.reason}")
    for b in result.branches:
        for run, why in b.retraced:
            print(f"branch {b.number} (period {b.period}), run {run}: cut, {why}")
    for parent, flip, period, why in result.dropped:
        print(f"the period-{period} branch of the flip at {speed(flip.V)} of branch {parent}: dropped, {why}")
    for b in result.branches:
        origin = "" if b.origin is None else f" from the flip at {speed(b.origin.V)} of branch {b.parent}"
        print(f"branch {b.number}: period {b.period}{origin}; " + (", ".join(
            f"{e.type} {speed(e.V)}" for e in b.curve.events) or "no events"))
        _warn_unresolved(b.curve, f" branch {b.number}:")
    for seq in result.sequences:
        ratios = ", ".join(f"{d:.4g}" for d in seq.deltas) or "none (two flips)"
        print(f"flips of periods {'-'.join(str(p) for p in seq.periods)} at "
              + ", ".join(speed(v) for v in seq.V) + f"; Feigenbaum ratios {ratios}; accumulation near "
              f"{speed(seq.V_accumulation)} (delta {seq.delta_used:.4g})")
    print(f"wrote {out / 'events.json'}, {out / 'cascade.json'}, {out / 'cascade.png'}, a directory per branch")
    return 0


# The most speeds `flexmech simulate --V a:b:step` takes: about 5 hours of CPU a direction
# at the 0.18 s a speed of the README's diagram (bench/README-simulate.md).
MAX_SPEEDS = 100_000


def _parse_speeds(text: str, option: str = "--V") -> list[float]:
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
        raise ValueError(f"{option} takes a:b:step (e.g. 0.30:0.40:0.0005) or speeds a,b,c > 0; got {text!r}") from None
    if not (0 < a < b < float("inf") and step > 0):
        raise ValueError(f"{option} a:b:step needs 0 < a < b and step > 0; got {text!r}")
    n = int((b - a) / step + 1e-9)
    if n + 1 > MAX_SPEEDS:
        raise ValueError(f"{option} a:b:step gives {n + 1} speeds, more than {MAX_SPEEDS}: take a larger step; "
                         f"got {text!r}")
    return [round(a + k * step, 12) for k in range(n + 1)]


def simulate_command(args: argparse.Namespace) -> int:
    """`fm.simulate` over the speeds of --V; every argument is checked there before AUTO
    runs or anything is integrated."""
    from ..api import simulate
    from ..simulation import jumps

    values = parse_sets(args.set)
    if "V" in values:       # fm.simulate's own V: the speeds
        raise ValueError("V is the crank speed the simulation sweeps: give its values with --V a:b:step or "
                         "--V a,b,c, not --set V=...")
    if args.V is None and args.rpm is None:
        raise ValueError("--V takes the crank speeds, a:b:step (e.g. 0.30:0.40:0.0005) or a,b,c; with --rig, "
                         "--rpm a:b:step gives them in rev/min")
    speeds = {} if args.V is None else {"V": _parse_speeds(args.V)}
    out = Path(args.out)
    directions = ("up", "down") if args.direction == "both" else (args.direction,)
    plotting = plotting_ahead()
    sim = simulate(args.model, **speeds, **speed_options(args, "list", _parse_speeds),
                   turns=args.turns, transient=args.transient, directions=directions,
                   modes=args.modes, kinematics=args.kinematics,
                   workers=args.workers, curves=args.curve, overlay=not args.no_auto, out=out, progress=True,
                   auto_dir=args.auto_dir, **values)
    plotting.join()
    from ..plotting_time import plot_bifurcation

    rig = mapping_of(args)
    if rig is None:
        plot_bifurcation(sim, out / "bifurcation.png")
    else:
        from ..plotting_rig import plot_bifurcation_physical

        plot_bifurcation_physical(sim, out / "bifurcation.png", rig)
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


def experiment_command(args: argparse.Namespace) -> int:
    from ..studies.experiment import experiment_study

    return _report_study(experiment_study(Path(args.out), M=args.M, cascade_levels=args.cascade_levels,
                                          install=AutoInstall.locate(args.auto_dir), workers=args.workers))


def four_bar_study_command(args: argparse.Namespace) -> int:
    """Paper section 4.2: Fig. 8 (R1 = 0.04, 0.08), Fig. 9 (R1-V boundaries), Fig. 10 (R3)."""
    from ..studies.paper import four_bar_study

    return _report_study(four_bar_study(Path(args.out), install=AutoInstall.locate(args.auto_dir),
                                        workers=args.workers))


def modes_study_command(args: argparse.Namespace) -> int:
    """Issue 12: the slider-crank of Fig. 4 with 1-4 bending modes and exact kinematics."""
    from ..studies.modes import run_modes_study

    install = AutoInstall.locate(args.auto_dir)
    study = run_modes_study(Path(args.out), install=install, workers=args.workers,
                            boundaries=not args.no_boundaries,
                            progress=to_stderr)
    for (name, R1), curve in study.curves.items():
        _warn_unresolved(curve, f" {name}, R1 = {R1:g}:")
    print(study.summary)
    print("wrote " + ", ".join(str(p) for p in study.files.values()))
    return 0


def follower_study_command(args: argparse.Namespace) -> int:
    """Issue 12: the Fig. 8 four-bar with a flexible follower, S3 = 1, 3, 10 (or --S3)."""
    from ..studies.flexible_follower import run_flexible_follower_study

    try:
        S3 = [float(x) for x in args.S3.split(",")]
    except ValueError:
        raise ValueError(f"--S3 takes stiffness ratios separated by commas, got {args.S3!r}") from None
    if not S3 or min(S3) <= 0:
        raise ValueError(f"--S3 takes stiffness ratios EI3/EI > 0, got {args.S3!r}")
    study = run_flexible_follower_study(args.out, install=AutoInstall.locate(args.auto_dir), workers=args.workers,
                                        S3_values=S3, boundaries=not args.no_boundaries,
                                        progress=to_stderr)
    text = study.files["events_md"].read_text()
    print(text.split("## Events against", 1)[0].rstrip())
    print("wrote " + ", ".join(str(p) for p in study.files.values()))
    return 0


def slider_crank_study_command(args: argparse.Namespace) -> int:
    """Paper section 4.1: Fig. 4 (M = 2) against the paper's speeds."""
    from ..studies.paper import slider_crank_study

    return _report_study(slider_crank_study(Path(args.out), install=AutoInstall.locate(args.auto_dir)))
