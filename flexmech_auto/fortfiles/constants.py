"""Read and write AUTO-07p constants files (c.NAME, fort.2), in both of AUTO's formats.

Pure text <-> data; `write_constants` is the only function here that touches disk for
writing.  The formats are those of AUTO's own reader (src/io.f90 READC, SCANVALUE,
READOLDC; manual section "The AUTO-Constants File"):

* keyword format (AUTO-07p): ``KEY = value`` pairs separated by commas or blanks, any
  number per line; ``#`` or ``!`` starts a comment; lists ``[...]`` and dicts
  ``{index: value}`` may continue over lines; strings in ``'...'`` or ``"..."``
  (or bare words); indices of parameters may be numbers or names from ``parnames``.
* numeric ("old") format: a fixed sequence of Fortran list-directed records::

      NDIM IPS IRS ILP / NICP ICP(1..NICP) / NTST NCOL IAD ISP ISW IPLT NBC NINT /
      NMX RL0 RL1 A0 A1 / NPR MXBF IID ITMX ITNW NWTN JAC / EPSL EPSU EPSS /
      DS DSMIN DSMAX IADS / NTHL, then NTHL lines "I THL(I)" / NTHU ... / NUZR ...

  with anything after the values of a record ignored (AUTO's files put the names
  there).  Keyword lines may come first (for what the numeric part cannot say:
  ``unames``, ``parnames``, ``UZSTOP`` ...); the numeric part starts at the first line
  that begins with a digit.

Values are kept in AUTO's spelling and normalised (`KEY_TYPES`): integers, floats,
``IRS`` int or label string, ``ICP`` a tuple, ``THL``/``THU``/``U``/``PAR`` dicts of
floats, ``UZR``/``UZSTOP`` dicts of tuples of floats, ``unames``/``parnames`` dicts of
strings, ``SP``/``STOP`` tuples of strings.  A file gives only the keys it sets; AUTO
uses `AUTO_DEFAULTS` for the others.
"""

from __future__ import annotations

import operator
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

from .errors import ParseError, check_text
from .number_format import parse_number

INT_KEYS = ("NDIM", "IPS", "ILP", "NTST", "NCOL", "IAD", "IADS", "ISP", "ISW", "IPLT", "NBC", "NINT",
            "NMX", "NPR", "MXBF", "IID", "ITMX", "ITNW", "NWTN", "JAC", "NPAR", "IBR", "LAB", "IIS",
            # HomCont (src/homcont.f90 INSTRHO)
            "NUNSTAB", "NSTAB", "IEQUIB", "ITWIST", "ISTART")
REAL_KEYS = ("DS", "DSMIN", "DSMAX", "RL0", "RL1", "A0", "A1", "EPSL", "EPSU", "EPSS")
INDEXED_KEYS = ("THL", "THU", "U", "PAR")  # {index or name: value}
MULTI_INDEXED_KEYS = ("UZR", "UZSTOP")  # {index or name: value or [values]}
NAME_KEYS = ("unames", "parnames")  # {index: 'name'}
STRING_KEYS = ("e", "s", "dat", "sv", "TY")
STRING_LIST_KEYS = ("SP", "STOP")
INT_LIST_KEYS = ("IREV", "IFIXED", "IPSI")
KEY_TYPES = {**{k: "int" for k in INT_KEYS}, **{k: "real" for k in REAL_KEYS},
             "IRS": "label", "ICP": "parameters",
             **{k: "indexed" for k in INDEXED_KEYS}, **{k: "multi" for k in MULTI_INDEXED_KEYS},
             **{k: "names" for k in NAME_KEYS}, **{k: "string" for k in STRING_KEYS},
             **{k: "strings" for k in STRING_LIST_KEYS}, **{k: "ints" for k in INT_LIST_KEYS}}

