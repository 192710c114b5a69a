"""Explicit world states: the plain, enumerated reading of SEMANTICS.md
sections 1 and 2.

A state is a tuple of value indices, one per feature in the domain's order.
``FAILURE`` is ``None``. This module is deliberately simple: the reference
implementations in the tests, the zone engine's discrete part, the simulator
and the certificate checker build on it, and it is the yardstick the symbolic
layer is tested against.
"""

from __future__ import annotations

import itertools
from typing import Iterator, Mapping, Sequence

from ..language.model import Domain, Kind, Literal, Rule, Transition
from .budget import checkpoint

__all__ = ["State", "FAILURE", "World"]

State = tuple[int, ...]
#: The absorbing failure state.
FAILURE = None

CompiledLiteral = tuple[int, frozenset[int]]


class World:
    """A domain (and optionally a controller's rules) over explicit states."""

    def __init__(self, domain: Domain, rules: Sequence[Rule] | None = None) -> None:
        self.domain = domain
        self.features = domain.features
        self.names = tuple(f.name for f in domain.features)
        self.index = {name: k for k, name in enumerate(self.names)}
        self.value_index = [{v: j for j, v in enumerate(f.values)} for f in domain.features]
        self.rules: tuple[Rule, ...] = tuple(rules or ())
        self._pre = {t.name: self.compile(t.pre) for t in domain.transitions}
        self._effects = {
            t.name: tuple(
                None if o.failure else tuple((self.index[f], self.value_index[self.index[f]][v]) for f, v in o.assignments)
                for o in t.outcomes
            )
            for t in domain.transitions
        }
        self._initial = self.compile(domain.initial)
        self._tests = tuple(tuple(self.compile(cube) for cube in rule.test) for rule in self.rules)

    # -- encoding -------------------------------------------------------
    def compile(self, literals: Sequence[Literal]) -> tuple[CompiledLiteral, ...]:
        compiled = []
        for lit in literals:
            k = self.index[lit.feature]
            compiled.append((k, frozenset(self.value_index[k][v] for v in lit.allowed)))
        return tuple(compiled)

    def encode(self, assignment: Mapping[str, str]) -> State:
        return tuple(self.value_index[k][assignment[name]] for k, name in enumerate(self.names))

    def decode(self, state: State) -> dict[str, str]:
        return {name: self.features[k].values[state[k]] for k, name in enumerate(self.names)}

    def describe(self, state: State | None) -> str:
        if state is None:
            return "FAILURE"
        return ", ".join(f"{n}={v}" for n, v in self.decode(state).items())

    # -- the world --------------------------------------------------------
    def all_states(self) -> Iterator[State]:
        return itertools.product(*(range(len(f.values)) for f in self.features))

    @staticmethod
    def satisfies(state: State, literals: tuple[CompiledLiteral, ...]) -> bool:
        for k, allowed in literals:
            if state[k] not in allowed:
                return False
        return True

    def initial_states(self) -> Iterator[State]:
        """The states INITIAL allows, in the order of :meth:`all_states`:
        INITIAL is a conjunction of literals, so they are the product of
        per-feature value sets (the resource budget is polled per state:
        a domain without INITIAL over 200 features has 2**200 of them)."""
        allowed = [set(range(len(f.values))) for f in self.features]
        for k, values in self._initial:
            allowed[k] &= values
        for count, state in enumerate(itertools.product(*(sorted(values) for values in allowed)), 1):
            checkpoint(count, "initial states enumerated")
            yield state

    def enabled(self, transition: Transition | str, state: State) -> bool:
        name = transition if isinstance(transition, str) else transition.name
        return self.satisfies(state, self._pre[name])

    def outcomes(self, transition: Transition | str, state: State) -> tuple[State | None, ...]:
        """The successor of each outcome, ``None`` for ``failure``
        (regardless of whether the transition is enabled)."""
        name = transition if isinstance(transition, str) else transition.name
        results: list[State | None] = []
        for effect in self._effects[name]:
            if effect is None:
                results.append(None)
                continue
            successor = list(state)
            for k, value in effect:
                successor[k] = value
            results.append(tuple(successor))
        return tuple(results)

    def successor(self, transition: Transition | str, outcome: int, state: State) -> State | None:
        """The successor of one outcome (by its number), ``None`` for ``failure``."""
        name = transition if isinstance(transition, str) else transition.name
        effect = self._effects[name][outcome]
        if effect is None:
            return None
        successor = list(state)
        for k, value in effect:
            successor[k] = value
        return tuple(successor)

    def enabled_nonvolitional(self, state: State) -> tuple[Transition, ...]:
        return tuple(t for t in self.domain.nonvolitional if self.enabled(t, state))

    def enabled_reliable(self, state: State) -> tuple[Transition, ...]:
        return tuple(t for t in self.domain.by_kind(Kind.RELIABLE) if self.enabled(t, state))

    # -- the controller ---------------------------------------------------
    def rule_holds(self, rule: int, state: State) -> bool:
        satisfies = self.satisfies
        for cube in self._tests[rule]:
            if satisfies(state, cube):
                return True
        return False

    def rule_of(self, state: State) -> int | None:
        """The first rule whose test holds in ``state`` (SEMANTICS.md s. 2)."""
        for i in range(len(self.rules)):
            if self.rule_holds(i, state):
                return i
        return None

    def ambiguity(self, state: State) -> tuple[int, int] | None:
        """Two rules with different actions that both hold, or None."""
        holding = [i for i in range(len(self.rules)) if self.rule_holds(i, state)]
        for a, b in itertools.combinations(holding, 2):
            if self.rules[a].action != self.rules[b].action:
                return (a, b)
        return None

    def action_of(self, rule: int) -> Transition:
        return self.domain.transition(self.rules[rule].action)
