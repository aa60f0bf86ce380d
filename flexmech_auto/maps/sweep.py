"""Resonance curves over a grid of values of one parameter (the crank length R1 by
default; any parameter of the model), in parallel, resumed where finished.

Each case is a frozen request (`CaseJob`: everything its worker needs, nothing read from
the environment) run by `compute_curve` in its own directory ``out/NAME_<value>/`` (NAME
the parameter: ``R1_0.04``, ``S3_3``), in a
local process pool or on a dask.distributed scheduler.  A finished case (its
events.json, written last, records the same request) is resumed, not rerun; a failed
case is reported with its parameters and AUTO's message, and the others go on.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

from ..analysis.resonance import ResonanceCurve
from ..catalog import catalog_entry
from ..continuation.curve import DEFAULT_AMP_MAX, DEFAULT_SEEDS, check_sweep_request, compute_curve
from ..continuation.model import cache_root, prepare_model
from ..continuation.store import case_request, is_finished, load_curve
from ..progress import Say, bar, quiet, to_stderr
from ..runner import AutoInstall


@dataclass(frozen=True)
class SweepCase:
    """One curve of a sweep: its value `p` of the swept parameter, directory, and what
    happened."""

    p: float
    out: Path
    status: str            # "computed", "resumed" or "failed"
    message: str = ""


@dataclass(frozen=True)
class CaseJob:
    """One case of a sweep as its worker gets it: the model, the parameter values, the
    speed range, the directory, the AUTO install and the model cache, all explicit."""

    name: str
    values: dict
    V_min: float
    V_max: float
    amp_max: float
    out: str
    auto_dir: str
    cache_dir: str
    n_seeds: int


def run_case(job: CaseJob) -> tuple[str, str]:
    """Compute one case (in a worker): ("computed", "") or ("failed", the error), the
    error also written to the case's ``failed.txt``."""
    try:
        compute_curve(job.name, job.values, job.V_min, job.V_max, job.out, amp_max=job.amp_max,
                      install=AutoInstall.locate(job.auto_dir), progress=None, n_seeds=job.n_seeds,
                      workers=1, cache_dir=Path(job.cache_dir))   # the sweep runs its curves in parallel instead
        return "computed", ""
    except Exception as err:  # reported per case; the sweep goes on
        Path(job.out).mkdir(parents=True, exist_ok=True)
        (Path(job.out) / "failed.txt").write_text(f"{type(err).__name__}: {err}\n")
        return "failed", f"{type(err).__name__}: {err}"


def _pool_context():
    """The sweep's worker processes start from a fork server that has imported this
    module once: a plain fork of this process (which runs threads: the seed homotopies,
    the re-runs, matplotlib's warm-up) may deadlock, and Python 3.12+ warns of it; a
    spawned worker would import numpy and the package anew for every pool."""
    import multiprocessing

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["flexmech_auto.maps.sweep"])
    return context


def default_parameter(name: str) -> str:
    """The parameter a sweep or map of model `name` runs over by default: the crank
    length, which every curve's homotopy carries from 0 (R1 for the paper's models)."""
    return catalog_entry(name).homotopy


def check_parameter(name: str, table, parameter: str) -> str:
    """`parameter` if it is one of the model's (in its `ParameterTable`) and not the
    crank speed; else a one-line ValueError naming it and the model's parameters."""
    entry = catalog_entry(name)
    if parameter == entry.continuation:
        raise ValueError(f"{parameter} is the crank speed every curve sweeps, not a parameter to map over; "
                         f"give one of {', '.join(table.names)}")
    if parameter not in table.names:
        raise ValueError(f"{name} has no parameter {parameter!r} to map over; its parameters are "
                         f"{', '.join(table.names)}")
    return parameter


def run_sweep(
    name: str,
    values: dict,
    at,
    V_min: float,
    V_max: float,
    out: str | os.PathLike,
    *,
    amp_max: float = DEFAULT_AMP_MAX,
    workers: int | None = None,
    install: AutoInstall | None = None,
    progress: Say | None = to_stderr,
    scheduler: str | None = None,
    n_seeds: int = DEFAULT_SEEDS,
    parameter: str | None = None,
) -> tuple[list[ResonanceCurve], list[SweepCase]]:
    """Resonance curves at every value in `at` of `parameter` (default: the crank length,
    `default_parameter`), each in ``out/<parameter>_<value>/``; `values` holds the
    other parameters.

    Cases run in parallel (a local process pool of `workers`, default the number of
    cores; or a dask.distributed scheduler at address `scheduler`).  The pool's workers
    start from a fork server (`_pool_context`), which imports a script's main module in
    each worker: a script that calls this must keep its work under
    ``if __name__ == "__main__":``, as with any multiprocessing outside plain fork.  A finished case
    (its events.json, written last, records the same request) is resumed, not rerun; a
    failed case is reported with its parameters and AUTO's message, the others go on.
    """
    say = progress or quiet
    entry = catalog_entry(name)
    parameter = parameter or default_parameter(name)
    check_sweep_request(entry.continuation, values, V_min, V_max)
    at = list(dict.fromkeys(float(r) for r in at))              # each value once, in order
    dirs = {r: f"{parameter}_{r:.10g}" for r in at}
    if len(set(dirs.values())) != len(dirs):
        raise ValueError(f"values of {parameter} too close to keep apart in directory names: {sorted(at)}")
    install = install or AutoInstall.locate()
    model = prepare_model(name, install)   # derive, render, build once, before the workers
    check_parameter(name, model.parameters, parameter)
    for r in at:                                                       # every case valid before any runs
        model.parameters.validate({**values, parameter: r})
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cases, todo = {}, []
    for r in at:
        case_values = {**values, parameter: r}
        params = model.parameters.validate(case_values)
        case_dir = out / dirs[r]
        request = case_request(params, V_min, V_max, amp_max, n_seeds, model.content_hash)  # as compute_curve writes it
        if is_finished(case_dir, request):
            cases[r] = SweepCase(r, case_dir, "resumed")
        else:
            todo.append((r, CaseJob(name, case_values, V_min, V_max, amp_max, str(case_dir), str(install.root),
                                    str(cache_root()), n_seeds)))
    n, done = len(at), len(cases)
    if done:
        say(f"[{name}] sweep: {done} of {n} cases already finished in {out}, resumed")
    workers = workers or os.cpu_count() or 1
    start = time.perf_counter()

    def report(r, status, message):
        nonlocal done
        done += 1
        cases[r] = SweepCase(r, out / dirs[r], status, message)
        say(f"[{name}] {bar(done, n)} {done}/{n}  {parameter} = {r:g}: {status}"
            + (f" ({message})" if message else "") + f"  {time.perf_counter() - start:.1f} s")

    if todo and scheduler:
        from dask.distributed import Client  # optional extra: pip install flexmech-auto[dask]

        with Client(scheduler) as client:
            futures = {client.submit(run_case, job, pure=False): r for r, job in todo}
            for future, r in futures.items():
                report(r, *future.result())
    elif todo and (workers == 1 or len(todo) == 1):
        for r, job in todo:
            report(r, *run_case(job))
    elif todo:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context()) as pool:
            futures = {pool.submit(run_case, job): r for r, job in todo}
            for future in as_completed(futures):
                report(futures[future], *future.result())
    ordered = [cases[r] for r in at]
    curves = [load_curve(c.out) for c in ordered if c.status != "failed"]
    for c in ordered:
        if c.status == "failed":
            say(f"[{name}] FAILED {parameter} = {c.p:g}: {c.message}")
    return curves, ordered
