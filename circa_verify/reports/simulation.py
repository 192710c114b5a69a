"""The simulator's report as text and JSON (INTERFACE.md section 3, ``simulate``).

Renderers never compute (STYLE.md, habit 1): everything printed here is in
the :class:`~circa_verify.simulator.report.SimulationReport` the simulator or
its replay returned. A kept failing run prints exactly like an engine's
counterexample (:func:`circa_verify.reports.text.render_trace`), and its JSON
is the verifier's trace JSON (:mod:`circa_verify.language.trace_json`).
"""

from __future__ import annotations

from typing import Callable, Sequence

from ..language.times import exact_text, format_time
from ..language.trace_json import trace_to_data
from ..language.model import Plan
from ..results import Trace
from ..simulator.report import Distributions, SimulationReport
from .text import render_trace

__all__ = ["render_simulation", "render_simulation_line", "simulation_data", "describe_distributions",
           "format_trace"]


def describe_distributions(dist: Distributions) -> str:
    """How the randomized world drew its delays, in one line."""
    shape = "exponential" if dist.temporal_shape == "exponential" else f"uniform on [0, {format_time(2 * dist.temporal_mean)}]"
    return (f"events: exponential, mean {format_time(dist.event_mean)}; "
            f"temporals: MIN-DELAY + {shape} extra, mean {format_time(dist.temporal_mean)}; "
            f"reliable temporals: uniform in [MIN-DELAY, MAX-DELAY]; actions: uniform in (0, WCET]; "
            f"exactly at a bound with probability {dist.bound_probability:g}")


def _table(rows: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(row[c]) for row in rows) for c in range(len(rows[0]))]
    lines = []
    for k, row in enumerate(rows):
        lines.append(("  " + "  ".join(cell.ljust(widths[c]) if c == 0 else cell.rjust(widths[c])
                                       for c, cell in enumerate(row))).rstrip())
        if k == 0:
            lines.append(("  " + "  ".join("-" * w for w in widths)).rstrip())
    return lines


def simulation_data(report: SimulationReport) -> dict:
    """The report as JSON-ready data (``--format json``): the summary, the
    worst response per TAP, and each kept failing run as the verifier's
    trace JSON (times exact strings)."""
    data = {
        "plan": report.plan_path,
        "runs": report.runs,
        "seed": report.seed,
        "horizon": exact_text(report.horizon),
        "simulated_time": exact_text(report.simulated_time),
        "tests": report.tests,
        "transitions": dict(report.transitions),
        "failures": report.failures,
        "failing_runs": list(report.failing_runs),
        "reasons": dict(report.reasons),
        "responses": [{"rule": r.rule, "action": r.action, "bound": exact_text(r.bound),
                       "worst": exact_text(r.worst), "count": r.count,
                       "exceeded": r.exceeded} for r in report.responses],
        "traces": [trace_to_data(trace) for trace in report.traces],
    }
    if report.replay is not None:
        data["replay"] = [{"step": c.step, "transition": c.transition, "time": exact_text(c.time), "ok": c.ok,
                           "message": c.message} for c in report.replay]
    return data


def render_simulation_line(report: SimulationReport) -> str:
    """The outcome in one line (``--quiet``)."""
    if report.replay is not None:
        return (f"{report.plan_path}: replay: failure reached at {format_time(report.simulated_time)}"
                if report.failed else f"{report.plan_path}: replay: the failure did NOT happen")
    if not report.failures:
        return f"{report.plan_path}: no failure seen in {report.runs} runs (seed {report.seed})"
    first = report.failing_runs[0] if report.failing_runs else "?"
    return (f"{report.plan_path}: FAILURE seen in {report.failures} of {report.runs} runs "
            f"(seed {report.seed}, first in run {first})")