# AUTO's values for constants a file does not set (src/main.f90 INIT; NPAR = NPARX).
# THL has no fixed default: {11: 0} for periodic problems (IPS 2, 12), else none
# (main.f90 INIT1); see `default_thl`.
_HUGE = 1.7976931348623157e308 * 0.99995  # main.f90: -HUGE(1d0)*0.99995 "avoid rounding up"
AUTO_DEFAULTS: dict[str, Any] = {
    "NDIM": 2, "IPS": 1, "IRS": 0, "ILP": 1, "ICP": (1,), "NTST": 20, "NCOL": 4, "IAD": 3,
    "ISP": 2, "ISW": 1, "IPLT": 0, "NBC": 0, "NINT": 0, "NMX": 0, "RL0": -_HUGE, "RL1": _HUGE,
    "A0": -_HUGE, "A1": _HUGE, "NPR": 0, "MXBF": 10, "IID": 2, "ITMX": 9, "ITNW": 5, "NWTN": 3,
    "JAC": 0, "EPSL": 1e-7, "EPSU": 1e-7, "EPSS": 1e-5, "DS": 0.01, "DSMIN": 0.005, "DSMAX": 0.1,
    "IADS": 1, "THU": {}, "UZR": {}, "NPAR": 36, "IIS": 3, "IBR": 0, "LAB": 0,
}

# The numeric format: records of (key, ...) in AUTO's order (io.f90 READOLDC).
NUMERIC_RECORDS = (("NDIM", "IPS", "IRS", "ILP"),
                   ("ICP",),
                   ("NTST", "NCOL", "IAD", "ISP", "ISW", "IPLT", "NBC", "NINT"),
                   ("NMX", "RL0", "RL1", "A0", "A1"),
                   ("NPR", "MXBF", "IID", "ITMX", "ITNW", "NWTN", "JAC"),
                   ("EPSL", "EPSU", "EPSS"),
                   ("DS", "DSMIN", "DSMAX", "IADS"),
                   ("THL",), ("THU",), ("UZR",))
NUMERIC_KEYS = frozenset(k for rec in NUMERIC_RECORDS for k in rec)
_NUMERIC_COMMENTS = ("NDIM,IPS,IRS,ILP", "NICP,(ICP(I),I=1,NICP)", "NTST,NCOL,IAD,ISP,ISW,IPLT,NBC,NINT",
                     "NMX,RL0,RL1,A0,A1", "NPR,MXBF,IID,ITMX,ITNW,NWTN,JAC", "EPSL,EPSU,EPSS",
                     "DS,DSMIN,DSMAX,IADS", "NTHL,((I,THL(I)),I=1,NTHL)", "NTHU,((I,THU(I)),I=1,NTHU)",
                     "NUZR,((I,PAR(I)),I=1,NUZR)")
# Lines of the keyword format, in the order of AUTO's own writer (python/auto/parseC.py).
KEYWORD_LINES = (("e", "s", "dat", "sv"), ("unames", "parnames"), ("U", "PAR"),
                 ("NDIM", "IPS", "IRS", "ILP"), ("ICP",),
                 ("NTST", "NCOL", "IAD", "ISP", "ISW", "IPLT", "NBC", "NINT"),
                 ("NMX", "NPR", "MXBF", "IID", "ITMX", "ITNW", "NWTN", "JAC"),
                 ("EPSL", "EPSU", "EPSS"), ("DS", "DSMIN", "DSMAX", "IADS"),
                 ("NPAR", "THL", "THU"), ("IIS", "IBR", "LAB", "TY"), ("UZR",), ("UZSTOP",),
                 ("STOP",), ("SP",), ("RL0", "RL1", "A0", "A1"),
                 ("NUNSTAB", "NSTAB", "IEQUIB", "ITWIST", "ISTART"), ("IREV", "IFIXED", "IPSI"))
KEYWORD_FORMAT, NUMERIC_FORMAT = "keyword", "numeric"


def default_thl(ips: int) -> dict:
    """AUTO's THL when none is given: the period does not count in the step for
    periodic problems (main.f90 INIT1)."""
    return {11: 0.0} if ips in (2, 12) else {}


