"""The definitions of SEMANTICS.md section 4, each written once.

Seed, "Definitions" and "Algorithm". Every engine that builds a plan graph
reads its nodes through these functions: the explicit finest graph
(:mod:`circa_verify.semantics.plangraph`), the latency engine's coarse
blocks and finest symbolic partition (:mod:`circa_verify.latency`), and
the planner's cubes. A change to the meaning (how a pending ghost bounds the
dwell, which arcs a node has, a tie rule) is made here and nowhere else.

A node is a *region* (its set of world states) with the rule that applies
on it and its pending ghost. What a region must offer is
:class:`RegionAlgebra`; three representations provide it: explicit states
(:class:`circa_verify.semantics.regions.StateRegions`), feature cubes of
per-feature bit masks (:class:`circa_verify.semantics.regions.CubeRegions`)
and BDD node sets (:class:`circa_verify.latency.loop.SymbolicRegions`).

One function per definition:

- ``R``: :func:`circa_verify.semantics.bounds.response_bounds` (section 2);
- possibly / necessarily enabled: :func:`possibly_enabled`,
  :func:`necessarily_enabled`;
- ``D_max``: :func:`node_dwell`, from the candidates :func:`dwell_terms`
  lists once; the by-value form :func:`dwell_classes` (all nodes
  partitioned by ``D_max`` with a few set operations) is computed from the
  same candidates;
- the arcs out of a node (ghost creation, inappropriate actions, failure
  outcomes): :func:`arcs_of`, over :class:`NodeSets`: one node of a region
  algebra (:func:`node_arcs`), or every single-state node of a BDD set at
  once (the latency engine's images, failures, arc count and predecessor
  search);
- enabling predecessors: :func:`enabling_edges` (the label test
  :func:`is_enabling_label`);
- the goal region (seed: the planner drives the system "towards states that
  satisfy as many goal propositions as possible"; issue 12, item 7):
  :func:`goal_status`, which every engine reads its reached set through;
- ``W`` and ``L_min``: :func:`latency_weights` over :func:`node_weight`
  (read as a threshold, :func:`weight_needed`, by the symbolic weight
  sets), :func:`lmin_from_weights` (the one formula, which the symbolic
  threshold form reads too) and
  :func:`latency_lower_bounds`; preemption: :func:`is_preempted`.

Section 3's edges have their own home, :mod:`circa_verify.semantics.closedloop`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Callable, Generic, Hashable, Iterable, Iterator, Mapping, Protocol, Sequence, TypeVar


from ..language.times import time_lt
from ..language.model import Domain, Kind, Literal, Transition

if TYPE_CHECKING:
    import networkx as nx

__all__ = [
    "RegionAlgebra",
    "SetAlgebra",
    "possibly_enabled",
    "necessarily_enabled",
    "DwellTerm",
    "dwell_terms",
    "plan_dwell_terms",
    "action_dwell_terms",
    "term_applies",
    "node_dwell",
    "dwell_classes",
    "SAME_GHOST",
    "node_weight",
    "CREATES_GHOST",
    "Arc",
    "NodeSets",
    "arcs_of",
    "OneNode",
    "node_arcs",
    "is_enabling_label",
    "enabling_edges",
    "latency_weights",
    "weight_needed",
    "lmin_from_weights",
    "latency_lower_bounds",
    "is_preempted",
    "goal_status",
]

Region = TypeVar("Region")
S = TypeVar("S")


class RegionAlgebra(Protocol[Region]):
    """What a node's state set offers the definitions of section 4.

    ``enabled_part``, ``image`` and ``leaving`` may return an empty region;
    ``is_empty`` says so.
    """

    def meets(self, region: Region, transition: Transition) -> bool:
        """Some state of ``region`` satisfies ``pre(transition)``."""

    def within(self, region: Region, transition: Transition) -> bool:
        """Every state of ``region`` satisfies ``pre(transition)``."""

    def enabled_part(self, region: Region, transition: Transition) -> Region:
        """The states of ``region`` that satisfy ``pre(transition)``."""

    def image(self, part: Region, transition: Transition, outcome: int, ghost: int | None | object) -> Region:
        """The successors of ``part`` (inside ``pre(transition)``) by the
        transition's non-failure outcome number ``outcome``, as nodes with
        pending ghost ``ghost`` (:data:`SAME_GHOST`: the ghost of ``part``,
        unchanged)."""

    def leaving(self, region: Region, rule: int) -> Region:
        """The states of ``region`` where rule ``rule`` does not apply."""

    def is_empty(self, region: Region) -> bool:
        ...


class SetAlgebra(Protocol[S]):
    """Set operations on node sets (what :mod:`circa_verify.symbolic` offers)."""

    full: S
    empty: S

    def union(self, a: S, b: S) -> S: ...

    def intersect(self, a: S, b: S) -> S: ...

    def difference(self, a: S, b: S) -> S: ...

    def is_empty(self, a: S) -> bool: ...


# -- possibly and necessarily enabled ---------------------------------------------

def possibly_enabled(algebra: RegionAlgebra[Region], region: Region, transition: Transition) -> bool:
    """``t`` is possibly enabled in a node: in some of its states."""
    return algebra.meets(region, transition)


def necessarily_enabled(algebra: RegionAlgebra[Region], region: Region, transition: Transition) -> bool:
    """``t`` is necessarily enabled in a node: in every one of its states."""
    return algebra.within(region, transition)


#: the ``ghost`` of :meth:`RegionAlgebra.image` for an arc that keeps the
#: source's pending ghost (a nonvolitional arc out of ``(S, g)``, or out of
#: ``(S, none)`` to ``(S', none)``): a representation that carries the
#: ghost in its sets need not rewrite it
SAME_GHOST = object()


# -- D_max ------------------------------------------------------------------------

@dataclass(frozen=True)
class DwellTerm:
    """One candidate of ``D_max``: ``R`` of a rule that applies (``bounds``
    ``"rule"``, ``key`` the rule), ``dmax`` of a reliable temporal
    necessarily enabled (``"reliable"``, ``key`` the transition), or ``R``
    of a pending ghost (``"ghost"``, ``key`` the ghost's rule)."""

    bounds: str
    key: object
    value: Fraction
    source: str


def dwell_terms(rule_bounds: Mapping[int, tuple[Fraction | None, str]],
                reliables: Iterable[Transition]) -> tuple[DwellTerm, ...]:
    """Every candidate of ``D_max``, in the order that breaks ties: the
    rule's ``R``, each reliable's ``dmax`` (domain order), the ghost's ``R``.

    ``rule_bounds`` maps a rule (however a representation names it: a rule
    index, or the planner's action) to its ``R`` and action name; an ``R``
    of None bounds nothing.
    """
    rules, ghosts, dmaxes = [], [], []
    for key, (bound, action) in rule_bounds.items():
        if bound is None:
            continue
        rules.append(DwellTerm("rule", key, bound, f"R({action})"))
        ghosts.append(DwellTerm("ghost", key, bound, f"R({action}) of the pending ghost"))
    for reliable in reliables:
        if reliable.max_delay is None:
            raise ValueError(f"reliable temporal {reliable.name} has no MAX-DELAY")
        dmaxes.append(DwellTerm("reliable", reliable, reliable.max_delay, f"dmax({reliable.name})"))
    return tuple(rules + dmaxes + ghosts)


def plan_dwell_terms(domain: Domain, rule_actions: Sequence[str],
                     response: Sequence[Fraction]) -> tuple[DwellTerm, ...]:
    """:func:`dwell_terms` of a plan: rules by index, with their ``R``."""
    return dwell_terms({i: (response[i], action) for i, action in enumerate(rule_actions)},
                       domain.by_kind(Kind.RELIABLE))


def action_dwell_terms(domain: Domain, response: Sequence[Fraction | None]) -> tuple[DwellTerm, ...]:
    """:func:`dwell_terms` with rules named by their action's transition
    index, as the planner names them (one TAP per action); ``response`` is
    by transition index (None where a transition is no action)."""
    return dwell_terms({k: (response[k], t.name) for k, t in enumerate(domain.transitions) if t.volitional},
                       domain.by_kind(Kind.RELIABLE))


def term_applies(term: DwellTerm, rule: object | None, ghost: object | None,
                 necessarily: Callable[[Transition], bool]) -> bool:
    """Whether a candidate bounds the dwell of a node with this rule, pending
    ghost and necessarily enabled reliables."""
    if term.bounds == "rule":
        return rule is not None and term.key == rule
    if term.bounds == "ghost":
        return ghost is not None and term.key == ghost
    return necessarily(term.key)  # type: ignore[arg-type]


def node_dwell(algebra: RegionAlgebra[Region], region: Region, terms: Sequence[DwellTerm],
               rule: object | None, ghost: object | None) -> tuple[Fraction | None, str]:
    """``D_max`` of the node ``(region, rule, ghost)`` and its source.

    SEMANTICS.md section 4: the least of ``R`` of the rule that applies,
    ``dmax`` of every reliable temporal necessarily enabled and ``R`` of the
    pending ghost; ``inf`` (None) when there is none of them. A tie names
    the first candidate of :func:`dwell_terms`.
    """
    def necessarily(t: Transition) -> bool:
        return necessarily_enabled(algebra, region, t)

    best: DwellTerm | None = None
    for term in terms:
        if term_applies(term, rule, ghost, necessarily):
            if best is None or term.value < best.value:
                best = term
    if best is None:
        return None, "D_max (no rule applies)"
    return best.value, best.source


def dwell_classes(terms: Sequence[DwellTerm], where: Callable[[DwellTerm], S],
                  sets: SetAlgebra[S]) -> tuple[list[tuple[Fraction, S]], S]:
    """:func:`node_dwell` by value, on single-state nodes: ``(d, nodes with
    D_max = d)`` ascending, and the nodes with infinite dwell.

    ``where(term)`` is the set of nodes a candidate applies to (on a single
    state, necessarily enabled is enabled). ``D_max(n) >= d`` iff no
    candidate below ``d`` applies to ``n``.
    """
    values = sorted({term.value for term in terms})

    def at_least(d: Fraction | None) -> S:
        result = sets.full
        for term in terms:
            if d is None or term.value < d:
                result = sets.difference(result, where(term))
        return result

    infinite = at_least(None)
    levels = [at_least(d) for d in values]
    classes: list[tuple[Fraction, S]] = []
    for k, d in enumerate(values):
        upper = levels[k + 1] if k + 1 < len(values) else infinite
        part = sets.difference(levels[k], upper)
        if not sets.is_empty(part):
            classes.append((d, part))
    return classes, infinite


# -- arcs -------------------------------------------------------------------------

#: the ``mode`` of an arc whose targets carry the ghost it creates (the
#: source's rule): :meth:`NodeSets.image` tags before the outcome
CREATES_GHOST = object()


class Arc(Generic[Region]):
    """An arc out of a set of nodes (one node, or many at once), before its
    targets are looked up: from the nodes ``source`` to every node that meets
    ``image`` (None: FAILURE), carrying ``ghost`` (the target's pending ghost,
    where the nodes name it; a BDD node set carries it inside ``image``).

    ``kind`` is the transition's kind, ``action`` or ``ghost``; ``why`` is
    ``failure-outcome``, ``inappropriate``, ``ghost-created`` or empty;
    ``via`` and ``outcome`` are the transition and outcome number (None for
    an inappropriate action), ``mode`` how the targets' ghost is set
    (:data:`SAME_GHOST`, :data:`CREATES_GHOST`, or None: cleared). The image
    is computed when first read (a predecessor search reads ``source`` only).
    A ``ghost-created`` arc's ``source`` is as :meth:`NodeSets.creating`
    holds it.
    """

    __slots__ = ("transition", "kind", "why", "source", "ghost", "via", "outcome", "mode", "failure", "_nodes",
                 "_image")

    def __init__(self, via: Transition, kind: str, why: str, source: Region, ghost: int | None,
                 outcome: int | None, mode: object, nodes: "NodeSets[Region] | None") -> None:
        self.transition = via.name
        self.via, self.kind, self.why, self.source, self.ghost = via, kind, why, source, ghost
        self.outcome, self.mode = outcome, mode
        #: the arc goes to FAILURE
        self.failure = outcome is None or via.outcomes[outcome].failure
        self._nodes: NodeSets[Region] | None = nodes
        self._image: Region | None = None

    @property
    def image(self) -> Region | None:
        """The nodes the arc reaches (None: FAILURE)."""
        nodes = self._nodes
        if nodes is not None:
            self._nodes = None
            if not self.failure:
                self._image = nodes.image(self.source, self.via, self.outcome, self.mode)  # type: ignore[arg-type]
        return self._image

    def __repr__(self) -> str:
        return f"Arc({self.transition!r}, {self.kind!r}, {self.why!r})"


class NodeSets(Protocol[Region]):
    """A set of plan-graph nodes, each with its rule and pending ghost, as
    :func:`arcs_of` reads it: one node of a :class:`RegionAlgebra`
    (:class:`OneNode`: the coarse blocks, the planner's cubes, explicit
    states), or every single-state node of a BDD set at once
    (:class:`circa_verify.latency.loop.SingleNodeSets`: the latency engine's
    images, failures and predecessor search).
    """

    def firing_part(self, nodes: Region, transition: Transition) -> Region:
        """The states of ``nodes`` where nonvolitional ``transition`` is
        enabled, of the nodes where it is not preempted."""

    def creating(self, part: Region, transition: Transition) -> Region:
        """The nodes of ``part`` (the firing part of nonvolitional
        ``transition``) with no pending ghost where a rule applies: the
        source of the ``ghost-created`` arcs, as :meth:`image` under
        :data:`CREATES_GHOST` reads it (a representation may hold it tagged
        with the ghost to create)."""

    def actions(self, nodes: Region) -> Iterable[tuple[Transition, str]]:
        """``(action, kind)`` for the actions that act on nodes of ``nodes``:
        ``kind`` ``action`` for the rule that applies (no ghost pending),
        ``ghost`` for a pending ghost."""

    def acting_part(self, nodes: Region, action: Transition, kind: str, enabled: bool) -> Region:
        """Of the nodes of ``nodes`` that ``action`` acts on as ``kind``:
        ``enabled``, the states where it is enabled; else the nodes where it
        is not necessarily enabled."""

    def image(self, part: Region, transition: Transition, outcome: int, mode: object) -> Region:
        """The nodes reached from ``part`` by the outcome, their ghost per
        ``mode``; under :data:`CREATES_GHOST` only those where the created
        ghost's rule does not apply."""

    def target_ghost(self, mode: object) -> int | None:
        """The pending ghost of the targets of an arc of ``mode``, where the
        nodes name it (None otherwise)."""

    def is_empty(self, region: Region) -> bool: ...


def arcs_of(nodes: NodeSets[Region], region: Region, nonvolitional: Iterable[Transition],
            exclude: Transition | None = None, failures: bool = True) -> Iterator[Arc[Region]]:
    """The arcs out of the nodes ``region`` (SEMANTICS.md section 4), over
    labels other than ``exclude`` (:func:`is_enabling_label`); those to
    FAILURE too unless ``failures`` is False. Their images are computed when
    read, and a ``ghost-created`` arc's may be empty.

    Every possibly enabled nonvolitional ``t`` not preempted, one arc per
    outcome: a failure outcome to FAILURE; the pending ghost (or none) is
    kept; out of ``(S, none)`` where rule ``i`` applies, also to ``(S', i)``
    into states where ``i`` does not apply (``ghost-created``). Then the
    acting rule's action (the current one, none while a ghost is pending;
    or the pending ghost): to FAILURE where it is not necessarily enabled
    (``inappropriate``), and one arc per outcome from where it is enabled,
    to ``(S', none)``.
    """
    for t in nonvolitional:
        if exclude is not None and not is_enabling_label(exclude, t.name, t.kind.value):
            continue
        part = nodes.firing_part(region, t)
        if nodes.is_empty(part):
            continue
        kind = t.kind.value
        creating: Region | None = None
        for k, outcome in enumerate(t.outcomes):
            if outcome.failure:
                if failures:
                    yield Arc(t, kind, "failure-outcome", part, None, k, None, None)
                continue
            yield Arc(t, kind, "", part, nodes.target_ghost(SAME_GHOST), k, SAME_GHOST, nodes)
            if creating is None:
                creating = nodes.creating(part, t)
            if not nodes.is_empty(creating):
                yield Arc(t, kind, "ghost-created", creating, nodes.target_ghost(CREATES_GHOST), k, CREATES_GHOST,
                          nodes)
    for action, kind in nodes.actions(region):
        if failures:
            wrong = nodes.acting_part(region, action, kind, enabled=False)
            if not nodes.is_empty(wrong):
                yield Arc(action, kind, "inappropriate", wrong, None, None, None, None)
        part = nodes.acting_part(region, action, kind, enabled=True)
        if nodes.is_empty(part):
            continue
        for k, outcome in enumerate(action.outcomes):
            if not outcome.failure:
                yield Arc(action, kind, "", part, None, k, None, nodes)
            elif failures:
                yield Arc(action, kind, "failure-outcome", part, None, k, None, None)


#: "none of the node's states" in :class:`OneNode` (each algebra spells its
#: own empty region differently; this one needs no algebra to make)
_EMPTY: object = object()


class OneNode(Generic[Region]):
    """One node ``(region, rule, ghost)`` of a :class:`RegionAlgebra` as
    :class:`NodeSets`: each question is answered for the node as a whole
    (all of its states or none), as section 4 asks of a coarse node.
    ``allowed(t)``: nonvolitional ``t`` is not preempted at the node;
    ``acting`` False: leave out the acting action's arcs (the planner adds a
    transition's arcs when it stops being preempted, apart from the rest)."""

    def __init__(self, algebra: RegionAlgebra[Region], rule: int | None, ghost: int | None,
                 action_of: Callable[[int], Transition], allowed: Callable[[Transition], bool],
                 acting: bool = True) -> None:
        self.algebra, self.rule, self.ghost = algebra, rule, ghost
        self.action_of, self.allowed, self.acting = action_of, allowed, acting

    def _enabled_part(self, nodes: Region, transition: Transition) -> Region:
        if nodes is _EMPTY or not possibly_enabled(self.algebra, nodes, transition):
            return _EMPTY  # type: ignore[return-value]
        return self.algebra.enabled_part(nodes, transition)

    def firing_part(self, nodes: Region, transition: Transition) -> Region:
        part = self._enabled_part(nodes, transition)
        if part is _EMPTY or not self.allowed(transition):
            return _EMPTY  # type: ignore[return-value]
        return part

    def creating(self, part: Region, transition: Transition) -> Region:
        return part if self.ghost is None and self.rule is not None else _EMPTY  # type: ignore[return-value]

    def actions(self, nodes: Region) -> Iterable[tuple[Transition, str]]:
        acting = self.rule if self.ghost is None else self.ghost
        if acting is None or not self.acting:
            return ()
        return ((self.action_of(acting), "action" if self.ghost is None else "ghost"),)

    def acting_part(self, nodes: Region, action: Transition, kind: str, enabled: bool) -> Region:
        if enabled:
            return self._enabled_part(nodes, action)
        return _EMPTY if necessarily_enabled(self.algebra, nodes, action) else nodes  # type: ignore[return-value]

    def image(self, part: Region, transition: Transition, outcome: int, mode: object) -> Region:
        if mode is CREATES_GHOST:
            return self.algebra.leaving(self.algebra.image(part, transition, outcome, self.rule), self.rule)  # type: ignore[arg-type]
        return self.algebra.image(part, transition, outcome, mode)

    def target_ghost(self, mode: object) -> int | None:
        if mode is SAME_GHOST:
            return self.ghost
        return self.rule if mode is CREATES_GHOST else None

    def is_empty(self, region: Region) -> bool:
        return region is _EMPTY or self.algebra.is_empty(region)


def node_arcs(algebra: RegionAlgebra[Region], region: Region, rule: int | None, ghost: int | None,
              nonvolitional: Iterable[Transition], action_of: Callable[[int], Transition],
              allowed: Callable[[Transition], bool]) -> Iterator[Arc[Region]]:
    """The arcs out of the node ``(region, rule, ghost)``: :func:`arcs_of`
    on :class:`OneNode` (``allowed(t)``: ``t`` is not preempted there),
    without the ``ghost-created`` arcs whose image is empty."""
    for arc in arcs_of(OneNode(algebra, rule, ghost, action_of, allowed), region, nonvolitional):
        if arc.why == "ghost-created" and algebra.is_empty(arc.image):
            continue
        yield arc


# -- enabling predecessors, W and L_min -----------------------------------------------

def is_enabling_label(t: Transition, label: str, kind: str) -> bool:
    """An arc so labelled can make its source an enabling predecessor for
    ``t``: it is labelled other than ``t``."""
    return not (label == t.name and kind == t.kind.value)


def enabling_edges(t: Transition, arcs: Iterable[tuple[Hashable, str, str, Hashable | None]],
                   enabled: Iterable[Hashable]) -> list[tuple[Hashable, Hashable]]:
    """``p -> n`` for every ``p in ep(t, n)``: an arc ``p -> n`` labelled other
    than ``t``, ``t`` possibly enabled at both (``enabled``); ``arcs`` are
    ``(source, label, kind, target)``, target None for FAILURE."""
    enabled = set(enabled)
    return [(source, target) for source, label, kind, target in arcs
            if target is not None and source in enabled and target in enabled
            and is_enabling_label(t, label, kind)]


def latency_weights(enabled: Iterable[Hashable], edges: Iterable[tuple[Hashable, Hashable]],
                    dwells: Mapping[Hashable, Fraction | None]) -> tuple[dict[Hashable, Fraction | None], nx.DiGraph]:
    """``W(t, n) = D_max(n) + max over ep(t, n) of W(t, p)`` for every node of
    ``enabled`` (None: infinite, when a cycle of enabling predecessors or an
    infinite dwell reaches ``n``), and the enabling-predecessor graph."""
    import networkx as nx  # deferred: 0.3 s at the start of every command, needed by explicit graphs only

    enabled = set(enabled)
    graph = nx.DiGraph()
    graph.add_nodes_from(enabled)
    graph.add_edges_from((p, n) for p, n in edges if p in enabled and n in enabled)
    seeds = {n for n in enabled if dwells[n] is None}
    for component in nx.strongly_connected_components(graph):
        if len(component) > 1 or any(graph.has_edge(n, n) for n in component):
            seeds |= component
    infinite = set(seeds)
    stack = list(seeds)
    while stack:
        for successor in graph.successors(stack.pop()):
            if successor not in infinite:
                infinite.add(successor)
                stack.append(successor)
    weight: dict[Hashable, Fraction | None] = {n: None for n in infinite}
    for n in nx.topological_sort(graph.subgraph(enabled - infinite)):
        preds = [weight[p] for p in graph.predecessors(n)]
        if dwells[n] is None:
            raise ValueError("an infinite dwell outside the infinite set")
        weight[n] = node_weight(dwells[n], preds)
    return weight, graph


def node_weight(dwell: Fraction | None, predecessor_weights: Sequence[Fraction | None]) -> Fraction | None:
    """``W(t, n) = D_max(n) + max over ep(t, n) of W(t, p)`` (0 without
    enabling predecessors); None (infinite) when ``D_max(n)`` or a
    predecessor's ``W`` is. :func:`latency_weights` computes it over a whole
    graph, the planner (:mod:`circa_verify.synthesis.graph`) incrementally.

    >>> node_weight(Fraction(2), [Fraction(3), Fraction(5)]), node_weight(Fraction(2), [])
    (Fraction(7, 1), Fraction(2, 1))
    """
    if dwell is None or any(w is None for w in predecessor_weights):
        return None
    return dwell + max(predecessor_weights, default=Fraction(0))  # type: ignore[type-var]


def weight_needed(dwell: Fraction | None, level: Fraction) -> Fraction | None:
    """:func:`node_weight` read as a threshold: ``W(t, n) >= level`` iff
    ``D_max(n) >= level`` (None: nothing more is needed; an infinite dwell
    too), else iff some enabling predecessor ``p`` has ``W(t, p) >=`` the
    value returned, ``level - D_max(n)``. The latency engine's symbolic
    weight sets (:mod:`circa_verify.latency.timed`) are built from it.

    >>> weight_needed(Fraction(5), Fraction(3)) is None, weight_needed(Fraction(2), Fraction(7))
    (True, Fraction(5, 1))
    """
    if dwell is None or dwell >= level:
        return None
    return level - dwell


def lmin_from_weights(dmin: Fraction, predecessor_weights: Sequence[Fraction | None]) -> Fraction:
    """``L_min(t, n)`` from ``W(t, p)`` of the enabling predecessors of ``n``
    (None: infinite): ``dmin(t)`` without any, else
    ``max(0, dmin(t) - max_p W(t, p))`` (the seed's depth-first search, which
    stops with 0 once the path cost reaches ``dmin``)."""
    if not predecessor_weights:
        return dmin
    if any(w is None for w in predecessor_weights):
        return Fraction(0)
    return max(Fraction(0), dmin - max(predecessor_weights))  # type: ignore[type-var]


def latency_lower_bounds(enabled: Iterable[Hashable], edges: Iterable[tuple[Hashable, Hashable]],
                         dwells: Mapping[Hashable, Fraction | None], dmin: Fraction) -> dict[Hashable, Fraction]:
    """``L_min(t, n)`` for every node ``n`` in ``enabled`` (the nodes where
    ``t`` is possibly enabled), given the enabling-predecessor edges
    ``p -> n`` (:func:`enabling_edges`)."""
    weights, graph = latency_weights(enabled, edges, dwells)
    return {n: lmin_from_weights(dmin, [weights[p] for p in graph.predecessors(n)]) for n in graph.nodes}


def is_preempted(dwell: Fraction | None, lmin: Fraction) -> bool:
    """``t`` is preempted at a node iff ``D_max < L_min`` (strict; an
    infinite dwell preempts nothing)."""
    return time_lt(dwell, lmin)


def goal_status(goals: Sequence[Literal], reachable_where: Callable[[tuple[Literal, ...]], bool]
                ) -> tuple[bool, tuple[Literal, ...]]:
    """Whether the goal is reachable, and the goal literals no reachable
    state satisfies.

    The goal region is the set of world states that satisfy every literal
    of the domain's GOALS, whatever action is pending (FAILURE satisfies
    none). ``reachable_where(literals)`` says whether some reachable world
    state satisfies all of ``literals``: the engine's reached set (the
    latency engine's finest plan graph, the zone engine's reachable
    locations) is read through it, so both answer to this one definition.
    A domain without GOALS has no goal: ``(False, ())``.

    >>> from circa_verify.language.model import Literal
    >>> moving, far = Literal("motion", frozenset({"moving"})), Literal("dock", frozenset({"far"}))
    >>> seen = [{"motion": "moving", "dock": "near"}, {"motion": "stopped", "dock": "far"}]
    >>> def where(lits):
    ...     return any(all(lit.holds(s[lit.feature]) for lit in lits) for s in seen)
    >>> goal_status((moving,), where)
    (True, ())
    >>> reachable, unmet = goal_status((moving, far), where)
    >>> reachable, unmet
    (False, ())
    """
    if not goals:
        return False, ()
    unmet = tuple(lit for lit in goals if not reachable_where((lit,)))
    return (not unmet and reachable_where(tuple(goals))), unmet
