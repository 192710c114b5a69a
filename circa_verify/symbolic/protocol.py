"""The contract of a symbolic state space (STYLE.md: dd's ``_abc.py``).

A :class:`StateSpace` is built from a domain's features (plus optional extra
features, such as the pending ghost of SEMANTICS.md section 3) and holds
*sets of valid states* as opaque BDD handles. Engines only ever call these
methods, so they never know which BDD package runs underneath.

Seed, "Notation": a transition is *possibly enabled* at a node ``S`` when
some state of ``S`` meets its precondition, *necessarily enabled* when all do.
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping, Protocol, Sequence, runtime_checkable

from ..language.model import Literal, Transition

__all__ = ["StateSet", "Cube", "StateSpace"]

#: An opaque handle to a set of valid states (a BDD node of the backend).
StateSet = Any

#: A feature cube: feature -> the values it admits; absent features are free.
Cube = Mapping[str, frozenset[str]]


@runtime_checkable
class StateSpace(Protocol):
    """Sets of total assignments to ``features`` (name -> values)."""

    #: the backend's name: ``cudd``, ``autoref`` or ``pyeda``
    backend: str
    #: feature name -> its values, in encoding order
    features: Mapping[str, tuple[str, ...]]
    #: the variable order of the features, top of the BDD first
    order: tuple[str, ...]

    # -- constants and boolean operations -------------------------------
    @property
    def empty(self) -> StateSet: ...
    @property
    def full(self) -> StateSet:
        """Every valid state (invalid codes of the encoding excluded)."""
    def union(self, a: StateSet, b: StateSet) -> StateSet: ...
    def intersect(self, a: StateSet, b: StateSet) -> StateSet: ...
    def difference(self, a: StateSet, b: StateSet) -> StateSet: ...
    def complement(self, a: StateSet) -> StateSet:
        """``full - a``."""
    def equal(self, a: StateSet, b: StateSet) -> bool: ...
    def subset(self, a: StateSet, b: StateSet) -> bool: ...
    def is_empty(self, a: StateSet) -> bool: ...

    # -- building sets ----------------------------------------------------
    def literal(self, literal: Literal) -> StateSet: ...
    def conjunction(self, literals: Iterable[Literal]) -> StateSet:
        """States meeting every literal (the empty conjunction is ``full``)."""
    def assignment(self, values: Mapping[str, str]) -> StateSet:
        """States where each named feature has the given value."""
    def cube(self, cube: Cube) -> StateSet: ...
    def state(self, state: Mapping[str, str]) -> StateSet:
        """The singleton of one total assignment."""

    # -- transitions ------------------------------------------------------
    def image(self, states: StateSet, assignments: Mapping[str, str]) -> StateSet:
        """``{s[F := v for F, v in assignments] | s in states}``: the
        features assigned change, the others are kept."""
    def preimage(self, states: StateSet, assignments: Mapping[str, str]) -> StateSet:
        """``{s | s[F := v ...] in states}`` (every valid ``s``)."""
    def possibly(self, states: StateSet, precondition: Iterable[Literal]) -> bool:
        """Some state of ``states`` meets the precondition."""
    def necessarily(self, states: StateSet, precondition: Iterable[Literal]) -> bool:
        """Every state of ``states`` meets it (vacuously true when empty)."""

    # -- reading sets back --------------------------------------------------
    def count(self, states: StateSet) -> int: ...
    def pick(self, states: StateSet) -> dict[str, str] | None:
        """One state of the set (deterministic for the same set), or None.

        The backends of ``circa_verify.symbolic`` return the least state
        (value indices compared feature by feature in declaration order),
        the same on every backend."""
    def iter_states(self, states: StateSet) -> Iterable[dict[str, str]]:
        """Every state, in a deterministic order (small sets only)."""
    def split(self, states: StateSet, feature: str) -> dict[str, StateSet]:
        """The non-empty parts of ``states`` by the value of ``feature``."""
    def cubes(self, states: StateSet) -> list[dict[str, frozenset[str]]]:
        """A short, deterministic list of disjoint feature cubes whose union
        is ``states`` (features free in a cube are omitted)."""
    def node_count(self, states: StateSet | Sequence[StateSet]) -> int:
        """BDD nodes of a set (or shared by several)."""

    # -- additions for the engines (issue 3) --------------------------------
    # Handles of equal sets of one space compare equal (``==``) and hash
    # alike, so they can key dicts (plan-graph nodes).
    def is_full(self, a: StateSet) -> bool: ...
    def disjoint(self, a: StateSet, b: StateSet) -> bool: ...
    def union_all(self, sets: Iterable[StateSet]) -> StateSet: ...
    def from_states(self, states: Iterable[Mapping[str, str]]) -> StateSet:
        """The set of the given total states."""
    def contains(self, states: StateSet, state: Mapping[str, str]) -> bool:
        """The total ``state`` is in ``states``."""
    def conjunction_of(self, states: StateSet, literals: Iterable[Literal]) -> StateSet:
        """``states`` cut down to the states meeting every literal."""
    def image_many(self, states: StateSet, outcomes: Iterable[Mapping[str, str]]) -> StateSet:
        """The union of the images under each outcome."""
    def post(self, states: StateSet, precondition: Iterable[Literal], assignments: Mapping[str, str]) -> StateSet:
        """``image(states & precondition, assignments)``."""
    def successors(self, states: StateSet, transition: Transition) -> StateSet:
        """The images of the enabled part under the non-failure outcomes."""
    def image_onto(self, states: StateSet, guard: StateSet, features: Iterable[str], onto: StateSet) -> StateSet:
        """The states of ``onto`` that agree with a state of ``states`` and
        ``guard`` outside ``features``: the image of ``states & guard``
        under an assignment of ``features``, cut to ``onto`` when ``onto``
        lies inside that assignment (a fused and-abstract where the package
        has one)."""
    def relation(self, parts: Iterable[tuple[StateSet, Iterable[str], StateSet]]) -> Any:
        """A one-step relation, the union of guarded updates ``(guard,
        features, onto)``: an opaque handle for :meth:`relation_image`."""
    def relation_image(self, pairs: Iterable[tuple[StateSet, Any]], within: StateSet | None = None) -> StateSet:
        """The union, over ``(states, relation)`` pairs and the parts of each
        relation, of ``image_onto(states, guard, features, onto)``, cut to
        ``within`` when given."""
    def forget(self, states: StateSet, features: Iterable[str]) -> StateSet:
        """Existential projection: the named features become free."""
    def values_of(self, states: StateSet, feature: str) -> tuple[str, ...]:
        """The values the feature takes in ``states``, in declaration order."""