@dataclass(frozen=True, eq=False)
class Constants(Mapping):
    """The AUTO constants of one run: a read-only mapping KEY -> value.

    Build one from a dict (``Constants({"NDIM": 4, "ICP": [1, 11]})``); values are
    checked and normalised (lists become tuples).  Equality compares the values only.

    Attributes
    ----------
    values : dict
        KEY -> value, in file order.
    format : str
        ``"keyword"`` or ``"numeric"``: the format it was read in, and the default of
        `write_constants`.
    """

    values: dict
    format: str = KEYWORD_FORMAT
    source: str = field(default="", repr=False)

    def __post_init__(self):
        if self.format not in (KEYWORD_FORMAT, NUMERIC_FORMAT):
            raise ValueError(f"format must be {KEYWORD_FORMAT!r} or {NUMERIC_FORMAT!r}, not {self.format!r}")
        object.__setattr__(self, "values", {k: normalise(k, v) for k, v in dict(self.values).items()})

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.values)

    def __len__(self) -> int:
        return len(self.values)

    def replace(self, **changes) -> "Constants":
        """A copy with some constants changed; a value of None removes the key
        (AUTO then uses its default).  E.g. ``c.replace(IRS=2, ICP=[1, 11], ISW=-1)``."""
        values = dict(self.values)
        for k, v in changes.items():
            if v is None:
                values.pop(k, None)
            else:
                values[k] = v
        return Constants(values, self.format)

    def get_or_default(self, key: str) -> Any:
        """The value AUTO uses: this file's, else AUTO's default."""
        if key in self.values:
            return self.values[key]
        if key == "THL":
            return default_thl(self.get_or_default("IPS"))
        if key in AUTO_DEFAULTS:
            return AUTO_DEFAULTS[key]
        raise KeyError(f"{key} is not set and AUTO has no fixed default for it")


def _index(value: Any) -> int | str:
    """A parameter/state index: an int, or a name (a string that is not an integer)."""
    if isinstance(value, str):
        text = value.strip()
        try:
            return int(text)
        except ValueError:
            if not text:
                raise ValueError("empty parameter name") from None
            return text
    return _int(value)


def _int(value: Any) -> int:
    """An integer from an int (also numpy's), a whole float, or its text."""
    if isinstance(value, bool):
        raise TypeError(f"expected an integer, got {value!r}")
    if isinstance(value, str):
        return int(value)
    if isinstance(value, float):
        if not value.is_integer():
            raise TypeError(f"expected an integer, got {value!r}")
        return int(value)
    try:
        return operator.index(value)
    except TypeError:
        raise TypeError(f"expected an integer, got {value!r}") from None


def _real(value: Any) -> float:
    if isinstance(value, str):
        return parse_number(value)
    if isinstance(value, bool):
        raise TypeError(f"expected a number, got {value!r}")
    return float(value)


def _seq(value: Any) -> tuple:
    if isinstance(value, (list, tuple)):
        return tuple(value)
    return (value,)


def _pairs(value: Any):
    if isinstance(value, Mapping):
        return list(value.items())
    return [tuple(p) for p in value]  # sequence of (index, value) pairs, as parseC keeps them


def normalise(key: str, value: Any) -> Any:
    """`value` of constant `key` in the canonical form of `Constants` (see module doc).

    Raises
    ------
    KeyError
        `key` is not an AUTO constant.
    TypeError, ValueError
        `value` does not fit the constant.
    """
    kind = KEY_TYPES.get(key)
    if kind is None:
        raise KeyError(f"unknown AUTO constant {key!r}")
    if kind == "int":
        return _int(value)
    if kind == "real":
        return _real(value)
    if kind == "label":
        if isinstance(value, str):
            v = _index(value)
            return v
        return _int(value)
    if kind == "parameters":
        return tuple(_index(v) for v in _seq(value))
    if kind == "indexed":
        out = {}
        for k, v in _pairs(value):
            k = _index(k)
            if k in out:
                raise ValueError(f"{key}: index {k!r} given twice")
            if isinstance(v, (list, tuple)):
                raise TypeError(f"{key}: one value per index, got {v!r} for {k!r}")
            out[k] = _real(v)
        return out
    if kind == "multi":
        out = {}
        for k, v in _pairs(value):
            k = _index(k)
            out[k] = out.get(k, ()) + tuple(_real(x) for x in _seq(v))  # repeated index: AUTO uses both
        return out
    if kind == "names":
        out = {}
        for k, v in _pairs(value):
            out[_int(k)] = str(v)
        return out
    if kind == "string":
        return str(value)
    if kind == "strings":
        return tuple(str(v) for v in _seq(value))
    if kind == "ints":
        return tuple(_int(v) for v in _seq(value))
    raise AssertionError(kind)


# ----------------------------------------------------------------------------- reading

