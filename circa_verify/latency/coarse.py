"""The coarse pass of the latency engine and its counterexample-guided splits.

SEMANTICS.md sections 4 and 5. Nodes are the rule regions paired with a
pending ghost (one node per rule, plus "no rule"), cut down to the states
reachable when no transition is ever preempted (a superset of every plan
graph's states, closed under every arc), read with the seed's possibly /
necessarily enabled definitions
(:mod:`circa_verify.semantics.definitions`, on
:class:`circa_verify.latency.loop.SymbolicRegions`). A coarse graph that
verifies proves the finest one (refining never loses precision), and its
nodes are the certificate. When it reaches FAILURE (or an ambiguous node),
the last node on a shortest such path that is not yet a single state is
split by one feature's values (the features the failing transition, the
action or a reliable dwell read first), and the graph is rebuilt; within a
fixed budget of splits.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from ..language.model import Kind
from ..semantics.budget import checkpoint
from ..semantics.definitions import (enabling_edges, is_preempted, latency_lower_bounds, node_arcs, node_dwell,
                                     possibly_enabled)
from ..semantics.plangraph import Bound, PlanArc, PlanGraph, PlanNode
from .loop import GHOST, Loop, Set

__all__ = ["coarse_pass", "node_cubes", "MAX_SPLITS", "MAX_BLOCKS", "SPLIT_FROM"]

#: refinement budget of the coarse pass (counts only, so that the evidence,
#: and the certificate, are the same on every run): at most MAX_SPLITS
#: splits and MAX_BLOCKS nodes, and none when the first coarse graph already
#: has more than SPLIT_FROM nodes; then the finest symbolic partition takes over
MAX_SPLITS = 8
MAX_BLOCKS = 64
SPLIT_FROM = 48

Block = tuple[int | None, int | None, Set]  # (rule, ghost, states)
Succ = tuple[str, str, str, Set | None]  # (transition, kind, why, image or None for FAILURE)


def _block_dwell(loop: Loop, block: Block) -> tuple[Fraction | None, str]:
    """``D_max`` of a block, with the seed's *necessarily enabled* reliables."""
    rule, ghost, part = block
    return node_dwell(loop.regions, part, loop.dwell_terms, rule, ghost)


def _block_successors(loop: Loop, block: Block) -> list[Succ]:
    """Every arc out of a block if nothing were preempted, with its image."""
    rule, ghost, part = block
    return [(arc.transition, arc.kind, arc.why, arc.image)
            for arc in node_arcs(loop.regions, part, rule, ghost, loop.nonvolitional, loop.world.action_of,
                                 lambda t: True)]


@dataclass
class _BlockGraph:
    nodes: set[int]
    arcs: set[tuple[int, str, str, int | None, str]]
    lmins: dict[str, dict[int, Fraction]]
    initial: set[int]
    ambiguous: set[int]

    @property
    def failing(self) -> bool:
        return bool(self.ambiguous) or any(a[3] is None for a in self.arcs)


