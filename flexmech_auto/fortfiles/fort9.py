"""Parse AUTO fort.9 / d.NAME diagnostics files: eigenvalues, Floquet multipliers,
stable counts and AUTO's messages per continuation point.

Pure text -> data.  fort.9 is AUTO's log (manual, chapter "Output Files"; the amount is
set by IID).  For every point it holds, in this order: the Newton iterations
(``BR PT IT PAR L2-NORM``), the test functions, the eigenvalues (equilibria,
src/equilibrium.f90 PRINTEIG) or Floquet multipliers (periodic orbits, src/periodic.f90
FNSPBV) with the number of stable ones, notes (``NOTE:...``, ``==> Location of special
point``), and a summary of the point in the style of the screen output::

      BR    PT  TY  LAB    PAR(2)        L2-NORM         U(1)          U(2)
       1   -31  UZ    2   1.40000E+01   0.00000E+00   0.00000E+00   0.00000E+00

The summary line closes the point: its BR/PT (signed as in fort.7), TY and LAB link it
to fort.7 and fort.8.  When a special point is located, several sets of eigenvalues
are printed for the same point (one per location step); the point keeps the last set,
the one of the accepted solution.  Numbers here have six significant digits (ES14.5).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from .errors import ParseError, check_text
from .number_format import parse_number

_NUM = r"(\S+)"
_BAR = re.compile(r"^\s*(={20,}|-{40,})\s*$")
_SUMMARY_HEADER = re.compile(r"^\s*BR\s+PT\s+TY\s+LAB\b")
_NEWTON_HEADER = re.compile(r"^\s*BR\s+PT\s+IT\b")
_EIGEN_HEADER = re.compile(r"^\s*(\d+)\s+(\d+)\s+Eigenvalues\s*:\s*Stable:\s*(-?\d+)")
_EIGENVALUE = re.compile(rf"^\s*(\d+)\s+(\d+)\s+Eigenvalue\s*(\d+)\s*:\s*{_NUM}\s+{_NUM}\s*$")
_MULT_HEADER = re.compile(r"^\s*(\d+)\s+(\d+)\s+Multipliers\s*:\s*Stable:\s*(-?\d+)")
_MULTIPLIER = re.compile(rf"^\s*(\d+)\s+(\d+)\s+Multiplier\s*(\d+)\s+{_NUM}\s+{_NUM}(\s+Abs\. Val\..*)?$")
_TEST_FUNCTION = re.compile(r"^\s*(\d+)\s+(\d+)\s+(\S.*?\bFunction)\s*:?\s+(\S+)\s*$")
_NEWTON_ROW = re.compile(r"^\s*(-?\d+)\s+(-?\d+)\s+(\d+)\s+(\S+)")
_STEP_INFO = re.compile(r"^\s*\d+\s+\d+\s+(Iterations|Next Step)\s*:")
_SPECTRUM_WORD = re.compile(r"^\s*\d+\s+\d+\s+(Eigenvalue|Multiplier)")  # lines that must match one above
_SUMMARY_PREFIX, _SUMMARY_WIDTH = 20, 14  # "  BR    PT  TY  LAB " then A14 names / ES14.5 values
# Fixed columns of the summary line: (I4,I6,1X,A3,I5,n ES14.5) (src/io.f90 WRLINE, F69)
_BR, _PT, _TY, _LAB, _VALUES = slice(0, 4), slice(4, 10), slice(11, 14), slice(14, 19), 19


@dataclass(frozen=True, eq=False)
class PointDiagnostics:
    """What fort.9 says about one continuation point.

    Attributes
    ----------
    branch, point : int
        BR and PT without sign (as AUTO prints them on the eigenvalue lines);
        ``(branch, point)`` is ``(abs(BR), abs(PT))`` of the point's fort.7 row.
    br, pt : int
        BR and PT of the summary line, signed as in fort.7 (PT < 0: stable).
    ty_name : str
        AUTO's short type name ('' for a regular point).
    label : int
        LAB (0 for unlabelled points).
    eigenvalues : ndarray of complex, shape (NDIM,) or (0,)
        Eigenvalues of the Jacobian (equilibria).
    multipliers : ndarray of complex, shape (NDIM,) or (0,)
        Floquet multipliers (periodic orbits).
    n_stable : int or None
        AUTO's count of stable eigenvalues (negative real part) or of multipliers inside
        the unit circle, from the ``Stable:`` line.
    iterations : int or None
        Newton iterations of the last correction of this point.
    test_functions : dict
        Last value of each test function printed (``Fold Function`` ...).
    messages : tuple of str
        AUTO's notes for this point (``NOTE:...``, ``==> Location of special point``...).
    values : tuple of float
        The numbers of the summary line (as on the screen, six digits).
    line : int
        1-based line number of the summary line.
    """

    branch: int
    point: int
    br: int
    pt: int
    ty_name: str
    label: int
    eigenvalues: np.ndarray
    multipliers: np.ndarray
    n_stable: int | None
    iterations: int | None
    test_functions: dict
    messages: tuple[str, ...]
    values: tuple[float, ...]
    line: int

    @property
    def stable(self) -> bool:
        return self.pt < 0

    @property
    def spectrum(self) -> np.ndarray:
        """The multipliers of a periodic orbit, else the eigenvalues."""
        return self.multipliers if self.multipliers.size else self.eigenvalues


@dataclass(frozen=True, eq=False)
class Diagnostics(Sequence):
    """All points of a fort.9 file, in file order (a sequence of `PointDiagnostics`).

    Attributes
    ----------
    points : tuple of PointDiagnostics
    trailing : tuple of str
        Messages after the last point (e.g. ``Total Time``).
    source : str
    """

    points: tuple[PointDiagnostics, ...]
    trailing: tuple[str, ...] = ()
    source: str = field(default="", repr=False)

    def __len__(self) -> int:
        return len(self.points)

    def __getitem__(self, i):
        return self.points[i]

    def __iter__(self) -> Iterator[PointDiagnostics]:
        return iter(self.points)

    def by_label(self, label: int) -> PointDiagnostics:
        """The point labelled `label` (labels are unique within a run)."""
        hits = [p for p in self.points if p.label == label]
        if len(hits) != 1:
            raise KeyError(f"{self.source}: {len(hits)} points labelled {label}")
        return hits[0]

    def find(self, branch: int, point: int) -> PointDiagnostics:
        """The point with ``abs(BR) == abs(branch)`` and ``abs(PT) == abs(point)``."""
        hits = [p for p in self.points if p.branch == abs(branch) and p.point == abs(point)]
        if len(hits) != 1:
            raise KeyError(f"{self.source}: {len(hits)} points with BR {abs(branch)}, PT {abs(point)}")
        return hits[0]


def read_fort9(path: str | os.PathLike, *, allow_empty: bool = False) -> Diagnostics:
    """Read a fort.9 / d.NAME file.

    Parameters
    ----------
    allow_empty : bool
        Return no points for an empty file (IID=0 runs, or a run that wrote nothing).

    Raises
    ------
    ParseError
        Naming the file and line: empty or binary file, truncated line, an eigenvalue
        or multiplier or summary line whose numbers cannot be read, a summary header
        without its line.
    """
    return parse_fort9(Path(path).read_bytes(), source=str(path), allow_empty=allow_empty)


class _Pending:
    """What has been seen of the point whose summary line has not come yet."""

    def __init__(self):
        self.eig: list[complex] = []
        self.mult: list[complex] = []
        self.eig_stable: int | None = None
        self.mult_stable: int | None = None
        self.mult_headed = False  # the current multiplier set has had its "Stable:" line
        self.iterations: int | None = None
        self.tests: dict[str, float] = {}
        self.messages: list[str] = []


def parse_fort9(data: bytes | str, source: str = "<fort.9>", *, allow_empty: bool = False) -> Diagnostics:
    """`read_fort9` of in-memory contents."""
    if isinstance(data, str):
        data = data.encode()
    check_text(data, source, allow_empty=allow_empty)
    lines = data.decode("utf-8").split("\n")[:-1] if data else []
    points: list[PointDiagnostics] = []
    state = _Pending()
    expect_summary: int | None | bool = False  # after a summary header: its number of columns

    def number(text: str, line_no: int) -> float:
        try:
            return parse_number(text)
        except ValueError:
            raise ParseError(source, line_no, f"cannot read {text!r} as a number") from None

    for i, raw in enumerate(lines):
        line = raw.rstrip("\r")
        n = i + 1
        if expect_summary is not False:
            points.append(_summary(line, state, source, n, number, expect_summary))
            expect_summary = False
            state = _Pending()
            continue
        if not line.strip() or _BAR.match(line) or _STEP_INFO.match(line):
            continue
        if _SUMMARY_HEADER.match(line):
            # the number of columns, when the header is in AUTO's fixed layout
            width = len(line) - _SUMMARY_PREFIX
            expect_summary = width // _SUMMARY_WIDTH if width > 0 and width % _SUMMARY_WIDTH == 0 else None
            continue
        if _NEWTON_HEADER.match(line):
            continue
        m = _EIGEN_HEADER.match(line)
        if m:
            state.eig, state.eig_stable = [], int(m.group(3))
            continue
        m = _EIGENVALUE.match(line)
        if m:
            if int(m.group(3)) == 1 and state.eig:  # a new set without its header
                state.eig, state.eig_stable = [], None
            _check_index(int(m.group(3)), state.eig, "eigenvalue", source, n)
            state.eig.append(complex(number(m.group(4), n), number(m.group(5), n)))
            continue
        m = _MULT_HEADER.match(line)
        if m:
            if state.mult and not state.mult_headed:
                # "Multiplier inaccurate": AUTO prints the multipliers first, then the count
                state.mult_stable, state.mult_headed = int(m.group(3)), True
            else:
                state.mult, state.mult_stable, state.mult_headed = [], int(m.group(3)), True
            continue
        m = _MULTIPLIER.match(line)
        if m:
            if int(m.group(3)) == 1 and state.mult:  # a new set without its own "Stable:" line yet
                state.mult, state.mult_stable, state.mult_headed = [], None, False
            _check_index(int(m.group(3)), state.mult, "multiplier", source, n)
            state.mult.append(complex(number(m.group(4), n), number(m.group(5), n)))
            continue
        if _SPECTRUM_WORD.match(line) and "NOTE" not in line:
            raise ParseError(source, n, f"an eigenvalue or multiplier line that is cut or garbled: {line.strip()!r}")
        m = _TEST_FUNCTION.match(line)
        if m:
            state.tests[" ".join(m.group(3).split())] = number(m.group(4), n)
            continue
        m = _NEWTON_ROW.match(line)
        if m and _all_numbers(line):
            state.iterations = int(m.group(3))
            continue
        if _all_numbers(line):  # matrices and vectors printed for IID >= 3
            continue
        state.messages.append(line.strip())
    if expect_summary is not False:
        raise ParseError(source, len(lines), "a point summary header without its line: the file is truncated")
    trailing = tuple(state.messages)
    return Diagnostics(points=tuple(points), trailing=trailing, source=source)


def _all_numbers(line: str) -> bool:
    try:
        for w in line.split():
            parse_number(w)
    except ValueError:
        return False
    return True


def _check_index(index: int, so_far: list, what: str, source: str, n: int) -> None:
    if index != len(so_far) + 1:
        raise ParseError(source, n, f"{what} {index} follows {what} {len(so_far)}: a line is missing or repeated")


def _summary(line: str, state: _Pending, source: str, n: int, number, ncols: int | None) -> PointDiagnostics:
    try:
        br, pt, lab = int(line[_BR]), int(line[_PT]), int(line[_LAB])
    except ValueError:
        raise ParseError(source, n, "expected the point summary (BR PT TY LAB and values) after its header, "
                         f"found {line.strip()[:80]!r}") from None
    values = tuple(number(w, n) for w in line[_VALUES:].split())
    if not values:
        raise ParseError(source, n, "the point summary line has no values: cut short")
    if ncols is not None and (len(values) != ncols or len(line.rstrip()) != _VALUES + _SUMMARY_WIDTH * ncols):
        raise ParseError(source, n, f"the point summary has {len(values)} values in {len(line.rstrip())} "
                         f"characters; its header announces {ncols} columns: cut short or a column missing")
    stable = state.mult_stable if state.mult else state.eig_stable
    return PointDiagnostics(
        branch=abs(br), point=abs(pt), br=br, pt=pt, ty_name=line[_TY].strip(), label=lab,
        eigenvalues=np.array(state.eig, complex), multipliers=np.array(state.mult, complex),
        n_stable=stable, iterations=state.iterations, test_functions=dict(state.tests),
        messages=tuple(state.messages), values=values, line=n)
