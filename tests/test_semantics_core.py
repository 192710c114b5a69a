"""The definitions of SEMANTICS.md section 4 (:mod:`circa_verify.semantics.definitions`)
read the same on every representation, and the certificate checker's own
re-derivation agrees with them.

1. On random small domains and controllers, explicit states
   (:class:`~circa_verify.semantics.regions.StateRegions`), single-state and
   random feature cubes (:class:`~circa_verify.semantics.regions.CubeRegions`)
   and BDD node sets (:class:`~circa_verify.latency.loop.SymbolicRegions`)
   give the same ``D_max``, possibly / necessarily enabled and arcs; the
   latency engine's bulk forms (``D_max`` by value, the image of a node set
   under every arc, the nodes with an arc to FAILURE) equal the per-node
   definitions, and so are its arc count and its witness's predecessor
   search on the least fixpoint.
2. The certificate checker (:mod:`circa_verify.certify.checker`), which
   re-derives ``R``, ``D_max`` and the ``L_min`` constraints on purpose,
   agrees with the core on the finest plan graph: the same ``R``, the same
   ``D_max`` at every node (a wrong one is rejected, naming the core's
   value), and every ``L_min`` the core computes is accepted and is the
   largest the checker allows.
"""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from circa_verify.certify.certificate import latency_evidence
from circa_verify.certify.checker import _Invalid, _check_plan_graph, _responses
from circa_verify.latency.evidence import arc_count
from circa_verify.latency.loop import GHOST, Loop, ghost_value
from circa_verify.latency.timed import least_fixpoint
from circa_verify.latency.witness import _predecessor_sets
from circa_verify.semantics.bounds import response_bounds
from circa_verify.semantics.definitions import (necessarily_enabled, node_arcs, node_dwell, node_weight,
                                                plan_dwell_terms, possibly_enabled, weight_needed)
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.semantics.regions import CubeRegions, StateRegions
from circa_verify.semantics.world import World
from circa_verify.symbolic import available_backends

sys.path.insert(0, str(Path(__file__).parent))
import random_plans  # noqa: E402

BACKENDS = available_backends()
TIMES = [Fraction(1, 2), Fraction(1), Fraction(2), Fraction(3), Fraction(5), Fraction(8), Fraction(12)]
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def plans():
    return random_plans.plans(times=TIMES, wcets=TIMES[:3])


def controlled(plan):
    return plan.rules is not None and len(plan.rules) > 0


def _node_set(loop: Loop, world: World, state, ghost):
    values = dict(world.decode(state))
    values[GHOST] = ghost_value(ghost)
    return loop.space.state(values)


def _as_nodes(loop: Loop, world: World, region) -> set:
    """A BDD node set as ``(state, ghost)`` pairs."""
    names = [f.name for f in world.features]
    return {(world.encode({n: node[n] for n in names}), None if node[GHOST] == "none" else int(node[GHOST]))
            for node in loop.space.iter_states(region)}


def _arc_key(arc, nodes):
    return (arc.transition, arc.kind, arc.why, None if arc.image is None else frozenset(nodes), arc.ghost)


