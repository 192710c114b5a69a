"""The zone engine: exact verification of SEMANTICS.md section 3.

Forward reachability on the zone graph of the closed loop
(:mod:`circa_verify.semantics.closedloop`), with a passed/waiting list and inclusion
subsumption (a new zone included in a stored zone of the same location is
dropped; stored zones included in a new one are retired). The discrete part
is explicit: one location per (world state, pending ghost, clock role).
Measured on the alarms family (BENCHMARKS.md, "Zone engine"): every
location ends with exactly one zone, and 3-4 locations share each distinct
zone (N = 8: 28,943 locations, 7,358 distinct zones), while the edges'
guards, resets and invariants differ from state to state; a symbolic
discrete part would cut the zone operations by that factor at best, not
the per-state edge work, so the states stay explicit and the zone
successors are memoized instead (same zone, same clock signature of the
edge: same result).

Two abstractions keep the search finite and small, both exact for location
reachability: clocks that cannot matter before their next reset are freed
(:meth:`ClosedLoop.active_clocks`), and every zone is extrapolated with
``Extra+_LU`` (:func:`.dbm.extrapolate_lu`). A violation's symbolic path is
turned into an exact timed run by :mod:`.trace`, which recomputes the zones
without abstraction, and re-checked by the independent :mod:`.replay`.
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np

from ..semantics.budget import checkpoint
from ..semantics.closedloop import ClosedLoop, Edge, Location, build_closed_loop
from ..language.model import Plan
from ..results import Verdict
from . import dbm
from .evidence import zone_evidence
from .goals import zone_goals
from .replay import replay_run
from .trace import build_trace

__all__ = ["verify_zone", "ZoneSearch", "SearchResult"]

_NEG = -(1 << 40)  # "no constant" (-inf) in the LU arrays
_MISSING = object()
_MEMO_LIMIT = 500_000
_BIG = 1 << 40


class SearchResult:
    """What the search found: the violation's path (edges from an initial
    location) or None, and the stored zones per location."""

    def __init__(self) -> None:
        self.violation: list[Edge] | None = None
        self.violation_start: Location | None = None
        self.stored: dict[Location, list[np.ndarray]] = {}
        self.explored = 0
        self.successors = 0
        self.locations = 0
        self.stored_count = 0


class ZoneSearch:
    """Breadth-first zone-graph search over one :class:`ClosedLoop`."""

    def __init__(self, loop: ClosedLoop) -> None:
        self.loop = loop
        self.n = loop.clock_count
        lower, upper = loop.max_constants()
        largest = max([v for v in lower + upper if v is not None], default=0)
        if largest >= 1 << 46:
            raise ValueError(f"a delay bound of {loop.seconds(largest)} s is too large for ticks of "
                             f"1/{loop.scale} s: the zone engine counts in 64-bit integers")
        self.lower = np.array([_BIG] + [_NEG if v is None else v for v in lower[1:]], dtype=np.int64)
        self.upper = np.array([_BIG] + [_NEG if v is None else v for v in upper[1:]], dtype=np.int64)
        self._inactive: dict[Location, tuple[int, ...]] = {}
        self._posts: dict[tuple, np.ndarray | None] = {}
        self._signatures: dict[int, tuple] = {}
        self.memo_hits = 0

    def inactive(self, location: Location) -> tuple[int, ...]:
        cached = self._inactive.get(location)
        if cached is None:
            active = self.loop.active_clocks(location)
            cached = tuple(k for k in range(1, self.n + 1) if k not in active)
            self._inactive[location] = cached
        return cached

    def _apply_invariant(self, zone: np.ndarray, location: Location) -> bool:
        for clock, ticks in self.loop.invariant(location):
            if not dbm.constrain(zone, clock, 0, dbm.bound(ticks)):
                return False
        return True

    def _abstract(self, zone: np.ndarray, location: Location) -> bool:
        """Free the inactive clocks, extrapolate, and keep the invariant
        (the zone held it before: intersecting keeps a superset of it, and
        spares re-imposing the invariant on every edge taken from it)."""
        for clock in self.inactive(location):
            dbm.free(zone, clock)
        return dbm.extrapolate_lu(zone, self.lower, self.upper) and self._apply_invariant(zone, location)

    def initial_zone(self, location: Location) -> np.ndarray | None:
        zone = dbm.zero(self.n)
        if not self._apply_invariant(zone, location):
            return None
        dbm.up(zone)
        self._apply_invariant(zone, location)
        if self.loop.is_violation(location):
            return zone
        return zone if self._abstract(zone, location) else None

    def post(self, zone: np.ndarray, edge: Edge) -> np.ndarray | None:
        """The abstracted successor zone along ``edge`` (None if empty); at
        a violating target, the exact entry zone (no delay, no abstraction).

        Memoized on the zone and the edge's clock signature: many locations
        share a zone and edges with the same guard, resets and invariants."""
        signature = self._signatures.get(id(edge))
        if signature is None:
            target = edge.target
            signature = (self.loop.invariant(edge.source), edge.guard, edge.resets, self.loop.invariant(target),
                         self.inactive(target) if target[0] is not None else None,
                         target[0] is None, self.loop.is_violation(target))
            self._signatures[id(edge)] = signature  # edges live as long as the closed loop
        key = (zone.tobytes(), signature)
        cached = self._posts.get(key, _MISSING)
        if cached is not _MISSING:
            self.memo_hits += 1
            return cached
        result = self._post(zone, edge)
        if result is not None:
            result.setflags(write=False)  # shared by every location it reaches
        if len(self._posts) < _MEMO_LIMIT:
            self._posts[key] = result
        return result

    def _post(self, zone: np.ndarray, edge: Edge) -> np.ndarray | None:
        loop = self.loop
        result = zone.copy()
        if not self._apply_invariant(result, edge.source):
            return None
        for clock, ticks in edge.guard:
            if not dbm.constrain(result, 0, clock, dbm.bound(-ticks)):
                return None
        target = edge.target
        if target[0] is None:
            return result
        for clock in edge.resets:
            dbm.reset(result, clock)
        if not self._apply_invariant(result, target):
            return None
        if loop.is_violation(target):
            return result
        dbm.up(result)
        if not self._apply_invariant(result, target):
            return None
        return result if self._abstract(result, target) else None

    def run(self, stop_at_violation: bool = True, progress=None, every: int = 2000) -> SearchResult:
        """Explore the zone graph; ``progress(explored, waiting)`` is called
        every ``every`` explored zones (for a progress line: engines never print)."""
        loop = self.loop
        out = SearchResult()
        zones: list[np.ndarray] = []
        locations: list[Location] = []
        parents: list[int] = []
        via: list[Edge | None] = []
        alive: list[bool] = []
        passed: dict[Location, list[int]] = {}
        waiting: deque[int] = deque()

        def path_to(node: int) -> list[Edge]:
            edges: list[Edge] = []
            while node >= 0:
                edge = via[node]
                if edge is not None:
                    edges.append(edge)
                node = parents[node]
            edges.reverse()
            return edges

        def store(location: Location, zone: np.ndarray, parent: int, edge: Edge | None) -> bool:
            bucket = passed.setdefault(location, [])
            for other in bucket:
                if dbm.includes(zones[other], zone):
                    return False
            keep = []
            for other in bucket:
                if dbm.includes(zone, zones[other]):
                    alive[other] = False
                else:
                    keep.append(other)
            node = len(zones)
            zones.append(zone)
            locations.append(location)
            parents.append(parent)
            via.append(edge)
            alive.append(True)
            keep.append(node)
            passed[location] = keep
            waiting.append(node)
            return True

        for location in loop.initial_locations():
            zone = self.initial_zone(location)
            if zone is None:
                continue
            if loop.is_violation(location):
                out.violation = []
                out.violation_start = location
                return out
            store(location, zone, -1, None)

        while waiting:
            node = waiting.popleft()
            if not alive[node]:
                continue
            out.explored += 1
            checkpoint(out.explored, "symbolic states (zones) explored")
            if progress is not None and out.explored % every == 0:
                progress(out.explored, len(waiting))
            zone = zones[node]
            for edge in loop.edges(locations[node]):
                successor = self.post(zone, edge)
                out.successors += 1
                if successor is None:
                    continue
                if loop.is_violation(edge.target):
                    path = path_to(node) + [edge]
                    out.violation = path
                    start = node
                    while parents[start] >= 0:
                        start = parents[start]
                    out.violation_start = locations[start]
                    if stop_at_violation:
                        out.locations = len(passed)
                        out.stored_count = sum(alive)
                        return out
                    continue
                store(edge.target, successor, node, edge)

        out.locations = len(passed)
        out.stored_count = sum(alive)
        for location, bucket in passed.items():
            live = [zones[k] for k in bucket if alive[k]]
            if live:
                out.stored[location] = live
        return out


def verify_zone(plan: Plan, *, evidence: bool = False, progress=None, goals: bool = True) -> Verdict:
    """Decide SEMANTICS.md section 3 exactly for ``plan`` (engine ``zone``).

    A violation comes with an exact timed counterexample (a
    :class:`~circa_verify.results.Trace` whose steps carry the delay before
    each step); a verified plan, when ``evidence`` is asked for, with the
    reachable symbolic states as an inductive invariant (JSON-ready).
    ``progress(explored, waiting)`` is called now and then on long searches.
    ``goals``: a verified plan of a domain with GOALS gets its
    :class:`~circa_verify.results.GoalReport` (:mod:`.goals`).
    """
    started = time.perf_counter()
    loop = build_closed_loop(plan)
    search = ZoneSearch(loop)
    result = search.run(progress=progress)
    stats = {
        "locations": result.locations,
        "zones explored": result.explored,
        "zones stored": result.stored_count,
        "successors": result.successors,
        "memo hits": search.memo_hits,
        "clocks": loop.clock_count,
        "ticks per second": loop.scale,
    }
    if result.violation is not None:
        trace = build_trace(loop, result.violation_start, result.violation)
        check = replay_run(plan, trace)
        if not (check.ok and check.reaches_failure):
            raise RuntimeError(f"internal error: the zone counterexample does not replay: {check.message}")
        stats["seconds"] = round(time.perf_counter() - started, 6)
        return Verdict(engine="zone", verified=False, trace=trace, stats=stats)
    # how much a symbolic discrete part could share (locations per distinct zone)
    stats["distinct zones"] = len({zone.tobytes() for zones in result.stored.values() for zone in zones})
    verdict = Verdict(engine="zone", verified=True, stats=stats)
    if evidence:
        verdict.evidence = zone_evidence(loop, result.stored)
    stats["seconds"] = round(time.perf_counter() - started, 6)
    if goals:
        verdict.goals = zone_goals(search, result.stored)
    return verdict
