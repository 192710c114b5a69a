"""The simulator against the engines: an independent witness.

The simulator runs the TAP loop of SEMANTICS.md section 2 with its own
clocks; it never reuses section 3's automaton. So: a plan either engine
verifies must never fail in simulation (on the shipped cases and on random
small domains), every zone-engine counterexample must replay to FAILURE in
the simulated world, and ``circa-verify simulate --replay`` shows it.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from circa_verify.language.errors import InputError
from circa_verify.latency.engine import verify_latency
from circa_verify.language.plan import load_plan
from circa_verify.reports.text import render_verdict
from circa_verify.language.trace_json import trace_from_data, trace_to_data
from circa_verify.reports.simulation import render_simulation
from circa_verify.simulator.engine import simulate
from circa_verify.simulator.replay import replay_trace

zone_engine = pytest.importorskip("circa_verify.zones.engine")
verify_zone = zone_engine.verify_zone

from casebook import CASES, SIMULATOR, stem

ALL = sorted(stem(name) for name in SIMULATOR)  # the plans with a simulator column (tests/cases/expected.yaml)


@pytest.mark.parametrize("name", ALL)
def test_simulation_agrees_with_the_exact_engine(name):
    plan = load_plan(str(CASES / f"{name}.yaml"))
    verdict = verify_zone(plan)
    report = simulate(plan, runs=150, seed=17)
    if verdict.verified:
        assert report.failures == 0, render_simulation(report)
    if report.failures:
        assert not verdict.verified
        assert not verify_latency(plan).verified  # latency verified => exact verified => no failure


@pytest.mark.parametrize("name", ALL)
def test_zone_counterexample_replays_to_failure(name):
    plan = load_plan(str(CASES / f"{name}.yaml"))
    verdict = verify_zone(plan)
    if verdict.verified:  # nothing to replay: a proof carries no counterexample
        assert verdict.trace is None
        return
    data = json.loads(render_verdict(plan, verdict, "json"))
    report = replay_trace(plan, trace_from_data(data))
    assert report.failed, render_simulation(report)
    assert all(check.ok for check in report.replay)
    assert report.traces[0].reason.kind == verdict.trace.reason.kind


def test_cli_replay_of_a_zone_counterexample(tmp_path, capsys):
    from circa_verify.cli import main

    plan = str(CASES / "ghost.yaml")
    assert main([plan, "--engine", "zone", "--format", "json"]) == 1
    trace_file = tmp_path / "trace.json"
    trace_file.write_text(capsys.readouterr().out)
    assert main(["simulate", plan, "--replay", str(trace_file)]) == 1
    out = capsys.readouterr().out
    assert "replay of a zone counterexample" in out and "failure reached" in out
    assert "switch-off (ghost" in out


def test_replay_of_a_trace_that_does_not_fail(tmp_path):
    plan = load_plan(str(CASES / "emergency.yaml"))
    data = {"engine": "zone", "initial": {"emergency": "nil", "part-in-gripper": "nil", "robot-position": "over-button"},
            "steps": [{"transition": "emergency-alert", "kind": "event", "delay": "1",
                       "state": {"emergency": "T", "part-in-gripper": "nil", "robot-position": "over-button"}},
                      {"transition": "emergency-failure", "kind": "temporal", "delay": "29", "state": None}],
            "reason": {"kind": "deadline", "message": "made up"}}
    report = replay_trace(plan, trace_from_data({"plan": plan.path, "trace": data}))
    # at 30 s the button has been due since 5 s (R = 4 s): the world cannot
    # get there, and the replay says why
    assert not report.failed
    assert any(not c.ok and "response bound" in c.message for c in report.replay)


def test_trace_json_reads_back_what_it_writes():
    """One codec: the trace JSON written for a counterexample reads back to
    the same trace (the plan-graph node is not part of the JSON)."""
    plan = load_plan(str(CASES / "ghost.yaml"))
    trace = verify_zone(plan).trace
    assert trace is not None
    back = trace_from_data(json.loads(json.dumps(trace_to_data(trace))))
    assert back == dataclasses.replace(trace, steps=tuple(dataclasses.replace(s, node=None) for s in trace.steps))
    assert all(isinstance(step["delay"], str) for step in trace_to_data(trace)["steps"])


@pytest.mark.parametrize("spelling", [1, 0.5, "1s", "1.0", "1000ms", {"num": 1, "den": 1}, {"seconds": "1"}, "inf", True])
def test_a_time_has_one_spelling_in_trace_json(spelling):
    """A time in trace JSON is an exact string ("1", "29999/1000") or null;
    any other spelling is bad input that names the step, the field and what
    to write."""
    plan = load_plan(str(CASES / "ghost.yaml"))
    data = trace_to_data(verify_zone(plan).trace)
    data["steps"][0]["delay"] = spelling
    with pytest.raises(InputError) as caught:
        trace_from_data({"plan": plan.path, "trace": data})
    text = str(caught.value)
    assert "step 1: delay" in text and "is not a time of trace JSON" in text
    assert 'such as "30" or "29999/1000"' in text and "null for infinity" in text


# -- random small domains ----------------------------------------------------------

@st.composite
def small_plans(draw):
    """A random small domain and controller, as text: two booleans and a
    three-valued feature; events, temporals and reliable temporals with one
    or two preconditions, outcomes to failure or ONE-OF two; one to three
    actions and rules; sometimes a test time and a loop."""
    values = {"p": ["T", "nil"], "q": ["T", "nil"], "m": ["a", "b", "c"]}
    features = list(values)

    def literal():
        feature = draw(st.sampled_from(features))
        return feature, draw(st.sampled_from(values[feature]))

    def conjunction(count):
        return "(" + " ".join(f"({f} {v})" for f, v in (literal() for _ in range(count))) + ")"

    def postconditions():
        roll = draw(st.integers(0, 7))
        if roll == 0:
            return "((failure T))"
        if roll == 1:
            (f, v), (g, w) = literal(), literal()
            return f"(ONE-OF (({f} {v})) (({g} {w})))"
        f, v = literal()
        return f"(({f} {v}))"

    lines = ["FEATURES", "  p: T nil", "  q: T nil", "  m: a b c"]
    if draw(st.booleans()):
        f, v = literal()
        lines.append(f"INITIAL (({f} {v}))")
    for k in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["EVENT", "TEMPORAL", "RELIABLE-TEMPORAL"]))
        lines += [f"{kind} n{k}", f"  PRECONDS: {conjunction(draw(st.integers(1, 2)))}",
                  f"  POSTCONDS: {postconditions()}"]
        if kind != "EVENT":
            low = draw(st.integers(1, 12))
            lines.append(f"  MIN-DELAY: {low}")
            if kind == "RELIABLE-TEMPORAL":
                lines.append(f"  MAX-DELAY: {low + draw(st.integers(0, 6))}")
    actions = draw(st.integers(1, 3))
    for k in range(actions):
        lines.append(f"ACTION a{k}")
        count = draw(st.integers(0, 2))
        if count:
            lines.append(f"  PRECONDS: {conjunction(count)}")
        f, v = literal()
        lines.append(f"  POSTCONDS: (({f} {v}))")
        lines.append(f"  WORST-CASE-EXEC-TIME: {draw(st.sampled_from(['0.5', '1', '1.25', '2']))}")
    rule_count = draw(st.integers(1, 3))
    rules = []
    for k in range(rule_count):
        test = dict(literal() for _ in range(draw(st.integers(1, 2))))
        when = ", ".join(f"{f}: {v}" for f, v in test.items())
        rules.append(f"  - when: {{{when}}}\n    do: a{draw(st.integers(0, actions - 1))}")
    plan_text = "domain: d.circa\ncontroller:\n" + "\n".join(rules) + "\n"
    if draw(st.booleans()):
        loop = list(range(rule_count)) + draw(st.lists(st.integers(0, rule_count - 1), max_size=2))
        loop = draw(st.permutations(loop))
        plan_text += f"schedule:\n  test-time: {draw(st.sampled_from(['0', '100ms', '250ms']))}\n  loop: {list(loop)}\n"
    return "\n".join(lines) + "\n", plan_text


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(small_plans())
def test_random_plans_simulation_never_refutes_a_verified_plan(tmp_path, texts):
    domain_text, plan_text = texts
    (tmp_path / "d.circa").write_text(domain_text)
    (tmp_path / "p.yaml").write_text(plan_text)
    try:
        plan = load_plan(str(tmp_path / "p.yaml"))
    except InputError:
        assume(False)  # e.g. a rule whose action the generator made unusable
    report = simulate(plan, runs=40, seed=1, keep_traces=1)
    exact = verify_zone(plan)
    if report.failures:
        assert not exact.verified, domain_text + plan_text + render_simulation(report)
        assert not verify_latency(plan).verified
    if not exact.verified:
        replayed = replay_trace(plan, trace_from_data(json.loads(render_verdict(plan, exact, "json"))))
        assert replayed.failed, domain_text + plan_text + render_simulation(replayed)
