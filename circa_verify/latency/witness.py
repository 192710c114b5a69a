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

from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Iterator, Mapping, Sequence

from ..language.times import format_time
from ..language.model import Kind, Literal, Transition
from ..results import Reason, Trace, TraceStep
from ..semantics.definitions import arcs_of
from .loop import GHOST, Loop, Set, SingleNodeSets
from .timed import Fixpoint, timed_bounds

__all__ = ["witness", "shortest_chain", "chain_steps", "charged_chain", "ChargedChain"]


def _false_literal(pre: Sequence[Literal], values: Mapping[str, str]) -> Literal | None:
    for lit in pre:
        if not lit.holds(values[lit.feature]):
            return lit
    return None


def witness(loop: Loop, fix: Fixpoint) -> Trace:
    """The counterexample, from the BFS layers backwards: a shortest path
    to a violation; for a missed preemption of a timed ``t``, the path
    that runs along the chain of enabling predecessors its ``L_min``
    charges (:func:`charged_chain`): a shortest path to the earliest link
    (where ``t`` became enabled), then each link in turn, each step out of
    a link carrying its ``D_max`` as ``dwell``, then the failure."""
    chain = shortest_chain(loop, fix, loop.bad(fix.reached, fix.unpreempted))
    if chain is None:
        raise RuntimeError("no witness node (internal error)")
    target = chain[-1][0]
    reason, final, charged = _reason(loop, fix, target)
    if charged is not None and charged.links:
        earliest = charged.links[-1][0]
        prefix = shortest_chain(loop, fix, loop.space.state(earliest))
        if prefix is None:
            raise RuntimeError("the chain's earliest node is not reached (internal error)")
        first, steps = chain_steps(loop, prefix)
        steps.extend(_link_steps(loop, charged, target))
        since = len(steps) - len(charged.links)
        total = sum((d for d in charged.dwells + [reason.left] if d is not None), Fraction(0))
        infinite = any(d is None for d in charged.dwells + [reason.left])
        where = "from the initial state" if since == 0 else f"since step {since}"
        enough = "inf" if infinite else format_time(total)
        final = replace(final, note=f"{charged.threat.name} has been enabled {where}: the dwells since add up to "
                                    f"{enough}, not less than its MIN-DELAY {format_time(charged.threat.dmin)}")
    else:
        first, steps = chain_steps(loop, chain)
        if charged is not None and final is not None:
            final = replace(final, note=f"no enabling predecessor of {charged.threat.name} leads here: L_min is its "
                                        f"MIN-DELAY {format_time(charged.threat.dmin)}")
    if final is not None:
        steps.append(final)
    state0 = loop.world.encode(dict(first))
    return Trace(engine="latency", initial=first, steps=tuple(steps), reason=reason,
                 initial_rule=loop.world.rule_of(state0))


def _link_steps(loop: Loop, chain: ChargedChain, target: Mapping[str, str]) -> list[TraceStep]:
    """The steps along ``chain`` from its earliest link to ``target``,
    each with the dwell of the link it leaves."""
    steps = []
    nodes = [link[0] for link in chain.links]
    for k in range(len(chain.links) - 1, -1, -1):
        node, d, source, (name, kind, why) = chain.links[k]
        after = target if k == 0 else nodes[k - 1]
        steps.append(replace(_step(loop, node, after, name, kind, why), dwell=d, dwell_source=source))
    return steps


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


@dataclass
class ChargedChain:
    """The chain of enabling predecessors the ``L_min`` of a missed
    preemption charges (SEMANTICS.md section 4): ``links[0]`` is the
    latest, an enabling predecessor of the failing node of the heaviest
    weight ``W(t, .)``, each next one an enabling predecessor of the one
    before of the weight that realizes it, until the weights are used up
    (``W = D_max``) or the dwells reach ``dmin(t)`` (``L_min`` is 0).
    Each link is ``(node, D_max, its source, label of the arc out of it
    towards the failing node)``. ``endless``: a cycle of enabling
    predecessors of dwell 0 makes ``W`` infinite, shown once round;
    ``truncated``: the chain stops at :data:`MAX_LINKS` links before its
    dwells reach ``dmin``."""

    threat: Transition
    lmin: Fraction
    links: list[tuple[dict[str, str], Fraction | None, str, tuple[str, str, str]]]
    endless: bool = False
    truncated: bool = False

    @property
    def dwells(self) -> list[Fraction | None]:
        return [d for _node, d, _source, _label in self.links]


