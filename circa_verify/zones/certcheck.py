"""Check a zone-engine certificate without search (SEMANTICS.md section 5).

The evidence (:mod:`.evidence`) states symbolic states ``(world state,
pending ghost, zone)`` over the logical clocks of section 3. It is an
inductive invariant, hence a proof of safety, iff

1. every initial state, with all clocks 0 and time let pass within the
   invariant, lies in one stated zone of its location;
2. for every stated zone and every section 3 edge out of its location, the
   exact successor (guard, ``z := y``, resets, target invariant, delay; no
   extrapolation) is empty or lies in one stated zone of the target;
3. no stated state, and no non-empty successor, is at FAILURE or at an
   ambiguous state.

Every field is checked: the evidence carries exactly ``format``,
``semantics`` (section 3), ``clocks`` and ``response`` (the plan's), and
``symbolic_states``, each exactly ``state`` (every feature), ``ghost`` and
``zone``, whose rows must be the zone's canonical bounds (every finite bound
of the closed zone, each once, ``clock >= 0`` left implicit), each zone
stated once. What the zones claim is the three conditions above, nothing
more: the engine stores extrapolated zones, larger than the exact reachable
ones, so a zone that is larger still but keeps the set inductive and safe
is a true statement (``tests/test_check_mutations.py`` tightens bounds).

This module shares no code with the engine's search or with
:mod:`circa_verify.semantics.closedloop`: edges come from :mod:`.reference` (the
deliberate second copy of section 3, tested against the one home in
``tests/test_closedloop.py``), zones are
the exact-rational :class:`.qdbm.QZone`, and ``R`` is recomputed with
:func:`circa_verify.semantics.bounds.response_bounds`.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from ..language.times import parse_exact_text
from ..semantics.bounds import response_bounds
from ..language.model import Plan
from ..semantics.world import World
from .qdbm import QZone
from .reference import invariant_bounds, logical_clocks, successors

__all__ = ["check_zone_certificate", "zone_certificate_summary", "FORMAT"]

FORMAT = "circa-verify zone invariant 1"
#: the semantics a zone invariant is stated over
SEMANTICS = "SEMANTICS.md section 3"


class _Invalid(Exception):
    pass


def _evidence(cert: Any) -> dict:
    if not isinstance(cert, dict):
        raise _Invalid("the certificate is not a JSON object")
    if "engine" in cert and cert["engine"] != "zone":
        raise _Invalid(f"the certificate is for the {cert['engine']!r} engine, not 'zone'")
    evidence = cert.get("evidence", cert)
    if not isinstance(evidence, dict) or evidence.get("format") != FORMAT:
        raise _Invalid(f"the evidence is not a zone invariant (format {FORMAT!r})")
    _fields(evidence, "the evidence", ("format", "semantics", "clocks", "response", "symbolic_states"))
    if evidence["semantics"] != SEMANTICS:
        raise _Invalid(f"the evidence: `semantics` is {evidence['semantics']!r}, but a zone invariant is over "
                       f"{SEMANTICS!r}")
    return evidence


def _fields(entry: dict, where: str, names: tuple[str, ...]) -> None:
    """Exactly these fields: a missing or unknown one is named (a valid
    certificate says nothing the checker has not recomputed)."""
    missing = [name for name in names if name not in entry]
    if missing:
        raise _Invalid(f"{where} has no field '{missing[0]}'")
    unknown = sorted(set(entry) - set(names))
    if unknown:
        raise _Invalid(f"{where} has the unknown field '{unknown[0]}'")


def _time(text: Any, where: str) -> Fraction:
    """A time of the evidence, in the one exact JSON form of :mod:`circa_verify.language.times`."""
    try:
        return parse_exact_text(text)
    except ValueError as error:
        raise _Invalid(f"{where}: {error}") from None


def _apply_invariant(zone: QZone, index: dict[str, int], bounds) -> bool:
    for name, limit in bounds:
        if not zone.constrain(index[name], 0, limit):
            return False
    return True


def check_zone_certificate(cert: dict, plan: Plan) -> str | None:
    """None if ``cert`` proves ``plan`` safe under section 3, else the first
    failing condition, in words."""
    return zone_certificate_summary(cert, plan)[0]


def zone_certificate_summary(cert: dict, plan: Plan) -> tuple[str | None, str]:
    """As :func:`check_zone_certificate`, with what was checked, in words."""
    try:
        counts = _check(cert, plan)
    except _Invalid as failure:
        return str(failure), ""
    return None, (f"{counts['zones']} symbolic states at {counts['locations']} locations, "
                  f"{counts['initial']} initial states and {counts['successors']} successors checked")


def _check(cert: dict, plan: Plan) -> dict[str, int]:
    evidence = _evidence(cert)
    if plan.rules is None:
        raise _Invalid("the plan has no controller")
    world = World(plan.domain, plan.rules)
    response = response_bounds(plan)
    clocks = logical_clocks(plan.domain, bool(plan.rules))
    if evidence.get("clocks") != clocks:
        raise _Invalid(f"the certificate's clocks {evidence.get('clocks')} are not the plan's {clocks}")
    stated_response = evidence.get("response")
    if not isinstance(stated_response, list):
        raise _Invalid(f"the stated response bounds {stated_response!r} are not a list")
    if [_time(r, "response") for r in stated_response] != list(response):
        raise _Invalid(f"stale: the certificate assumes R = {stated_response}, the plan gives "
                       f"{[str(r) for r in response]}")
    index = {"0": 0} | {name: k + 1 for k, name in enumerate(clocks)}
    names = ["0"] + list(clocks)
    n = len(clocks)
    rules = len(plan.rules)
    states = evidence.get("symbolic_states")
    if not isinstance(states, list):
        raise _Invalid("the evidence has no list of symbolic states")
    stated: dict[tuple, list[QZone]] = {}
    for number, entry in enumerate(states):
        where = f"symbolic state {number}"
        if not isinstance(entry, dict):
            raise _Invalid(f"{where} is not an object")
        _fields(entry, where, ("state", "ghost", "zone"))
        assignment = entry.get("state")
        if not isinstance(assignment, dict) or set(assignment) != set(world.names):
            raise _Invalid(f"{where}: the state must assign every feature ({', '.join(world.names)})")
        try:
            state = world.encode(assignment)
        except KeyError as error:
            raise _Invalid(f"{where}: unknown value {error}") from None
        ghost = entry.get("ghost")
        if ghost is not None and (not isinstance(ghost, int) or isinstance(ghost, bool) or not 0 <= ghost < rules):
            raise _Invalid(f"{where}: ghost {ghost!r} is not a rule index")
        if world.ambiguity(state) is not None:
            a, b = world.ambiguity(state)
            raise _Invalid(f"{where} is at {world.describe(state)}, where rules {a} and {b} are ambiguous")
        constraints = []
        rows = entry.get("zone")
        if not isinstance(rows, list):
            raise _Invalid(f"{where}: no zone")
        for row in rows:
            if not (isinstance(row, list) and len(row) == 4 and row[0] in index and row[1] in index
                    and row[2] in ("<=", "<")):
                raise _Invalid(f"{where}: malformed bound {row!r}")
            constraints.append((index[row[0]], index[row[1]], _time(row[3], where), row[2] == "<"))
        zone = QZone.from_constraints(n, constraints)
        if zone.is_empty():
            raise _Invalid(f"{where}: the zone is empty")
        # the rows are the zone's canonical bounds, as the writer states them
        # (every finite bound of the closed zone, clock >= 0 implicit): a
        # number that is not the tight bound is false
        canonical = [[names[i], names[j], "<" if strict else "<=", str(value)] for i, j, value, strict in zone.entries()
                     if not (i == 0 and value == 0 and not strict)]
        if rows != canonical:
            twice = next((row for k, row in enumerate(rows) if row in rows[:k]), None)
            if twice is not None:
                raise _Invalid(f"{where}: the zone's bound {twice} is stated twice")
            wrong = next((row for row in rows if row not in canonical), None)
            if wrong is not None:
                raise _Invalid(f"{where}: the zone's bound {wrong} is not a tight bound of the zone its rows state")
            lacking = next(row for row in canonical if row not in rows)
            raise _Invalid(f"{where}: the zone's bounds leave out {lacking}, a tight bound of the zone they state")
        key = (state, ghost)
        if any(other.includes(zone) and zone.includes(other) for other in stated.get(key, ())):
            raise _Invalid(f"{where}: the same zone of {world.describe(state)} is stated twice")
        stated.setdefault(key, []).append(zone)

    def covered(key, zone: QZone) -> bool:
        return any(candidate.includes(zone) for candidate in stated.get(key, ()))

    counts = {"zones": len(states), "locations": len(stated), "initial": 0, "successors": 0}
    # 1. initial states
    for state in world.initial_states():
        counts["initial"] += 1
        if world.ambiguity(state) is not None:
            a, b = world.ambiguity(state)
            raise _Invalid(f"the initial state {world.describe(state)} is ambiguous (rules {a} and {b})")
        zone = QZone.zero(n)
        bounds = invariant_bounds(world, response, state, None)
        if not _apply_invariant(zone, index, bounds):
            raise _Invalid(f"the initial state {world.describe(state)} violates its invariant at time 0")
        zone.up()
        _apply_invariant(zone, index, bounds)
        if not covered((state, None), zone):
            raise _Invalid(f"the initial state {world.describe(state)} (all clocks 0) is not covered by a stated zone")
    # 2-3. every successor of every stated zone
    for (state, ghost), zones in stated.items():
        source_bounds = invariant_bounds(world, response, state, ghost)
        for number, source in enumerate(zones):
            for step in successors(world, state, ghost):
                zone = source.copy()
                if not _apply_invariant(zone, index, source_bounds):
                    break
                if step.guard is not None and not zone.constrain(0, index[step.guard[0]], -step.guard[1]):
                    continue
                where = (f"{step.kind} {step.transition} from {world.describe(state)}"
                         + (f" (ghost of rule {ghost} pending)" if ghost is not None else ""))
                if step.target is None:
                    raise _Invalid(f"{where} reaches FAILURE from a stated zone")
                if step.copy_z:
                    zone.copy_clock(index["z"], index["y"])
                for name in sorted(step.resets):
                    zone.reset(index[name])
                target_bounds = invariant_bounds(world, response, step.target, step.ghost)
                if not _apply_invariant(zone, index, target_bounds):
                    continue
                if world.ambiguity(step.target) is not None:
                    raise _Invalid(f"{where} reaches the ambiguous state {world.describe(step.target)}")
                zone.up()
                _apply_invariant(zone, index, target_bounds)
                counts["successors"] += 1
                if not covered((step.target, step.ghost), zone):
                    raise _Invalid(f"{where} to {world.describe(step.target)}"
                                   + (f" (ghost of rule {step.ghost})" if step.ghost is not None else "")
                                   + " leaves the stated zones")
    return counts
