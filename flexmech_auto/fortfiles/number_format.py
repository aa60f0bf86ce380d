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
_PADDED = 24  # each field is copied into 24 bytes = three aligned 64-bit words
_CHUNK_FIELDS = 1 << 15  # fields decoded per numpy pass: keeps temporaries in cache
_MAX_EXACT_POWER = 22  # 10**22 is the largest power of ten exactly representable in float64

_ASCII_ZERO = ord("0")
_MINUS, _PLUS, _SPACE = ord("-"), ord("+"), ord(" ")


def _byte_mask(positions) -> np.ndarray:
    mask = np.zeros(_PADDED, np.uint8)
    mask[list(positions)] = 0xFF
    return mask.view("<u8")


def _byte_template(chars: dict[int, str]) -> np.ndarray:
    tmpl = np.zeros(_PADDED, np.uint8)
    for pos, ch in chars.items():
        tmpl[pos] = ord(ch)
    return tmpl.view("<u8")


_DIGIT_MASK = _byte_mask([_LEAD, *_FRACTION, *_EXPONENT])
_FIXED_MASK = _byte_mask([0, _POINT, _E])
_FIXED_CHARS = _byte_template({0: " ", _POINT: ".", _E: "E"})
# Scale tables indexed by 999 + signed three-digit exponent: value = m * MUL / DIV.
_EXP_OFFSET = 999
_k = np.arange(-_EXP_OFFSET, _EXP_OFFSET + 1) - _DECIMALS
_MUL = np.where((_k >= 0) & (_k <= _MAX_EXACT_POWER), 10.0 ** np.clip(_k, 0, _MAX_EXACT_POWER), 1.0)
_DIV = np.where((_k < 0) & (_k >= -_MAX_EXACT_POWER), 10.0 ** np.clip(-_k, 0, _MAX_EXACT_POWER), 1.0)
_EXACT = np.abs(_k) <= _MAX_EXACT_POWER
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


def _decode_canonical(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values of padded fields `P` (n, 24) uint8 and a mask of those in canonical form."""
    Q = P - np.uint8(_ASCII_ZERO)  # digits become 0..9; everything else is > 9
    not_digit = (Q > 9).view("<u8")  # (n, 3) words, 0xFF..-free where bytes are digits
    W = P.view("<u8")
    Qw = Q.view("<u8")
    bad = (not_digit[:, 0] & _DIGIT_MASK[0]) | ((W[:, 0] ^ _FIXED_CHARS[0]) & _FIXED_MASK[0])
    bad |= (not_digit[:, 1] & _DIGIT_MASK[1]) | ((W[:, 1] ^ _FIXED_CHARS[1]) & _FIXED_MASK[1])
    bad |= not_digit[:, 2] & _DIGIT_MASK[2]
    sign = P[:, _SIGN]
    negative = sign == _MINUS
    exp_sign = P[:, _EXP_SIGN].astype(np.int32)
    good = (bad == 0) & (negative | (sign == _SPACE)) & ((exp_sign == _PLUS) | (exp_sign == _MINUS))
    # fraction digits 1..8 (bytes 4..11) as one little-endian word, combined pairwise (SWAR)
    x = (Qw[:, 0] >> np.uint64(32)) | (Qw[:, 1] << np.uint64(32))
    x = x * np.uint64(10) + (x >> np.uint64(8))
    x &= np.uint64(0x00FF00FF00FF00FF)
    x = x * np.uint64(100) + (x >> np.uint64(16))
    x &= np.uint64(0x0000FFFF0000FFFF)
    x = x * np.uint64(10000) + (x >> np.uint64(32))
    x &= np.uint64(0xFFFFFFFF)
    last2 = Q[:, 12] * np.uint8(10) + Q[:, 13]  # fraction digits 9 and 10 (at most 99)
    m = Q[:, _LEAD] * 1e10 + x * 100.0 + last2  # exact: an integer below 10**11 < 2**53
    e3 = Q[:, 16].astype(np.int32) * 100 + Q[:, 17].astype(np.int32) * 10 + Q[:, 18]
    idx = (np.int32(_PLUS + 1) - exp_sign) * e3 + _EXP_OFFSET  # '+' -> +e3, '-' -> -e3
    np.clip(idx, 0, 2 * _EXP_OFFSET, out=idx)
    v = m * _MUL[idx]
    v /= _DIV[idx]
    np.negative(v, out=v, where=negative)
    good &= _EXACT[idx]
    return v, good


def decode_fields(view: np.ndarray, *, origin: np.ndarray | None = None) -> np.ndarray:
    """Decode an array of 19-character number fields.

    Parameters
    ----------
    view : ndarray of uint8, shape (..., 19)
        The characters of each field (any strides: typically a strided view into the
        bytes of a whole file).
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
    lead = view.shape[:-1]
    out = np.empty(lead, np.float64)
    if out.size == 0:
        return out
    pad = np.zeros((min(out.size, _CHUNK_FIELDS), _PADDED), np.uint8)
    for box in _iter_boxes(lead, _CHUNK_FIELDS):
        sub = view[box]
        sub_lead = sub.shape[:-1]
        k = math.prod(sub_lead)
        if k > pad.shape[0]:
            pad = np.zeros((k, _PADDED), np.uint8)
        P = pad[:k]
        np.copyto(P.reshape(sub_lead + (_PADDED,))[..., :FIELD_WIDTH], sub)
        values, good = _decode_canonical(P)
        if not good.all():
            for i in np.flatnonzero(~good):
                token = P[i, :FIELD_WIDTH].tobytes()
                try:
                    values[i] = parse_number(token)
                except ValueError:
                    raise FieldError(token.strip(), _offset_of(sub, i, origin)) from None
        out[box] = values.reshape(sub_lead)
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
