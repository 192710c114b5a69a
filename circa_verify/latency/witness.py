"""The latency engine's counterexample: a path of the finest plan graph.

SEMANTICS.md sections 4 and 5. :func:`witness` takes the fixpoint's BFS
layers (:mod:`circa_verify.latency.timed`) and builds, backwards from the
first layer that holds a violation, a shortest path of concrete nodes
(omega style); its last step names the violation: an ambiguous state, a
missed preemption with the inequality that failed and the chain of enabling
predecessors its ``L_min`` comes from, an inappropriate action or a failure
outcome.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Iterator, Mapping, Sequence

from ..language.times import format_time
from ..language.model import Kind, Literal, Transition
from ..results import Reason, Trace, TraceStep
from ..semantics.definitions import arcs_of
from .loop import GHOST, Loop, Set, SingleNodeSets
from .timed import Fixpoint, timed_bounds

__all__ = ["witness", "shortest_chain", "chain_steps"]


def _false_literal(pre: Sequence[Literal], values: Mapping[str, str]) -> Literal | None:
    for lit in pre:
        if not lit.holds(values[lit.feature]):
            return lit
    return None


def witness(loop: Loop, fix: Fixpoint) -> Trace:
    """A shortest counterexample, from the BFS layers backwards."""
    chain = shortest_chain(loop, fix, loop.bad(fix.reached, fix.unpreempted))
    if chain is None:
        raise RuntimeError("no witness node (internal error)")
    first, steps = chain_steps(loop, chain)
    reason, final = _reason(loop, fix, chain[-1][0])
    if final is not None:
        steps.append(final)
    state0 = loop.world.encode(dict(first))
    return Trace(engine="latency", initial=first, steps=tuple(steps), reason=reason,
                 initial_rule=loop.world.rule_of(state0))


def shortest_chain(loop: Loop, fix: Fixpoint, region: Set
                   ) -> list[tuple[dict[str, str], tuple[str, str, str] | None]] | None:
    """A shortest path of the finest plan graph from an initial node into
    ``region`` (None when no reached node lies in it): ``chain[k]`` is
    ``(node, label of the arc from chain[k - 1] into it)``, ``chain[0]``
    an initial node."""
    sp = loop.space
    depth = next((k for k, layer in enumerate(fix.layers) if not sp.is_empty(sp.intersect(layer, region))), None)
    if depth is None:
        return None
    target = sp.pick(sp.intersect(fix.layers[depth], region))
    if target is None:
        return None
    chain: list[tuple[dict[str, str], tuple[str, str, str] | None]] = [(target, None)]
    current = target
    for j in range(depth - 1, -1, -1):
        step = _predecessor(loop, fix, current, fix.layers[j])
        if step is None:
            raise RuntimeError("no predecessor in the previous layer (internal error)")
        previous, label = step
        chain[-1] = (chain[-1][0], label)
        chain.append((previous, None))
        current = previous
    chain.reverse()
    return chain


def chain_steps(loop: Loop, chain: Sequence[tuple[Mapping[str, str], tuple[str, str, str] | None]]
                ) -> tuple[tuple[tuple[str, str], ...], list[TraceStep]]:
    """The initial world state of a :func:`shortest_chain` and its steps."""
    features = [f.name for f in loop.domain.features]
    steps: list[TraceStep] = []
    for k in range(len(chain) - 1):
        before = chain[k][0]
        after, label = chain[k + 1]
        if label is None:
            raise RuntimeError("a trace step without a label (internal error)")
        name, kind, why = label
        steps.append(_step(loop, before, after, name, kind, why))
    first = chain[0][0]
    return tuple((f, first[f]) for f in features), steps


def _timing(loop: Loop, name: str, kind: str, rule: int | None) -> tuple[Fraction | None, Fraction | None]:
    if kind in ("action", "ghost"):
        return Fraction(0), (loop.response[rule] if rule is not None else None)
    t = loop.domain.transition(name)
    return t.dmin, t.dmax


def _step(loop: Loop, before: Mapping[str, str], after: Mapping[str, str] | None, name: str, kind: str,
          why: str) -> TraceStep:
    features = [f.name for f in loop.domain.features]
    g_before = None if before[GHOST] == "none" else int(before[GHOST])
    s_before = loop.world.encode({f: before[f] for f in features})
    acting = g_before if kind == "ghost" else loop.world.rule_of(s_before)
    dmin, dmax = _timing(loop, name, kind, acting)
    if after is None:
        return TraceStep(transition=name, kind=kind, dmin=dmin, dmax=dmax, state=None, rule=None,
                         ghost=None, note=why)
    changed = tuple((f, before[f], after[f]) for f in features if before[f] != after[f])
    g_after = None if after[GHOST] == "none" else int(after[GHOST])
    s_after = loop.world.encode({f: after[f] for f in features})
    note = why
    if why == "ghost-created":
        note = f"{loop.rules[g_after].action} of rule {g_after} may already be executing: it is left pending (ghost)"
    return TraceStep(
        transition=name, kind=kind, dmin=dmin, dmax=dmax, state=tuple((f, after[f]) for f in features),
        changed=changed, ghost=None if g_after is None else loop.rules[g_after].action,
        rule=loop.world.rule_of(s_after), note=note,
    )


def _predecessor_sets(loop: Loop, fix: Fixpoint, node: Mapping[str, str], sources: Set,
                      exclude: Transition | None = None) -> Iterator[tuple[Set, tuple[str, str, str]]]:
    """The nodes of ``sources`` with an arc to ``node``, per arc label
    (transition, kind, why), over labels other than ``exclude``: the arcs of
    :meth:`Loop.arcs` read backwards."""
    sp = loop.space
    here = sp.state(node)
    nodes = SingleNodeSets(loop, fix.unpreempted, labelled=True)
    # only the nodes an arc can lead from to ``node`` (the same arcs, read on fewer nodes)
    for arc in arcs_of(nodes, sp.intersect(sources, loop.neighbourhood(here)), loop.nonvolitional, exclude):
        if arc.failure:
            continue
        found = nodes.preimage(arc, here)
        if not sp.is_empty(found):
            yield found, (arc.transition, arc.kind, arc.why)


def _predecessor(loop: Loop, fix: Fixpoint, node: Mapping[str, str], layer: Set
                 ) -> tuple[dict[str, str], tuple[str, str, str]] | None:
    """A node of ``layer`` with an arc to ``node``, and that arc's label."""
    for found, label in _predecessor_sets(loop, fix, node, layer):
        picked = loop.space.pick(found)
        if picked is not None:
            return picked, label
    return None


