"""Replay a timed run against SEMANTICS.md section 3, with exact clocks.

Independent of the zone code and of :mod:`circa_verify.semantics.closedloop`: clock
valuations are plain :class:`~fractions.Fraction` values, and the edges come
from the plain re-derivation in :mod:`.reference` (the checkers' deliberate
second copy of section 3, tested against the one home,
:mod:`circa_verify.semantics.closedloop`, in ``tests/test_closedloop.py``). A run is a
:class:`~circa_verify.results.Trace` whose steps carry the delay before each
step; the replay checks that it starts in an initial state with every clock
at 0, that each delay keeps every invariant, that each step is an edge of
section 3 whose guard holds, that each state is the one the trace states,
and reports whether the run ends at FAILURE or in an ambiguous state.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from ..semantics.bounds import response_bounds
from ..language.model import Plan
from ..results import Trace
from ..language.times import format_time
from ..semantics.world import World
from .reference import Step, invariant_bounds, logical_clocks, successors

__all__ = ["ReplayResult", "TakenEdge", "replay_run"]


@dataclass(frozen=True)
class ReplayResult:
    """``ok``: the run is a run of section 3; ``reaches_failure``: it ends
    in a violation (FAILURE, or an ambiguous state: then ``ambiguous``)."""

    ok: bool
    message: str
    reaches_failure: bool
    ambiguous: bool = False
    elapsed: Fraction = Fraction(0)
    #: per step replayed: the edge taken, where from, and the clocks just before it
    taken: tuple[TakenEdge, ...] = ()


@dataclass(frozen=True)
class TakenEdge:
    """One replayed step: the section 3 edge, its source ``(state, ghost)``
    and the clock valuation just before the edge (after the delay)."""

    edge: Step
    state: tuple[int, ...]
    ghost: int | None
    clocks: dict[str, Fraction]


def _bad(message: str) -> ReplayResult:
    return ReplayResult(False, message, False)


def replay_run(plan: Plan, trace: Trace) -> ReplayResult:
    """Check ``trace`` step by step against section 3 (see module doc)."""
    if plan.rules is None:
        return _bad("the plan has no controller")
    world = World(plan.domain, plan.rules)
    response = response_bounds(plan)
    try:
        state = world.encode(dict(trace.initial))
    except KeyError as error:
        missing = error.args[0] if error.args else "?"
        return _bad(f"the initial state does not fit the domain: {missing} is missing from it or unknown to the domain")
    if not world.satisfies(state, world.compile(plan.domain.initial)):
        return _bad(f"{world.describe(state)} is not an initial state")
    clocks = {name: Fraction(0) for name in logical_clocks(plan.domain, bool(plan.rules))}
    ghost: int | None = None
    now = Fraction(0)
    taken: list[TakenEdge] = []
    if world.ambiguity(state) is not None:
        if trace.steps:
            return _bad("the run continues from an ambiguous initial state")
        return ReplayResult(True, "an ambiguous initial state", True, True)
    for number, step in enumerate(trace.steps, start=1):
        where = f"step {number} ({step.transition})"
        if state is None:
            return _bad(f"{where}: the run continues after FAILURE")
        if step.delay is None or step.delay < 0:
            return _bad(f"{where}: no delay, or a negative one")
        for name in clocks:
            clocks[name] += step.delay
        now += step.delay
        for name, limit in invariant_bounds(world, response, state, ghost):
            if clocks[name] > limit:
                return _bad(f"{where}: waiting {format_time(step.delay)} breaks the invariant {name} <= {format_time(limit)} "
                            f"({name} = {format_time(clocks[name])})")
        candidates = [s for s in successors(world, state, ghost)
                      if s.transition == step.transition and _kind_matches(s.kind, step.kind)]
        if not candidates:
            return _bad(f"{where}: not an edge of {world.describe(state)}"
                        + (f" with the ghost of rule {ghost} pending" if ghost is not None else ""))
        wanted = None if step.state is None else _encode(world, step.state)
        if step.state is not None and wanted is None:
            return _bad(f"{where}: the stated state names an unknown feature or value")
        matching = [s for s in candidates if s.target == wanted]
        if not matching:
            return _bad(f"{where}: no outcome leads to {world.describe(wanted)}")
        if wanted is not None and len(matching) > 1:
            wanted_ghost = step.ghost
            matching = [s for s in matching
                        if (s.ghost is None and wanted_ghost is None)
                        or (s.ghost is not None and world.action_of(s.ghost).name == wanted_ghost)]
            if not matching:
                return _bad(f"{where}: the stated ghost {step.ghost!r} is not possible here")
        chosen = matching[0]
        if wanted is not None:
            after_ghost = None if chosen.ghost is None else world.action_of(chosen.ghost).name
            if after_ghost != step.ghost:
                return _bad(f"{where}: the trace says the pending ghost is {step.ghost!r}, section 3 says {after_ghost!r}")
        if chosen.guard is not None:
            name, low = chosen.guard
            if clocks[name] < low:
                return _bad(f"{where}: guard {name} >= {format_time(low)} fails ({name} = {format_time(clocks[name])})")
        taken.append(TakenEdge(chosen, state, ghost, dict(clocks)))
        if chosen.copy_z:
            clocks["z"] = clocks["y"]
        for name in chosen.resets:
            clocks[name] = Fraction(0)
        state, ghost = chosen.target, chosen.ghost
        if state is not None:
            for name, limit in invariant_bounds(world, response, state, ghost):
                if clocks[name] > limit:
                    return _bad(f"{where}: enters {world.describe(state)} with {name} = {format_time(clocks[name])} > "
                                f"{format_time(limit)}")
            if world.ambiguity(state) is not None:
                if number != len(trace.steps):
                    return _bad(f"{where}: the run continues from an ambiguous state")
                return ReplayResult(True, f"reaches the ambiguous state {world.describe(state)} at {format_time(now)}",
                                    True, True, now, tuple(taken))
    if state is None:
        return ReplayResult(True, f"reaches FAILURE at {format_time(now)}", True, False, now, tuple(taken))
    return ReplayResult(True, f"a run of {len(trace.steps)} steps that stays safe ({format_time(now)})", False, False, now)


def _kind_matches(edge_kind: str, step_kind: str) -> bool:
    return edge_kind == step_kind


def _encode(world: World, pairs) -> tuple[int, ...] | None:
    try:
        return world.encode(dict(pairs))
    except KeyError:
        return None