def render_simulation(report: SimulationReport, *, plan: Plan | None = None, traces: bool = True,
                      trace_renderer: Callable[[Trace], str] | None = None) -> str:
    """The summary table of a simulation (or a replay), then each kept
    failing run as a trace in the verifier's format."""
    lines: list[str] = []
    if report.replay is not None:
        lines.append(f"{report.plan_path}: replay of a {report.replay_source} counterexample in the simulated world")
        for check in report.replay:
            mark = "ok " if check.ok else "NO "
            lines.append(f"  {mark} step {check.step:>2} at {format_time(check.time):>10}  {check.transition}: {check.message}")
        if report.failed:
            lines.append(f"  failure reached at {format_time(report.simulated_time)}: {report.traces[0].reason.message}")
        else:
            lines.append("  the failure did NOT happen in the simulated world")
    else:
        lines.append(f"{report.plan_path}: simulated {report.runs} runs (seed {report.seed}, "
                     f"horizon {format_time(report.horizon)} per run, time grid {format_time(report.tick)})")
        if report.distributions is not None:
            lines.append(f"  {describe_distributions(report.distributions)}")
        rows = [("what", "value"),
                ("runs", str(report.runs)),
                ("simulated time", format_time(report.simulated_time)),
                ("TAP tests", str(report.tests))]
        for kind, count in report.transitions:
            rows.append((f"{kind}s fired" if kind != "ghost" else "ghost landings", str(count)))
        rows.append(("failures", str(report.failures)))
        for kind, count in report.reasons:
            rows.append((f"  {kind}", str(count)))
        lines.extend(_table(rows))
    if report.responses and (report.replay is None or any(r.count for r in report.responses)):
        lines.append("")
        lines.append("  worst observed response per TAP (episode start to action), against its bound R:")
        exceeded = [r for r in report.responses if r.exceeded]
        rows = [("rule", "action", "responses", "worst", "R") + (("",) if exceeded else ())]
        for r in report.responses:
            rows.append((str(r.rule), r.action, str(r.count), format_time(r.worst) if r.worst is not None else "-",
                         format_time(r.bound)) + (("EXCEEDS R" if r.exceeded else "",) if exceeded else ()))
        lines.extend(_table(rows))
        for r in exceeded:
            lines.append(f"  warning: rule {r.rule} ({r.action}) responded after {format_time(r.worst)}, later than "
                         f"its R = {format_time(r.bound)}: the loop does not deliver the response bound the plan "
                         f"states, so a verdict that assumes it does not hold for this loop")
    if report.replay is None:
        lines.append("")
        if report.failures:
            shown = ", ".join(str(k) for k in report.failing_runs[:10])
            more = "" if report.failures <= 10 else f" and {report.failures - 10} more"
            lines.append(f"FAILURE SEEN in {report.failures} of {report.runs} runs (runs {shown}{more})")
            if traces and report.traces and report.failures > len(report.traces):
                lines.append(f"  the first {len(report.traces)} failing runs follow; run k alone repeats with "
                             f"--seed {report.seed} (simulate(..., first_run=k, runs=1))")
        else:
            lines.append(f"no failure seen in {report.runs} runs (a simulation proves nothing; the engines do)")
    if traces and report.traces:
        render = trace_renderer or _default_trace_renderer(plan or report.plan)
        label = "replayed run" if report.replay is not None else "run"
        for k, trace in enumerate(report.traces):
            lines.append("")
            index = report.failing_runs[k] if k < len(report.failing_runs) else k
            lines.append(f"{label} {index}:")
            lines.append(render(trace).rstrip("\n"))
    return "\n".join(lines) + "\n"


def _default_trace_renderer(plan: Plan | None) -> Callable[[Trace], str]:
    """The shared text renderer (:func:`circa_verify.reports.text.render_trace`),
    so a simulated run prints exactly like an engine's counterexample; a
    report without its plan falls back to :func:`format_trace`."""
    if plan is not None:
        return lambda trace: render_trace(plan, trace)
    return format_trace


def format_trace(trace: Trace) -> str:
    """A plain rendering of a trace, without the plan (rule names and timing
    bounds need it): JUnit failure text and reports without a plan."""
    lines = [f"counterexample ({trace.engine}), from the initial state "
             + ", ".join(f"{f}={v}" for f, v in trace.initial)]
    for number, step in enumerate(trace.steps, 1):
        delay = "" if step.delay is None else f"after {format_time(step.delay)}: "
        change = ", ".join(f"{f} {a} -> {b}" for f, a, b in step.changed)
        target = "FAILURE" if step.state is None else (change or "no change")
        lines.append(f"  {number:>2}. {delay}{step.transition} [{step.kind}] -> {target}")
        if step.note:
            lines.append(f"      {step.note}")
    lines.append(f"  why: {trace.reason.kind}: {trace.reason.message}")
    return "\n".join(lines)
