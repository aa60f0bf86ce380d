"""Writing AUTO's constants files: `format_constants` renders the text of a file in the
keyword or the numeric format, `write_constants` writes it; reading the result gives the
same values.  `write_constants` is the only function of `flexmech_auto.fortfiles` that
writes to disk.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .constants import Constants
from .constants_keys import (KEY_TYPES, KEYWORD_FORMAT, KEYWORD_LINES, NUMERIC_COMMENTS, NUMERIC_FORMAT,
                             NUMERIC_KEYS, NUMERIC_RECORDS)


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
    for record, comment in zip(NUMERIC_RECORDS, NUMERIC_COMMENTS):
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
