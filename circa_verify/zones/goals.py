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

from collections import deque
from typing import Callable, Iterable

import numpy as np

from ..results import GoalReport
from ..semantics.closedloop import Edge, Location
from ..semantics.definitions import goal_status
from . import dbm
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
    loop = search.loop
    zones: list[np.ndarray] = []
    parents: list[int] = []
    via: list[Edge | None] = []
    where: list[Location] = []
    passed: dict[Location, list[int]] = {}
    waiting: deque[int] = deque()

    def answer(node: int, last: Edge | None) -> tuple[Location, list[Edge]]:
        edges = [] if last is None else [last]
        while node >= 0:
            if via[node] is not None:
                edges.append(via[node])
            if parents[node] < 0:
                break
            node = parents[node]
        edges.reverse()
        return where[node], edges

    def store(location: Location, zone: np.ndarray, parent: int, edge: Edge | None) -> None:
        bucket = passed.setdefault(location, [])
        if any(dbm.includes(zones[other], zone) for other in bucket):
            return
        bucket.append(len(zones))
        zones.append(zone)
        parents.append(parent)
        via.append(edge)
        where.append(location)
        waiting.append(len(zones) - 1)

    for location in loop.initial_locations():
        zone = search.initial_zone(location)
        if zone is None or loop.is_violation(location):
            continue
        if is_goal(location):
            return location, []
        store(location, zone, -1, None)
    while waiting:
        node = waiting.popleft()
        for edge in loop.edges(where[node]):
            if edge.target[0] is None or loop.is_violation(edge.target):
                continue
            successor = search.post(zones[node], edge)
            if successor is None:
                continue
            if is_goal(edge.target):
                return answer(node, edge)
            store(edge.target, successor, node, edge)
    return None
