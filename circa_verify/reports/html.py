"""One self-contained HTML page for a whole run (issue 14, item 4).

``circa-verify verify --html FILE`` (and ``simulate``, and the margins of
``margin``) writes one page: a summary table of the plans and their
outcomes, then per plan its verdict, the counterexample as a step table with
the "why" sentence (INTERFACE.md section 3, as the text report prints it),
its timeline (:mod:`circa_verify.reports.timeline`) and the plan graph
(SEMANTICS.md section 4; :mod:`circa_verify.reports.html_graph`) as inline
SVG, the slack and margins (:class:`~circa_verify.results.Slack`,
:class:`~circa_verify.results.Margin`), the certificate's summary, the goal
report, and a bad input's located error. No network, no script, no external
style or font: it reads the same from a CI artifact opened locally, and
prints.

Renderers only (STYLE.md, habit 1): the page shows what the command
computed and collected in :class:`PlanRun` entries; the one thing it derives
is the plan graph to draw (:func:`explicit_plan_graph`, for small domains).
The bytes are the same for the same run except the fields that vary (the
time each search took and when the page was made): ``volatile=False``
leaves them out, for tests and reproducible artifacts.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from html import escape
from typing import Any, Sequence

from .._version import __version__
from ..language.errors import InputError
from ..language.model import Plan
from ..language.times import format_time
from ..results import MarginReport, Slack, Verdict
from ..semantics.plangraph import explicit_plan_graph
from ..simulator.report import SimulationReport
from .ci_formats import Problem
from .goals import goal_heading
from .dot import trace_path
from .html_graph import render_graph_svg
from .margins import margin_sentence
from .html_parts import badge, error_block, page, run_table, table, timeline_figure, verdict_badge, why_paragraph
from .simulation import describe_distributions
from .text import ROUTE_TEXT

__all__ = ["PlanRun", "render_html_report", "render_simulation_html", "render_margin_html", "outcome_of",
           "MAX_GRAPH_STATES", "MAX_GRAPH_NODES"]

#: the plan graph is drawn for domains of at most this many states (it is enumerated)
MAX_GRAPH_STATES = 4096
#: ... and of at most this many nodes (a bigger picture does not read; of a bigger graph, the
#: nodes a latency counterexample goes through are drawn)
MAX_GRAPH_NODES = 60

_MARGIN_KIND_NAMES = {"min-delay": "MIN-DELAY", "max-delay": "MAX-DELAY", "wcet": "WORST-CASE-EXEC-TIME",
                      "test-time": "test time", "response": "response bound"}


@dataclass
class PlanRun:
    """One plan of the run, as the command met it: ``verdict`` (with the
    plan verified), or ``problem`` (bad input, no plan found, a resource
    limit: :class:`~circa_verify.reports.ci_formats.Problem`) with the
    ``error`` of a bad input; ``margins`` from ``circa-verify margin``;
    ``certificate_path`` where its certificate was written, if it was;
    ``notes``: errors about this plan's outputs (a file not written);
    ``min_margin``: ``verify --min-margin``, under which a verified plan's
    slack fails it (``below margin``)."""

    path: str
    plan: Plan | None = None
    verdict: Verdict | None = None
    problem: Problem | None = None
    error: InputError | None = None
    margins: MarginReport | None = None
    certificate_path: str | None = None
    notes: list[InputError] = field(default_factory=list)
    min_margin: Fraction | None = None


def outcome_of(run: PlanRun) -> str:
    """``verified``, ``below margin`` (verified, but its slack is below
    ``--min-margin``), ``violation``, ``bad input``, ``no plan`` or
    ``resource limit``."""
    if run.problem is not None:
        return {"input-error": "bad input", "resource-limit": "resource limit"}.get(run.problem.kind, "no plan")
    if run.verdict is not None:
        if run.verdict.below_margin(run.min_margin):
            return "below margin"
        return "verified" if run.verdict.verified else "violation"
    if run.margins is not None:
        return "verified" if run.margins.verdict == "verified" else "violation"
    raise ValueError(f"{run.path}: a PlanRun holds a verdict, a problem or margins")


def _time(value: Any) -> str:
    return escape(format_time(value)) if value is not None else "&#8212;"


def _slack_text(slack: Slack | None) -> str:
    if slack is None:
        return "&#8212;"
    return f"{_time(slack.value)} (<code>{escape(slack.transition)}</code>)"


def _engine_cell(run: PlanRun) -> tuple[str, str]:
    verdict = run.verdict
    if verdict is None:
        return (escape(run.margins.engine) if run.margins else "&#8212;"), "&#8212;"
    return escape(verdict.engine), escape(verdict.route) if verdict.route else "&#8212;"


def _seconds(run: PlanRun) -> str:
    seconds = run.verdict.stats.get("seconds") if run.verdict is not None else None
    return f'<span class="nowrap">{seconds:.3f} s</span>' if isinstance(seconds, (int, float)) else "&#8212;"


def _detail(run: PlanRun) -> str:
    if run.problem is not None:
        if run.error is not None and run.error.location is not None:
            return f"<code>{escape(str(run.error.location))}</code>: {escape(run.problem.message)}"
        return escape(run.problem.message)
    if run.verdict is not None and run.verdict.trace is not None:
        return escape(run.verdict.trace.reason.message)
    if run.verdict is not None and run.verdict.verified:
        return "FAILURE is unreachable and no reachable state is ambiguous"
    return ""


def _summary(runs: Sequence[PlanRun], volatile: bool) -> str:
    headers = ["plan", "verdict", "engine", "route"] + (["time"] if volatile else []) + ["slack", "detail"]
    rows = []
    for k, run in enumerate(runs):
        engine, route = _engine_cell(run)
        slack = _slack_text(run.verdict.slack) if run.verdict is not None else "&#8212;"
        rows.append([f'<a href="#plan-{k + 1}">{escape(run.path)}</a>', verdict_badge(outcome_of(run)), engine, route]
                    + ([_seconds(run)] if volatile else []) + [slack, _detail(run)])
    counts: dict[str, int] = {}
    for run in runs:
        counts[outcome_of(run)] = counts.get(outcome_of(run), 0) + 1
    tally = ", ".join(f"{n} {word}" for word, n in counts.items())
    return (f'<section aria-labelledby="summary">\n<h2 id="summary">Summary</h2>\n'
            f"<p>{len(runs)} plan{'s' if len(runs) != 1 else ''}: {escape(tally)}.</p>\n"
            + table("The plans of this run and their verdicts", headers, rows, row_header=True) + "\n</section>")


def _stats(verdict: Verdict, volatile: bool) -> str:
    items = [(k, v) for k, v in sorted(verdict.stats.items()) if v is not None and (volatile or k != "seconds")]
    if not items:
        return ""
    rows = [[escape(str(k)), escape(f"{v:.3f}" if isinstance(v, float) else str(v))] for k, v in items]
    return table("The engine's figures", ["figure", "value"], rows, row_header=True, numeric=(1,))


def _certificate(run: PlanRun) -> str:
    cert = run.verdict.certificate if run.verdict is not None else None
    if not cert:
        return ""
    facts = [("engine", escape(str(cert.get("engine", "?")))), ("format", escape(str(cert.get("format", "?"))))]
    for role, entry in sorted((cert.get("files") or {}).items()):
        facts.append((f"{role} file", f"<code>{escape(str(entry.get('path')))}</code>, sha256 "
                                      f"<code>{escape(str(entry.get('sha256')))}</code>"))
    evidence = cert.get("evidence") or {}
    for key, label in (("nodes", "plan-graph nodes"), ("arcs", "arcs"), ("bounds", "preemption bounds"),
                       ("symbolic_states", "symbolic states (zones)")):
        if isinstance(evidence.get(key), list):
            facts.append((label, str(len(evidence[key]))))
    for bound in cert.get("response_bounds") or []:
        facts.append((f"R of rule {bound.get('rule')}", f"{escape(str(bound.get('action')))}: {escape(str(bound.get('R')))} s"
                      + (" (stated)" if bound.get("stated") else "")))
    facts.append(("written to", f"<code>{escape(run.certificate_path)}</code>" if run.certificate_path
                  else "not written (this run named no certificate file)"))
    rows = "".join(f"<dt>{name}</dt><dd>{value}</dd>" for name, value in facts)
    return f'<h4>Certificate</h4>\n<dl class="facts">{rows}</dl>'


def _slack_section(slack: Slack | None) -> str:
    if slack is None:
        return ""
    reading = {"latency": "the smallest L_min(t, S) \u2212 D_max(S) over the plan graph (SEMANTICS.md section 4)",
               "zone": "the smallest MIN-DELAY \u2212 sup x_t over the reachable zones (SEMANTICS.md section 3)"}
    parts = [f"<p>Tightest preemption: slack <strong>{_time(slack.value)}</strong> for "
             f"<code>{escape(slack.transition)}</code> in node <code>{escape(slack.node)}</code>"]
    if slack.lmin is not None and slack.dmax is not None:
        parts.append(f" (L_min = {_time(slack.lmin)}, D_max = {_time(slack.dmax)})")
    parts.append(f'. <span class="note">{escape(reading.get(slack.engine, slack.engine + " engine"))}.</span></p>')
    return "".join(parts)


def _margin_table(report: MarginReport) -> str:
    rows = []
    for m in report.margins:
        kind = _MARGIN_KIND_NAMES.get(m.kind, m.kind)
        critical = "never changes" if m.critical is None else _time(m.critical)
        at = verdict_badge(m.critical_verdict) if m.critical_verdict in ("verified", "violation") else "&#8212;"
        rows.append([escape(kind), f"<code>{escape(m.name)}</code>" if m.name else "&#8212;", _time(m.value), critical,
                     at, escape(margin_sentence(report.verdict, m) or "the verdict never changes"), escape(m.method), escape(m.note)])
    caption = (f"Critical values ({report.engine} engine): each parameter moved alone, the way that "
               + ("hurts, until the plan fails" if report.verdict == "verified" else "helps, until the plan verifies"))
    return table(caption, ["parameter", "of", "value", "critical value", "verdict at it", "reading", "found by", "note"], rows,
                 row_header=True)


def _plan_graph(run: PlanRun, ident: str) -> str:
    plan, verdict = run.plan, run.verdict
    if plan is None or verdict is None or not plan.rules:
        return ""
    states = math.prod(len(f.values) for f in plan.domain.features)
    if states > MAX_GRAPH_STATES:
        return (f"<h4>Plan graph</h4>\n<p class=\"note\">Not drawn: the domain has {states} states (more than "
                f"{MAX_GRAPH_STATES}); <code>--dot FILE</code> writes it for Graphviz.</p>")
    graph = explicit_plan_graph(plan)
    part = ""
    if len(graph.nodes) > MAX_GRAPH_NODES:
        shown = {node for node in trace_path(graph, verdict.trace)[0] if node is not None} \
            if verdict.engine == "latency" and verdict.trace is not None else set()
        if not shown or len(shown) > MAX_GRAPH_NODES:
            return (f"<h4>Plan graph</h4>\n<p class=\"note\">Not drawn: {len(graph.nodes)} nodes (more than "
                    f"{MAX_GRAPH_NODES}); <code>--dot FILE</code> writes it for Graphviz.</p>")
        # a big graph: the nodes the counterexample goes through, and the arcs among them
        part = f": the {len(shown)} of its {len(graph.nodes)} nodes the counterexample goes through"
        graph = dataclasses.replace(graph, nodes=tuple(n for n in graph.nodes if n.id in shown),
                                    arcs=tuple(a for a in graph.arcs if a.source in shown
                                               and (a.target is None or a.target in shown)))
    if verdict.engine == "latency":
        caption = f"Latency plan graph of {plan.path} (SEMANTICS.md section 4){part}" + \
            (", the counterexample drawn thick in dark red" if verdict.trace is not None else "")
        trace = verdict.trace
    else:
        caption = (f"Latency plan graph of {plan.path} (SEMANTICS.md section 4); the {verdict.engine} engine "
                   f"{'verified' if verdict.verified else 'refuted'} this plan: arcs here may be latency pessimism")
        trace = None
    svg = render_graph_svg(graph, trace, ident=ident, caption=caption)
    return (f"<h4>Plan graph</h4>\n<figure>\n<figcaption>{escape(caption)}. Boxes are nodes (their states, rule, "
            f"pending ghost and D_max; a double border marks an initial node); solid arrows are actions and "
            f"temporals, dashed arrows events.</figcaption>\n{svg}\n</figure>")


def _goals(run: PlanRun) -> str:
    goals = run.verdict.goals if run.verdict is not None else None
    if goals is None:
        return ""
    out = [f"<h4>Goals</h4>\n<p>{escape(goal_heading(goals))}.</p>"]
    if goals.reachable and goals.steps:
        out.append(run_table(run.plan, goals.initial or (), goals.initial_rule, goals.steps,
                             "The shortest run into the goal region"))
    return "\n".join(out)


def _plan_section(run: PlanRun, number: int, volatile: bool) -> str:
    ident = f"plan-{number}"
    out = [f'<section aria-labelledby="{ident}">', f'<h2 id="{ident}">{number}. {escape(run.path)} '
           f"{verdict_badge(outcome_of(run))}</h2>"]
    verdict = run.verdict
    if run.problem is not None:
        what = {"bad input": "The plan could not be read: bad input (exit 2).",
                "no plan": "The plan has no controller and the planner found none.",
                "resource limit": "The search stopped at a resource limit: no verdict (exit 4)."}[outcome_of(run)]
        out.append(f"<p>{what}</p>")
        if run.error is not None:
            out.append("<h3>Where the input is wrong</h3>")
            out.append(error_block(run.error))
        else:
            out.append(f"<pre>{escape(run.problem.text)}</pre>")
    if verdict is not None and run.plan is not None:
        engine = f"{verdict.engine} engine" + (f", {ROUTE_TEXT[verdict.route]}" if verdict.route in ROUTE_TEXT else "")
        if verdict.verified:
            out.append(f"<p>Verified ({escape(engine)}): FAILURE is unreachable and no reachable state is ambiguous.</p>")
            if verdict.below_margin(run.min_margin):
                out.append(f"<p><strong>Below the margin:</strong> the tightest preemption slack "
                           f"{_time(verdict.slack.value)} is below <code>--min-margin</code> {_time(run.min_margin)} "
                           f"(exit 1).</p>")
        else:
            out.append(f"<p>Violation ({escape(engine)}).</p>")
        if run.plan.domain is not None:
            out.append(f'<p class="note">Domain <code>{escape(str(run.plan.domain.path))}</code>.</p>')
        trace = verdict.trace
        if trace is not None:
            out.append(f'<h3 id="{ident}-cex">Counterexample</h3>')
            out.append(why_paragraph(trace))
            title = {"latency": "latency bounds", "zone": "exact timed run"}.get(trace.engine, f"{trace.engine} run")
            out.append(run_table(run.plan, trace.initial, trace.initial_rule, trace.steps,
                                 f"The counterexample ({title}), step by step from an initial state"))
            out.append(timeline_figure(trace, run.plan, f"{ident}-timeline"))
    if (verdict is not None and verdict.slack is not None) or run.margins is not None:
        out.append(f'<h3 id="{ident}-margins">Margins</h3>')
        if verdict is not None:
            out.append(_slack_section(verdict.slack))
        if run.margins is not None:
            out.append(_margin_table(run.margins))
    if verdict is not None and run.plan is not None:
        details = [part for part in (_goals(run), _certificate(run), _stats(verdict, volatile),
                                     _plan_graph(run, f"{ident}-graph")) if part]
        if details:
            out.append(f'<h3 id="{ident}-details">Details</h3>')
            out.extend(details)
    if run.notes:
        out.append("<h3>Outputs not written</h3>")
        out.extend(error_block(note) for note in run.notes)
    out.append("</section>")
    return "\n".join(out)


def _header(title: str, command: str | None, volatile: bool) -> list[str]:
    made = f"circa-verify {escape(__version__)}"
    if volatile:
        made += time.strftime(", %Y-%m-%d %H:%M:%S UTC", time.gmtime())
    lines = [f"<header>\n<h1>{escape(title)}</h1>", f'<p class="note">Made by {made}.'
             + (f" Command: <code>{escape(command)}</code>" if command else "") + "</p>\n</header>"]
    return lines


def render_html_report(runs: Sequence[PlanRun], *, command: str | None = None, title: str | None = None,
                       volatile: bool = True) -> str:
    """The page of a ``verify`` (or ``margin``) run: the summary table, then
    a section per plan, in the order the plans were given.

    ``volatile=False`` leaves out the search times and the page's date, so
    the same run makes the same bytes."""
    title = title or f"circa-verify report: {len(runs)} plan{'s' if len(runs) != 1 else ''}"
    body = _header(title, command, volatile) + ["<main>", _summary(runs, volatile)]
    body.extend(_plan_section(run, k, volatile) for k, run in enumerate(runs, 1))
    body.append("</main>")
    return page(title, body)


def render_margin_html(reports: Sequence[MarginReport], plans: Sequence[Plan | None] | None = None, *,
                       command: str | None = None, volatile: bool = True) -> str:
    """The page of ``circa-verify margin``: each plan's verdict and the
    table of its critical values (``plans``, when given, the plan of each
    report, in the same order)."""
    runs = [PlanRun(report.plan, plan=(plans[k] if plans else None), margins=report)
            for k, report in enumerate(reports)]
    return render_html_report(runs, command=command, title=f"circa-verify margins: {len(runs)} "
                              f"plan{'s' if len(runs) != 1 else ''}", volatile=volatile)


def render_simulation_html(report: SimulationReport, plan: Plan | None = None, *, command: str | None = None,
                           volatile: bool = True) -> str:
    """The page of ``circa-verify simulate``: the summary, the worst
    response per TAP against its ``R``, the replay's checks, and each kept
    failing run as a step table with its "why" and timeline."""
    plan = plan or report.plan
    replay = report.replay is not None
    outcome = "failure seen" if report.failed else "no failure seen"
    title = f"circa-verify simulation: {report.plan_path}"
    body = _header(title, command, volatile) + ["<main>", '<section aria-labelledby="summary">',
                                                f'<h2 id="summary">Summary {verdict_badge(outcome)}</h2>']
    if replay:
        body.append(f"<p>Replay of a {escape(report.replay_source or '')} counterexample in the simulated world: "
                    + (f"failure reached at {_time(report.simulated_time)}." if report.failed
                       else "the failure did NOT happen.") + "</p>")
        rows = [[str(c.step), _time(c.time), f"<code>{escape(c.transition)}</code>",
                 badge("verified", "\u2713 OK") if c.ok else badge("violation", "\u2717 NOT POSSIBLE"), escape(c.message)]
                for c in report.replay or ()]
        body.append(table("The replayed steps, as the simulated world checked them",
                          ["step", "time", "transition", "possible", "message"], rows, row_header=True))
    else:
        body.append(f"<p>{report.runs} runs (seed {report.seed}), horizon {_time(report.horizon)} per run, "
                    f"time grid {_time(report.tick)}. " + ("A simulation proves nothing; the engines do."
                                                           if not report.failed else "") + "</p>")
        if report.distributions is not None:
            body.append(f'<p class="note">{escape(describe_distributions(report.distributions))}</p>')
        rows = [["runs", str(report.runs)], ["simulated time", _time(report.simulated_time)],
                ["TAP tests", str(report.tests)]]
        rows += [[escape(f"{kind}s fired" if kind != "ghost" else "ghost landings"), str(n)]
                 for kind, n in report.transitions]
        rows.append(["failures", str(report.failures)])
        rows += [[escape(f"failures: {kind}"), str(n)] for kind, n in report.reasons]
        body.append(table("What the simulation saw", ["what", "value"], rows, row_header=True, numeric=(1,)))
    if report.responses:
        rows = [[str(r.rule), escape(r.action), str(r.count), _time(r.worst), _time(r.bound),
                 badge("violation", "\u2717 EXCEEDS R") if r.exceeded else "within R"]
                for r in report.responses]
        body.append(table("Worst observed response per TAP (episode start to action), against its bound R",
                          ["rule", "action", "responses", "worst", "R", "check"], rows, row_header=True))
    body.append("</section>")
    for k, trace in enumerate(report.traces):
        index = report.failing_runs[k] if k < len(report.failing_runs) else k
        ident = f"run-{index}"
        body.append(f'<section aria-labelledby="{ident}">')
        body.append(f'<h2 id="{ident}">{"Replayed run" if replay else f"Failing run {index}"} '
                    + badge("violation", "\u2717 FAILURE") + "</h2>")
        body.append(why_paragraph(trace))
        body.append(run_table(plan, trace.initial, trace.initial_rule, trace.steps,
                              f"{'The replayed run' if replay else f'Failing run {index}'}, step by step"))
        if plan is not None:
            body.append(timeline_figure(trace, plan, f"{ident}-timeline"))
        body.append("</section>")
    if report.failures > len(report.traces) and not replay:
        body.append(f"<p class=\"note\">{report.failures - len(report.traces)} more failing runs are not shown; "
                    f"run k alone repeats with --seed {report.seed}.</p>")
    body.append("</main>")
    return page(title, body)
