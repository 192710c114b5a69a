"""Verdicts and counterexample traces as text and JSON (INTERFACE.md s. 3).

Renderers never compute (STYLE.md, habit 1): everything printed here is in
the :class:`~circa_verify.results.Verdict` an engine returned. The same
functions serve both engines: a zone-engine step carries the exact delay
before it, a latency-engine step its delay bounds only.

Text: numbered steps from an initial state, each with the transition, its
kind and timing, the features that changed, the rule (and pending ghost)
after it, and at the end why this is a failure. JSON: the verdict object,
its trace written by :mod:`circa_verify.language.trace_json` (times as
exact strings, ``"29999/1000"``, infinity as ``null``).
"""

from __future__ import annotations

import json
from fractions import Fraction
from typing import Any, Sequence

from ..language.model import Plan
from ..results import Trace, TraceStep, Verdict, json_ready
from ..language.times import format_time
from ..language.trace_json import trace_to_data
from .goals import goal_data, goal_summary
from .slack import margin_data, margin_failure, slack_data, slack_line

__all__ = ["render_verdict", "render_trace", "run_lines", "verdict_to_data", "reason_title", "FORMATS"]

#: the formats this module renders (SARIF and JUnit live in ``ci_formats``)
FORMATS = ("text", "json")

_REASON_TITLES = {
    "missed-preemption": "missed preemption",
    "deadline": "deadline missed",
    "inappropriate-action": "inappropriate action",
    "ambiguous": "ambiguous controller",
    "failure-outcome": "transition to failure",
}


def _rule_text(plan: Plan, rule: int | None) -> str:
    if rule is None:
        return "no rule applies"
    rules = plan.rules or ()
    action = rules[rule].action if rule < len(rules) else "?"
    return f"rule {rule}: {action}"


def _timing_text(step: TraceStep) -> str:
    low = format_time(step.dmin) if step.dmin is not None else "0 s"
    high = format_time(step.dmax)
    return f"{step.kind}, delay in [{low}, {high}]"


def _step_lines(plan: Plan, number: int, step: TraceStep) -> list[str]:
    head = f"  {number}. "
    if step.delay is not None:
        head += f"after {format_time(step.delay)}: "
    head += f"{step.transition} ({_timing_text(step)})"
    if step.dwell is not None or step.dwell_source:
        # a latency counterexample's step out of a node its L_min arithmetic charges
        head += f", after a dwell up to {format_time(step.dwell)} ({step.dwell_source})"
    if step.state is None:
        head += " -> FAILURE"
        lines = [head]
    else:
        if step.changed:
            head += ": " + ", ".join(f"{f} {old} -> {new}" for f, old, new in step.changed)
        else:
            head += ": nothing changes"
        context = _rule_text(plan, step.rule)
        if step.ghost is not None:
            context += f"; ghost pending: {step.ghost}"
        lines = [head + f"  [{context}]"]
    if step.note and step.note not in ("failure-outcome", "inappropriate"):
        lines.append(f"     ({step.note})")
    return lines


#: the longest run of steps that :func:`render_trace` folds when it repeats
FOLD_PERIOD = 6
#: a block is folded when it occurs at least this many times in a row
FOLD_REPEATS = 3


def _repeats(texts: list[str], start: int, period: int) -> int:
    """How many times the block ``texts[start:start + period]`` occurs in a
    row from ``start``."""
    count = 1
    while start + (count + 1) * period <= len(texts) and \
            texts[start + count * period:start + (count + 1) * period] == texts[start:start + period]:
        count += 1
    return count


def render_trace(plan: Plan, trace: Trace, *, fold: bool = True) -> str:
    """The counterexample as numbered text lines (no trailing newline).

    A run that must go round a cycle many times (an event switching rules
    until a deadline passes, say) would print thousands of identical steps:
    with ``fold``, a block of up to :data:`FOLD_PERIOD` steps printed
    identically :data:`FOLD_REPEATS` or more times in a row is printed once,
    followed by a line saying which steps repeat it and how much time they
    take. Nothing is lost: the numbering stays that of the whole run, and
    JSON (``--format json``) lists every step."""
    title = {"latency": "latency bounds", "zone": "exact timed run"}.get(trace.engine, f"{trace.engine} run")
    if trace.engine == "simulate":
        title = "simulated failing run"
    lines = [f"Counterexample ({title}), from an initial state:"]
    lines.extend(run_lines(plan, trace.initial, trace.initial_rule, trace.steps, fold=fold))
    lines.append(f"Why: {_REASON_TITLES.get(trace.reason.kind, trace.reason.kind)}: {trace.reason.message}")
    return "\n".join(lines)


def run_lines(plan: Plan, initial_state: Sequence[tuple[str, str]], initial_rule: int | None,
              steps: Sequence[TraceStep], *, fold: bool = True) -> list[str]:
    """A run's numbered lines: ``0. initial: ...``, then the steps, folded
    as :func:`render_trace` says (a counterexample's, or a run to a goal)."""
    initial = ", ".join(f"{f}={v}" for f, v in initial_state)
    lines = [f"  0. initial: {initial}  [{_rule_text(plan, initial_rule)}]"]
    # each step as printed, but for its number: equal texts read the same
    texts = ["\n".join(_step_lines(plan, 0, step)) for step in steps]
    index = 0
    while index < len(steps):
        best_period, best_count = 1, 1
        if fold:
            for period in range(1, FOLD_PERIOD + 1):
                count = _repeats(texts, index, period)
                if count >= FOLD_REPEATS and count * period > best_count * best_period:
                    best_period, best_count = period, count
        if best_count < FOLD_REPEATS:
            lines.extend(_step_lines(plan, index + 1, steps[index]))
            index += 1
            continue
        block = steps[index:index + best_period]
        for offset, step in enumerate(block):
            lines.extend(_step_lines(plan, index + offset + 1, step))
        first = index + best_period + 1
        last = index + best_count * best_period
        what = "step" if best_period == 1 else f"{best_period} steps"
        summary = f"  {first}-{last}. the {what} above, {best_count - 1} more times"
        delays = [step.delay for step in steps[first - 1:last]]
        if all(delay is not None for delay in delays):
            summary += f" ({format_time(sum(delays, Fraction(0)))} in all)"
        dwells = [step.dwell for step in steps[first - 1:last]]
        if all(dwell is not None for dwell in dwells):   # a latency chain round a cycle
            summary += f" (dwells up to {format_time(sum(dwells, Fraction(0)))} in all)"
        lines.append(summary)
        index = last
    return lines


