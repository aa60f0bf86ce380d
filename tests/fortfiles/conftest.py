"""Fixtures for the parser tests: eleven of AUTO's own demos, run once per session with
the project's runner, stage by stage as the demos' .auto scripts do.

Each stage is written as the .auto script line it stands for.  A stage starts from
the constants file of the demo (``c='ab.2'``) or from the constants of an earlier stage
(``run(r1("UZ1"), NMX=20)``), changes some constants, and restarts from a labelled
solution of an earlier stage (IRS = that label, fort.3 = that stage's s-file).
Executables are cached under build/ (keyed by source hash), so only the first session
compiles.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from flexmech_auto.fortfiles import Constants, read_constants, read_fort8, write_constants
from flexmech_auto.runner import AutoError, AutoInstall, AutoNotFoundError, build_executable, run_auto

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
EXE_CACHE = ROOT / "build" / "test-cache" / "demo-executables"


@dataclass(frozen=True)
class Stage:
    """One AUTO run of a demo.

    base: a constants file of the demo (``c.ab.2``) or the name of an earlier stage;
    restart: (stage, type name, n) = the n-th solution of that type in the stage's
    s-file (n = -1: the last solution of any type), or None for IRS = 0.
    """

    name: str
    base: str
    restart: tuple | None = None
    changes: dict = field(default_factory=dict)
    script: str = ""


# The demos and their stages, after build/auto-07p/demos/<demo>/<demo>.auto.
DEMO_STAGES: dict[str, tuple[Stage, ...]] = {
    "ab": (  # equilibria (UZ), Hopf and folds in a second parameter, periodic orbits
        Stage("ab1", "c.ab.1", script="start=run(e='ab',c='ab.1')"),
        Stage("ab2", "c.ab.2", ("ab1", "UZ", 1), script="run(solution,c='ab.2')"),
        Stage("ab3", "c.ab.3", ("ab2", "HB", 1), script="run(ab('HB'),c='ab.3')"),
    ),
    "frc": (  # forced oscillator as an autonomous periodic problem, then a second parameter
        Stage("frc1", "c.frc", script="r1 = run(e=pgm,c=pgm)"),
        Stage("frc2", "frc1", ("frc1", "UZ", 1), dict(ICP=[5, 11], NMX=20, DS=-0.5, DSMAX=5.0),
              script="r2 = run(r1('UZ1'),ICP=[5,11],NMX=20,DS=-0.5,DSMAX=5.0)"),
    ),
    "pp2": (  # named parameters and states, branch points with automatic switching, Hopf
        Stage("pp2", "c.pp2", script="pp2 = run('pp2')"),
        Stage("ps", "pp2", ("pp2", "HB", 1),
              dict(ICP=["quota", "PERIOD"], IPS=2, NPR=2, UZSTOP={"quota": [0.0, 1.0], "PERIOD": 36.0}),
              script="run(pp2('HB1'), ICP=['quota','PERIOD'], IPS=2, NPR=2, UZSTOP=...)"),
    ),
    "lor": (  # periodic orbits from a data file, period doubling and branch switching at PD
        Stage("lor1", "c.lor.1", script="lor=run('lor',c='lor.1')"),
        Stage("lor2", "c.lor.2", ("lor1", "PD", 1), script="run(lor('PD1'),c='lor.2')"),
    ),
    "exp": (  # boundary-value problem (IPS=4) with a fold; restart with a new mesh
        Stage("exp1", "c.exp", script="r1=run(e='exp',c='exp')"),
        Stage("exp2", "exp1", ("exp1", "", -1), dict(NTST=20), script="r2=run(r1,NTST=20)"),
    ),
    "tor": (  # Hopf -> periodic orbits -> branch switching at a periodic BP: torus points
        Stage("tor1", "c.tor", script="r1 = run(e=pgm,c=pgm)"),
        Stage("tor2", "tor1", ("tor1", "HB", 1), dict(IPS=2, ICP=[1, 11]),
              script="r2 = run(r1('HB1'),IPS=2,ICP=[1,11])"),
        Stage("tor3", "tor2", ("tor2", "BP", 1), dict(ISW=-1, NMX=90),
              script="r3 = run(r2('BP1'),ISW=-1,NMX=90)"),
        # torus curve in two parameters: extended system (10 values per mesh point, two
        # lines each in fort.8) and two-parameter type codes (80 + type) in fort.7
        Stage("tor4", "tor3", ("tor3", "TR", 1),
              dict(ICP=[1, 2, 11], ISW=2, ILP=0, ISP=0, NPR=25, NMX=30, DS=0.05, DSMAX=0.1),
              script="r4 = run(r3('TR1'),ICP=[1,2,11],ISW=2,ILP=0,ISP=0,NPR=25,NMX=100,DS=0.05,DSMAX=0.1)"),
        Stage("tor5", "tor4", ("tor4", "", -1), dict(ITNW=7), script="r5 = run(r4,ITNW=7)"),
    ),
    "pd1": (  # parabolic PDE: time integration (IPS=16) and stationary states (IPS=17)
        Stage("pd11", "c.pd1", script="r1 = run(e=pgm,c=pgm)"),
        Stage("pd12", "pd11", ("pd11", "", -1),
              dict(IPS=17, ICP=[1], NTST=20, NMX=100, RL1=50, NPR=25, DS=0.1, DSMAX=0.5),
              script="r2 = run(r1,IPS=17,ICP=[1],NTST=20,NMX=100,RL1=50,NPR=25,DS=0.1,DSMAX=0.5)"),
    ),
    "cir": (  # HomCont (IPS=9): homoclinic orbits, many free parameters, HomCont constants
        Stage("cir1", "c.cir.1", script="r1=run('cir',c='cir.1',sv='1')"),
        Stage("cir2", "c.cir.2", ("cir1", "UZ", 2), script="r2=run(r1('UZ2'),c='cir.2',sv='2')"),
    ),
    "enz": (  # equilibria with folds and branch points, automatic branch switching
        Stage("enz", "c.enz", script="run('enz')"),
    ),
    "lin": (  # BVP with an integral condition; switching at a BVP branch point
        Stage("lin1", "c.lin", script="r1 = run(e=pgm,c=pgm)"),
        Stage("lin2", "lin1", ("lin1", "BP", 1), dict(NTST=6, ISW=-1, DSMAX=0.5, A1=5.0),
              script="r2 = run(r1('BP1'),NTST=6,ISW=-1,DSMAX=0.5,A1=5.0)"),
    ),
    "bvp": (  # BVP branch points, both directions from one of them, UZ points
        Stage("bvp1", "c.bvp", script="bvp=run(e='bvp',c='bvp')"),
        Stage("bvp2", "bvp1", ("bvp1", "BP", 1),
              dict(ISW=-1, DSMAX=10, UZR={2: [-6.0, -3.0, 3.0, 6.0]}, UZSTOP={1: [0.0, 5.5], 2: [-9.0, 9.0]}),
              script="run(load(bp,ISW=-1,DSMAX=10,UZR=...,UZSTOP=...))"),
        Stage("bvp3", "bvp2", ("bvp1", "BP", 1), dict(DS=-0.2), script="run(solution,DS='-')"),
    ),
}

STAGE_NAMES = [s.name for stages in DEMO_STAGES.values() for s in stages]


@dataclass(frozen=True)
class DemoRun:
    demo: str
    stage: Stage
    constants: Constants
    b: Path
    s: Path
    d: Path
    c: Path


def _restart_label(s_file: Path, type_name: str, n: int) -> int:
    solutions = read_fort8(s_file)
    if n == -1:
        return solutions[-1].label
    hits = [s.label for s in solutions if s.type_name == type_name]
    if len(hits) < n:
        raise AssertionError(f"{s_file} has {len(hits)} solutions of type {type_name}, need {n}")
    return hits[n - 1]


def run_demo(install: AutoInstall, demo: str, workdir: Path, cache: Path) -> list[DemoRun]:
    """Build one demo and run its stages in `workdir`."""
    src_dir = install.root / "demos" / demo
    source = next(p for ext in (".f90", ".f", ".c") for p in [src_dir / f"{demo}{ext}"] if p.is_file())
    exe = build_executable(source, install, cache)
    extra = sorted(src_dir.glob("*.dat"))
    done: dict[str, DemoRun] = {}
    for stage in DEMO_STAGES[demo]:
        base = done[stage.base].constants if stage.base in done else read_constants(src_dir / stage.base)
        changes = dict(stage.changes)
        restart = None
        if stage.restart is not None:
            from_stage, ty, n = stage.restart
            restart = done[from_stage].s
            changes["IRS"] = _restart_label(restart, ty, n)
        else:
            changes.setdefault("IRS", 0)
        constants = base.replace(**changes)
        c_path = write_constants(constants, workdir / f"c.{stage.name}.in")
        result = run_auto(exe, c_path, workdir, stage.name, restart=restart, extra_files=extra, timeout=120)
        done[stage.name] = DemoRun(demo, stage, constants, result.b, result.s, result.d, c_path)
    return list(done.values())


@pytest.fixture(scope="session")
def auto_install_for_demos() -> AutoInstall:
    try:
        return AutoInstall.locate()
    except AutoNotFoundError as err:
        pytest.skip(f"AUTO-07p not available (run `make auto`): {err}")


@pytest.fixture(scope="session")
def demo_runs(auto_install_for_demos, tmp_path_factory) -> dict[str, DemoRun]:
    """All stages of all demos in `DEMO_STAGES`, keyed by stage name."""
    install = auto_install_for_demos
    cache = EXE_CACHE if os.access(EXE_CACHE.parent.parent, os.W_OK) else tmp_path_factory.mktemp("exe")
    cache.mkdir(parents=True, exist_ok=True)
    root = tmp_path_factory.mktemp("demos")

    def one(demo: str) -> list[DemoRun]:
        workdir = root / demo
        workdir.mkdir()
        return run_demo(install, demo, workdir, cache)

    try:
        with ThreadPoolExecutor(max_workers=2) as pool:
            runs = [r for rs in pool.map(one, DEMO_STAGES) for r in rs]
    except AutoError as err:
        pytest.fail(f"an AUTO demo run failed: {err}")
    return {r.stage.name: r for r in runs}
