"""The sets the latency semantics needs, on one BDD state space.

SEMANTICS.md sections 2 and 4. A :class:`Loop` holds a plan's closed loop
symbolically: node sets are BDDs over the world features plus ``@ghost``
(the pending ghost, ``none`` or a rule index); the rule regions (first rule
whose test holds), the ambiguous states, every precondition, the nodes each
action acts on, ``D_max`` by value and the image of a node set under every
arc. :class:`SymbolicRegions` is the BDD reading of
:class:`circa_verify.semantics.definitions.RegionAlgebra`, on which the coarse
pass evaluates the definitions of section 4 block by block.

Images (:meth:`Loop.post`) do not walk the arcs one by one: the arcs of
:func:`~circa_verify.semantics.definitions.arcs_of` out of every node at once
are read once as guarded updates (:class:`Transfer`, a partitioned transition
relation), made one relation of the space (on cudd one BDD over current and
next-state variables), and applied to a node set in one and-abstract. They,
the reachable layers and the timed bounds are kept by what of the preemption
sets the arcs read (:meth:`Loop.moving_key`): a transition whose outcomes all
fail changes no image, so an iteration that only changes its preemption set
repeats the previous one's sets.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Iterable, Iterator, Mapping, Sequence

from ..language.model import Literal, Plan, Transition
from ..semantics.bounds import response_bounds
from ..semantics.budget import checkpoint
from ..semantics.definitions import (CREATES_GHOST, SAME_GHOST, Arc, DwellTerm, arcs_of, dwell_classes,
                                     is_enabling_label, node_dwell, plan_dwell_terms)
from ..semantics.regions import StateRegions
from ..semantics.world import World
from ..symbolic import make_space

__all__ = ["GHOST", "Set", "ghost_value", "Loop", "SingleNodeSets", "SymbolicRegions", "Transfer"]

#: The engine's own feature: the pending ghost (``none`` or a rule index).
GHOST = "@ghost"

Set = Any


#: the kind of an action's arcs out of nodes where it acts either as the
#: rule that applies or as a pending ghost (when the two need not be told apart)
ACTION_OR_GHOST = "action or ghost"


def ghost_value(rule: int | None) -> str:
    return "none" if rule is None else str(rule)


@dataclass(frozen=True)
class Transfer:
    """One arc label and outcome of :func:`~circa_verify.semantics.definitions.arcs_of`
    out of every node at once, as a guarded update (one part of a
    partitioned transition relation): the image of nodes ``S`` is
    ``image_onto(S, guard, features, onto)``, of the tagged ``S`` when
    ``tagged`` (a ``ghost-created`` arc, :meth:`SingleNodeSets.creating`)."""

    transition: str
    kind: str
    tagged: bool
    guard: Set
    features: tuple[str, ...]
    onto: Set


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
        #: ``(action, kind, enabled)``: the nodes ``action`` acts on as
        #: ``kind`` (``action``: the rule that applies; ``ghost``: a pending
        #: ghost; or either), where it is enabled or not
        self.acting_by: dict[tuple[str, str, bool], Set] = {}
        #: ``(action, kind)`` pairs, told apart (True) or not (False)
        self.acting_kinds = {
            labelled: tuple((domain.transition(name), kind) for name in self.actions
                            for kind in (("action", "ghost") if labelled else (ACTION_OR_GHOST,)))
            for labelled in (True, False)}
        for name in self.actions:
            for kind, acting in (("action", sp.intersect(self.acting[name], self.none)),
                                 ("ghost", sp.difference(self.acting[name], self.none)),
                                 (ACTION_OR_GHOST, self.acting[name])):
                self.acting_by[(name, kind, True)] = sp.intersect(acting, self.pre[name])
                self.acting_by[(name, kind, False)] = sp.difference(acting, self.pre[name])
        self._firing_tags: dict[str, tuple[Set, Set]] = {}
        #: ``(s, i)`` for every state ``s`` where rule ``i`` applies (:meth:`tag`)
        self.tag_relation = self.union_of(sp.intersect(self.region[i], self.ghost_is[i]) for i in range(n))
        #: the timed transitions with an outcome other than failure: the only
        #: ones whose preemption sets change an image (and reachability)
        self.moving = tuple(t for t in self.timed if any(not o.failure for o in t.outcomes))
        self._transfers: dict[tuple[str, int, object], tuple[tuple[str, ...], Set]] = {}
        self._tables: dict[tuple[Set, ...], tuple[Transfer, ...]] = {}
        self._relations: dict[tuple[tuple[Set, ...], tuple[int, ...]], tuple[Any, Any | None]] = {}
        self._reachable: dict[tuple[Set, ...], tuple[list[Set], Set]] = {}
        #: :func:`circa_verify.latency.timed.timed_bounds`, by transition, reached set and :meth:`moving_key`
        self.bounds_cache: dict[tuple[str, Set, tuple[Set, ...]], Any] = {}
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
        applies: ``nodes`` without ghost, the ghost then read off
        :attr:`tag_relation` (one and-abstract, whatever the rule count)."""
        return self.space.image_onto(nodes, self.none, (GHOST,), self.tag_relation)

    def firing_tag(self, transition: Transition, firing: Set) -> Set:
        """:meth:`tag` of ``firing``, the nodes where nonvolitional
        ``transition`` fires, kept while ``firing`` is the same set."""
        held = self._firing_tags.get(transition.name)
        if held is None or held[0] is not firing:
            held = self._firing_tags[transition.name] = (firing, self.tag(firing))
        return held[1]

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
             labelled: bool = False, failures: bool = True) -> Iterator[Arc[Set]]:
        """The arcs of :func:`circa_verify.semantics.definitions.arcs_of` out of
        every single node of ``sources`` at once (``unpreempted[t]``: the nodes
        where timed ``t`` is not preempted), over labels other than ``exclude``;
        ``labelled``: an action's arcs from current rules and from pending
        ghosts apart (their kinds differ), else together; ``failures``: the
        arcs to FAILURE too."""
        return arcs_of(SingleNodeSets(self, unpreempted, labelled), sources, self.nonvolitional, exclude, failures)

    def transfer(self, transition: Transition, outcome: int, mode: object) -> tuple[tuple[str, ...], Set]:
        """``(features, onto)`` of an arc of ``arcs_of`` (its ``mode``): its
        image of nodes ``S`` is ``image_onto(S, full, features, onto)``: the
        outcome's features (and the ghost, cleared by an action's arc) take
        their new values; a created ghost lands only where its rule does not
        apply (:attr:`leave_tag`)."""
        key = (transition.name, outcome, mode)
        held = self._transfers.get(key)
        if held is None:
            sp = self.space
            assignments = transition.outcomes[outcome].as_dict()
            if mode is not SAME_GHOST and mode is not CREATES_GHOST:
                assignments = {**assignments, GHOST: "none"}
            onto = sp.assignment(assignments)
            if mode is CREATES_GHOST:
                onto = sp.intersect(onto, self.leave_tag)
            held = self._transfers[key] = (tuple(assignments), onto)
        return held

    def moving_key(self, unpreempted: Mapping[str, Set]) -> tuple[Set, ...]:
        """What of ``unpreempted`` the images read: the sets of the
        :attr:`moving` transitions (the others' arcs all go to FAILURE)."""
        return tuple(unpreempted[t.name] for t in self.moving)

    def transfers(self, unpreempted: Mapping[str, Set]) -> tuple[Transfer, ...]:
        """The arcs of :meth:`arcs` out of every node (FAILURE aside), as
        guarded updates: the arcs out of nodes ``S`` are these cut to ``S``,
        since :class:`SingleNodeSets` answers each question node by node
        (and tagging commutes with intersection)."""
        key = self.moving_key(unpreempted)
        table = self._tables.get(key)
        if table is None:
            entries = []
            for arc in self.arcs(self.space.full, unpreempted, failures=False):
                features, onto = self.transfer(arc.via, arc.outcome, arc.mode)  # type: ignore[arg-type]
                entries.append(Transfer(arc.transition, arc.kind, arc.mode is CREATES_GHOST, arc.source, features,
                                        onto))
            table = self._tables[key] = tuple(entries)
        return table

    def relations(self, unpreempted: Mapping[str, Set], exclude: Transition | None = None
                  ) -> tuple[Any, Any | None]:
        """:meth:`transfers` over labels other than ``exclude``, as two
        relations of the space (``space.relation``): from nodes, and from
        tagged nodes (the ``ghost-created`` arcs; None when there are none)."""
        table = self.transfers(unpreempted)
        kept = tuple(k for k, entry in enumerate(table)
                     if exclude is None or is_enabling_label(exclude, entry.transition, entry.kind))
        key = (self.moving_key(unpreempted), kept)
        held = self._relations.get(key)
        if held is None:
            sp = self.space
            plain = [(table[k].guard, table[k].features, table[k].onto) for k in kept if not table[k].tagged]
            tagged = [(table[k].guard, table[k].features, table[k].onto) for k in kept if table[k].tagged]
            held = self._relations[key] = (sp.relation(plain), sp.relation(tagged) if tagged else None)
        return held

    def post(self, sources: Set, unpreempted: Mapping[str, Set], exclude: Transition | None = None,
             within: Set | None = None) -> Set:
        """Every node an arc from ``sources`` reaches (FAILURE aside), over
        arcs labelled other than ``exclude`` (a nonvolitional transition);
        only those inside ``within`` when given."""
        plain, tagged = self.relations(unpreempted, exclude)
        pairs = [(sources, plain)] if tagged is None else [(sources, plain), (self.tag(sources), tagged)]
        return self.space.relation_image(pairs, within)

    def neighbourhood(self, nodes: Set) -> Set:
        """The nodes equal to a node of ``nodes`` outside the features one
        outcome of one transition assigns, and the ghost: every node with an
        arc into ``nodes`` (or from it) lies in it."""
        sp = self.space
        changed = {tuple(outcome.as_dict()) + (GHOST,) for t in self.domain.transitions for outcome in t.outcomes
                   if not outcome.failure}
        return self.union_of(sp.forget(nodes, features) for features in sorted(changed))

    def reachable(self, unpreempted: Mapping[str, Set], what: str) -> tuple[list[Set], Set]:
        """The BFS layers from the initial nodes over the arcs of
        ``unpreempted`` and their union; the same for every ``unpreempted``
        with the same :meth:`moving_key` (the coarse pass's untimed set is
        then the first fixpoint iteration's)."""
        key = self.moving_key(unpreempted)
        held = self._reachable.get(key)
        if held is None:
            sp = self.space
            layers = [self.init]
            reached = frontier = self.init
            while True:
                checkpoint(len(layers), what)
                frontier = sp.difference(self.post(frontier, unpreempted), reached)
                if sp.is_empty(frontier):
                    break
                layers.append(frontier)
                reached = sp.union(reached, frontier)
            held = self._reachable[key] = (layers, reached)
        return held[0], held[1]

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
        self._region: Set | None = None
        self._region_tag: tuple[Set | None, Set | None] = (None, None)
        self._firing_parts: dict[str, Set] = {}

    def _firing(self, transition: Transition) -> Set:
        """The nodes where nonvolitional ``transition`` fires (the
        unpreempted nodes enable it; an event fires wherever enabled)."""
        firing = self.unpreempted_at.get(transition.name)   # the timed ones
        return self.loop.pre[transition.name] if firing is None else firing

    def firing_part(self, nodes: Set, transition: Transition) -> Set:
        self._region = nodes
        part = self.space.intersect(nodes, self._firing(transition))
        self._firing_parts[transition.name] = part
        return part

    def creating(self, part: Set, transition: Transition) -> Set:
        """The creating nodes ``(s, none)`` of ``part``, held *tagged*: as
        ``(s, i)``, ``i`` the rule that applies at ``s`` (what the image
        under :data:`CREATES_GHOST` starts from; :meth:`preimage` answers
        untagged). The tag of the region's firing part is the tag of the
        region (made once) and of where ``transition`` fires (kept by the
        loop): tagging is one-to-one, so it commutes with intersection."""
        loop = self.loop
        if part is not self._firing_parts.get(transition.name):
            return loop.tag(part)
        if self._region_tag[0] is not self._region:
            self._region_tag = (self._region, loop.tag(self._region))
        return self.space.intersect(self._region_tag[1], loop.firing_tag(transition, self._firing(transition)))

    def actions(self, nodes: Set) -> Iterable[tuple[Transition, str]]:
        return self.loop.acting_kinds[self.labelled]

    def acting_part(self, nodes: Set, action: Transition, kind: str, enabled: bool) -> Set:
        return self.space.intersect(nodes, self.loop.acting_by[(action.name, kind, enabled)])

    def image(self, part: Set, transition: Transition, outcome: int, mode: object) -> Set:
        # under CREATES_GHOST ``part`` is tagged (:meth:`creating`)
        features, onto = self.loop.transfer(transition, outcome, mode)
        return self.space.image_onto(part, self.space.full, features, onto)

    def preimage(self, arc: Arc[Set], targets: Set) -> Set:
        """The nodes whose arc of this label (out of ``arc.source``) reaches ``targets``."""
        sp, loop = self.space, self.loop
        assignments = arc.via.outcomes[arc.outcome].as_dict()  # type: ignore[index]
        if arc.mode is SAME_GHOST:
            return sp.intersect(arc.source, sp.preimage(targets, assignments))
        if arc.mode is CREATES_GHOST:   # the source is tagged (:meth:`creating`): untag the answer
            tagged = sp.intersect(arc.source, sp.preimage(sp.intersect(targets, loop.leave_tag), assignments))
            return sp.image(tagged, {GHOST: "none"})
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
