"""The ``circa-verify`` command (INTERFACE.md section 3).

Argument parsing, calls into :mod:`circa_verify.api` (which holds the
pipeline: loading, synthesis, verification, certificates, TAPs, simulation,
export, re-checking), and rendering: what is printed, which files are
written, and the exit status. ``main(argv=None) -> int`` is callable from
tests (STYLE.md: mypy's main).

Exit codes mean one thing each: 0 verified / clean / valid, 1 violation /
invalid / none exists, 2 bad input, 3 internal error or a program that is not
installed, 4 a search stopped at a resource limit (``--max-memory``,
``--timeout``; never a verdict). Bad input is turned into exit 2 here, at the edge, and only here;
no traceback is shown without ``--debug``.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import re
import shlex
import sys
import traceback
from fractions import Fraction
from pathlib import Path
from typing import Callable, Sequence

from . import api
from ._version import __version__
from .api import BACKENDS, ENGINES, EXPORT_ENCODINGS, EXPORT_FORMATS
from .language.errors import CircaError, EngineUnavailable, InputError
from .language.times import parse_time_text
from .reports.ci_formats import input_problem, limit_problem, no_plan_problem, render_junit, render_sarif
from .reports.output_files import OutputPlace, check_output, write_output
from .reports.text import render_verdict
from .semantics.budget import Budget, ResourceLimitReached, active, default_max_memory, parse_size

__all__ = ["main", "COMMANDS", "ENGINES", "BACKENDS", "FORMATS"]

FORMATS = ("text", "json", "sarif", "junit")
COMMANDS = ("verify", "lint", "check", "synth", "taps", "export", "simulate", "margin")

EXIT_OK, EXIT_VIOLATION, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_LIMIT = 0, 1, 2, 3, 4


class _Output:
    """Where the command writes: stdout for results, stderr for diagnostics."""

    def __init__(self, quiet: bool = False) -> None:
        self.quiet = quiet

    def result(self, text: str) -> None:
        if text:
            sys.stdout.write(text if text.endswith("\n") else text + "\n")

    def info(self, text: str) -> None:
        if not self.quiet:
            sys.stdout.flush()
            sys.stderr.write(text + "\n")

    def error(self, error: InputError) -> None:
        """A located error for one input among several (the run goes on)."""
        sys.stdout.flush()
        sys.stderr.write(error.render() + "\n")


class _ArgumentParser(argparse.ArgumentParser):
    """argparse that raises instead of exiting, so usage errors exit 2 via
    the same path as every other bad input."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(f"{self.prog}: error: {message}\n{self.format_usage().rstrip()}")


class _UsageError(Exception):
    pass


# -- shared options --------------------------------------------------------

def _common(parser: argparse.ArgumentParser, *, engine: bool = True, fmt: bool = True, backend: bool | None = None) -> None:
    if engine:
        parser.add_argument("--engine", choices=ENGINES, help="latency (the seed's CIRCA model, default), zone (exact dense time) or exact "
                            "(the zone verdict by the fastest sound route: the latency proof when it verifies)")
    if engine if backend is None else backend:
        parser.add_argument("--backend", choices=BACKENDS, default="auto", help="BDD package (auto picks the fastest installed)")
    if fmt:
        parser.add_argument("--format", choices=FORMATS, default="text", help="output format")
    parser.add_argument("--max-memory", metavar="SIZE",
                        help="stop a search past this much memory, e.g. 4G (default: 3/4 of the machine's); exit 4")
    parser.add_argument("--timeout", metavar="SECONDS", help="stop a search after this long, e.g. 60 or 90s "
                                                             "(default: none); exit 4")
    parser.add_argument("--quiet", action="store_true", help="print only the verdict")
    parser.add_argument("--debug", action="store_true", help="show Python tracebacks")


