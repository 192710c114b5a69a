"""The tightest preemption of a verified plan, from the fixpoint's bounds.

Issue 14, item 2; SEMANTICS.md section 4. A nonvolitional ``t`` whose
firing may lead to FAILURE is preempted at a node ``S`` iff
``D_max(S) < L_min(t, S)``; the *slack* of that preemption is
``L_min(t, S) - D_max(S)``, how much later the controller could leave ``S``
before ``t`` might fire there. :func:`latency_slack` is the smallest slack
over the reached nodes of the finest plan graph, read symbolically: the
reached nodes enabling ``t`` grouped by ``D_max`` (:attr:`Loop.dwell_classes`),
and in each group the smallest ``L_min`` above that ``D_max`` read off the
weight sets (:meth:`~circa_verify.latency.timed.TimedBounds.tightest`, a
bisection over the thresholds); no state is enumerated, one node is picked
to name the minimum.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Mapping

from ..results import Slack
from .loop import GHOST, Loop
from .timed import Fixpoint, timed_bounds

__all__ = ["latency_slack", "describe_node"]


def describe_node(loop: Loop, node: Mapping[str, str]) -> str:
    """A node of the finest graph as ``feature=value, ...`` (and
    ``ghost ACTION`` when a ghost is pending)."""
    text = ", ".join(f"{f.name}={node[f.name]}" for f in loop.domain.features)
    if node[GHOST] != "none":
        text += f", ghost {loop.rules[int(node[GHOST])].action}"
    return text


def latency_slack(loop: Loop, fix: Fixpoint) -> Slack | None:
    """The smallest ``L_min(t, S) - D_max(S)`` over the reached nodes ``S``
    where a timed ``t`` with a FAILURE outcome is enabled and preempted, and
    that ``t`` and ``S``; None when no such ``t`` is enabled at a reached
    node where it is preempted. (Events and ``MIN-DELAY 0`` temporals are
    never preempted: ``L_min = 0``.) Among ties, the first transition of
    the domain and any node of the tied set."""
    sp = loop.space
    best: tuple[Fraction, str, Fraction, Fraction, object] | None = None
    for t in loop.timed:
        if not t.leads_to_failure:
            continue
        bounds = timed_bounds(loop, t, fix.reached, fix.unpreempted)
        for d, dwell_part in loop.dwell_classes:
            part = sp.intersect(bounds.enabled, dwell_part)
            if sp.is_empty(part):
                continue
            found = bounds.tightest(part, d)
            if found is None:
                continue
            lmin, where = found
            if best is None or lmin - d < best[0]:
                best = (lmin - d, t.name, lmin, d, where)
    if best is None:
        return None
    value, name, lmin, d, where = best
    node = sp.pick(where)
    if node is None:
        raise RuntimeError("an empty slack set (internal error)")
    return Slack(engine="latency", value=value, transition=name, node=describe_node(loop, node), lmin=lmin, dmax=d)
