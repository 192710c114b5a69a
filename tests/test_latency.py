"""The latency engine against SEMANTICS.md section 4.

Every latency expectation of the conformance table, on every installed BDD
backend, with and without the coarse pass; the counterexamples replay on the
explicit finest plan graph (a path of arcs from an initial node, ending in
the violated inequality with both sides as the graph states them); a small
scaling family agrees with the obviously-correct reference.
"""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

import pytest

import circa_verify.latency.timed as latency_timed
from circa_verify.language.families import load_member
from circa_verify.latency.coarse import coarse_pass
from circa_verify.latency.engine import verify_latency
from circa_verify.latency.loop import Loop
from circa_verify.language.plan import load_plan
from circa_verify.semantics.plangraph import PlanGraph, explicit_plan_graph
from circa_verify.results import Trace
from circa_verify.symbolic import available_backends

sys.path.insert(0, str(Path(__file__).parent))
from reference_latency import reference_verdict  # noqa: E402
from casebook import CASES as DATA, LATENCY  # noqa: E402

BACKENDS = available_backends()

#: the latency column of the conformance table (tests/cases/expected.yaml,
#: SEMANTICS.md by hand): plan -> verified?
EXPECTED = {name: verdict == "verified" for name, verdict in LATENCY.items()}


def replay(graph: PlanGraph, trace: Trace) -> None:
    """Fail unless ``trace`` is a path of arcs of ``graph`` from an initial
    node that ends where the trace's reason says."""
    node = graph.find(trace.initial, None)
    assert node is not None and node.initial, "the trace does not start in an initial node"
    for k, step in enumerate(trace.steps):
        if step.state is None:
            assert k == len(trace.steps) - 1, "FAILURE before the end of the trace"
            arcs = [a for a in graph.arcs_from(node.id) if a.target is None and a.transition == step.transition]
            assert arcs, f"no arc {step.transition} to FAILURE from node {node.id}"
            break
        # a pending ghost is named by its action: any rule of that action
        ghosts = [None] if step.ghost is None else [i for i, a in enumerate(graph.rule_actions) if a == step.ghost]
        candidates = [graph.find(step.state, g) for g in ghosts]
        candidates = [c for c in candidates if c is not None and any(
            a.target == c.id and a.transition == step.transition and a.kind == step.kind
            for a in graph.arcs_from(node.id))]
        assert candidates, f"step {k + 1} leaves the plan graph"
        following = candidates[0]
        arcs = [a for a in graph.arcs_from(node.id)
                if a.target == following.id and a.transition == step.transition and a.kind == step.kind]
        assert arcs, f"step {k + 1}: no arc {step.transition} ({step.kind}) from node {node.id} to {following.id}"
        node = following
    reason = trace.reason
    if reason.kind == "missed-preemption":
        bound = graph.bound(reason.transition, node.id)
        if bound is None:  # an event (dmin 0) to failure: L_min is 0
            assert reason.right == 0
        else:
            assert not bound.preempted
            assert bound.lmin == reason.right and bound.dmax == reason.left
        assert reason.left == node.dmax
    elif reason.kind == "ambiguous":
        assert node.ambiguous is not None
    elif reason.kind == "inappropriate-action":
        assert any(a.target is None and a.why == "inappropriate" for a in graph.arcs_from(node.id))


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("coarse", [True, False])
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_conformance_verdicts(name, backend, coarse):
    plan = load_plan(str(DATA / name))
    verdict = verify_latency(plan, backend=backend, coarse=coarse)
    assert verdict.engine == "latency"
    assert verdict.verified is EXPECTED[name]
    assert (verdict.trace is None) is verdict.verified
    for key in ("nodes", "arcs", "refinements", "seconds"):
        assert key in verdict.stats
    if not verdict.verified:
        replay(explicit_plan_graph(plan), verdict.trace)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_explicit_graph_and_reference_agree_with_the_table(name):
    plan = load_plan(str(DATA / name))
    assert explicit_plan_graph(plan).verified is EXPECTED[name]
    assert reference_verdict(plan)[0] is EXPECTED[name]


def reasons(name: str):
    verdict = verify_latency(load_plan(str(DATA / name)))
    assert verdict.trace is not None
    return verdict.trace.reason


def test_tie_is_not_a_preemption():
    reason = reasons("emergency-tie.yaml")
    assert reason.kind == "missed-preemption"
    assert reason.message == "R(push-emergency-button) = 30 s is not < L_min(emergency-failure) = 30 s"
    assert (reason.left, reason.right) == (Fraction(30), Fraction(30))


def test_fig2_has_no_rule_where_the_light_is_on_and_the_gripper_full():
    verdict = verify_latency(load_plan(str(DATA / "fig2.yaml")))
    assert dict(verdict.trace.initial)["part-in-gripper"] == "T"
    assert verdict.trace.reason.message == \
        "D_max = inf (no rule applies) is not < L_min(emergency-failure) = 30 s"


