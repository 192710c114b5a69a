"""The closed loop (circa_verify.semantics.closedloop) against SEMANTICS.md section 3.

The construction is checked edge by edge against the plain re-derivation in
circa_verify.zones.reference (logical clocks y and z with the copy z := y),
through the clock-role mapping of the swap: the swapped episode clocks must
carry exactly the values the logical clocks would.
"""

from __future__ import annotations

from collections import Counter
from fractions import Fraction
from pathlib import Path

import pytest

from circa_verify.semantics.closedloop import FAILURE_LOCATION, build_closed_loop
from circa_verify.language.plan import load_plan
from circa_verify.zones.reference import successors

from casebook import CASES, ZONE

PLANS = sorted(ZONE)  # the plans with a zone verdict in tests/cases/expected.yaml


def logical_edge(loop, edge):
    """An edge of the closed loop in the vocabulary of reference.Step."""
    names = loop.clock_names
    target_state, target_ghost, target_role = edge.target
    source_state, source_ghost, source_role = edge.source
    resets = {names[c] for c in edge.resets if names[c].startswith("x(")}
    if target_state is not None and loop.episode is not None:
        y_target = loop.y_clock(edge.target)
        z_target = loop.z_clock(edge.target)
        if y_target in edge.resets:
            resets.add("y")
        if target_ghost is not None:
            assert z_target not in edge.resets, "z is never reset, only inherited from y"
        if edge.ghost_created:
            # z' must be the old y: the physical clock that played y now plays z
            assert z_target == loop.y_clock(edge.source)
            assert y_target in edge.resets
        elif "y" not in resets:
            assert y_target == loop.y_clock(edge.source), "y keeps running: same physical clock"
        if target_ghost is not None and not edge.ghost_created:
            assert z_target == loop.z_clock(edge.source), "a kept ghost keeps its z"
    return (edge.kind, edge.transition, target_state, target_ghost, edge.ghost_created, frozenset(resets),
            edge.inappropriate)


def reference_edge(step):
    return (step.kind, step.transition, step.target, step.ghost, step.copy_z, step.resets, step.inappropriate)


@pytest.mark.parametrize("name", PLANS)
def test_edges_are_those_of_section_3(name, case):
    plan = case(name)
    loop = build_closed_loop(plan)
    locations = loop.reachable_locations()
    assert FAILURE_LOCATION in locations or all(not e.to_failure for l in locations for e in loop.edges(l))
    for location in locations:
        state, ghost, _ = location
        if state is None:
            assert loop.edges(location) == ()
            continue
        ours = Counter(logical_edge(loop, e) for e in loop.edges(location))
        theirs = Counter(reference_edge(s) for s in successors(loop.world, state, ghost))
        assert ours == theirs, loop.describe(location)


@pytest.mark.parametrize("name", PLANS)
def test_invariants_are_those_of_section_3(name):
    from circa_verify.zones.reference import invariant_bounds

    plan = load_plan(CASES / name)
    loop = build_closed_loop(plan)
    for location in loop.reachable_locations():
        state, ghost, _ = location
        ours = set()
        for clock, ticks in loop.invariant(location):
            label = loop.clock_names[clock]
            if clock == loop.y_clock(location):
                label = "y"
            elif clock == loop.z_clock(location):
                label = "z"
            ours.add((label, loop.seconds(ticks)))
        assert ours == set(invariant_bounds(loop.world, loop.response, state, ghost))


def test_self_loop_action_is_an_edge_that_restarts_the_episode_only():
    loop = build_closed_loop(load_plan(CASES / "selfloop.yaml"))
    lit = loop.world.encode({"light": "T"})
    edges = [e for e in loop.edges((lit, None, 0)) if e.kind == "action"]
    assert len(edges) == 1
    (edge,) = edges
    assert edge.target == (lit, None, 0)
    # the burn-out clock is not restarted: burn-out stays enabled across the self-loop
    assert loop.clock_of["burn-out"] not in edge.resets
    assert loop.y_clock(edge.target) in edge.resets


def test_leaving_a_rule_region_creates_a_ghost_with_the_old_episode_clock():
    loop = build_closed_loop(load_plan(CASES / "ghost.yaml"))
    on = loop.world.encode({"light": "T"})
    off = loop.world.encode({"light": "nil"})
    flicker = [e for e in loop.edges((on, None, 0)) if e.transition == "light-flickers-off"]
    assert {e.target for e in flicker} == {(off, None, 0), (off, 0, 1)}
    ghostly = next(e for e in flicker if e.ghost_created)
    assert loop.z_clock(ghostly.target) == loop.y_clock((on, None, 0))
    # the ghost lands in light=nil, where switch-off's precondition is false
    landing = [e for e in loop.edges((off, 0, 1)) if e.kind == "ghost"]
    assert len(landing) == 1 and landing[0].inappropriate and landing[0].to_failure
    # no current action while the ghost is pending
    assert not [e for e in loop.edges((off, 0, 1)) if e.kind == "action"]


def test_times_are_scaled_to_whole_ticks():
    loop = build_closed_loop(load_plan(CASES / "emergency-tight.yaml"))
    assert loop.scale == 1000
    assert loop.ticks(Fraction(29999, 1000)) == 29999
    assert loop.seconds(30000) == 30
    x = loop.clock_of["emergency-failure"]
    lit = loop.world.encode({"emergency": "T", "part-in-gripper": "nil", "robot-position": "over-button"})
    failing = [e for e in loop.edges((lit, None, 0)) if e.to_failure]
    assert [e.guard for e in failing] == [((x, 30000),)]
    assert (loop.y_clock((lit, None, 0)), 29999) in loop.invariant((lit, None, 0))


def test_reliable_temporal_has_an_invariant_and_the_response_bound_is_R():
    loop = build_closed_loop(load_plan(CASES / "iru.yaml"))
    warming = loop.world.encode({"iru": "warming", "phase": "cruise"})
    inv = dict(loop.invariant((warming, None, 0)))
    assert inv[loop.clock_of["iru-warms"]] == loop.ticks(Fraction(8))
    off = loop.world.encode({"iru": "off", "phase": "cruise"})
    assert dict(loop.invariant((off, None, 0)))[loop.y_clock((off, None, 0))] == loop.ticks(Fraction(2))


def canonical_edge(loop, move):
    """A canonical move (roles fixed, issue 13 item 2) in the vocabulary of logical_edge."""
    (target_state, target_ghost, _), guard, resets, copy = move
    names = loop.clock_names
    logical = {names[c] for c in resets if names[c].startswith("x(")}
    if loop.episode is not None and loop.episode[0] in resets:
        logical.add("y")
    assert loop.episode is None or loop.episode[1] not in resets, "z is only ever copied from y"
    return target_state, target_ghost, copy, frozenset(logical), guard


@pytest.mark.parametrize("name", PLANS)
def test_canonical_moves_are_the_edges_of_every_role_in_the_same_order(name, case):
    """The zone engine reads canonical_moves and rebuilds a counterexample's
    edges by index from edges(): both must list the same steps in the same
    order, with the same guards and the same logical resets, for both roles."""
    loop = build_closed_loop(case(name))
    for location in loop.reachable_locations():
        state, ghost, _ = location
        if state is None:
            continue
        moves = loop.canonical_moves(state, ghost)
        edges = loop.edges(location)
        assert len(moves) == len(edges)
        for move, edge in zip(moves, edges):
            _, _, target_state, target_ghost, created, resets, _ = logical_edge(loop, edge)
            assert canonical_edge(loop, move) == (target_state, target_ghost, created, resets, edge.guard)
