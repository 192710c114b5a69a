"""Verdicts as CI reports: SARIF 2.1.0 for code scanning, JUnit XML for test views.

Renderers only (STYLE.md, habit 1): they read :class:`~circa_verify.results.Verdict`
objects and the model's source spans, and compute nothing. One SARIF result
per violation, located at the domain line of the transition at fault or the
plan line of the rule at fault, with the counterexample trace (as the text
renderer prints it) in its message and as a code flow; one JUnit test case
per plan, a violation being a ``<failure>`` that carries the trace. Goal
reachability of a verified plan (issue 12, item 7) is never a failure: a
SARIF result of level ``note``, JUnit properties of the passing test case.

A merge gate must not lose a plan: a plan that could not be read (bad input,
exit 2) and a plan without a controller for which the planner found none
(exit 1) are reported too, as :class:`Problem` entries: a SARIF result
located at the error (or at the domain line of the transition nothing could
preempt), a JUnit ``<error>`` or ``<failure>``; so is a plan whose search
stopped at a resource limit (exit 4, an error: no verdict).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Sequence

from .._version import __version__
from ..language.errors import InputError
from ..language.model import Plan, SourceLocation
from ..results import REASON_KINDS, Trace, TraceStep, Verdict
from ..semantics.budget import ResourceLimitReached
from ..language.times import exact_text, format_time
from .goals import goal_heading
from .slack import margin_failure, slack_data, slack_line
from .text import render_verdict

__all__ = ["render_sarif", "render_junit", "SARIF_SCHEMA_URI", "SARIF_RULES", "trace_text", "Problem",
           "input_problem", "limit_problem", "no_plan_problem"]

SARIF_SCHEMA_URI = "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json"
TOOL_NAME = "circa-verify"
TOOL_URI = "https://pypi.org/project/circa-verify/"

#: One SARIF reporting rule per reason kind (results.REASON_KINDS).
SARIF_RULES: dict[str, tuple[str, str, str]] = {
    "missed-preemption": (
        "MissedPreemption",
        "A transition to failure is not preempted",
        "In the plan graph of SEMANTICS.md section 4, D_max(S) is not < L_min(t, S) for a transition t "
        "that leads to FAILURE: the controller may not act before t can fire.",
    ),
    "deadline": (
        "DeadlineMissed",
        "A transition to failure can fire before the controller acts",
        "In the exact semantics (SEMANTICS.md section 3) a run reaches FAILURE through a transition whose "
        "clock reached its MIN-DELAY before any action preempted it.",
    ),
    "inappropriate-action": (
        "InappropriateAction",
        "An action takes effect where its precondition is false",
        "An action (or a ghost: an action started on an earlier snapshot) lands in a state where its "
        "precondition does not hold, which sends the world to FAILURE (seed, 'Ghosting').",
    ),
    "ambiguous": (
        "AmbiguousController",
        "Two rules with different actions both hold in a reachable state",
        "The controller is not a function of the state there: the RTS would run whichever TAP it tests first "
        "(SEMANTICS.md section 2).",
    ),
    "failure-outcome": (
        "FailureReachable",
        "An unpreempted transition leads to failure",
        "A transition with the outcome failure can fire in a reachable state.",
    ),
}

#: SARIF rules for plans that give no verdict (:class:`Problem`).
PROBLEM_RULES: dict[str, tuple[str, str, str]] = {
    "input-error": (
        "BadInput",
        "A domain or plan file could not be read",
        "The file has a syntax or semantic error (INTERFACE.md sections 1 and 2): nothing was verified.",
    ),
    "resource-limit": (
        "ResourceLimit",
        "The search stopped at a resource limit",
        "The search passed --max-memory or --timeout (INTERFACE.md section 3): nothing was decided, and the "
        "message says how far it got and what might answer instead.",
    ),
    "no-plan": (
        "NoPlanFound",
        "The planner found no controller",
        "The plan has no controller and the planner found none (seed, 'Dynamic Abstraction Planning'): "
        "the reason names the state and the transition to failure that nothing could preempt.",
    ),
}

PROBLEM_KINDS = tuple(PROBLEM_RULES)
#: The SARIF rule of the goal note (level ``note``: never a failure).
GOAL_RULE: tuple[str, str, str] = (
    "GoalReachability",
    "Whether a state satisfying the domain's GOALS is reachable under a verified controller",
    "Informational (seed: the planner drives the system towards the goal propositions): the plan is "
    "verified; the note says whether the goal is reachable and which goal literals no reachable state satisfies.",
)
#: The SARIF rules of a verified plan's tightest preemption (issue 14,
#: item 2): a ``note`` (``slack``), or an ``error`` (``min-margin``) when it
#: is below ``--min-margin``. Every verified plan's tightest preemption is
#: also in the run's ``properties.slack`` (one entry per plan).
SLACK_RULES: dict[str, tuple[str, str, str]] = {
    "slack": (
        "PreemptionSlack",
        "The tightest preemption slack of a verified plan",
        "Informational: the plan is verified; the note gives the smallest time to spare by which the controller "
        "preempts a transition to failure (L_min - D_max, or MIN-DELAY - sup x_t under the zone engine), with the "
        "transition and the node, so a change that eats the margin shows in review.",
    ),
    "min-margin": (
        "MarginTooSmall",
        "A verified plan's tightest preemption slack is below --min-margin",
        "The plan is verified, but the controller preempts a transition to failure with less time to spare "
        "than --min-margin asks: a change that eats the margin would make it fail.",
    ),
}
_RULE_IDS = {kind: f"circa/{kind}" for kind in REASON_KINDS + PROBLEM_KINDS + ("goal",) + tuple(SLACK_RULES)}


@dataclass(frozen=True)
class Problem:
    """A plan that gave no verdict: ``kind`` is ``input-error`` (exit 2),
    ``resource-limit`` (exit 4) or ``no-plan`` (exit 1); ``span`` locates it when known; ``text`` is what
    the command printed for it."""

    path: str
    kind: str
    message: str
    text: str
    span: SourceLocation | None = None

    def __post_init__(self) -> None:
        if self.kind not in PROBLEM_RULES:
            raise ValueError(f"unknown problem kind {self.kind!r}")


def input_problem(path: str, error: InputError) -> Problem:
    """A plan (or its domain) that could not be read: located where the
    error says."""
    return Problem(path, "input-error", error.message, error.render(), error.location)


def limit_problem(path: str, stop: ResourceLimitReached) -> Problem:
    """A plan whose search stopped at a resource limit (exit 4): no verdict."""
    return Problem(path, "resource-limit", stop.render().splitlines()[0], stop.render())


def no_plan_problem(plan: Plan, message: str, text: str, transition: str | None) -> Problem:
    """A plan without a controller for which none was found: located at the
    domain line of the transition nothing could preempt, else at the plan."""
    span = None
    if transition:
        try:
            span = plan.domain.transition(transition).span
        except KeyError:
            span = None
    return Problem(plan.path, "no-plan", message, text, span or plan.span_of("domain"))


# -- shared pieces ------------------------------------------------------------------

def trace_text(plan: Plan, verdict: Verdict) -> str:
    """The verdict as the text renderer prints it (the trace included)."""
    return render_verdict(plan, verdict, "text").rstrip("\n")


def _uri(path: str, base: str) -> str:
    """A repository-relative URI (forward slashes) when the file lies under
    ``base``, else an absolute ``file://`` URI."""
    absolute = os.path.abspath(path)
    try:
        relative = os.path.relpath(absolute, base)
    except ValueError:
        relative = None
    if relative is not None and not relative.startswith(".."):
        return Path(relative).as_posix()
    return Path(absolute).as_uri()


