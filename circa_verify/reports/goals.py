"""Goal reachability as text, JSON and CI annotations (issue 12, item 7).

Renderers only (STYLE.md, habit 1): everything here is in the
:class:`~circa_verify.results.GoalReport` a verified verdict carries. The
run into the goal region is printed as a counterexample is (numbered steps
from an initial state; :func:`circa_verify.reports.text.run_lines`) and
written as a trace's steps are (:mod:`circa_verify.language.trace_json`).
Goal reachability is never part of the verdict: in SARIF it is a ``note``,
in JUnit a property of the passing test case.
"""

from __future__ import annotations

from typing import Any

from ..language.model import Plan
from ..language.trace_json import step_data
from ..results import GoalReport

__all__ = ["goal_summary", "goal_data", "goal_heading"]


def goal_heading(report: GoalReport) -> str:
    """One line: the goal and whether it is reachable."""
    goal = " ".join(report.goals)
    where = {"latency": "in the latency plan graph", "zone": "in the exact semantics"}.get(report.engine, "")
    if report.reachable:
        count = len(report.steps)
        how = "in an initial state" if count == 0 else f"in {count} step" + ("" if count == 1 else "s")
        return f"Goal {goal}: reachable under this controller {where}, {how}"
    text = f"Goal {goal}: NOT reachable under this controller {where}"
    if report.unmet:
        text += "; no reachable state satisfies " + " ".join(report.unmet)
    else:
        text += "; each goal literal holds in some reachable state, never all at once"
    return text


def goal_summary(plan: Plan, report: GoalReport, run_lines) -> list[str]:
    """The text section printed after a verified verdict (``run_lines``:
    the trace printer's step lines)."""
    lines = [goal_heading(report) + (":" if report.reachable and report.steps else "")]
    if report.reachable and report.steps:
        lines.extend(run_lines(plan, report.initial or (), report.initial_rule, report.steps))
    return lines


def goal_data(report: GoalReport) -> dict[str, Any]:
    """``{"reachable", "unmet", "run", ...}``: the ``goals`` member of the
    JSON verdict (times exact strings, as in a trace)."""
    return {
        "goals": list(report.goals),
        "engine": report.engine,
        "reachable": report.reachable,
        "unmet": list(report.unmet),
        "initial": None if report.initial is None else dict(report.initial),
        "initial_rule": report.initial_rule,
        "run": [step_data(k, step) for k, step in enumerate(report.steps, start=1)],
    }