def read_constants(path: str | os.PathLike) -> Constants:
    """Read a constants file (c.NAME or fort.2), keyword or numeric format.

    Raises
    ------
    ParseError
        Naming the file and line: unknown constant, bad value, unbalanced brackets or
        quotes, a numeric part that ends early, or a second set of constants after a
        numeric part (AUTO would start another run with it).
    """
    return parse_constants(Path(path).read_bytes(), source=str(path))


def parse_constants(text: bytes | str, source: str = "<constants>") -> Constants:
    """`read_constants` of in-memory contents."""
    if isinstance(text, bytes):
        check_text(text, source, need_final_newline=False)
        text = text.decode("utf-8")
    elif not text.strip():
        raise ParseError(source, 1, "the file is empty")
    text = text.replace("\r\n", "\n").replace("\t", " ")  # AUTO reads a tab as a blank
    scanner = _Scanner(text, source)
    values: dict[str, Any] = {}
    numeric_from = scanner.keyword_part(values)
    fmt = KEYWORD_FORMAT
    if numeric_from is not None:
        fmt = NUMERIC_FORMAT
        _numeric_part(text, numeric_from, values, source)
    return Constants(values, fmt, source)


class _Scanner:
    """Keyword-format reader, following AUTO's READC/SCANVALUE."""

    _BARE_END = set(" \n,:[]{}")

    def __init__(self, text: str, source: str):
        self.text, self.pos, self.source = text, 0, source

    def line(self, pos: int | None = None) -> int:
        return self.text.count("\n", 0, self.pos if pos is None else pos) + 1

    def error(self, reason: str, pos: int | None = None) -> ParseError:
        return ParseError(self.source, self.line(pos), reason)

    def keyword_part(self, values: dict) -> int | None:
        """Read KEY = value pairs into `values`; return the offset where a numeric part
        starts (a line beginning with a digit), or None at the end of the text."""
        t, n = self.text, len(self.text)
        line_start = True
        while self.pos < n:
            c = t[self.pos]
            if c == "\n":
                self.pos += 1
                line_start = True
                continue
            if c in " ,":
                self.pos += 1
                continue
            if c in "#!":
                self._skip_line()
                continue
            if line_start and c.isdigit():
                return t.rfind("\n", 0, self.pos) + 1
            line_start = False
            key_pos = self.pos
            while self.pos < n and t[self.pos] not in " =\n,":
                self.pos += 1
            key = t[key_pos:self.pos]
            while self.pos < n and t[self.pos] == " ":
                self.pos += 1
            if self.pos >= n or t[self.pos] != "=":
                raise self.error(f"expected '=' after {key!r}", key_pos)
            self.pos += 1
            while self.pos < n and t[self.pos] == " ":
                self.pos += 1
            if self.pos >= n or t[self.pos] in "\n,":
                raise self.error(f"no value after {key} =", key_pos)
            if key not in KEY_TYPES:
                raise self.error(f"unknown AUTO constant {key!r}", key_pos)
            raw = self._value()
            try:
                values[key] = _typed(key, raw)
            except (TypeError, ValueError) as err:
                raise self.error(f"bad value for {key}: {err}", key_pos) from None
        return None

    def _skip_line(self) -> None:
        end = self.text.find("\n", self.pos)
        self.pos = len(self.text) if end < 0 else end

    def _skip_separators(self) -> None:
        t = self.text
        while self.pos < len(t) and t[self.pos] in " ,\n":
            self.pos += 1

    def _value(self):
        """A scalar (``_Word``/``_Quoted``), a list, or a dict (list of pairs)."""
        t = self.text
        if self.pos >= len(t):
            raise self.error("the file ends where a value should be")
        c = t[self.pos]
        if c == "[":
            return self._list()
        if c == "{":
            return self._dict()
        if c in "'\"":
            return self._quoted()
        start = self.pos
        while self.pos < len(t) and t[self.pos] not in self._BARE_END and t[self.pos] not in "'\"":
            self.pos += 1
        if self.pos == start:
            raise self.error(f"unexpected {t[start]!r} where a value should be", start)
        return _Word(t[start:self.pos])

    def _quoted(self):
        t, q = self.text, self.text[self.pos]
        start = self.pos
        self.pos += 1
        out = []
        while True:
            end = t.find(q, self.pos)
            if end < 0 or "\n" in t[self.pos:end]:
                raise self.error(f"string starting here is not closed by {q}", start)
            out.append(t[self.pos:end])
            if end + 1 < len(t) and t[end + 1] == q:  # a doubled quote stands for one
                out.append(q)
                self.pos = end + 2
                continue
            self.pos = end + 1
            return _Quoted("".join(out))

    def _list(self):
        start = self.pos
        self.pos += 1
        items = []
        while True:
            self._skip_separators()
            if self.pos >= len(self.text):
                raise self.error("'[' is not closed", start)
            if self.text[self.pos] == "]":
                self.pos += 1
                return items
            items.append(self._value())

    def _dict(self):
        start = self.pos
        self.pos += 1
        pairs = []
        while True:
            self._skip_separators()
            if self.pos >= len(self.text):
                raise self.error("'{' is not closed", start)
            if self.text[self.pos] == "}":
                self.pos += 1
                return _Pairs(pairs)
            key = self._value()
            if isinstance(key, (list, _Pairs)):
                raise self.error("a dict index must be a number or a name", start)
            while self.pos < len(self.text) and self.text[self.pos] == " ":
                self.pos += 1
            if self.pos >= len(self.text) or self.text[self.pos] != ":":
                raise self.error(f"expected ':' after the index {key.text!r}", start)
            self.pos += 1
            self._skip_separators()
            pairs.append((key, self._value()))