def _fault_spans(plan: Plan, trace: Trace | None) -> tuple[SourceLocation | None, list[tuple[SourceLocation, str]]]:
    """The primary location of a violation and related ones (with labels).

    Ambiguity and inappropriate actions are the controller's fault: the plan
    line of the rule. Deadlines, missed preemptions and failure outcomes are
    located at the domain line of the transition that goes to failure, with
    the rules involved as related locations.
    """
    related: list[tuple[SourceLocation, str]] = []
    rule_spans = {rule.index: rule.span for rule in plan.iter_rules()}
    if trace is None:
        return plan.span_of("controller"), related
    reason = trace.reason
    transition_span = None
    if reason.transition:
        try:
            transition_span = plan.domain.transition(reason.transition).span
        except KeyError:
            transition_span = None
    rules_at_fault = [(i, rule_spans.get(i)) for i in reason.rules]
    primary: SourceLocation | None
    if reason.kind in ("ambiguous", "inappropriate-action") and rules_at_fault and rules_at_fault[0][1] is not None:
        primary = rules_at_fault[0][1]
        for i, span in rules_at_fault[1:]:
            if span is not None:
                related.append((span, f"rule {i}"))
        if transition_span is not None:
            related.append((transition_span, f"{reason.transition} (its precondition)"))
    else:
        primary = transition_span
        for i, span in rules_at_fault:
            if span is not None:
                related.append((span, f"rule {i}"))
        if primary is None and rules_at_fault and rules_at_fault[0][1] is not None:
            primary = rules_at_fault[0][1]
    if primary is None:
        primary = plan.span_of("controller") or plan.span_of("domain")
    return primary, related


