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
drawings and tests. It computes nothing of its own: ``D_max``, the arcs,
the enabling predecessors and ``L_min`` are those of
:mod:`circa_verify.semantics.definitions`, read on explicit states
(:class:`circa_verify.semantics.regions.StateRegions`). The symbolic engine (:mod:`circa_verify.latency.engine`) builds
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
import itertools
from typing import Callable, Iterable, Iterator, Sequence

from . import definitions
from .bounds import response_bounds
from .budget import checkpoint
from .definitions import enabling_edges, is_preempted, latency_lower_bounds, node_dwell, plan_dwell_terms
from .regions import StateRegions
from ..language.model import Plan, Transition
from ..language.times import format_time
from .world import State, World

__all__ = [
    "PlanNode",
    "PlanArc",
    "Bound",
    "PlanGraph",
    "explicit_plan_graph",
    "node_arcs",
    "CubeT",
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


# -- the definitions, read on explicit states ---------------------------------

Node = tuple[State, int | None]
#: an arc of the finest graph: (transition, kind, target or None for FAILURE, why)
ArcT = tuple[str, str, "Node | None", str]


def node_arcs(world: World, node: Node, allowed: Callable[[Transition], bool],
              regions: StateRegions | None = None) -> list[ArcT]:
    """The arcs out of the finest node ``(s, g)``
    (:func:`circa_verify.semantics.definitions.node_arcs` on one state).

    ``allowed(t)`` says whether nonvolitional ``t`` is not preempted here.
    """
    state, ghost = node
    arcs = definitions.node_arcs(regions or StateRegions(world), state, world.rule_of(state), ghost,
                                 world.domain.nonvolitional, world.action_of, allowed)
    return [(arc.transition, arc.kind, None if arc.image is None else (arc.image, arc.ghost), arc.why)
            for arc in arcs]


def _bounds_for(world: World, dwells: dict[Node, Fraction | None], nodes: Iterable[Node],
                arcs: set[tuple[Node, str, str, "Node | None", str]], t: Transition) -> dict[Node, Fraction]:
    """``L_min(t, n)`` for every finest node where ``t`` is enabled."""
    enabled = {n for n in nodes if world.enabled(t, n[0])}
    edges = enabling_edges(t, ((source, name, kind, target) for source, name, kind, target, _why in arcs), enabled)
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
    regions = StateRegions(world)
    terms = plan_dwell_terms(world.domain, [rule.action for rule in plan.rules], response)
    rounds = 0
    while True:
        rounds += 1
        checkpoint(len(nodes), "explicit plan-graph nodes")
        for n in nodes:
            if n not in dwells:
                dwells[n], sources[n] = node_dwell(regions, n[0], terms, world.rule_of(n[0]), n[1])
        lmins = {t.name: _bounds_for(world, dwells, nodes, arcs, t) for t in timed}

        def allowed_at(n: Node) -> Callable[[Transition], bool]:
            def allowed(t: Transition) -> bool:
                if t.dmin == 0:
                    return True
                return not is_preempted(dwells[n], lmins[t.name][n])
            return allowed

        new = {(n, *arc) for n in nodes for arc in node_arcs(world, n, allowed_at(n), regions)}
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
        Bound(t.name, ids[n], lmin, dwells[n], is_preempted(dwells[n], lmin))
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
    allowed = dict(cube)
    names = [name for name, _ in features]
    choices = [allowed.get(name, values) for name, values in features]
    for combo in itertools.product(*choices):
        yield dict(zip(names, combo))