class _Word:
    """A bare (unquoted) scalar as written."""

    def __init__(self, text: str):
        self.text = text


class _Quoted(_Word):
    """A quoted string."""


class _Pairs(list):
    """The entries of a ``{...}`` value."""


def _typed(key: str, raw) -> Any:
    """The normalised value of `key` from the scanned form `raw`."""
    kind = KEY_TYPES[key]

    def scalar(x):
        if isinstance(x, (list, _Pairs)):
            raise ValueError("a single value is expected, not a list")
        return x.text

    def index(x):
        if isinstance(x, _Quoted):
            return _index(x.text) if x.text.strip().lstrip("-").isdigit() else x.text
        return _index(scalar(x))

    def items(x):
        if isinstance(x, _Pairs):
            raise ValueError("a list is expected, not a dict")
        return x if isinstance(x, list) else [x]

    def pairs(x):
        if not isinstance(x, _Pairs):
            raise ValueError("a dict {index: value, ...} is expected")
        return x

    if kind == "int":
        return _int(scalar(raw))
    if kind == "real":
        return parse_number(scalar(raw))
    if kind == "label":
        return index(raw)
    if kind == "parameters":
        return tuple(index(x) for x in items(raw))
    if kind == "indexed":
        return normalise(key, [(index(k), parse_number(scalar(v))) for k, v in pairs(raw)])
    if kind == "multi":
        return normalise(key, [(index(k), tuple(parse_number(scalar(x)) for x in items(v)))
                               for k, v in pairs(raw)])
    if kind == "names":
        return normalise(key, [(_int(scalar(k)), scalar(v)) for k, v in pairs(raw)])
    if kind == "string":
        return scalar(raw)
    if kind == "strings":
        return tuple(scalar(x) for x in items(raw))
    if kind == "ints":
        return tuple(_int(scalar(x)) for x in items(raw))
    raise AssertionError(kind)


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


def _numeric_part(text: str, start: int, values: dict, source: str) -> None:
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
            return _index(_unquote(w))  # IRS: a label number or a name like 'HB1'
        except ValueError:
            raise ParseError(source, line, f"bad value {w!r} for {key}") from None

    for record, comment in zip(NUMERIC_RECORDS, _NUMERIC_COMMENTS):
        key = record[0]
        if key == "ICP":  # NICP, then ICP(1..NICP) continuing on the same record
            (w, line), = records.read(1, "NICP", keep_rest=True)
            nicp = convert("NICP", w, line)
            got = records.read(nicp, "ICP", continued=True) if nicp > 0 else []
            records.left = []
            values["ICP"] = tuple(_index(_unquote(w)) for w, _ in got) if got else (1,)
            continue
        if key in ("THL", "THU", "UZR"):  # a count, then one record "index value" per entry
            (w, line), = records.read(1, f"the number of {key} entries")
            entries = []
            for _ in range(convert(f"N{key}", w, line)):
                (k, _), (v, vline) = records.read(2, f"a {key} entry")
                entries.append((_index(_unquote(k)), convert("DS", v, vline)))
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