def _lmin_at(loop: Loop, fix: Fixpoint, t: Transition, node: Mapping[str, str]) -> tuple[Fraction, str]:
    """``L_min(t, node)`` of the finest graph, from the weight sets, and the
    chain of enabling predecessors it comes from (the seed's DFS path)."""
    sp = loop.space
    bounds = timed_bounds(loop, t, fix.reached, fix.unpreempted)
    enabled = bounds.enabled
    weight = bounds.weight

    chain: list[tuple[dict[str, str], Fraction | None, str]] = []
    current = dict(node)
    seen = {tuple(sorted(current.items()))}
    cycle = False
    total = Fraction(0)
    while len(chain) < 6 and total < t.dmin and not cycle:
        best: tuple[Fraction, dict[str, str], str] | None = None
        for found, label in _predecessor_sets(loop, fix, current, enabled, exclude=t):
            for candidate in sp.iter_states(found):
                w = weight(candidate)
                if best is None or w > best[0]:
                    best = (w, dict(candidate), label[0])
        if best is None:
            break
        previous = best[1]
        key = tuple(sorted(previous.items()))
        cycle = key in seen
        seen.add(key)
        state = loop.world.encode({f.name: previous[f.name] for f in loop.domain.features})
        ghost = None if previous[GHOST] == "none" else int(previous[GHOST])
        d, _source = loop.dwell_of(state, ghost)
        chain.append((previous, d, best[2]))
        if d is None:
            break
        total += d
        current = previous
    lmin = bounds.lmin(node)
    if not chain:
        return lmin, f"no enabling predecessor: L_min({t.name}) = dmin = {format_time(t.dmin)}"
    features = [f.name for f in loop.domain.features]
    parts = []
    for previous, d, label in chain:
        where = ", ".join(f"{f}={previous[f]}" for f in features)
        if previous[GHOST] != "none":
            where += f", ghost {loop.rules[int(previous[GHOST])].action}"
        parts.append(f"{where} (D_max {format_time(d)}, then {label})")
    text = (f"L_min({t.name}) = {format_time(lmin)}: {format_time(t.dmin)} less the dwell of its enabling "
            f"predecessors, latest first: " + "; ".join(parts))
    if cycle:
        text += " (a cycle of enabling predecessors: the path cost reaches dmin, L_min is 0)"
    return lmin, text


