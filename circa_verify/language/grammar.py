"""The CIRCA domain language: text to the typed model.

INTERFACE.md section 1 (seed, Figure 2 and "CIRCA"). ``grammar/circa.lark``
is parsed LALR(1) with positions here; what the parser cannot read is
explained by :mod:`circa_verify.language.syntax_errors`, and
:mod:`circa_verify.language.domain_builder` turns the tree into the checked,
frozen model of :mod:`circa_verify.language.model`. Every problem, from a stray character to a
temporal without MIN-DELAY, is an :class:`~circa_verify.language.errors.InputError`
located at ``file:line:col`` with the source line, a caret and a hint.

>>> domain = parse_domain('''
... EVENT light-on
...   PRECONDS: ((light nil))
...   POSTCONDS: ((light T))
... ''', "lamp.circa")
>>> domain.feature("light").values
('T', 'nil')
"""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from lark import Lark
from lark.exceptions import LarkError, UnexpectedInput

from .model import Domain, SourceLocation
from .domain_builder import domain_from_tree
from .errors import InputError, shown_line, source_line
from .limits import read_user_file
from .syntax_errors import syntax_error

__all__ = ["parse_domain", "load_domain", "grammar_text"]


def grammar_text() -> str:
    """The text of ``grammar/circa.lark``.

    An installed wheel carries it as the package ``circa_verify._grammar``;
    a source checkout imported directly (``python -m pytest`` from the
    project's root puts the source tree first on ``sys.path``) reads it from
    the top-level ``grammar/`` folder beside the package.
    """
    try:
        return resources.files("circa_verify._grammar").joinpath("circa.lark").read_text(encoding="utf-8")
    except ModuleNotFoundError:
        beside = Path(__file__).resolve().parents[2] / "grammar" / "circa.lark"
        return beside.read_text(encoding="utf-8")


@functools.lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark(grammar_text(), parser="lalr", lexer="contextual", propagate_positions=True, maybe_placeholders=False)


# ---------------------------------------------------------------------------
# public entry points


def load_domain(path: str) -> Domain:
    """Read and parse a ``.circa`` file (UTF-8).

    A missing, unreadable or undecodable file is an :class:`InputError`.
    """
    path = str(path)
    text = read_user_file(path, "domain", shown_line)
    return parse_domain(text, path)


def parse_domain(text: str, path: str) -> Domain:
    """Parse the text of a domain file; ``path`` names it in every error."""
    if text.startswith("\ufeff"):
        text = " " + text[1:]  # a byte-order mark: keep the columns
    lines = text.split("\n")  # lark counts lines by "\n" only
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as error:
        raise syntax_error(error, text, lines, path) from None
    except LarkError as error:  # pragma: no cover - defensive: every lark failure is bad input
        raise InputError(f"cannot parse the domain: {error}", SourceLocation(path, 1, 1),
                         source_line=source_line(lines, 1)) from None
    return domain_from_tree(tree, path, lines)
