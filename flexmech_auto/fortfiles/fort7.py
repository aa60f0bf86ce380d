"""Parse AUTO fort.7 / b.NAME bifurcation-diagram files into `Branch` objects.

Pure text -> data; no file discovery, no plotting.  Format (AUTO-07p manual, chapter
"Output Files"; src/io.f90 STHD, HEADNG, WRLINE):

* Header lines start with ``   0``: first the constants of the run (STHD), then, before
  the first point of every branch, a blank ``   0`` line and the column names::

     0    PT  TY  LAB    PAR(2)             L2-NORM              U(1)     ...

  (``I4`` then ``'    PT  TY  LAB '``: 20 characters, then one ``A19`` name per column).
* One data line per continuation step, ``(I4,I6,I4,I5,n ES19.10E3)``: BR, PT, TY, LAB,
  then PAR(ICP(1)), the norm or the IPLT quantity, max U(i) (periodic) or U(i)
  (equilibria), then the other ICP parameters.
* BR is negative for periodic solutions (IPS=2, 12); PT is negative where the solution is
  stable; PT restarts at 1 after 9999; TY is a point-type code (`labels`); LAB is the
  label of the solution in fort.8 (0 for unlabelled points).

A new branch starts at a header block, where BR changes, or where PT is +-1 again
(not after 9999), as in AUTO's own python/auto/parseB.py.
"""

from __future__ import annotations

import os
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ParseError, check_text, line_number
from .labels import PointType, point_type, type_name
from .number_format import FIELD_WIDTH, FieldError, decode_fields, decode_int_fields, parse_number

FORT7_FIXED_COLUMNS = ("BR", "PT", "TY", "LAB")  # integer columns preceding the data columns
N_FIXED = len(FORT7_FIXED_COLUMNS)
FIXED_WIDTHS = (4, 6, 4, 5)  # their Fortran widths: I4, I6, I4, I5 (io.f90 WRLINE)
DATA_PREFIX = sum(FIXED_WIDTHS)  # 19 characters before the first real
HEADER_PREFIX = 20  # "   0    PT  TY  LAB " before the first A19 column name (io.f90 HEADNG)
PT_WRAP = 9999  # AUTO writes PT modulo 9999: ..., 9998, 9999, 1, 2, ... on one branch
_COLUMN_HEADER = re.compile(rb"^\s*0\s+PT\s+TY\s+LAB(\s|$)")


@dataclass(frozen=True, eq=False)
class Branch:
    """One continuation branch of a fort.7 file.

    Attributes
    ----------
    number : int
        AUTO's branch number BR as written: negative for periodic solutions.
    columns : tuple of str
        Names of the data columns as AUTO writes them (``PAR(1)``, ``L2-NORM``,
        ``MAX U(1)``, ``PERIOD``, or the names of ``parnames``/``unames``).
    pt : ndarray of int, shape (n_points,)
        Point numbers as written: negative where the solution is stable.
    ty : ndarray of int, shape (n_points,)
        AUTO type codes (see `labels`; 0 for a regular point).
    lab : ndarray of int, shape (n_points,)
        Labels (0 for unlabelled points); a labelled point's solution is in fort.8.
    data : ndarray of float, shape (n_points, n_columns)
        The data columns, in file order.
    header : tuple of str
        The ``0`` lines written before this branch (constants, column names).
    line : int
        1-based line number of the first data line in the file.
    source : str
        The file it was read from.
    """

    number: int
    columns: tuple[str, ...]
    pt: np.ndarray
    ty: np.ndarray
    lab: np.ndarray
    data: np.ndarray
    header: tuple[str, ...] = ()
    line: int = 0
    source: str = field(default="", repr=False)

    def __len__(self) -> int:
        return len(self.pt)

    def column(self, name: str) -> np.ndarray:
        """The data column with header `name` (as written, surrounding blanks ignored).

        Raises
        ------
        KeyError
            No such column, or more than one column has that name.
        """
        wanted = name.strip()
        hits = [i for i, c in enumerate(self.columns) if c == wanted]
        if len(hits) != 1:
            what = "no column" if not hits else f"{len(hits)} columns (positions {hits})"
            raise KeyError(f"branch {self.number} has {what} named {wanted!r}; columns: {list(self.columns)}")
        return self.data[:, hits[0]]

    @property
    def stable(self) -> np.ndarray:
        """True where PT < 0: AUTO's mark of a stable solution.

        AUTO determines stability for equilibria and periodic orbits (IPS = 1, -1, 2);
        for other problems every PT is positive and this says nothing.
        """
        return self.pt < 0

    @property
    def type_names(self) -> tuple[str, ...]:
        """AUTO's short name of each point's type ('' for regular points)."""
        return tuple(type_name(c) for c in self.ty.tolist())

    @property
    def point_types(self) -> tuple[PointType, ...]:
        """The basic type of each point (mod-10 rule)."""
        return tuple(point_type(c) for c in self.ty.tolist())

    @property
    def is_periodic(self) -> bool:
        """AUTO marks periodic-solution branches (IPS=2, 12) by a negative BR."""
        return self.number < 0

    @property
    def labels(self) -> np.ndarray:
        """The labels of the branch's labelled points, in order."""
        return self.lab[self.lab != 0]

    def index_of_label(self, label: int) -> int:
        """Row index of the point labelled `label`."""
        hits = np.flatnonzero(self.lab == label)
        if len(hits) != 1:
            raise KeyError(f"branch {self.number} has {len(hits)} points labelled {label}")
        return int(hits[0])


