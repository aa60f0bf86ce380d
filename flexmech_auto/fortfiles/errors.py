"""The one error the parsers raise (`ParseError`, naming file and line) and the checks
every AUTO text file gets before it is parsed: not empty, not binary, not cut off.

Pure functions on bytes; nothing here knows a particular file format.
"""

from __future__ import annotations

import os

# AUTO writes plain ASCII; names from the constants file (parnames, unames) may be UTF-8.
TEXT_ENCODING = "utf-8"
NEWLINE = 0x0A


class ParseError(ValueError):
    """A file is not what AUTO writes: says which file, which line (1-based) and why.

    Attributes
    ----------
    path : str
        The file (or the name given to a parser of in-memory text).
    line : int or None
        1-based line number of the offending line; None when the whole file is at fault.
    reason : str
        What is wrong, in words.
    """

    def __init__(self, path: str | os.PathLike, line: int | None, reason: str):
        self.path = str(path)
        self.line = line
        self.reason = reason
        where = f"{self.path}, line {line}" if line is not None else self.path
        super().__init__(f"{where}: {reason}")


def line_number(data: bytes, offset: int) -> int:
    """The 1-based number of the line holding byte `offset` of `data`."""
    return data.count(b"\n", 0, max(0, min(offset, len(data)))) + 1


def check_text(data: bytes, source: str, *, allow_empty: bool = False,
               need_final_newline: bool = True) -> None:
    """Reject what no AUTO writer produces, before any parsing.

    Parameters
    ----------
    data : bytes
        The file contents.
    source : str
        Name used in the error message.
    allow_empty : bool
        Accept a file of zero bytes (or only blanks).
    need_final_newline : bool
        AUTO ends every record with an end-of-line, so a file whose last byte is not a
        newline was cut off in the middle of its last line (a truncated copy, a run killed
        while writing).  Parsing that line would silently read a shortened number.

    Raises
    ------
    ParseError
        Empty, binary (NUL bytes or not UTF-8), or truncated inside its last line.
    """
    if not data or data.isspace():  # isspace() stops at the first non-blank byte
        if allow_empty:
            return
        raise ParseError(source, 1, "the file is empty")
    nul = data.find(b"\0")
    if nul >= 0:
        raise ParseError(source, line_number(data, nul),
                         f"binary data (NUL byte at offset {nul}); not an AUTO text file")
    if not data.isascii():
        try:
            data.decode(TEXT_ENCODING)
        except UnicodeDecodeError as err:
            raise ParseError(source, line_number(data, err.start),
                             f"binary data (byte 0x{data[err.start]:02x} at offset {err.start} "
                             f"is not {TEXT_ENCODING} text); not an AUTO text file") from None
    if need_final_newline and data[-1] != NEWLINE:
        raise ParseError(source, line_number(data, len(data) - 1),
                         "the file ends in the middle of this line (no end-of-line after it): "
                         "the file is truncated")
