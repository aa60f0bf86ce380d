"""The files of a simulation: ``poincare.csv``, ``lyapunov.csv``, ``auto_poincare.csv``
and ``simulation.json`` (`write_simulation_outputs`), each written atomically.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from ..atomic import write_text_atomic
from .points import jumps
from .results import Simulation


def _csv_text(header: list[str], rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def write_simulation_outputs(sim: Simulation, out: Path) -> None:
    """``poincare.csv`` (one row per recorded point: direction, V, turn, the state),
    ``lyapunov.csv`` (one row per speed and direction: the exponent per turn, the period,
    the status), ``auto_poincare.csv`` (the AUTO orbits' points) and ``simulation.json``
    (settings, cost, jumps), each written atomically."""
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for d, sw in sim.sweeps.items():
        R = sw.points.shape[1]
        for k, V in enumerate(sw.V):
            for r in range(R):
                rows.append([d, repr(float(V)), sim.transient + r + 1] + [f"{x:.15g}" for x in sw.points[k, r]])
    write_text_atomic(out / "poincare.csv", _csv_text(["direction", "V", "turn", *sim.state], rows))
    rows = [[d, repr(float(V)), f"{sw.lyapunov[k]:.10g}", int(sw.period[k]), int(sw.status[k])]
            for d, sw in sim.sweeps.items() for k, V in enumerate(sw.V)]
    write_text_atomic(out / "lyapunov.csv",
                      _csv_text(["direction", "V", "lyapunov_per_turn", "period", "status"], rows))
    rows = [[repr(o.V), o.turns, m, "" if o.stable is None else int(o.stable), o.source, o.label]
            + [f"{x:.15g}" for x in o.points[m]] for o in sim.auto for m in range(o.turns)]
    write_text_atomic(out / "auto_poincare.csv",
                      _csv_text(["V", "turns", "point", "stable", "source", "label", *sim.state], rows))
    doc = {
        "model": sim.model, "parameters": sim.parameters, "state": list(sim.state),
        "turns": sim.turns, "transient": sim.transient, "rtol": sim.rtol, "atol": sim.atol,
        "lyapunov_unit": "per crank turn (divide by 2 pi for per unit crank angle)",
        "poincare_section": "u = 0 mod 2 pi (crank angle; oscillator (sin u, cos u) = (0, 1))",
        "integrator": "DOP853 in C on the compiled FUNC (csrc/fm_integrate.c)",
        "start": sim.starts, "seconds": sim.seconds, "cost": sim.stats,
        "jumps": {d: jumps(sw) for d, sw in sim.sweeps.items()},
        "failed": {d: [float(V) for V, s in zip(sw.V, sw.status) if s != 0] for d, sw in sim.sweeps.items()},
        "auto_events": [{"type": e.type, "V": e.V} for e in sim.events],
    }
    write_text_atomic(out / "simulation.json", json.dumps(doc, indent=2) + "\n")
