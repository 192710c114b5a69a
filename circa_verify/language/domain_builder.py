"""The parse tree of a ``.circa`` file to the typed model, every check located.

INTERFACE.md section 1 (seed, Figure 2 and "CIRCA"); the model is
:mod:`circa_verify.language.model`. A Lark Transformer turns the tree that
:mod:`circa_verify.language.grammar` parsed into raw, located pieces; the
builder checks them (declared features and values, the timing fields each
kind of transition needs, outcomes that assign each feature once, FAILURE
only as an outcome) and builds the frozen :class:`~circa_verify.language.model.Domain`.
Every problem is an :class:`~circa_verify.language.errors.InputError` at
``file:line:col`` with the source line, a caret and a hint.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Iterable, NamedTuple, Sequence

from lark import Token, Transformer, Tree, v_args
from lark.exceptions import VisitError

from .model import BOOLEAN_VALUES, Domain, Feature, Kind, Literal, Outcome, SourceLocation, Transition, canon_name, canon_value
from .errors import InputError, did_you_mean, source_line
from .keywords import KEYWORDS, TIMING_FIELDS
from .times import UNITS, parse_decimal, unit_factor

__all__ = ["domain_from_tree", "FAILURE_FEATURE"]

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
# which timing fields each kind needs (all others are errors)
_NEEDS = {
    Kind.EVENT: (),
    Kind.TEMPORAL: ("MIN-DELAY",),
    Kind.RELIABLE: ("MIN-DELAY", "MAX-DELAY"),
    Kind.ACTION: ("WORST-CASE-EXEC-TIME",),
}


def domain_from_tree(tree: Tree, path: str, lines: Sequence[str]) -> Domain:
    """The domain of a parsed ``.circa`` file (``lines``: its text, for errors)."""
    try:
        items = _ToRaw().transform(tree)
    except VisitError as error:  # pragma: no cover - the transformer raises nothing itself
        raise InputError(f"cannot read the domain: {error.orig_exc}", SourceLocation(path, 1, 1),
                         source_line=source_line(lines, 1)) from None
    return _Builder(path, lines).build(items)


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
    """A time as written: its number and its unit in brackets (if any)."""

    number: Token
    unit: Token | None


@dataclass(frozen=True)
class _RawPart:
    """A part introduced by a keyword, as written: a block of the file (its
    ``name`` domain, features, initial or goals) or a field of a transition
    (PRECONDS, POSTCONDS, MIN-DELAY, MAX-DELAY, WORST-CASE-EXEC-TIME)."""

    keyword: Token
    name: str
    value: object


class _RawTransition(NamedTuple):
    """A transition block as written: its kind keyword, its name and its fields."""

    kind: Token
    name: Token
    fields: tuple[_RawPart, ...]


class _ToRaw(Transformer):
    """Parse tree -> raw pieces that keep their tokens (and so positions)."""

    def start(self, items):
        return list(items)

    def domain_decl(self, children):
        return _RawPart(children[0], "domain", children[1])

    def features(self, children):
        return _RawPart(children[0], "features", tuple(children[1:]))

    def feature_decl(self, children):
        return (children[0], tuple(children[1:]))

    def initial(self, children):
        return _RawPart(children[0], "initial", children[1])

    def goals(self, children):
        return _RawPart(children[0], "goals", children[1])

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
        return _RawPart(children[0], "PRECONDS", children[-1])

    @v_args(meta=True)
    def post_list(self, meta, children):
        return _RawPost((tuple(children),), False, meta.line, meta.column)

    @v_args(meta=True)
    def post_oneof(self, meta, children):
        members = tuple(c.outcomes[0] for c in children if isinstance(c, _RawPost))
        return _RawPost(members, True, meta.line, meta.column)

    def postconds(self, children):
        return _RawPart(children[0], "POSTCONDS", children[-1])

    def timing(self, children):
        key = children[0]
        return _RawPart(key, TIMING_FIELDS[key.type], children[-1])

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
                          source_line=source_line(self.lines, line), width=width)

    def at(self, token: Token, message: str, *, hint: str | None = None) -> InputError:
        text = str(token)
        width = len(text.rstrip(":").rstrip()) if token.type == "FEATURE_HEAD" else len(text)
        return self.error(message, token.line or 1, token.column or 1, hint=hint, width=width)

    def span(self, line: int, column: int) -> SourceLocation:
        return SourceLocation(self.path, line, column)

    # -- the whole file ----------------------------------------------------
    def build(self, items: Sequence[object]) -> Domain:
        blocks: dict[str, _RawPart] = {}
        transitions: list[_RawTransition] = []
        for item in items:
            if isinstance(item, _RawTransition):
                transitions.append(item)
                continue
            if item.name in blocks:
                first = blocks[item.name].keyword
                raise self.at(item.keyword, f"a second {item.name.upper()} block",
                              hint=f"the first is at line {first.line}; merge them into one")
            blocks[item.name] = item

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
    def declared_features(self, block: _RawPart) -> list[Feature]:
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
                rest = source_line(self.lines, head.line)[head.column - 1 + len(str(head)):].split(";")[0].split()
                keyword = KEYWORDS.get(canon_name(rest[0]).upper()) if rest else None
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
        fields: dict[str, _RawPart] = {}
        for field in raw.fields:
            if field.name in fields:
                raise self.at(field.keyword, f"{word} {tname} has a second {field.name}",
                              hint=f"the first is at line {fields[field.name].keyword.line}")
            fields[field.name] = field
        if "POSTCONDS" not in fields:
            raise self.at(raw.kind, f"{word} {tname} has no POSTCONDS",
                          hint="add POSTCONDS: ((feature value) ...), or ((failure T)) for a transition to failure")
        timing: dict[str, Fraction] = {}
        needs = _NEEDS[kind]
        for field_name in ("MIN-DELAY", "MAX-DELAY", "WORST-CASE-EXEC-TIME"):
            if field_name in fields and field_name not in needs:
                raise self.at(fields[field_name].keyword, f"{word} {tname} cannot have {field_name}",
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
                              hint=f"MIN-DELAY must be <= MAX-DELAY (line {fields['MAX-DELAY'].keyword.line})")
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

    def time(self, field: _RawPart) -> Fraction:
        raw: _RawTime = field.value
        try:
            number = parse_decimal(str(raw.number))
        except ValueError as problem:  # the grammar only lexes decimals: too many digits
            raise self.at(raw.number, f"time {raw.number}: {problem}") from None
        if number < 0:
            raise self.at(raw.number, f"{field.name} cannot be negative: {raw.number}")
        factor = Fraction(1)
        if raw.unit is not None:
            try:
                factor = unit_factor(str(raw.unit))
            except KeyError:
                close = did_you_mean(str(raw.unit).lower(), UNITS, "units")
                raise self.at(raw.unit, f"unknown time unit [{raw.unit}]",
                              hint=close if close.startswith("did") else
                              "units: [seconds] [s] [milliseconds] [ms] [microseconds] [us]") from None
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