@SETTINGS
@given(plans())
def test_three_representations_read_a_single_node_alike(plan):
    if not controlled(plan):
        return
    world = World(plan.domain, plan.rules)
    response = response_bounds(plan)
    terms = plan_dwell_terms(plan.domain, [r.action for r in plan.rules], response)
    states = StateRegions(world)
    cubes = CubeRegions(plan.domain, plan.rules)
    everything = lambda t: True  # noqa: E731
    for backend in BACKENDS:
        loop = Loop(plan, backend)
        symbolic = loop.regions
        for state in world.all_states():
            rule = world.rule_of(state)
            cube = cubes.of_state(state)
            for ghost in [None] + list(range(len(plan.rules))):
                node = _node_set(loop, world, state, ghost)
                for t in plan.domain.transitions:
                    readings = {possibly_enabled(states, state, t), possibly_enabled(cubes, cube, t),
                                possibly_enabled(symbolic, node, t), necessarily_enabled(states, state, t),
                                necessarily_enabled(cubes, cube, t), necessarily_enabled(symbolic, node, t)}
                    assert len(readings) == 1, (t.name, state, ghost)
                dwell = node_dwell(states, state, terms, rule, ghost)
                assert node_dwell(cubes, cube, terms, rule, ghost) == dwell
                assert node_dwell(symbolic, node, loop.dwell_terms, rule, ghost) == dwell
                assert loop.dwell_of(state, ghost) == dwell
                # D_max by value (the latency engine's bulk form) is the per-node one
                by_value = [d for d, part in loop.dwell_classes if loop.space.subset(node, part)]
                if loop.space.subset(node, loop.infinite):
                    by_value.append(None)
                assert by_value == [dwell[0]], (state, ghost)
                common = (plan.domain.nonvolitional, world.action_of, everything)
                explicit = {_arc_key(a, [] if a.image is None else [(a.image, a.ghost)])
                            for a in node_arcs(states, state, rule, ghost, *common)}
                with_cubes = {_arc_key(a, [] if a.image is None else [(tuple(m.bit_length() - 1 for m in a.image),
                                                                        a.ghost)])
                              for a in node_arcs(cubes, cube, rule, ghost, *common)}
                bdd_arcs = list(node_arcs(symbolic, node, rule, ghost, *common))
                with_bdds = {_arc_key(a, [] if a.image is None else _as_nodes(loop, world, a.image))
                             for a in bdd_arcs}
                assert explicit == with_cubes == with_bdds, (state, ghost)
                # the engine's image of a node set under every arc is the union of the core's arcs
                full = {t.name: loop.pre[t.name] for t in loop.timed}
                post = loop.post(node, full)
                expected = set()
                for a in bdd_arcs:
                    if a.image is not None:
                        expected |= _as_nodes(loop, world, a.image)
                assert _as_nodes(loop, world, post) == expected, (state, ghost)
                # and its nodes with an arc to FAILURE are the core's
                failing = any(a.image is None for a in bdd_arcs) or world.ambiguity(state) is not None
                assert (not loop.space.is_empty(loop.bad(node, full))) == failing, (state, ghost)


@st.composite
def plan_and_cubes(draw):
    plan = draw(plans())
    masks = []
    for _ in range(4):
        masks.append(tuple(draw(st.integers(1, (1 << len(f.values)) - 1)) for f in plan.domain.features))
    return plan, masks


@SETTINGS
@given(plan_and_cubes())
def test_cubes_and_bdds_read_a_coarse_node_alike(case):
    """Several states per node: possibly / necessarily enabled, D_max and the
    arcs' images (ghost-created images aside: a cube cannot hold them)."""
    plan, masks = case
    if not controlled(plan):
        return
    world = World(plan.domain, plan.rules)
    cubes = CubeRegions(plan.domain, plan.rules)
    everything = lambda t: True  # noqa: E731
    for backend in BACKENDS:
        loop = Loop(plan, backend)
        sp = loop.space
        for cube in masks:
            members = list(cubes.states(cube))
            for ghost in [None] + list(range(len(plan.rules))):
                region = sp.empty
                for s in members:
                    region = sp.union(region, _node_set(loop, world, s, ghost))
                for t in plan.domain.transitions:
                    assert possibly_enabled(cubes, cube, t) == possibly_enabled(loop.regions, region, t) \
                        == any(world.enabled(t, s) for s in members)
                    assert necessarily_enabled(cubes, cube, t) == necessarily_enabled(loop.regions, region, t) \
                        == all(world.enabled(t, s) for s in members)
                for rule in [None] + list(range(len(plan.rules))):
                    assert node_dwell(cubes, cube, loop.dwell_terms, rule, ghost) == \
                        node_dwell(loop.regions, region, loop.dwell_terms, rule, ghost)
                    common = (plan.domain.nonvolitional, world.action_of, everything)
                    from_cubes = {_arc_key(a, [] if a.image is None else
                                           [(s, a.ghost) for s in cubes.states(a.image)])
                                  for a in node_arcs(cubes, cube, rule, ghost, *common) if a.why != "ghost-created"}
                    from_bdds = {_arc_key(a, [] if a.image is None else _as_nodes(loop, world, a.image))
                                 for a in node_arcs(loop.regions, region, rule, ghost, *common)
                                 if a.why != "ghost-created"}
                    assert from_cubes == from_bdds


