"""AUTO's number format, read exactly: the one place that turns AUTO's text into floats.

AUTO-07p writes reals with the Fortran edit descriptor ``ES19.10E3`` in fort.7 and fort.8
(``  -2.0507100000E-106``: 19 characters, sign, one digit, ten decimals, a three-digit
exponent) and with ``ES14.5`` / ``ES12.4`` / ``ES11.4`` in fort.9 and in the constants
echo of fort.7.  Without an exponent width, Fortran drops the ``E`` when the exponent has
three digits (``-2.05071-106``, ``1.7976+308``).  Older files and Fortran input may use a
``D`` exponent (``1.0D-07``), and a diverged run prints ``NaN`` or ``Infinity``.

Two readers, giving identical results:

* `parse_number` reads one token (str or bytes) with all of the above.
* `decode_fields` reads a whole array of fixed-width 19-character fields at numpy speed.
  A field in AUTO's canonical ``ES19.10E3`` form is decoded from its digits: the 11
  significant digits form an integer m < 2**53 and the value is m * 10**k or m / 10**-k
  with |k| <= 22, one correctly rounded IEEE operation on exact operands (Clinger's
  fast path), hence bit-identical to ``float()`` of the same text.  Every other field
  (larger exponents, NaN, E-less or D exponents, other widths) goes through
  `parse_number`.

References
----------
W. D. Clinger, "How to read floating point numbers accurately", PLDI 1990.
AUTO-07p manual (doc/auto.tex), chapter "Output Files"; src/io.f90 (WRLINE, STHD),
src/bvp.f90 (WRTBV8), src/ae.f90 (WRTSP8).
"""

from __future__ import annotations

import math
import re

import numpy as np

FIELD_WIDTH = 19  # AUTO's ES19.10E3: every real in fort.7 and fort.8 takes 19 characters
# Canonical field layout (0-based byte positions inside the 19 characters):
#   0 ' '   1 ' ' or '-'   2 digit   3 '.'   4..13 ten digits   14 'E'   15 '+'/'-'   16..18 digits
_SIGN, _LEAD, _POINT, _E, _EXP_SIGN = 1, 2, 3, 14, 15
_FRACTION = range(4, 14)
_EXPONENT = range(16, 19)
_DECIMALS = len(_FRACTION)  # the mantissa integer is the value * 10**10
_CHUNK_FIELDS = 1 << 13  # fields decoded per numpy pass: keeps the temporaries in L1/L2 cache
_MAX_EXACT_POWER = 22  # 10**22 is the largest power of ten exactly representable in float64

_ASCII_ZERO = ord("0")
_MINUS, _PLUS, _SPACE = ord("-"), ord("+"), ord(" ")


# The kernel reads each field as three little-endian 64-bit words, straight from the file's
# bytes (unaligned): A = bytes 0..7, B = bytes 8..15, C = bytes 11..18 (C overlaps B; it is
# the last word that stays inside the field).
#   A: ' '  sign d0  '.'  d1 d2 d3 d4      B: d5 d6 d7 d8 d9 d10 'E' exp-sign
#   C: d8 d9 d10 'E' exp-sign e0 e1 e2
_U = np.uint64


def _word(chars: dict[int, int]) -> np.uint64:
    b = np.zeros(8, np.uint8)
    for pos, value in chars.items():
        b[pos] = value
    return _U(b.view("<u8")[0])


def _mask(positions) -> np.uint64:
    return _word({p: 0xFF for p in positions})


_A_DIGITS, _B_DIGITS, _C_DIGITS = _mask([2, 4, 5, 6, 7]), _mask(range(6)), _mask([5, 6, 7])
_A_FIXED, _A_CHARS = _mask([0, 3]), _word({0: ord(" "), 3: ord(".")})
_B_FIXED, _B_CHARS = _mask([6]), _word({6: ord("E")})
_HIGH_NIBBLES = _U(0xF0F0F0F0F0F0F0F0)
_SIXES = _U(0x0606060606060606)
_THREES = _U(0x3333333333333333)
_ZEROS = _U(0x3030303030303030)  # eight ASCII '0'
# Scale tables indexed by 999 + signed three-digit exponent: value = m * MUL / DIV, with
# MUL = NaN where |k| > 22 (not exact: those fields take the slow path).
_EXP_OFFSET = 999
_k = np.arange(-_EXP_OFFSET, _EXP_OFFSET + 1) - _DECIMALS
_MUL = np.where((_k >= 0) & (_k <= _MAX_EXACT_POWER), 10.0 ** np.clip(_k, 0, _MAX_EXACT_POWER), 1.0)
_MUL[np.abs(_k) > _MAX_EXACT_POWER] = np.nan
_DIV = np.where((_k < 0) & (_k >= -_MAX_EXACT_POWER), 10.0 ** np.clip(-_k, 0, _MAX_EXACT_POWER), 1.0)
del _k