def _artifact(path: str, base: str) -> dict[str, Any]:
    uri = _uri(path, base)
    artifact: dict[str, Any] = {"uri": uri}
    if not uri.startswith("file:"):
        artifact["uriBaseId"] = "SRCROOT"
    return artifact


def _physical(span: SourceLocation | None, fallback_path: str, base: str) -> dict[str, Any]:
    if span is None:
        return {"artifactLocation": _artifact(fallback_path, base), "region": {"startLine": 1}}
    return {"artifactLocation": _artifact(span.path, base),
            "region": {"startLine": max(1, span.line), "startColumn": max(1, span.column)}}


def _step_text(number: int, step: TraceStep) -> str:
    delay = "" if step.delay is None else f"after {format_time(step.delay)}: "
    if step.state is None:
        target = "FAILURE"
    else:
        target = ", ".join(f"{f} {old} -> {new}" for f, old, new in step.changed) or "no change"
    return f"{number}. {delay}{step.transition} ({step.kind}) -> {target}"


def _code_flow(plan: Plan, trace: Trace, base: str) -> dict[str, Any]:
    locations = []
    initial = ", ".join(f"{f}={v}" for f, v in trace.initial)
    start_span = plan.domain.features[0].span if plan.domain.features else None
    locations.append({"location": {"physicalLocation": _physical(start_span, plan.domain.path, base),
                                   "message": {"text": f"0. initial state {initial}"}},
                      "nestingLevel": 0, "executionOrder": 0})
    for number, step in enumerate(trace.steps, 1):
        try:
            span = plan.domain.transition(step.transition).span
        except KeyError:
            span = None
        locations.append({"location": {"physicalLocation": _physical(span, plan.domain.path, base),
                                       "message": {"text": _step_text(number, step)}},
                          "nestingLevel": 0, "executionOrder": number})
    return {"message": {"text": trace.reason.message},
            "threadFlows": [{"locations": locations}]}


# -- SARIF -----------------------------------------------------------------------------

