"""``circa-verify PLAN.yaml`` (INTERFACE.md section 3): verify each plan,
print its verdict in the format asked for, write its certificate and the
pictures and page asked for, and the exit status of the whole run."""

from __future__ import annotations

import json
import sys
from typing import Sequence
from .. import api
from ..language.errors import EngineUnavailable, InputError
from ..reports.ci_formats import input_problem, limit_problem, no_plan_problem, render_junit, render_sarif
from ..reports.output_files import OutputPlace, write_output
from ..reports.text import render_verdict
from ..semantics.budget import ResourceLimitReached
from .common import (EXIT_BAD_INPUT, EXIT_LIMIT, EXIT_OK, EXIT_VIOLATION, _command_line, _Output, _parse_cli_time,
                     _plan_file, _write_html, _zone_progress)


def _cmd_verify(args, out: _Output) -> int:
    if args.cert and args.no_cert:
        raise InputError("--cert and --no-cert contradict each other: give one")
    if args.cert and len(args.plans) > 1:
        raise InputError("--cert names one certificate: give one plan with it")
    for option in ("dot", "svg", "timeline"):
        if getattr(args, option) and len(args.plans) > 1:
            raise InputError(f"--{option} draws one plan: give one plan with it")
    min_margin = _parse_cli_time(args.min_margin, "--min-margin")
    # output paths are checked when written, after the verdicts: a path that
    # cannot be written never costs the verdict (INTERFACE.md section 3)
    items = []
    worst = EXIT_OK
    reports: list[str] = []
    # text goes out plan by plan; JSON, SARIF, JUnit and -o at the end, whole
    streaming = args.format == "text" and not args.output
    inputs = list(args.plans)  # never overwritten: the plans and their domains
    # plans that gave no verdict still reach every report (a gate loses none)
    problems = []
    unwritten: list[InputError] = []  # outputs that could not be written: said after the verdicts, exit 2
    html_runs: list[dict] = []  # each plan as met, in order, for --html
    for path in args.plans:
        try:
            plan = _plan_file(path, "verify")
        except InputError as error:
            # one bad plan does not stop the others: report it, go on, exit 2
            out.error(error)
            problems.append(input_problem(path, error))
            html_runs.append(dict(path=path, problem=problems[-1], error=error))
            if args.format == "json":
                reports.append(json.dumps(_problem_data(problems[-1]), indent=2, sort_keys=True))
            elif args.format == "text" and not streaming:
                reports.append(f"{path}: BAD INPUT\n{error.render()}")   # -o keeps every plan
            continue
        inputs.append(plan.domain.path)
        target = plan
        if plan.rules is None:
            from ..reports.synthesis import no_plan_data, render_no_plan, render_synthesis  # deferred: startup time

            # a plan without a controller is planned first (INTERFACE.md s. 3)
            out.info(f"{plan.path}: no controller: synthesizing one")
            try:
                synthesis = api.synthesize(plan, backend=args.backend)
            except ResourceLimitReached as stop:
                problems.append(_limit_reached(path, stop, args, reports, streaming))
                html_runs.append(dict(path=path, problem=problems[-1]))
                continue
            if synthesis.plan is None:
                why = synthesis.why
                text = f"{plan.path}: " + render_no_plan(synthesis)
                problems.append(no_plan_problem(plan, why.message if why else "no controller found", text,
                                                why.transition if why else None))
                html_runs.append(dict(path=path, plan=plan, problem=problems[-1]))
                if args.format == "json":
                    data = _problem_data(problems[-1])
                    data["why"] = no_plan_data(synthesis)
                    reports.append(json.dumps(data, indent=2, sort_keys=True))
                elif args.format == "text":
                    reports.append(text.splitlines()[0] if args.quiet else text)
                if streaming:
                    out.result(reports.pop())
                worst = max(worst, EXIT_VIOLATION)
                continue
            if streaming and not args.quiet:
                out.result(render_synthesis(synthesis))
            target, plan = synthesis, synthesis.plan
        engine = api.engine_for(plan, args.engine)
        cert_path, cert_place, not_written = _certificate_path(plan, engine, args)
        progress = _zone_progress(engine)
        try:
            verdict = api.verify(target, engine, args.backend, evidence=bool(cert_path or args.html), progress=progress)
        except ResourceLimitReached as stop:
            if progress is not None:
                sys.stderr.write("\n")
            problems.append(_limit_reached(path, stop, args, reports, streaming))
            html_runs.append(dict(path=path, problem=problems[-1]))
            continue
        if progress is not None and verdict.stats.get("zones explored", 0) >= 2000:
            sys.stderr.write("\n")
        items.append((plan, verdict))
        html_runs.append(dict(path=path, plan=plan, verdict=verdict))
        if args.format in ("text", "json"):
            reports.append(render_verdict(plan, verdict, args.format, quiet=args.quiet, min_margin=min_margin))
            if streaming:
                out.result(reports.pop())
        if verdict.verified and not_written:
            out.info(not_written)
        if verdict.verified and cert_path:
            # a violation owes no certificate: its path is not even looked at
            try:
                write_output(cert_path, lambda where: api.write_certificate(verdict, where), cert_place,
                             protect=inputs, keep_user_files=True)
            except InputError as error:
                unwritten.append(error)
                html_runs[-1]["notes"] = [error]
                if streaming:
                    out.error(unwritten[-1])
            else:
                out.info(f"certificate written to {cert_path}")
                html_runs[-1]["certificate_path"] = cert_path
        if not verdict.verified or verdict.below_margin(min_margin):
            worst = max(worst, EXIT_VIOLATION)
    if args.format == "sarif":
        reports = [render_sarif(items, problems=problems, min_margin=min_margin)]
    elif args.format == "junit":
        reports = [render_junit(items, problems=problems, min_margin=min_margin)]
    elif args.format == "json" and len(args.plans) > 1:
        reports = ["[\n" + ",\n".join(r.rstrip("\n") for r in reports) + "\n]"]
    if not streaming:
        text = "\n".join(r.rstrip("\n") for r in reports if r)
        if args.output:
            try:
                write_output(args.output, text + "\n", OutputPlace("--output"), protect=inputs, keep_user_files=True)
            except InputError as error:
                out.result(text)   # the report the file would have held
                unwritten.append(error)
        else:
            out.result(text)
        for error in unwritten:   # after the verdicts they follow
            out.error(error)
    for plan, verdict in items:
        for error in _pictures(plan, verdict, args, out, protect=inputs):
            out.error(error)
            unwritten.append(error)
    if args.html:
        from ..reports.html import PlanRun, render_html_report  # deferred: startup time

        runs = [PlanRun(**run, min_margin=min_margin) for run in html_runs]
        unwritten.extend(_write_html(args, out, lambda volatile: render_html_report(
            runs, command=_command_line(args), volatile=volatile), inputs))
    bad_input = bool(unwritten) or any(problem.kind == "input-error" for problem in problems)
    stopped = any(problem.kind == "resource-limit" for problem in problems)
    return EXIT_BAD_INPUT if bad_input else EXIT_LIMIT if stopped else worst