def test_ghost_lands_where_its_precondition_is_false():
    verdict = verify_latency(load_plan(str(DATA / "ghost.yaml")))
    steps = verdict.trace.steps
    assert [s.kind for s in steps] == ["event", "event", "ghost"]
    assert steps[1].ghost == "switch-off" and steps[-1].state is None
    reason = verdict.trace.reason
    assert reason.kind == "inappropriate-action" and reason.precondition == "(light T)"


def test_ambiguous_rules_are_named_with_the_state():
    verdict = verify_latency(load_plan(str(DATA / "handover-ambiguous.yaml")))
    reason = verdict.trace.reason
    assert reason.kind == "ambiguous" and reason.rules == (0, 1)
    assert reason.message == "rules 0 (ack) and 1 (ack-a) both hold in alarm=T, mode=a"
    assert reference_verdict(load_plan(str(DATA / "handover-ambiguous.yaml")))[0] is False
    replay(explicit_plan_graph(load_plan(str(DATA / "handover-ambiguous.yaml"))), verdict.trace)


def test_selfloop_keeps_the_deadline_running():
    reason = reasons("selfloop.yaml")
    assert reason.transition == "burn-out" and reason.right == 0


def test_reliable_dwell_is_named_as_the_source():
    reason = reasons("iru-margin.yaml")
    assert reason.message == "dmax(iru-warms) = 8 s is not < L_min(lost-in-space) = 1.5 s"


def test_a_coarse_proof_needs_no_refinement_and_a_spurious_one_is_refined():
    emergency = verify_latency(load_plan(str(DATA / "emergency.yaml")))
    assert emergency.verified and emergency.stats["refinements"] == 0
    iru = verify_latency(load_plan(str(DATA / "iru.yaml")), evidence=True)
    # The coarse node (no rule) holds warming and ready at once: the reliable
    # warm-up is not necessarily enabled there, so only splitting it (as the
    # coarse counterexample points) proves it, still with coarse nodes.
    assert iru.verified and iru.stats["refinements"] >= 1
    assert iru.evidence.finest is False
    unrefined = verify_latency(load_plan(str(DATA / "handover-one-rule.yaml")))
    assert not unrefined.verified and unrefined.stats["refinements"] >= 1


def test_unknown_backend_is_named():
    with pytest.raises(ValueError, match="unknown BDD backend"):
        verify_latency(load_plan(str(DATA / "emergency.yaml")), backend="quantum")


@pytest.mark.parametrize("n,deadline", [(2, 9), (2, 10), (3, 20), (3, 21)])
def test_alarms_family_threshold_matches_the_reference(n, deadline):
    plan = load_member("alarms", n, deadline)
    expected = reference_verdict(plan)[0]
    assert expected is (deadline == (2 * n - 1) * (n + 1) + 1)
    for backend in BACKENDS:
        verdict = verify_latency(plan, backend=backend)
        assert verdict.verified is expected
        if not verdict.verified:
            replay(explicit_plan_graph(plan), verdict.trace)


def test_alarms_statistics_count_the_finest_graph():
    plan = load_member("alarms", 3, 21)
    verdict = verify_latency(plan, coarse=False)
    graph = explicit_plan_graph(plan)
    assert verdict.stats["nodes"] == len(graph.nodes)
    assert verdict.stats["arcs"] == len({(a.source, a.target, a.transition, a.kind) for a in graph.arcs})
    assert verdict.stats["reachable_states"] == 27


@pytest.mark.parametrize("explicit_nodes", [0, 50_000])
@pytest.mark.parametrize("deadline", ["0.08", "0.09", "9"])
def test_fine_grained_times_take_either_bound_computation(monkeypatch, explicit_nodes, deadline):
    """Many threshold sets (R = 30 ms against deadlines in seconds): the
    bounds on enumerated nodes and on threshold sets give the same verdict,
    the reference's."""
    monkeypatch.setattr(latency_timed, "EXPLICIT_NODES", explicit_nodes)
    plan = load_member("alarms", 2, deadline, wcet="0.01")
    expected = reference_verdict(plan)[0]
    verdict = verify_latency(plan, coarse=False)
    assert verdict.verified is expected
    assert verdict.stats["explicit_bounds"] > 0 if (explicit_nodes and deadline == "9") else True
    if not verdict.verified:
        replay(explicit_plan_graph(plan), verdict.trace)


@pytest.mark.parametrize("backend", BACKENDS)
def test_an_iteration_with_the_same_arcs_is_not_recomputed(backend):
    """The alarms' temporals only fail, so their preemption sets never change
    an arc: the coarse pass's untimed set is the first iteration's reached
    set, and the second iteration (its preemption sets changed) repeats the
    first one's reachability and bounds instead of computing them again."""
    loop = Loop(load_member("alarms", 3, 20), backend)
    assert loop.moving == ()
    coarse_pass(loop)
    fix = latency_timed.least_fixpoint(loop)
    assert fix.iterations == 2
    assert len(loop._reachable) == 1
    assert len(loop.bounds_cache) == len(loop.timed)
    assert fix.reached == loop.reachable({t.name: loop.space.empty for t in loop.timed}, "test")[1]
