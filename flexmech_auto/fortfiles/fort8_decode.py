"""Decoding fort.8 solution blocks whose layout is known (`fort8_layout`): in bulk,
many blocks of one layout at once through strided views of the file's bytes
(`decode_group`, `decode_gathered`), or one block line by line (`parse_record_lines`).

A record is ``(header, layout, start, header length, canonical, line number, end)``, as
the readers of ``fort8`` collect them.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import as_strided

from .errors import ParseError, line_number
from .fort8_layout import BlockLayout
from .fort8_solution import Solution
from .number_format import FieldError, decode_fields, decode_int_fields, parse_number

_FOUR_BLANKS = np.frombuffer(b"    ", "<u4")[0]


class NotCanonical(Exception):
    """The bytes of a group are not exactly in AUTO's layout (blanks or line ends differ)."""


def decode_group(origin, data, group, size, source) -> list[Solution]:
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
                    raise NotCanonical
            eol = as_strided(origin[at + indent + width * count:], shape=(K, rows), strides=(size, row_bytes))
            if not np.all(eol == 0x0A):
                raise NotCanonical
            fields = as_strided(origin[at + indent:], shape=(K, rows, count, width),
                                strides=(size, row_bytes, width, 1))
            try:
                if name == "icp":
                    out[:, col:col + count] = decode_int_fields(fields[:, 0], origin=origin)
                else:
                    decode_fields(fields, origin=origin, out=out[:, :, col:col + count])
            except FieldError as err:
                if data is None:  # fast path: the careful path reports it
                    raise NotCanonical from None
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


def decode_gathered(origin: np.ndarray, records: list, layout: BlockLayout, source: str) -> list[Solution]:
    """Decode records of one layout that are not one run (a file alternating layouts):
    their blocks, all of the same size, are copied one after the other into a new array
    and decoded there as one run."""
    n_bytes = layout.n_bytes
    packed = np.empty((len(records), n_bytes), np.uint8)
    for k, rec in enumerate(records):
        start = rec[2] + rec[3]
        packed[k] = origin[start:start + n_bytes]
    moved = [(rec[0], layout, k * n_bytes, 0) + rec[4:] for k, rec in enumerate(records)]
    return decode_group(packed.reshape(-1), None, moved, n_bytes, source)


def parse_record_lines(data: bytes, record, source: str) -> Solution:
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