#: the most links a chain shows (one going round a cycle of enabling
#: predecessors repeats it until its dwells reach dmin)
MAX_LINKS = 100_000


def charged_chain(loop: Loop, fix: Fixpoint, t: Transition, node: Mapping[str, str]) -> ChargedChain:
    """The :class:`ChargedChain` of ``t`` at ``node``, read from the
    latency engine's weight sets (:meth:`TimedBounds.at_least`) along arcs
    of the fixpoint labelled other than ``t``, among the reached nodes
    enabling ``t``: its dwells are exactly ``dmin(t) - L_min(t, node)``
    (or reach ``dmin(t)`` when ``L_min`` is 0)."""
    sp = loop.space
    bounds = timed_bounds(loop, t, fix.reached, fix.unpreempted)
    lmin = bounds.lmin(node)
    chain = ChargedChain(t, lmin, [])
    needed = t.dmin - lmin if lmin > 0 else t.dmin   # the weight the next link must have
    current = dict(node)
    at: dict[tuple[tuple[str, str], ...], int] = {}   # a node of the chain -> its first link's index
    while needed > 0 and len(chain.links) < MAX_LINKS:
        heavy = sp.intersect(bounds.enabled, bounds.at_least(needed))
        found = _heaviest_predecessor(loop, fix, t, current, heavy)
        if found is None:
            raise RuntimeError(f"no enabling predecessor of weight {needed} (internal error)")
        previous, label = found
        d, source = loop.dwell_of(loop.world.encode({f.name: previous[f.name] for f in loop.domain.features}),
                                  None if previous[GHOST] == "none" else int(previous[GHOST]))
        key = tuple(sorted(previous.items()))
        if key in at:
            # round a cycle of enabling predecessors (W is infinite, L_min 0): each of its
            # links weighs at least what it was picked for, so going round again is a chain too
            cycle = chain.links[at[key]:]
            total = sum((link[1] for link in cycle), Fraction(0)) if all(link[1] is not None for link in cycle) \
                else None
            if total == 0:
                chain.endless = True
                break
            while needed > 0 and len(chain.links) < MAX_LINKS:
                for link in cycle:
                    chain.links.append(link)
                    needed -= link[1] if link[1] is not None else needed
                    if needed <= 0 or len(chain.links) >= MAX_LINKS:
                        break
            break
        at[key] = len(chain.links)
        chain.links.append((previous, d, source, label))
        if d is None:
            break
        needed -= d
        current = previous
    chain.truncated = needed > 0 and not chain.endless and bool(chain.links) and chain.links[-1][1] is not None
    return chain


def _heaviest_predecessor(loop: Loop, fix: Fixpoint, t: Transition, node: Mapping[str, str], heavy: Set
                          ) -> tuple[dict[str, str], tuple[str, str, str]] | None:
    """A node of ``heavy`` with an arc labelled other than ``t`` to
    ``node``, in the earliest BFS layer (a shorter run to it), and the
    arc's label."""
    sp = loop.space
    options = list(_predecessor_sets(loop, fix, node, heavy, exclude=t))
    for layer in fix.layers:
        for found, label in options:
            picked = sp.pick(sp.intersect(found, layer))
            if picked is not None:
                return picked, label
    return None


