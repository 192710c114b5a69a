"""``circa-verify sweep`` as text, JSON and CSV (issue 16, item 1).

Renders a :class:`~circa_verify.studies.SweepReport`; computes nothing
(STYLE.md, habit 1). Text: a table, one row per point in grid order (each
parameter's value with its unit, the verdict, the margin, the seconds),
then the counts. JSON: ``{"plan", "engine", "points": [{"params",
"verdict", "margin", "seconds", "message"}], "total", "interrupted",
"stats"}``, times exact (:func:`~circa_verify.reports.margins.exact_json`:
``"36"``, ``"8.5"``, ``"143/70"``). CSV: a header, then one row per point.
"""

from __future__ import annotations

import csv
import io
import json
from typing import Any, Sequence

from ..language.times import format_time
from ..studies import VERDICTS, SweepReport
from .margins import exact_json

__all__ = ["sweep_data", "render_sweep", "render_sweep_json", "render_sweep_csv", "summary_line"]


def summary_line(report: SweepReport) -> str:
    """``11 of 11 points: 5 verified, 6 violations`` (and what else there is)."""
    counts = [f"{report.count(v)} {v}{'s' if v == 'violation' and report.count(v) != 1 else ''}"
              for v in VERDICTS if report.count(v)]
    line = f"{len(report.points)} of {report.total} points: " + (", ".join(counts) if counts else "none answered")
    stored = sum(1 for p in report.points if p.stored)
    if stored and report.stats.get("run") is not None:
        line += f" ({stored} from the store)"
    if report.interrupted:
        line += "; interrupted: the points not listed were not run"
    return line


def sweep_data(report: SweepReport) -> dict[str, Any]:
    """The study as JSON-ready data (module docstring)."""
    return {"plan": report.plan, "engine": report.engine, "parameters": list(report.selectors),
            "points": [{"params": {s: exact_json(v) for s, v in zip(report.selectors, p.values)},
                        "verdict": p.verdict, "margin": exact_json(p.margin),
                        "seconds": None if p.seconds is None else round(p.seconds, 6), "message": p.message}
                       for p in report.points],
            "total": report.total, "interrupted": report.interrupted,
            "stats": {k: v for k, v in report.stats.items()}}


def render_sweep_json(reports: Sequence[SweepReport]) -> str:
    """One object for one study, a list for several (``--report`` of a store)."""
    data = [sweep_data(r) for r in reports]
    return json.dumps(data[0] if len(data) == 1 else data, indent=2)


def render_sweep(report: SweepReport, *, quiet: bool = False) -> str:
    """The study as a table (module docstring); ``quiet``: the summary only."""
    head = f"sweep of {report.plan} under the {report.engine} engine: {summary_line(report)}"
    if quiet:
        return head
    header = [*report.selectors, "verdict", "margin", "seconds"]
    rows = [[*(format_time(v) for v in p.values), p.verdict, "-" if p.margin is None else format_time(p.margin),
             "-" if p.seconds is None else f"{p.seconds:.3f}"]
            + ([p.message] if p.verdict in ("bad input", "internal error") and p.message else [])
            for p in report.points]
    widths = [max(len(str(row[i])) for row in [header, *rows]) for i in range(len(header))]
    lines = [head, "  " + "  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip()]
    for row in rows:
        cells = "  ".join(str(c).ljust(w) for c, w in zip(row, widths))
        lines.append(("  " + cells + ("  " + row[-1] if len(row) > len(header) else "")).rstrip())
    return "\n".join(lines)


def render_sweep_csv(reports: Sequence[SweepReport]) -> str:
    """One row per point: ``plan, engine``, each parameter (exact seconds),
    ``verdict, margin, seconds, message``; several studies share the
    columns of the first one's parameters when they agree, else each
    study's rows follow its own header."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    last_header: list[str] | None = None
    for report in reports:
        header = ["plan", "engine", *report.selectors, "verdict", "margin", "seconds", "message"]
        if header[2:] != (last_header or [])[2:]:
            writer.writerow(header)
            last_header = header
        for p in report.points:
            writer.writerow([report.plan, report.engine, *(exact_json(v) for v in p.values), p.verdict,
                             exact_json(p.margin) or "", "" if p.seconds is None else round(p.seconds, 6),
                             p.message or ""])
    return buffer.getvalue()
