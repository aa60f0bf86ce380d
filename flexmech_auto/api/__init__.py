"""The Python API: one call per study, for notebooks and scripts.

    >>> import flexmech_auto as fm
    >>> c = fm.curve("slider_crank", R1=0.04, M=2, mu1=0.085, V_min=0.1, V_max=1.35)  # doctest: +SKIP
    >>> [(e.type, round(e.V, 4)) for e in c.events]                                   # doctest: +SKIP
    [('LP', 0.8034), ('LP', 0.5252), ('PD', 1.0714)]
    >>> c.plot()                                                                      # doctest: +SKIP
    >>> b = fm.boundaries("slider_crank", M=2, mu1=0.085, R1=(0.01, 0.25), V_min=0.2, V_max=1.4)  # doctest: +SKIP

Each call validates its parameters before AUTO runs (a ValueError naming the parameter
and its range), runs in its own directory `out` (``out=None``: a temporary one, only the
parsed results kept), and returns a result whose ``plot()`` draws the figure of the
matching `flexmech` command (a thin layer over these functions).  Parameters are
non-dimensional (Beale & Lee 1996, eq. 34): R1 = crank length / rod length, V = crank
speed / the rod's first pinned-pinned bending frequency, M = slider (or follower) mass /
rod mass, mu1 the modal damping of eq. 35, F the gas force.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Callable, Sequence

from ..analysis.zones import map_bands
from ..catalog import model_name
from ..continuation import rig as rigs, store
from ..continuation.curve import DEFAULT_AMP_MAX, compute_curve
from ..maps.boundaries import DEFAULT_BOUNDARY_SEEDS, compute_boundaries, map_request, map_seeds, sweep_grid
from ..progress import sink
from ..runner import AutoInstall
from .results import BoundaryMap, CascadeMap, Curve

__all__ = ["Curve", "BoundaryMap", "CascadeMap", "curve", "load_curve", "boundaries", "cascade", "simulate"]

Progress = Callable[[str], None] | bool | None


def _install(auto_dir: str | os.PathLike | None) -> AutoInstall | None:
    """`auto_dir`'s AUTO, or None: the call finds AUTO after checking its arguments."""
    return AutoInstall.locate(auto_dir) if auto_dir is not None else None


def _in(out, prefix: str):
    """(directory, temporary directory or None) for a call's `out`."""
    if out is not None:
        return Path(out), None
    tmp = tempfile.TemporaryDirectory(prefix=f"flexmech-{prefix}-")
    return Path(tmp.name), tmp


@rigs.with_rig()
def curve(model: str, *, V_min: float = 0.1, V_max: float = 1.35, amp_max: float = DEFAULT_AMP_MAX,
          out: str | os.PathLike | None = None, modes: int | None = None, kinematics: str | None = None,
          progress: Progress = None,
          auto_dir: str | os.PathLike | None = None, workers: int | None = None, **parameters: float) -> Curve:
    """One resonance curve of `model` at the given parameters, swept in V.

    Parameters
    ----------
    model : str
        A catalog model (``slider_crank``, ``four_bar``, ... ; ``NAME_Nmode`` for N
        bending modes).
    V_min, V_max : float
        The crank-speed range (non-dimensional, eq. 34).
    amp_max : float
        The sweep stops where ``max |gamma|`` passes it; the curve then falls into pieces,
        which seed homotopies at further speeds find.
    out : path or None
        Directory of the results and of AUTO's raw files; None: a temporary one, of
        which only the parsed curve is kept.
    modes : int, optional
        Bending modes on each flexible link (default: the model's own, 1 for the paper's).
    kinematics : {"simplified", "exact"}, optional
        ``"exact"`` keeps the foreshortening velocity of the flexible links in the kinetic
        energy (default: the model's own, the paper's simplified kinematics).
    progress : bool or callable
        True: progress lines on stderr; a callable receives them.
    auto_dir : path, optional
        An AUTO-07p build to use (default: ``$AUTO_DIR``, a checkout's ``make auto``
        build, ``flexmech build-auto``'s, Debian's).
    workers : int, optional
        AUTO re-runs in parallel (default: one per core).
    **parameters : float
        The model's parameters by name (R1, M, mu1, F, ...); the rest take defaults.

    Raises
    ------
    ValueError
        A parameter outside its range, an unknown name, or V given as a value.
    """
    where, tmp = _in(out, "curve")
    try:
        data = compute_curve(model_name(model, modes, kinematics), parameters, V_min, V_max, where,
                             amp_max=amp_max,
                             install=_install(auto_dir), progress=sink(progress), workers=workers)
    finally:
        if tmp is not None:
            tmp.cleanup()
    return Curve(data if tmp is None else replace(data, raw={}), None if tmp is not None else where)