def _block_lfp(loop: Loop, blocks: list[Block], succs: list[list[Succ]],
               dwells: list[Fraction | None]) -> _BlockGraph:
    """The least plan graph over the blocks (SEMANTICS.md section 4)."""
    sp = loop.space
    groups: dict[tuple[int | None, int | None], list[int]] = {}
    for k, (r, g, _) in enumerate(blocks):
        groups.setdefault((r, g), []).append(k)
    regions = {r: (loop.norule if r is None else loop.region[r]) for r, _ in groups}
    ghosts = sorted({g for _, g in groups}, key=lambda g: -1 if g is None else g)
    by_ghost: dict[int | None, list[tuple[int | None, list[int]]]] = {g: [] for g in ghosts}
    for (r, g), members in groups.items():
        by_ghost[g].append((r, members))

    def meets(target: Set) -> list[int]:
        """The blocks ``target`` meets, looked up by ghost, then rule."""
        found = []
        for g in ghosts:
            piece = sp.intersect(target, loop.none if g is None else loop.ghost_is[g])
            if sp.is_empty(piece):
                continue
            for r, members in by_ghost[g]:
                if sp.is_empty(sp.intersect(piece, regions[r])):
                    continue
                if len(members) == 1:
                    found.append(members[0])
                else:
                    found.extend(k for k in members if not sp.is_empty(sp.intersect(blocks[k][2], piece)))
        return sorted(found)

    candidates: list[list[tuple[str, str, int | None, str]]] = []
    for k in range(len(blocks)):
        arcs: set[tuple[str, str, int | None, str]] = set()
        for name, kind, why, image in succs[k]:
            if image is None:
                arcs.add((name, kind, None, why))
            else:
                arcs.update((name, kind, j, why) for j in meets(image))
        candidates.append(sorted(arcs, key=lambda a: (a[0], a[1], -1 if a[2] is None else a[2], a[3])))
    timed = {t.name: t for t in loop.timed}
    possibly = {(t.name, k): possibly_enabled(loop.regions, blocks[k][2], t)
                for t in loop.timed for k in range(len(blocks))}
    initial = set(meets(loop.init))
    nodes = set(initial)
    arcs_in: set[tuple[int, str, str, int | None, str]] = set()
    while True:
        lmins: dict[str, dict[int, Fraction]] = {}
        for t in loop.timed:
            enabled = {k for k in nodes if possibly[(t.name, k)]}
            edges = enabling_edges(t, ((a, name, kind, d) for a, name, kind, d, _ in arcs_in), enabled)
            lmins[t.name] = latency_lower_bounds(enabled, edges, {k: dwells[k] for k in enabled}, t.dmin)
        new = set()
        for k in nodes:
            for name, kind, d, why in candidates[k]:
                t = timed.get(name)
                if t is not None and kind == t.kind.value and is_preempted(dwells[k], lmins[name][k]):
                    continue
                new.add((k, name, kind, d, why))
        if new <= arcs_in:
            break
        arcs_in |= new
        nodes |= {a[3] for a in new if a[3] is not None}
    ambiguous = {k for k in nodes if not sp.is_empty(sp.intersect(blocks[k][2], loop.ambiguous))}
    return _BlockGraph(nodes, arcs_in, lmins, initial, ambiguous)


def _split(loop: Loop, blocks: list[Block], graph: _BlockGraph) -> tuple[int, list[Block]] | None:
    """Where the coarse counterexample points: the last node on a shortest
    path to FAILURE (or to an ambiguous node) that is not yet a single state,
    split by one feature's values, preferring the features the failing
    transition, the action or a reliable dwell read."""
    sp = loop.space
    bad = graph.ambiguous | {a[0] for a in graph.arcs if a[3] is None}
    parent: dict[int, int | None] = {k: None for k in sorted(graph.initial)}
    frontier = sorted(graph.initial)
    found = next((k for k in frontier if k in bad), None)
    while found is None and frontier:
        following = []
        for k in frontier:
            for a in sorted(graph.arcs, key=repr):
                if a[0] == k and a[3] is not None and a[3] not in parent:
                    parent[a[3]] = k
                    following.append(a[3])
        frontier = following
        found = next((k for k in frontier if k in bad), None)
    if found is None:
        return None
    path = [found]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])  # type: ignore[arg-type]
    features = [f.name for f in loop.domain.features]
    reading: list[str] = []
    for a in graph.arcs:
        if a[0] == found and a[3] is None:
            reading += [lit.feature for lit in loop.domain.transition(a[1]).pre]
    for rel in loop.domain.by_kind(Kind.RELIABLE):
        reading += [lit.feature for lit in rel.pre]
    order = list(dict.fromkeys(reading + features))
    for k in path:
        r, g, part = blocks[k]
        for feature in order if k == found else features:
            pieces = sp.split(part, feature)
            if len(pieces) > 1:
                return k, [(r, g, pieces[v]) for v in sorted(pieces)]
    return None


