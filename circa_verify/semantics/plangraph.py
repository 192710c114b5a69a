"""The plan graph of the seed's latency-bound model, as plain data.

Seed, "Definitions" and "Algorithm"; SEMANTICS.md section 4. A
:class:`PlanGraph` is what the latency engine's verdict rests on: nodes (sets
of world states, each with its rule and pending ghost), labelled arcs, the
maximum dwell ``D_max`` of every node with its source, and for every
nonvolitional transition ``t`` with ``dmin(t) > 0`` possibly enabled at a
node, ``L_min(t, node)`` and whether ``t`` is preempted there
(``D_max < L_min``, strict). The certificate writer, the Graphviz drawing and
the TAP compiler read it; the TAP compiler needs exactly the
:attr:`PlanGraph.bounds` with ``preempted`` true: the inequalities the
verdict relied on.

:func:`explicit_plan_graph` builds the *finest* plan graph by enumerating
states (one node per reachable ``(state, ghost)``): fine for small domains,
drawings and tests. The symbolic engine (:mod:`circa_verify.latency.engine`) builds
the same kind of object with nodes that group many states.

Structure (all tuples, deterministic order):

- ``nodes``: :class:`PlanNode` with ``id`` (index into ``nodes``), ``cubes``
  (disjoint feature cubes whose union is the node's state set; a cube is a
  tuple of ``(feature, values)`` for the constrained features), ``state``
  (the single state of a finest node, else None), ``ghost`` (the pending
  ghost's rule index, None for none), ``rule`` (the rule that applies, None
  for no rule), ``dmax``/``dmax_source`` (``D_max`` and where it comes from,
  e.g. ``R(push-emergency-button)``), ``initial`` and ``ambiguous`` (two
  rules with different actions that both hold in some state of the node).
- ``arcs``: :class:`PlanArc` ``(source, target, transition, kind, why)``;
  ``target`` None is ``FAILURE``; ``kind`` is the transition's kind or
  ``ghost`` for a pending ghost landing; ``why`` is ``inappropriate``,
  ``failure-outcome``, ``ghost-created`` (the arc into ``(S', i)`` that
  leaves rule ``i``'s action pending) or empty.
- ``bounds``: :class:`Bound` ``(transition, node, lmin, dmax, preempted)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Callable, Hashable, Iterable, Iterator, Mapping, Sequence

import networkx as nx

from .bounds import response_bounds
from ..model import Plan, Transition
from ..language.times import format_time, time_lt
from .world import State, World

__all__ = [
    "PlanNode",
    "PlanArc",
    "Bound",
    "PlanGraph",
    "explicit_plan_graph",
    "dwell",
    "node_arcs",
    "CubeT",
    "latency_lower_bounds",
    "latency_weights",
    "iter_states_of",
]

#: A feature cube: ``((feature, (value, ...)), ...)`` for the constrained features.
CubeT = tuple[tuple[str, tuple[str, ...]], ...]


@dataclass(frozen=True)
class PlanNode:
    """A plan-graph node: a set of states with one rule and one pending ghost."""

    id: int
    cubes: tuple[CubeT, ...]
    ghost: int | None
    rule: int | None
    dmax: Fraction | None
    dmax_source: str
    initial: bool = False
    ambiguous: tuple[int, int] | None = None
    state: tuple[tuple[str, str], ...] | None = None


@dataclass(frozen=True)
class PlanArc:
    """An arc ``source -> target`` labelled by a transition (target None: FAILURE)."""

    source: int
    target: int | None
    transition: str
    kind: str
    why: str = ""


@dataclass(frozen=True)
class Bound:
    """``L_min(transition, node)`` and the preemption test ``D_max < L_min``."""

    transition: str
    node: int
    lmin: Fraction
    dmax: Fraction | None
    preempted: bool

    def inequality(self, dmax_source: str = "D_max") -> str:
        """The test as text, e.g. ``R(push) = 4 s < L_min(fail) = 30 s``."""
        relation = "<" if self.preempted else "is not <"
        return (f"{dmax_source} = {format_time(self.dmax)} {relation} "
                f"L_min({self.transition}) = {format_time(self.lmin)}")


@dataclass(frozen=True)
class PlanGraph:
    """A plan graph closed under SEMANTICS.md section 4 (see the module text)."""

    features: tuple[tuple[str, tuple[str, ...]], ...]
    response: tuple[Fraction, ...]
    nodes: tuple[PlanNode, ...]
    arcs: tuple[PlanArc, ...]
    bounds: tuple[Bound, ...]
    finest: bool = True
    stats: dict = field(default_factory=dict, compare=False, hash=False)
    #: the action of each rule, by rule index (names a pending ghost)
    rule_actions: tuple[str, ...] = ()

    @property
    def verified(self) -> bool:
        """No arc to FAILURE and no ambiguous node."""
        return all(a.target is not None for a in self.arcs) and all(n.ambiguous is None for n in self.nodes)

    def arcs_from(self, node: int) -> tuple[PlanArc, ...]:
        return tuple(a for a in self.arcs if a.source == node)

    def arcs_to(self, node: int | None) -> tuple[PlanArc, ...]:
        return tuple(a for a in self.arcs if a.target == node)

    def bound(self, transition: str, node: int) -> Bound | None:
        for b in self.bounds:
            if b.transition == transition and b.node == node:
                return b
        return None

    def find(self, state: Sequence[tuple[str, str]] | dict, ghost: int | None) -> PlanNode | None:
        """The node holding ``state`` with pending ghost ``ghost``, or None."""
        values = dict(state)
        for node in self.nodes:
            if node.ghost != ghost:
                continue
            for cube in node.cubes:
                if all(values[f] in vs for f, vs in cube):
                    return node
        return None


# -- the definitions, on explicit states ------------------------------------

def dwell(world: World, response: Sequence[Fraction], state: State, ghost: int | None) -> tuple[Fraction | None, str]:
    """``D_max`` of the finest node ``(state, ghost)`` and its source.

    SEMANTICS.md section 4: the least of ``R`` of the rule that applies,
    ``dmax`` of every enabled reliable temporal and ``R`` of the pending
    ghost; ``inf`` when there is none of them.
    """
    candidates: list[tuple[Fraction, str]] = []
    rule = world.rule_of(state)
    if rule is not None:
        candidates.append((response[rule], f"R({world.rules[rule].action})"))
    for reliable in world.enabled_reliable(state):
        if reliable.max_delay is None:
            raise ValueError(f"reliable temporal {reliable.name} has no MAX-DELAY")
        candidates.append((reliable.max_delay, f"dmax({reliable.name})"))
    if ghost is not None:
        candidates.append((response[ghost], f"R({world.rules[ghost].action}) of the pending ghost"))
    if not candidates:
        return None, "D_max (no rule applies)"
    best = min(value for value, _ in candidates)
    return best, next(source for value, source in candidates if value == best)


Node = tuple[State, int | None]
#: an arc of the finest graph: (transition, kind, target or None for FAILURE, why)
ArcT = tuple[str, str, "Node | None", str]


def node_arcs(world: World, node: Node, allowed: Callable[[Transition], bool]) -> list[ArcT]:
    """The arcs out of the finest node ``(s, g)`` (SEMANTICS.md sections 3-4).

    ``allowed(t)`` says whether nonvolitional ``t`` is not preempted here.
    """
    state, ghost = node
    rule = world.rule_of(state)
    out: list[ArcT] = []
    for t in world.domain.nonvolitional:
        if not world.enabled(t, state) or not allowed(t):
            continue
        for succ in world.outcomes(t, state):
            if succ is None:
                out.append((t.name, t.kind.value, None, "failure-outcome"))
            elif ghost is not None:
                out.append((t.name, t.kind.value, (succ, ghost), ""))
            else:
                out.append((t.name, t.kind.value, (succ, None), ""))
                if rule is not None and world.rule_of(succ) != rule:
                    out.append((t.name, t.kind.value, (succ, rule), "ghost-created"))
    acting = rule if ghost is None else ghost
    if acting is not None:
        action = world.action_of(acting)
        kind = "action" if ghost is None else "ghost"
        if not world.enabled(action, state):
            out.append((action.name, kind, None, "inappropriate"))
        else:
            for succ in world.outcomes(action, state):
                out.append((action.name, kind, None if succ is None else (succ, None),
                            "failure-outcome" if succ is None else ""))
    return out


def latency_weights(enabled: Iterable[Hashable], edges: Iterable[tuple[Hashable, Hashable]],
                    dwells: Mapping[Hashable, Fraction | None]) -> tuple[dict[Hashable, Fraction | None], nx.DiGraph]:
    """``W(t, n) = D_max(n) + max over ep(t, n) of W(t, p)`` for every node of
    ``enabled`` (None: infinite, when a cycle of enabling predecessors or an
    infinite dwell reaches ``n``), and the enabling-predecessor graph."""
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
        here = dwells[n]
        if here is None:
            raise ValueError("an infinite dwell outside the infinite set")
        weight[n] = here + (max(preds) if preds else Fraction(0))  # type: ignore[type-var]
    return weight, graph


def latency_lower_bounds(enabled: Iterable[Hashable], edges: Iterable[tuple[Hashable, Hashable]],
                         dwells: Mapping[Hashable, Fraction | None], dmin: Fraction) -> dict[Hashable, Fraction]:
    """``L_min(t, n)`` for every node ``n`` in ``enabled`` (the nodes where
    ``t`` is possibly enabled), given the enabling-predecessor edges
    ``p -> n`` (arcs labelled other than ``t`` between such nodes).

    ``W(n) = D_max(n) + max over ep(t, n) of W(p)`` (infinite when a cycle of
    enabling predecessors, or an infinite dwell, reaches ``n``); then
    ``L_min(t, n) = dmin(t)`` without enabling predecessors, else
    ``max(0, dmin(t) - max_p W(p))``: the seed's depth-first search with its
    path-cost termination, computed once per node.
    """
    enabled = set(enabled)
    weight, graph = latency_weights(enabled, edges, dwells)
    lmin: dict[Hashable, Fraction] = {}
    for n in enabled:
        preds = [weight[p] for p in graph.predecessors(n)]
        if not preds:
            lmin[n] = dmin
        elif any(w is None for w in preds):
            lmin[n] = Fraction(0)
        else:
            lmin[n] = max(Fraction(0), dmin - max(preds))  # type: ignore[type-var]
    return lmin


def _bounds_for(world: World, dwells: dict[Node, Fraction | None], nodes: Iterable[Node],
                arcs: set[tuple[Node, str, str, "Node | None", str]], t: Transition) -> dict[Node, Fraction]:
    """``L_min(t, n)`` for every finest node where ``t`` is enabled."""
    enabled = {n for n in nodes if world.enabled(t, n[0])}
    edges = [(source, target) for source, name, kind, target, _why in arcs
             if target is not None and not (name == t.name and kind == t.kind.value)]
    return latency_lower_bounds(enabled, edges, dwells, t.dmin)


def _cube_of(world: World, state: State) -> CubeT:
    return tuple((name, (world.features[k].values[state[k]],)) for k, name in enumerate(world.names))


def explicit_plan_graph(plan: Plan) -> PlanGraph:
    """The finest plan graph of ``plan`` by enumerating states (small domains).

    The least fixpoint of SEMANTICS.md section 4: start from the initial
    nodes ``(s, none)`` with no arcs; compute ``L_min`` on the arcs so far;
    add the arcs of every transition not preempted; repeat until nothing is
    added.

    >>> # see tests/test_latency_plangraph.py for worked examples
    """
    if plan.rules is None:
        raise ValueError("the plan has no controller")
    world = World(plan.domain, plan.rules)
    response = response_bounds(plan)
    initial = [(s, None) for s in world.initial_states()]
    nodes: set[Node] = set(initial)
    arcs: set[tuple[Node, str, str, Node | None, str]] = set()
    dwells: dict[Node, Fraction | None] = {}
    sources: dict[Node, str] = {}
    timed = [t for t in world.domain.nonvolitional if t.dmin > 0]
    rounds = 0
    while True:
        rounds += 1
        for n in nodes:
            if n not in dwells:
                dwells[n], sources[n] = dwell(world, response, n[0], n[1])
        lmins = {t.name: _bounds_for(world, dwells, nodes, arcs, t) for t in timed}

        def allowed_at(n: Node) -> Callable[[Transition], bool]:
            def allowed(t: Transition) -> bool:
                if t.dmin == 0:
                    return True
                return not time_lt(dwells[n], lmins[t.name][n])
            return allowed

        new = {(n, *arc) for n in nodes for arc in node_arcs(world, n, allowed_at(n))}
        if new <= arcs:
            break
        arcs |= new
        nodes |= {arc[3] for arc in new if arc[3] is not None}
    order = sorted(nodes, key=lambda n: (n[0], -1 if n[1] is None else n[1]))
    ids = {n: k for k, n in enumerate(order)}
    initial_set = set(initial)
    plan_nodes = tuple(
        PlanNode(
            id=ids[n], cubes=(_cube_of(world, n[0]),), ghost=n[1], rule=world.rule_of(n[0]),
            dmax=dwells[n], dmax_source=sources[n], initial=n in initial_set,
            ambiguous=world.ambiguity(n[0]), state=tuple(world.decode(n[0]).items()),
        )
        for n in order
    )
    plan_arcs = tuple(sorted(
        (PlanArc(ids[s], None if d is None else ids[d], name, kind, why) for s, name, kind, d, why in arcs),
        key=lambda a: (a.source, -1 if a.target is None else a.target, a.transition, a.kind, a.why),
    ))
    bounds = tuple(
        Bound(t.name, ids[n], lmin, dwells[n], time_lt(dwells[n], lmin))
        for t in timed for n, lmin in sorted(lmins[t.name].items(), key=lambda item: ids[item[0]])
    )
    bounds = tuple(sorted(bounds, key=lambda b: (b.node, b.transition)))
    return PlanGraph(
        features=tuple((f.name, tuple(f.values)) for f in plan.domain.features),
        response=response, nodes=plan_nodes, arcs=plan_arcs, bounds=bounds, finest=True,
        stats={"rounds": rounds, "nodes": len(plan_nodes), "arcs": len(plan_arcs)},
        rule_actions=tuple(rule.action for rule in plan.rules),
    )


def iter_states_of(cube: CubeT, features: Sequence[tuple[str, tuple[str, ...]]]) -> Iterator[dict[str, str]]:
    """Every total state of a cube (features it omits range over their domain)."""
    import itertools

    allowed = dict(cube)
    names = [name for name, _ in features]
    choices = [allowed.get(name, values) for name, values in features]
    for combo in itertools.product(*choices):
        yield dict(zip(names, combo))
