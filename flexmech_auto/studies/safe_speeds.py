"""The safe speeds of a curve (`flexmech safe-speeds`, `fm.safe_speeds`): the pure
analysis (`analysis.safe_speeds`) over a settled curve, in rpm with a rig (its mapping
from the curve's events.json, or one given) and in V without one; the text, the one-page
figure and ``safe_speeds.json``; and, when asked, the simulated sweeps up and down of
the same equations that confirm it (`analysis.safe_speeds_check`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.resonance import ResonanceCurve
from ..analysis.safe_speeds import END_MEANING, SafeSpeeds, Tolerances, safe_speeds as analyse
from ..analysis.safe_speeds_check import MARGIN_STEPS, check_direction
from ..atomic import write_text_atomic
from ..continuation.rig import model_rig, rig_of
from ..continuation.store import load_curve
from ..progress import Say, sink
from ..runner import AutoInstall

# The simulated sweep's default number of speeds over the curve's range.
DEFAULT_SIMULATED_SPEEDS = 121


@dataclass(frozen=True)
class SafeSpeedsReport:
    """`analysis.safe_speeds.SafeSpeeds` with its curve, the rig mapping (None: in V), the
    simulated checks by direction (empty unless asked), the text and the files written."""

    result: SafeSpeeds
    curve: ResonanceCurve = field(repr=False)
    mapping: object = None
    checks: dict = field(default_factory=dict)
    text: str = ""
    files: tuple = ()

    def plot(self, path, title: str | None = None) -> Path:
        """The one-page figure (`plotting_rig.plot_safe_speeds`) into `path`."""
        from ..plotting_rig import plot_safe_speeds

        return plot_safe_speeds(self.curve, self.result, Path(path), title or _title(self), self.mapping)


def _title(report: SafeSpeedsReport) -> str:
    p = ", ".join(f"{k} = {v:g}" for k, v in report.result.parameters.items() if k != "V")
    return f"Safe speeds of {report.result.model}: {p}"


def speed_text(V: float, mapping=None) -> str:
    """A speed in rpm with V beside it (with a rig), else in V."""
    return f"V = {V:.6f}" if mapping is None else f"{float(mapping.rpm_from_V(V)):.1f} rpm (V = {V:.5f})"


def _amp(a, mapping=None) -> str:
    return "?" if a is None else f"{a:.4f}" if mapping is None else f"{float(mapping.deflection_mm(a)):.3g} mm"


def _transition(t, s, mapping, why: str = "") -> str:
    if t.kind == "jump":
        to = f"to orbit {t.to_orbit} ({_amp(t.amplitude_from, mapping)} -> {_amp(t.amplitude_to, mapping)})" \
            if t.to_orbit is not None else "off the computed orbits (no stable orbit continues there)"
        return f"jump (fold) at {s(t.V)} going {t.direction}, from orbit {t.from_orbit} {to}"
    if t.kind in ("flip", "torus"):
        what = "period-2 (a supercritical flip) or chaotic" if t.kind == "flip" else "quasi-periodic"
        return (f"{t.kind} at {s(t.V)} going {t.direction}: orbit {t.from_orbit} loses stability, the motion turns "
                f"{what}" + (f"; stable orbit(s) {', '.join(map(str, t.coexisting))} beside it" if t.coexisting
                             else ""))
    return f"orbit {t.from_orbit} ends at {s(t.V)} going {t.direction}: {why or 'not at a located event'}"


def _step(st, s) -> str:
    if st.orbit is not None:
        return f"on orbit {st.orbit} from {s(st.V_low)} to {s(st.V_high)}"
    if not st.candidates:
        return f"no stable period-1 orbit from {s(st.V_low)} to {s(st.V_high)}"
    return (f"from {s(st.V_low)} to {s(st.V_high)}: coming off the period-1 orbits, with stable orbit(s) "
            f"{', '.join(map(str, st.candidates))} there, which the motion may take or not (the simulation says)")


def report_text(result: SafeSpeeds, mapping=None, checks: dict | None = None) -> str:
    """The safe speeds in words (Markdown): unsettled changes first, then the safe and
    unsafe ranges, the orbits, their jumps and flips, the hysteresis, the two sweeps, the
    simulated checks."""
    s = lambda V: speed_text(V, mapping)
    lines = [f"# Safe speeds: {result.model}", ""]
    if result.unsettled:
        lines += ["**Not settled** (the curve's stability changes no AUTO run located; the ranges next to them "
                  "are not exact):"] + [f"- {u}" for u in result.unsettled] + [""]
    lines.append("Parameters: " + ", ".join(f"{k} = {v:g}" for k, v in result.parameters.items() if k != "V")
                 + f"; computed from {s(result.V_range[0])} to {s(result.V_range[1])}.")
    lines += ["", "## Where a stable period-1 orbit exists"]
    lines += [f"- {s(r.V_low)} to {s(r.V_high)}: orbit" + ("s " if len(r.orbits) > 1 else " ")
              + ", ".join(map(str, r.orbits)) for r in result.safe] or ["- nowhere on the computed range"]
    lines += ["", "No stable period-1 orbit: " + ("; ".join(f"{s(a)} to {s(b)}" for a, b in result.unsafe)
                                                  or "nowhere on the computed range") + ".", "", "## The orbits"]
    for o in result.orbits:
        lines.append(f"- orbit {o.number}: {s(o.V_low)} to {s(o.V_high)}, amplitude "
                     f"{_amp(o.amplitude_min, mapping)} to {_amp(o.amplitude_max, mapping)}; below: "
                     f"{END_MEANING.get(o.low.kind, o.low.kind)}, above: {END_MEANING.get(o.high.kind, o.high.kind)}")
    why = lambda t: END_MEANING.get((result.orbit(t.from_orbit).high if t.direction == "up" else
                                     result.orbit(t.from_orbit).low).kind, "")
    lines += ["", "## Jumps and flips"] + ([f"- {_transition(t, s, mapping, why(t))}" for t in result.transitions]
                                           or ["- none"])
    lines += ["", "## Hysteresis"]
    lines += [f"- {s(h.V_low)} to {s(h.V_high)}: going up on orbit {h.orbits[0]} until its jump to orbit "
              f"{h.orbits[1]} at {s(h.V_high)}; going down on orbit {h.orbits[1]} until its jump back at "
              f"{s(h.V_low)}" for h in result.hysteresis] or ["- none"]
    for name, title in (("up", "A run-up from rest"), ("down", "A run-down from the top speed")):
        lines += ["", f"## {title}"] + [f"- {_step(st, s)}" for st in result.paths[name]]
    for d, c in (checks or {}).items():
        lines += ["", f"## Simulated sweep {d}",
                  f"- {c.judged} speeds judged ({c.skipped} within {MARGIN_STEPS:g} steps of an orbit's end left "
                  f"out); period-1 where no stable orbit exists: {len(c.outside)}; not period-1 where the sweep is "
                  f"on an orbit: {len(c.off)}" + ("" if c.agrees else "  **disagrees**")]
        lines += [f"- period-1 at {s(v)}, where no stable orbit exists" for v, _ in c.outside[:8]]
        lines += [f"- simulated period {p if p >= 0 else '(failed)'} at {s(v)}, where the sweep is on an orbit"
                  for v, p in c.off[:8]]
        lines += [f"- the jump at {s(V)}: " + ("seen" if ok else "NOT seen") + " in the simulation" for V, ok in c.jumps]
        lines += [f"- past the flip at {s(V)}: " + ("chaotic or quasi-periodic motion (no period up to the "
                                                     "simulation's largest)" if p == 0 else "no bounded motion" if p < 0
                                                     else f"period-{p} motion") for V, p in c.flips]
        if c.undetermined:
            on = [v for v, _, p in c.undetermined if p == 1]
            lines.append(f"- where the curve leaves it open ({len(c.undetermined)} speeds), the motion is period-1 "
                         f"at {len(on)}" + (f" ({s(min(on))} to {s(max(on))})" if on else "") + ", off the period-1 "
                         f"orbits at {len(c.undetermined) - len(on)}")
    return "\n".join(lines) + "\n"


def to_json(result: SafeSpeeds, mapping=None, checks: dict | None = None) -> dict:
    """``safe_speeds.json``: everything of the result as plain data, with rpm beside V."""
    rpm = (lambda V: None) if mapping is None else (lambda V: float(mapping.rpm_from_V(V)))
    sp = lambda V: {"V": V, "rpm": rpm(V)}
    end = lambda e: {"kind": e.kind, **sp(e.V), "amplitude": e.amplitude}
    trans = lambda t: {"direction": t.direction, "kind": t.kind, **sp(t.V), "from": t.from_orbit, "to": t.to_orbit,
                       "amplitude_from": t.amplitude_from, "amplitude_to": t.amplitude_to,
                       "coexisting": list(t.coexisting)}
    return {
        "model": result.model, "parameters": result.parameters, "V_range": list(result.V_range),
        "unsettled": list(result.unsettled), "tolerances": vars(result.tolerances),
        "orbits": [{"number": o.number, "piece": o.piece, "low": end(o.low), "high": end(o.high),
                    "amplitude_min": o.amplitude_min, "amplitude_max": o.amplitude_max} for o in result.orbits],
        "safe": [{"low": sp(r.V_low), "high": sp(r.V_high), "orbits": list(r.orbits)} for r in result.safe],
        "unsafe": [{"low": sp(a), "high": sp(b)} for a, b in result.unsafe],
        "transitions": [trans(t) for t in result.transitions],
        "hysteresis": [{"low": sp(h.V_low), "high": sp(h.V_high), "orbits": list(h.orbits)}
                       for h in result.hysteresis],
        "sweeps": {d: {"met": [trans(t) for t in (result.up if d == "up" else result.down)],
                       "steps": [{"low": sp(st.V_low), "high": sp(st.V_high), "orbit": st.orbit,
                                  "candidates": list(st.candidates)} for st in steps]}
                   for d, steps in result.paths.items()},
        "simulated": {d: {"judged": c.judged, "skipped": c.skipped, "outside": [list(x) for x in c.outside],
                          "off": [list(x) for x in c.off], "jumps": [list(j) for j in c.jumps],
                          "undetermined": [[v, list(k), p] for v, k, p in c.undetermined],
                          "flips": [list(f) for f in c.flips], "agrees": c.agrees}
                      for d, c in (checks or {}).items()},
    }


def simulate_checks(curve: ResonanceCurve, result: SafeSpeeds, out: Path | None, *, speeds=None,
                    turns: int = 200, transient: int = 100, workers: int | None = None, curve_dir=None,
                    install: AutoInstall | None = None, progress: Say | None = None) -> dict:
    """The simulated sweeps up and down over `speeds` (default `DEFAULT_SIMULATED_SPEEDS`
    over the curve's range) of the same equations, each checked against `result`."""
    from ..simulation import compute_simulation, jumps

    lo, hi = result.V_range
    V = np.linspace(lo, hi, DEFAULT_SIMULATED_SPEEDS) if speeds is None else np.asarray(speeds, float)
    values = {k: v for k, v in curve.parameters.items() if k != "V"}
    sim = compute_simulation(curve.model, values, V, out, turns=turns, transient=transient, directions=("up", "down"),
                             workers=workers, curve_dirs=[curve_dir] if curve_dir else [], install=install,
                             progress=progress)
    return {d: check_direction(result, d, sw.V, sw.period, sw.status, jumps(sw)) for d, sw in sim.sweeps.items()}


def safe_speeds(curve, *, rig=None, out: str | os.PathLike | None = None, simulate: bool = False, speeds=None,
                turns: int = 200, transient: int = 100, workers: int | None = None,
                tolerances: Tolerances = Tolerances(), auto_dir: str | os.PathLike | None = None,
                progress=None) -> SafeSpeedsReport:
    """The safe speeds of a settled curve: `curve` is a result directory (``flexmech curve``,
    ``fm.curve(out=...)``), an `api.Curve` or a `ResonanceCurve`.

    In rpm with a rig: `rig` (a file, `physical.Rig` or a mapping) or the one the curve's
    events.json records; in V without.  With `out`, writes ``safe_speeds.md``,
    ``safe_speeds.json`` and ``safe_speeds.png`` there.  With `simulate`, the sweeps up and
    down of the same equations over `speeds` (default 121 over the curve's range; `turns`,
    `transient` per speed) confirm it, into ``out/simulation``.
    """
    from ..physical import RigMapping

    say = sink(progress)
    directory = None
    if isinstance(curve, (str, os.PathLike)):
        directory = Path(curve)
        data = load_curve(directory)
    else:
        data = getattr(curve, "data", curve)
        directory = getattr(curve, "out", None)
    if not isinstance(data, ResonanceCurve):
        raise ValueError(f"safe_speeds takes a curve directory, an fm.Curve or a ResonanceCurve, got "
                         f"{type(curve).__name__}")
    install = AutoInstall.locate(auto_dir) if (simulate or (rig is not None and not isinstance(rig, RigMapping))) \
        else None
    mapping = rig if isinstance(rig, RigMapping) else model_rig(data.model, rig, install) if rig is not None \
        else (rig_of(directory) if directory is not None else None)
    result = analyse(data, tolerances)
    out = None if out is None else Path(out)
    checks = {}
    if simulate:
        checks = simulate_checks(data, result, None if out is None else out / "simulation", speeds=speeds,
                                 turns=turns, transient=transient, workers=workers, curve_dir=directory,
                                 install=install, progress=say)
    text = report_text(result, mapping, checks)
    report = SafeSpeedsReport(result, data, mapping, checks, text)
    files = ()
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_text_atomic(out / "safe_speeds.md", text)
        write_text_atomic(out / "safe_speeds.json", json.dumps(to_json(result, mapping, checks), indent=2) + "\n")
        files = (out / "safe_speeds.md", out / "safe_speeds.json", report.plot(out / "safe_speeds.png"))
    return SafeSpeedsReport(result, data, mapping, checks, text, files)