def coarse_pass(loop: Loop) -> tuple[bool, PlanGraph | None, dict[str, int]]:
    """The plan graph with one node per rule region and pending ghost, split
    where its counterexamples point, within the refinement budget."""
    sp = loop.space
    n = len(loop.rules)
    # Blocks cover the untimed reachable set (every arc present): it holds
    # every node of the finest graph and is closed under every arc, so the
    # coarse graph's nodes cover every image.
    everything = {t.name: loop.pre[t.name] for t in loop.timed}
    _, untimed = loop.reachable(everything, "untimed reachability layers (latency engine, coarse pass)")
    blocks: list[Block] = []
    regions = [(i, loop.region[i]) for i in range(n)] + [(None, loop.norule)]
    for r, region in regions:
        for g in [None] + list(range(n)):
            part = sp.intersect(sp.intersect(region, untimed), loop.none if g is None else loop.ghost_is[g])
            if not sp.is_empty(part):
                blocks.append((r, g, part))
    succs = [_block_successors(loop, b) for b in blocks]
    dwell_info = [_block_dwell(loop, b) for b in blocks]
    stats = {"coarse_nodes": len(blocks), "coarse_splits": 0}
    splits = 0
    while True:
        checkpoint(splits, "coarse splits (latency engine)")
        graph = _block_lfp(loop, blocks, succs, [d for d, _ in dwell_info])
        stats.update(coarse_nodes=len(graph.nodes), coarse_arcs=len(graph.arcs), coarse_splits=splits)
        if not graph.failing:
            break
        if splits >= MAX_SPLITS or len(blocks) >= MAX_BLOCKS or (splits == 0 and len(blocks) > SPLIT_FROM):
            return False, None, stats
        where = _split(loop, blocks, graph)
        if where is None:
            return False, None, stats
        k, pieces = where
        blocks[k:k + 1] = pieces
        succs[k:k + 1] = [_block_successors(loop, b) for b in pieces]
        dwell_info[k:k + 1] = [_block_dwell(loop, b) for b in pieces]
        splits += 1
    order = sorted(graph.nodes)
    ids = {k: j for j, k in enumerate(order)}
    features = tuple((f.name, tuple(f.values)) for f in loop.domain.features)
    plan_nodes = tuple(
        PlanNode(id=ids[k], cubes=node_cubes(loop, blocks[k][2]), ghost=blocks[k][1], rule=blocks[k][0],
                 dmax=dwell_info[k][0], dmax_source=dwell_info[k][1], initial=k in graph.initial)
        for k in order
    )
    plan_arcs = tuple(sorted(
        (PlanArc(ids[a], ids[d], name, kind, why) for a, name, kind, d, why in graph.arcs if d is not None),
        key=lambda a: (a.source, a.target, a.transition, a.kind, a.why)))
    bounds = tuple(sorted(
        (Bound(name, ids[k], value, dwell_info[k][0], is_preempted(dwell_info[k][0], value))
         for name, table in graph.lmins.items() for k, value in table.items()),
        key=lambda b: (b.node, b.transition)))
    result = PlanGraph(features=features, response=loop.response, nodes=plan_nodes, arcs=plan_arcs,
                       bounds=bounds, finest=False, stats=dict(stats),
                       rule_actions=tuple(rule.action for rule in loop.rules))
    return True, result, stats


def node_cubes(loop: Loop, nodes: Set) -> tuple[tuple[tuple[str, tuple[str, ...]], ...], ...]:
    """The world part of a node set as sorted, disjoint feature cubes."""
    sp = loop.space
    world = sp.image(nodes, {GHOST: "none"})
    order = {f.name: f.values for f in loop.domain.features}
    result = []
    for cube in sp.cubes(world):
        result.append(tuple(
            (name, tuple(v for v in order[name] if v in cube[name]))
            for name in order if name in cube and set(cube[name]) != set(order[name])))
    return tuple(sorted(result))