def read_fort7(path: str | os.PathLike) -> list[Branch]:
    """Read a fort.7 / b.NAME file.

    Returns
    -------
    list of Branch
        In file order.  A file holding only the constants echo (AUTO stopped before the
        first point) gives an empty list.

    Raises
    ------
    ParseError
        Naming the file and line: empty or binary file, truncated line, a row with a
        missing or extra column, a value that is not a number, column names that do not
        match the rows.
    """
    return parse_fort7(Path(path).read_bytes(), source=str(path))


def parse_fort7(data: bytes | str, source: str = "<fort.7>") -> list[Branch]:
    """`read_fort7` of in-memory contents."""
    if isinstance(data, str):
        data = data.encode()
    check_text(data, source)
    lines = data.split(b"\n")[:-1]  # the file ends with a newline (checked)
    offsets = np.zeros(len(lines) + 1, np.int64)
    np.cumsum([len(x) + 1 for x in lines], out=offsets[1:])
    origin = np.frombuffer(data, np.uint8)

    branches: list[Branch] = []
    header: list[int] = []  # line indices of the pending header block
    start = None  # first line index of the current run of data lines
    prev_br = prev_pt = None
    last_columns: tuple[str, ...] | None = None

    def close(end: int) -> None:
        nonlocal start, last_columns, header
        if start is None:
            return
        branch = _build_branch(lines, offsets, origin, data, header, start, end, last_columns, source)
        branches.append(branch)
        last_columns = branch.columns
        header = []
        start = None

    for i, line in enumerate(lines):
        words = line.split(None, 2)
        if not words:
            raise ParseError(source, i + 1, "blank line (AUTO writes none in a fort.7 file)")
        if words[0] == b"0":
            close(i)
            header.append(i)
            prev_br = prev_pt = None
            continue
        if len(words) < 2:
            raise ParseError(source, i + 1, f"a data line needs {', '.join(FORT7_FIXED_COLUMNS)} and data columns; "
                             f"found {line.decode(errors='replace')!r}")
        try:
            br, pt = int(words[0]), int(words[1])
        except ValueError:
            raise ParseError(source, i + 1, f"BR and PT must be integers, found {words[0]!r} {words[1]!r}") from None
        if start is not None and (br != prev_br or (abs(pt) == 1 and abs(prev_pt) != PT_WRAP)):
            close(i)
        if start is None:
            start = i
        prev_br, prev_pt = br, pt
    close(len(lines))
    if header and any(_COLUMN_HEADER.match(lines[i]) for i in header):
        raise ParseError(source, header[-1] + 1,
                         "column names without any data line after them: the file is truncated")
    return branches