def _minus(dmin: Fraction, dwells: Sequence[Fraction | None]) -> str:
    """``30 s - 11.12 s - 10.62 s``, with runs of three or more equal
    dwells as ``k x 2 s``."""
    text = format_time(dmin)
    k = 0
    while k < len(dwells):
        run = 1
        while k + run < len(dwells) and dwells[k + run] == dwells[k]:
            run += 1
        value = format_time(dwells[k]) if dwells[k] is not None else "inf"
        if run >= 3:
            text += f" - {run} x {value}"
        else:
            text += f" - {value}" * run
        k += run
    return text


def _arithmetic(chain: ChargedChain) -> str:
    """``L_min(t) = 30 s - 11.12 s - 10.62 s = 8.26 s``: the dwells of the
    chain, latest first (or how they reach ``dmin``)."""
    t, name = chain.threat, chain.threat.name
    if not chain.links:
        return f"L_min({name}) = dmin = {format_time(t.dmin)} (no enabling predecessor)"
    if chain.endless:
        return (f"L_min({name}) = 0 s (a cycle of enabling predecessors of dwell 0 without end, shown once "
                f"round: the path cost reaches dmin {format_time(t.dmin)})")
    dwells = chain.dwells
    if chain.truncated:
        return (f"L_min({name}) = {format_time(chain.lmin)} (the first {len(dwells)} links of its chain of enabling "
                f"predecessors shown, {format_time(sum(dwells, Fraction(0)))} of dwell in all)")
    if chain.lmin > 0:
        return f"L_min({name}) = {_minus(t.dmin, dwells)} = {format_time(chain.lmin)}"
    total = "inf" if any(d is None for d in dwells) else format_time(sum(dwells, Fraction(0)))
    return (f"L_min({name}) = max(0 s, {_minus(t.dmin, dwells)}) = 0 s (the chain's dwells, {total} in all, "
            f"reach dmin {format_time(t.dmin)})")


def _reason(loop: Loop, fix: Fixpoint, node: Mapping[str, str]
            ) -> tuple[Reason, TraceStep | None, ChargedChain | None]:
    """Why the last node of the trace is a violation, the step to FAILURE,
    and for a missed preemption of a timed ``t`` the chain its ``L_min``
    charges."""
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
        return Reason("ambiguous", message, rules=(a, b)), None, None
    here = sp.state(node)
    failing = {arc.transition for arc in loop.arcs(here, fix.unpreempted)
               if arc.failure and not arc.via.volitional}
    for t in loop.nonvolitional:
        if t.name not in failing:
            continue
        d, source = loop.dwell_of(state, ghost)
        if d is None:
            left_text = "D_max = inf (no rule applies)"
            label = "D_max"
        else:
            left_text = f"{source} = {format_time(d)}"
            label = source
        if t.dmin > 0:
            chain = charged_chain(loop, fix, t, node)
            lmin = chain.lmin
            if chain.links:
                message = f"{_arithmetic(chain)}; {left_text} is not < {format_time(lmin)}"
            else:   # L_min = dmin, the MIN-DELAY the failure step shows
                message = f"{left_text} is not < L_min({t.name}) = {format_time(lmin)}"
        else:
            chain, lmin = None, Fraction(0)
            story = "an event: L_min = 0" if t.kind is Kind.EVENT else "MIN-DELAY 0: L_min = 0"
            message = f"{left_text} is not < L_min({t.name}) = 0 s ({story})"
        final = replace(_step(loop, node, None, t.name, t.kind.value, ""), dwell=d,
                        dwell_source=source if d is not None else "no rule applies")
        return (Reason("missed-preemption", message, transition=t.name, left=d, right=lmin,
                       left_label=label, right_label=f"L_min({t.name})"), final, chain)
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
                    _step(loop, node, None, action.name, kind, "inappropriate"), None)
        if action.leads_to_failure:
            message = f"{action.name} (rule {acting}) has the outcome failure"
            return (Reason("failure-outcome", message, transition=action.name, rules=(acting,)),
                    _step(loop, node, None, action.name, kind, "failure-outcome"), None)
    raise RuntimeError("the witness node is not a violation (internal error)")


