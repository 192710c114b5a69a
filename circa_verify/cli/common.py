"""What the ``circa-verify`` commands share (INTERFACE.md section 3): the
exit codes, the output streams, the plan a command is given, the times and
pages its options name, the progress shown while a search runs."""

from __future__ import annotations

import os
import shlex
import sys
from fractions import Fraction
from pathlib import Path
from typing import Callable, Sequence
from .. import api
from ..language.errors import InputError
from ..language.times import parse_time_text
from ..reports.output_files import OutputPlace, write_output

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


def _progress_bar(total: int) -> Callable[[int], None]:
    def draw(done: int) -> None:
        width = 40
        filled = width * done // max(total, 1)
        sys.stderr.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs")
        sys.stderr.flush()

    return draw


EXIT_OK, EXIT_VIOLATION, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_LIMIT = 0, 1, 2, 3, 4
