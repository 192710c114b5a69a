"""The state-space operations of :class:`~.protocol.StateSpace`, written once.

:class:`EncodedSpace` implements the whole Protocol on top of the shared
:mod:`.encoding` and a handful of boolean primitives (``_and``, ``_or``,
``_exist``, ``_let``, ...). A backend (``cudd_backend``, ``autoref_backend``,
``pyeda_backend``) subclasses it and only adapts its BDD package to those
primitives, so every backend means the same thing by every operation.

Invariant: every handle this class returns is a set of *valid* states, i.e.
lies inside :attr:`full` (invalid codes of the encoding excluded). Counting
and complement rely on it.

Images follow the issue's advice (no primed copy): the image of an outcome
``F1 := v1, ...`` is ``(exists bits(F1..)) S  and  code(F1 = v1) and ...``;
the preimage is ``S`` with those bits substituted by the codes (a
restriction), intersected with the valid states. A *relation* (many guarded
updates applied at once, :meth:`EncodedSpace.relation`) is here the list of
its parts; the cudd backend makes it one BDD over next-state copies of the
variables, which sets never mention.
"""

from __future__ import annotations

from typing import Any, Iterable, Iterator, Mapping, Sequence

from ..language.model import Literal, Transition
from .encoding import Encoding
from .protocol import StateSet

__all__ = ["EncodedSpace"]


