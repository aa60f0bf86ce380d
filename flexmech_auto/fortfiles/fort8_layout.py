"""AUTO's fixed layout of a fort.8 solution block: the widths and counts of its lines,
where each section of a block lies (`block_layout`), and the header line
(`parse_header`, `has_direction`).

Formats as in src/bvp.f90 WRTBV8: the header ``(6I6,I8,I6,I8,7I5)``, values
``(4X,7ES19.10E3)``, free-parameter indices ``(20I5)``.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

from .errors import ParseError
from .fort8_solution import SolutionHeader
from .number_format import FIELD_WIDTH

VALUES_PER_LINE = 7  # (4X,7ES19.10E3)
VALUE_INDENT = 4  # the 4X
INDICES_PER_LINE = 20  # (20I5) for the free-parameter indices
INDEX_WIDTH = 5
HEADER_FIELDS_OLD = 12  # AUTO up to 2000: IBR ... NPAR
HEADER_FIELDS = 16  # AUTO-07p adds NPARI NDIM IPS IPRIV
HEADER_WIDTHS = (93, 72)  # characters of (6I6,I8,I6,I8,7I5) and of the old (...,3I5)
HEADER_COLUMNS = ((0, 6), (6, 12), (12, 18), (18, 24), (24, 30), (30, 36), (36, 44), (44, 50), (50, 58),
                   (58, 63), (63, 68), (68, 73), (73, 78), (78, 83), (83, 88), (88, 93))
# NFPR, and NTPL NAR NROWPR NTST NCOL NPAR: the header fields that fix a block's layout
LAYOUT_COLUMNS = (slice(24, 30), slice(36, 73))


class BlockLayout(NamedTuple):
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
def block_layout(nar: int, ntpl: int, nfpr: int, npar: int, direction: bool) -> BlockLayout:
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
    return BlockLayout(direction, n_lines, offset, tuple(sections))


def has_direction(h: SolutionHeader) -> bool:
    """AUTO's own test (io.f90 READSOL): direction information is present iff NTST > 0
    and NROWPR exceeds the line count of mesh and parameters alone."""
    small = ((h.NAR - 1) // VALUES_PER_LINE + 1) * h.NTPL + (h.NPAR + VALUES_PER_LINE - 1) // VALUES_PER_LINE
    return h.NTST > 0 and h.NROWPR > small


def parse_header(line: bytes, source: str, line_no: int) -> SolutionHeader:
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


def header_field_count(header_bytes: int) -> int:
    """How many integers a header line of `header_bytes` bytes (with its end of line)
    holds: 16 (AUTO-07p) or 12 (older AUTO)."""
    return HEADER_FIELDS if header_bytes == HEADER_WIDTHS[0] + 1 else HEADER_FIELDS_OLD
