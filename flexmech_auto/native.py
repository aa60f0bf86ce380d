"""A generated model's FUNC outside AUTO: a shared library called through ctypes.

For tests and benchmarks (FUNC against an independent evaluation, monodromy matrices,
brute-force time integration); AUTO itself never goes through here.
"""

from __future__ import annotations

import ctypes
import os
import shutil
from pathlib import Path
from typing import Sequence

import numpy as np

from .runner import AutoInstall
from .runner.build import build_key, publish, run_tool, scratch_beside

# getp() lives in AUTO's Fortran library; a FUNC loaded outside AUTO (tests, benchmarks)
# never calls PVLS, so a stub that returns NaN is enough to link.
_GETP_STUB = """#include <math.h>
double getp(const char *code, int ic, const double *u) { (void)code; (void)ic; (void)u; return NAN; }
"""


def build_shared_library(
    source: str | os.PathLike,
    cache_dir: str | os.PathLike,
    *,
    install: AutoInstall | None = None,
    extra_sources: Sequence[str | os.PathLike] = (),
    include_dirs: Sequence[str | os.PathLike] = (),
    cc: str = "cc",
) -> Path:
    """Compile a C user file into a shared library, to call its FUNC outside AUTO (ctypes).

    The header ``auto_f2c.h`` comes from `install` (or, without one, from /usr/include);
    ``getp`` is stubbed.  Cached like `build_executable`.
    """
    source = Path(source).resolve()
    sources = [source] + [Path(s).resolve() for s in extra_sources]
    includes = [Path(d).resolve() for d in include_dirs]
    if install is not None:
        includes.append(install.include_dir)
    cache = Path(cache_dir).resolve() / f"{source.stem}-so-{build_key(sources, includes, _GETP_STUB + cc)}"
    lib = cache / f"lib{source.stem}.so"
    if lib.is_file():
        return lib
    tmp = scratch_beside(cache)
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    stub = tmp / "getp_stub.c"
    stub.write_text(_GETP_STUB)
    cmd = [cc, "-O2", "-std=gnu99", "-shared", "-fPIC", *[f"-I{d}" for d in includes],
           *map(str, sources), str(stub), "-lm", "-o", str(tmp / lib.name)]
    run_tool(cmd, tmp, f"building a shared library of {source.name}")
    return publish(tmp, cache, lib)


class NativeFunc:
    """A model's FUNC called through ctypes: ``f = func(u, par)`` (AUTO's 0-based arrays).

    Parameters
    ----------
    library : path
        From `build_shared_library`.
    ndim, npar : int
        State and parameter array lengths.
    """

    def __init__(self, library: str | os.PathLike, ndim: int, npar: int):
        self._np = np
        self._lib = ctypes.CDLL(str(library))
        dbl = ctypes.POINTER(ctypes.c_double)
        # auto_f2c.h makes the hooks static and exports them through the struct `user`
        # (const user_function_list user = { func, stpnt, ... }); FUNC is its first field.
        # integer is int there.
        func_t = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_int, dbl, ctypes.c_void_p, dbl, ctypes.c_int, dbl, dbl, dbl)

        class UserFunctionList(ctypes.Structure):
            _fields_ = [("func", func_t)]

        self._func = UserFunctionList.in_dll(self._lib, "user").func
        self.ndim, self.npar = ndim, npar
        self._dbl = dbl

    def __call__(self, u, par):
        """f(u, par), shape (ndim,)."""
        return self._call(u, par, 0)[0]

    def jacobian(self, u, par):
        """(f, dfdu) with FUNC's own dfdu (IJAC=1), dfdu[i, j] = df_i/du_j, shape (ndim, ndim)."""
        return self._call(u, par, 1)

    def _call(self, u, par, ijac):
        np = self._np
        u = np.ascontiguousarray(u, dtype=float)
        par = np.ascontiguousarray(par, dtype=float)
        f = np.empty(self.ndim)
        dfdu = np.zeros(self.ndim * self.ndim)   # column-major, as AUTO passes it
        dfdp = np.zeros(self.ndim * self.npar)
        self._func(self.ndim, u.ctypes.data_as(self._dbl), None, par.ctypes.data_as(self._dbl), ijac,
                   f.ctypes.data_as(self._dbl), dfdu.ctypes.data_as(self._dbl), dfdp.ctypes.data_as(self._dbl))
        return f, dfdu.reshape(self.ndim, self.ndim).T
