"""The exact verdict by the fastest sound route (engine ``exact``).

INTERFACE.md section 3: ``--engine exact`` answers the verdict of
SEMANTICS.md section 3, the zone engine's verdict on every plan, by the
cheapest route that proves it:

1. **latency-proof**: the latency engine (section 4) runs first. Section 5:
   a plan the latency bounds verify is verified in the exact semantics,
   since every ``L_min`` is a lower bound on how long a transition has
   really been enabled and every ``D_max`` an upper bound on how long a
   run stays, so each preemption the plan graph relies on holds in every
   timed run, and every run of the automaton of section 3 follows arcs of
   the plan graph, which reach neither FAILURE nor an ambiguous state. The
   latency certificate is then the certificate (``check`` re-evaluates it).
2. **zone-restricted**: the latency counterexample points at the world
   states that matter. The zone search of :mod:`.engine` runs on the
   automaton cut down to those states (its edges into other states are
   dropped), widened by their successors a level at a time. A run of the
   cut automaton is a run of the whole one (same guards, resets and
   invariants, fewer edges), so a violation found there is a violation of
   section 3; its exact timed run is rebuilt on the whole automaton and
   replayed (:mod:`.replay`) before it is reported.
3. **zone**: the cut search found nothing (the latency violation may be
   pessimism): the whole zone search decides, as ``--engine zone`` does.
"""

from __future__ import annotations

import time
from typing import Any

from ..language.model import Plan
from ..latency.engine import verify_latency
from ..results import Trace, Verdict
from ..semantics.closedloop import ClosedLoop, build_closed_loop
from ..semantics.world import State
from .engine import ZoneSearch, verify_zone
from .replay import replay_run
from .trace import build_trace

__all__ = ["verify_exact", "restricted_violation", "RESTRICTED_LEVELS", "RESTRICTED_ZONES"]

#: How many times the cut automaton is widened by the successors of its states.
RESTRICTED_LEVELS = 2
#: The cut searches stop (and the whole search decides) past this many zones explored; 0 turns them off.
RESTRICTED_ZONES = 50_000


class _RestrictedEnough(Exception):
    """The cut search passed :data:`RESTRICTED_ZONES`."""


def _trace_states(loop: ClosedLoop, trace: Trace) -> set[State]:
    """The world states a latency counterexample passes through."""
    states = {loop.world.encode(dict(trace.initial))}
    for step in trace.steps:
        if step.state is not None:
            states.add(loop.world.encode(dict(step.state)))
    return states


def restricted_violation(plan: Plan, loop: ClosedLoop, latency_trace: Trace,
                         levels: int | None = None, limit: int | None = None
                         ) -> tuple[Trace | None, dict[str, Any]]:
    """A replayed exact counterexample found in the automaton cut down to
    the states of ``latency_trace`` (widened ``levels`` times by their
    successors, default :data:`RESTRICTED_LEVELS`), exploring at most
    ``limit`` zones in all (default :data:`RESTRICTED_ZONES`), or None; and
    the figures of the cut searches."""
    levels = RESTRICTED_LEVELS if levels is None else levels
    limit = RESTRICTED_ZONES if limit is None else limit
    stats: dict[str, Any] = {"restricted levels": 0, "restricted zones explored": 0}
    if limit <= 0:
        return None, stats
    world = loop.world
    initial_literals = world.compile(plan.domain.initial)
    states = _trace_states(loop, latency_trace)
    for level in range(levels + 1):
        initial = [(s, None, 0) for s in sorted(states) if world.satisfies(s, initial_literals)]
        search = ZoneSearch(loop, allowed=states, initial=initial)
        explored_before = stats["restricted zones explored"]

        def stop_past_limit(explored: int, _waiting: int) -> None:
            if explored_before + explored > limit:
                raise _RestrictedEnough

        try:
            result = search.run(progress=stop_past_limit, every=min(1000, limit))
        except _RestrictedEnough:
            stats["restricted zones explored"] = explored_before + limit
            return None, stats
        stats["restricted levels"] = level + 1
        stats["restricted states"] = len(states)
        stats["restricted zones explored"] = explored_before + result.explored
        if result.violation is not None:
            trace = build_trace(loop, result.violation_start, result.violation)
            check = replay_run(plan, trace)
            if not (check.ok and check.reaches_failure):
                raise RuntimeError(f"internal error: the restricted zone counterexample does not replay: "
                                   f"{check.message}")
            return trace, stats
        if not search.outside:
            return None, stats   # nothing left outside: the cut search was the whole reachable part
        states = states | search.outside
    return None, stats


def verify_exact(plan: Plan, *, backend: str = "auto", evidence: bool = False, progress=None,
                 goals: bool = True) -> Verdict:
    """The verdict of SEMANTICS.md section 3 (engine ``exact``), with
    ``route`` saying which route answered (see the module doc):
    ``latency-proof``, ``zone-restricted`` or ``zone``. A violation always
    carries the zone engine's exact timed counterexample; a verified plan's
    evidence is the latency plan graph (route ``latency-proof``) or the zone
    invariant (route ``zone``); its ``slack`` is that of the route's engine
    (``Slack.engine`` says which)."""
    started = time.perf_counter()
    latency = verify_latency(plan, backend=backend, evidence=evidence, goals=goals)
    latency_seconds = round(time.perf_counter() - started, 6)
    if latency.verified:
        stats = dict(latency.stats)
        stats.update(route="latency-proof", **{"latency seconds": latency_seconds})
        stats["seconds"] = round(time.perf_counter() - started, 6)
        return Verdict("exact", True, None, stats, latency.evidence, latency.goals, route="latency-proof",
                       slack=latency.slack)
    if latency.trace is None:
        raise RuntimeError("a latency violation without its counterexample (internal error)")
    loop = build_closed_loop(plan)
    trace, restricted = restricted_violation(plan, loop, latency.trace)
    if trace is not None:
        stats = {"route": "zone-restricted", "latency seconds": latency_seconds, **restricted,
                 "clocks": loop.clock_count, "ticks per second": loop.scale,
                 "seconds": round(time.perf_counter() - started, 6)}
        return Verdict("exact", False, trace, stats, route="zone-restricted")
    zone = verify_zone(plan, evidence=evidence, progress=progress, goals=goals)
    stats = dict(zone.stats)
    stats.update(route="zone", **{"latency seconds": latency_seconds}, **restricted)
    stats["seconds"] = round(time.perf_counter() - started, 6)
    return Verdict("exact", zone.verified, zone.trace, stats, zone.evidence, zone.goals, route="zone",
                   slack=zone.slack)
