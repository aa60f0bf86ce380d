"""A curve's files on disk: written atomically, read back, and recognized as finished.

A case directory holds ``curve.csv`` (points), ``multipliers.csv`` (every point's Floquet
multipliers), ``events.json`` (confirmed events, rejected labels, unresolved changes,
tolerances, raw files, cost and the request) and AUTO's raw files in ``raw/``.
events.json is written last: its presence, with the same request, marks the case
finished, so an interrupted run is never taken for a finished one.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..analysis.events import FOLD_V_TOL, MERGE_TOL
from ..analysis.resonance import Event, RejectedLabel, ResonanceCurve, Unresolved, write_curve_csv
from ..analysis.stability import COUNT_TOL, LABEL_TOL
from ..atomic import write_atomic, write_text_atomic

# Version of a finished case's files (2: multiplier counts, confirmed events, rejected
# labels and unresolved changes, multipliers.csv); a case of another version is rerun.
CASE_FORMAT = 2


def case_request(values: dict, V_min: float, V_max: float, amp_max: float, n_seeds: int, model_hash: str) -> dict:
    """What decides a case's result: a finished case with the same request is reused.
    `model_hash` is the generated C file's content hash, so a changed model reruns;
    `format` the layout of a case's files and the event bookkeeping that made them."""
    return {"parameters": {k: float(v) for k, v in sorted(values.items())}, "V_min": V_min, "V_max": V_max,
            "amp_max": amp_max, "n_seeds": n_seeds, "model": model_hash, "format": CASE_FORMAT}


def start_case(out: Path) -> Path:
    """The case directory `out` made ready for a new computation: its ``raw/`` made, the
    marks of a finished (events.json) or failed (failed.txt) case removed first, so that
    a run stopped half-way is never taken for a finished one.  Returns ``out/raw``."""
    raw = out / "raw"
    raw.mkdir(parents=True, exist_ok=True)
    for stale in ("events.json", "failed.txt"):
        (out / stale).unlink(missing_ok=True)
    return raw


def write_curve_outputs(curve: ResonanceCurve, out: Path, request: dict | None = None,
                        continuation: str = "V", amplitude: str = "AMPLITUDE", pieces: list | None = None,
                        origin: str = "", cost: dict | None = None, conventions: str = "") -> None:
    """``curve.csv``, ``multipliers.csv`` and ``events.json`` in `out`, each written
    atomically (events.json last: its presence, with the same `request`, marks the case
    finished).  events.json holds the confirmed `events`, the `rejected` AUTO labels with
    their reasons and the `unresolved` count changes with their brackets."""
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / "curve.csv", lambda tmp: write_curve_csv(curve, tmp))
    write_atomic(out / "multipliers.csv", lambda tmp: write_multipliers_csv(curve, tmp))
    doc = {
        "model": curve.model,
        "origin": origin,     # the mechanism and its conventions (e.g. the four-bar's rotation and branch)
        "conventions": conventions,   # the model's description: coordinates, scaling, frames, branch
        "parameters": curve.parameters,
        "events": [e.to_dict() for e in curve.events],
        "rejected": [r.to_dict() for r in curve.rejected],
        "unresolved": [u.to_dict() for u in curve.unresolved],
        "tolerances": {"label": LABEL_TOL, "count": COUNT_TOL, "fold_V": FOLD_V_TOL, "merge": MERGE_TOL},
        "raw": {k: os.path.relpath(v, out) for k, v in curve.raw.items()},
        "continuation": continuation,
        "amplitude": amplitude,
        "pieces": pieces if pieces is not None else [[[["sweep"], False]]],
        "cost": cost or {},
        "request": request,
    }
    write_text_atomic(out / "events.json", json.dumps(doc, indent=2) + "\n")


def add_rig(out: Path, rig: dict) -> None:
    """events.json of `out` with a rig's mapping in its ``rig`` entry
    (`continuation.rig.rig_block`), rewritten atomically; the rest as it was."""
    path = Path(out) / "events.json"
    doc = json.loads(path.read_text())
    doc["rig"] = rig
    write_text_atomic(path, json.dumps(doc, indent=2) + "\n")


