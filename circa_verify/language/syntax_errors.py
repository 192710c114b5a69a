"""Syntax errors of the CIRCA domain language as located sentences.

INTERFACE.md section 1: every problem in a ``.circa`` file is an
:class:`~circa_verify.language.errors.InputError` at ``file:line:col`` with
the source line, a caret and a hint. This module turns what the LALR(1)
parser of :mod:`circa_verify.language.grammar` could not read (an unexpected
token, character or end of file) into such an error: what was found, what
was expected there, in words, and a hint for the usual slips (a keyword
where a name was expected, a missing parenthesis, ONE-OF in the wrong
place, a time without its number).
"""

from __future__ import annotations

import re
import unicodedata
from typing import Iterable, Sequence

from lark import Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from .model import SourceLocation, canon_name
from .errors import InputError, did_you_mean, source_line
from .keywords import KEYWORD_TERMINALS, KEYWORDS
from .times import UNITS

__all__ = ["syntax_error"]

#: Each terminal of the grammar as a sentence says it.
_WORDS = {
    "_LPAR": "an opening parenthesis '('",
    "_RPAR": "a closing parenthesis",
    "_COLON": "':'",
    "_LBRACKET": "'['",
    "_RBRACKET": "']'",
    "NAME": "a name",
    "FEATURE_HEAD": "a feature declaration 'name: values...'",
    "NUMBER": "a number",
    **KEYWORD_TERMINALS,
    "$END": "the end of the file",
}
_BLOCKS = ("DOMAIN", "FEATURES", "INITIAL", "GOALS", "EVENT", "TEMPORAL", "RELIABLE_TEMPORAL", "ACTION")
_FIELDS = ("PRECONDS", "POSTCONDS", "MIN_DELAY", "MAX_DELAY", "WCET")


def _expected_text(expected: Iterable[str]) -> str:
    names = set(expected)
    if "_RPAR" in names:
        return _WORDS["_RPAR"]
    words: list[str] = []
    blocks = [b for b in _BLOCKS if b in names]
    if len(blocks) >= 4:
        words.append("a new block (" + ", ".join(_WORDS[b] for b in blocks) + ")")
        names -= set(_BLOCKS) | {"RELIABLE_TEMPORAL_"}
    fields = [f for f in _FIELDS if f in names]
    if len(fields) >= 3:
        words.append("a field (" + ", ".join(_WORDS[f] for f in fields) + ")")
        names -= set(_FIELDS) | {"MIN_DELAY_", "MAX_DELAY_", "WCET_"}
    for name in sorted(names):
        word = _WORDS.get(name, name)
        if word not in words:
            words.append(word)
    if not words:
        return "something else"
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def _found_text(token: Token) -> str:
    if token.type == "$END":
        return "the end of the file"
    text = str(token)
    if token.type == "FEATURE_HEAD":
        word = text.rstrip(":").strip()
        keyword = KEYWORDS.get(canon_name(word).upper())
        return keyword if keyword else f"'{text}'"
    if token.type in _WORDS and token.type not in ("NAME", "NUMBER"):
        return _WORDS[token.type] if token.type.startswith("_") else text.upper()
    if token.type == "NUMBER":
        return f"the number {text}"
    keyword = KEYWORDS.get(canon_name(text).upper())
    if keyword:
        return keyword
    return f"'{text}'"


def _open_paren(text: str, offset: int) -> tuple[int, int] | None:
    """The innermost '(' still open at ``offset`` (line, column), if any."""
    stack: list[tuple[int, int]] = []
    line, column = 1, 1
    in_comment = False
    for char in text[:offset]:
        if in_comment:
            if char == "\n":
                in_comment = False
        elif char == ";":
            in_comment = True
        elif char == "(":
            stack.append((line, column))
        elif char == ")" and stack:
            stack.pop()
        if char == "\n":
            line, column = line + 1, 1
        else:
            column += 1
    return stack[-1] if stack else None


def _close_keyword(token, expected) -> str:
    """``did you mean TEMPORAL?`` when ``token`` is one edit or so from a
    keyword that may stand where it does, else ``""``."""
    word = canon_name(str(token).rstrip(":")).upper()
    keywords = sorted({_WORDS[e] for e in expected if e in _WORDS and _WORDS[e].isupper()})
    close = did_you_mean(word, keywords, "keywords") if keywords else ""
    return close if close.startswith("did you mean") else ""


