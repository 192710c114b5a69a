"""Goal reachability under a controller, on the latency engine's reached set.

Seed, "CIRCA's planning system" (the planner drives the system "towards
states that satisfy as many goal propositions as possible"); issue 12,
item 7. The goal region is :func:`circa_verify.semantics.definitions.goal_status`;
the reached set is the finest plan graph of SEMANTICS.md section 4 (the
least fixpoint of :mod:`.timed`), and the shortest run into the region is
built from its BFS layers by :mod:`.witness`, as a counterexample is. The
plan graph over-approximates the runs of section 3, so a goal it reaches
is reachable in the latency model; ``--engine zone`` answers exactly.
"""

from __future__ import annotations

from ..results import GoalReport
from ..semantics.definitions import goal_status
from .loop import Loop
from .timed import Fixpoint, least_fixpoint
from .witness import chain_steps, shortest_chain

__all__ = ["latency_goals"]


def latency_goals(loop: Loop, fix: Fixpoint | None = None) -> GoalReport | None:
    """The :class:`~circa_verify.results.GoalReport` of ``loop``'s plan
    (None when its domain has no GOALS); ``fix`` is the least fixpoint
    when the engine computed it (else it is computed here)."""
    goals = loop.domain.goals
    if not goals:
        return None
    sp = loop.space
    texts = tuple(str(lit) for lit in goals)

    def meets(nodes):
        return lambda literals: not sp.is_empty(sp.intersect(nodes, sp.conjunction(literals)))

    if fix is None and goal_status(goals, meets(loop.init))[0]:
        # a goal state is initial: the run has no steps, and no graph is needed
        initial = sp.pick(sp.intersect(loop.init, sp.conjunction(goals)))
        state = tuple((f.name, initial[f.name]) for f in loop.domain.features)
        return GoalReport("latency", texts, True, (), state, (), loop.world.rule_of(loop.world.encode(dict(state))))
    if fix is None:
        fix = least_fixpoint(loop)
    reachable, unmet = goal_status(goals, meets(fix.reached))
    if not reachable:
        return GoalReport("latency", texts, False, tuple(str(lit) for lit in unmet))
    chain = shortest_chain(loop, fix, sp.conjunction(goals))
    if chain is None:
        raise RuntimeError("a reachable goal without a path (internal error)")
    initial, steps = chain_steps(loop, chain)
    return GoalReport("latency", texts, True, (), initial, tuple(steps),
                      loop.world.rule_of(loop.world.encode(dict(initial))))
