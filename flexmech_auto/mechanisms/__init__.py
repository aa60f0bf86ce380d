"""Symbolic mechanism models: one module per mechanism family, each exporting a function
that returns a `Mechanism`.  Pure SymPy; imports nothing else from the package."""

from .base import Mechanism, Parameter
from .slider_crank import slider_crank
from .four_bar import four_bar

__all__ = ["Mechanism", "Parameter", "slider_crank", "four_bar"]
