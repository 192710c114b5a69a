"""Two of the region algebras the definitions of section 4 are written over.

SEMANTICS.md section 4; :class:`circa_verify.semantics.definitions.RegionAlgebra`.
:class:`StateRegions` reads a region as one explicit world state (the finest
plan graph's nodes, :mod:`circa_verify.semantics.world`); :class:`CubeRegions`
as a feature cube held as a tuple of per-feature bit masks over the domain's
features (bit ``j`` of mask ``k``: value ``j`` of feature ``k``), the form the
planner's abstract nodes take. The third, BDD node sets, is
:class:`circa_verify.latency.loop.SymbolicRegions`.
"""

from __future__ import annotations

import itertools
from typing import Iterable, Sequence

from ..model import Domain, Literal, Rule, Transition
from .world import State, World

__all__ = ["StateRegions", "Cube", "CubeRegions"]


class StateRegions:
    """Regions of one explicit state (None: empty)."""

    def __init__(self, world: World) -> None:
        self.world = world

    def meets(self, state: State, transition: Transition) -> bool:
        return self.world.enabled(transition, state)

    within = meets

    def enabled_part(self, state: State, transition: Transition) -> State | None:
        return state if self.world.enabled(transition, state) else None

    def image(self, state: State, transition: Transition, outcome: int, ghost: int | None) -> State | None:
        return self.world.successor(transition, outcome, state)

    def leaving(self, state: State | None, rule: int) -> State | None:
        return state if state is not None and self.world.rule_of(state) != rule else None

    @staticmethod
    def is_empty(state: State | None) -> bool:
        return state is None


Cube = tuple[int, ...]


class CubeRegions:
    """Regions that are feature cubes of per-feature value bit masks.

    ``leaving`` is exact on a cube where one rule applies throughout or on a
    single state; on any other cube it answers the cube itself when some of
    its states leave the rule (a cube cannot hold that difference; a caller
    whose target nodes each carry one rule, as the planner's leaves do,
    resolves it per target).
    """

    def __init__(self, domain: Domain, rules: Sequence[Rule] = ()) -> None:
        self.domain = domain
        self.index = {f.name: k for k, f in enumerate(domain.features)}
        self.values = [f.values for f in domain.features]
        self.full: Cube = tuple((1 << len(vs)) - 1 for vs in self.values)
        self.pre = {t.name: self.cube_of(t.pre) for t in domain.transitions}
        self.effects = {
            t.name: tuple(None if o.failure else tuple((self.index[f], 1 << self.values[self.index[f]].index(v))
                                                       for f, v in o.assignments) for o in t.outcomes)
            for t in domain.transitions
        }
        self.world = World(domain, rules)

    def cube_of(self, literals: Iterable[Literal]) -> Cube:
        masks = list(self.full)
        for lit in literals:
            k = self.index[lit.feature]
            masks[k] &= sum(1 << self.values[k].index(v) for v in lit.allowed)
        return tuple(masks)

    @staticmethod
    def of_state(state: State) -> Cube:
        """The single-state cube of an explicit state."""
        return tuple(1 << v for v in state)

    def states(self, cube: Cube) -> Iterable[State]:
        return itertools.product(*([j for j in range(len(vs)) if m >> j & 1] for m, vs in zip(cube, self.values)))

    def meets(self, cube: Cube, transition: Transition) -> bool:
        return all(x & y for x, y in zip(cube, self.pre[transition.name]))

    def within(self, cube: Cube, transition: Transition) -> bool:
        return all(x & ~y == 0 for x, y in zip(cube, self.pre[transition.name]))

    def enabled_part(self, cube: Cube, transition: Transition) -> Cube:
        return tuple(x & y for x, y in zip(cube, self.pre[transition.name]))

    def image(self, part: Cube, transition: Transition, outcome: int, ghost: int | None) -> Cube:
        out = list(part)
        effect = self.effects[transition.name][outcome]
        for k, bit in effect or ():
            out[k] = bit
        return tuple(out)

    def leaving(self, cube: Cube, rule: int) -> Cube:
        if self.is_empty(cube) or all(self.world.rule_of(s) == rule for s in self.states(cube)):
            return tuple(0 for _ in cube)
        return cube

    @staticmethod
    def is_empty(cube: Cube) -> bool:
        return any(m == 0 for m in cube)