def write_multipliers_csv(curve: ResonanceCurve, path: Path) -> None:
    """``multipliers.csv``: every point's Floquet multipliers (fort.9), one row each:
    index (into curve.csv), k (AUTO's order, 1 = the trivial one), re, im."""
    lines = ["index,k,re,im"]
    for i, m in enumerate(curve.multipliers):
        lines += [f"{i},{k},{z.real!r},{z.imag!r}" for k, z in enumerate(np.asarray(m, complex).tolist(), start=1)]
    Path(path).write_text("\n".join(lines) + "\n")


class ResultFileError(ValueError):
    """A file of a result directory that is missing or cannot be read as written: the
    message is one line, ``<file>: <what is wrong>``; `path` is the file."""

    def __init__(self, path: str | os.PathLike, what: str):
        self.path = Path(path)
        super().__init__(f"{self.path}: {what}")


# The columns of curve.csv that load_curve reads (the counts are recomputed from
# multipliers.csv) and those of multipliers.csv.
CURVE_COLUMNS = ("V", "amplitude", "stable", "branch", "point", "piece")
MULTIPLIER_COLUMNS = ("index", "k", "re", "im")


def _text(path: Path, what: str) -> str:
    try:
        return path.read_text()
    except FileNotFoundError:
        raise ResultFileError(path, f"missing ({what})") from None
    except IsADirectoryError:
        raise ResultFileError(path, f"is a directory, not {what}") from None
    except UnicodeDecodeError as err:
        raise ResultFileError(path, f"not a text file ({err.reason} at byte {err.start})") from None
    except OSError as err:
        raise ResultFileError(path, f"cannot be read: {err.strerror or err}") from None


def _rows(path: Path, columns: tuple, what: str) -> list[tuple[int, dict]]:
    """The rows of a CSV file written by this module, each (line number, ``{column: text}``): every row
    with as many fields as the header, the header holding `columns`."""
    lines = _text(path, what).splitlines()
    if not lines or not lines[0].strip():
        raise ResultFileError(path, f"empty (no header line; {what})")
    header = [h.strip() for h in lines[0].split(",")]
    missing = [c for c in columns if c not in header]
    if missing:
        raise ResultFileError(path, f"the header has no column {', '.join(missing)} (got {','.join(header)})")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split(",")
        if len(fields) != len(header):
            raise ResultFileError(path, f"line {number} has {len(fields)} field{'s' * (len(fields) != 1)} where "
                                        f"the header has "
                                        f"{len(header)} (a truncated or damaged file?)")
        rows.append((number, dict(zip(header, fields))))
    return rows


def _number(path: Path, number: int, row: dict, column: str, kind=float):
    text = row[column].strip()
    try:
        value = float(text)
    except ValueError:
        raise ResultFileError(path, f"line {number}: {column} = {text!r} is not a number") from None
    if not np.isfinite(value):
        raise ResultFileError(path, f"line {number}: {column} = {text!r} is not finite")
    if kind is int:
        if value != int(value):
            raise ResultFileError(path, f"line {number}: {column} = {text!r} is not an integer")
        return int(value)
    return value


def _events_doc(out: Path) -> dict:
    path = out / "events.json"
    text = _text(path, "written last by a finished curve: the curve did not finish, or this is not a curve "
                       "directory")
    try:
        doc = json.loads(text)
    except ValueError as err:
        where = f" (line {err.lineno}, column {err.colno}: {err.msg})" if isinstance(err, json.JSONDecodeError) else ""
        raise ResultFileError(path, f"not valid JSON{where}") from None
    if not isinstance(doc, dict):
        raise ResultFileError(path, f"holds a {type(doc).__name__}, not a curve's record (an object)")
    for key, kind in (("model", str), ("parameters", dict), ("events", list), ("raw", dict)):
        if key not in doc:
            raise ResultFileError(path, f"has no {key!r} entry (not a curve's events.json)")
        if not isinstance(doc[key], kind):
            raise ResultFileError(path, f"{key!r} is a {type(doc[key]).__name__}, not a {kind.__name__}")
    return doc


