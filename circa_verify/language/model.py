"""The typed, frozen model of a CIRCA domain and a controller.

Seed, "CIRCA" and "Transition timing"; SEMANTICS.md sections 1 and 2.
Everything downstream (symbolic sets, engines, renderers) reads these
dataclasses; nothing here parses text or computes a verdict.

Names and values are canonical: lower case, ``_`` read as ``-``, with the
one spelling ``T`` kept for the boolean truth value (``t`` and ``T`` are the
same symbol, printed as the paper prints it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from fractions import Fraction
from typing import Iterator, Mapping

__all__ = [
    "SourceLocation",
    "Kind",
    "canon_name",
    "canon_value",
    "Feature",
    "Literal",
    "conjunction_text",
    "Outcome",
    "Transition",
    "Domain",
    "Rule",
    "Schedule",
    "Plan",
    "BOOLEAN_VALUES",
]

#: The boolean domain of the seed's language, in printing order.
BOOLEAN_VALUES: tuple[str, str] = ("T", "nil")


def canon_name(text: str) -> str:
    """The canonical spelling of a feature or transition name.

    >>> canon_name("PART_IN_GRIPPER")
    'part-in-gripper'
    """
    return text.strip().lower().replace("_", "-")


def canon_value(text: str) -> str:
    """The canonical spelling of a value (``NIL`` is ``nil``, ``t`` is ``T``).

    >>> canon_value("NIL"), canon_value("t"), canon_value("Over_Box")
    ('nil', 'T', 'over-box')
    """
    value = canon_name(text)
    return "T" if value == "t" else value


@dataclass(frozen=True)
class SourceLocation:
    """A place in a file the user wrote: the path, 1-based line and column.

    The one location type: where a piece of the model was written (its
    ``span``) and where bad input was found (:class:`InputError`). Its JSON
    form is ``{"path", "line", "column"}``.
    """

    path: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}"


class Kind(str, Enum):
    """The four kinds of transitions (seed, "CIRCA"; SEMANTICS.md section 1)."""

    EVENT = "event"
    TEMPORAL = "temporal"
    RELIABLE = "reliable-temporal"
    ACTION = "action"

    @property
    def volitional(self) -> bool:
        return self is Kind.ACTION

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Feature:
    """A feature with its finite domain of values, in declaration order."""

    name: str
    values: tuple[str, ...]
    span: SourceLocation | None = field(default=None, compare=False)
    declared: bool = field(default=True, compare=False)

    @property
    def is_boolean(self) -> bool:
        return set(self.values) == set(BOOLEAN_VALUES)


@dataclass(frozen=True)
class Literal:
    """``feature in allowed``: the normal form of ``(F v)``, ``(NOT (F v))``
    and ``(F (ONE-OF v ...))``.

    ``allowed`` is the set of values the literal admits, computed against the
    feature's domain; ``written`` keeps the form the user wrote for printing.
    """

    feature: str
    allowed: frozenset[str]
    negated: bool = False
    written: tuple[str, ...] = ()
    span: SourceLocation | None = field(default=None, compare=False)

    def holds(self, value: str) -> bool:
        return value in self.allowed

    def __str__(self) -> str:
        shown = self.written or tuple(sorted(self.allowed))
        if len(shown) == 1:
            text = f"({self.feature} {shown[0]})"
        else:
            text = f"({self.feature} (ONE-OF {' '.join(shown)}))"
        return f"(NOT {text})" if self.negated else text


def conjunction_text(literals: tuple[Literal, ...]) -> str:
    """A conjunction of literals as the seed writes it: ``T`` when empty, the
    literal alone, else ``(AND ...)``."""
    if not literals:
        return "T"
    if len(literals) == 1:
        return str(literals[0])
    return "(AND " + " ".join(str(lit) for lit in literals) + ")"


@dataclass(frozen=True)
class Outcome:
    """One outcome of a transition: an assignment, or the ``failure`` state."""

    assignments: tuple[tuple[str, str], ...] = ()
    failure: bool = False

    def as_dict(self) -> dict[str, str]:
        return dict(self.assignments)

    def __str__(self) -> str:
        if self.failure:
            return "(failure T)"
        return "(" + " ".join(f"({f} {v})" for f, v in self.assignments) + ")"


@dataclass(frozen=True)
class Transition:
    """A transition description (seed, Figure 2).

    ``min_delay``/``max_delay`` are the domain's numbers for temporals and
    reliable temporals, ``wcet`` the WORST-CASE-EXEC-TIME of an action. The
    delay bounds of SEMANTICS.md section 1 are :attr:`dmin` and :attr:`dmax`
    (for an action, ``dmax`` is the controller's response bound, not here).
    """

    name: str
    kind: Kind
    pre: tuple[Literal, ...]
    outcomes: tuple[Outcome, ...]
    min_delay: Fraction | None = None
    max_delay: Fraction | None = None
    wcet: Fraction | None = None
    span: SourceLocation | None = field(default=None, compare=False)

    @property
    def volitional(self) -> bool:
        return self.kind is Kind.ACTION

    @property
    def dmin(self) -> Fraction:
        """The lower delay bound (0 for events and actions)."""
        if self.kind in (Kind.TEMPORAL, Kind.RELIABLE):
            if self.min_delay is None:
                raise ValueError(f"the {self.kind.value} {self.name} has no MIN-DELAY")
            return self.min_delay
        return Fraction(0)

    @property
    def dmax(self) -> Fraction | None:
        """The upper delay bound of a nonvolitional transition (None: inf)."""
        if self.kind is Kind.RELIABLE:
            return self.max_delay
        return None

    @property
    def has_clock(self) -> bool:
        """Needs a transition clock in SEMANTICS.md section 3."""
        return not self.volitional and (self.dmin > 0 or self.dmax is not None)

    @property
    def leads_to_failure(self) -> bool:
        return any(o.failure for o in self.outcomes)


@dataclass(frozen=True)
class Domain:
    """A whole domain file: features, initial condition, goals, transitions."""

    name: str | None
    path: str
    features: tuple[Feature, ...]
    initial: tuple[Literal, ...]
    goals: tuple[Literal, ...]
    transitions: tuple[Transition, ...]
    has_initial: bool = True

    def feature(self, name: str) -> Feature:
        for candidate in self.features:
            if candidate.name == name:
                return candidate
        raise KeyError(name)

    def transition(self, name: str) -> Transition:
        for candidate in self.transitions:
            if candidate.name == name:
                return candidate
        raise KeyError(name)

    @property
    def feature_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.features)

    def by_kind(self, kind: Kind) -> tuple[Transition, ...]:
        return tuple(t for t in self.transitions if t.kind is kind)

    @property
    def actions(self) -> tuple[Transition, ...]:
        return self.by_kind(Kind.ACTION)

    @property
    def nonvolitional(self) -> tuple[Transition, ...]:
        return tuple(t for t in self.transitions if not t.volitional)

    def state_count(self) -> int:
        count = 1
        for feature in self.features:
            count *= len(feature.values)
        return count


@dataclass(frozen=True)
class Rule:
    """A test-action rule of the controller (a TAP; SEMANTICS.md section 2).

    ``test`` is a disjunction of cubes; each cube is a conjunction of
    literals. An empty cube holds everywhere.
    """

    index: int
    test: tuple[tuple[Literal, ...], ...]
    action: str
    span: SourceLocation | None = field(default=None, compare=False)

    def holds(self, state: Mapping[str, str]) -> bool:
        return any(all(lit.holds(state[lit.feature]) for lit in cube) for cube in self.test)

    def describe_test(self) -> str:
        if len(self.test) == 1:
            return conjunction_text(self.test[0])
        return "(OR " + " ".join(conjunction_text(c) for c in self.test) + ")"


@dataclass(frozen=True)
class Schedule:
    """The TAP loop (seed, Fig. 3): a test time and a cyclic order of rules."""

    test_time: Fraction = Fraction(0)
    loop: tuple[int, ...] = ()
    span: SourceLocation | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Plan:
    """A plan file: the domain, the controller (None: synthesize), schedule,
    per-action response overrides, the engine and the certificate path."""

    path: str
    domain: Domain
    rules: tuple[Rule, ...] | None
    schedule: Schedule = Schedule()
    response: tuple[tuple[str, Fraction], ...] = ()
    engine: str | None = None
    certificate: str | None = None
    spans: tuple[tuple[str, SourceLocation], ...] = field(default=(), compare=False)

    def span_of(self, key: str) -> SourceLocation | None:
        return dict(self.spans).get(key)

    def iter_rules(self) -> Iterator[Rule]:
        return iter(self.rules or ())
