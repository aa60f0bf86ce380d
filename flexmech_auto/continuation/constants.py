"""AUTO-07p constants (``c.NAME`` files, keyword format) for generated models.

`AutoConstants` keeps AUTO's own spelling of every constant (NDIM, IPS, ICP, NTST ...,
AUTO-07p manual, chapter "Description of AUTO-Constants"); `render_constants` gives the
text AUTO reads as fort.2, `write_constants` the one writer of a run's ``c.in.NAME`` file
(atomically).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ..atomic import write_text_atomic
from ..codegen.layout import ModelLayout

# Defaults for periodic-orbit continuation of the driven mechanisms, tuned on the
# slider-crank resonance curves (very sharp folds; period doublings stepped over by
# coarse steps): tight tolerances, a mesh of 40 intervals with 4 collocation points.
PERIODIC_DEFAULTS = dict(
    IPS=2, ILP=1, ISP=2, ISW=1, IPLT=0, NBC=0, NINT=0,
    NTST=40, NCOL=4, IAD=3, MXBF=0, IID=2, ITMX=8, ITNW=7, NWTN=3,
    JAC=-1,   # FUNC gives dfdu analytically (generated); AUTO differences in the parameters
   
    EPSL=1e-8, EPSU=1e-8, EPSS=1e-6,
)


@dataclass(frozen=True)
class AutoConstants:
    """One AUTO run's constants; field names are AUTO's.

    ICP, THL, UZR and UZSTOP use parameter *names* (AUTO-07p accepts names declared in
    ``parnames``); `comment` lines are written at the top of the file.
    """

    NDIM: int
    ICP: tuple[str, ...]
    unames: dict[int, str]
    parnames: dict[int, str]
    NPAR: int
    IRS: int | str = 0
    NMX: int = 1000
    NPR: int = 1000
    DS: float = 0.01
    DSMIN: float = 1e-5
    DSMAX: float = 0.02
    IADS: int = 1
    THL: dict[str, float] = field(default_factory=lambda: {"PERIOD": 0.0})
    UZR: dict[str, tuple[float, ...]] = field(default_factory=dict)
    UZSTOP: dict[str, tuple[float, ...]] = field(default_factory=dict)
    PAR: dict[str, float] = field(default_factory=dict)   # start values overriding STPNT's
    settings: dict[str, float | int] = field(default_factory=lambda: dict(PERIODIC_DEFAULTS))
    comment: tuple[str, ...] = ()

    def with_(self, **changes) -> "AutoConstants":
        """A copy with some constants changed (AUTO names as keywords; others go to settings)."""
        own = {k: v for k, v in changes.items() if k in self.__dataclass_fields__}
        extra = {k: v for k, v in changes.items() if k not in self.__dataclass_fields__}
        if extra:
            own["settings"] = {**self.settings, **extra}
        return replace(self, **own)


def periodic_constants(layout: ModelLayout, continuation: str, comment: tuple[str, ...] = ()) -> AutoConstants:
    """Constants for continuing periodic orbits in `continuation`, printing every output."""
    icp = (continuation, "PERIOD") + tuple(o.name for o in layout.outputs)
    return AutoConstants(
        NDIM=layout.ndim, ICP=icp, unames=layout.unames, parnames=layout.parnames,
        NPAR=layout.npar, comment=comment,
    )


def _value(v) -> str:
    if isinstance(v, str):
        return repr(v)
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_value(k)}: {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {v!r} as an AUTO constant")


def render_constants(c: AutoConstants) -> str:
    """The keyword-format text of a constants file (AUTO reads it as fort.2)."""
    lines = [f"# {line}" if line else "#" for line in c.comment]
    lines.append(f"unames = {_value(c.unames)}")
    lines.append(f"parnames = {_value(c.parnames)}")
    lines.append(f"NDIM = {c.NDIM}, NPAR = {c.NPAR}, IRS = {_value(c.IRS)}")
    lines.append(f"ICP = {_value(list(c.ICP))}")
    s = c.settings
    order = ("IPS", "ILP", "ISP", "ISW", "IPLT", "NBC", "NINT", "NTST", "NCOL", "IAD", "MXBF",
             "IID", "ITMX", "ITNW", "NWTN", "JAC", "EPSL", "EPSU", "EPSS")
    known = [k for k in order if k in s] + sorted(k for k in s if k not in order)
    for start in range(0, len(known), 6):
        lines.append(", ".join(f"{k} = {_value(s[k])}" for k in known[start:start + 6]))
    lines.append(f"NMX = {c.NMX}, NPR = {c.NPR}")
    lines.append(f"DS = {_value(c.DS)}, DSMIN = {_value(c.DSMIN)}, DSMAX = {_value(c.DSMAX)}, IADS = {c.IADS}")
    lines.append(f"THL = {_value(c.THL)}, THU = {{}}")
    if c.UZR:
        lines.append(f"UZR = {_value({k: list(v) for k, v in c.UZR.items()})}")
    if c.PAR:
        lines.append(f"PAR = {_value(dict(c.PAR))}")
    if c.UZSTOP:
        lines.append(f"UZSTOP = {_value({k: list(v) for k, v in c.UZSTOP.items()})}")
    return "\n".join(lines) + "\n"


# Steps and step sizes of the two stages of a resonance curve.  DSMAX bounds the step in
# AUTO's pseudo-arclength; 0.01 resolves the sharp folds of the slider-crank curves, and
# every stability change without an event is re-located with smaller steps (pipeline.py).
HOMOTOPY_STEPS = dict(NMX=400, NPR=1000, DS=0.01, DSMIN=1e-5, DSMAX=0.02)
SWEEP_STEPS = dict(NMX=3000, NPR=5, DS=0.01, DSMIN=1e-5, DSMAX=0.01)


def homotopy_constants(layout: ModelLayout, parameter: str, target: float) -> AutoConstants:
    """Stage 1: continue the exact trivial orbit of STPNT in `parameter` up to `target`."""
    c = periodic_constants(
        layout, parameter,
        comment=(f"Stage 1: homotopy from STPNT's exact orbit in {parameter} up to {parameter} = {target!r};",
                 "the run stops there (UZSTOP), leaving the labelled orbit for stage 2."),
    )
    return c.with_(IRS=0, UZSTOP={parameter: (target,)}, **HOMOTOPY_STEPS)


def sweep_constants(layout: ModelLayout, parameter: str, lower: float, upper: float,
                    amp_max: float, irs: int | str) -> AutoConstants:
    """Stage 2: the resonance curve, continued in `parameter` from the orbit labelled `irs`
    until `parameter` leaves [lower, upper] or the amplitude passes `amp_max`."""
    c = periodic_constants(
        layout, parameter,
        comment=(f"Stage 2: resonance curve in {parameter} from label {irs}, until {parameter} leaves",
                 f"[{lower!r}, {upper!r}] or {layout.amplitude_name} passes {amp_max!r} (UZSTOP);",
                 "NPR labels an orbit every NPR steps so that events can be re-located from nearby."),
    )
    return c.with_(IRS=irs, UZSTOP={parameter: (lower, upper), layout.amplitude_name: (amp_max,)}, **SWEEP_STEPS)


LOCUS_STEPS = dict(NMX=1500, NPR=100000, DS=0.005, DSMIN=1e-5, DSMAX=0.01)
# AUTO keeps a torus bifurcation's angle in PAR(12) (reserved: codegen.layout) and frees it
# on a torus locus (periodic.f90, INITPS: ICP = [p1, p2, PERIOD, 12] on a restart).
TORUS_ANGLE = 12


def locus_constants(layout: ModelLayout, located_in: str, second: str, irs: int | str,
                    bounds: dict[str, tuple[float, float]], amp_max: float, ds: float,
                    torus: bool = False) -> AutoConstants:
    """Two-parameter continuation (ISW=2) of the fold, period doubling or (`torus`) torus
    bifurcation labelled `irs`, located in `located_in`, freeing `second` too (AUTO manual,
    "Folds and period-doublings": ICP = [located_in, second, PERIOD]; a torus also frees
    its angle, PAR(12)); stops where a parameter leaves its `bounds` or the amplitude
    passes `amp_max`.  The first run from an LP/PD/TR label only generates starting data
    (ISW=-2 internally); a second run from its end computes the locus."""
    c = periodic_constants(
        layout, located_in,
        comment=(f"Locus of the bifurcation labelled {irs} in ({located_in}, {second}) (ISW=2).",),
    )
    stops = {k: tuple(v) for k, v in bounds.items()}
    stops[layout.amplitude_name] = (amp_max,)
    free = (located_in, second, "PERIOD") + ((TORUS_ANGLE,) if torus else ())
    return c.with_(ICP=free + (layout.amplitude_name,), IRS=irs, ISW=2, ILP=0, ISP=0,
                   UZSTOP=stops, **{**LOCUS_STEPS, "DS": ds})


def write_constants(constants: AutoConstants, path: Path) -> Path:
    """`constants` rendered into `path`, atomically; returns `path` (for `run_auto`).
    The argument order of `fortfiles.write_constants`, which writes parsed constants."""
    write_text_atomic(path, render_constants(constants))
    return path
