"""The CIRCA domain language: text to the typed model.

INTERFACE.md section 1 (seed, Figure 2 and "CIRCA"). ``grammar/circa.lark``
is parsed LALR(1) with positions; a Lark Transformer turns the tree into raw,
located pieces, and :func:`_build` checks them and builds the frozen model
of :mod:`circa_verify.model`. Every problem, from a stray character to a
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
import re
from dataclasses import dataclass
from fractions import Fraction
from importlib import resources
from pathlib import Path
from typing import Iterable, Sequence

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from .errors import InputError, did_you_mean, read_user_file
from ..model import BOOLEAN_VALUES, Domain, Feature, Kind, Literal, Outcome, SourceLocation, Transition, canon_name, canon_value
from .times import UNITS, parse_decimal

__all__ = ["parse_domain", "load_domain", "grammar_text", "FAILURE_FEATURE"]

#: The pseudo-feature of ``(failure T)``: the outcome that goes to FAILURE.
FAILURE_FEATURE = "failure"

_KINDS = {
    "EVENT": Kind.EVENT,
    "TEMPORAL": Kind.TEMPORAL,
    "RELIABLE_TEMPORAL": Kind.RELIABLE,
    "RELIABLE_TEMPORAL_": Kind.RELIABLE,
    "ACTION": Kind.ACTION,
}
_KIND_WORD = {
    Kind.EVENT: "EVENT",
    Kind.TEMPORAL: "TEMPORAL",
    Kind.RELIABLE: "RELIABLE-TEMPORAL",
    Kind.ACTION: "ACTION",
}
# timing keyword terminal -> canonical field name
_TIMING = {
    "MIN_DELAY": "MIN-DELAY",
    "MIN_DELAY_": "MIN-DELAY",
    "MAX_DELAY": "MAX-DELAY",
    "MAX_DELAY_": "MAX-DELAY",
    "WCET": "WORST-CASE-EXEC-TIME",
    "WCET_": "WORST-CASE-EXEC-TIME",
}
# which timing fields each kind needs (all others are errors)
_NEEDS = {
    Kind.EVENT: (),
    Kind.TEMPORAL: ("MIN-DELAY",),
    Kind.RELIABLE: ("MIN-DELAY", "MAX-DELAY"),
    Kind.ACTION: ("WORST-CASE-EXEC-TIME",),
}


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
        raise _syntax_error(error, text, lines, path) from None
    except LarkError as error:  # pragma: no cover - defensive: every lark failure is bad input
        raise InputError(f"cannot parse the domain: {error}", SourceLocation(path, 1, 1), source_line=_line(lines, 1)) from None
    try:
        items = _ToRaw().transform(tree)
    except VisitError as error:  # pragma: no cover - the transformer raises nothing itself
        raise InputError(f"cannot read the domain: {error.orig_exc}", SourceLocation(path, 1, 1), source_line=_line(lines, 1)) from None
    return _Builder(path, lines).build(items)


# ---------------------------------------------------------------------------
# syntax errors as sentences

_WORDS = {
    "_LPAR": "an opening parenthesis '('",
    "_RPAR": "a closing parenthesis",
    "_COLON": "':'",
    "_LBRACKET": "'['",
    "_RBRACKET": "']'",
    "NAME": "a name",
    "FEATURE_HEAD": "a feature declaration 'name: values...'",
    "NUMBER": "a number",
    "NOT": "NOT",
    "ONE_OF": "ONE-OF",
    "ONE_OF_": "ONE-OF",
    "DOMAIN": "DOMAIN",
    "FEATURES": "FEATURES",
    "INITIAL": "INITIAL",
    "GOALS": "GOALS",
    "EVENT": "EVENT",
    "TEMPORAL": "TEMPORAL",
    "RELIABLE_TEMPORAL": "RELIABLE-TEMPORAL",
    "RELIABLE_TEMPORAL_": "RELIABLE-TEMPORAL",
    "ACTION": "ACTION",
    "PRECONDS": "PRECONDS",
    "POSTCONDS": "POSTCONDS",
    "MIN_DELAY": "MIN-DELAY",
    "MIN_DELAY_": "MIN-DELAY",
    "MAX_DELAY": "MAX-DELAY",
    "MAX_DELAY_": "MAX-DELAY",
    "WCET": "WORST-CASE-EXEC-TIME",
    "WCET_": "WORST-CASE-EXEC-TIME",
    "$END": "the end of the file",
}
_BLOCKS = ("DOMAIN", "FEATURES", "INITIAL", "GOALS", "EVENT", "TEMPORAL", "RELIABLE_TEMPORAL", "ACTION")
_FIELDS = ("PRECONDS", "POSTCONDS", "MIN_DELAY", "MAX_DELAY", "WCET")
_KEYWORDS = {
    canon_name(word).upper(): word
    for word in (
        "DOMAIN", "FEATURES", "INITIAL", "GOALS", "EVENT", "TEMPORAL", "RELIABLE-TEMPORAL", "ACTION",
        "PRECONDS", "POSTCONDS", "MIN-DELAY", "MAX-DELAY", "WORST-CASE-EXEC-TIME", "NOT", "ONE-OF",
    )
}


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
        keyword = _KEYWORDS.get(canon_name(word).upper())
        return keyword if keyword else f"'{text}'"
    if token.type in _WORDS and token.type not in ("NAME", "NUMBER"):
        return _WORDS[token.type] if token.type.startswith("_") else text.upper()
    if token.type == "NUMBER":
        return f"the number {text}"
    keyword = _KEYWORDS.get(canon_name(text).upper())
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


def _syntax_error(error: UnexpectedInput, text: str, lines: Sequence[str], path: str) -> InputError:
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
        keyword = _KEYWORDS.get(canon_name(str(previous)).upper()) if previous is not None else None
        if previous is not None and previous.type == "NAME" and keyword and previous.line:
            # the contextual lexer read a keyword as the name it expected
            return InputError(f"found {keyword} where a name was expected", SourceLocation(path, previous.line,
                              previous.column), hint=f"{keyword} is a keyword: is a name missing before it?",
                              source_line=_line(lines, previous.line), width=len(str(previous)))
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
                          "with one parenthesis before ONE-OF", source_line=_line(lines, at_line),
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
    return InputError(message, SourceLocation(path, line, column), hint=hint, source_line=_line(lines, line), width=width)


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


def _line(lines: Sequence[str], number: int) -> str:
    """Line ``number`` as shown under an error: control characters become
    U+FFFD (one for one, so the caret stays aligned)."""
    return shown_line(lines[number - 1]) if 0 < number <= len(lines) else ""


def shown_line(text: str) -> str:
    """A source line fit for a terminal (see :func:`_line`)."""
    text = text.rstrip("\r\n")
    return "".join(c if c.isprintable() or c == "\t" else "\ufffd" for c in text)


# ---------------------------------------------------------------------------
# the tree as raw, located pieces


@dataclass(frozen=True)
class _RawLiteral:
    feature: Token
    values: tuple[Token, ...]
    one_of: bool
    negated: bool
    line: int
    column: int


@dataclass(frozen=True)
class _RawPost:
    """POSTCONDS: outcomes as lists of raw literals (one list, or a ONE-OF)."""

    outcomes: tuple[tuple[_RawLiteral, ...], ...]
    one_of: bool
    line: int
    column: int


@dataclass(frozen=True)
class _RawTime:
    number: Token
    unit: Token | None


@dataclass(frozen=True)
class _RawField:
    key: Token
    name: str  # PRECONDS, POSTCONDS, MIN-DELAY, MAX-DELAY, WORST-CASE-EXEC-TIME
    value: object


@dataclass(frozen=True)
class _RawTransition:
    kind: Token
    name: Token
    fields: tuple[_RawField, ...]


@dataclass(frozen=True)
class _RawBlock:
    keyword: Token
    what: str  # domain, features, initial, goals
    value: object


class _ToRaw(Transformer):
    """Parse tree -> raw pieces that keep their tokens (and so positions)."""

    def start(self, items):
        return list(items)

    def domain_decl(self, children):
        return _RawBlock(children[0], "domain", children[1])

    def features(self, children):
        return _RawBlock(children[0], "features", tuple(children[1:]))

    def feature_decl(self, children):
        return (children[0], tuple(children[1:]))

    def initial(self, children):
        return _RawBlock(children[0], "initial", children[1])

    def goals(self, children):
        return _RawBlock(children[0], "goals", children[1])

    def literal_list(self, children):
        return tuple(children)

    @v_args(meta=True)
    def positive(self, meta, children):
        feature, spec = children
        if isinstance(spec, tuple):
            return _RawLiteral(feature, spec, True, False, meta.line, meta.column)
        return _RawLiteral(feature, (spec,), False, False, meta.line, meta.column)

    @v_args(meta=True)
    def negative(self, meta, children):
        inner: _RawLiteral = children[1]
        return _RawLiteral(inner.feature, inner.values, inner.one_of, True, meta.line, meta.column)

    def one_of(self, children):
        return tuple(c for c in children if c.type == "NAME")

    def kind(self, children):
        return children[0]

    def transition(self, children):
        return _RawTransition(children[0], children[1], tuple(children[2:]))

    def preconds(self, children):
        return _RawField(children[0], "PRECONDS", children[-1])

    @v_args(meta=True)
    def post_list(self, meta, children):
        return _RawPost((tuple(children),), False, meta.line, meta.column)

    @v_args(meta=True)
    def post_oneof(self, meta, children):
        members = tuple(c.outcomes[0] for c in children if isinstance(c, _RawPost))
        return _RawPost(members, True, meta.line, meta.column)

    def postconds(self, children):
        return _RawField(children[0], "POSTCONDS", children[-1])

    def timing(self, children):
        key = children[0]
        return _RawField(key, _TIMING[key.type], children[-1])

    def time(self, children):
        return _RawTime(children[0], children[1] if len(children) > 1 else None)

    def unit(self, children):
        return children[0]


# ---------------------------------------------------------------------------
# checks and the model


class _Builder:
    """Raw pieces -> :class:`Domain`, with every semantic check located."""

    def __init__(self, path: str, lines: Sequence[str]) -> None:
        self.path = path
        self.lines = lines

    # -- errors ------------------------------------------------------------
    def error(self, message: str, line: int, column: int, *, hint: str | None = None, width: int = 1) -> InputError:
        return InputError(message, SourceLocation(self.path, line, column), hint=hint,
                          source_line=_line(self.lines, line), width=width)

    def at(self, token: Token, message: str, *, hint: str | None = None) -> InputError:
        text = str(token)
        width = len(text.rstrip(":").rstrip()) if token.type == "FEATURE_HEAD" else len(text)
        return self.error(message, token.line or 1, token.column or 1, hint=hint, width=width)

    def span(self, line: int, column: int) -> SourceLocation:
        return SourceLocation(self.path, line, column)

    # -- the whole file ----------------------------------------------------
    def build(self, items: Sequence[object]) -> Domain:
        blocks: dict[str, _RawBlock] = {}
        transitions: list[_RawTransition] = []
        for item in items:
            if isinstance(item, _RawTransition):
                transitions.append(item)
                continue
            if item.what in blocks:
                first = blocks[item.what].keyword
                raise self.at(item.keyword, f"a second {item.what.upper()} block",
                              hint=f"the first is at line {first.line}; merge them into one")
            blocks[item.what] = item

        if not transitions:
            raise self.error("the domain defines no transitions", 1, 1,
                             hint="a domain needs at least one EVENT, TEMPORAL, RELIABLE-TEMPORAL or ACTION")
        name = canon_name(str(blocks["domain"].value)) if "domain" in blocks else None
        declared = self.declared_features(blocks["features"]) if "features" in blocks else None

        # every literal of the file, with its role, for checks and inference
        initial_raw: tuple[_RawLiteral, ...] = blocks["initial"].value if "initial" in blocks else ()
        goals_raw: tuple[_RawLiteral, ...] = blocks["goals"].value if "goals" in blocks else ()
        for lit in initial_raw:
            self.check_not_failure(lit, "INITIAL")
        for lit in goals_raw:
            self.check_not_failure(lit, "GOALS")

        shaped = [self.shape_transition(raw) for raw in transitions]

        uses: list[_RawLiteral] = list(initial_raw) + list(goals_raw)
        for _, pre, outcomes, _ in shaped:
            uses.extend(pre)
            for outcome in outcomes:
                if outcome is not None:
                    uses.extend(outcome)

        if declared is not None:
            features = declared
            self.check_declared(uses, features)
        else:
            features = self.infer_features(sorted(uses, key=lambda lit: (lit.line, lit.column)))
        by_name = {f.name: f for f in features}

        initial = self.conjunction(initial_raw, by_name, "INITIAL")
        goals = self.conjunction(goals_raw, by_name, "GOALS")

        built: list[Transition] = []
        seen: dict[str, Token] = {}
        for (raw, pre, outcomes, timing) in shaped:
            tname = canon_name(str(raw.name))
            if tname in seen:
                raise self.at(raw.name, f"a second transition named {tname}",
                              hint=f"the first is at line {seen[tname].line}; transition names must be unique")
            seen[tname] = raw.name
            kind = _KINDS[raw.kind.type]
            pre_lits = self.conjunction(pre, by_name, f"the PRECONDS of {tname}")
            built_outcomes = tuple(
                Outcome(failure=True) if o is None
                else Outcome(tuple((canon_name(str(l.feature)), canon_value(str(l.values[0]))) for l in o))
                for o in outcomes
            )
            built.append(Transition(
                name=tname, kind=kind, pre=pre_lits, outcomes=built_outcomes,
                min_delay=timing.get("MIN-DELAY"), max_delay=timing.get("MAX-DELAY"),
                wcet=timing.get("WORST-CASE-EXEC-TIME"),
                span=self.span(raw.kind.line, raw.kind.column),
            ))
        return Domain(
            name=name,
            path=self.path,
            features=tuple(features),
            initial=initial,
            goals=goals,
            transitions=tuple(built),
            has_initial="initial" in blocks,
        )

    # -- features ----------------------------------------------------------
    def declared_features(self, block: _RawBlock) -> list[Feature]:
        features: list[Feature] = []
        seen: dict[str, Token] = {}
        for head, values in block.value:
            fname = canon_name(str(head).rstrip(":"))
            if fname == FAILURE_FEATURE:
                raise self.at(head, "failure is not a feature: it is the state (failure T) leads to",
                              hint="remove it from FEATURES; write (failure T) as a postcondition")
            if fname in seen:
                raise self.at(head, f"feature {fname} is declared twice",
                              hint=f"the first declaration is at line {seen[fname].line}")
            seen[fname] = head
            if not values:
                rest = _line(self.lines, head.line)[head.column - 1 + len(str(head)):].split(";")[0].split()
                keyword = _KEYWORDS.get(canon_name(rest[0]).upper()) if rest else None
                raise self.at(head, f"feature {fname} has an empty domain"
                              + (f": {rest[0]} is a keyword, not a value" if keyword else ""),
                              hint=f"list its values after the colon, e.g. {fname}: T nil")
            names: list[str] = []
            for value in values:
                v = canon_value(str(value))
                if v in names:
                    raise self.at(value, f"value {v} is listed twice for feature {fname}")
                names.append(v)
            features.append(Feature(fname, tuple(names), span=self.span(head.line, head.column), declared=True))
        return features

    def infer_features(self, uses: Sequence[_RawLiteral]) -> list[Feature]:
        """SEMANTICS/INTERFACE section 1: the values the file uses per
        feature; all within {T, nil} means boolean."""
        order: list[str] = []
        values: dict[str, list[str]] = {}
        spans: dict[str, SourceLocation] = {}
        for lit in uses:
            fname = canon_name(str(lit.feature))
            if fname not in values:
                order.append(fname)
                values[fname] = []
                spans[fname] = self.span(lit.feature.line, lit.feature.column)
            for token in lit.values:
                v = canon_value(str(token))
                if v not in values[fname]:
                    values[fname].append(v)
        features = []
        for fname in order:
            used = values[fname]
            domain = BOOLEAN_VALUES if set(used) <= set(BOOLEAN_VALUES) else tuple(used)
            features.append(Feature(fname, tuple(domain), span=spans[fname], declared=False))
        return features

    def check_declared(self, uses: Sequence[_RawLiteral], features: Sequence[Feature]) -> None:
        by_name = {f.name: f for f in features}
        for lit in uses:
            fname = canon_name(str(lit.feature))
            if fname not in by_name:
                message, hint = _unknown("feature", fname, by_name, "features")
                raise self.at(lit.feature, message, hint=hint)
            feature = by_name[fname]
            for token in lit.values:
                v = canon_value(str(token))
                if v not in feature.values:
                    close = did_you_mean(v, feature.values, f"values of {fname}")
                    if close.startswith("did you mean"):
                        raise self.at(token, f"{fname} has no value {v} ({close})")
                    raise self.at(token, f"{fname} has no value {v}", hint=close)

    # -- literals ----------------------------------------------------------
    def check_not_failure(self, lit: _RawLiteral, where: str) -> None:
        if canon_name(str(lit.feature)) == FAILURE_FEATURE:
            raise self.at(lit.feature, f"failure cannot appear in {where}",
                          hint="failure is not a feature: write (failure T) alone in a POSTCONDS list, "
                               "for a transition to the failure state")

    def conjunction(self, raws: Sequence[_RawLiteral], by_name: dict[str, Feature], where: str) -> tuple[Literal, ...]:
        literals: list[Literal] = []
        admitted: dict[str, frozenset[str]] = {}
        for raw in raws:
            lit = self.literal(raw, by_name[canon_name(str(raw.feature))])
            if not lit.allowed:
                raise self.error(f"{lit} excludes every value of {lit.feature}: {where} can never hold",
                                 raw.line, raw.column, hint=f"the values of {lit.feature}: "
                                 + " ".join(by_name[lit.feature].values))
            so_far = admitted.get(lit.feature, frozenset(by_name[lit.feature].values)) & lit.allowed
            if not so_far:
                raise self.error(f"{lit} contradicts an earlier literal on {lit.feature}: {where} can never hold",
                                 raw.line, raw.column)
            admitted[lit.feature] = so_far
            literals.append(lit)
        return tuple(literals)

    def literal(self, raw: _RawLiteral, feature: Feature) -> Literal:
        written: list[str] = []
        for token in raw.values:
            v = canon_value(str(token))
            if v in written:
                raise self.at(token, f"value {v} is listed twice in this ONE-OF")
            written.append(v)
        chosen = frozenset(written)
        allowed = frozenset(feature.values) - chosen if raw.negated else chosen
        return Literal(feature.name, allowed, raw.negated, tuple(written), span=self.span(raw.line, raw.column))

    # -- transitions -------------------------------------------------------
    def shape_transition(self, raw: _RawTransition):
        """Check the fields of one transition; return (raw, preconds,
        outcomes (None = failure), times)."""
        kind = _KINDS[raw.kind.type]
        tname = canon_name(str(raw.name))
        word = _KIND_WORD[kind]
        fields: dict[str, _RawField] = {}
        for field in raw.fields:
            if field.name in fields:
                raise self.at(field.key, f"{word} {tname} has a second {field.name}",
                              hint=f"the first is at line {fields[field.name].key.line}")
            fields[field.name] = field
        if "POSTCONDS" not in fields:
            raise self.at(raw.kind, f"{word} {tname} has no POSTCONDS",
                          hint="add POSTCONDS: ((feature value) ...), or ((failure T)) for a transition to failure")
        timing: dict[str, Fraction] = {}
        needs = _NEEDS[kind]
        for field_name in ("MIN-DELAY", "MAX-DELAY", "WORST-CASE-EXEC-TIME"):
            if field_name in fields and field_name not in needs:
                raise self.at(fields[field_name].key, f"{word} {tname} cannot have {field_name}",
                              hint=_extra_hint(kind, field_name))
        for field_name in needs:
            if field_name not in fields:
                raise self.at(raw.kind, f"{word} {tname} has no {field_name}",
                              hint=_missing_hint(kind, field_name))
            timing[field_name] = self.time(fields[field_name])
        if kind is Kind.RELIABLE:
            low, high = timing["MIN-DELAY"], timing["MAX-DELAY"]
            if high <= 0:
                raise self.at(fields["MAX-DELAY"].value.number, f"MAX-DELAY of {tname} must be greater than 0",
                              hint="a reliable temporal surely fires within MAX-DELAY")
            if low > high:
                raise self.at(fields["MIN-DELAY"].value.number,
                              f"MIN-DELAY of {tname} is greater than its MAX-DELAY",
                              hint=f"MIN-DELAY must be <= MAX-DELAY (line {fields['MAX-DELAY'].key.line})")
        if kind is Kind.ACTION and timing["WORST-CASE-EXEC-TIME"] <= 0:
            raise self.at(fields["WORST-CASE-EXEC-TIME"].value.number,
                          f"WORST-CASE-EXEC-TIME of {tname} must be greater than 0",
                          hint="an action takes time to run: a zero-time TAP loop would let time stop")

        pre: tuple[_RawLiteral, ...] = fields["PRECONDS"].value if "PRECONDS" in fields else ()
        for lit in pre:
            self.check_not_failure(lit, f"the PRECONDS of {tname}")
        post: _RawPost = fields["POSTCONDS"].value
        outcomes = tuple(self.outcome(member, tname) for member in post.outcomes)
        return raw, pre, outcomes, timing

    def outcome(self, member: tuple[_RawLiteral, ...], tname: str):
        failures = [lit for lit in member if canon_name(str(lit.feature)) == FAILURE_FEATURE]
        if failures:
            lit = failures[0]
            if lit.negated or lit.one_of or canon_value(str(lit.values[0])) != "T":
                raise self.error("failure can only be written (failure T)", lit.line, lit.column,
                                 hint="(failure T) sends the world to the failure state")
            if len(member) > 1:
                raise self.error("(failure T) must be the only postcondition of its outcome", lit.line, lit.column,
                                 hint="the failure state has no features to assign: drop the other assignments, "
                                      "or use (ONE-OF ((failure T)) (...)) for a transition that may fail")
            return None
        assigned: dict[str, _RawLiteral] = {}
        for lit in member:
            fname = canon_name(str(lit.feature))
            if lit.negated or lit.one_of:
                raise self.error(f"a postcondition assigns one value: write ({fname} value)", lit.line, lit.column,
                                 hint="NOT and ONE-OF belong in PRECONDS; for a nondeterministic outcome write "
                                      "POSTCONDS: (ONE-OF ((f a)) ((f b)))")
            if fname in assigned:
                raise self.error(f"{fname} is assigned twice in one outcome of {tname}", lit.line, lit.column,
                                 hint=f"the first assignment is at line {assigned[fname].line}")
            assigned[fname] = lit
        return member

    def time(self, field: _RawField) -> Fraction:
        raw: _RawTime = field.value
        try:
            number = parse_decimal(str(raw.number))
        except ValueError as problem:  # the grammar only lexes decimals: too many digits
            raise self.at(raw.number, f"time {raw.number}: {problem}") from None
        if number < 0:
            raise self.at(raw.number, f"{field.name} cannot be negative: {raw.number}")
        factor = Fraction(1)
        if raw.unit is not None:
            unit = str(raw.unit).lower()
            if unit not in UNITS:
                close = did_you_mean(unit, UNITS, "units")
                raise self.at(raw.unit, f"unknown time unit [{raw.unit}]",
                              hint=close if close.startswith("did") else
                              "units: [seconds] [s] [milliseconds] [ms] [microseconds] [us]")
            factor = UNITS[unit]
        return number * factor


def _unknown(what: str, name: str, choices: Iterable[str], plural: str) -> tuple[str, str | None]:
    """Message and hint for a name that does not exist."""
    hint = did_you_mean(name, choices, plural)
    if hint.startswith("did you mean"):
        return f"no {what} {name} ({hint})", None
    return f"no {what} {name}", hint


def _missing_hint(kind: Kind, field_name: str) -> str:
    if kind is Kind.TEMPORAL:
        return "a TEMPORAL may fire no sooner than MIN-DELAY after it is enabled: add e.g. MIN-DELAY: 30 [seconds]"
    if kind is Kind.RELIABLE:
        return "a RELIABLE-TEMPORAL fires between MIN-DELAY and MAX-DELAY: add both, e.g. MIN-DELAY: 50 [seconds] " \
               "and MAX-DELAY: 60 [seconds]"
    return "an ACTION needs its worst-case execution time, e.g. WORST-CASE-EXEC-TIME: 2.0 [seconds]"


def _extra_hint(kind: Kind, field_name: str) -> str:
    if kind is Kind.EVENT:
        return "events may happen at any time and have no delay bounds; use TEMPORAL for a minimum delay"
    if kind is Kind.TEMPORAL and field_name == "MAX-DELAY":
        return "a transition that surely fires by MAX-DELAY is a RELIABLE-TEMPORAL"
    if kind is Kind.ACTION:
        return "an action's timing is its WORST-CASE-EXEC-TIME; its response bound comes from the plan"
    return "WORST-CASE-EXEC-TIME belongs to actions; nonvolitional transitions have MIN-DELAY/MAX-DELAY"