def load_curve(out: str | os.PathLike) -> Curve:
    """A curve back from the directory a `curve` call (or ``flexmech curve``) wrote."""
    return Curve(store.load_curve(out), Path(out))


@rigs.with_rig(mapped=True)
def boundaries(model: str, *, over: tuple | None = None, R1: tuple[float, float] | float | None = None,
               V_min: float = 0.2, V_max: float = 1.4, seeds: int = DEFAULT_BOUNDARY_SEEDS,
               seed_at: Sequence[float] | None = None, seed_R1: Sequence[float] | None = None,
               sweep: float | None = None, fill: bool = True, amp_max: float = DEFAULT_AMP_MAX,
               out: str | os.PathLike | None = None, modes: int | None = None, kinematics: str | None = None,
               workers: int | None = None,
               scheduler: str | None = None, progress: Progress = None,
               auto_dir: str | os.PathLike | None = None, **parameters: float) -> BoundaryMap:
    """The stability boundaries of `model` in the plane of V and one of its parameters
    (the crank length R1 by default).

    AUTO continues the folds, flips and tori of a few seed curves in (V, p) over its
    range; where the loci cross, turn or end between two curves, a curve is added there
    (`fill`), and each instability zone is followed between the loci that bound it.

    Parameters
    ----------
    over : (str, float, float), optional
        The parameter of the map and its range, e.g. ``("S3", 1, 10)``; default: R1.
    R1 : (float, float) or float
        Without `over`, the crank-length range of the map (default 0.01..0.25, paper
        Fig. 5); with it, the crank length, a fixed parameter.
    seeds : int
        Seed curves at the middles of that many equal parts of the range; or
    seed_at : sequence of float
        their values of the parameter (`seed_R1`, the same for an R1 map).
    sweep : float, optional
        Also a curve every `sweep` across the range, to cross-check the loci: its
        events on no seed locus are in ``missed`` (each seeds a locus of its own).
    workers, scheduler
        Curves in parallel: a local pool of `workers` processes (default: the cores),
        or a dask.distributed scheduler address.
    V_min, V_max, amp_max, out, modes, kinematics, progress, auto_dir
        As in `curve`.
    **parameters : float
        The model's fixed parameters (M, mu1, ...); the map's parameter takes a range,
        V the sweep.

    Notes
    -----
    The curves run in worker processes started from a fork server, which imports a
    script's main module in each worker: a script that calls this keeps its work under
    ``if __name__ == "__main__":``.
    """
    name = model_name(model, modes, kinematics)
    parameter, (lo, hi), fixed = map_request(name, over, R1, parameters)
    if seed_R1 is not None and (seed_at is not None or parameter != "R1"):
        raise ValueError(f"seed_R1 gives the seeds of a map over R1 (this one is over {parameter}): give seed_at")
    seed_list = map_seeds(parameter, lo, hi, seeds, seed_at if seed_R1 is None else seed_R1,
                          "seed_at" if seed_R1 is None else "seed_R1")
    grid = sweep_grid(lo, hi, sweep) if sweep is not None else None
    where, tmp = _in(out, "boundaries")
    try:
        result = compute_boundaries(name, fixed, seed_list, V_min, V_max, where, amp_max=amp_max, workers=workers,
                                    install=_install(auto_dir), progress=sink(progress), scheduler=scheduler,
                                    span=(lo, hi), sweep_values=grid, fill=fill, parameter=parameter)
    finally:
        if tmp is not None:
            tmp.cleanup()
    bands = map_bands(result.curves, result.loci, (lo, hi), (V_min, V_max), parameter)
    dirs = {float(case.p): case.out for case in result.cases}
    curves = [Curve(c, dirs.get(float(c.parameters[parameter]))) if tmp is None else Curve(replace(c, raw={}))
              for c in result.curves]
    return BoundaryMap(list(result.loci), list(result.points), bands, curves, tuple(result.seeds),
                       tuple(result.fills), list(result.missed), None if tmp is not None else where, result)


