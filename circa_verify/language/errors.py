"""One exception root for bad input, each error located in the user's file.

Violations of a controller are results, never exceptions (STYLE.md, habit 4);
only bad input raises, and the command line turns it into exit status 2 with
``file:line:col: error: ...``, the offending line and a caret.
"""

from __future__ import annotations

import difflib
from typing import Iterable, Sequence

from .model import SourceLocation

__all__ = [
    "CircaError",
    "InputError",
    "SourceLocation",
    "did_you_mean",
    "shown_line",
    "source_line",
    "EngineUnavailable",
]


class CircaError(Exception):
    """Root of every error circa_verify raises on purpose."""


class InputError(CircaError, ValueError):
    """Bad input, located in the file it came from.

    ``str(error)`` is the full, user-facing report: the location, the message,
    the source line with a caret under the column, and an optional hint.
    """

    def __init__(
        self,
        message: str,
        location: SourceLocation | None = None,
        *,
        hint: str | None = None,
        source_line: str | None = None,
        width: int = 1,
    ) -> None:
        self.message = message
        self.location = location
        self.hint = hint
        self.source_line = source_line
        self.width = max(1, width)
        super().__init__(self.render())

    def render(self) -> str:
        where = f"{self.location}: " if self.location else ""
        lines = [f"{where}error: {self.message}"]
        if self.location is not None:
            text = self.source_line
            if text is None:
                text = _read_line(self.location.path, self.location.line)
            if text is not None:
                text = text.rstrip("\r\n").expandtabs(1)
                lines.append(f"  {text}")
                caret_at = max(0, self.location.column - 1)
                lines.append("  " + " " * caret_at + "^" * self.width)
        if self.hint:
            lines.append(f"  hint: {self.hint}")
        return "\n".join(lines)


class EngineUnavailable(CircaError):
    """A program circa_verify runs is not installed (Graphviz's ``dot``,
    for pictures): a missing tool, not bad input (exit status 3). Every
    engine of circa_verify itself always ships and is imported plainly."""


def _read_line(path: str, line: int) -> str | None:
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            for number, text in enumerate(handle, start=1):
                if number == line:
                    return text
    except OSError:
        return None
    return None


def shown_line(text: str) -> str:
    """A source line fit for a terminal: control characters become U+FFFD
    (one for one, so the caret under an error stays aligned)."""
    text = text.rstrip("\r\n")
    return "".join(c if c.isprintable() or c == "\t" else "\ufffd" for c in text)


def source_line(lines: Sequence[str], number: int) -> str:
    """Line ``number`` (1-based) of ``lines`` as shown under an error
    (:func:`shown_line`), or ``""`` past the end."""
    return shown_line(lines[number - 1]) if 0 < number <= len(lines) else ""


def did_you_mean(name: str, choices: Iterable[str], what: str = "") -> str:
    """A hint naming the closest choices, or listing what exists.

    >>> did_you_mean("emergncy", ["emergency", "robot-position"])
    'did you mean emergency?'
    """
    options: Sequence[str] = sorted(set(choices))
    close = difflib.get_close_matches(name, options, n=3, cutoff=0.6)
    if close:
        return "did you mean " + " or ".join(close) + "?"
    if not options:
        return f"no {what or 'names'} are defined"
    shown = ", ".join(options[:12]) + (", ..." if len(options) > 12 else "")
    return f"the {what or 'names'} that exist: {shown}"
