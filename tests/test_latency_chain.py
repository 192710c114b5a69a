"""A latency counterexample told as one run (issue 14, item 3).

The steps of a missed preemption go along the chain of enabling
predecessors its ``L_min`` charges: every step of that chain is an arc of
the plan graph (replayed on the explicit finest graph, which shares no code
with the engine's BDD fixpoint), leaves a node enabling the threat by a
transition other than it, carries that node's ``D_max`` as its dwell, and
the dwells with ``dmin`` give exactly the ``L_min`` of the reason; every
number of the "Why" line is printed in the steps above it.
"""

from __future__ import annotations

import json
import sys
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

import circa_verify.latency.timed as timed
from circa_verify import api
from circa_verify.language.families import alarms_min_whole_deadline, load_member
from circa_verify.language.model import Plan
from circa_verify.language.times import format_time
from circa_verify.language.trace_json import trace_from_data, trace_to_data
from circa_verify.latency.engine import verify_latency
from circa_verify.reports.text import render_trace, render_verdict
from circa_verify.results import Trace
from circa_verify.semantics.plangraph import PlanGraph, explicit_plan_graph

sys.path.insert(0, str(Path(__file__).parent))
import random_plans  # noqa: E402
from test_latency import replay  # noqa: E402

HERE = Path(__file__).parent
ROOT = HERE.parent
TIMES = [Fraction(1, 2), Fraction(1), Fraction(2), Fraction(3), Fraction(5), Fraction(8), Fraction(12)]


def visited(graph: PlanGraph, trace: Trace) -> list:
    """The explicit graph's nodes the trace leaves, one per step (after
    :func:`test_latency.replay` has checked every step is an arc)."""
    node = graph.find(trace.initial, None)
    nodes = []
    for step in trace.steps:
        nodes.append(node)
        if step.state is None:
            break
        ghosts = [None] if step.ghost is None else [i for i, a in enumerate(graph.rule_actions) if a == step.ghost]
        node = next(c for c in (graph.find(step.state, g) for g in ghosts) if c is not None and any(
            a.target == c.id and a.transition == step.transition and a.kind == step.kind
            for a in graph.arcs_from(node.id)))
    return nodes


def assert_told_as_one_run(plan: Plan, trace: Trace, graph: PlanGraph) -> None:
    replay(graph, trace)
    reason = trace.reason
    if reason.kind != "missed-preemption":
        assert not any(s.dwell is not None or s.dwell_source for s in trace.steps)
        return
    t = plan.domain.transition(reason.transition)
    nodes = visited(graph, trace)
    final = trace.steps[-1]
    assert final.state is None and final.dwell == reason.left == nodes[-1].dmax
    charged = [k for k, s in enumerate(trace.steps[:-1]) if s.dwell is not None or s.dwell_source]
    # the chain is the last steps before the failure, in a row
    assert charged == list(range(len(trace.steps) - 1 - len(charged), len(trace.steps) - 1))
    states = [dict(trace.initial)] + [dict(s.state) for s in trace.steps[:-1]]
    for k in charged:
        step = trace.steps[k]
        assert step.dwell == nodes[k].dmax            # the D_max of the node the step leaves
        assert step.transition != t.name or step.kind != t.kind.value
        assert all(lit.holds(states[k][lit.feature]) for lit in t.pre)          # t enabled before
        assert all(lit.holds(states[k + 1][lit.feature]) for lit in t.pre)      # and after
    dwells = [trace.steps[k].dwell for k in charged]
    if t.dmin == 0:
        assert reason.right == 0 and not charged
    elif not charged:
        assert reason.right == t.dmin
    elif reason.right > 0:
        assert t.dmin - sum(dwells) == reason.right
    else:
        assert None in dwells or sum(dwells) >= t.dmin or "dwell 0 without end" in reason.message
    if charged:
        text = render_trace(plan, trace, fold=False)
        steps_text, why = text.rsplit("\nWhy:", 1)
        for d in dwells:
            assert f"dwell up to {format_time(d)}" in steps_text and format_time(d) in why
        assert f"delay in [{format_time(t.dmin)}, " in steps_text and format_time(t.dmin) in why
    # the JSON codec keeps the dwells
    again = trace_from_data(json.loads(json.dumps(trace_to_data(trace))))
    assert [(s.dwell, s.dwell_source) for s in again.steps] == [(s.dwell, s.dwell_source) for s in trace.steps]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_plans.plans(times=TIMES, wcets=TIMES[:3], need_temporal=True))
