"""Exact timed counterexamples from a symbolic path of the zone engine.

The engine finds a path of edges on abstracted zones; here the zones along
that edge sequence are recomputed exactly (no extrapolation, no freed
clocks; an extra clock ``T`` that is never reset measures elapsed time) in
exact rationals (:mod:`.qdbm`), and a concrete run is picked backward: a
point at the last edge, then for each earlier step a point of the entry
zone that time can carry to the later point, and a point before the reset
that the reset maps to it. The delays are differences of ``T``. Since
``Extra+_LU`` and clock freeing are simulations, the exact zones along the
path are never empty (if they were, it would be an internal error).

SEMANTICS.md section 5: a counterexample of the exact semantics is a timed
run, a delay and a transition per step, every guard and invariant satisfied.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

from ..semantics.closedloop import ClosedLoop, Edge, Location
from ..results import Reason, Trace, TraceStep
from ..language.times import format_time
from .qdbm import QZone

__all__ = ["build_trace", "TimedRun", "timed_run", "run_steps"]


class TimedRun:
    """The concrete run: per step the delay (ticks) and the clock valuations
    just before the edge (``before``) and just after it (``after``)."""

    def __init__(self, delays: list[Fraction], before: list[list[Fraction]], after: list[list[Fraction]]) -> None:
        self.delays = delays
        self.before = before
        self.after = after


def _invariant(zone: QZone, loop: ClosedLoop, location: Location) -> bool:
    for clock, ticks in loop.invariant(location):
        if not zone.constrain(clock, 0, Fraction(ticks)):
            return False
    return True


def _guard(zone: QZone, edge: Edge) -> bool:
    for clock, ticks in edge.guard:
        if not zone.constrain(0, clock, Fraction(-ticks)):
            return False
    return True


def timed_run(loop: ClosedLoop, start: Location, path: Sequence[Edge]) -> TimedRun:
    """Exact delays and valuations (in ticks) for ``path`` from ``start``."""
    n = loop.clock_count + 1  # clock n is T, the global time
    clock_t = n
    entry: list[QZone] = []  # E_k: valuations on entering location k
    delayed: list[QZone] = []  # Z_k: after letting time pass in location k
    fired: list[QZone] = []  # G_k: valuations from which edge k fires
    zone = QZone.zero(n)
    if not _invariant(zone, loop, start):
        raise RuntimeError("internal error: initial valuation violates the invariant")
    entry.append(zone.copy())
    location = start
    for k, edge in enumerate(path):
        zone = zone.copy()
        zone.up()
        if not _invariant(zone, loop, location):
            raise RuntimeError("internal error: empty exact zone along a counterexample")
        delayed.append(zone.copy())
        if not _guard(zone, edge):
            raise RuntimeError(f"internal error: the exact zone cannot take {edge.transition} (step {k + 1})")
        fired.append(zone.copy())
        if edge.target[0] is None:
            break
        for clock in edge.resets:
            zone.reset(clock)
        if not _invariant(zone, loop, edge.target):
            raise RuntimeError(f"internal error: the exact zone enters an expired invariant (step {k + 1})")
        entry.append(zone.copy())
        location = edge.target
    steps = len(path)
    order = list(range(1, n + 1))
    before: list[list[Fraction]] = [[] for _ in range(steps)]
    after: list[list[Fraction]] = [[] for _ in range(steps)]
    # the last point
    last = path[-1]
    if last.target[0] is None:
        point = fired[steps - 1].pick(order)
    else:
        target_point = entry[steps].pick(order)
        after[steps - 1] = target_point
        point = _unreset(fired[steps - 1], last, target_point).pick(order)
    before[steps - 1] = point
    for k in range(steps - 1, -1, -1):
        # before[k] is in fired[k]; find the entry point of location k below it in time
        below = entry[k].copy()
        if not _down_to(below, before[k], clock_t):
            raise RuntimeError("internal error: no time predecessor in the entry zone")
        start_point = below.pick(order)
        if k > 0:
            after[k - 1] = start_point
            before[k - 1] = _unreset(fired[k - 1], path[k - 1], start_point).pick(order)
        else:
            if any(v != 0 for v in start_point[1:]):
                raise RuntimeError("internal error: the run does not start with all clocks at 0")
    delays = []
    previous = Fraction(0)
    for k in range(steps):
        delays.append(before[k][clock_t] - previous)
        previous = before[k][clock_t]
        if not after[k]:
            after[k] = before[k][:]
            for clock in path[k].resets:
                after[k][clock] = Fraction(0)
    return TimedRun(delays, before, after)


def _unreset(zone: QZone, edge: Edge, point: Sequence[Fraction]) -> QZone:
    """Valuations of ``zone`` that the edge's resets map to ``point``."""
    result = zone.copy()
    resets = set(edge.resets)
    for clock in range(1, zone.n + 1):
        if clock in resets:
            if point[clock] != 0:
                raise RuntimeError("internal error: a reset clock is not 0")
            continue
        if not result.fix(clock, point[clock]):
            raise RuntimeError(f"internal error: no valuation before {edge.transition} matches the one after")
    return result


