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

This module finds the blocks and groups them (a fast path over a file in AUTO's exact
layout, and a careful one that reports every problem with its line); AUTO's layout is in
``fort8_layout``, the decoding of blocks in ``fort8_decode`` and the data types
(`Solution`, `SolutionHeader`) in ``fort8_solution``.
"""

from __future__ import annotations

import os

import numpy as np
from numpy.lib.stride_tricks import as_strided

from .errors import ParseError, check_text
from .fort8_decode import NotCanonical, decode_gathered, decode_group, parse_record_lines
from .fort8_layout import (HEADER_COLUMNS, HEADER_WIDTHS, LAYOUT_COLUMNS, BlockLayout, block_layout,
                           has_direction, header_field_count, parse_header)
from .fort8_solution import Solution, SolutionHeader
from .number_format import FieldError, decode_int_fields

_FIRST_WINDOW = 4  # records looked at first when grouping (then 4x more each time)
_MIN_RUN = 16  # shorter runs of one layout are gathered with the others of that layout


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
    short: dict[BlockLayout, list[tuple[int, tuple]]] = {}  # layout -> (index in solutions, record)
    pos, line_no = 0, 1
    while pos < n:
        eol = -1
        for width in HEADER_WIDTHS:  # AUTO's header lines are 93 (or 72) characters
            if pos + width < n and origin[pos + width] == 0x0A:
                eol = pos + width
                break
        if eol < 0:
            raise _Fallback
        try:
            header = parse_header(origin[pos:eol].tobytes(), "", line_no)
        except ParseError:
            raise _Fallback from None
        layout = block_layout(header.NAR, header.NTPL, header.NFPR, header.NPAR, has_direction(header))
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
                                        for a, b in HEADER_COLUMNS[:header_field_count(hlen)]])
            except FieldError:
                raise _Fallback from None
            headers = list(map(SolutionHeader._make, ints.tolist()))
            if headers[0] != header:  # the header is not in AUTO's fixed columns
                raise _Fallback
        else:
            try:
                headers = [header] + [parse_header(heads[k, :-1].tobytes(), "", 0) for k in range(1, count)]
            except ParseError:
                raise _Fallback from None
        step = 1 + header.NROWPR
        group = [(h, layout, pos + k * size, hlen, True, line_no + k * step, pos + (k + 1) * size)
                 for k, h in enumerate(headers)]
        try:
            if count >= _MIN_RUN:
                solutions.extend(decode_group(origin, None, group, size, source))
            else:
                short.setdefault(layout, []).extend((len(solutions) + k, rec) for k, rec in enumerate(group))
                solutions.extend([None] * count)
        except (NotCanonical, ParseError):
            raise _Fallback from None
        pos += count * size
        line_no += count * step
    for layout, items in short.items():
        try:
            decoded = decode_gathered(origin, [rec for _, rec in items], layout, source)
        except (NotCanonical, ParseError):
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
        for cols in LAYOUT_COLUMNS:
            same &= np.all(block[:, cols] == heads[0, cols], axis=1)
        if not same.all():
            return count + int(np.argmin(same))
        count += len(block)
        window *= 4
    return count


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
        header = parse_header(data[pos:eol], source, line_no)
        direction = has_direction(header)
        layout = block_layout(header.NAR, header.NTPL, header.NFPR, header.NPAR, direction)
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
            solutions.append(parse_record_lines(data, group[0], source))
            continue
        try:
            solutions.extend(decode_group(origin, data, group, size, source))
        except NotCanonical:
            solutions.extend(parse_record_lines(data, rec, source) for rec in group)
    return solutions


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