@rigs.with_rig()
def cascade(model: str, *, V_min: float = 0.1, V_max: float = 1.35, levels: int = 3,
            amp_max: float = DEFAULT_AMP_MAX, out: str | os.PathLike | None = None, modes: int | None = None,
            kinematics: str | None = None,
            progress: Progress = None, auto_dir: str | os.PathLike | None = None, workers: int | None = None,
            **parameters: float) -> CascadeMap:
    """The period-doubling cascade of `model`: the period-1 curve over V_min..V_max and,
    at every flip, the period-doubled branch, down to period 2^levels.

    Other parameters are as in `curve`.
    """
    from ..maps.cascade import compute_cascade

    where, tmp = _in(out, "cascade")
    try:
        result = compute_cascade(model_name(model, modes, kinematics), parameters, V_min, V_max, where,
                                 levels=levels,
                                 amp_max=amp_max, install=_install(auto_dir), progress=sink(progress),
                                 workers=workers)
    finally:
        if tmp is not None:
            tmp.cleanup()
    branches = result.branches if tmp is None else [replace(b, curve=replace(b.curve, raw={}), out=None)
                                                    for b in result.branches]
    return CascadeMap(branches, result.sequences, result.links, None if tmp is not None else where, result.dropped)


@rigs.with_rig("list")
def simulate(model: str, *, V, turns: int = 300, transient: int = 100, directions=("up", "down"),
             modes: int | None = None, kinematics: str | None = None, workers: int | None = None, curves=None,
             overlay: bool = True, out: str | os.PathLike | None = None,
             progress: Progress = None, auto_dir: str | os.PathLike | None = None, **parameters: float):
    """Time integration of the same generated equations over a sweep of crank speeds
    `V`, up and down (each speed from the last state of the one before): Poincare points
    once per crank turn after `transient` turns, and the largest Lyapunov exponent per
    turn (`simulation.compute_simulation`, which says where each direction starts).

    With `overlay`, the AUTO orbits to compare with come from the result directories
    `curves` (a `curve` or `cascade` out), or, without them, from a curve computed over
    the simulated speeds into ``out/curve``.  Returns a `simulation.Simulation`.

    Raises
    ------
    ValueError
        Before any AUTO run or integration (`simulation.sweep.check_simulation`), naming
        the argument and its valid range: `V`, `turns`, `transient`, `directions`,
        `workers`, `modes`, `kinematics`, `curves` (each must exist and hold results), a
        parameter (unknown, out of its range, or V given as a value).
    """
    from ..simulation import compute_simulation
    from ..simulation.sweep import check_simulation
    model = model_name(model, modes, kinematics)      # every check first, then AUTO and the integration
    speeds, directions, curve_dirs, install = check_simulation(model, parameters, V, turns, transient, directions,
                                                               workers, curves or [], overlay, auto_dir)
    (where, tmp), say = _in(out, "simulate"), sink(progress)
    try:
        where.mkdir(parents=True, exist_ok=True)
        if overlay and not curve_dirs:
            data = compute_curve(model, parameters, float(speeds[0]), float(speeds[-1]), where / "curve",
                                 install=install, progress=say)
            curve_dirs = [where / "curve"]
            for u in data.unresolved:
                say(f"warning: a {u.kind} between V = {u.V[0]:.6g} and {u.V[1]:.6g} was not located: {u.reason}")
        return compute_simulation(model, parameters, speeds, where, turns=turns, transient=transient,
                                  directions=directions, workers=workers, curve_dirs=curve_dirs,
                                  install=install, progress=say)
    finally:
        if tmp is not None:
            tmp.cleanup()