def _down_to(zone: QZone, point: Sequence[Fraction], clock_t: int) -> bool:
    """Intersect with the time-predecessors of ``point``: every clock minus
    ``T`` as in ``point``, and ``T`` not beyond it."""
    for clock in range(1, zone.n + 1):
        if clock == clock_t:
            continue
        difference = point[clock] - point[clock_t]
        if not zone.constrain(clock, clock_t, difference) or not zone.constrain(clock_t, clock, -difference):
            return False
    return zone.constrain(clock_t, 0, point[clock_t])


# -- the Trace object -------------------------------------------------------------


def build_trace(loop: ClosedLoop, start: Location, path: Sequence[Edge]) -> Trace:
    """The :class:`~circa_verify.results.Trace` (engine ``zone``) of a
    violating path: exact delays in seconds, kinds, delay bounds, changed
    features, ghosts, and the reason."""
    world = loop.world
    initial = tuple(world.decode(start[0]).items())
    if not path:
        rules = loop.ambiguity(start) or ()
        return Trace("zone", initial, (), _ambiguous_reason(loop, start, rules), loop.rule_of(start[0]))
    run = timed_run(loop, start, path)
    steps = run_steps(loop, path, run)
    reason = _reason(loop, path[-1], run.before[-1])
    return Trace("zone", initial, tuple(steps), reason, loop.rule_of(start[0]))


def run_steps(loop: ClosedLoop, path: Sequence[Edge], run: TimedRun) -> list[TraceStep]:
    """The trace steps of ``path`` taken as ``run`` times it (exact delays
    in seconds): a counterexample's, or a run to a goal's."""
    return [_step(loop, edge, loop.seconds(run.delays[k]), run.before[k]) for k, edge in enumerate(path)]


def _bounds_of(loop: ClosedLoop, edge: Edge) -> tuple[Fraction | None, Fraction | None]:
    if edge.kind in ("action", "ghost"):
        state, ghost, _ = edge.source
        rule = ghost if edge.kind == "ghost" else loop.rule_of(state)
        return Fraction(0), loop.response[rule]
    t = loop.domain.transition(edge.transition)
    return t.dmin, t.dmax


def _step(loop: ClosedLoop, edge: Edge, delay: Fraction, before: Sequence[Fraction]) -> TraceStep:
    world = loop.world
    source_state = edge.source[0]
    target_state, target_ghost, _ = edge.target
    dmin, dmax = _bounds_of(loop, edge)
    if target_state is None:
        state = None
        changed: tuple[tuple[str, str, str], ...] = ()
    else:
        old = world.decode(source_state)
        new = world.decode(target_state)
        state = tuple(new.items())
        changed = tuple((f, old[f], new[f]) for f in world.names if old[f] != new[f])
    notes = []
    if edge.ghost_created:
        notes.append(f"{loop.actions[loop.rule_of(source_state)].name} was already executing: a ghost is pending")
    if edge.kind == "ghost":
        notes.append("the ghost lands")
    if edge.guard:
        clock, ticks = edge.guard[0]
        notes.append(f"{loop.clock_names[clock]} = {format_time(loop.seconds(before[clock]))}")
    ghost_name = loop.actions[target_ghost].name if target_ghost is not None else None
    rule = loop.rule_of(target_state) if target_state is not None else None
    return TraceStep(
        transition=edge.transition,
        kind=edge.kind,
        dmin=dmin,
        dmax=dmax,
        state=state,
        changed=changed,
        delay=delay,
        ghost=ghost_name,
        rule=rule,
        note="; ".join(notes),
    )