def test_random_counterexamples_run_along_the_charged_chain(plan):
    verdict = verify_latency(plan, coarse=False)
    if verdict.verified:
        return
    graph = explicit_plan_graph(plan)
    assert_told_as_one_run(plan, verdict.trace, graph)
    # the bounds evaluated on enumerated nodes give the same story
    saved = timed.MAX_THRESHOLDS
    timed.MAX_THRESHOLDS = 0
    try:
        enumerated = verify_latency(plan, coarse=False)
    finally:
        timed.MAX_THRESHOLDS = saved
    assert_told_as_one_run(plan, enumerated.trace, graph)
    assert enumerated.trace.reason.right == verdict.trace.reason.right


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_plans.plans(times=[Fraction(0), Fraction(1), Fraction(2), Fraction(3)],
                          wcets=[Fraction(0), Fraction(1)], need_temporal=True))
def test_zero_second_dwells_are_told_too(plan):
    verdict = verify_latency(plan, coarse=False)
    if not verdict.verified:
        assert_told_as_one_run(plan, verdict.trace, explicit_plan_graph(plan))


@pytest.mark.parametrize("name", ["models/puma-slow.yaml", "tests/cases/fig2.yaml", "tests/cases/selfloop.yaml",
                                  "tests/cases/handover-split.yaml"])
def test_shipped_counterexamples(name):
    plan = api.load_plan(str(ROOT / name))
    trace = verify_latency(plan).trace
    assert_told_as_one_run(plan, trace, explicit_plan_graph(plan))


def test_puma_slow_tells_the_story_the_arithmetic_charges():
    plan = api.load_plan(str(ROOT / "models/puma-slow.yaml"))
    trace = verify_latency(plan).trace
    assert trace.reason.message == ("L_min(emergency-failure) = 30 s - 11.12 s - 10.62 s = 8.26 s; "
                                    "R(pack-part-in-box) = 11.12 s is not < 8.26 s")
    assert [s.dwell for s in trace.steps if s.dwell is not None] == [Fraction(1062, 100), Fraction(1112, 100),
                                                                      Fraction(1112, 100)]
    # the light goes on before the part is in the gripper: the ghost's dwell is charged
    names = [s.transition for s in trace.steps]
    assert names.index("emergency-alert") < names.index("pickup-known-part-from-conveyor")


def test_long_chains_stay_readable():
    n = 6
    plan = load_member("alarms", n, alarms_min_whole_deadline(n) - 1)
    text = render_verdict(plan, verify_latency(plan))
    assert f"L_min(alarm-{n}-missed) = 77 s - 10 x 7 s = 7 s; R(answer-{n}) = 7 s is not < 7 s" in text
    assert len(text.splitlines()) == 2 * n + 5   # verdict, title, initial, 2n steps, note, Why
    selfloop = api.load_plan(str(HERE / "cases/selfloop.yaml"))
    text = render_verdict(selfloop, verify_latency(selfloop))
    assert "3-6. the step above, 4 more times (dwells up to 8 s in all)" in text and "10 s - 5 x 2 s" in text


def test_puma_slow_golden(golden, monkeypatch):
    """``tests/golden/latency-puma-slow.{txt,json}``; fig2's are
    ``latency-fig2.*`` of tests/test_render.py."""
    monkeypatch.chdir(ROOT / "models")
    plan = api.load_plan("puma-slow.yaml")
    verdict = verify_latency(plan)
    golden("latency-puma-slow.txt", render_verdict(plan, verdict) + "\n")
    data = json.loads(render_verdict(plan, verdict, "json"))
    data.pop("stats")
    golden("latency-puma-slow.json", json.dumps(data, indent=2, sort_keys=True) + "\n")


def test_a_chain_round_a_cycle_repeats_it_until_the_dwells_reach_dmin():
    """A cycle of enabling predecessors (W infinite, L_min 0): the chain
    goes round it as often as its dwells need to reach MIN-DELAY, and the
    text folds the rounds."""
    from dataclasses import replace

    plan = api.load_plan(str(HERE / "cases/selfloop.yaml"))
    domain = plan.domain
    transitions = tuple(replace(t, min_delay=Fraction(2000)) if t.name == "burn-out" else t
                        for t in domain.transitions)
    plan = replace(plan, domain=replace(domain, transitions=transitions))
    trace = verify_latency(plan).trace
    assert len(trace.steps) == 1002 and trace.reason.right == 0
    assert_told_as_one_run(plan, trace, explicit_plan_graph(plan))
    assert "L_min(burn-out) = max(0 s, 2000 s - 1000 x 2 s) = 0 s" in trace.reason.message
    text = render_trace(plan, trace)
    assert "3-1001. the step above, 999 more times (dwells up to 1998 s in all)" in text
    assert len(text.splitlines()) == 8