def render_sarif(items: Sequence[tuple[Plan, Verdict]], *, base: str | None = None,
                 problems: Sequence[Problem] = (), min_margin: Fraction | None = None) -> str:
    """One SARIF 2.1.0 log with one run: the tool, its rules (one per reason
    kind, and one per kind of :class:`Problem`), one result per violation and
    one per problem, one per verified plan below ``min_margin``; the run's
    ``properties.slack`` lists each verified plan's tightest preemption
    (the JSON ``slack`` object, with its ``plan``). Paths are relative to ``base``
    (default: the current directory, the repository root in CI)."""
    root = os.path.abspath(base or os.getcwd())
    kinds = list(REASON_KINDS + PROBLEM_KINDS) + ["goal"] + list(SLACK_RULES)
    descriptions = {**SARIF_RULES, **PROBLEM_RULES, "goal": GOAL_RULE, **SLACK_RULES}
    rules = []
    for kind in kinds:
        name, short, full = descriptions[kind]
        rules.append({
            "id": _RULE_IDS[kind],
            "name": name,
            "shortDescription": {"text": short},
            "fullDescription": {"text": full},
            "defaultConfiguration": {"level": "note" if kind in ("goal", "slack") else "error"},
            "properties": {"tags": ["real-time", "verification", "circa"]},
        })
    results = []
    slacks: list[dict[str, Any]] = []   # the run's property: each verified plan's tightest preemption
    artifacts: dict[str, int] = {}
    artifact_list: list[dict[str, Any]] = []

    def artifact_index(path: str) -> None:
        uri = _uri(path, root)
        if uri not in artifacts:
            artifacts[uri] = len(artifact_list)
            artifact_list.append({"location": _artifact(path, root)})

    for plan, verdict in items:
        artifact_index(plan.path)
        artifact_index(plan.domain.path)
        if verdict.verified:
            if verdict.goals is not None:
                results.append(_goal_result(plan, verdict, kinds.index("goal"), root))
            if verdict.slack is not None:
                slacks.append({"plan": _uri(plan.path, root), **slack_data(verdict.slack)})
            if verdict.below_margin(min_margin):
                results.append(_margin_result(plan, verdict, kinds.index("min-margin"), root, min_margin))
            elif verdict.slack is not None:
                results.append(_margin_result(plan, verdict, kinds.index("slack"), root, None))
            continue
        trace = verdict.trace
        kind = trace.reason.kind if trace is not None else "failure-outcome"
        primary, related = _fault_spans(plan, trace)
        summary = trace.reason.message if trace is not None else "violation"
        text = f"{plan.path}: {summary}\n\n{trace_text(plan, verdict)}"
        result: dict[str, Any] = {
            "ruleId": _RULE_IDS[kind],
            "ruleIndex": kinds.index(kind),
            "level": "error",
            "message": {"text": text},
            "locations": [{"physicalLocation": _physical(primary, plan.path, root)}],
            "partialFingerprints": {
                "circaViolation/v1": hashlib.sha256(
                    "\0".join([_uri(plan.path, root), kind, (trace.reason.transition or "") if trace else "",
                               ",".join(map(str, trace.reason.rules)) if trace else ""]).encode()).hexdigest(),
            },
            "properties": {"engine": verdict.engine, "plan": _uri(plan.path, root), **_route(verdict)},
        }
        if related:
            result["relatedLocations"] = [
                {"id": k + 1, "physicalLocation": _physical(span, plan.path, root), "message": {"text": label}}
                for k, (span, label) in enumerate(related)]
        if trace is not None and trace.steps:
            result["codeFlows"] = [_code_flow(plan, trace, root)]
        results.append(result)
    for problem in problems:
        artifact_index(problem.path)
        if problem.span is not None and problem.span.path != problem.path:
            artifact_index(problem.span.path)
        results.append({
            "ruleId": _RULE_IDS[problem.kind],
            "ruleIndex": kinds.index(problem.kind),
            "level": "error",
            "message": {"text": f"{problem.path}: {problem.message}\n\n{problem.text}"},
            "locations": [{"physicalLocation": _physical(problem.span, problem.path, root)}],
            "partialFingerprints": {
                "circaProblem/v1": hashlib.sha256(
                    "\0".join([_uri(problem.path, root), problem.kind, problem.message]).encode()).hexdigest(),
            },
            "properties": {"plan": _uri(problem.path, root)},
        })
    unread = [p for p in problems if p.kind in ("input-error", "resource-limit")]
    invocation: dict[str, Any] = {"executionSuccessful": not unread}
    if unread:
        invocation["toolExecutionNotifications"] = [
            {"level": "error", "message": {"text": p.text},
             "locations": [{"physicalLocation": _physical(p.span, p.path, root)}]} for p in unread]
    log = {
        "$schema": SARIF_SCHEMA_URI,
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {
                "name": TOOL_NAME,
                "version": __version__,
                "semanticVersion": __version__,
                "informationUri": TOOL_URI,
                "rules": rules,
            }},
            "originalUriBaseIds": {"SRCROOT": {"uri": Path(root).as_uri() + "/"}},
            "artifacts": artifact_list,
            "invocations": [invocation],
            "columnKind": "unicodeCodePoints",
            "results": results,
            "properties": {"slack": slacks},
        }],
    }
    return json.dumps(log, indent=2, ensure_ascii=False) + "\n"


