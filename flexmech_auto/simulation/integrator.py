"""The compiled turn integrator: the shared library of a model's FUNC with DOP853
(csrc/fm_integrate.c), built once and cached by content, and `TurnIntegrator`, its
``fm_sim_turns`` called through ctypes over whole crank turns.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

import numpy as np

from ..codegen.support import CSRC, csrc_sources
from ..continuation.model import cache_root
from ..native import build_shared_library
from ..runner import AutoInstall

INTEGRATOR_SOURCE = "fm_integrate.c"
# DOP853's tolerances.  Measured on the slider-crank (bench/README-simulate.md): the
# Poincare point after 300 turns is within 4e-12 of a run at rtol 1e-13, far below the
# 1e-6 the comparison with AUTO asks; 1e-11 costs 1.4x the time for 2e-12.
DEFAULT_RTOL = 1e-10
DEFAULT_ATOL = 1e-12
# fm_integrate.c's status codes.
STATUS_NAMES = {0: "ok", 1: "FUNC failed (the mechanism cannot assemble, or f is not finite)",
                2: "step size too small (the mechanism stops assembling)",
                3: "over 10000 steps in one turn (the motion runs into a configuration where the mechanism "
                   "stops assembling)", 4: "bad argument", 5: "out of memory"}


def integrator_library(model, install: AutoInstall | None = None, cache_dir: Path | None = None) -> Path:
    """The shared library of `model`'s FUNC with csrc/ and the turn integrator
    (csrc/fm_integrate.c), built once and cached by content."""
    install = install or AutoInstall.locate()
    cache = Path(cache_dir or cache_root()) / "so"
    return build_shared_library(model.source, cache, install=install,
                                extra_sources=csrc_sources(INTEGRATOR_SOURCE),
                                include_dirs=[CSRC])


class TurnIntegrator:
    """``fm_sim_turns`` of a model's shared library: DOP853 over whole crank turns.

    One instance may be used from several threads at once (each call gets its own
    arrays; the C code is re-entrant and ctypes releases the GIL during the call)."""

    def __init__(self, library: str | os.PathLike, layout, rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL):
        self._lib = ctypes.CDLL(str(library))
        dbl = ctypes.POINTER(ctypes.c_double)
        f = self._lib.fm_sim_turns
        f.restype = ctypes.c_int
        f.argtypes = [ctypes.c_int, ctypes.c_int, dbl, dbl, dbl, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                      dbl, dbl, dbl, ctypes.POINTER(ctypes.c_long)]
        self._f, self._dbl = f, dbl
        self.ndim, self.npar = layout.ndim, layout.npar
        self.n = layout.ndim - 2
        self.rtol, self.atol = float(rtol), float(atol)

    def turns(self, par: np.ndarray, y: np.ndarray, turns: int, *, tangent: np.ndarray | None = None,
              h: np.ndarray | None = None, record: bool = True, stats: np.ndarray | None = None):
        """Integrate `turns` turns from state `y` at u = 0 (y, `tangent` and the step size
        `h`, a 1-array, are updated in place).  Returns (status, points (turns, n) or None,
        ln growth of the tangent per turn or None)."""
        p = lambda a: None if a is None else a.ctypes.data_as(self._dbl)
        assert y.dtype == float and y.flags.c_contiguous and y.shape == (self.n,)
        h = np.zeros(1) if h is None else h
        points = np.empty((turns, self.n)) if record else None
        growth = np.empty(turns) if tangent is not None else None
        st = np.zeros(3, np.int64) if stats is None else stats
        status = self._f(self.ndim, self.npar, p(par), p(y), p(tangent), int(turns), self.rtol, self.atol, p(h),
                         p(points), p(growth), st.ctypes.data_as(ctypes.POINTER(ctypes.c_long)))
        return status, points, growth
