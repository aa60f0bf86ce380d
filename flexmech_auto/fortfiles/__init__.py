"""Readers for AUTO-07p's files: fort.7 / b.NAME (bifurcation diagram), fort.8 / s.NAME
(solutions), fort.9 / d.NAME (diagnostics), and constants files c.NAME (read and write).

Parsers only: text -> dataclasses holding numpy arrays (read-only).  Imports numpy and
the standard library, nothing else of the package.  Every malformed input raises
`ParseError` (a ValueError) naming the file and line, an empty file included: AUTO writes
no fort.8 or fort.9 for some runs and the runner then keeps empty s./d. files, which
``read_fort8(path, allow_empty=True)`` and ``read_fort9(path, allow_empty=True)`` accept.

The three output files of one run link through the labels: a point of a `Branch` with
``lab != 0`` has its full solution in ``solution_by_label(read_fort8(s), lab)`` and its
eigenvalues or Floquet multipliers in ``read_fort9(d).by_label(lab)``; every point, labelled
or not, is ``read_fort9(d).find(branch.number, pt)``.
"""

from .constants import Constants, parse_constants, read_constants
from .constants_keys import AUTO_DEFAULTS
from .constants_write import format_constants, write_constants
from .errors import ParseError
from .fort7 import Branch, parse_fort7, read_fort7
from .fort8 import parse_fort8, read_fort8
from .fort8_solution import Solution, SolutionHeader
from .fort9 import Diagnostics, PointDiagnostics, parse_fort9, read_fort9
from .labels import PointType, point_type, type_name
from .number_format import parse_number


def solution_by_label(solutions, label: int) -> Solution:
    """The solution labelled `label` in a list from `read_fort8` (labels are unique in a
    run; KeyError if absent or repeated)."""
    hits = [s for s in solutions if s.label == label]
    if len(hits) != 1:
        raise KeyError(f"{len(hits)} solutions labelled {label}")
    return hits[0]


__all__ = [
    "read_fort7", "read_fort8", "read_fort9", "read_constants", "write_constants",
    "parse_fort7", "parse_fort8", "parse_fort9", "parse_constants", "format_constants",
    "Branch", "Solution", "SolutionHeader", "Diagnostics", "PointDiagnostics", "Constants",
    "AUTO_DEFAULTS", "ParseError", "PointType", "point_type", "type_name", "parse_number",
    "solution_by_label",
]