# ----------------------------------------------------------------------------- writing

def format_constants(constants: Constants | Mapping, format: str | None = None) -> str:
    """The text of a constants file (render only; `write_constants` writes it).

    Parameters
    ----------
    constants : Constants or mapping
    format : {"keyword", "numeric"}, optional
        Default: the format `constants` was read in (keyword for a new mapping).
        The numeric format writes every value of its records, taking AUTO's defaults
        for those not set, and puts the other constants on keyword lines before it.

    Notes
    -----
    Floats are written with the shortest text that reads back to the same double, so
    reading the result gives the same values.
    """
    c = constants if isinstance(constants, Constants) else Constants(dict(constants))
    fmt = format or c.format
    if fmt == KEYWORD_FORMAT:
        return _keyword_lines(c.values, KEYWORD_LINES)
    if fmt != NUMERIC_FORMAT:
        raise ValueError(f"format must be {KEYWORD_FORMAT!r} or {NUMERIC_FORMAT!r}, not {fmt!r}")
    preamble = tuple(tuple(k for k in line if k not in NUMERIC_KEYS) for line in KEYWORD_LINES)
    out = [_keyword_lines(c.values, preamble)]
    for record, comment in zip(NUMERIC_RECORDS, _NUMERIC_COMMENTS):
        key = record[0]
        extra: list[str] = []
        if key == "ICP":
            icp = c.get_or_default("ICP")
            words = [str(len(icp))] + [_format_index(i) for i in icp]
        elif key in ("THL", "THU", "UZR"):
            entries = [(k, v) for k, vs in c.get_or_default(key).items()
                       for v in (vs if isinstance(vs, tuple) else (vs,))]
            words = [str(len(entries))]
            extra = [f"{_format_index(k)} {_format_real(v)}" for k, v in entries]
        else:
            words = [_format_scalar(k, c.get_or_default(k)) for k in record]
        line = " ".join(words)
        out.append(f"{line:<23} {comment}\n")
        out.extend(e + "\n" for e in extra)
    return "".join(out)


def write_constants(constants: Constants | Mapping, path: str | os.PathLike, format: str | None = None) -> Path:
    """Write a constants file (e.g. ``c.NAME`` or a stage file ``c.NAME.2``).

    See `format_constants` for the formats.  Returns the path written.
    """
    path = Path(path)
    path.write_text(format_constants(constants, format))
    return path


def _format_real(v: float) -> str:
    return repr(float(v))


def _format_string(s: str) -> str:
    return "'" + s.replace("'", "''") + "'"


def _format_index(k: int | str) -> str:
    return str(k) if isinstance(k, int) else _format_string(k)


def _format_scalar(key: str, v: Any) -> str:
    kind = KEY_TYPES[key]
    if kind == "real":
        return _format_real(v)
    if kind == "label":
        return _format_index(v)
    return str(v)


def _format_value(key: str, v: Any) -> str:
    kind = KEY_TYPES[key]
    if kind in ("int", "real", "label"):
        return _format_scalar(key, v)
    if kind == "parameters":
        return "[" + ", ".join(_format_index(i) for i in v) + "]"
    if kind == "indexed":
        return "{" + ", ".join(f"{_format_index(k)}: {_format_real(x)}" for k, x in v.items()) + "}"
    if kind == "multi":
        def one(xs):
            return _format_real(xs[0]) if len(xs) == 1 else "[" + ", ".join(_format_real(x) for x in xs) + "]"
        return "{" + ", ".join(f"{_format_index(k)}: {one(xs)}" for k, xs in v.items()) + "}"
    if kind == "names":
        return "{" + ", ".join(f"{k}: {_format_string(s)}" for k, s in v.items()) + "}"
    if kind == "string":
        return _format_string(v)
    if kind == "strings":
        return "[" + ", ".join(_format_string(s) for s in v) + "]"
    if kind == "ints":
        return "[" + ", ".join(str(i) for i in v) + "]"
    raise AssertionError(kind)


def _keyword_lines(values: dict, lines) -> str:
    out = []
    for keys in lines:
        parts = [f"{k} = {_format_value(k, values[k])}" for k in keys if k in values]
        if parts:
            out.append(", ".join(parts) + "\n")
    return "".join(out)