#: A name of the grammar (grammar/circa.lark, NAME): ASCII only.
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+*?!<>=\-]*")
_NAME_CHARACTERS = "letters, digits and - _ . + * ? ! < > ="
#: What ends a word of the file, whatever its characters.
_WORD_END = set("()[]:;")


def _non_ascii_name(text: str, offset: int, path: str, lines: Sequence[str]) -> InputError | None:
    """The error for a word with a non-ASCII character at ``offset`` (the
    lexer stops inside it, so it is shown whole), or None."""
    def inside(char: str) -> bool:
        return not char.isspace() and char not in _WORD_END

    if not 0 <= offset < len(text) or not inside(text[offset]):
        return None
    start, end = offset, offset
    while start > 0 and inside(text[start - 1]):
        start -= 1
    while end < len(text) and inside(text[end]):
        end += 1
    word = text[start:end]
    if word.isascii():
        return None
    line = text.count("\n", 0, start) + 1
    column = start - (text.rfind("\n", 0, start) + 1) + 1
    others = "".join(dict.fromkeys(c for c in word if not c.isascii()))
    hint = f"{', '.join(repr(c) for c in others)} {'is' if len(others) == 1 else 'are'} not ASCII"
    # accents dropped, dashes made '-': lumière -> lumiere, emergency–alert -> emergency-alert
    folded = "".join(c if c.isascii() else "-" if unicodedata.category(c) == "Pd" else ""
                     for c in unicodedata.normalize("NFKD", word))
    if _NAME.fullmatch(folded):
        hint += f": write, e.g., {folded}"
    return InputError(f"'{word}' is not a name: names must be ASCII ({_NAME_CHARACTERS})",
                      SourceLocation(path, line, column), hint=hint, source_line=source_line(lines, line),
                      width=len(word))


