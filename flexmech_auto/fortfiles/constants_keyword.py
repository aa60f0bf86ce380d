"""The keyword format of AUTO's constants files (AUTO-07p): ``KEY = value`` pairs, read
as AUTO's READC/SCANVALUE read them (src/io.f90), into normalised values.

`KeywordScanner.keyword_part` reads the pairs and stops where a numeric part begins (a
line that starts with a digit), which ``constants_numeric`` then reads.
"""

from __future__ import annotations

from typing import Any

from .constants_keys import KEY_TYPES, as_index, as_int, normalise
from .errors import ParseError
from .number_format import parse_number


class KeywordScanner:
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
            return as_index(x.text) if x.text.strip().lstrip("-").isdigit() else x.text
        return as_index(scalar(x))

    def items(x):
        if isinstance(x, _Pairs):
            raise ValueError("a list is expected, not a dict")
        return x if isinstance(x, list) else [x]

    def pairs(x):
        if not isinstance(x, _Pairs):
            raise ValueError("a dict {index: value, ...} is expected")
        return x

    if kind == "int":
        return as_int(scalar(raw))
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
        return normalise(key, [(as_int(scalar(k)), scalar(v)) for k, v in pairs(raw)])
    if kind == "string":
        return scalar(raw)
    if kind == "strings":
        return tuple(scalar(x) for x in items(raw))
    if kind == "ints":
        return tuple(as_int(scalar(x)) for x in items(raw))
    raise AssertionError(kind)