class EncodedSpace:
    """Sets of valid states of an :class:`~.encoding.Encoding` as BDDs."""

    backend = "abstract"

    def __init__(self, encoding: Encoding) -> None:
        self.encoding = encoding
        self.features: Mapping[str, tuple[str, ...]] = dict(encoding.features)
        #: the variable order of the features, top first
        self.order: tuple[str, ...] = encoding.order
        self._names = tuple(self.features)
        self._init_bdd(encoding.nbits)
        self._raw_value: dict[tuple[str, str], Any] = {}
        self._feature_valid: dict[str, Any] = {}
        full = self._true
        # bottom-up, so that each conjunction adds a feature above the rest
        # (cheap even for a package without a computed table: pyeda)
        for name in reversed(self.order):
            codes = [self._code_bdd(name, value) for value in self.features[name]]
            valid = codes[0]
            for code in codes[1:]:
                valid = self._or(valid, code)
            self._feature_valid[name] = valid
            full = self._and(full, valid)
        self._full = full
        self._literal_cache: dict[tuple[str, frozenset[str]], Any] = {}
        self._image_cache: dict[tuple[tuple[str, str], ...], tuple[Any, Any, Any]] = {}
        self._point_cache: dict[tuple[str, str], Any] = {}
        self._guard_cache: dict[tuple[tuple[str, tuple[str, ...]], ...], Any] = {}
        self._quantify_cache: dict[tuple[str, ...], Any] = {}

    # -- what a backend provides --------------------------------------------
    # (``_true``/``_false`` are attributes set by ``_init_bdd``)
    _true: Any
    _false: Any

    def _init_bdd(self, nbits: int) -> None:
        """Create the manager and the variables ``0 .. nbits-1``, level = index."""
        raise NotImplementedError

    def _var(self, index: int) -> Any:
        raise NotImplementedError

    def _and(self, a: Any, b: Any) -> Any:
        raise NotImplementedError

    def _or(self, a: Any, b: Any) -> Any:
        raise NotImplementedError

    def _not(self, a: Any) -> Any:
        raise NotImplementedError

    def _diff(self, a: Any, b: Any) -> Any:
        return self._and(a, self._not(b))

    def _eq(self, a: Any, b: Any) -> bool:
        raise NotImplementedError

    def _is_false(self, a: Any) -> bool:
        return self._eq(a, self._false)

    def _prepare_vars(self, bits: Sequence[int]) -> Any:
        """A backend's own form of a set of variables, for :meth:`_exist`."""
        return tuple(bits)

    def _exist(self, prepared: Any, u: Any) -> Any:
        raise NotImplementedError

    def _and_exist(self, prepared: Any, a: Any, b: Any) -> Any:
        """``exists vars. a & b`` (a package may fuse the two: CUDD does)."""
        return self._exist(prepared, self._and(a, b))

    def _prepare_point(self, point: Mapping[int, bool]) -> Any:
        """A backend's own form of a partial assignment, for :meth:`_let`."""
        return dict(point)

    def _let(self, prepared: Any, u: Any) -> Any:
        """``u`` with the variables of the point substituted by constants."""
        raise NotImplementedError

    def _count(self, u: Any) -> int:
        """Satisfying assignments of ``u`` over all ``nbits`` variables."""
        raise NotImplementedError

    def _nodes(self, us: Sequence[Any]) -> int:
        raise NotImplementedError

    # -- encoding helpers -------------------------------------------------------
    def _code_bdd(self, feature: str, value: str) -> Any:
        """The cube of the code of ``feature = value`` (other features free)."""
        key = (feature, value)
        cached = self._raw_value.get(key)
        if cached is None:
            cached = self._true
            for index, bit in sorted(self.encoding.point(feature, value).items(), reverse=True):
                v = self._var(index)
                cached = self._and(cached, v if bit else self._not(v))
            self._raw_value[key] = cached
        return cached

    def _point(self, feature: str, value: str) -> Any:
        key = (feature, value)
        cached = self._point_cache.get(key)
        if cached is None:
            cached = self._point_cache[key] = self._prepare_point(self.encoding.point(feature, value))
        return cached

    def _check_assignment(self, values: Mapping[str, str]) -> None:
        for name, value in values.items():
            self.encoding.value_index(name, value)

    def _transfer(self, assignments: Mapping[str, str]) -> tuple[Any, Any, Any]:
        """(quantified variables, code cube, substitution point) of an outcome."""
        key = tuple(sorted(assignments.items()))
        cached = self._image_cache.get(key)
        if cached is None:
            self._check_assignment(assignments)
            bits: list[int] = []
            cube = self._true
            point: dict[int, bool] = {}
            for name, value in key:
                bits.extend(self.encoding.bits[name])
                cube = self._and(cube, self._code_bdd(name, value))
                point.update(self.encoding.point(name, value))
            cached = (self._prepare_vars(sorted(bits)), cube, self._prepare_point(point))
            self._image_cache[key] = cached
        return cached

    # -- constants and boolean operations -------------------------------------
    @property
    def empty(self) -> StateSet:
        return self._false

    @property
    def full(self) -> StateSet:
        return self._full

    def union(self, a: StateSet, b: StateSet) -> StateSet:
        return self._or(a, b)

    def intersect(self, a: StateSet, b: StateSet) -> StateSet:
        return self._and(a, b)

    def difference(self, a: StateSet, b: StateSet) -> StateSet:
        return self._diff(a, b)

    def complement(self, a: StateSet) -> StateSet:
        return self._diff(self._full, a)

    def equal(self, a: StateSet, b: StateSet) -> bool:
        return self._eq(a, b)

    def subset(self, a: StateSet, b: StateSet) -> bool:
        return self._is_false(self._diff(a, b))

    def is_empty(self, a: StateSet) -> bool:
        return self._is_false(a)

    def is_full(self, a: StateSet) -> bool:
        return self._eq(a, self._full)

    def disjoint(self, a: StateSet, b: StateSet) -> bool:
        return self._is_false(self._and(a, b))

    def union_all(self, sets: Iterable[StateSet]) -> StateSet:
        result = self._false
        for s in sets:
            result = self._or(result, s)
        return result

    # -- building sets ----------------------------------------------------------
    def _literal_raw(self, feature: str, allowed: frozenset[str]) -> Any:
        key = (feature, allowed)
        cached = self._literal_cache.get(key)
        if cached is None:
            values = self.encoding.values(feature)
            unknown = sorted(allowed - set(values))
            if unknown:
                raise ValueError(
                    f"feature {feature!r} has no value {unknown[0]!r} (values: {', '.join(values)})"
                )
            cached = self._false
            for value in values:
                if value in allowed:
                    cached = self._or(cached, self._code_bdd(feature, value))
            self._literal_cache[key] = cached
        return cached

    def literal(self, literal: Literal) -> StateSet:
        return self._and(self._full, self._literal_raw(literal.feature, frozenset(literal.allowed)))

    def conjunction(self, literals: Iterable[Literal]) -> StateSet:
        result = self._full
        for lit in literals:
            result = self._and(result, self._literal_raw(lit.feature, frozenset(lit.allowed)))
        return result

    def assignment(self, values: Mapping[str, str]) -> StateSet:
        result = self._full
        for name, value in values.items():
            result = self._and(result, self._code_bdd(name, value))
        return result

    def cube(self, cube: Mapping[str, Iterable[str]]) -> StateSet:
        result = self._full
        for name, values in cube.items():
            result = self._and(result, self._literal_raw(name, frozenset(values)))
        return result

    def state(self, state: Mapping[str, str]) -> StateSet:
        missing = [n for n in self._names if n not in state]
        extra = [n for n in state if n not in self.features]
        if missing or extra:
            raise ValueError(
                f"a state assigns every feature exactly: missing {missing}, unknown {extra}"
            )
        return self.assignment(state)

    def from_states(self, states: Iterable[Mapping[str, str]]) -> StateSet:
        """The set of the given total states."""
        return self.union_all(self.state(s) for s in states)

    def contains(self, states: StateSet, state: Mapping[str, str]) -> bool:
        """``state`` (total) is in ``states``."""
        return not self._is_false(self._and(states, self.state(state)))

    # -- transitions ------------------------------------------------------------
    def image(self, states: StateSet, assignments: Mapping[str, str]) -> StateSet:
        if not assignments:
            return states
        quantified, cube, _ = self._transfer(assignments)
        return self._and(self._exist(quantified, states), cube)

    def image_onto(self, states: StateSet, guard: StateSet, features: Iterable[str], onto: StateSet) -> StateSet:
        """The states of ``onto`` that agree with a state of ``states`` and
        ``guard`` on every feature outside ``features``: one fused
        and-abstract and one conjunction. With ``onto`` inside
        ``assignment(a)`` (``a`` assigning exactly ``features``), it is
        ``intersect(image(intersect(states, guard), a), onto)``."""
        key = tuple(sorted(set(features)))
        quantified = self._quantify_cache.get(key)
        if quantified is None:
            bits: list[int] = []
            for name in key:
                self.encoding.values(name)
                bits.extend(self.encoding.bits[name])
            quantified = self._quantify_cache[key] = self._prepare_vars(sorted(bits))
        return self._and(self._and_exist(quantified, states, guard), onto)

    def relation(self, parts: Iterable[tuple[StateSet, Iterable[str], StateSet]]) -> Any:
        """A one-step relation: the union of guarded updates ``(guard,
        features, onto)``, as :meth:`relation_image` reads it. Here the
        parts themselves; a backend with next-state variables
        (:mod:`.cudd_backend`) makes one BDD of them (a monolithic
        transition relation), built once and applied in one and-abstract."""
        return tuple((guard, tuple(features), onto) for guard, features, onto in parts)

    def relation_image(self, pairs: Iterable[tuple[StateSet, Any]], within: StateSet | None = None) -> StateSet:
        """The union, over ``(states, relation)`` pairs, of
        ``image_onto(states, guard, features, onto)`` for every part of the
        relation (:meth:`relation`), cut to ``within`` when given."""
        result = self._false
        for states, relation in pairs:
            for guard, features, onto in relation:
                if within is not None:
                    onto = self._and(onto, within)
                result = self._or(result, self.image_onto(states, guard, features, onto))
        return result

    def preimage(self, states: StateSet, assignments: Mapping[str, str]) -> StateSet:
        if not assignments:
            return states
        _, _, point = self._transfer(assignments)
        return self._and(self._let(point, states), self._full)

    def image_many(self, states: StateSet, outcomes: Iterable[Mapping[str, str]]) -> StateSet:
        """The union of the images of ``states`` under each outcome."""
        return self.union_all(self.image(states, o) for o in outcomes)

    def post(
        self, states: StateSet, precondition: Iterable[Literal], assignments: Mapping[str, str]
    ) -> StateSet:
        """The image, under one outcome, of the states meeting ``precondition``."""
        guard = self._guard(precondition)
        if not assignments:
            return self._and(states, guard)
        quantified, cube, _ = self._transfer(assignments)
        return self._and(self._and_exist(quantified, states, guard), cube)

    def _guard(self, literals: Iterable[Literal]) -> Any:
        """The conjunction of ``literals`` over the codes (not cut to valid)."""
        key = tuple(sorted((lit.feature, tuple(sorted(lit.allowed))) for lit in literals))
        cached = self._guard_cache.get(key)
        if cached is None:
            cached = self._true
            for feature, allowed in key:
                cached = self._and(cached, self._literal_raw(feature, frozenset(allowed)))
            self._guard_cache[key] = cached
        return cached

    def conjunction_of(self, states: StateSet, literals: Iterable[Literal]) -> StateSet:
        """``states`` restricted to the states meeting every literal."""
        result = states
        for lit in literals:
            result = self._and(result, self._literal_raw(lit.feature, frozenset(lit.allowed)))
        return result

    def successors(self, states: StateSet, transition: Transition) -> StateSet:
        """Where ``transition`` takes the states of ``states`` where it is
        enabled, over its non-failure outcomes (``failure`` is not a state)."""
        return self.union_all(
            self.post(states, transition.pre, o.as_dict()) for o in transition.outcomes if not o.failure
        )

    def possibly(self, states: StateSet, precondition: Iterable[Literal]) -> bool:
        return not self._is_false(self.conjunction_of(states, precondition))

    def necessarily(self, states: StateSet, precondition: Iterable[Literal]) -> bool:
        return self._is_false(self._diff(states, self.conjunction(precondition)))

    def forget(self, states: StateSet, features: Iterable[str]) -> StateSet:
        """``states`` with the named features let free (existential projection)."""
        names = list(dict.fromkeys(features))
        if not names:
            return states
        bits: list[int] = []
        valid = self._true
        for name in names:
            self.encoding.values(name)
            bits.extend(self.encoding.bits[name])
            valid = self._and(valid, self._feature_valid[name])
        return self._and(self._exist(self._prepare_vars(sorted(bits)), states), valid)

    # -- reading sets back ------------------------------------------------------
    def count(self, states: StateSet) -> int:
        if self._is_false(states):
            return 0
        return self._count(states)

    def _cofactor(self, u: Any, feature: str, value: str) -> Any:
        if not self.encoding.bits[feature]:
            return u
        return self._let(self._point(feature, value), u)

    def pick(self, states: StateSet) -> dict[str, str] | None:
        """The least state of the set (value indices compared feature by
        feature in declaration order): the same witness on every backend."""
        if self._is_false(states):
            return None
        chosen: dict[str, str] = {}
        u = states
        for name in self._names:
            for value in self.features[name]:
                cofactor = self._cofactor(u, name, value)
                if not self._is_false(cofactor):
                    chosen[name] = value
                    u = cofactor
                    break
        return chosen

    def iter_states(self, states: StateSet) -> Iterator[dict[str, str]]:
        """Every state, in lexicographic order of value indices (declaration
        order of features: the order of :meth:`World.all_states`)."""
        if self._is_false(states):
            return iter(())
        return self._walk_states(states, 0, {})

    def _walk_states(self, u: Any, k: int, prefix: dict[str, str]) -> Iterator[dict[str, str]]:
        if k == len(self._names):
            yield dict(prefix)
            return
        name = self._names[k]
        for value in self.features[name]:
            cofactor = self._cofactor(u, name, value)
            if not self._is_false(cofactor):
                prefix[name] = value
                yield from self._walk_states(cofactor, k + 1, prefix)
        prefix.pop(name, None)

    def split(self, states: StateSet, feature: str) -> dict[str, StateSet]:
        parts: dict[str, StateSet] = {}
        for value in self.encoding.values(feature):
            part = self._and(states, self._code_bdd(feature, value))
            if not self._is_false(part):
                parts[value] = part
        return parts

    def values_of(self, states: StateSet, feature: str) -> tuple[str, ...]:
        """The values ``feature`` takes in ``states``, in declaration order."""
        return tuple(
            v for v in self.encoding.values(feature) if not self._is_false(self._and(states, self._code_bdd(feature, v)))
        )

    def cubes(self, states: StateSet) -> list[dict[str, frozenset[str]]]:
        """Disjoint cubes covering ``states``: split on the features in
        variable order, grouping the values whose cofactors are equal; a
        feature whose every value has the same cofactor is left free."""
        position = {name: k for k, name in enumerate(self._names)}
        cubes = self._walk_cubes(states, 0)
        return [dict(sorted(c.items(), key=lambda item: position[item[0]])) for c in cubes]

    def _walk_cubes(self, u: Any, k: int) -> list[dict[str, frozenset[str]]]:
        if self._is_false(u):
            return []
        if k == len(self.order):
            return [{}]
        name = self.order[k]
        values = self.features[name]
        groups: list[tuple[Any, list[str]]] = []
        for value in values:
            cofactor = self._cofactor(u, name, value)
            if self._is_false(cofactor):
                continue
            for existing, members in groups:
                if self._eq(existing, cofactor):
                    members.append(value)
                    break
            else:
                groups.append((cofactor, [value]))
        if len(groups) == 1 and len(groups[0][1]) == len(values):
            return self._walk_cubes(groups[0][0], k + 1)
        result = []
        for cofactor, members in groups:
            for sub in self._walk_cubes(cofactor, k + 1):
                sub[name] = frozenset(members)
                result.append(sub)
        return result

    def node_count(self, states: StateSet | Sequence[StateSet]) -> int:
        if isinstance(states, (list, tuple)):
            return self._nodes(list(states))
        return self._nodes([states])

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {len(self.features)} features, {self.encoding.nbits} variables>"
