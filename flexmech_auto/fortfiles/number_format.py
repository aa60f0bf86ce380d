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
  A field in AUTO's canonical ``ES19.10E3`` form is checked byte by byte and decoded
  from its digits (SWAR arithmetic on 64-bit words): the 11 significant digits form an
  integer m < 2**53 and the value is m * 10**k or m / 10**-k with |k| <= 22, one
  correctly rounded IEEE operation on exact operands (Clinger's fast path), hence
  bit-identical to ``float()`` of the same text.  Other fields (|k| > 22, NaN, Infinity)
  go through numpy's string-to-float conversion, which rounds correctly as ``float()``
  does, and Fortran's own forms (E-less or D exponents) through `parse_number`.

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
_DECIMALS = 10  # the mantissa integer is the value * 10**10
_CHUNK_FIELDS = 1 << 14  # fields decoded per numpy pass (measured best from 16384 up on 2-core x86)
_MAX_EXACT_POWER = 22  # 10**22 is the largest power of ten exactly representable in float64

_MINUS, _PLUS, _SPACE, _UNDERSCORE = ord("-"), ord("+"), ord(" "), ord("_")


# The kernel reads each field as three little-endian 64-bit words, straight from the file's
# bytes (unaligned): A = bytes 0..7, B = bytes 8..15, C = bytes 11..18 (C overlaps B; it is
# the last word that stays inside the field).
#   A: ' '  sign d0  '.'  d1 d2 d3 d4      B: d5 d6 d7 d8 d9 d10 'E' exp-sign
#   C: d8 d9 d10 'E' exp-sign e0 e1 e2
# XOR with a template turns digits into 0..9 and the fixed characters into 0 (the signs
# into 0 or 0x0D ('-' ^ ' '), 0 or 0x06 ('-' ^ '+')).  Adding per byte 0x76 (digit: <= 9),
# 0x7F (fixed: == 0) or 0x72/0x79 (signs: <= 13 / <= 6, refined below) then leaves every
# high bit clear exactly when every byte is valid; (z | (z + ADD)) also catches bytes that
# already had their high bit set.
_U = np.uint64


def _word(chars: dict[int, int]) -> np.uint64:
    b = np.zeros(8, np.uint8)
    for pos, value in chars.items():
        b[pos] = value
    return _U(b.view("<u8")[0])


_ZERO, _DOT, _E_CHAR = ord("0"), ord("."), ord("E")
_TEMPLATE_A = _word({0: ord(" "), 1: ord(" "), 2: _ZERO, 3: _DOT, 4: _ZERO, 5: _ZERO, 6: _ZERO, 7: _ZERO})
_TEMPLATE_B = _word({0: _ZERO, 1: _ZERO, 2: _ZERO, 3: _ZERO, 4: _ZERO, 5: _ZERO, 6: _E_CHAR, 7: ord("+")})
_TEMPLATE_C = _word({0: _ZERO, 1: _ZERO, 2: _ZERO, 3: _E_CHAR, 4: ord("+"), 5: _ZERO, 6: _ZERO, 7: _ZERO})
_DIGIT, _FIXED, _SIGN_A, _SIGN_B = 0x76, 0x7F, 0x72, 0x79
_ADD_A = _word({0: _FIXED, 1: _SIGN_A, 2: _DIGIT, 3: _FIXED, 4: _DIGIT, 5: _DIGIT, 6: _DIGIT, 7: _DIGIT})
_ADD_B = _word({0: _DIGIT, 1: _DIGIT, 2: _DIGIT, 3: _DIGIT, 4: _DIGIT, 5: _DIGIT, 6: _FIXED, 7: _SIGN_B})
_ADD_C = _word({0: _DIGIT, 1: _DIGIT, 2: _DIGIT, 3: _FIXED, 4: _SIGN_B, 5: _DIGIT, 6: _DIGIT, 7: _DIGIT})
_HIGH_BITS = _U(0x8080808080808080)
_MINUS_B = (_MINUS ^ _PLUS)  # B's exponent sign (top byte) after the XOR, for '-'
# SWAR constants: one multiply joins neighbouring digit groups (first digit in the low byte)
_PAIRS, _QUADS, _OCTETS = _U(10 * 2 ** 8 + 1), _U(100 * 2 ** 16 + 1), _U(10000 * 2 ** 32 + 1)
# Scale tables indexed by (three-digit exponent) + 1024 * (exponent sign byte after the XOR:
# 0 for '+', 6 for '-'): value = m * MUL / DIV.  MUL is NaN at indices no valid field
# gives (a sign byte 1..5) and where the scale 10**(e-10) is not exact (|e - 10| > 22):
# such fields are decoded by numpy's string conversion instead.
_EXP_SIGN_SHIFT = 10  # 1 << 10 > 999
_NEGATIVE_OFFSET = _MINUS_B << _EXP_SIGN_SHIFT
_idx = np.arange(_NEGATIVE_OFFSET + 1000)
_k = np.where(_idx >= _NEGATIVE_OFFSET, -(_idx - _NEGATIVE_OFFSET), _idx) - _DECIMALS
_used = (_idx < 1000) | (_idx >= _NEGATIVE_OFFSET)
_MUL = np.where((_k >= 0) & (_k <= _MAX_EXACT_POWER), 10.0 ** np.clip(_k, 0, _MAX_EXACT_POWER), 1.0)
_MUL[(np.abs(_k) > _MAX_EXACT_POWER) | ~_used] = np.nan
_DIV = np.where((_k < 0) & (_k >= -_MAX_EXACT_POWER), 10.0 ** np.clip(-_k, 0, _MAX_EXACT_POWER), 1.0)
# The mantissa sign byte after the XOR: 0 for ' ', 0x0D for '-'; anything else is NaN.
_SIGN = np.full(256, np.nan)
_SIGN[0], _SIGN[_MINUS ^ _SPACE] = 1.0, -1.0
del _idx, _k, _used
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


# Shift amounts and masks of the kernel, as numpy scalars (uint64 arithmetic throughout)
_S8, _S16, _S32, _S40, _S48, _S56 = (_U(k) for k in (8, 16, 32, 40, 48, 56))
_BYTE, _TWO_BYTES = _U(0xFF), _U(0xFFFF)
_EVERY_2ND_BYTE, _EVERY_2ND_PAIR = _U(0x00FF00FF00FF00FF), _U(0x0000FFFF0000FFFF)
_TEN, _HUNDRED, _TEN_TO_8 = _U(10), _U(100), _U(10 ** 8)
_SIGN_SHIFT = _U(_EXP_SIGN_SHIFT)


def decode_canonical(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values of fields given as their words A, B, C (1-d uint64 arrays, see above),
    and a mask of the fields in canonical ES19.10E3 form with an exactly representable
    scale.

    Written with few live temporaries, in place, so that a chunk stays in cache: that
    (not the operation count) decides the speed.
    """
    za = np.bitwise_xor(A, _TEMPLATE_A)
    zb = np.bitwise_xor(B, _TEMPLATE_B)
    zc = np.bitwise_xor(C, _TEMPLATE_C)
    # validity: every byte of (z | z + ADD) below 0x80
    bad = za + _ADD_A
    t = zb + _ADD_B
    bad |= t
    np.add(zc, _ADD_C, out=t)
    bad |= t
    bad |= za
    bad |= zb
    bad |= zc
    bad &= _HIGH_BITS
    # exponent index: e0 e1 e2 (C bytes 5-7) -> three-digit exponent, plus its sign
    e = np.right_shift(zc, _S40)
    np.bitwise_and(e, _TWO_BYTES, out=zc)
    zc *= _PAIRS  # e0 * 10 + e1 in the low byte
    zc >>= _S8
    zc &= _BYTE
    zc *= _TEN
    e >>= _S16  # e2
    e += zc
    np.right_shift(zb, _S56, out=zc)  # exponent sign after the XOR: 0 '+', 6 '-'
    zc <<= _SIGN_SHIFT
    e |= zc
    # mantissa: d3..d10 (A bytes 6-7, B bytes 0-5) as one 8-digit integer (SWAR) ...
    np.right_shift(za, _S48, out=t)
    np.left_shift(zb, _S16, out=zc)
    t |= zc
    t *= _PAIRS
    t >>= _S8
    t &= _EVERY_2ND_BYTE
    t *= _QUADS
    t >>= _S16
    t &= _EVERY_2ND_PAIR
    t *= _OCTETS
    t >>= _S32
    # ... d1 d2 (A bytes 4-5) and d0 (A byte 2)
    np.right_shift(za, _S32, out=zc)
    zc &= _TWO_BYTES
    zc *= _PAIRS
    zc >>= _S8
    zc &= _BYTE
    np.right_shift(za, _S16, out=zb)
    zb &= _BYTE
    zb *= _HUNDRED
    zb += zc
    zb *= _TEN_TO_8
    zb += t  # the 11 significant digits: an integer below 10**11 < 2**53, exact in a double
    v = zb.view(np.int64).astype(np.float64)
    e = e.view(np.int64)  # small and non-negative; take() wants signed indices
    v *= np.take(_MUL, e, mode="clip")  # one correctly rounded operation ...
    v /= np.take(_DIV, e, mode="clip")  # ... since one of MUL, DIV is 1
    np.right_shift(za, _S8, out=t)
    t &= _BYTE
    v *= np.take(_SIGN, t.view(np.int64))  # +-1, or NaN for another sign character
    good = bad == 0
    good &= v == v  # NaN: not a canonical field, or an inexact scale
    return v, good


def decode_fields(view: np.ndarray, *, origin: np.ndarray | None = None,
                  out: np.ndarray | None = None) -> np.ndarray:
    """Decode an array of 19-character number fields.

    Parameters
    ----------
    view : ndarray of uint8, shape (..., 19)
        The characters of each field (any strides, contiguous along the last axis:
        typically a strided view into the bytes of a whole file).
    origin : ndarray of uint8, optional
        The array `view` points into; used to report the byte offset of a bad field.
    out : ndarray of float64, shape view.shape[:-1], optional
        Where to put the values (any strides).

    Returns
    -------
    ndarray of float64, shape view.shape[:-1]
        `out`, if given.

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
    if out is None:
        out = np.empty(lead, np.float64)
    elif out.shape != lead:
        raise ValueError(f"out has shape {out.shape}, the fields {lead}")
    if out.size == 0:
        return out
    rows = np.empty((min(out.size, _CHUNK_FIELDS), FIELD_WIDTH), np.uint8)
    for box in _iter_boxes(lead, _CHUNK_FIELDS):
        # the fields of the box side by side (one copy), then the three words of each as
        # unaligned uint64 views of those bytes
        sub = view[box]
        k = math.prod(sub.shape[:-1])
        if k > len(rows):
            rows = np.empty((k, FIELD_WIDTH), np.uint8)
        np.copyto(rows[:k].reshape(sub.shape), sub)
        values, good = decode_canonical(*(rows[:k, a:a + 8].view("<u8")[:, 0] for a in (0, 8, 11)))
        if not good.all():
            _decode_others(sub, np.flatnonzero(~good), values, origin)
        out[box] = values.reshape(sub.shape[:-1])
    return out


def _decode_others(sub: np.ndarray, bad: np.ndarray, values: np.ndarray, origin) -> None:
    """Fields `bad` (flat indices into `sub`) that are not canonical: tiny or huge numbers
    (|exponent - 10| > 22), NaN, other exponent styles.  numpy's string-to-float
    conversion (correctly rounded, like float()) takes them all at once; if one of them
    is not a plain number, each goes through `parse_number`."""
    fields = np.ascontiguousarray(sub.reshape(-1, FIELD_WIDTH)[bad])
    if not (fields == _UNDERSCORE).any():  # float() would take "1_0"; Fortran never writes it
        try:
            values[bad] = fields.view(f"S{FIELD_WIDTH}").ravel().astype(np.float64)
            return
        except ValueError:
            pass
    for i, row in zip(bad.tolist(), fields):
        token = row.tobytes()
        try:
            values[i] = parse_number(token)
        except ValueError:
            raise FieldError(token.strip(), _offset_of(sub, i, origin)) from None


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
