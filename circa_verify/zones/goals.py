"""Goal reachability under a controller, on the zone engine's reachable states.

Seed, "CIRCA's planning system" (the planner drives the system "towards
states that satisfy as many goal propositions as possible"); issue 12,
item 7; SEMANTICS.md section 3. The goal region is
:func:`circa_verify.semantics.definitions.goal_status`, read on the
locations the verifying search stored (every reachable location has a
stored zone: ``Extra+_LU`` and clock freeing are exact for location
reachability). When the goal is reachable, a second breadth-first search
finds the run with the fewest steps into it: it drops a zone included in
one stored before it but never retires a stored zone, so no zone of a
lower depth is lost to a later, larger one and the first goal location it
meets is at the least depth. The run's exact delays come from
:func:`.trace.timed_run`, as a counterexample's do.
"""

from __future__ import annotations

from typing import Callable, Iterable

from ..results import GoalReport
from ..semantics.closedloop import Edge, Location
from ..semantics.definitions import goal_status
from .trace import run_steps, timed_run

__all__ = ["zone_goals"]


def zone_goals(search, locations: Iterable[Location]) -> GoalReport | None:
    """The :class:`~circa_verify.results.GoalReport` of the closed loop of
    ``search`` (a :class:`~circa_verify.zones.engine.ZoneSearch`), given
    the reachable ``locations`` of its verifying run; None without GOALS."""
    loop = search.loop
    goals = loop.domain.goals
    if not goals:
        return None
    world = loop.world
    states = {location[0] for location in locations if location[0] is not None}

    def reachable_where(literals) -> bool:
        compiled = world.compile(literals)
        return any(world.satisfies(state, compiled) for state in states)

    reachable, unmet = goal_status(goals, reachable_where)
    texts = tuple(str(lit) for lit in goals)
    if not reachable:
        return GoalReport("zone", texts, False, tuple(str(lit) for lit in unmet))
    region = world.compile(goals)
    found = _shortest(search, lambda location: location[0] is not None and world.satisfies(location[0], region))
    if found is None:
        raise RuntimeError("a reachable goal location that the goal search does not reach (internal error)")
    start, path = found
    initial = tuple(world.decode(start[0]).items())
    steps = tuple(run_steps(loop, path, timed_run(loop, start, path))) if path else ()
    return GoalReport("zone", texts, True, (), initial, steps, loop.rule_of(start[0]))


def _shortest(search, is_goal: Callable[[Location], bool]) -> tuple[Location, list[Edge]] | None:
    """Breadth first to the first location ``is_goal`` accepts: its initial
    location and edge path (see the module text)."""
    found = search.explore(retire=False, is_goal=is_goal)
    if found.violation is None:
        return None
    return found.violation_start, found.violation