def syntax_error(error: UnexpectedInput, text: str, lines: Sequence[str], path: str) -> InputError:
    if isinstance(error, UnexpectedToken) and error.token.type != "$END" and error.token.start_pos is not None:
        at = error.token.start_pos
    else:
        at = error.pos_in_stream if isinstance(error, UnexpectedCharacters) else -1
    non_ascii = _non_ascii_name(text, at, path, lines) if at is not None else None
    if non_ascii is not None:
        return non_ascii
    hint = None
    width = 1
    if isinstance(error, UnexpectedToken):
        token = error.token
        expected = set(error.expected)
        if token.type == "$END":
            line, column = _end_position(text)
            offset = len(text)
        else:
            line, column = token.line or 1, token.column or 1
            offset = token.start_pos if token.start_pos is not None else len(text)
            width = len(str(token).rstrip(":").rstrip()) if token.type == "FEATURE_HEAD" else len(str(token))
        found = _found_text(token)
        previous = (getattr(error, "token_history", None) or [None])[-1]
        keyword = KEYWORDS.get(canon_name(str(previous)).upper()) if previous is not None else None
        if previous is not None and previous.type == "NAME" and keyword and previous.line:
            # the contextual lexer read a keyword as the name it expected
            return InputError(f"found {keyword} where a name was expected", SourceLocation(path, previous.line,
                              previous.column), hint=f"{keyword} is a keyword: is a name missing before it?",
                              source_line=source_line(lines, previous.line), width=len(str(previous)))
    elif isinstance(error, UnexpectedCharacters):
        line, column = error.line, error.column
        offset = error.pos_in_stream
        expected = set(error.allowed or ())
        char = text[offset] if 0 <= offset < len(text) else ""
        found = f"the character {_char_text(char)}"
    elif isinstance(error, UnexpectedEOF):
        line, column = _end_position(text)
        offset = len(text)
        expected = set(error.expected or ())
        found = "the end of the file"
    else:  # pragma: no cover - lark has no other UnexpectedInput
        line, column, offset, expected, found = 1, 1, 0, set(), "something unexpected"
    wanted = _expected_text(expected) if expected else None
    message = f"found {found} where {wanted} was expected" if wanted else f"unexpected {found}"
    token = error.token if isinstance(error, UnexpectedToken) else None
    history = getattr(error, "token_history", None) or []
    previous = history[-1] if history else None
    nested = re.search(r"\(\s*(ONE[-_]OF)\s*\(\s*$", text[:offset], re.IGNORECASE) \
        if token is not None and token.type == "_LPAR" else None
    if nested is not None:
        # ``((ONE-OF ((f v)) ((f w))))``: the outcomes' ONE-OF read as a literal's feature
        start = nested.start(1)
        at_line = text.count("\n", 0, start) + 1
        at_column = start - (text.rfind("\n", 0, start) + 1) + 1
        return InputError("ONE-OF of outcomes inside a list of literals", SourceLocation(path, at_line, at_column),
                          hint="several outcomes replace the whole list: POSTCONDS: (ONE-OF ((f v)) ((f w))), "
                          "with one parenthesis before ONE-OF", source_line=source_line(lines, at_line),
                          width=len(nested.group(1)))
    if token is not None and previous is not None and previous.type == "_LPAR" \
            and token.type in ("NAME", "NOT", "ONE_OF", "ONE_OF_") and {"_LPAR", "_RPAR"} <= expected:
        # ``(NOT (x T))`` or ``(x T)`` where a list of literals was expected
        message = f"found {found} where an opening parenthesis '(' (a literal) was expected"
        hint = "a list of literals has its own parentheses: ((f v) (NOT (f v)) (f (ONE-OF v w)))"
    elif token is not None and previous is not None and token.type == "NAME" and previous.type == "NAME" \
            and expected == {"_RPAR"}:
        before = re.search(r"\(\s*([^\s()\[\];]+)\s*$", text[: previous.start_pos or 0])
        feature = before.group(1) if before else "f"
        hint = f"a literal names one value; for several write ({feature} (ONE-OF {previous} {token}))"
    elif token is not None and token.type in ("NAME", "FEATURE_HEAD") \
            and not (previous is not None and previous.type == "NUMBER") \
            and (keyword_hint := _close_keyword(token, expected)):
        # a misspelt keyword (``TEMPORL``) where a keyword may stand
        hint = keyword_hint
        if "_RPAR" in expected:  # "where a closing parenthesis was expected" would mislead
            message = f"'{str(token).rstrip(':').strip()}' is not a keyword"
    elif "_RPAR" in expected:
        opened = _open_paren(text, offset)
        others = sorted({_expected_text([e]) for e in expected if e != "_RPAR"})
        if opened:
            hint = f"the '(' at line {opened[0]}, column {opened[1]} is not closed"
        elif others:
            hint = "expected ')' or " + " or ".join(others)
    elif token is not None and previous is not None and previous.type == "NUMBER" \
            and str(token).rstrip(":").strip().lower() in UNITS:
        hint = f"write the unit in brackets: {previous} [{str(token).rstrip(':').strip()}]"
    elif expected & {"NUMBER"}:
        hint = "a time is a decimal number with an optional unit, e.g. 30 [seconds] or 500 [ms]"
    elif token is not None and token.type in ("NAME", "FEATURE_HEAD"):
        word = canon_name(str(token).rstrip(":")).upper()
        keywords = sorted({_WORDS[e] for e in expected if e in _WORDS and _WORDS[e].isupper()})
        close = did_you_mean(word, keywords, "keywords") if keywords else ""
        if close.startswith("did you mean"):
            hint = close
        elif "FEATURE_HEAD" in expected:
            hint = "a feature is declared as  name: value value ..."
    return InputError(message, SourceLocation(path, line, column), hint=hint, source_line=source_line(lines, line), width=width)


def _char_text(char: str) -> str:
    if not char:
        return "nothing"
    if char.isprintable() and not char.isspace():
        return f"'{char}'"
    return f"U+{ord(char):04X}"


def _end_position(text: str) -> tuple[int, int]:
    stripped = text.rstrip()
    if not stripped:
        return 1, 1
    line = stripped.count("\n") + 1
    column = len(stripped) - (stripped.rfind("\n") + 1) + 1
    return line, column
