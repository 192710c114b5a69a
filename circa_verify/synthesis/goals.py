"""Goal-directed planning: among safe controllers, one that reaches the goal.

Seed, "CIRCA's planning system": actions are selected "to preempt
transitions that lead to failure states and to drive the system towards
states that satisfy as many goal propositions as possible"; issue 12,
item 7. Safety comes first, always: every plan here is one the refinement
search (:mod:`.search`) built and the latency engine re-verified.

:func:`goal_distances` is the guide: for each world state, the fewest
transitions (actions and nonvolitional ones, failure outcomes left out) to
a state of the goal region (every GOALS literal true). The classic planner
over concrete states (:mod:`.planner`, ``toward=``) then tries, in each
state, the actions that bring the goal closer before a no-op, and records
why each of them failed (:class:`~.graph.Conflict`): the threat that any
action toward the goal exposes, which is the reason given when no safe plan
it finds reaches the goal. Plans are ranked by :func:`goal_rank`: the goal
reachable, then more goal literals reachable, then fewer rules.
"""

from __future__ import annotations

from collections import deque
from itertools import product
from typing import Sequence

from ..language.times import format_time
from ..results import GoalReport
from ..semantics.cubes import CompiledDomain

__all__ = ["goal_distances", "goal_rank", "goal_reason", "GOAL_STATE_LIMIT", "GOAL_SECONDS"]

#: The goal-directed search enumerates world states: domains with more are
#: planned as before, and the report says the goal search was not run.
GOAL_STATE_LIMIT = 200_000
#: Seconds the goal-directed search may take (the ``seconds`` of
#: :func:`~.planner.synthesize` when smaller): the safe plan found first is
#: kept when it runs out.
GOAL_SECONDS = 60.0


def goal_distances(c: CompiledDomain) -> dict[tuple[int, ...], int] | None:
    """``{state cube: fewest transitions to the goal region}`` for the world
    states that can reach it (None past :data:`GOAL_STATE_LIMIT` states)."""
    if c.domain.state_count() > GOAL_STATE_LIMIT:
        return None
    states = [tuple(1 << j for j in values) for values in product(*(range(len(vs)) for vs in c.values))]
    goal = c.full
    for g in c.goals:
        goal = tuple(a & b for a, b in zip(goal, g))
    predecessors: dict[tuple[int, ...], list[tuple[int, ...]]] = {}
    for state in states:
        for t in range(len(c.trans)):
            if not c.within(state, c.pre[t]):
                continue
            for effect in c.effects[t]:
                if effect is not None:
                    predecessors.setdefault(c.image(state, t, effect), []).append(state)
    distance = {state: 0 for state in states if c.within(state, goal)}
    queue = deque(distance)
    while queue:
        state = queue.popleft()
        for previous in predecessors.get(state, ()):
            if previous not in distance:
                distance[previous] = distance[state] + 1
                queue.append(previous)
    return distance


def goal_rank(report: GoalReport | None, rules: Sequence[object]) -> tuple[int, int, int]:
    """Larger is better: the goal reachable, then goal literals some reachable
    state satisfies, then fewer rules."""
    if report is None:
        return (0, 0, -len(rules))
    return (1 if report.reachable else 0, len(report.goals) - len(report.unmet), -len(rules))


def goal_reason(c: CompiledDomain, conflicts: Sequence[tuple], distances: dict[tuple[int, ...], int]) -> str:
    """Why the goal-directed search found no safe plan that reaches the goal:
    the threat that an action toward the goal exposed, nearest the goal
    first (``conflicts`` as :attr:`.search.RefinementSearch.goal_conflicts`)."""
    if not conflicts:
        return ("the goal-directed search found safe plans only under which the goal is not reachable; "
                "no action toward the goal failed, so the goal needs transitions no controller can cause")
    far = len(distances) + 1
    state, action, cf, where = min(conflicts, key=lambda item: distances.get(item[0], far))
    name = c.trans[action].name
    head = f"no safe plan found reaches the goal: {name}, the action toward it in {c.text(state)}"
    detail = f" ({cf.detail})" if cf.detail else ""
    t = c.trans[cf.transition].name if cf.transition is not None else None
    if cf.kind == "inappropriate":
        return (f"{head}, can take effect late in {c.text(where)}, where its precondition "
                f"{c.text(c.pre[cf.transition])} is false{detail}: an inappropriate action (FAILURE)")
    if cf.kind == "missed-preemption":
        kind = c.trans[cf.transition].kind
        return (f"{head}, exposes the {kind} {t} to failure in {c.text(where)}, which no action preempts there: "
                f"D_max = {format_time(cf.dmax)} is not < L_min({t}) = {format_time(cf.lmin)}{detail}")
    if cf.kind == "event":
        return f"{head}, leads to {c.text(where)}, where the event {t} goes to failure at once{detail}"
    return f"{head}, leads to a transition to failure ({t}) in {c.text(where)}{detail}"
