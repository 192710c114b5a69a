"""The sets the latency semantics needs, on one BDD state space.

SEMANTICS.md sections 2 and 4. A :class:`Loop` holds a plan's closed loop
symbolically: node sets are BDDs over the world features plus ``@ghost``
(the pending ghost, ``none`` or a rule index); the rule regions (first rule
whose test holds), the ambiguous states, every precondition, the nodes each
action acts on, ``D_max`` by value and the image of a node set under every
arc. :class:`SymbolicRegions` is the BDD reading of
:class:`circa_verify.semantics.definitions.RegionAlgebra`, on which the coarse
pass evaluates the definitions of section 4 block by block.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any, Iterable, Iterator, Mapping, Sequence

from ..language.model import Literal, Plan, Transition
from ..semantics.bounds import response_bounds
from ..semantics.definitions import (CREATES_GHOST, SAME_GHOST, Arc, DwellTerm, arcs_of, dwell_classes, node_dwell,
                                     plan_dwell_terms)
from ..semantics.regions import StateRegions
from ..semantics.world import World
from ..symbolic import make_space

__all__ = ["GHOST", "Set", "ghost_value", "Loop", "SingleNodeSets", "SymbolicRegions"]

#: The engine's own feature: the pending ghost (``none`` or a rule index).
GHOST = "@ghost"

Set = Any


def ghost_value(rule: int | None) -> str:
    return "none" if rule is None else str(rule)


class Loop:
    """The sets the latency semantics needs, on one state space."""

    dwell_classes: list[tuple[Fraction, Any]]
    infinite: Any

    def __init__(self, plan: Plan, backend: str) -> None:
        if plan.rules is None:
            raise ValueError("the plan has no controller: synthesize one first")
        self.plan = plan
        self.domain = domain = plan.domain
        self.rules = plan.rules
        self.response = response_bounds(plan)
        self.world = World(domain, plan.rules)
        n = len(self.rules)
        self.space = sp = make_space(domain, backend, extra=[(GHOST, ("none",) + tuple(str(i) for i in range(n)))])
        self.none = sp.assignment({GHOST: "none"})
        self.ghost_is = [sp.assignment({GHOST: str(i)}) for i in range(n)]
        holds = [self._test(rule.test) for rule in self.rules]
        self.region: list[Set] = []
        earlier = sp.empty
        for h in holds:
            self.region.append(sp.difference(h, earlier))
            earlier = sp.union(earlier, h)
        self.norule = sp.complement(earlier)
        self.ambiguous = sp.empty
        for a in range(n):
            for b in range(a + 1, n):
                if self.rules[a].action != self.rules[b].action:
                    self.ambiguous = sp.union(self.ambiguous, sp.intersect(holds[a], holds[b]))
        self.pre = {t.name: sp.conjunction(t.pre) for t in domain.transitions}
        self.init = sp.intersect(sp.conjunction(domain.initial), self.none)
        leave = sp.empty
        for i in range(n):
            leave = sp.union(leave, sp.difference(self.ghost_is[i], self.region[i]))
        #: ``(s', i)`` with ``rule(s') != i``: where a created ghost may land
        self.leave_tag = leave
        self.nonvolitional = domain.nonvolitional
        self.timed = tuple(t for t in domain.nonvolitional if t.dmin > 0)
        self.actions: dict[str, tuple[int, ...]] = {}
        for rule in self.rules:
            self.actions.setdefault(rule.action, ())
            self.actions[rule.action] += (rule.index,)
        #: nodes whose action (current, or pending ghost) is ``a``
        self.acting: dict[str, Set] = {}
        for name, indices in self.actions.items():
            current = sp.intersect(self.none, self.union_of(self.region[i] for i in indices))
            ghosts = self.union_of(self.ghost_is[i] for i in indices)
            self.acting[name] = sp.union(current, ghosts)
        #: the same, from the rule that applies / from a pending ghost
        self.acting_current = {name: sp.intersect(self.acting[name], self.none) for name in self.actions}
        self.acting_ghost = {name: sp.difference(self.acting[name], self.none) for name in self.actions}
        #: ``(s, none)`` where a rule applies: where a nonvolitional arc creates a ghost
        self.ruled_none = sp.difference(self.none, self.norule)
        #: ``(s, i)`` where rule ``i`` applies: what tagging a node gives
        self.tags = self.union_of(sp.intersect(self.region[i], self.ghost_is[i]) for i in range(n))
        self.dwell_terms = plan_dwell_terms(domain, [rule.action for rule in self.rules], self.response)
        self.regions = SymbolicRegions(self)
        self.state_regions = StateRegions(self.world)
        self._dwell_classes()

    def dwell_of(self, state: tuple[int, ...], ghost: int | None) -> tuple[Fraction | None, str]:
        """``D_max`` of the single node ``(state, ghost)`` and its source."""
        return node_dwell(self.state_regions, state, self.dwell_terms, self.world.rule_of(state), ghost)

    def union_of(self, sets: Iterable[Set]) -> Set:
        result = self.space.empty
        for s in sets:
            result = self.space.union(result, s)
        return result

    def tag(self, nodes: Set) -> Set:
        """``(s, i)`` for every ``(s, none)`` of ``nodes`` where rule ``i``
        applies (``nodes`` holds only such nodes)."""
        sp = self.space
        return sp.intersect(sp.forget(nodes, [GHOST]), self.tags)

    def _test(self, test: Sequence[Sequence[Literal]]) -> Set:
        return self.union_of(self.space.conjunction(cube) for cube in test)

    def _dwell_classes(self) -> None:
        """``D_max`` by value on single nodes
        (:func:`circa_verify.semantics.definitions.dwell_classes`)."""
        sp = self.space

        def where(term: DwellTerm) -> Set:
            if term.bounds == "rule":
                return self.region[term.key]  # type: ignore[index]
            if term.bounds == "ghost":
                return self.ghost_is[term.key]  # type: ignore[index]
            return self.pre[term.key.name]  # type: ignore[attr-defined]

        classes, infinite = dwell_classes(self.dwell_terms, where, sp)
        #: ``(d, nodes with D_max = d)``, ascending
        self.dwell_classes: list[tuple[Fraction, Set]] = classes
        #: the nodes with infinite dwell: no rule, no reliable, no ghost
        self.infinite = infinite

    def arcs(self, sources: Set, unpreempted: Mapping[str, Set], exclude: Transition | None = None,
             labelled: bool = False) -> Iterator[Arc[Set]]:
        """The arcs of :func:`circa_verify.semantics.definitions.arcs_of` out of
        every single node of ``sources`` at once (``unpreempted[t]``: the nodes
        where timed ``t`` is not preempted), over labels other than ``exclude``;
        ``labelled``: an action's arcs from current rules and from pending
        ghosts apart (their kinds differ), else together."""
        return arcs_of(SingleNodeSets(self, unpreempted, labelled), sources, self.nonvolitional, exclude)

    def post(self, sources: Set, unpreempted: Mapping[str, Set], exclude: Transition | None = None) -> Set:
        """Every node an arc from ``sources`` reaches (FAILURE aside), over
        arcs labelled other than ``exclude`` (a nonvolitional transition)."""
        return self.union_of(arc.image for arc in self.arcs(sources, unpreempted, exclude) if not arc.failure)

    def bad(self, reached: Set, unpreempted: Mapping[str, Set]) -> Set:
        """Reached nodes with an arc to FAILURE, or an ambiguous state."""
        sp = self.space
        failing = (arc.source for arc in self.arcs(reached, unpreempted) if arc.failure)
        return sp.union(sp.intersect(reached, self.ambiguous), self.union_of(failing))


class SingleNodeSets:
    """Every single-state node ``(s, g)`` of a BDD node set at once, as the
    :class:`circa_verify.semantics.definitions.NodeSets` the arcs of section 4
    are read from: on one state, *possibly* and *necessarily enabled*
    coincide, so each question is a set operation on the whole set. The
    targets' ghosts are inside the images (``@ghost``)."""

    def __init__(self, loop: Loop, unpreempted: Mapping[str, Set], labelled: bool) -> None:
        self.loop, self.space = loop, loop.space
        self.unpreempted_at = unpreempted
        self.labelled = labelled
        self._tagged: tuple[Set | None, Set | None] = (None, None)

    def enabled_part(self, nodes: Set, transition: Transition) -> Set:
        return self.space.intersect(nodes, self.loop.pre[transition.name])

    def firing_part(self, nodes: Set, transition: Transition) -> Set:
        if transition.dmin > 0:   # the unpreempted nodes enable it
            return self.space.intersect(nodes, self.unpreempted_at[transition.name])
        return self.space.intersect(nodes, self.loop.pre[transition.name])

    def creating(self, part: Set) -> Set:
        return self.space.intersect(part, self.loop.ruled_none)

    def actions(self, nodes: Set) -> Iterator[tuple[Transition, str, Set]]:
        sp, loop = self.space, self.loop
        for name in loop.actions:
            action = loop.domain.transition(name)
            if self.labelled:
                for kind, acting in (("action", loop.acting_current[name]), ("ghost", loop.acting_ghost[name])):
                    part = sp.intersect(nodes, acting)
                    if not sp.is_empty(part):
                        yield action, kind, part
            else:
                part = sp.intersect(nodes, loop.acting[name])
                if not sp.is_empty(part):
                    yield action, "action or ghost", part

    def not_necessarily(self, nodes: Set, transition: Transition) -> Set:
        return self.space.difference(nodes, self.loop.pre[transition.name])

    def image(self, part: Set, transition: Transition, outcome: int, mode: object) -> Set:
        sp, loop = self.space, self.loop
        assignments = transition.outcomes[outcome].as_dict()
        if mode is SAME_GHOST:
            return sp.image(part, assignments)
        if mode is CREATES_GHOST:
            if self._tagged[0] is not part:   # one tagging for all outcomes of a transition
                self._tagged = (part, loop.tag(part))
            return sp.intersect(sp.image(self._tagged[1], assignments), loop.leave_tag)
        return sp.image(part, {**assignments, GHOST: "none"})

    def preimage(self, arc: Arc[Set], targets: Set) -> Set:
        """The nodes of ``arc.source`` whose arc of this label reaches ``targets``."""
        sp, loop = self.space, self.loop
        assignments = arc.via.outcomes[arc.outcome].as_dict()  # type: ignore[index]
        if arc.mode is SAME_GHOST:
            return sp.intersect(arc.source, sp.preimage(targets, assignments))
        if arc.mode is CREATES_GHOST:
            found = sp.empty
            for i, tagged in enumerate(loop.ghost_is):
                landing = sp.intersect(sp.intersect(targets, tagged), loop.leave_tag)
                if not sp.is_empty(landing):
                    found = sp.union(found, sp.intersect(sp.preimage(landing, {**assignments, GHOST: str(i)}),
                                                         loop.region[i]))
            return sp.intersect(arc.source, found)
        return sp.intersect(arc.source, sp.preimage(targets, {**assignments, GHOST: "none"}))

    def target_ghost(self, mode: object) -> int | None:
        return None

    def is_empty(self, region: Set) -> bool:
        return self.space.is_empty(region)


