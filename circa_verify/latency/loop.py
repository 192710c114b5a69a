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
from typing import Any, Iterable, Mapping, Sequence

from ..language.model import Literal, Plan, Transition
from ..semantics.bounds import response_bounds
from ..semantics.definitions import SAME_GHOST, DwellTerm, dwell_classes, is_enabling_label, node_dwell, plan_dwell_terms
from ..semantics.regions import StateRegions
from ..semantics.world import World
from ..symbolic import make_space

__all__ = ["GHOST", "Set", "ghost_value", "Loop", "SymbolicRegions"]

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
        #: nodes whose action can take effect (its precondition holds)
        self.acting_ok = {name: sp.intersect(self.acting[name], self.pre[name]) for name in self.actions}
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

    # -- arcs -----------------------------------------------------------------
    def tag(self, nodes: Set) -> Set:
        """``(s, i)`` for every ``(s, none)`` in ``nodes`` where rule ``i`` applies."""
        sp = self.space
        plain = sp.intersect(nodes, self.none)
        return self.union_of(
            sp.image(sp.intersect(plain, self.region[i]), {GHOST: str(i)}) for i in range(len(self.rules))
        )

    def allowed(self, t: Transition, sources: Set, unpreempted: Mapping[str, Set]) -> Set:
        """The nodes of ``sources`` with an arc of nonvolitional ``t``
        (``unpreempted[t]`` holds only nodes where ``t`` is enabled)."""
        if t.dmin > 0:
            return self.space.intersect(sources, unpreempted[t.name])
        return self.space.intersect(sources, self.pre[t.name])

    def post(self, sources: Set, unpreempted: Mapping[str, Set], tagged_unpreempted: Mapping[str, Set],
             exclude: Transition | None = None) -> Set:
        """Every node an arc from ``sources`` reaches (FAILURE aside), over
        arcs labelled other than ``exclude`` (a nonvolitional transition).

        The arcs of :func:`circa_verify.semantics.definitions.node_arcs`, for
        every single node of ``sources`` at once (tested against it in
        ``tests/test_semantics_core.py``)."""
        sp = self.space
        out = []
        tagged = None
        for t in self.nonvolitional:
            if exclude is not None and not is_enabling_label(exclude, t.name, t.kind.value):
                continue
            src = self.allowed(t, sources, unpreempted)
            if sp.is_empty(src):
                continue
            if tagged is None:
                tagged = self.tag(sources)
            tsrc = sp.intersect(tagged, tagged_unpreempted[t.name])
            for o in t.outcomes:
                if o.failure:
                    continue
                out.append(sp.image(src, o.as_dict()))
                if not sp.is_empty(tsrc):
                    out.append(sp.intersect(sp.image(tsrc, o.as_dict()), self.leave_tag))
        for name in self.actions:
            src = sp.intersect(sources, self.acting_ok[name])
            if sp.is_empty(src):
                continue
            for o in self.domain.transition(name).outcomes:
                if not o.failure:
                    out.append(sp.image(src, {**o.as_dict(), GHOST: "none"}))
        return self.union_of(out)

    def tagged(self, unpreempted: Mapping[str, Set]) -> dict[str, Set]:
        """``tag`` of every preemption set (events: of every node where they
        are enabled)."""
        everything = self.tag(self.space.full)
        return {t.name: (self.tag(unpreempted[t.name]) if t.dmin > 0
                         else self.space.intersect(everything, self.pre[t.name])) for t in self.nonvolitional}

    def bad(self, reached: Set, unpreempted: Mapping[str, Set]) -> Set:
        """Reached nodes with an arc to FAILURE, or an ambiguous state."""
        sp = self.space
        result = sp.intersect(reached, self.ambiguous)
        for t in self.nonvolitional:
            if t.leads_to_failure:
                result = sp.union(result, self.allowed(t, reached, unpreempted))
        for name in self.actions:
            acting = sp.intersect(reached, self.acting[name])
            result = sp.union(result, sp.difference(acting, self.pre[name]))
            if self.domain.transition(name).leads_to_failure:
                result = sp.union(result, sp.intersect(acting, self.pre[name]))
        return result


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
