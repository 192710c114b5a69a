"""The files the command writes: reports, pictures, certificates and plans.

INTERFACE.md section 3: an output path that cannot be written never costs
the user the verdict. The command computes and prints its verdict first and
writes its files after; a file that cannot be written (a missing folder, an
existing file without ``--force``, a path that is one of the inputs, a
permission) is then bad input, located where the path was given: at the
plan's key (``certificate:``) with its line, or by the option that named it.
Nothing the user wrote is written over: an input of the run is refused, and
every file is written whole or not at all
(:func:`~circa_verify.language.files.write_text_atomically`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Sequence

from ..language.errors import InputError, SourceLocation
from ..language.files import write_text_atomically

__all__ = ["OutputPlace", "check_output", "refuse_inputs", "write_output"]

#: Files the user writes by hand: a report, picture or certificate never
#: replaces one (the plan files synth and taps write are named with -o).
_USER_FILE_SUFFIXES = (".circa", ".yaml", ".yml")


class OutputPlace:
    """Where an output path was given: ``option`` (``--timeline``), or the
    plan key whose value is at ``span`` and ``width`` characters wide
    (``certificate:``), for the located error."""

    def __init__(self, option: str, span: SourceLocation | None = None, hint: str | None = None,
                 width: int = 1) -> None:
        self.option = option
        self.span = span
        self.hint = hint
        self.width = width

    def error(self, problem: InputError) -> InputError:
        """``problem`` (what is wrong with the path) located at this place."""
        hint = "; ".join(h for h in (problem.hint, self.hint) if h) or None
        if self.span is not None:
            return InputError(f"{self.option} {problem.message}", self.span, hint=hint, width=self.width)
        return InputError(f"{self.option}: {problem.message}", hint=hint)


def refuse_inputs(path: str, protect: Sequence[str]) -> None:
    """Raise InputError if ``path`` is (or links to) one of the inputs."""
    target = Path(path)
    for source in protect:
        try:
            if target.exists() and target.resolve() == Path(source).resolve():
                raise InputError(f"refusing to overwrite the input file {source}", hint="choose another output path")
        except OSError:
            pass


def check_output(path: str, *, force: bool = True, protect: Sequence[str] = (), keep_user_files: bool = False) -> None:
    """Raise InputError unless ``path`` can be written now: not an input the
    user wrote, not an existing file without ``force`` (nor, with
    ``keep_user_files``, an existing domain or plan file), in a folder that
    exists."""
    if not path.strip():
        raise InputError("the output path is empty", hint="name the file to write")
    try:
        _check_output_path(path, force, protect, keep_user_files)
    except OSError as error:   # a name too long for the file system (ENAMETOOLONG), say
        raise InputError(f"cannot write {path}: {error.strerror or error}") from None


def _check_output_path(path: str, force: bool, protect: Sequence[str], keep_user_files: bool) -> None:
    target = Path(path)
    refuse_inputs(path, protect)
    if target.is_dir():
        raise InputError(f"cannot write {path}: it is a folder")
    if target.exists() and not force:
        raise InputError(f"{path} exists already", hint="pass --force to overwrite it, or choose another path")
    if keep_user_files and target.suffix.lower() in _USER_FILE_SUFFIXES and target.exists():
        raise InputError(f"refusing to write over {path}: it looks like a domain or plan file",
                         hint="name the report .txt, .json, .sarif or .xml, and the certificate .cert.json")
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"cannot write {path}: the folder {parent} does not exist",
                         hint=f"create it (mkdir -p {parent}), or choose another path")


def write_output(path: str, content: str | Callable[[str], None], place: OutputPlace, *, force: bool = True,
                 protect: Sequence[str] = (), keep_user_files: bool = False) -> None:
    """Write ``content`` (text, or a function that writes the file at the
    path it is given) to ``path``, after :func:`check_output`; any reason it
    cannot be written is an InputError located at ``place``."""
    try:
        check_output(path, force=force, protect=protect, keep_user_files=keep_user_files)
        if callable(content):
            content(path)
        else:
            write_text_atomically(path, content)
    except InputError as problem:
        raise place.error(problem) from None
    except OSError as error:
        raise place.error(InputError(f"cannot write {path}: {error.strerror or error}")) from None