class SymbolicRegions:
    """Node sets (BDDs with ``@ghost``) as regions of the definitions of
    section 4 (:class:`circa_verify.semantics.definitions.RegionAlgebra`)."""

    def __init__(self, loop: Loop) -> None:
        self.space = loop.space
        self.pre = loop.pre
        self.leave_tag = loop.leave_tag

    def meets(self, region: Set, transition: Transition) -> bool:
        return not self.space.is_empty(self.space.intersect(region, self.pre[transition.name]))

    def within(self, region: Set, transition: Transition) -> bool:
        return self.space.subset(region, self.pre[transition.name])

    def enabled_part(self, region: Set, transition: Transition) -> Set:
        return self.space.intersect(region, self.pre[transition.name])

    def image(self, part: Set, transition: Transition, outcome: int, ghost: int | None | object) -> Set:
        assignments = transition.outcomes[outcome].as_dict()
        if ghost is SAME_GHOST:
            return self.space.image(part, assignments)
        if ghost is None:   # an action's arc: the ghost is cleared with the outcome
            return self.space.image(part, {**assignments, GHOST: "none"})
        # a ghost created: tag first, then the outcome, so that the space's
        # image cache holds one entry per outcome and one per rule, not their product
        return self.space.image(self.space.image(part, {GHOST: ghost_value(ghost)}), assignments)

    def leaving(self, region: Set, rule: int) -> Set:
        """``region`` (whose ghost is ``rule``) where rule ``rule`` does not apply."""
        return self.space.intersect(region, self.leave_tag)

    def is_empty(self, region: Set) -> bool:
        return self.space.is_empty(region)