# "1.2345-106" -> "1.2345E-106": a mantissa followed directly by a signed exponent.
_EXPONENT_WITHOUT_E = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d{1,4})$")


class FieldError(ValueError):
    """A fixed-width field that is not a number; `offset` is its byte offset in `origin`."""

    def __init__(self, token: bytes, offset: int | None):
        self.token = token
        self.offset = offset
        super().__init__(f"cannot read {token.decode('ascii', 'replace')!r} as a number")


def parse_number(token: str | bytes) -> float:
    """One number as AUTO (Fortran) writes it.

    Accepts what ``float`` accepts except underscores, plus Fortran's exponent without
    ``E`` (``-2.05071-106``) and ``D`` exponents (``1.0D-07``).

    >>> parse_number("-2.05071-106")
    -2.05071e-106
    >>> parse_number(b"  1.7976+308")
    1.7976e+308
    >>> parse_number("0.1D+01"), parse_number("NaN") != parse_number("NaN")
    (1.0, True)

    Raises
    ------
    ValueError
        The token is not a number.
    """
    text = token.decode("ascii") if isinstance(token, (bytes, bytearray)) else token
    text = text.strip()
    if "_" in text or not text:  # float() would accept "1_0"; Fortran never writes it
        raise ValueError(f"not a number: {text!r}")
    try:
        return float(text)
    except ValueError:
        pass
    fixed = text.replace("D", "E").replace("d", "e")
    match = _EXPONENT_WITHOUT_E.match(fixed)
    if match:
        fixed = f"{match.group(1)}E{match.group(2)}"
    return float(fixed)


