"""An obviously-correct, slow reading of SEMANTICS.md section 4.

States are enumerated; nodes are ``(state, ghost)``; ``L_min`` is the seed's
depth-first search over enabling predecessors with its path-cost
termination ("Algorithm"), written out literally. Nothing here is shared
with the engine except :class:`circa_verify.semantics.world.World` (the explicit
world) and :func:`circa_verify.semantics.bounds.response_bounds` (the one ``R``).
Use on tiny domains only.
"""

from __future__ import annotations

from fractions import Fraction
from functools import lru_cache

from circa_verify.semantics.bounds import response_bounds
from circa_verify.language.model import Kind, Plan
from circa_verify.semantics.world import World

INF = None


def reference_verdict(plan: Plan) -> tuple[bool, str]:
    """``(verified, why)`` for ``plan`` by the letter of section 4."""
    world = World(plan.domain, plan.rules)
    R = response_bounds(plan)
    nonvolitional = plan.domain.nonvolitional

    def D_max(node):
        state, ghost = node
        values = []
        rule = world.rule_of(state)
        if rule is not None:
            values.append(R[rule])
        for t in nonvolitional:
            if t.kind is Kind.RELIABLE and world.enabled(t, state):
                values.append(t.max_delay)
        if ghost is not None:
            values.append(R[ghost])
        return min(values) if values else INF

    def candidate_arcs(node):
        """(label, is_nonvolitional_t_name_or_None, target) for every arc out
        of ``node`` if nothing were preempted; target None is FAILURE."""
        state, ghost = node
        rule = world.rule_of(state)
        arcs = []
        for t in nonvolitional:
            if not world.enabled(t, state):
                continue
            for succ in world.outcomes(t, state):
                if succ is None:
                    arcs.append((t.name, t.name, None))
                elif ghost is not None:
                    arcs.append((t.name, t.name, (succ, ghost)))
                else:
                    arcs.append((t.name, t.name, (succ, None)))
                    if rule is not None and world.rule_of(succ) != rule:
                        arcs.append((t.name, t.name, (succ, rule)))
        if ghost is None and rule is not None:
            action = world.action_of(rule)
            if not world.enabled(action, state):
                arcs.append(("action " + action.name, None, None))
            else:
                for succ in world.outcomes(action, state):
                    arcs.append(("action " + action.name, None, None if succ is None else (succ, None)))
        if ghost is not None:
            action = world.action_of(ghost)
            if not world.enabled(action, state):
                arcs.append(("ghost " + action.name, None, None))
            else:
                for succ in world.outcomes(action, state):
                    arcs.append(("ghost " + action.name, None, None if succ is None else (succ, None)))
        return arcs

    def preempted_in(arcs):
        """A predicate preempted(t, node) for the graph with these arcs."""
        arcs = frozenset(arcs)

        def ep(t, node):
            return {src for (src, label, nv, dst) in arcs
                    if dst == node and nv != t.name and world.enabled(t, src[0])}

        on_path = set()

        @lru_cache(maxsize=None)
        def search(tname, node, cost):
            """min over backward paths from ``node`` of dmin(t) - cost - (path
            cost), stopping with 0 once the path cost reaches dmin(t). A
            cycle of cost 0 (times of 0 s) never reaches it: the search
            meets the same (node, cost) again and, like any cycle, counts
            as reaching dmin(t) (0: the weight of a cycle is infinite,
            circa_verify.semantics.definitions.latency_weights)."""
            t = plan.domain.transition(tname)
            if cost is INF or cost >= t.dmin or (tname, node, cost) in on_path:
                return Fraction(0)
            preds = ep(t, node)
            if not preds:
                return t.dmin - cost
            results = []
            on_path.add((tname, node, cost))
            for p in sorted(preds, key=repr):
                d = D_max(p)
                results.append(search(tname, p, INF if d is INF else cost + d))
            on_path.discard((tname, node, cost))
            return min(results)

        def L_min(t, node):
            return max(Fraction(0), search(t.name, node, Fraction(0)))

        def preempted(t, node):
            d = D_max(node)
            return d is not INF and d < L_min(t, node)

        return preempted

    nodes = {(s, None) for s in world.initial_states()}
    arcs: set = set()
    while True:
        preempted = preempted_in(arcs)
        new = set()
        for node in nodes:
            for label, nv, dst in candidate_arcs(node):
                if nv is not None and preempted(plan.domain.transition(nv), node):
                    continue
                new.add((node, label, nv, dst))
        if new <= arcs:
            break
        arcs |= new
        nodes |= {dst for (_, _, _, dst) in new if dst is not None}
    for node in sorted(nodes, key=repr):
        pair = world.ambiguity(node[0])
        if pair is not None:
            return False, f"ambiguous rules {pair} at {world.describe(node[0])}"
    for (src, label, nv, dst) in sorted(arcs, key=repr):
        if dst is None:
            return False, f"{label} from {world.describe(src[0])} (ghost {src[1]}) reaches FAILURE"
    return True, f"{len(nodes)} nodes, {len(arcs)} arcs"
