"""The numeric ("old") format of AUTO's constants files: Fortran list-directed
records in a fixed order, read as AUTO's READOLDC reads them (src/io.f90).
"""

from __future__ import annotations

import re

from .constants_keys import KEY_TYPES, NUMERIC_COMMENTS, NUMERIC_RECORDS, as_index, normalise
from .errors import ParseError
from .number_format import parse_number

_LIST_TOKEN = re.compile(r"'(?:[^']|'')*'|\"(?:[^\"]|\"\")*\"|[^\s,]+")


class _Records:
    """Fortran list-directed input: each READ starts a new record (line), takes values
    separated by blanks or commas, continues on further records if needed, and skips the
    rest of its last record."""

    def __init__(self, lines: list[str], first_line: int, source: str):
        self.lines, self.first_line, self.source = lines, first_line, source
        self.i = 0
        self.left: list[tuple[str, int]] = []  # rest of the last record, for a continued READ

    def read(self, n: int, what: str, *, keep_rest: bool = False, continued: bool = False):
        got = self.left[:n] if continued else []
        self.left = self.left[n:] if continued else []
        while len(got) < n:
            if self.i >= len(self.lines):
                raise ParseError(self.source, self.first_line + len(self.lines) - 1,
                                 f"the numeric constants end early: {what} is missing")
            words = [(w, self.first_line + self.i) for w in _LIST_TOKEN.findall(self.lines[self.i])]
            self.i += 1
            need = n - len(got)
            got.extend(words[:need])
            self.left = words[need:]
        if not keep_rest:
            self.left = []
        return got


def _unquote(w: str) -> str:
    if len(w) >= 2 and w[0] in "'\"" and w[-1] == w[0]:
        return w[1:-1].replace(w[0] * 2, w[0])
    return w


def read_numeric_part(text: str, start: int, values: dict, source: str) -> None:
    """READOLDC: the numeric records from offset `start`."""
    lines = text[start:].split("\n")
    if lines[-1] == "":  # the end-of-line of the last line
        lines.pop()
    records = _Records(lines, text.count("\n", 0, start) + 1, source)

    def convert(key: str, w: str, line: int):
        try:
            kind = KEY_TYPES.get(key, "int")
            if kind == "int":
                return int(w)
            if kind == "real":
                return parse_number(w)
            return as_index(_unquote(w))  # IRS: a label number or a name like 'HB1'
        except ValueError:
            raise ParseError(source, line, f"bad value {w!r} for {key}") from None

    for record, comment in zip(NUMERIC_RECORDS, NUMERIC_COMMENTS):
        key = record[0]
        if key == "ICP":  # NICP, then ICP(1..NICP) continuing on the same record
            (w, line), = records.read(1, "NICP", keep_rest=True)
            nicp = convert("NICP", w, line)
            got = records.read(nicp, "ICP", continued=True) if nicp > 0 else []
            records.left = []
            values["ICP"] = tuple(as_index(_unquote(w)) for w, _ in got) if got else (1,)
            continue
        if key in ("THL", "THU", "UZR"):  # a count, then one record "index value" per entry
            (w, line), = records.read(1, f"the number of {key} entries")
            entries = []
            for _ in range(convert(f"N{key}", w, line)):
                (k, _), (v, vline) = records.read(2, f"a {key} entry")
                entries.append((as_index(_unquote(k)), convert("DS", v, vline)))
            try:
                values[key] = normalise(key, entries)
            except ValueError as err:
                raise ParseError(source, line, f"{key}: {err}") from None
            continue
        for k, (w, line) in zip(record, records.read(len(record), comment)):
            values[k] = convert(k, w, line)

    for k in range(records.i, len(lines)):
        rest = lines[k].strip()
        if rest and rest[0] not in "#!":
            raise ParseError(source, records.first_line + k,
                             "more constants after the numeric part: AUTO would read them as the "
                             "constants of a second run, which read_constants does not support")