def _iter_boxes(shape: tuple[int, ...], limit: int):
    """Slices cutting the index space `shape` into boxes of at most ~`limit` elements."""
    if not shape:
        yield ()
        return
    inner = math.prod(shape[1:])
    if inner <= limit:
        step = max(1, limit // max(inner, 1))
        for a in range(0, shape[0], step):
            yield (slice(a, min(a + step, shape[0])),)
    else:
        for i in range(shape[0]):
            for rest in _iter_boxes(shape[1:], limit):
                yield (slice(i, i + 1),) + rest


def _digits(w: np.ndarray, mask: np.uint64) -> np.ndarray:
    """True where every byte of `w` selected by `mask` is an ASCII digit (no carries
    cross into a selected byte unless a byte >= 0xFA is present, which fails anyway)."""
    high = _HIGH_NIBBLES & mask
    return ((w & high) | (((w + _SIXES) & high) >> _U(4))) == (_THREES & mask)


def _decode_canonical(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values of fields given as their words A, B, C (contiguous uint64, see above), and a
    mask of the fields in canonical ES19.10E3 form with an exactly representable scale."""
    sign = (A >> _U(8)) & _U(0xFF)
    negative = sign == _U(_MINUS)
    exp_sign = (B >> _U(56)).view(np.int64)
    good = ((A & _A_FIXED) == _A_CHARS) & ((B & _B_FIXED) == _B_CHARS)
    good &= _digits(A, _A_DIGITS) & _digits(B, _B_DIGITS) & _digits(C, _C_DIGITS)
    good &= (negative | (sign == _U(_SPACE))) & ((exp_sign == _PLUS) | (exp_sign == _MINUS))
    # fraction digits d1..d8 as one word, combined pairwise (SWAR): 8 decimal digits
    x = ((A >> _U(32)) | (B << _U(32))) - _ZEROS
    x = x * _U(10) + (x >> _U(8))
    x &= _U(0x00FF00FF00FF00FF)
    x = x * _U(100) + (x >> _U(16))
    x &= _U(0x0000FFFF0000FFFF)
    x = x * _U(10000) + (x >> _U(32))
    x &= _U(0xFFFFFFFF)
    t = B - _ZEROS
    last2 = ((t >> _U(32)) & _U(0xFF)) * _U(10) + ((t >> _U(40)) & _U(0xFF))  # d9 d10
    lead = ((A >> _U(16)) & _U(0xFF)) - _U(_ASCII_ZERO)  # d0
    m = (lead * _U(10 ** _DECIMALS) + x * _U(100) + last2).view(np.int64).astype(np.float64)  # exact: < 2**53
    t = (C >> _U(40)) - _U(0x303030)  # exponent digits e0 e1 e2
    pair = t * _U(10) + (t >> _U(8))
    e3 = ((pair & _U(0xFF)) * _U(10) + ((t >> _U(16)) & _U(0xFF))).view(np.int64)
    idx = e3 * (_PLUS + 1 - exp_sign) + _EXP_OFFSET  # '+' (43) -> +e3, '-' (45) -> -e3
    v = m * np.take(_MUL, idx, mode="clip")
    v /= np.take(_DIV, idx, mode="clip")
    good &= v == v  # NaN: a scale that is not exact
    np.negative(v, out=v, where=negative)
    return v, good


def decode_fields(view: np.ndarray, *, origin: np.ndarray | None = None) -> np.ndarray:
    """Decode an array of 19-character number fields.

    Parameters
    ----------
    view : ndarray of uint8, shape (..., 19)
        The characters of each field (any strides, contiguous along the last axis:
        typically a strided view into the bytes of a whole file).
    origin : ndarray of uint8, optional
        The array `view` points into; used to report the byte offset of a bad field.

    Returns
    -------
    ndarray of float64, shape view.shape[:-1]

    Raises
    ------
    FieldError
        A field that is not a number (its byte offset in `origin`, when given).
    """
    if view.shape[-1] != FIELD_WIDTH:
        raise ValueError(f"fields must be {FIELD_WIDTH} characters wide, got {view.shape[-1]}")
    if view.strides[-1] != 1:
        view = np.ascontiguousarray(view)
    lead = view.shape[:-1]
    out = np.empty(lead, np.float64)
    if out.size == 0:
        return out
    # the three words of every field, as (unaligned) uint64 views of the same bytes
    words = [view[..., a:a + 8].view("<u8")[..., 0] for a in (0, 8, 11)]
    for box in _iter_boxes(lead, _CHUNK_FIELDS):
        A, B, C = (np.ascontiguousarray(w[box]).reshape(-1) for w in words)
        values, good = _decode_canonical(A, B, C)
        if not good.all():
            sub = view[box]
            flat = sub.reshape(-1, FIELD_WIDTH) if sub.flags.c_contiguous else None
            for i in np.flatnonzero(~good):
                idx = np.unravel_index(i, sub.shape[:-1])
                token = (flat[i] if flat is not None else sub[idx]).tobytes()
                try:
                    values[i] = parse_number(token)
                except ValueError:
                    raise FieldError(token.strip(), _offset_of(sub, i, origin)) from None
        out[box] = values.reshape(out[box].shape)
    return out


def decode_int_fields(view: np.ndarray, *, origin: np.ndarray | None = None) -> np.ndarray:
    """Decode right-justified Fortran integer fields (``I4``, ``I5`` ...), shape (..., w)."""
    lead = view.shape[:-1]
    width = view.shape[-1]
    flat = np.ascontiguousarray(view).reshape(-1, width)
    try:
        return flat.view(f"S{width}").astype(np.int64).reshape(lead)
    except ValueError:
        pass
    out = np.empty(flat.shape[0], np.int64)
    for i, row in enumerate(flat):
        token = row.tobytes()
        text = token.strip()
        if not text or not text.lstrip(b"-+").isdigit():
            raise FieldError(text, _offset_of(view, i, origin))
        out[i] = int(text)
    return out.reshape(lead)


def _offset_of(sub: np.ndarray, flat_index: int, origin: np.ndarray | None) -> int | None:
    """Byte offset in `origin` of field number `flat_index` of the field array `sub`."""
    if origin is None:
        return None
    index = np.unravel_index(flat_index, sub.shape[:-1])
    address = sub.__array_interface__["data"][0] + sum(int(i) * s for i, s in zip(index, sub.strides))
    return address - origin.__array_interface__["data"][0]


def parse_tokens(text: bytes | str) -> list[float]:
    """Every whitespace-separated number of `text` (slow; for small or irregular parts)."""
    return [parse_number(t) for t in text.split()]