def _stats_text(verdict: Verdict) -> str:
    stats = verdict.stats
    parts = []
    if stats.get("nodes") is not None:
        parts.append(f"{stats['nodes']} plan-graph nodes")
    if stats.get("arcs") is not None:
        parts.append(f"{stats['arcs']} arcs")
    if stats.get("refinements") is not None:
        count = stats["refinements"]
        parts.append(f"{count} refinement" + ("" if count == 1 else "s"))
    if stats.get("reachable_states") is not None:
        parts.append(f"{stats['reachable_states']} reachable states")
    if stats.get("locations") is not None:
        parts.append(f"{stats['locations']} locations")
    for key in ("zones explored", "zones stored"):
        if stats.get(key) is not None:
            parts.append(f"{stats[key]} {key}")
    if stats.get("seconds") is not None:
        parts.append(f"{stats['seconds']:.3f} s")
    return ", ".join(parts)


#: How the report names the route of engine ``exact`` that answered, and why it is a proof of section 3.
ROUTE_TEXT = {
    "latency-proof": "by the latency engine's proof (SEMANTICS.md s.5: a plan the latency bounds verify is "
                     "verified in the exact semantics)",
    "zone-restricted": "by a zone search cut to the latency counterexample's states (a run there is a run of "
                       "the whole automaton)",
    "zone": "by the whole zone search (the latency bounds did not verify it)",
}


def _engine_text(verdict: Verdict) -> str:
    if verdict.route is None:
        return f"{verdict.engine} engine"
    return f"{verdict.engine} engine, {ROUTE_TEXT[verdict.route]}"


def _render_text(plan: Plan, verdict: Verdict, quiet: bool, min_margin: Fraction | None = None) -> str:
    engine = _engine_text(verdict)
    if verdict.verified:
        below = verdict.below_margin(min_margin)
        line = f"{plan.path}: verified ({engine}): FAILURE is unreachable and no reachable state is ambiguous"
        if quiet:
            if below:
                return f"{plan.path}: MARGIN ({verdict.engine} engine): {margin_failure(verdict, min_margin)}"
            return f"{plan.path}: verified ({engine})"
        details = _stats_text(verdict)
        text = line + (f"\n  ({details})" if details else "")
        if verdict.goals is not None:
            text += "\n" + "\n".join(goal_summary(plan, verdict.goals, run_lines))
        text += "\n" + slack_line(plan, verdict, min_margin)
        if below:
            text += f"\n{plan.path}: MARGIN: {margin_failure(verdict, min_margin)}"
        return text
    trace = verdict.trace
    if trace is None:
        return f"{plan.path}: VIOLATION ({engine})"
    if quiet:
        return f"{plan.path}: VIOLATION ({engine}): {trace.reason.message}"
    return f"{plan.path}: VIOLATION ({engine})\n" + render_trace(plan, trace)


# -- JSON ---------------------------------------------------------------------

def verdict_to_data(plan: Plan, verdict: Verdict, min_margin: Fraction | None = None) -> dict[str, Any]:
    """A verdict as JSON-ready data (``goals`` only for a verified plan of
    a domain with GOALS; ``slack``, a verified plan's tightest preemption
    or null, and ``min_margin`` when asked for: only on verified plans)."""
    data = {
        "plan": str(plan.path),
        "engine": verdict.engine,
        "verdict": "verified" if verdict.verified else "violation",
        "stats": json_ready(dict(verdict.stats)),
        "trace": None if verdict.trace is None else trace_to_data(verdict.trace),
    }
    if verdict.route is not None:
        data["route"] = verdict.route
    if verdict.goals is not None:
        data["goals"] = goal_data(verdict.goals)
    if verdict.verified:   # a counterexample's object keeps its fields (``circa-verify check`` reads it)
        data["slack"] = slack_data(verdict.slack)
        if min_margin is not None:
            data["min_margin"] = margin_data(verdict, min_margin)
    return data


def render_verdict(plan: Plan, verdict: Verdict, fmt: str = "text", *, quiet: bool = False,
                   min_margin: Fraction | None = None) -> str:
    """The verdict as ``text`` or ``json`` (INTERFACE.md section 3).

    ``quiet`` shortens text to one line; JSON is always complete.
    ``min_margin`` (``--min-margin``): a verified plan whose slack is below
    it says so (:meth:`Verdict.below_margin`).
    """
    if fmt == "text":
        return _render_text(plan, verdict, quiet, min_margin)
    if fmt == "json":
        return json.dumps(verdict_to_data(plan, verdict, min_margin), indent=2, sort_keys=True)
    raise ValueError(f"unknown format {fmt!r}; choose one of: {', '.join(FORMATS)}")


def reason_title(kind: str) -> str:
    """How the text report names a reason kind (``missed preemption``),
    for the other renderers (HTML) to say it the same way."""
    return _REASON_TITLES.get(kind, kind)
