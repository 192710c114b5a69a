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
import sys
import traceback
from pathlib import Path
from typing import Sequence

from .. import api
from .._version import __version__
from ..api import BACKENDS, ENGINES, EXPORT_ENCODINGS, EXPORT_FORMATS
from ..language.errors import CircaError, EngineUnavailable, InputError
from ..reports.ci_formats import input_problem, limit_problem
from ..reports.output_files import OutputPlace, check_output, write_output
from ..semantics.budget import Budget, ResourceLimitReached, active, default_max_memory, parse_size
from .common import (EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_LIMIT, EXIT_OK, EXIT_VIOLATION, _command_line, _Output,
                     _parse_cli_time, _plan_file, _progress_bar, _write_html)
from .sweep import _cmd_sweep, add_sweep_parser
from .verify import _cmd_verify, _location_data

__all__ = ["main", "COMMANDS", "ENGINES", "BACKENDS", "FORMATS"]

FORMATS = ("text", "json", "sarif", "junit")
COMMANDS = ("verify", "lint", "check", "synth", "taps", "export", "simulate", "margin", "sweep")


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
    simulate.add_argument("--workers", type=int, metavar="N", help="run in seeded batches on N local worker processes")
    simulate.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run in seeded batches on this Dask cluster")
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
    margin.add_argument("--html", metavar="FILE", help="write the margins of every plan as one HTML page")
    margin.add_argument("--format", choices=("text", "json"), default="text",
                        help="text (a table per plan), or json: one object per plan")
    _common(margin, fmt=False)
    add_sweep_parser(sub, _common)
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

def _cmd_lint(args, out: _Output) -> int:
    """Each file on its own: a bad one is reported (exit 2), the rest summarized."""
    from ..language.lint import lint_data, lint_file, render_lint  # deferred: startup time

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
    from ..reports.synthesis import render_synthesis, synthesized_plan_text  # deferred: startup time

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
    from ..reports.taps import render_taps, tap_plan_text  # deferred: startup time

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


def _cmd_simulate(args, out: _Output) -> int:
    from ..reports.simulation import render_simulation, render_simulation_line, simulation_data  # deferred: startup time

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
                                  bound_probability=args.bound_probability, progress=progress,
                                  workers=args.workers, scheduler=args.scheduler)
        finally:
            if progress is not None:
                sys.stderr.write("\n")
    if args.format == "json":
        out.result(json.dumps(simulation_data(report), indent=2))
    else:
        out.result(render_simulation_line(report) if args.quiet else render_simulation(report))
    unwritten = []
    if args.html:
        from ..reports.html import render_simulation_html  # deferred: startup time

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
    with one plan and no ``--html``, bad input and a resource limit end the
    run as for verify; ``--html`` writes every plan's page, those included."""
    from ..reports.margins import margins_data, render_margins  # deferred: startup time

    single = len(args.plans) == 1 and not args.html
    entries: list[dict] = []
    pages: list[dict] = []  # each plan as met, for --html
    status = EXIT_OK
    for path in args.plans:
        try:
            plan = _plan_file(path, "margin")
            report = api.margins(plan, args.engine, params=args.param, backend=args.backend)
        except InputError as error:
            if single:
                raise
            out.error(error)
            entries.append({"plan": path, "verdict": "bad input", "message": error.message})
            pages.append(dict(path=path, problem=input_problem(path, error), error=error))
            status = EXIT_BAD_INPUT
            continue
        except ResourceLimitReached as stop:
            if single:
                raise
            sys.stdout.flush()
            sys.stderr.write(f"{path}: {stop.render()}\n")
            entries.append({"plan": path, "verdict": "stopped at a resource limit", "message": stop.render()})
            pages.append(dict(path=path, problem=limit_problem(path, stop)))
            status = max(status, EXIT_LIMIT) if status != EXIT_BAD_INPUT else status
            continue
        pages.append(dict(path=path, plan=plan, margins=report))
        if report.verdict == "no plan found" and status == EXIT_OK:
            status = EXIT_VIOLATION
        if args.format == "json":
            entries.append(margins_data(report))
        else:
            out.result(("\n" if path != args.plans[0] and not args.quiet else "") + render_margins(report, quiet=args.quiet))
    if args.format == "json":
        out.result(json.dumps(entries[0] if len(args.plans) == 1 and entries else entries, indent=2))
    if args.html:
        from ..reports.html import PlanRun, render_html_report  # deferred: startup time

        runs = [PlanRun(**page) for page in pages]
        title = f"circa-verify margins: {len(runs)} plan{'s' if len(runs) != 1 else ''}"
        if _write_html(args, out, lambda volatile: render_html_report(
                runs, command=_command_line(args), title=title, volatile=volatile),
                       list(args.plans) + [str(run.plan.domain.path) for run in runs if run.plan is not None]):
            status = EXIT_BAD_INPUT
    return status


_HANDLERS = {
    "verify": _cmd_verify,
    "lint": _cmd_lint,
    "check": _cmd_check,
    "synth": _cmd_synth,
    "taps": _cmd_taps,
    "export": _cmd_export,
    "simulate": _cmd_simulate,
    "margin": _cmd_margin,
    "sweep": _cmd_sweep,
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
