"""The latency engine's evidence: the finest plan graph, grouped.

SEMANTICS.md sections 4 and 5. When the finest symbolic partition decided
(:mod:`circa_verify.latency.timed`), :func:`finest_evidence` writes its plan
graph with nodes grouped by everything a certificate's local conditions read
(rule, ghost, enabled timed and reliable transitions, ``D_max`` and
``L_min`` of every enabled timed transition); :func:`arc_count` counts the
finest graph's arcs for the statistics.
"""

from __future__ import annotations

from fractions import Fraction

from ..language.model import Kind, Transition
from ..semantics.definitions import arcs_of, is_preempted, node_arcs
from ..semantics.plangraph import Bound, PlanArc, PlanGraph, PlanNode
from .coarse import node_cubes
from .loop import GHOST, Loop, Set, SingleNodeSets
from .timed import Fixpoint, timed_bounds

__all__ = ["finest_evidence", "arc_count"]


def finest_evidence(loop: Loop, fix: Fixpoint) -> PlanGraph:
    """The finest plan graph with nodes grouped by everything its local
    conditions read: rule, ghost, enabled timed and reliable transitions,
    ``D_max`` and ``L_min`` of every enabled timed transition."""
    sp = loop.space
    blocks: list[tuple[tuple, Set]] = []
    for r in list(range(len(loop.rules))) + [None]:
        region = loop.norule if r is None else loop.region[r]
        for g in [None] + list(range(len(loop.rules))):
            part = sp.intersect(sp.intersect(fix.reached, region), loop.none if g is None else loop.ghost_is[g])
            if not sp.is_empty(part):
                blocks.append(((("rule", r), ("ghost", g)), part))

    def split(pieces: list[tuple[Fraction | str, Set]]) -> None:
        nonlocal blocks
        out = []
        for key, part in blocks:
            for label, piece in pieces:
                inter = sp.intersect(part, piece)
                if not sp.is_empty(inter):
                    out.append((key + ((label,),), inter))
        blocks = out

    split([(d, part) for d, part in loop.dwell_classes] + [("inf", loop.infinite)])
    for rel in loop.domain.by_kind(Kind.RELIABLE):
        split([("on", loop.pre[rel.name]), ("off", sp.complement(loop.pre[rel.name]))])
    lmin_classes: dict[str, list[tuple[Fraction, Set]]] = {}
    for t in loop.timed:
        bounds = timed_bounds(loop, t, fix.reached, fix.unpreempted)
        table = bounds.lmin_classes()
        enabled = bounds.enabled
        lmin_classes[t.name] = table
        split([(value, piece) for value, piece in table] + [("off", sp.complement(enabled))])
    blocks.sort(key=lambda item: repr(item[0]))
    # node facts
    nodes = []
    for k, (key, part) in enumerate(blocks):
        sample = sp.pick(part)
        if sample is None:
            raise RuntimeError("an empty evidence node (internal error)")
        ghost = None if sample[GHOST] == "none" else int(sample[GHOST])
        state = loop.world.encode({f.name: sample[f.name] for f in loop.domain.features})
        d, source = loop.dwell_of(state, ghost)
        initial = not sp.is_empty(sp.intersect(part, loop.init))
        nodes.append(PlanNode(id=k, cubes=node_cubes(loop, part), ghost=ghost, rule=loop.world.rule_of(state),
                              dmax=d, dmax_source=source, initial=initial))
    arcs: set[tuple[int, int, str, str, str]] = set()

    def targets(image: Set) -> list[int]:
        return [j for j, (_, part) in enumerate(blocks) if not sp.is_empty(sp.intersect(part, image))]

    bounds = []
    for k, (key, part) in enumerate(blocks):
        def allowed(t: Transition, part: Set = part) -> bool:
            """Not preempted on the block (uniform: blocks are split by D_max and L_min)."""
            if t.dmin == 0:
                return True
            enabled = sp.intersect(part, loop.pre[t.name])
            kept = sp.intersect(enabled, fix.unpreempted[t.name])
            if not sp.is_empty(kept) and not sp.equal(kept, enabled):
                raise RuntimeError("preemption is not uniform on an evidence node (internal error)")
            return not sp.is_empty(kept)

        for arc in node_arcs(loop.regions, part, nodes[k].rule, nodes[k].ghost, loop.nonvolitional,
                             loop.world.action_of, allowed):
            if arc.image is not None:
                arcs.update((k, j, arc.transition, arc.kind, arc.why) for j in targets(arc.image))
        for t in loop.timed:
            for value, piece in lmin_classes[t.name]:
                if not sp.is_empty(sp.intersect(part, piece)):
                    bounds.append(Bound(t.name, k, value, nodes[k].dmax, is_preempted(nodes[k].dmax, value)))
                    break
    plan_arcs = tuple(sorted((PlanArc(s, d, name, kind, why) for s, d, name, kind, why in arcs),
                             key=lambda a: (a.source, a.target, a.transition, a.kind, a.why)))
    return PlanGraph(
        features=tuple((f.name, tuple(f.values)) for f in loop.domain.features),
        response=loop.response, nodes=tuple(nodes), arcs=plan_arcs,
        bounds=tuple(sorted(bounds, key=lambda b: (b.node, b.transition))), finest=True,
        rule_actions=tuple(rule.action for rule in loop.rules),
    )


def arc_count(loop: Loop, fix: Fixpoint) -> int:
    """Arcs of the finest graph: one per source node, label and outcome (a
    ``ghost-created`` arc: from each source node whose image leaves its rule)."""
    sp = loop.space
    nodes = SingleNodeSets(loop, fix.unpreempted, labelled=False)
    return sum(sp.count(nodes.preimage(arc, arc.image) if arc.why == "ghost-created" else arc.source)
               for arc in arcs_of(nodes, fix.reached, loop.nonvolitional))
