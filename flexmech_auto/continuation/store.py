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


def write_multipliers_csv(curve: ResonanceCurve, path: Path) -> None:
    """``multipliers.csv``: every point's Floquet multipliers (fort.9), one row each:
    index (into curve.csv), k (AUTO's order, 1 = the trivial one), re, im."""
    lines = ["index,k,re,im"]
    for i, m in enumerate(curve.multipliers):
        lines += [f"{i},{k},{z.real!r},{z.imag!r}" for k, z in enumerate(np.asarray(m, complex).tolist(), start=1)]
    Path(path).write_text("\n".join(lines) + "\n")


def load_curve(out: str | os.PathLike) -> ResonanceCurve:
    """A finished curve back from its directory: points from curve.csv, multipliers from
    multipliers.csv, events, rejected labels and unresolved changes from events.json
    (written last)."""
    out = Path(out)
    doc = json.loads((out / "events.json").read_text())
    raw = {k: (out / v).resolve() for k, v in doc["raw"].items()}
    table = np.genfromtxt(out / "curve.csv", delimiter=",", names=True, ndmin=1)
    n = len(table)
    mult = [[] for _ in range(n)]
    m = np.genfromtxt(out / "multipliers.csv", delimiter=",", names=True, ndmin=1)
    for i, re, im in zip(m["index"].astype(int).tolist(), m["re"].tolist(), m["im"].tolist()):
        mult[i].append(complex(re, im))
    curve = ResonanceCurve(doc["model"], doc["parameters"], table["V"].astype(float), table["amplitude"].astype(float),
                           table["stable"].astype(bool), table["branch"].astype(int), table["point"].astype(int),
                           [np.array(x, complex) for x in mult], [], raw, table["piece"].astype(int))
    return curve.with_events([Event.from_dict(e) for e in doc["events"]],
                             [RejectedLabel.from_dict(r) for r in doc.get("rejected", [])],
                             [Unresolved.from_dict(u) for u in doc.get("unresolved", [])])


def is_finished(out: Path, request: dict) -> bool:
    """Whether `out` holds a finished case of `request` (its events.json records it)."""
    try:
        return json.loads((out / "events.json").read_text()).get("request") == request
    except (OSError, ValueError):
        return False
