"""What both exporters share: the one closed loop, laid out as named
locations and deduplicated edges (SEMANTICS.md section 3).

Names follow the identifier rules of both tools (letters, digits and ``_``,
starting with a letter): each location is named after its world state,
pending ghost and clock role, e.g. ``alarm_T__mode_a__ghost_ack__e1``.
Times are integers in ticks of ``1/scale`` s (:class:`ClosedLoop` scales
them); the model's header comment says so.
"""

from __future__ import annotations

import re
from pathlib import Path
from dataclasses import dataclass

from ..language.errors import InputError
from ..semantics.closedloop import FAILURE_LOCATION, ClosedLoop, Edge, Location, build_closed_loop
from ..language.model import Plan, Transition

__all__ = ["Layout", "layout", "identifier", "RESERVED", "MAX_CONSTANT"]


#: Words neither tool accepts as a name: TChecker's reserved keywords
#: (doc/file-format.md) and UPPAAL's (the keywords of its declaration
#: language and of its query and template syntax).
RESERVED = frozenset({
    # TChecker
    "clock", "edge", "event", "int", "location", "process", "sync", "system",
    # UPPAAL
    "chan", "urgent", "broadcast", "const", "bool", "void", "return", "if", "else", "while", "for", "do",
    "true", "false", "commit", "committed", "select", "guard", "assign", "state", "init", "typedef",
    "struct", "meta", "priority", "default", "switch", "case", "break", "continue", "forall", "exists",
    "imply", "and", "or", "not", "sum", "scalar", "double", "string", "deadlock", "trans", "progress",
    "before_update", "after_update", "hybrid", "inline", "A", "E", "M", "Pr",
})

#: The largest time constant both tools' DBMs hold: a bound and its
#: strictness share one 32-bit integer (TChecker's dbm/db.hh; UPPAAL's DBM
#: library packs them the same way).
MAX_CONSTANT = 2**30 - 1


def identifier(text: str) -> str:
    """``text`` with every character outside ``[A-Za-z0-9_]`` made ``_``,
    prefixed so it starts with a letter and is no reserved word of either
    tool (:data:`RESERVED`)."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", text)
    if not name or not name[0].isalpha():
        name = "v" + name
    if name in RESERVED or name.lower() in RESERVED:
        name = "id_" + name
    return name


@dataclass(frozen=True)
class ExportEdge:
    source: str
    target: str
    event: str
    guard: tuple[tuple[str, int], ...]  # clock >= ticks
    resets: tuple[str, ...]
    comment: str


@dataclass(frozen=True)
class Layout:
    """The automaton as the exporters print it."""

    loop: ClosedLoop
    name: str
    clocks: tuple[str, ...]
    locations: tuple[tuple[str, Location], ...]
    initial: tuple[str, ...]
    invariants: dict[str, tuple[tuple[str, int], ...]]
    violating: tuple[str, ...]  # FAILURE and ambiguous locations
    ambiguous: tuple[str, ...]
    events: tuple[str, ...]
    edges: tuple[ExportEdge, ...]
    start: str | None  # the committed start location, if several initial states


def _location_name(loop: ClosedLoop, location: Location) -> str:
    state, ghost, role = location
    if state is None:
        return "failure"
    parts = [f"{identifier(f)}_{identifier(v)}" for f, v in loop.world.decode(state).items()]
    parts.append("no_ghost" if ghost is None else f"ghost_{identifier(loop.actions[ghost].name)}_r{ghost}")
    parts.append(f"e{role}")
    return "__".join(parts)


def _event(edge: Edge) -> str:
    prefix = "ghost_" if edge.kind == "ghost" else ""
    return prefix + identifier(edge.transition)


def constant_too_large(plan: Plan, loop: ClosedLoop, largest: int, transition: Transition | None) -> InputError:
    """The located refusal of a time constant beyond :data:`MAX_CONSTANT`,
    set by a delay of ``transition`` in the domain, or (None) by a response
    bound of the controller (the plan's ``response:`` or ``schedule:``)."""
    if transition is not None:
        origin, where = f"a delay of {transition.name}", transition.span
    else:
        origin = "a response bound of the controller"
        where = plan.span_of("response") or plan.span_of("schedule") or plan.span_of("controller")
    return InputError(
        f"cannot export {plan.path}: with times in ticks of 1/{loop.scale} s (the finest time in the domain "
        f"and plan sets the tick) the largest constant, {origin}, is {largest}, beyond the {MAX_CONSTANT} that "
        f"TChecker's and UPPAAL's DBMs hold", where,
        hint="write times on a coarser grid (e.g. whole milliseconds), or verify with --engine zone, "
             "which has no such limit")


def layout(plan: Plan) -> Layout:
    loop = build_closed_loop(plan)
    clock_ids = ["0"] + [identifier("x_" + t.name) for t in loop.clocked]
    if loop.episode is not None:
        clock_ids += ["e0", "e1"]
    if len(set(clock_ids)) != len(clock_ids):
        clock_ids = ["0"] + [f"x{k}" for k in range(1, len(loop.clocked) + 1)] + (["e0", "e1"] if loop.episode else [])
    locations = loop.reachable_locations()
    if FAILURE_LOCATION not in locations:
        locations.append(FAILURE_LOCATION)  # always there, so queries may name it
    names = {loc: _location_name(loop, loc) for loc in locations}
    if len(set(names.values())) != len(names):
        names = {loc: ("failure" if loc[0] is None else f"l{k}") for k, loc in enumerate(locations)}
    start = None
    initial = [names[loc] for loc in loop.initial_locations()]
    if len(initial) != 1:
        start = "start"
        while start in names.values():
            start = "_" + start
    events: dict[str, None] = {}
    edges: dict[ExportEdge, None] = {}
    for loc in locations:
        for edge in loop.edges(loc):
            event = _event(edge)
            events.setdefault(event, None)
            what = edge.kind + (" (inappropriate)" if edge.inappropriate else "")
            if edge.ghost_created:
                what += ", ghost created"
            exported = ExportEdge(
                names[loc], names[edge.target], event,
                tuple((clock_ids[c], ticks) for c, ticks in edge.guard),
                tuple(clock_ids[c] for c in edge.resets),
                f"{edge.transition}: {what}",
            )
            edges.setdefault(exported, None)
    if start is not None:
        events.setdefault("start", None)
    invariants = {
        names[loc]: tuple((clock_ids[c], ticks) for c, ticks in loop.invariant(loc)) for loc in locations
    }
    constants = [(ticks, clock) for edge in edges for clock, ticks in edge.guard]
    constants += [(ticks, clock) for bounds in invariants.values() for clock, ticks in bounds]
    largest, clock = max(constants, default=(0, "0"))
    if largest > MAX_CONSTANT:
        k = clock_ids.index(clock)
        raise constant_too_large(plan, loop, largest, loop.clocked[k - 1] if 1 <= k <= len(loop.clocked) else None)
    ambiguous = tuple(names[loc] for loc in locations if loc[0] is not None and loop.ambiguity(loc) is not None)
    violating = tuple(names[loc] for loc in locations if loop.is_violation(loc))
    base = plan.domain.name or Path(str(plan.path)).stem
    return Layout(
        loop=loop,
        name=identifier("circa_" + base),
        clocks=tuple(clock_ids[1:]),
        locations=tuple((names[loc], loc) for loc in locations),
        initial=tuple(initial),
        invariants=invariants,
        violating=violating,
        ambiguous=ambiguous,
        events=tuple(events),
        edges=tuple(edges),
        start=start,
    )
