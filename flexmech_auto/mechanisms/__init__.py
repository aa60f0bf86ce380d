"""Symbolic mechanism models: the parts a single-loop mechanism is built from (`parts`),
and one module per mechanism family, each exporting a function that returns a
`Mechanism`.  Pure SymPy; imports nothing else from the package but its parameters."""

from .base import Mechanism, Parameter
from . import parts
from .parts import Crank, FlexibleLink, GroundPivot, RigidLink, Slider, parameter, single_loop
from .slider_crank import slider_crank
from .four_bar import four_bar
from .four_bar_2flex import four_bar_2flex

__all__ = ["Mechanism", "Parameter", "parts", "Crank", "FlexibleLink", "GroundPivot", "RigidLink", "Slider",
           "parameter", "single_loop", "slider_crank", "four_bar", "four_bar_2flex"]
