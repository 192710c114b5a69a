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

from typing import Iterable, Sequence

from ..language.model import Domain, Literal, Rule, Transition
from .cubes import CompiledDomain, Cube, meets, states_of, within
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

    def image(self, state: State, transition: Transition, outcome: int, ghost: int | None | object) -> State | None:
        return self.world.successor(transition, outcome, state)

    def leaving(self, state: State | None, rule: int) -> State | None:
        return state if state is not None and self.world.rule_of(state) != rule else None

    @staticmethod
    def is_empty(state: State | None) -> bool:
        return state is None



class CubeRegions:
    """Regions that are feature cubes of per-feature value bit masks, on the
    one cube algebra (:mod:`circa_verify.semantics.cubes`).

    ``leaving`` is exact on a cube where one rule applies throughout or on a
    single state; on any other cube it answers the cube itself when some of
    its states leave the rule (a cube cannot hold that difference; a caller
    whose target nodes each carry one rule, as the planner's leaves do,
    resolves it per target).
    """

    def __init__(self, domain: Domain, rules: Sequence[Rule] = (), *,
                 compiled: CompiledDomain | None = None) -> None:
        self.domain = domain
        self.compiled = compiled if compiled is not None else CompiledDomain(domain)
        self.position = {t.name: k for k, t in enumerate(domain.transitions)}
        self.world = World(domain, rules)

    def cube_of(self, literals: Iterable[Literal]) -> Cube:
        return self.compiled.cube_of(literals)

    @staticmethod
    def of_state(state: State) -> Cube:
        """The single-state cube of an explicit state."""
        return tuple(1 << v for v in state)

    @staticmethod
    def states(cube: Cube) -> Iterable[State]:
        return states_of(cube)

    def meets(self, cube: Cube, transition: Transition) -> bool:
        return meets(cube, self.compiled.pre[self.position[transition.name]])

    def within(self, cube: Cube, transition: Transition) -> bool:
        return within(cube, self.compiled.pre[self.position[transition.name]])

    def enabled_part(self, cube: Cube, transition: Transition) -> Cube:
        return tuple(x & y for x, y in zip(cube, self.compiled.pre[self.position[transition.name]]))

    def image(self, part: Cube, transition: Transition, outcome: int, ghost: int | None | object) -> Cube:
        k = self.position[transition.name]
        return self.compiled.image(part, k, self.compiled.effects[k][outcome] or ())

    def leaving(self, cube: Cube, rule: int) -> Cube:
        if self.is_empty(cube) or all(self.world.rule_of(s) == rule for s in self.states(cube)):
            return tuple(0 for _ in cube)
        return cube

    @staticmethod
    def is_empty(cube: Cube) -> bool:
        return any(m == 0 for m in cube)
