"""Symbolic mechanism models: the parts a single-loop mechanism is built from (`parts`),
and one module per mechanism family, each exporting a function that returns a
`Mechanism`.  Pure SymPy; imports nothing else from the package but its parameters.

The names below load on first use (PEP 562), so that `mechanisms.user` (a user's file,
which the catalog reads on every call) is importable without SymPy and a warm call,
whose model is in the cache, never imports it.  Three families share their name with
their module (`slider_crank`, `four_bar`, `four_bar_2flex`): importing such a module
sets the package's attribute to the module, and the package's own class gives the
function there instead, as an eager ``from .four_bar import four_bar`` would.
"""

import sys
from importlib import import_module
from types import ModuleType

# name -> the submodule that defines it
_WHERE = {
    "Mechanism": "base", "Parameter": "base",
    "Crank": "parts", "FlexibleLink": "parts", "GroundPivot": "parts", "RigidLink": "parts", "Slider": "parts",
    "parameter": "parts", "single_loop": "parts",
    "slider_crank": "slider_crank", "four_bar": "four_bar", "four_bar_2flex": "four_bar_2flex",
}
# the families whose function has its module's name
_FAMILIES = ("slider_crank", "four_bar", "four_bar_2flex")

__all__ = ["Mechanism", "Parameter", "parts", "Crank", "FlexibleLink", "GroundPivot", "RigidLink", "Slider",
           "parameter", "single_loop", "slider_crank", "four_bar", "four_bar_2flex"]


def __getattr__(name: str):
    if name == "parts":
        return import_module(f"{__name__}.parts")
    if name in _WHERE:
        return getattr(import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))


class _Package(ModuleType):
    """This package: a family's name gives its function, also once its module is imported."""

    def __getattribute__(self, name: str):
        value = super().__getattribute__(name)
        if name in _FAMILIES and isinstance(value, ModuleType):
            return getattr(value, name)
        return value


sys.modules[__name__].__class__ = _Package
