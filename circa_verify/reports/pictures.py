"""Pictures of the plan graph: Graphviz DOT text turned into SVG by ``dot``.

The DOT text itself comes from :mod:`circa_verify.reports.dot` (nodes as feature
cubes, arcs by kind, preempted transitions dashed, the counterexample in
red); this module only runs Graphviz's ``dot -Tsvg`` on it when the program
is installed, and says plainly what to install when it is not.
"""

from __future__ import annotations

import shutil
import subprocess

from ..language.errors import CircaError, EngineUnavailable

__all__ = ["GraphvizMissing", "GraphvizFailed", "dot_available", "dot_to_svg"]

#: How long ``dot`` may run on one graph (seconds).
DOT_TIMEOUT = 120


class GraphvizMissing(EngineUnavailable):
    """``--svg`` needs Graphviz's ``dot`` program, which is not installed
    (a missing tool, not bad input: the command line exits 3)."""


class GraphvizFailed(CircaError):
    """``dot`` ran but did not produce a picture."""


def dot_available(program: str = "dot") -> bool:
    """Whether Graphviz's ``dot`` is on the PATH."""
    return shutil.which(program) is not None


def dot_to_svg(dot_text: str, *, program: str = "dot") -> str:
    """The SVG that ``dot -Tsvg`` draws for ``dot_text``.

    Raises :class:`GraphvizMissing` when ``dot`` is not installed (``--dot
    FILE`` still writes the DOT text, which any Graphviz viewer draws), and
    :class:`GraphvizFailed` with dot's own message when it rejects the input.
    """
    executable = shutil.which(program)
    if executable is None:
        raise GraphvizMissing(
            f"--svg needs Graphviz's '{program}' program, which is not installed "
            "(install the 'graphviz' package, e.g. 'apt-get install graphviz' or 'brew install graphviz'; "
            "--dot FILE writes the DOT text without it)")
    try:
        completed = subprocess.run([executable, "-Tsvg"], input=dot_text.encode("utf-8"), capture_output=True,
                                   timeout=DOT_TIMEOUT, check=False)
    except subprocess.TimeoutExpired:
        raise GraphvizFailed(f"'{program}' did not finish drawing the graph within {DOT_TIMEOUT} s") from None
    except OSError as error:
        raise GraphvizFailed(f"cannot run '{executable}': {error.strerror}") from None
    if completed.returncode != 0 or not completed.stdout:
        message = completed.stderr.decode("utf-8", "replace").strip() or f"exit status {completed.returncode}"
        raise GraphvizFailed(f"'{program}' could not draw the graph: {message}")
    return completed.stdout.decode("utf-8")
