"""``circa-verify sweep`` (issue 16): the command over
:func:`circa_verify.api.sweep`: a design-space study's points verified on a
local pool of worker processes or a Dask cluster, printed or exported as
text, JSON or CSV, kept in a store with ``--store``, drawn with ``--svg``.

Exit 0 when every point answered (verified, violation or bad input at the
point), 3 when a point ended in an internal error, 2 bad input, 130 when
interrupted (the points done are written first)."""

from __future__ import annotations

import sys
import time
from typing import Callable

from .. import api
from ..language.errors import InputError
from ..reports.output_files import OutputPlace, check_output, write_output
from .common import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_OK, _Output, _plan_file

__all__ = ["add_sweep_parser", "_cmd_sweep"]

EXIT_INTERRUPTED = 130


def add_sweep_parser(sub, common: Callable[..., None]) -> None:
    """The ``sweep`` subcommand's options."""
    sweep = sub.add_parser("sweep", help="verify a plan at every point of a grid of timing parameters (on Dask)",
                           description="Verify the plan at every point of the grid the --vary options make "
                                       "(the parameter kinds of 'margin'), in full, on a local pool of worker "
                                       "processes or a Dask cluster.")
    sweep.add_argument("plan", nargs="?", metavar="PLAN.yaml")
    sweep.add_argument("--vary", action="append", metavar="KIND(NAME)=FROM..TO/STEP",
                       help="a grid axis, e.g. 'min-delay(alarm-3-missed)=30s..40s/1s' or 'wcet(a)=1s,1.5s,4s' "
                            "(repeatable: several make a grid)")
    sweep.add_argument("--format", choices=("text", "json", "csv"), default="text", help="output format")
    sweep.add_argument("--output", "-o", metavar="FILE", help="write the results to FILE instead of standard output")
    sweep.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: one per core)")
    sweep.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the points on this Dask cluster instead")
    sweep.add_argument("--store", metavar="FILE.sqlite", help="keep every point here; a rerun skips those stored")
    sweep.add_argument("--report", action="store_true", help="print what --store holds (no plan, nothing run)")
    sweep.add_argument("--svg", metavar="FILE", help="draw the study (verdict and margin against the values)")
    common(sweep, fmt=False)


def _progress() -> Callable[[object], None] | None:
    """The progress line on a terminal: points done, verified, violations, time left."""
    if not sys.stderr.isatty():
        return None
    started = time.monotonic()

    def draw(report) -> None:
        done, width = len(report.points), 30
        run = sum(1 for p in report.points if not p.stored)
        left = report.total - done
        eta = (time.monotonic() - started) / run * left if run else 0.0
        filled = width * done // max(report.total, 1)
        sys.stderr.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{report.total} points, "
                         f"{report.count('verified')} verified, {report.count('violation')} violations, "
                         f"~{eta:.0f}s left ")
        sys.stderr.flush()

    return draw


def _render(args, reports) -> str:
    from ..reports.sweep import render_sweep, render_sweep_csv, render_sweep_json  # deferred: startup time

    if args.format == "json":
        return render_sweep_json(reports)
    if args.format == "csv":
        return render_sweep_csv(reports)
    return "\n\n".join(render_sweep(r, quiet=args.quiet) for r in reports)


def _cmd_sweep(args, out: _Output) -> int:
    protect = [args.plan] if args.plan else []
    for option, path in (("-o", args.output), ("--svg", args.svg)):
        if path:
            try:
                check_output(path, protect=protect + ([args.store] if args.store else []), keep_user_files=True)
            except InputError as problem:
                raise OutputPlace(option).error(problem) from None
    if args.report:
        if not args.store:
            raise InputError("sweep --report prints what a store holds: give --store FILE.sqlite")
        if args.plan or args.vary:
            raise InputError("sweep --report runs nothing: leave out the plan and --vary")
        from ..studies import stored_reports  # deferred: startup time

        reports = stored_reports(args.store)
        if not reports:
            out.info(f"{args.store} holds no points")
        interrupted = False
    else:
        if not args.plan:
            raise InputError("sweep needs a plan: circa-verify sweep PLAN.yaml --vary 'KIND(NAME)=FROM..TO/STEP'")
        plan = _plan_file(args.plan, "sweep")
        if args.svg:
            from ..reports.sweep_svg import check_drawable  # deferred: startup time
            from ..studies import parse_axes  # deferred: startup time

            check_drawable(parse_axes(args.vary or [], plan))
        bar = None if args.quiet else _progress()
        report = api.sweep(plan, args.vary or [], args.engine, backend=args.backend, workers=args.workers,
                           scheduler=args.scheduler, store=args.store, progress=bar)
        if bar is not None:
            sys.stderr.write("\n")
        reports, interrupted = [report], report.interrupted
    text = _render(args, reports)
    if args.output:
        write_output(args.output, text + "\n", OutputPlace("-o"), protect=protect, keep_user_files=True)
        out.info(f"sweep results written to {args.output}")
    else:
        out.result(text)
    if args.svg and reports:
        from ..reports.sweep_svg import write_sweep_svg  # deferred: startup time

        write_output(args.svg, lambda path: write_sweep_svg(reports[0], path), OutputPlace("--svg"),
                     protect=protect, keep_user_files=True)
        out.info(f"picture written to {args.svg}")
    if interrupted:
        sys.stderr.write("circa-verify: interrupted: the points done are written\n")
        return EXIT_INTERRUPTED
    if any(p.verdict == "internal error" for r in reports for p in r.points):
        return EXIT_INTERNAL
    return EXIT_OK if reports or args.report else EXIT_BAD_INPUT