def _goal_result(plan: Plan, verdict: Verdict, index: int, root: str) -> dict[str, Any]:
    """The ``note`` of a verified plan's goal reachability, at its domain's GOALS line."""
    report = verdict.goals
    span = plan.domain.goals[0].span if plan.domain.goals else None
    return {
        "ruleId": _RULE_IDS["goal"],
        "ruleIndex": index,
        "level": "note",
        "message": {"text": f"{plan.path}: {goal_heading(report)}"},
        "locations": [{"physicalLocation": _physical(span, plan.domain.path, root)}],
        "properties": {"engine": verdict.engine, "plan": _uri(plan.path, root), "reachable": report.reachable,
                       "unmet": list(report.unmet), **_route(verdict)},
    }


def _margin_result(plan: Plan, verdict: Verdict, index: int, root: str, min_margin: Fraction | None) -> dict[str, Any]:
    """A verified plan's tightest preemption, at the domain line of the
    transition preempted: an ``error`` when it is below ``min_margin``, else
    (``min_margin`` None) a ``note``."""
    slack = verdict.slack
    span = plan.domain.transition(slack.transition).span
    kind = "slack" if min_margin is None else "min-margin"
    text = slack_line(plan, verdict) if min_margin is None else \
        f"{margin_failure(verdict, min_margin)}\n\n{slack_line(plan, verdict)}"
    return {
        "ruleId": _RULE_IDS[kind],
        "ruleIndex": index,
        "level": "note" if min_margin is None else "error",
        "message": {"text": f"{plan.path}: {text}"},
        "locations": [{"physicalLocation": _physical(span, plan.domain.path, root)}],
        "partialFingerprints": {
            "circaMargin/v1": hashlib.sha256(
                "\0".join([_uri(plan.path, root), kind, slack.transition]).encode()).hexdigest(),
        },
        "properties": {"engine": verdict.engine, "plan": _uri(plan.path, root), "slack": slack_data(slack),
                       **_route(verdict)},
    }


def _route(verdict: Verdict) -> dict[str, str]:
    """The route of engine ``exact`` that answered, as a property (none for the other engines)."""
    return {} if verdict.route is None else {"route": verdict.route}


# -- JUnit XML -----------------------------------------------------------------------

def _seconds(verdict: Verdict) -> str:
    value = verdict.stats.get("seconds") if isinstance(verdict.stats, dict) else None
    if isinstance(value, (int, float)) and value >= 0:
        return f"{value:.3f}"
    return "0"


_XML_ILLEGAL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f]")


def _xml_text(text: str) -> str:
    return _XML_ILLEGAL.sub("?", text)