def _reason(loop: Loop, fix: Fixpoint, node: Mapping[str, str]) -> tuple[Reason, TraceStep | None]:
    """Why the last node of the trace is a violation (and the step to FAILURE)."""
    sp = loop.space
    features = [f.name for f in loop.domain.features]
    values = {f: node[f] for f in features}
    state = loop.world.encode(values)
    ghost = None if node[GHOST] == "none" else int(node[GHOST])
    pair = loop.world.ambiguity(state)
    if pair is not None:
        a, b = pair
        message = (f"rules {a} ({loop.rules[a].action}) and {b} ({loop.rules[b].action}) both hold in "
                   f"{loop.world.describe(state)}")
        return Reason("ambiguous", message, rules=(a, b)), None
    here = sp.state(node)
    failing = {arc.transition for arc in loop.arcs(here, fix.unpreempted)
               if arc.failure and not arc.via.volitional}
    for t in loop.nonvolitional:
        if t.name not in failing:
            continue
        d, source = loop.dwell_of(state, ghost)
        lmin, story = _lmin_at(loop, fix, t, node) if t.dmin > 0 else (Fraction(0), ("an event: L_min = 0" if t.kind is Kind.EVENT else "MIN-DELAY 0: L_min = 0"))
        if d is None:
            left_text = "D_max = inf (no rule applies)"
            label = "D_max"
        else:
            left_text = f"{source} = {format_time(d)}"
            label = source
        message = f"{left_text} is not < L_min({t.name}) = {format_time(lmin)}"
        return (Reason("missed-preemption", message, transition=t.name, left=d, right=lmin,
                       left_label=label, right_label=f"L_min({t.name})"),
                _step(loop, node, None, t.name, t.kind.value, story))
    acting = ghost if ghost is not None else loop.world.rule_of(state)
    if acting is not None:
        action = loop.domain.transition(loop.rules[acting].action)
        kind = "action" if ghost is None else "ghost"
        literal = _false_literal(action.pre, values)
        if literal is not None:
            who = f"the pending ghost of {action.name} (rule {acting})" if ghost is not None else \
                f"{action.name} (rule {acting})"
            message = (f"{who} takes effect where its precondition {literal} is false "
                       f"({literal.feature}={values[literal.feature]})")
            return (Reason("inappropriate-action", message, transition=action.name, rules=(acting,),
                           precondition=str(literal)),
                    _step(loop, node, None, action.name, kind, "inappropriate"))
        if action.leads_to_failure:
            message = f"{action.name} (rule {acting}) has the outcome failure"
            return (Reason("failure-outcome", message, transition=action.name, rules=(acting,)),
                    _step(loop, node, None, action.name, kind, "failure-outcome"))
    raise RuntimeError("the witness node is not a violation (internal error)")


