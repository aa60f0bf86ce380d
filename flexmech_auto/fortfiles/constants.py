"""Read and write AUTO-07p constants files (c.NAME, fort.2), in both of AUTO's formats.

Pure text <-> data.  The formats are those of AUTO's own reader (src/io.f90 READC,
SCANVALUE, READOLDC; manual section "The AUTO-Constants File"):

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

This module holds `Constants` and the entry points `read_constants` and
`parse_constants`; the keys, their kinds and defaults are in ``constants_keys``, the two
formats are read by ``constants_keyword`` and ``constants_numeric``, and
``constants_write`` renders and writes a file (`format_constants`, `write_constants`);
`flexmech_auto.fortfiles` exports them all.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

from .constants_keys import AUTO_DEFAULTS, KEYWORD_FORMAT, NUMERIC_FORMAT, default_thl, normalise
from .constants_keyword import KeywordScanner
from .constants_numeric import read_numeric_part
from .errors import ParseError, check_text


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
    scanner = KeywordScanner(text, source)
    values: dict[str, Any] = {}
    numeric_from = scanner.keyword_part(values)
    fmt = KEYWORD_FORMAT
    if numeric_from is not None:
        fmt = NUMERIC_FORMAT
        read_numeric_part(text, numeric_from, values, source)
    return Constants(values, fmt, source)