def render_junit(items: Sequence[tuple[Plan, Verdict]], *, suite: str = "circa-verify",
                 problems: Sequence[Problem] = (), min_margin: Fraction | None = None) -> str:
    """One ``<testsuites>`` holding one ``<testsuite>`` with one
    ``<testcase>`` per plan; a violation is a ``<failure>`` whose ``message``
    is the reason and whose text is the trace; a plan that could not be read
    is an ``<error>``, a plan for which no controller was found a
    ``<failure>``. A verified plan's tightest preemption is a ``<property>``
    (``slack``, ``slack-transition``, ``slack-node``); below ``min_margin``
    the plan is a ``<failure>`` of type ``min-margin``."""
    failures = sum(1 for _, verdict in items if not verdict.verified or verdict.below_margin(min_margin))
    failures += sum(1 for p in problems if p.kind == "no-plan")
    errors = sum(1 for p in problems if p.kind in ("input-error", "resource-limit"))
    tests = len(items) + len(problems)
    total = sum(float(_seconds(verdict)) for _, verdict in items)
    root = ET.Element("testsuites", name=suite, tests=str(tests), failures=str(failures), errors=str(errors),
                      time=f"{total:.3f}")
    testsuite = ET.SubElement(root, "testsuite", name=suite, tests=str(tests), failures=str(failures),
                              errors=str(errors), skipped="0", time=f"{total:.3f}")
    properties = ET.SubElement(testsuite, "properties")
    ET.SubElement(properties, "property", name="tool", value=f"{TOOL_NAME} {__version__}")
    for plan, verdict in items:
        case = ET.SubElement(testsuite, "testcase", name=plan.path, classname=f"{suite}.{verdict.engine}",
                             file=plan.path, time=_seconds(verdict))
        text = trace_text(plan, verdict)
        properties_of_case = None
        if verdict.route is not None:
            properties_of_case = ET.SubElement(case, "properties")
            ET.SubElement(properties_of_case, "property", name="route", value=verdict.route)
        if not verdict.verified:
            trace = verdict.trace
            message = trace.reason.message if trace is not None else "violation"
            kind = trace.reason.kind if trace is not None else "violation"
            failure = ET.SubElement(case, "failure", message=_xml_text(message), type=kind)
            failure.text = _xml_text(text) + "\n"
        else:
            if verdict.goals is not None:
                goal = properties_of_case if properties_of_case is not None else ET.SubElement(case, "properties")
                properties_of_case = goal
                ET.SubElement(goal, "property", name="goal-reachable", value=str(verdict.goals.reachable).lower())
                ET.SubElement(goal, "property", name="goal-unmet", value=_xml_text(" ".join(verdict.goals.unmet)))
            if verdict.slack is not None:
                held = properties_of_case if properties_of_case is not None else ET.SubElement(case, "properties")
                ET.SubElement(held, "property", name="slack", value=exact_text(verdict.slack.value))
                ET.SubElement(held, "property", name="slack-transition", value=verdict.slack.transition)
                ET.SubElement(held, "property", name="slack-node", value=_xml_text(verdict.slack.node))
            if verdict.below_margin(min_margin):
                message = margin_failure(verdict, min_margin)
                failure = ET.SubElement(case, "failure", message=_xml_text(message), type="min-margin")
                failure.text = _xml_text(text) + "\n"
            out = ET.SubElement(case, "system-out")
            out.text = _xml_text(text) + "\n"
    for problem in problems:
        case = ET.SubElement(testsuite, "testcase", name=problem.path, classname=f"{suite}.{problem.kind}",
                             file=problem.path, time="0")
        if problem.span is not None:
            case.set("line", str(problem.span.line))
        tag = "failure" if problem.kind == "no-plan" else "error"
        element = ET.SubElement(case, tag, message=_xml_text(problem.message), type=problem.kind)
        element.text = _xml_text(problem.text) + "\n"
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
