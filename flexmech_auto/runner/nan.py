"""A run that went NaN: where fort.7's first NaN is, and the raw files cut before it.

AUTO does not stop when FUNC returns NaN (a mechanism that cannot assemble): it goes on
writing NaN points.  `run_auto` watches fort.7 with `first_nan` and, once it has stopped
AUTO, keeps the good points before the first NaN with the cuts below.  Stdlib only.
"""

from __future__ import annotations

from pathlib import Path


def first_nan(fort7: Path, offset: int) -> tuple[int | None, int]:
    """(line number of the first NaN in fort.7 at or after byte `offset`, new offset)."""
    try:
        with open(fort7, "rb") as f:
            f.seek(offset)
            chunk = f.read()
    except FileNotFoundError:
        return None, offset
    end = chunk.rfind(b"\n") + 1          # only whole lines
    pos = chunk.find(b"NaN", 0, end)
    if pos < 0:
        return None, offset + end
    with open(fort7, "rb") as f:
        line = f.read(offset + pos).count(b"\n") + 1
    return line, offset + end


def truncate_before_nan(path: Path, separator: bytes | None) -> None:
    """Cut a file before the line holding its first NaN; with `separator`, before the last
    line starting with it that precedes the NaN (fort.9 separates points with '====')."""
    if not path.is_file():
        return
    data = path.read_bytes()
    pos = data.find(b"NaN")
    if pos < 0:
        end = data.rfind(b"\n") + 1
    else:
        end = data.rfind(b"\n", 0, pos) + 1
        if separator is not None:
            sep = data.rfind(b"\n" + separator, 0, end)
            end = sep + 1 if sep >= 0 else 0
    path.write_bytes(data[:end])


def drop_last_fort8_record(path: Path) -> None:
    """Cut fort.8 before its last solution, which the kill may have cut in half.  A
    record starts with a header line of 12 or more integers (IBR NTOT ITP LAB ...; AUTO
    manual, "fort.8"); the one solution lost is the last label before the NaN."""
    if not path.is_file():
        return
    data = path.read_bytes()
    starts, pos = [], 0
    for line in data.splitlines(keepends=True):
        fields = line.split()
        if len(fields) >= 12 and all(f.lstrip(b"-").isdigit() for f in fields):
            starts.append(pos)
        pos += len(line)
    path.write_bytes(data[:starts[-1]] if starts else b"")
