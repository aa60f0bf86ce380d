"""Symbolic mechanism models: the parts a single-loop mechanism is built from (`parts`),
and one module per mechanism family, each exporting a function that returns a
`Mechanism`.  Pure SymPy; imports nothing else from the package but its parameters.

The names below load on first use (PEP 562): `mechanisms.user` (a user's file, which the
catalog reads on every call) is importable without SymPy, so that a warm call, whose
model is in the cache, never imports it.
"""

from importlib import import_module

# name -> the submodule that defines it
_WHERE = {
    "Mechanism": "base", "Parameter": "base",
    "Crank": "parts", "FlexibleLink": "parts", "GroundPivot": "parts", "RigidLink": "parts", "Slider": "parts",
    "parameter": "parts", "single_loop": "parts",
    "slider_crank": "slider_crank", "four_bar": "four_bar", "four_bar_2flex": "four_bar_2flex",
}

__all__ = ["Mechanism", "Parameter", "parts", "Crank", "FlexibleLink", "GroundPivot", "RigidLink", "Slider",
           "parameter", "single_loop", "slider_crank", "four_bar", "four_bar_2flex"]


def __getattr__(name: str):
    if name == "parts":
        return import_module(f"{__name__}.parts")
    if name in _WHERE:
        value = getattr(import_module(f"{__name__}.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
