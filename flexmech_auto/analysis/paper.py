"""Computed events next to the paper's: the k-th event of a type along a curve against
the paper's k-th, with the relative error.  The paper's numbers only ever sit in the
`paper_V` column."""

from __future__ import annotations

from dataclasses import dataclass

from ..reference import PaperEvent
from .resonance import ResonanceCurve


@dataclass(frozen=True)
class EventComparison:
    paper: PaperEvent
    computed_V: float | None     # None: the curve has no such event

    @property
    def error(self) -> float | None:
        """computed_V - paper V (signed); None without a computed event."""
        if self.computed_V is None:
            return None
        return self.computed_V - self.paper.V

    @property
    def relative_error(self) -> float | None:
        return relative_error(self.computed_V, self.paper.V)

    def rounds_to_paper(self, margin: float = 0.0) -> bool:
        """Whether the computed speed rounds to the printed one: ``|error| <=`` half a unit in
        the paper's last printed digit (+ `margin`, the computation's own uncertainty)."""
        return self.error is not None and abs(self.error) <= self.paper.rounding_tol + margin


def compare_with_paper(curve: ResonanceCurve, paper_events) -> list[EventComparison]:
    """For each paper event of this curve's (M, R1), the computed event of the same type
    and order along the curve."""
    rows = []
    for p in paper_events:
        if abs(curve.parameters.get("R1", float("nan")) - p.R1) > 1e-12 or abs(curve.parameters.get("M", float("nan")) - p.M) > 1e-12:
            continue
        same = curve.events_of(p.type)
        rows.append(EventComparison(p, same[p.order - 1].V if len(same) >= p.order else None))
    return rows


def csv_and_markdown(csv_columns: list[str], md_columns: list[str], rows: list[tuple[list, list]]) -> tuple[str, str]:
    """(CSV text, Markdown text) of a comparison with the paper: the one renderer of such
    tables, each row as (CSV cells, Markdown cells), already formatted."""
    csv = [",".join(csv_columns)] + [",".join(c) for c, _ in rows]
    md = ["| " + " | ".join(md_columns) + " |", "|" + "---|" * len(md_columns)] + [
        "| " + " | ".join(m) + " |" for _, m in rows]
    return "\n".join(csv) + "\n", "\n".join(md) + "\n"


def relative_error(computed: float | None, paper: float) -> float | None:
    """``abs(computed - paper) / abs(paper)``, None without a computed value."""
    return None if computed is None else abs(computed - paper) / abs(paper)


def comparison_table(rows: list[EventComparison]) -> tuple[str, str]:
    """(CSV text, Markdown text) of the comparison."""
    out = []
    for r in rows:
        p = r.paper
        cv = "" if r.computed_V is None else f"{r.computed_V:.6f}"
        err = "" if r.relative_error is None else f"{r.relative_error:.2e}"
        out.append(([f"{p.M:g}", f"{p.R1:g}", p.type, f"{p.order}", f"{p.V}", cv, err, f'"{p.source}"'],
                    [f"{p.M:g}", f"{p.R1:g}", f"{p.type} #{p.order}", f"{p.V}", cv or "not found", err or "-", p.source]))
    return csv_and_markdown(["M", "R1", "type", "order", "paper_V", "computed_V", "relative_error", "source"],
                            ["M", "R1", "event", "paper V", "computed V", "relative error", "paper source"], out)
