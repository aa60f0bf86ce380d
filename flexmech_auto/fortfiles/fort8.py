"""Parse AUTO fort.8 / s.NAME solution files into `Solution` objects.

Pure text -> data.  Format (src/bvp.f90 WRTBV8, src/ae.f90 WRTSP8; AUTO's own reader is
src/io.f90 FINDLB/READSOL): every labelled solution is

1. a header line ``(6I6,I8,I6,I8,7I5)``: IBR NTOT ITP LAB NFPR ISW NTPL NAR NROWPR NTST
   NCOL NPAR, then (AUTO-07p) NPARI NDIM IPS IPRIV (`SolutionHeader`);
2. NTPL mesh points, each ``t, U(1..NDIM)`` (NAR = NDIM + 1 values) written
   ``(4X,7ES19.10E3)``: seven values per line, each point on new lines;
3. only when NTST > 0 and NROWPR counts them ("direction information"): the free
   parameter indices ICP(1..NFPR) ``(20I5)``, their direction RLDOT(1..NFPR), and the
   direction U-dot of every mesh point (NDIM values each);
4. PAR(1..NPAR).

NROWPR, the number of lines after the header, is what AUTO uses to find the next
solution; every block is checked against it and against the counts above.

Reading is done in bulk: consecutive solutions with the same layout are viewed as one
strided array of bytes and their numbers decoded at once (`number_format.decode_fields`);
a solution whose bytes are not in AUTO's fixed layout (CRLF line ends, extra blanks) is
read line by line instead, with the same results.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.lib.stride_tricks import as_strided

from .errors import ParseError, check_text, line_number
from .labels import PointType, point_type, type_name
from .number_format import FIELD_WIDTH, FieldError, decode_fields, decode_int_fields, parse_number

VALUES_PER_LINE = 7  # (4X,7ES19.10E3)
VALUE_INDENT = 4  # the 4X
_FOUR_BLANKS = np.frombuffer(b"    ", "<u4")[0]
INDICES_PER_LINE = 20  # (20I5) for the free-parameter indices
INDEX_WIDTH = 5
HEADER_FIELDS_OLD = 12  # AUTO up to 2000: IBR ... NPAR
HEADER_FIELDS = 16  # AUTO-07p adds NPARI NDIM IPS IPRIV
_HEADER_WIDTHS = (93, 72)  # characters of (6I6,I8,I6,I8,7I5) and of the old (...,3I5)
_HEADER_COLUMNS = ((0, 6), (6, 12), (12, 18), (18, 24), (24, 30), (30, 36), (36, 44), (44, 50), (50, 58),
                   (58, 63), (63, 68), (68, 73), (73, 78), (78, 83), (83, 88), (88, 93))
# NFPR, and NTPL NAR NROWPR NTST NCOL NPAR: the header fields that fix a block's layout
_LAYOUT_COLUMNS = (slice(24, 30), slice(36, 73))
_FIRST_WINDOW = 4  # records looked at first when grouping (then 4x more each time)
_MIN_RUN = 16  # shorter runs of one layout are gathered with the others of that layout


class SolutionHeader(NamedTuple):
    """The identifying line of a solution in fort.8 (names as in src/bvp.f90 WRTBV8).

    IBR branch, NTOT point number, ITP type code, LAB label, NFPR number of free
    parameters, ISW, NTPL number of mesh points written, NAR values per mesh point
    (NDIM + 1), NROWPR lines that follow, NTST mesh intervals, NCOL collocation points,
    NPAR parameters written; AUTO-07p only (None in older files): NPARI internal
    parameters at the end of PAR, NDIM the user's dimension, IPS problem type, IPRIV.
    """

    IBR: int
    NTOT: int
    ITP: int
    LAB: int
    NFPR: int
    ISW: int
    NTPL: int
    NAR: int
    NROWPR: int
    NTST: int
    NCOL: int
    NPAR: int
    NPARI: int | None = None
    NDIM: int | None = None
    IPS: int | None = None
    IPRIV: int | None = None


@dataclass(frozen=True, eq=False)
class Solution:
    """One labelled solution of a fort.8 file.

    Attributes
    ----------
    header : SolutionHeader
    t : ndarray, shape (NTPL,)
        Mesh points in AUTO's scaled time, 0..1 (a single 0 for an equilibrium).
    u : ndarray, shape (NTPL, NDIM)
        The state at each mesh point (AUTO's U(1..NDIM), 0-based columns here).
    par : ndarray, shape (NPAR,)
        PAR(1..NPAR); ``par[i]`` is AUTO's PAR(i+1) (see `parameter`).
    free : tuple of int
        The free-parameter indices ICP (1-based, as in AUTO); () if the file has no
        direction information for this solution.
    rldot : ndarray, shape (NFPR,), or None
        Direction of the free parameters along the branch.
    udot : ndarray, shape (NTPL, NDIM), or None
        Direction of the state along the branch.
    line : int
        1-based line number of the header in the file.
    """

    header: SolutionHeader
    t: np.ndarray
    u: np.ndarray
    par: np.ndarray
    free: tuple[int, ...] = ()
    rldot: np.ndarray | None = None
    udot: np.ndarray | None = None
    line: int = 0
    source: str = field(default="", repr=False)

    @property
    def branch(self) -> int:
        """IBR (positive in fort.8, also for periodic branches)."""
        return self.header.IBR

    @property
    def point(self) -> int:
        """NTOT, the point number (fort.7's PT without its stability sign)."""
        return self.header.NTOT

    @property
    def ty(self) -> int:
        """ITP, the type code."""
        return self.header.ITP

    @property
    def label(self) -> int:
        return self.header.LAB

    @property
    def type_name(self) -> str:
        return type_name(self.header.ITP)

    @property
    def point_type(self) -> PointType:
        return point_type(self.header.ITP)

    @property
    def ndim(self) -> int:
        """Number of state components written (NAR - 1)."""
        return self.header.NAR - 1

    def parameter(self, index: int) -> float:
        """AUTO's PAR(index), 1-based as in the manual (PAR(11) is the period of a
        periodic solution)."""
        if not 1 <= index <= len(self.par):
            raise IndexError(f"PAR({index}) is not in this solution (NPAR = {len(self.par)})")
        return float(self.par[index - 1])


def read_fort8(path: str | os.PathLike, *, allow_empty: bool = False) -> list[Solution]:
    """Read a fort.8 / s.NAME file.

    Parameters
    ----------
    allow_empty : bool
        Return [] for an empty file (AUTO writes no solutions for some runs; the runner
        then keeps an empty s.NAME) instead of raising.

    Raises
    ------
    ParseError
        Naming the file and line: empty or binary file, truncated file or line, a header
        that is not AUTO's, a block whose size disagrees with its header, a value that is
        not a number.
    """
    return parse_fort8(_read_array(path), source=str(path), allow_empty=allow_empty)


class _Layout(NamedTuple):
    """Where everything of one solution block is, in AUTO's fixed layout.

    Sections are (name, offset of the section in the block, number of rows, bytes per
    row, lines: tuple of (offset in row, count, width, indent)).
    """

    direction: bool
    n_lines: int
    n_bytes: int
    sections: tuple


def _split(n: int, per_line: int) -> list[int]:
    return [per_line] * (n // per_line) + ([n % per_line] if n % per_line else [])


@lru_cache(maxsize=256)
def _layout(nar: int, ntpl: int, nfpr: int, npar: int, direction: bool) -> _Layout:
    sections = []
    offset = 0
    n_lines = 0

    def add(name: str, rows: int, counts: list[int], width: int, indent: int) -> None:
        nonlocal offset, n_lines
        lines, pos = [], 0
        for c in counts:
            lines.append((pos, c, width, indent))
            pos += indent + width * c + 1
        sections.append((name, offset, rows, pos, tuple(lines)))
        offset += rows * pos
        n_lines += rows * len(counts)

    add("ups", ntpl, _split(nar, VALUES_PER_LINE), FIELD_WIDTH, VALUE_INDENT)
    if direction:
        add("icp", 1, _split(nfpr, INDICES_PER_LINE), INDEX_WIDTH, 0)
        add("rldot", 1, _split(nfpr, VALUES_PER_LINE), FIELD_WIDTH, VALUE_INDENT)
        add("udot", ntpl, _split(nar - 1, VALUES_PER_LINE), FIELD_WIDTH, VALUE_INDENT)
    add("par", 1, _split(npar, VALUES_PER_LINE), FIELD_WIDTH, VALUE_INDENT)
    return _Layout(direction, n_lines, offset, tuple(sections))


def _has_direction(h: SolutionHeader) -> bool:
    """AUTO's own test (io.f90 READSOL): direction information is present iff NTST > 0
    and NROWPR exceeds the line count of mesh and parameters alone."""
    small = ((h.NAR - 1) // VALUES_PER_LINE + 1) * h.NTPL + (h.NPAR + VALUES_PER_LINE - 1) // VALUES_PER_LINE
    return h.NTST > 0 and h.NROWPR > small


def _parse_header(line: bytes, source: str, line_no: int) -> SolutionHeader:
    words = line.split()
    try:
        ints = [int(w) for w in words]
    except ValueError:
        ints = None
    if ints is None or len(ints) not in (HEADER_FIELDS_OLD, HEADER_FIELDS):
        raise ParseError(source, line_no,
                         f"expected a solution header of {HEADER_FIELDS} (or {HEADER_FIELDS_OLD}) integers "
                         f"IBR NTOT ITP LAB NFPR ISW NTPL NAR NROWPR NTST NCOL NPAR ..., found "
                         f"{line.decode('utf-8', 'replace').strip()[:80]!r}")
    h = SolutionHeader(*ints)
    if h.NTPL < 1 or h.NAR < 1 or h.NPAR < 0 or h.NFPR < 0 or h.NROWPR < 0:
        raise ParseError(source, line_no, f"impossible counts in solution header: {h}")
    return h


def parse_fort8(data: bytes | str | np.ndarray, source: str = "<fort.8>", *,
                allow_empty: bool = False) -> list[Solution]:
    """`read_fort8` of in-memory contents (bytes, str, or a uint8 array of the bytes)."""
    if isinstance(data, str):
        data = data.encode()
    origin = data if isinstance(data, np.ndarray) else np.frombuffer(data, np.uint8)
    try:
        return _parse_fast(origin, source)
    except _Fallback:
        pass
    data = origin.tobytes() if isinstance(data, np.ndarray) else data
    return _parse_careful(data, source, allow_empty)


def _read_array(path: str | os.PathLike) -> np.ndarray:
    """The file's bytes in a numpy array (one read, no intermediate bytes object)."""
    with open(path, "rb", buffering=0) as f:
        size = os.fstat(f.fileno()).st_size
        buf = np.empty(size, np.uint8)
        got = f.readinto(memoryview(buf)) if size else 0
        while got < size:  # short reads (pipes, network file systems)
            more = f.readinto(memoryview(buf)[got:])
            if not more:
                return buf[:got]
            got += more
    return buf


class _Fallback(Exception):
    """The fast path met something it does not handle; the careful path decides."""


def _parse_fast(origin: np.ndarray, source: str) -> list[Solution]:
    """Solutions of a file written exactly in AUTO's layout, decoded in bulk.

    Runs of consecutive solutions with one layout are decoded through strided views of
    the file's bytes; short runs (files that alternate layouts) are gathered per layout
    and decoded together.  Every byte is checked (header integers, indentation, line
    ends, number fields), but nothing is reported: any deviation raises _Fallback and
    `_parse_careful` reads the file again, line by line where needed, and raises the
    ParseError with its line.
    """
    n = origin.size
    if n == 0 or origin[-1] != 0x0A:
        raise _Fallback
    solutions: list = []
    short: dict[_Layout, list[tuple[int, tuple]]] = {}  # layout -> (index in solutions, record)
    pos, line_no = 0, 1
    while pos < n:
        eol = -1
        for width in _HEADER_WIDTHS:  # AUTO's header lines are 93 (or 72) characters
            if pos + width < n and origin[pos + width] == 0x0A:
                eol = pos + width
                break
        if eol < 0:
            raise _Fallback
        try:
            header = _parse_header(origin[pos:eol].tobytes(), "", line_no)
        except ParseError:
            raise _Fallback from None
        layout = _layout(header.NAR, header.NTPL, header.NFPR, header.NPAR, _has_direction(header))
        hlen = eol + 1 - pos
        size = hlen + layout.n_bytes
        if layout.n_lines != header.NROWPR or pos + size > n or origin[pos + size - 1] != 0x0A:
            raise _Fallback
        # The following records with the same layout-fixing header fields, one every
        # `size` bytes, form a group: their headers are read at once.
        heads = as_strided(origin[pos:], shape=((n - pos) // size, hlen), strides=(size, 1))
        count = _run_length(heads)
        if count >= _MIN_RUN:
            try:
                ints = np.column_stack([decode_int_fields(heads[:count, a:b])
                                        for a, b in _HEADER_COLUMNS[:_n_fields(hlen)]])
            except FieldError:
                raise _Fallback from None
            headers = list(map(SolutionHeader._make, ints.tolist()))
            if headers[0] != header:  # the header is not in AUTO's fixed columns
                raise _Fallback
        else:
            try:
                headers = [header] + [_parse_header(heads[k, :-1].tobytes(), "", 0) for k in range(1, count)]
            except ParseError:
                raise _Fallback from None
        step = 1 + header.NROWPR
        group = [(h, layout, pos + k * size, hlen, True, line_no + k * step, pos + (k + 1) * size)
                 for k, h in enumerate(headers)]
        try:
            if count >= _MIN_RUN:
                solutions.extend(_decode_group(origin, None, group, size, source))
            else:
                short.setdefault(layout, []).extend((len(solutions) + k, rec) for k, rec in enumerate(group))
                solutions.extend([None] * count)
        except (_NotCanonical, ParseError):
            raise _Fallback from None
        pos += count * size
        line_no += count * step
    for layout, items in short.items():
        try:
            decoded = _decode_gathered(origin, [rec for _, rec in items], layout, source)
        except (_NotCanonical, ParseError):
            raise _Fallback from None
        for (i, _), sol in zip(items, decoded):
            solutions[i] = sol
    return solutions


def _run_length(heads: np.ndarray) -> int:
    """How many of the candidate header lines `heads` (one per row, the first a real
    header) have the first one's layout fields and end where it ends.  Looked at in
    growing windows, so that short runs cost little."""
    count, total, window = 1, len(heads), _FIRST_WINDOW
    while count < total:
        block = heads[count:count + window]
        same = block[:, -1] == 0x0A
        for cols in _LAYOUT_COLUMNS:
            same &= np.all(block[:, cols] == heads[0, cols], axis=1)
        if not same.all():
            return count + int(np.argmin(same))
        count += len(block)
        window *= 4
    return count


def _n_fields(header_bytes: int) -> int:
    return HEADER_FIELDS if header_bytes == _HEADER_WIDTHS[0] + 1 else HEADER_FIELDS_OLD


def _groups(records):
    """Runs of consecutive canonical records with equal layout, at a constant stride."""
    i = 0
    while i < len(records):
        _, layout, pos, hlen, canonical, _, _ = records[i]
        if not canonical:
            yield records[i:i + 1], None
            i += 1
            continue
        size = hlen + layout.n_bytes
        j = i + 1
        while (j < len(records) and records[j][4] and records[j][1] == layout and records[j][3] == hlen
               and records[j][2] == pos + (j - i) * size):
            j += 1
        yield records[i:j], size
        i = j


def _parse_careful(data: bytes, source: str, allow_empty: bool) -> list[Solution]:
    """Every check with its ParseError; solutions not in AUTO's exact layout line by line."""
    check_text(data, source, allow_empty=allow_empty)
    if not data or data.isspace():
        return []
    origin = np.frombuffer(data, np.uint8)
    end_of_data = len(data)

    # 1. Walk the headers; each record is (header, layout, start, header length, canonical).
    records = []
    pos, line_no = 0, 1
    while pos < end_of_data:
        eol = data.find(b"\n", pos)
        header = _parse_header(data[pos:eol], source, line_no)
        direction = _has_direction(header)
        layout = _layout(header.NAR, header.NTPL, header.NFPR, header.NPAR, direction)
        if layout.n_lines != header.NROWPR:
            raise ParseError(source, line_no,
                             f"NROWPR = {header.NROWPR}, but a solution with NTPL = {header.NTPL}, "
                             f"NDIM = {header.NAR - 1}, NPAR = {header.NPAR}, NFPR = {header.NFPR}"
                             f"{' and direction information' if direction else ''} takes {layout.n_lines} lines")
        start = eol + 1
        end = start + layout.n_bytes
        # AUTO's fixed layout predicts the block's size; it is taken only if the block then
        # also holds exactly NROWPR lines (otherwise the lines are counted one by one)
        canonical = (end <= end_of_data and data[end - 1] == 0x0A
                     and data.count(b"\n", start, end) == header.NROWPR)
        if not canonical:
            end = _end_of_lines(data, start, header.NROWPR, source, line_no, header)
        records.append((header, layout, pos, start - pos, canonical, line_no, end))
        line_no += 1 + header.NROWPR
        pos = end

    # 2. Decode groups of consecutive canonical records with equal layout and header length.
    solutions: list[Solution] = []
    for group, size in _groups(records):
        if size is None:
            solutions.append(_parse_record_lines(data, group[0], source))
            continue
        try:
            solutions.extend(_decode_group(origin, data, group, size, source))
        except _NotCanonical:
            solutions.extend(_parse_record_lines(data, rec, source) for rec in group)
    return solutions


class _NotCanonical(Exception):
    """The bytes of a group are not exactly in AUTO's layout (blanks or line ends differ)."""


def _end_of_lines(data: bytes, start: int, n: int, source: str, line_no: int, header) -> int:
    """Offset after `n` lines from `start`; ParseError when the file ends first."""
    pos = start
    for k in range(n):
        eol = data.find(b"\n", pos)
        if eol < 0:
            raise ParseError(source, line_no + 1 + k,
                             f"the file ends inside solution LAB = {header.LAB} (IBR = {header.IBR}, "
                             f"NTOT = {header.NTOT}): {n - k} of its NROWPR = {n} lines are missing")
        pos = eol + 1
    return pos


def _decode_group(origin, data, group, size, source) -> list[Solution]:
    """Decode K records with identical layout, stored at a constant stride `size`."""
    _, layout, base, hlen, _, _, _ = group[0]
    K = len(group)
    block0 = base + hlen
    arrays = {}
    for name, s_off, rows, row_bytes, lines in layout.sections:
        ncol = sum(c for _, c, _, _ in lines)
        if name == "icp":
            out = np.empty((K, ncol), np.int64)
        else:
            out = np.empty((K, rows, ncol), np.float64)
        col = 0
        for l_off, count, width, indent in lines:
            at = block0 + s_off + l_off
            # indentation (4 blanks: one 32-bit word) and end-of-line of every line of this kind
            if indent:
                blanks = np.ndarray((K, rows), "<u4", buffer=origin, offset=at, strides=(size, row_bytes))
                if not np.all(blanks == _FOUR_BLANKS):
                    raise _NotCanonical
            eol = as_strided(origin[at + indent + width * count:], shape=(K, rows), strides=(size, row_bytes))
            if not np.all(eol == 0x0A):
                raise _NotCanonical
            fields = as_strided(origin[at + indent:], shape=(K, rows, count, width),
                                strides=(size, row_bytes, width, 1))
            try:
                if name == "icp":
                    out[:, col:col + count] = decode_int_fields(fields[:, 0], origin=origin)
                else:
                    decode_fields(fields, origin=origin, out=out[:, :, col:col + count])
            except FieldError as err:
                if data is None:  # fast path: the careful path reports it
                    raise _NotCanonical from None
                raise ParseError(source, line_number(data, err.offset),
                                 f"{err}: not a number where AUTO writes one") from None
            col += count
        out.flags.writeable = False
        arrays[name] = out

    # list(array) makes the per-solution views in one C loop
    t, u, par = list(arrays["ups"][:, :, 0]), list(arrays["ups"][:, :, 1:]), list(arrays["par"][:, 0])
    if layout.direction:
        free = [tuple(row) for row in arrays["icp"].tolist()]
        rldot, udot = list(arrays["rldot"][:, 0]), list(arrays["udot"])
        return [Solution(rec[0], *x, rec[5], source) for rec, *x in zip(group, t, u, par, free, rldot, udot)]
    return [Solution(rec[0], t_, u_, p_, (), None, None, rec[5], source) for rec, t_, u_, p_ in zip(group, t, u, par)]


def _decode_gathered(origin: np.ndarray, records: list, layout: _Layout, source: str) -> list[Solution]:
    """Decode records of one layout that are not one run (a file alternating layouts):
    their blocks, all of the same size, are copied one after the other into a new array
    and decoded there as one run."""
    n_bytes = layout.n_bytes
    packed = np.empty((len(records), n_bytes), np.uint8)
    for k, rec in enumerate(records):
        start = rec[2] + rec[3]
        packed[k] = origin[start:start + n_bytes]
    moved = [(rec[0], layout, k * n_bytes, 0) + rec[4:] for k, rec in enumerate(records)]
    return _decode_group(packed.reshape(-1), None, moved, n_bytes, source)


def _parse_record_lines(data: bytes, record, source: str) -> Solution:
    """One solution read line by line: AUTO's layout up to blanks and line ends.

    Every line must hold exactly the values AUTO puts there, and be at least as long as
    AUTO writes it (a shorter line was cut, and its last number may have lost digits).
    """
    header, layout, pos, hlen, _, line_no, end = record
    lines = data[pos + hlen:end].split(b"\n")[:-1]
    arrays = {}
    k = 0
    for name, _, rows, _, line_kinds in layout.sections:
        ncol = sum(c for _, c, _, _ in line_kinds)
        out = np.empty((rows, ncol), np.int64 if name == "icp" else np.float64)
        for r in range(rows):
            col = 0
            for _, count, width, indent in line_kinds:
                text = lines[k].rstrip()
                here = line_no + 1 + k
                words = text.split()
                if len(words) != count:
                    raise ParseError(source, here, f"expected {count} {'indices' if name == 'icp' else 'values'} "
                                     f"on this line of solution LAB = {header.LAB} ({_SECTION_NAMES[name]}), "
                                     f"found {len(words)}: a column is missing or extra")
                if len(text) < indent + width * count:
                    raise ParseError(source, here, f"line is {len(text)} characters long, AUTO writes "
                                     f"{indent + width * count}: cut short or edited")
                for c, w in enumerate(words):
                    try:
                        out[r, col + c] = int(w) if name == "icp" else parse_number(w)
                    except ValueError:
                        raise ParseError(source, here, f"cannot read {w.decode(errors='replace')!r} as "
                                         f"{'an integer' if name == 'icp' else 'a number'}") from None
                col += count
                k += 1
        out.flags.writeable = False
        arrays[name] = out
    ups = arrays["ups"]
    free: tuple[int, ...] = ()
    rldot = udot = None
    if layout.direction:
        free = tuple(arrays["icp"][0].tolist())
        rldot, udot = arrays["rldot"][0], arrays["udot"]
    return Solution(header=header, t=ups[:, 0], u=ups[:, 1:], par=arrays["par"][0], free=free,
                    rldot=rldot, udot=udot, line=line_no, source=source)


_SECTION_NAMES = {"ups": "mesh point t, U", "icp": "free-parameter indices", "rldot": "parameter direction",
                  "udot": "state direction", "par": "parameters"}
