"""The limits on what circa_verify reads, and the one reader that keeps them.

INTERFACE.md section 3: a file too large to be a domain, plan, certificate
or trace is bad input (exit 2), refused before it is read whole; so is a
number or a nesting too large for any real model. Every file the tool reads
goes through :func:`read_limited` (text files through :func:`read_user_file`,
JSON through :func:`load_json_file`), so the limits are stated here, once,
and in the README:

========================  =================  =================================
what                      limit              why
========================  =================  =================================
domain, plan (text)       16 MiB             the largest shipped model is 5 KB
certificate (JSON)        256 MiB            a zone certificate grows about 5x
                                             per alarm of the alarms family:
                                             1.2 MB at 5 alarms, 5.9 MB at 6
trace, counterexample     64 MiB             a run of thousands of steps is
                                             a few MB
an integer in JSON,       100 digits         no index or tick count has more
a rule index in a plan
JSON or YAML nesting      100 levels         a certificate nests 6 deep
========================  =================  =================================

A time written as a decimal (domain, plan, command line) has at most 40
digits and an exponent of at most 40 (:data:`~circa_verify.language.times.MAX_DIGITS`).
A file that is not a regular file (``/dev/zero``, a FIFO) is refused before
it is opened for reading, so it cannot hang the reader.
"""

from __future__ import annotations

import json
import os
import stat
from typing import Any

from .errors import InputError, SourceLocation

__all__ = [
    "MAX_TEXT_BYTES",
    "MAX_CERTIFICATE_BYTES",
    "MAX_TRACE_BYTES",
    "MAX_INTEGER_DIGITS",
    "MAX_NESTING",
    "size_text",
    "read_limited",
    "read_user_file",
    "load_json_file",
    "check_nesting",
]

MiB = 1 << 20
#: The largest domain or plan file read (bytes).
MAX_TEXT_BYTES = 16 * MiB
#: The largest certificate read (bytes).
MAX_CERTIFICATE_BYTES = 256 * MiB
#: The largest trace (counterexample, replay file) read (bytes).
MAX_TRACE_BYTES = 64 * MiB
#: The most digits of an integer in JSON, or of a rule index in a plan.
MAX_INTEGER_DIGITS = 100
#: The deepest nesting of JSON arrays and objects, or of YAML collections.
MAX_NESTING = 100

#: What each kind of file may weigh (the ``what`` of :func:`read_limited`).
_LIMITS = {"domain": MAX_TEXT_BYTES, "plan": MAX_TEXT_BYTES, "certificate": MAX_CERTIFICATE_BYTES,
           "trace": MAX_TRACE_BYTES}


def size_text(size: int) -> str:
    """A byte count for people: ``16 MiB``, ``1.5 GiB``, ``812 bytes``.

    >>> size_text(16 << 20), size_text(3 << 29), size_text(812)
    ('16 MiB', '1.5 GiB', '812 bytes')
    """
    for unit, factor in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if size >= factor:
            value = size / factor
            return f"{value:.1f}".rstrip("0").rstrip(".") + f" {unit}"
    return f"{size} bytes"


def read_limited(path: str, what: str) -> bytes:
    """The bytes of the ``what`` file at ``path`` (``domain``, ``plan``,
    ``certificate`` or ``trace``), or an InputError when it is missing, not a
    regular file, unreadable, or larger than its limit (at most limit + 1
    bytes are ever read, so a file that grows as it is read is caught too)."""
    limit = _LIMITS[what]
    try:
        # O_NONBLOCK: opening a FIFO with no writer must not wait for one
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise InputError(f"no such {what} file: {path}") from None
    except IsADirectoryError:
        raise InputError(f"{path} is a directory, not a {what} file") from None
    except OSError as error:
        raise InputError(f"cannot read {what} file {path}: {error.strerror or error}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise InputError(f"{path} is a directory, not a {what} file")
        if not stat.S_ISREG(info.st_mode):
            raise InputError(f"{path} is not a regular file (a device, FIFO or socket): not a {what} file",
                             hint=f"give the {what} as a file on disk")
        if info.st_size > limit:
            raise _too_large(path, what, info.st_size, limit)
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb") as handle:
            fd = -1   # the handle closes it
            data = handle.read(limit + 1)
    except OSError as error:
        raise InputError(f"cannot read {what} file {path}: {error.strerror or error}") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(data) > limit:
        raise _too_large(path, what, None, limit)
    return data


def _too_large(path: str, what: str, size: int | None, limit: int) -> InputError:
    weighs = f"{size_text(size)}" if size is not None else f"more than {size_text(limit)}"
    return InputError(f"{path} is too large for a {what} file: {weighs}, the limit is {size_text(limit)}",
                      hint="INTERFACE.md section 3: a larger file is refused before it is read (see the "
                           "README, 'Limits')")


def read_user_file(path: str, what: str, shown_line=lambda text: text) -> str:
    """The text of a file the user wrote (UTF-8), or a located InputError.

    ``what`` names the file in messages (``domain``, ``plan``,
    ``certificate``); a missing file, a directory, a device, an unreadable
    or too large file (:func:`read_limited`) and an undecodable byte
    (located at its line and column, in characters) are all bad input.
    """
    data = read_limited(path, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        line_start = data.rfind(b"\n", 0, error.start) + 1
        column = len(data[line_start:error.start].decode("utf-8", "replace")) + 1
        raw_lines = data.split(b"\n")
        shown = shown_line(raw_lines[line - 1].decode("utf-8", "replace")) if line <= len(raw_lines) else ""
        raise InputError(f"the file is not valid UTF-8 (byte 0x{data[error.start]:02x})",
                         SourceLocation(path, line, column), source_line=shown,
                         hint=f"save the {what} file as UTF-8 text") from None


class _JsonLimit(ValueError):
    """An integer with too many digits, raised from inside the JSON scanner."""


def _integer(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INTEGER_DIGITS:
        raise _JsonLimit(f"an integer of {digits} digits (at most {MAX_INTEGER_DIGITS})")
    return int(text)


def load_json_file(path: str, what: str, *, hint: str | None = None) -> Any:
    """The JSON data of the ``what`` file at ``path`` (``certificate`` or
    ``trace``), within the limits of this module: its size, the digits of
    its integers, its nesting. Every failure is a located InputError."""
    text = read_user_file(path, what)
    try:
        data = json.loads(text, parse_int=_integer)
    except json.JSONDecodeError as error:
        raise InputError(f"not a JSON {what}: {error.msg}", SourceLocation(path, error.lineno, error.colno),
                         hint=hint) from None
    except _JsonLimit as error:
        raise InputError(f"{path}: {error} is out of range for a {what}", hint=hint) from None
    except RecursionError:
        raise InputError(f"{path}: the JSON is nested more than {MAX_NESTING} levels deep: not a {what}",
                         hint=hint) from None
    check_nesting(data, f"{path}: the JSON", what)
    return data


def check_nesting(data: Any, where: str, what: str) -> None:
    """Raise InputError if lists and dicts in ``data`` nest deeper than
    :data:`MAX_NESTING` (iteratively: the check itself cannot recurse)."""
    stack = [(data, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children = item.values()
        elif isinstance(item, list):
            children = item
        else:
            continue
        if depth > MAX_NESTING:
            raise InputError(f"{where} is nested more than {MAX_NESTING} levels deep: not a {what}")
        stack.extend((child, depth + 1) for child in children)