def _build_branch(lines, offsets, origin, data, header, start, end, inherited, source) -> Branch:
    rows = lines[start:end]
    n = len(rows)
    lengths = [len(r) for r in rows]
    width = lengths[0]
    canonical = (all(length == width for length in lengths)
                 and width > DATA_PREFIX and (width - DATA_PREFIX) % FIELD_WIDTH == 0)
    if canonical:
        ncols = (width - DATA_PREFIX) // FIELD_WIDTH
        block = origin[offsets[start]:offsets[start] + n * (width + 1)].reshape(n, width + 1)
        try:
            ints = []
            pos = 0
            for w in FIXED_WIDTHS:
                ints.append(decode_int_fields(block[:, pos:pos + w], origin=origin))
                pos += w
            values = decode_fields(block[:, DATA_PREFIX:width].reshape(n, ncols, FIELD_WIDTH), origin=origin)
        except FieldError as err:
            raise ParseError(source, line_number(data, err.offset),
                             f"{err}: not a number where AUTO writes one") from None
        br, pt, ty, lab = ints
    else:
        br, pt, ty, lab, values, ncols = _parse_rows_generic(rows, start, source)
    if not np.all(br == br[0]):  # cannot happen with the splitting rule; guards the slicing
        raise ParseError(source, start + 1, "branch number changes inside a branch")

    header_lines = [lines[i] for i in header]
    names = None
    for i in reversed(header):
        if _COLUMN_HEADER.match(lines[i]):
            names = _column_names(lines[i], ncols, width if canonical else None, source, i + 1)
            break
    if names is None:
        names = inherited if inherited is not None and len(inherited) == ncols else \
            tuple(f"COLUMN({k + 1})" for k in range(ncols))
    for a in (pt, ty, lab, values):
        a.flags.writeable = False
    return Branch(number=int(br[0]), columns=names, pt=pt, ty=ty, lab=lab, data=values,
                  header=tuple(h.decode("utf-8").rstrip("\r") for h in header_lines),
                  line=start + 1, source=source)


def _parse_rows_generic(rows, start, source):
    """Rows that are not all in AUTO's fixed layout (e.g. CRLF line ends): split on blanks.

    Lines of one branch must still all have the same length: AUTO's format is fixed, so
    a shorter line was cut, and a number in it may have lost digits.
    """
    stripped = [r.rstrip() for r in rows]
    common = Counter(len(r) for r in stripped).most_common(1)[0][0]
    for k, r in enumerate(stripped):
        if len(r) != common:
            raise ParseError(source, start + k + 1,
                             f"line is {len(r)} characters long, the other lines of this branch {common}: "
                             "cut short or edited (AUTO writes fixed-width lines)")
    words = stripped[0].split()
    ncols = len(words) - N_FIXED
    if ncols < 1:
        raise ParseError(source, start + 1, f"a data line needs {N_FIXED} integers and at least one value, "
                         f"found {len(words)} fields")
    ints = np.empty((len(rows), N_FIXED), np.int64)
    values = np.empty((len(rows), ncols), np.float64)
    for k, r in enumerate(stripped):
        words = r.split()
        if len(words) != N_FIXED + ncols:
            raise ParseError(source, start + k + 1,
                             f"expected {N_FIXED} + {ncols} fields like the first line of the branch, "
                             f"found {len(words)}: a column is missing or extra")
        try:
            ints[k] = [int(w) for w in words[:N_FIXED]]
        except ValueError:
            raise ParseError(source, start + k + 1,
                             f"{'/'.join(FORT7_FIXED_COLUMNS)} must be integers, found {words[:N_FIXED]}") from None
        for j, w in enumerate(words[N_FIXED:]):
            try:
                values[k, j] = parse_number(w)
            except ValueError:
                raise ParseError(source, start + k + 1, f"cannot read {w.decode(errors='replace')!r} "
                                 "as a number") from None
    return ints[:, 0], ints[:, 1], ints[:, 2], ints[:, 3], values, ncols


def _column_names(line: bytes, ncols: int, width: int | None, source: str, line_no: int) -> tuple[str, ...]:
    """Column names from AUTO's header line (fixed-width A19 fields after 20 characters)."""
    text = line.decode("utf-8").rstrip("\r\n")
    names = [text[HEADER_PREFIX + k * FIELD_WIDTH: HEADER_PREFIX + (k + 1) * FIELD_WIDTH].strip()
             for k in range(ncols)]
    rest = text[HEADER_PREFIX + ncols * FIELD_WIDTH:].strip()
    if all(names) and not rest:
        return tuple(names)
    # not in AUTO's layout: names separated by two or more blanks
    after = re.split(r"\bLAB\b", text, maxsplit=1)[-1]
    loose = [w for w in re.split(r"\s{2,}", after.strip()) if w]
    if len(loose) == ncols:
        return tuple(loose)
    raise ParseError(source, line_no, f"the column names ({len(loose) if loose else 0} found: {loose}) do not "
                     f"match the {ncols} data columns of the lines below")