def _limit_reached(path: str, stop: ResourceLimitReached, args, reports: list[str], streaming: bool):
    """A plan whose search stopped at a resource limit: said on stderr, and
    kept for the reports (no verdict: INTERFACE.md section 3)."""
    sys.stdout.flush()
    sys.stderr.write(f"{path}: {stop.render()}\n")
    problem = limit_problem(path, stop)
    if args.format == "json":
        data = _problem_data(problem)
        data.update(limit=stop.limit, progress=stop.progress, instead=stop.instead)
        reports.append(json.dumps(data, indent=2, sort_keys=True))
    elif args.format == "text" and not streaming:
        reports.append(f"{path}: STOPPED AT A RESOURCE LIMIT (no verdict)\n{stop.render()}")
    return problem


def _location_data(where) -> dict | None:
    """A :class:`~circa_verify.language.model.Span` or
    :class:`~circa_verify.language.errors.SourceLocation` as JSON."""
    return None if where is None else {"file": where.path, "line": where.line, "column": where.column}


def _problem_data(problem) -> dict:
    """A plan that gave no verdict, as JSON beside the verdicts of the others."""
    verdict = {"input-error": "bad input", "resource-limit": "stopped at a resource limit"}.get(problem.kind,
                                                                                               "no plan found")
    return {"plan": problem.path, "verdict": verdict, "message": problem.message,
            "location": _location_data(problem.span), "text": problem.text}


def _certificate_path(plan, engine: str, args) -> tuple[str | None, OutputPlace, str]:
    """Where this run's certificate goes: ``--cert``, else the plan's
    ``certificate:`` when the run uses the plan's own engine (another engine's
    proof does not replace it), else nowhere; where that path was given; and
    what to say, once the plan is verified, of a certificate not written."""
    if args.cert:
        return args.cert, OutputPlace("--cert"), ""
    named = None if args.no_cert else api.certificate_path(plan)
    if named and engine != (plan.engine or "latency"):
        return None, OutputPlace("--cert"), (
            f"{plan.path}: the {engine} engine's proof is not written over {named} "
            f"(the plan's certificate is the {plan.engine or 'latency'} engine's); use --cert to write it")
    return named, OutputPlace("certificate:", plan.span_of("certificate"), width=len(plan.certificate or ""),
                              hint="--cert PATH writes the certificate elsewhere, --no-cert writes none"), ""


def _pictures(plan, verdict, args, out: _Output, protect: Sequence[str]) -> list[InputError]:
    """Draw the pictures asked for; the errors of those that could not be written."""
    from ..reports.dot import render_dot  # deferred: startup time
    from ..reports.pictures import dot_to_svg  # deferred: startup time
    from ..reports.timeline import render_timeline_svg  # deferred: startup time
    from ..semantics.plangraph import explicit_plan_graph  # deferred: startup time

    unwritten: list[InputError] = []

    def write(option: str, path: str, text: str, what: str) -> None:
        try:
            write_output(path, text, OutputPlace(option), protect=protect, keep_user_files=True)
        except InputError as error:
            unwritten.append(error)
        else:
            out.info(f"{what} written to {path}")

    if args.dot or args.svg:
        if verdict.engine == "latency":
            dot_text = render_dot(explicit_plan_graph(plan), verdict.trace)
        else:
            # the picture is the latency plan graph: say so, since its arcs
            # (to FAILURE, say) need not be runs of the exact semantics
            caption = (f"latency plan graph (SEMANTICS.md section 4) of {plan.path}; the {verdict.engine} engine "
                       f"{'verified' if verdict.verified else 'refuted'} this plan: arcs here may be latency pessimism")
            dot_text = render_dot(explicit_plan_graph(plan), None)
            dot_text = dot_text.replace("{", "{\n  label=" + json.dumps(caption) + ";\n  labelloc=t;", 1)
        if args.dot:
            write("--dot", args.dot, dot_text, "plan graph")
        if args.svg:
            try:
                svg_text = dot_to_svg(dot_text)
            except EngineUnavailable as error:
                out.info(f"circa-verify: warning: no SVG written: {error}")
            else:
                write("--svg", args.svg, svg_text, "plan graph picture")
    if args.timeline:
        if verdict.trace is None:
            out.info("no counterexample: no timeline to draw")
        else:
            write("--timeline", args.timeline, render_timeline_svg(verdict.trace, plan), "timeline")
    return unwritten