@SETTINGS
@given(plans())
def test_the_latency_engine_counts_and_reads_back_the_core_arcs_of_its_fixpoint(plan):
    """On the least fixpoint's reached nodes, the engine's arc count and its
    witness's predecessor search (the arcs read backwards) are those of the
    per-node arcs of the core."""
    if not controlled(plan):
        return
    world = World(plan.domain, plan.rules)
    for backend in BACKENDS:
        loop = Loop(plan, backend)
        sp = loop.space
        fix = least_fixpoint(loop)
        reached = [dict(n) for n in sp.iter_states(fix.reached)]

        def key(node):
            return (world.encode({f.name: node[f.name] for f in world.features}),
                    None if node[GHOST] == "none" else int(node[GHOST]))

        expected_count = 0
        into: dict = {key(n): set() for n in reached}
        for node in reached:
            single = sp.state(node)
            state, ghost = key(node)

            def allowed(t, single=single):
                return t.dmin == 0 or sp.subset(single, fix.unpreempted[t.name])
            for arc in node_arcs(loop.regions, single, world.rule_of(state), ghost, plan.domain.nonvolitional,
                                 world.action_of, allowed):
                expected_count += 1
                if arc.image is None:
                    continue
                for target in _as_nodes(loop, world, arc.image):
                    into[target].add(((state, ghost), (arc.transition, arc.kind, arc.why)))
        assert arc_count(loop, fix) == expected_count
        for node in reached:
            found = {(key(p), label) for part, label in _predecessor_sets(loop, fix, node, fix.reached)
                     for p in sp.iter_states(part)}
            assert found == into[key(node)], node


_TIME = st.fractions(min_value=0, max_value=20, max_denominator=6)


@settings(max_examples=300, deadline=None)
@given(st.one_of(st.none(), _TIME), st.lists(st.one_of(st.none(), _TIME), max_size=3), _TIME)
def test_the_threshold_form_of_the_weight_is_the_weight(dwell, predecessors, level):
    """``W >= level`` read through :func:`weight_needed` (as the symbolic
    weight sets read it) is :func:`node_weight` compared with ``level``."""
    weight = node_weight(dwell, predecessors)
    direct = weight is None or weight >= level
    needed = weight_needed(dwell, level)
    best = None if any(w is None for w in predecessors) else max(predecessors, default=Fraction(0))
    threshold = needed is None or best is None or best >= needed
    assert direct == threshold


# -- the certificate checker's re-derivation against the core ---------------------------

def _checker_verdict(plan, evidence) -> str:
    try:
        return "ok: " + _check_plan_graph(plan, evidence, _responses(plan))
    except _Invalid as failure:
        return str(failure)


def _check_ready(plan):
    """The finest graph's evidence, FAILURE arcs dropped (the checker then
    fails only at the image coverage it checks last), or None when a node
    is ambiguous (the checker stops there first)."""
    graph = explicit_plan_graph(plan)
    if any(n.ambiguous is not None for n in graph.nodes) or len(graph.nodes) > 40:
        return graph, None
    evidence = latency_evidence(graph)
    evidence["arcs"] = [a for a in evidence["arcs"] if a["target"] is not None]
    return graph, evidence


def _not_about_bounds(message: str) -> bool:
    return message.startswith("ok: ") or "D_max" not in message and "L_min" not in message and "preemption" not in message


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plans())
def test_the_checker_rederives_the_response_bounds_and_dwells_of_the_core(plan):
    if not controlled(plan):
        return
    assert _responses(plan) == list(response_bounds(plan))
    graph, evidence = _check_ready(plan)
    if evidence is None:
        return
    assert _not_about_bounds(_checker_verdict(plan, evidence))
    for node in graph.nodes[:12]:
        wrong = Fraction(1, 7) if node.dmax is None else node.dmax + Fraction(1, 7)
        evidence["nodes"][node.id]["dmax"] = str(wrong)
        message = _checker_verdict(plan, evidence)
        evidence["nodes"][node.id]["dmax"] = None if node.dmax is None else str(node.dmax)
        gives = "inf" if node.dmax is None else str(node.dmax)
        assert message == (f"node {node.id}: the certificate says D_max = {wrong}, the definition gives {gives}")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_plans.plans(times=TIMES, wcets=TIMES[:3], need_temporal=True))
def test_the_checker_allows_the_core_lmin_and_nothing_larger(plan):
    if not controlled(plan):
        return
    graph, evidence = _check_ready(plan)
    if evidence is None:
        return
    assert _not_about_bounds(_checker_verdict(plan, evidence))
    epsilon = Fraction(1, 10**6)
    for k, bound in enumerate(evidence["bounds"][:12]):
        stated = bound["lmin"]
        bound["lmin"] = str(Fraction(stated) + epsilon)
        message = _checker_verdict(plan, evidence)
        bound["lmin"] = stated
        assert "L_min" in message and "not <" not in message, (bound, message)