def _ambiguous_reason(loop: ClosedLoop, location: Location, rules: Sequence[int]) -> Reason:
    a, b = rules
    message = (
        f"rules {a} ({loop.rules[a].action}) and {b} ({loop.rules[b].action}) both hold in "
        f"{loop.world.describe(location[0])}"
    )
    return Reason("ambiguous", message, rules=(a, b))


def _reason(loop: ClosedLoop, edge: Edge, before: Sequence[Fraction]) -> Reason:
    world = loop.world
    if edge.target[0] is not None:
        return _ambiguous_reason(loop, edge.target, loop.ambiguity(edge.target) or ())
    state, ghost, _ = edge.source
    rule = loop.rule_of(state)
    if edge.inappropriate:
        action = loop.domain.transition(edge.transition)
        values = world.decode(state)
        false = [lit for lit in action.pre if not lit.holds(values[lit.feature])]
        pre = " ".join(str(lit) for lit in false)
        who = (
            f"the ghost of {action.name} (rule {ghost}), started before the world left its rule's region,"
            if edge.kind == "ghost"
            else f"{action.name} (rule {rule})"
        )
        found = ", ".join(f"{lit.feature}={values[lit.feature]}" for lit in false)
        message = f"{who} takes effect where its precondition {pre} is false ({found})"
        return Reason("inappropriate-action", message, transition=action.name,
                      rules=(ghost if edge.kind == "ghost" else rule,), precondition=pre)
    if edge.kind in ("action", "ghost"):
        who = ghost if edge.kind == "ghost" else rule
        return Reason("failure-outcome", f"{edge.transition} (rule {who}) has the outcome failure",
                      transition=edge.transition, rules=(who,))
    t = loop.domain.transition(edge.transition)
    if t.dmin > 0:
        clock = loop.clock_of[t.name]
        x = loop.seconds(before[clock])
        parts = [f"{t.name} fires at {format_time(x)} after it became enabled (MIN-DELAY {format_time(t.dmin)})"]
        if ghost is not None:
            z = loop.seconds(before[loop.z_clock(edge.source)])
            parts.append(
                f"the ghost of {loop.actions[ghost].name} (rule {ghost}) is still pending "
                f"({format_time(z)} into its episode, R = {format_time(loop.response[ghost])}), so no action can run"
            )
        elif rule is None:
            parts.append("no rule applies in this state")
        else:
            y = loop.seconds(before[loop.y_clock(edge.source)])
            R = loop.response[rule]
            action = loop.actions[rule]
            outcomes = world.outcomes(action, state) if world.enabled(action, state) else ()
            if outcomes and not all(s is None or not world.enabled(t, s) for s in outcomes):
                parts.append(f"{action.name} (rule {rule}) leaves {t.name} enabled, so its clock keeps running across it")
            else:
                text = f"{action.name} (rule {rule}) was due by R = {format_time(R)} into its episode, which had run {format_time(y)}"
                if y == R:
                    text += " (a tie: preemption needs <)"
                parts.append(text)
        return Reason("deadline", "; ".join(parts), transition=t.name, rules=(rule,) if rule is not None else (),
                      left=x, right=t.dmin, left_label=f"x({t.name})", right_label=f"MIN-DELAY({t.name})")
    where = "no rule applies" if rule is None else f"rule {rule} ({loop.actions[rule].name}) applies"
    return Reason("failure-outcome", f"{t.name} ({t.kind}, no minimum delay) goes to failure; {where}",
                  transition=t.name, rules=(rule,) if rule is not None else ())
