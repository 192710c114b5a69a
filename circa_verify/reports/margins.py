"""``circa-verify margin`` as text and as JSON (issue 14, item 1).

Renders a :class:`~circa_verify.results.MarginReport`; computes nothing
(STYLE.md, habit 1). Text: per plan, a table of the parameters (current
value, critical value with units, the verdict at it, the margin, the
method) and, for a failing plan, the repair hints as sentences. JSON: one
object per plan, ``{"plan", "engine", "verdict", "margins": [...], "stats"}``,
times exact (a decimal string when the value has one, else ``"p/q"``).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from ..language.times import exact_decimal, format_time
from ..margins.parameters import HURTING, parameter_label
from ..results import Margin, MarginReport, json_ready

__all__ = ["render_margins", "margins_data", "margin_sentence", "repair_hint", "exact_json"]


def exact_json(value: Fraction | None) -> str | None:
    """A time as JSON: ``"8.5"``, ``"143/70"``, None.

    >>> exact_json(Fraction(17, 2)), exact_json(Fraction(143, 70)), exact_json(None)
    ('8.5', '143/70', None)
    """
    if value is None:
        return None
    text = exact_decimal(value)
    return text if text is not None else f"{value.numerator}/{value.denominator}"


def _time(value: Fraction | None) -> str:
    return "-" if value is None else format_time(value)


def margin_sentence(plan_verdict: str, margin: Margin) -> str | None:
    """The critical value as a sentence a person can act on: a verified
    plan's margin says where it fails, a failing plan's where it verifies
    (a repair hint); the verdict *at* the value says whether the bound is
    reached (``at most``/``at least``) or must be passed (``below``/
    ``above``). None when the verdict never changes.

    >>> margin_sentence("violation", Margin("wcet", "pack", Fraction(10), Fraction(17, 2), "verified", "structure"))
    'verifies if WORST-CASE-EXEC-TIME of pack is at most 8.5 s'
    >>> margin_sentence("verified", Margin("min-delay", "fail", Fraction(30), Fraction(4), "violation", "search"))
    'fails if MIN-DELAY of fail is at most 4 s'
    >>> margin_sentence("verified", Margin("max-delay", "r", Fraction(10), Fraction(12), "violation", "search"))
    'fails if MAX-DELAY of r is at least 12 s'
    """
    if margin.critical is None:
        return None
    verified = plan_verdict == "verified"
    hurts_upwards = HURTING[margin.kind] > 0
    upwards = hurts_upwards if verified else not hurts_upwards   # the way that changes the verdict
    reached = margin.critical_verdict != plan_verdict            # the verdict changes at the value itself
    relation = ("at least" if reached else "above") if upwards else ("at most" if reached else "below")
    return (f"{'fails' if verified else 'verifies'} if {parameter_label(margin.kind, margin.name)} is {relation} "
            f"{format_time(margin.critical)}")


def repair_hint(margin: Margin) -> str | None:
    """The sentence a failing plan's margin gives: ``verifies if
    WORST-CASE-EXEC-TIME of pack-part-in-box is below 8.5 s`` (``at most``
    when the plan verifies at the critical value itself)."""
    return margin_sentence("violation", margin)


def _row(margin: Margin) -> list[str]:
    return [parameter_label(margin.kind, margin.name), format_time(margin.value), _time(margin.critical),
            margin.critical_verdict or "-", _time(margin.margin), margin.method if margin.critical is not None else "-",
            str(margin.verifications)]


def render_margins(report: MarginReport, *, quiet: bool = False) -> str:
    """The text of one plan's margins."""
    count = len(report.margins)
    head = f"{report.plan}: {report.verdict} ({report.engine} engine)"
    if report.verdict == "no plan found":
        return f"{head}: {report.stats.get('why', 'no controller found')}: no margins"
    if report.stats.get("synthesized"):
        head += ", controller synthesized first"
    if quiet:
        changing = [m for m in report.margins if m.critical is not None]
        if not changing:
            return f"{head}: no parameter changes the verdict"
        tightest = min(changing, key=lambda m: m.margin)
        if report.verdict != "verified":
            return f"{head}: nearest repair: {repair_hint(tightest)}"
        return (f"{head}: tightest {parameter_label(tightest.kind, tightest.name)}, critical "
                f"{format_time(tightest.critical)} (margin {format_time(tightest.margin)})")
    way = ("moving each the way that hurts (a MIN-DELAY down, a MAX-DELAY, execution time, test time or "
           "response bound up)" if report.verdict == "verified" else
           "moving each the way that helps (repair hints)")
    lines = [f"{head}: {count} timing parameter{'s' if count != 1 else ''}, all others held, {way}"]
    header = ["parameter", "value", "critical", "verdict at it", "margin", "method", "runs"]
    rows = [header] + [_row(m) for m in report.margins]
    widths = [max(len(row[k]) for row in rows) for k in range(len(header))]
    for k, row in enumerate(rows):
        lines.append("  " + "  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip())
        if k == 0:
            lines.append("  " + "  ".join("-" * width for width in widths))
    unchanged = [m for m in report.margins if m.critical is None]
    for margin in unchanged:
        lines.append(f"  {parameter_label(margin.kind, margin.name)}: never changes the verdict: {margin.note}")
    if report.verdict != "verified":
        hints = [h for h in (repair_hint(m) for m in report.margins) if h]
        if hints:
            lines.append("Repair hints (each alone, all others held):")
            lines += [f"  - {report.plan} {hint}" for hint in hints]
        else:
            lines.append("No single timing parameter repairs this plan within its legal range.")
    stats = report.stats
    lines.append(f"  ({stats.get('verifications', 0)} verifications in {stats.get('seconds', 0):.2f} s, runs: per "
                 f"parameter; structure: from the latency bounds' linear inequalities, search: bisection over "
                 f"exact rationals; each critical value verified at it and on both sides)")
    return "\n".join(lines)


def margins_data(report: MarginReport) -> dict[str, Any]:
    """One plan's margins as JSON-ready data (the schema of
    ``tests/schemas/margin.schema.json``)."""
    return {
        "plan": report.plan,
        "engine": report.engine,
        "verdict": report.verdict,
        "margins": [{
            "kind": m.kind,
            "name": m.name,
            "value": exact_json(m.value),
            "critical": exact_json(m.critical),
            "critical_verdict": m.critical_verdict,
            "margin": exact_json(m.margin),
            "method": m.method,
            "verifications": m.verifications,
            "note": m.note,
            "hint": repair_hint(m) if report.verdict != "verified" else None,
        } for m in report.margins],
        "stats": json_ready(report.stats),
    }
