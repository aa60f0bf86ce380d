"""AUTO's constants as data: their names and kinds (`KEY_TYPES`), AUTO's defaults
(`AUTO_DEFAULTS`), the order of the numeric format's records and of the keyword format's
lines, and the canonical form of every value (`normalise`).

Shared by the reader (`flexmech_auto.fortfiles.constants`, with ``constants_keyword`` and
``constants_numeric``) and the writer (``constants_write``).  Pure data, stdlib only.
"""

from __future__ import annotations

import operator
from collections.abc import Mapping
from typing import Any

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
NUMERIC_COMMENTS = ("NDIM,IPS,IRS,ILP", "NICP,(ICP(I),I=1,NICP)", "NTST,NCOL,IAD,ISP,ISW,IPLT,NBC,NINT",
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


def as_index(value: Any) -> int | str:
    """A parameter/state index: an int, or a name (a string that is not an integer)."""
    if isinstance(value, str):
        text = value.strip()
        try:
            return int(text)
        except ValueError:
            if not text:
                raise ValueError("empty parameter name") from None
            return text
    return as_int(value)


def as_int(value: Any) -> int:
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
        return as_int(value)
    if kind == "real":
        return _real(value)
    if kind == "label":
        if isinstance(value, str):
            v = as_index(value)
            return v
        return as_int(value)
    if kind == "parameters":
        return tuple(as_index(v) for v in _seq(value))
    if kind == "indexed":
        out = {}
        for k, v in _pairs(value):
            k = as_index(k)
            if k in out:
                raise ValueError(f"{key}: index {k!r} given twice")
            if isinstance(v, (list, tuple)):
                raise TypeError(f"{key}: one value per index, got {v!r} for {k!r}")
            out[k] = _real(v)
        return out
    if kind == "multi":
        out = {}
        for k, v in _pairs(value):
            k = as_index(k)
            out[k] = out.get(k, ()) + tuple(_real(x) for x in _seq(v))  # repeated index: AUTO uses both
        return out
    if kind == "names":
        out = {}
        for k, v in _pairs(value):
            out[as_int(k)] = str(v)
        return out
    if kind == "string":
        return str(value)
    if kind == "strings":
        return tuple(str(v) for v in _seq(value))
    if kind == "ints":
        return tuple(as_int(v) for v in _seq(value))
    raise AssertionError(kind)