def _records(path: Path, doc: dict, key: str, of) -> list:
    """``of.from_dict`` of every entry of `doc[key]` (a list), naming the file and the entry
    that does not read."""
    entries = doc.get(key, [])
    if not isinstance(entries, list):
        raise ResultFileError(path, f"{key!r} is a {type(entries).__name__}, not a list")
    out = []
    for k, entry in enumerate(entries):
        try:
            out.append(of.from_dict(entry))
        except KeyError as err:
            raise ResultFileError(path, f"{key}[{k}] has no {err.args[0]!r}") from None
        except (TypeError, ValueError, AttributeError) as err:
            raise ResultFileError(path, f"{key}[{k}] does not read as {of.__name__}: {err}") from None
    return out


def load_curve(out: str | os.PathLike) -> ResonanceCurve:
    """A finished curve back from its directory: points from curve.csv, multipliers from
    multipliers.csv, events, rejected labels and unresolved changes from events.json
    (written last).

    Raises
    ------
    ResultFileError
        (a ValueError) naming the file and what is wrong: a missing events.json, curve.csv
        or multipliers.csv, a file that is not valid JSON or CSV, a row cut short, a
        multiplier whose index is no row of curve.csv, an entry that does not read.
    """
    out = Path(out)
    if not out.is_dir():
        raise ResultFileError(out, "not a curve directory (it does not exist)" if not out.exists()
                              else "not a curve directory (a file)")
    doc = _events_doc(out)
    events_path = out / "events.json"
    raw = {}
    for k, v in doc["raw"].items():
        if not isinstance(v, str):
            raise ResultFileError(events_path, f"raw[{k!r}] is a {type(v).__name__}, not a path")
        raw[k] = (out / v).resolve()
    curve_path = out / "curve.csv"
    table = {c: [] for c in CURVE_COLUMNS}
    for number, row in _rows(curve_path, CURVE_COLUMNS, "the curve's points, written before events.json"):
        for c in CURVE_COLUMNS:
            table[c].append(_number(curve_path, number, row, c, float if c in ("V", "amplitude") else int))
    n = len(table["V"])
    mult = [[] for _ in range(n)]
    mult_path = out / "multipliers.csv"
    for number, row in _rows(mult_path, MULTIPLIER_COLUMNS, "the Floquet multipliers, written with curve.csv"):
        i = _number(mult_path, number, row, "index", int)
        if not 0 <= i < n:
            points = f"{n} points, indices 0..{n - 1}" if n else "no points"
            raise ResultFileError(mult_path, f"line {number}: index {i} is no point of curve.csv ({points}): "
                                             f"curve.csv is cut short, or the two files are of different runs")
        mult[i].append(complex(_number(mult_path, number, row, "re"), _number(mult_path, number, row, "im")))
    curve = ResonanceCurve(doc["model"], doc["parameters"], np.array(table["V"], float),
                           np.array(table["amplitude"], float), np.array(table["stable"], bool),
                           np.array(table["branch"], int), np.array(table["point"], int),
                           [np.array(x, complex) for x in mult], [], raw, np.array(table["piece"], int))
    events = _records(events_path, doc, "events", Event)
    for k, e in enumerate(events):
        if isinstance(e.index, bool) or not isinstance(e.index, int) or not 0 <= e.index < n:
            raise ResultFileError(events_path, f"events[{k}] ({e.type} at V = {e.V}) has index {e.index!r}, "
                                               f"no point of curve.csv ({n} points): the files do not belong together")
    return curve.with_events(events,
                             _records(events_path, doc, "rejected", RejectedLabel),
                             _records(events_path, doc, "unresolved", Unresolved))


def is_finished(out: Path, request: dict) -> bool:
    """Whether `out` holds a finished case of `request` (its events.json records it)."""
    try:
        return json.loads((out / "events.json").read_text()).get("request") == request
    except (OSError, ValueError):
        return False
