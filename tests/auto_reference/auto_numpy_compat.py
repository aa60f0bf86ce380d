"""numpy 1.23's behaviour, where AUTO-07p v0.9.3's own parsers rely on it; for the reference only.

AUTO 0.9.3's python/auto/ modules (parseB, parseS, parseD, parseC and what they import)
were written against numpy < 1.24.  Two things they use are gone from later numpy:

* the alias ``numpy.bool`` (Points.importnumpy reads ``N.bool``): removed in numpy 1.24,
  back in numpy 2.0 as the name of ``numpy.bool_``.  Restored where missing (1.24-1.26).
  No other removed alias (np.int, np.float, np.complex, np.object, np.str, np.long,
  np.unicode, np.rank, ...) is used by those modules with numpy: ``N.rank`` and
  ``N.ArrayType`` appear only on their no-numpy path, where N is AUTOutil.
* an array compared with a list of another shape: parseS.readfloats tests
  ``if fdata == [] or len(fdata) != total`` on what ``numpy.fromstring`` returned.
  numpy 1.23 answered False (with a DeprecationWarning); numpy >= 1.25 raises
  "operands could not be broadcast together" (and numpy >= 2.2 refuses the truth value of
  the empty array that a one-element array gives).  The arrays AUTO's parsers get from
  ``Points.fromstring`` are therefore of a subclass whose ``==`` / ``!=`` with an empty
  list or tuple answer as numpy 1.23 did in a condition (not equal); everything else is
  numpy's own.

This module is loaded only by the reference harness of the tests (the subprocess that runs
AUTO's parsers, tests/fortfiles/test_against_auto_parsers.py) and by the helper venv
build/auto-ref-venv (a .pth file that `make ref-venv` writes), never by flexmech_auto.
It imports numpy only when AUTO's Points module is imported, and patches nothing else.
Standard library only (it is imported at the start of every interpreter of that venv).
"""
from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys

# what AUTO's modules use that a numpy may lack: name -> attribute of numpy to stand for it
ALIASES = {"bool": "bool_"}
TARGET = "auto.Points"   # the module of AUTO's that imports numpy (Points.importnumpy)
APPLIED: list[str] = []  # what this interpreter was given, for the record


def restore_aliases(np) -> list[str]:
    """Set the aliases of `ALIASES` that `np` lacks; returns those set."""
    restored = []
    for name, target in ALIASES.items():
        if name not in np.__dict__:
            setattr(np, name, getattr(np, target))
            restored.append(name)
            APPLIED.append(f"numpy.{name} = numpy.{target}")
    return restored


_LEGACY = None


def legacy_array_type(np):
    """ndarray subclass comparing unequal to an empty list or tuple, as numpy 1.23 did."""
    global _LEGACY
    if _LEGACY is None:
        class LegacyArray(np.ndarray):
            def __eq__(self, other):
                if isinstance(other, (list, tuple)) and len(other) == 0:
                    return False
                return np.ndarray.__eq__(self, other)

            def __ne__(self, other):
                if isinstance(other, (list, tuple)) and len(other) == 0:
                    return True
                return np.ndarray.__ne__(self, other)

            __hash__ = None

        _LEGACY = LegacyArray
    return _LEGACY


def patch_points(points) -> None:
    """Wrap AUTO's Points.importnumpy: aliases first, then a fromstring giving legacy arrays."""
    if getattr(points, "_numpy_compat", False):
        return
    original = points.importnumpy

    def importnumpy():
        import numpy as np

        restore_aliases(np)
        original()
        fromstring = points.fromstring
        if fromstring is not None and np.lib.NumpyVersion(np.__version__) >= "1.24.0":
            legacy = legacy_array_type(np)

            def legacy_fromstring(*args, **kwargs):
                return fromstring(*args, **kwargs).view(legacy)

            points.fromstring = legacy_fromstring
            APPLIED.append("Points.fromstring arrays unequal to [] and ()")

    points.importnumpy = importnumpy
    points._numpy_compat = True
    if points.numpyimported:      # imported numpy before the patch: redo it patched
        points.numpyimported = False
        importnumpy()


class _PointsFinder(importlib.abc.MetaPathFinder):
    """Patches auto.Points as it is imported (its loader runs the module, then the patch)."""

    def find_spec(self, name, path, target=None):
        if name != TARGET:
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        loader = spec.loader
        exec_module = loader.exec_module

        def exec_and_patch(module):
            exec_module(module)
            patch_points(module)

        loader.exec_module = exec_and_patch
        return spec


def install() -> None:
    """Patch AUTO's Points when it is imported (or now, if it already is).  Idempotent."""
    if TARGET in sys.modules:
        patch_points(sys.modules[TARGET])
    elif not any(isinstance(f, _PointsFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _PointsFinder())