def _budget(args) -> Budget:
    """The resource budget of ``--max-memory`` and ``--timeout`` (INTERFACE.md
    section 3): the timeout is each search's (each plan's, with several)."""
    max_memory = default_max_memory()
    if args.max_memory is not None:
        try:
            max_memory = parse_size(args.max_memory)
        except ValueError as error:
            raise InputError(f"--max-memory: {error}") from None
    timeout = _parse_cli_time(args.timeout, "--timeout")
    return Budget(max_memory, None if timeout is None else float(timeout), per_search=True)


def _build_parser() -> argparse.ArgumentParser:
    parser = _ArgumentParser(
        prog="circa-verify",
        description="Plan and formally verify hard real-time controllers in the CIRCA model.",
        epilog="With a plan file and no command, 'verify' is assumed: circa-verify plan.yaml",
    )
    parser.add_argument("--version", action="version", version=f"circa-verify {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_ArgumentParser)

    verify = sub.add_parser("verify", help="verify plans (synthesizing first if a plan has no controller)",
                            description="Verify each plan; exit 0 if all are verified, 1 on any violation.")
    verify.add_argument("plans", nargs="+", metavar="PLAN.yaml")
    verify.add_argument("--cert", metavar="CERT.json", help="write the certificate here (one plan only)")
    verify.add_argument("--no-cert", action="store_true", help="write no certificate, even where the plan names one")
    verify.add_argument("--dot", metavar="FILE", help="write the plan graph as Graphviz DOT, counterexample highlighted")
    verify.add_argument("--svg", metavar="FILE", help="write the plan graph as SVG (needs Graphviz 'dot')")
    verify.add_argument("--timeline", metavar="FILE", help="write an SVG timeline of the counterexample")
    verify.add_argument("--html", metavar="FILE", help="write one self-contained HTML page of the whole run")
    verify.add_argument("--output", "-o", metavar="FILE", help="write the report to FILE instead of standard output")
    verify.add_argument("--min-margin", metavar="TIME",
                        help="fail (exit 1) a verified plan whose tightest preemption slack is below TIME, e.g. 1s")
    _common(verify)

    lint = sub.add_parser("lint", help="parse and check domain and plan files; print a summary")
    lint.add_argument("files", nargs="+", metavar="FILE")
    lint.add_argument("--format", choices=("text", "json"), default="text", help="text, or json: the same summary as data")
    _common(lint, engine=False, fmt=False)

    check = sub.add_parser("check", help="re-check certificates (or replay zone counterexamples), without search",
                           description="Re-check each certificate against the files it names, without search. "
                                       "A counterexample written by '--engine zone|exact --format json' is replayed "
                                       "against the exact semantics instead (valid: it reaches failure).")
    check.add_argument("certs", nargs="+", metavar="CERT.json")
    check.add_argument("--plan", metavar="PLAN.yaml", help="the plan a counterexample belongs to (default: the one it names)")
    check.add_argument("--format", choices=("text", "json"), default="text",
                       help="text, or json: one entry per file (file, kind, valid, message)")
    _common(check, engine=False, fmt=False)

    synth = sub.add_parser("synth", help="synthesize a controller (DAP planning, TAP compilation, scheduling)")
    synth.add_argument("domain", metavar="DOMAIN.circa")
    synth.add_argument("-o", "--output", required=True, metavar="PLAN.yaml", help="the plan file to write")
    synth.add_argument("--no-abstraction", action="store_true", help="classic CIRCA planner over concrete states (baseline)")
    synth.add_argument("--force", action="store_true", help="overwrite an existing output file")
    # the planner plans against the latency bounds (SEMANTICS.md section 4): no --engine here
    _common(synth, engine=False, fmt=False, backend=True)

    taps = sub.add_parser("taps", help="TAPs with minimized tests, Max-per and Runtime (seed Fig. 3), and the loop")
    taps.add_argument("plan", metavar="PLAN.yaml")
    taps.add_argument("-o", "--output", metavar="OUT.yaml", help="write the compiled TAPs and loop back as a plan")
    taps.add_argument("--force", action="store_true", help="overwrite an existing output file")
    # Max-per rests on the latency plan graph (SEMANTICS.md section 4): no --engine here
    _common(taps, engine=False, fmt=False, backend=True)

    export = sub.add_parser("export", help="the closed loop as a UPPAAL or TChecker model")
    export.add_argument("plan", metavar="PLAN.yaml")
    export.add_argument("--to", required=True, choices=EXPORT_FORMATS)
    export.add_argument("-o", "--output", required=True, metavar="FILE")
    export.add_argument("--encoding", choices=EXPORT_ENCODINGS, default="symbolic",
                        help="symbolic (default): integer variables, one edge per transition and outcome; "
                             "states: one location per reachable state, ghost and clock role")
    export.add_argument("--force", action="store_true", help="overwrite an existing output file")
    _common(export, engine=False, fmt=False)

    simulate = sub.add_parser("simulate", help="run the TAP loop against a randomized world")
    simulate.add_argument("plan", metavar="PLAN.yaml")
    simulate.add_argument("--runs", type=int, default=1000, metavar="N", help="independent runs (default: 1000)")
    simulate.add_argument("--seed", type=int, default=0, metavar="S",
                          help="random seed: the same seed gives the same runs (default: 0)")
    simulate.add_argument("--horizon", metavar="TIME", help="simulated time per run, e.g. 120s (default: 3x the largest finite bound)")
    simulate.add_argument("--replay", metavar="TRACE.json", help="drive the world along a zone-engine counterexample")
    simulate.add_argument("--event-mean", metavar="TIME", help="mean time between an event's enabling and its firing")
    simulate.add_argument("--temporal-mean", metavar="TIME", help="mean extra delay of a temporal after its minimum")
    simulate.add_argument("--temporal-shape", choices=("exponential", "uniform"), default="exponential",
                          help="distribution of a temporal's extra delay after its minimum")
    simulate.add_argument("--bound-probability", type=float, default=0.05, metavar="P",
                          help="chance that a drawn delay lies exactly at one of its bounds (ties are real)")
    simulate.add_argument("--format", choices=("text", "json"), default="text",
                          help="text, or json: the summary, worst responses and failing runs as data")
    simulate.add_argument("--html", metavar="FILE", help="write the summary and failing runs as one HTML page")
    _common(simulate, engine=False, fmt=False)

    margin = sub.add_parser("margin", help="per timing parameter, the exact critical value where the verdict changes",
                            description="For each timing parameter (MIN-DELAY, MAX-DELAY, WORST-CASE-EXEC-TIME, the "
                                        "test time, each stated response bound), all others held, the exact value "
                                        "where the verdict changes: moving the way that hurts a verified plan, the "
                                        "way that helps a failing one (repair hints).")
    margin.add_argument("plans", nargs="+", metavar="PLAN.yaml")
    margin.add_argument("--param", action="append", metavar="KIND(NAME)",
                        help="only this parameter, e.g. wcet(grab), min-delay(emergency-failure), test-time "
                             "(repeatable; default: all)")
    margin.add_argument("--format", choices=("text", "json"), default="text",
                        help="text (a table per plan), or json: one object per plan")
    _common(margin, fmt=False)
    return parser


def _normalize_argv(argv: list[str], parser: argparse.ArgumentParser) -> list[str]:
    """``circa-verify plan.yaml ...`` means ``circa-verify verify plan.yaml ...``;
    a first word that is no file and reads as a word, not a path, is an
    unknown command (``circa-verify verfy x.yaml``)."""
    takes_value = {option for action in _subcommand(parser, "verify")._actions if action.nargs != 0
                   for option in action.option_strings}
    skip = False
    for word in argv:
        if skip:
            skip = False
            continue
        if word in ("-h", "--help", "--version"):
            return argv
        if word.startswith("-"):
            skip = word in takes_value   # --engine zone: zone is the option's value
            continue
        if word in COMMANDS:
            return argv
        if not os.path.exists(word) and re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", word):
            close = difflib.get_close_matches(word.lower(), COMMANDS, n=2, cutoff=0.6)
            if close:
                raise _UsageError(f"circa-verify: error: unknown command {word!r} "
                                  f"(did you mean {' or '.join(close)}?)")
            raise _UsageError(f"circa-verify: error: unknown command {word!r}, and no file of that name\n"
                              f"  hint: the commands: {', '.join(COMMANDS)} (circa-verify --help); "
                              "a plan file alone is verified: circa-verify PLAN.yaml")
        return ["verify"] + argv  # options may come before the plan: verify takes them anywhere
    return argv


def _subcommand(parser: argparse.ArgumentParser, name: str | None) -> argparse.ArgumentParser | None:
    """The parser of command ``name``, or None."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and name in action.choices:
            return action.choices[name]
    return None


# -- commands --------------------------------------------------------------

def _zone_progress(engine: str) -> Callable[[int, int], None] | None:
    """The zone search's progress line, on a terminal only."""
    if engine not in ("zone", "exact") or not sys.stderr.isatty():
        return None

    def progress(explored: int, waiting: int) -> None:
        sys.stderr.write(f"\r  zone search: {explored} zones explored, {waiting} waiting ")
        sys.stderr.flush()

    return progress


def _plan_file(path: str, command: str):
    """The plan a command was given; a domain file in its place is told
    what to do with it, not parsed as YAML."""
    if Path(path).suffix.lower() == ".circa":
        raise InputError(f"{command} takes a plan (.yaml); {path} is a domain: lint it, "
                         f"or synth it with `circa-verify synth`",
                         hint=f"circa-verify lint {path}, or circa-verify synth {path} -o PLAN.yaml")
    return api.load_plan(path)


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
            from .reports.synthesis import no_plan_data, render_no_plan, render_synthesis  # deferred: startup time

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
        from .reports.html import PlanRun, render_html_report  # deferred: startup time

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


def _command_line(args) -> str:
    """The command as the user typed it, for a report to show."""
    return shlex.join(["circa-verify", *getattr(args, "words", [])])


def _write_html(args, out: _Output, render: Callable[[bool], str], protect: Sequence[str]) -> list[InputError]:
    """Write the ``--html`` page (``render(volatile)``) after the verdicts:
    the error if it cannot be written (said here; the caller exits 2).
    ``SOURCE_DATE_EPOCH`` set (reproducible builds) leaves out the times."""
    try:
        write_output(args.html, render(not os.environ.get("SOURCE_DATE_EPOCH")), OutputPlace("--html"),
                     protect=protect, keep_user_files=True)
    except InputError as error:
        out.error(error)
        return [error]
    out.info(f"HTML report written to {args.html}")
    return []


def _pictures(plan, verdict, args, out: _Output, protect: Sequence[str]) -> list[InputError]:
    """Draw the pictures asked for; the errors of those that could not be written."""
    from .reports.dot import render_dot  # deferred: startup time
    from .reports.pictures import dot_to_svg  # deferred: startup time
    from .reports.timeline import render_timeline_svg  # deferred: startup time
    from .semantics.plangraph import explicit_plan_graph  # deferred: startup time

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


def _cmd_lint(args, out: _Output) -> int:
    """Each file on its own: a bad one is reported (exit 2), the rest summarized."""
    from .language.lint import lint_data, lint_file, render_lint  # deferred: startup time

    bad_input = False
    summaries = []
    for path in args.files:
        try:
            report = lint_file(path)
        except InputError as error:
            out.error(error)
            bad_input = True
            if args.format == "json":
                summaries.append({"file": path, "error": error.message, "hint": error.hint,
                                  "location": _location_data(error.location)})
            continue
        if args.format == "json":
            summaries.append(lint_data(report))
        elif not args.quiet:
            out.result(("\n" if summaries else "") + render_lint(report))
            summaries.append(report)
    if args.format == "json":
        out.result(json.dumps(summaries[0] if len(args.files) == 1 and summaries else summaries, indent=2))
    return EXIT_BAD_INPUT if bad_input else EXIT_OK


def _cmd_check(args, out: _Output) -> int:
    """Each file on its own: one unreadable file does not stop the others
    (it is reported, and the exit status is then 2)."""
    if args.plan is not None and not os.path.isfile(args.plan):   # os.path: a name too long is no file
        raise InputError(f"no such plan file: {args.plan}", hint="--plan names the plan a counterexample belongs to")
    worst = EXIT_OK
    bad_input = False
    entries = []
    for path in args.certs:
        try:
            check = api.check_certificate(path, plan=args.plan)
        except InputError as error:
            out.error(error)
            bad_input = True
            entries.append({"file": path, "kind": "bad input", "valid": False, "message": error.message})
            continue
        entries.append({"file": path, "kind": check.kind, "valid": check.valid, "message": check.message})
        if not check.valid:
            worst = EXIT_VIOLATION
        if args.format == "text":
            label = "valid" if check.valid else "INVALID"
            if check.kind == "counterexample":
                label += " counterexample"
            out.result(f"{path}: {label}: {check.message}" if check.message else f"{path}: {label}")
    if args.format == "json":
        out.result(json.dumps(entries, indent=2))
    return EXIT_BAD_INPUT if bad_input else worst


def _cmd_synth(args, out: _Output) -> int:
    from .reports.synthesis import render_synthesis, synthesized_plan_text  # deferred: startup time

    if Path(args.domain).suffix.lower() in (".yaml", ".yml"):
        raise InputError(f"synth takes a domain (.circa); {args.domain} is a plan: verify it, "
                         "or synth the domain it names", hint=f"circa-verify {args.domain}")
    domain = api.load_domain(args.domain)
    result = api.synthesize(domain, backend=args.backend, abstraction=not args.no_abstraction)
    if args.quiet:
        out.result(render_synthesis(result).splitlines()[0])
    else:
        out.result(render_synthesis(result))
    if result.plan is None:
        return EXIT_VIOLATION
    text = synthesized_plan_text(result, args.output, args.domain)
    return _write_plan(args.output, text, args, out, protect=[args.domain])


def _write_plan(path: str, text: str, args, out: _Output, protect: Sequence[str]) -> int:
    """Write the plan synth or taps made (-o), after its report: exit 0, or
    2 when the file cannot be written."""
    try:
        write_output(path, text, OutputPlace("-o"), force=args.force, protect=protect)
    except InputError as error:
        out.error(error)
        return EXIT_BAD_INPUT
    out.info(f"plan written to {path}")
    return EXIT_OK


def _cmd_taps(args, out: _Output) -> int:
    from .reports.taps import render_taps, tap_plan_text  # deferred: startup time

    plan = api.require_controller(_plan_file(args.plan, "taps"), "taps")
    report = api.compile_taps(plan, backend=args.backend)
    if args.quiet:
        loop = " ".join(map(str, report.schedule.loop)) if report.schedulable and report.schedule else "none"
        out.result(f"{args.plan}: {len(report.taps)} TAPs, loop {loop}: "
                   + ("schedulable" if report.schedulable else f"not schedulable ({report.problem or 'no loop'})"))
    else:
        out.result(render_taps(report))
    if args.output:
        if not report.schedulable:
            # not schedulable is a verdict (exit 1), not bad input
            why = "the plan does not verify" if not report.verdict.verified else \
                report.problem or "no loop meets every Max-per"
            out.info(f"{why}: nothing written to {args.output}")
            return EXIT_VIOLATION
        return _write_plan(args.output, tap_plan_text(report, args.output), args, out,
                           protect=[args.plan, plan.domain.path])
    return EXIT_OK if report.schedulable else EXIT_VIOLATION


def _cmd_export(args, out: _Output) -> int:
    plan = api.require_controller(_plan_file(args.plan, "export"), "export")
    inputs = [args.plan, plan.domain.path]
    # export has no verdict to lose: its paths are checked before the work
    model_place = OutputPlace("-o")
    query_place = OutputPlace("-o", hint="the UPPAAL query file is written beside the model, as NAME.q")
    try:
        check_output(args.output, force=args.force, protect=inputs)
    except InputError as error:
        raise model_place.error(error) from None
    query_path = str(Path(args.output).with_suffix(".q"))   # a file name: checked above
    if args.to == "uppaal":
        # the query goes beside the model: both paths are checked before either is written
        if os.path.abspath(query_path) == os.path.abspath(args.output):
            raise InputError(f"the UPPAAL model and its query file would both be {args.output}",
                             hint="name the model NAME.xml: the query is written to NAME.q beside it")
        try:
            check_output(query_path, force=args.force, protect=inputs)
        except InputError as error:
            raise query_place.error(error) from None
    exported = api.export(plan, args.to, encoding=args.encoding)
    write_output(args.output, exported.model, model_place, force=args.force, protect=inputs)
    if exported.query is not None:
        write_output(query_path, exported.query, query_place, force=args.force, protect=inputs)
        out.info(f"query written to {query_path}")
    out.info(f"model written to {args.output}")
    return EXIT_OK


def _parse_cli_time(text: str | None, option: str) -> Fraction | None:
    if text is None:
        return None
    try:
        value = parse_time_text(text)
    except ValueError as error:
        raise InputError(f"{option} {text!r} is not a time: {error}", hint="write e.g. 120s, 500ms or 30") from None
    if value <= 0:
        raise InputError(f"{option} must be positive, not {text}")
    return value


def _cmd_simulate(args, out: _Output) -> int:
    from .reports.simulation import render_simulation, render_simulation_line, simulation_data  # deferred: startup time

    plan = api.require_controller(_plan_file(args.plan, "simulate"), "simulate")
    if args.runs <= 0:
        raise InputError(f"--runs must be positive, not {args.runs}")
    if args.replay:
        report = api.simulate(plan, replay=args.replay)
    else:
        if not 0 <= args.bound_probability <= 1:
            raise InputError(f"--bound-probability must lie in [0, 1], not {args.bound_probability}")
        event_mean = _parse_cli_time(args.event_mean, "--event-mean")
        temporal_mean = _parse_cli_time(args.temporal_mean, "--temporal-mean")
        progress = None if args.quiet or not sys.stderr.isatty() else _progress_bar(args.runs)
        try:
            report = api.simulate(plan, runs=args.runs, seed=args.seed,
                                  horizon=_parse_cli_time(args.horizon, "--horizon"), event_mean=event_mean,
                                  temporal_mean=temporal_mean, temporal_shape=args.temporal_shape,
                                  bound_probability=args.bound_probability, progress=progress)
        finally:
            if progress is not None:
                sys.stderr.write("\n")
    if args.format == "json":
        out.result(json.dumps(simulation_data(report), indent=2))
    else:
        out.result(render_simulation_line(report) if args.quiet else render_simulation(report))
    unwritten = []
    if args.html:
        from .reports.html import render_simulation_html  # deferred: startup time

        unwritten = _write_html(args, out, lambda volatile: render_simulation_html(
            report, plan, command=_command_line(args), volatile=volatile), [args.plan, plan.domain.path])
    if report.replay is not None and not report.failed and not all(check.ok for check in report.replay):
        # the run is not one the simulated world can take: the file is bad input, not a pass
        first = next(check for check in report.replay if not check.ok)
        raise InputError(f"{args.replay} does not replay on {args.plan}: step {first.step} ({first.transition}): "
                         f"{first.message}", hint="replay a counterexample the zone engine wrote for this plan: "
                         "circa-verify PLAN.yaml --engine zone --format json -o TRACE.json")
    if unwritten:
        return EXIT_BAD_INPUT
    return EXIT_VIOLATION if report.failures else EXIT_OK


def _cmd_margin(args, out: _Output) -> int:
    """Each plan on its own (one JSON object per plan, a list for several);
    with one plan, bad input and a resource limit end the run as for verify."""
    from .reports.margins import margins_data, render_margins  # deferred: startup time

    single = len(args.plans) == 1
    entries: list[dict] = []
    status = EXIT_OK
    for path in args.plans:
        try:
            report = api.margins(_plan_file(path, "margin"), args.engine, params=args.param, backend=args.backend)
        except InputError as error:
            if single:
                raise
            out.error(error)
            entries.append({"plan": path, "verdict": "bad input", "message": error.message})
            status = EXIT_BAD_INPUT
            continue
        except ResourceLimitReached as stop:
            if single:
                raise
            sys.stdout.flush()
            sys.stderr.write(f"{path}: {stop.render()}\n")
            entries.append({"plan": path, "verdict": "stopped at a resource limit", "message": stop.render()})
            status = max(status, EXIT_LIMIT) if status != EXIT_BAD_INPUT else status
            continue
        if report.verdict == "no plan found" and status == EXIT_OK:
            status = EXIT_VIOLATION
        if args.format == "json":
            entries.append(margins_data(report))
        else:
            out.result(("\n" if path != args.plans[0] and not args.quiet else "") + render_margins(report, quiet=args.quiet))
    if args.format == "json":
        out.result(json.dumps(entries[0] if single else entries, indent=2))
    return status


def _progress_bar(total: int) -> Callable[[int], None]:
    def draw(done: int) -> None:
        width = 40
        filled = width * done // max(total, 1)
        sys.stderr.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs")
        sys.stderr.flush()

    return draw


_HANDLERS = {
    "verify": _cmd_verify,
    "lint": _cmd_lint,
    "check": _cmd_check,
    "synth": _cmd_synth,
    "taps": _cmd_taps,
    "export": _cmd_export,
    "simulate": _cmd_simulate,
    "margin": _cmd_margin,
}


def _unrecognized(parser: argparse.ArgumentParser, args, extra: list[str]) -> None:
    """An option the command does not take: say so with that command's usage
    and the closest options it has."""
    target = _subcommand(parser, args.command) or parser
    options = [o for a in target._actions for o in a.option_strings]
    hints = []
    for word in extra:
        if word.startswith("-"):
            name = word.split("=", 1)[0]
            close = difflib.get_close_matches(name, options, n=2, cutoff=0.6)
            if close:
                hints.append(f"{name}: did you mean {' or '.join(close)}?")
            elif args.command:
                hints.append(f"{name}: '{args.command}' has no such option (see circa-verify {args.command} --help)")
    message = "unrecognized arguments: " + " ".join(extra)
    if hints:
        message += "\n  hint: " + "; ".join(hints)
    target.error(message)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (never raises)."""
    words = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in words
    parser = _build_parser()
    try:
        args, extra = parser.parse_known_args(_normalize_argv(words, parser))
        if extra:
            _unrecognized(parser, args, extra)
    except _UsageError as error:
        sys.stderr.write(str(error) + "\n")
        return EXIT_BAD_INPUT
    except SystemExit as exit_:  # --help and --version
        return int(exit_.code or 0)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    out = _Output(quiet=getattr(args, "quiet", False))
    args.words = words
    try:
        with active(_budget(args)):
            return _HANDLERS[args.command](args, out)
    except ResourceLimitReached as stop:
        sys.stderr.write(f"circa-verify: {stop.render()}\n")
        if debug:
            traceback.print_exc()
        return EXIT_LIMIT
    except InputError as error:
        sys.stderr.write(error.render() + "\n")
        if debug:
            traceback.print_exc()
        return EXIT_BAD_INPUT
    except EngineUnavailable as error:
        sys.stderr.write(f"circa-verify: {error}; exit 3\n")
        return EXIT_INTERNAL
    except CircaError as error:
        sys.stderr.write(f"circa-verify: error: {error}\n")
        if debug:
            traceback.print_exc()
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        sys.stderr.write("circa-verify: interrupted\n")
        return 130
    except BrokenPipeError:
        return EXIT_OK
    except Exception as error:  # the one place an internal error is caught
        if debug:
            traceback.print_exc()
        sys.stderr.write(
            f"circa-verify: internal error: {type(error).__name__}: {error}\n"
            "  sorry: this is a bug in circa_verify; run again with --debug for the traceback and report it\n"
        )
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
