"""The zone engine on the conformance cases (in tests/cases).

Verdicts as tests/cases/expected.yaml says for the zone engine; every counterexample is
an exact timed run that the independent replayer accepts; every proof is a
certificate the independent checker accepts, and tampering is caught.
"""

from __future__ import annotations

import copy
import json
from fractions import Fraction
from pathlib import Path

import pytest

from circa_verify.language.plan import load_plan
from circa_verify.results import Trace, TraceStep, Verdict
from circa_verify.zones.certcheck import check_zone_certificate
from circa_verify.zones.engine import verify_zone
from circa_verify.zones.qdbm import QZone
from circa_verify.zones.replay import replay_run

from casebook import CASES, LATENCY, WHY, ZONE, verified_by, violated_in

EXPECTED = ZONE  # plan -> the zone verdict of tests/cases/expected.yaml


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_zone_verdict_matches_expected(name, case):
    plan = case(name)
    verdict = verify_zone(plan)
    assert isinstance(verdict, Verdict) and verdict.engine == "zone"
    assert ("verified" if verdict.verified else "violation") == EXPECTED[name], WHY[name]
    for key in ("locations", "zones explored", "zones stored", "seconds"):
        assert key in verdict.stats
    if verdict.verified:
        assert verdict.trace is None
    else:
        trace = verdict.trace
        assert isinstance(trace, Trace) and trace.engine == "zone"
        assert all(isinstance(step, TraceStep) and isinstance(step.delay, Fraction) for step in trace.steps)
        result = replay_run(plan, trace)
        assert result.ok, result.message
        assert result.reaches_failure


@pytest.mark.parametrize("name", sorted(set(verified_by(ZONE)) & set(violated_in(LATENCY))))
def test_cases_the_latency_bounds_cannot_prove_verify_exactly(name, case):
    assert verify_zone(case(name)).verified


def _final(name):
    verdict = verify_zone(load_plan(CASES / name))
    assert not verdict.verified
    return verdict.trace


def test_tie_is_a_deadline_at_30_seconds():
    trace = _final("emergency-tie.yaml")
    assert trace.reason.kind == "deadline"
    assert trace.reason.transition == "emergency-failure"
    assert trace.reason.left == 30
    assert "R = 30 s" in trace.reason.message and "tie" in trace.reason.message
    assert sum(step.delay for step in trace.steps) == 30
    assert trace.steps[-1].state is None


def test_fig2_fails_where_no_rule_applies():
    trace = _final("fig2.yaml")
    assert dict(trace.initial)["emergency"] == "T" and dict(trace.initial)["part-in-gripper"] == "T"
    assert trace.initial_rule is None
    assert [s.transition for s in trace.steps] == ["emergency-failure"]
    assert trace.steps[0].delay == 30
    assert "no rule applies" in trace.reason.message


def test_ghost_lands_inappropriately():
    trace = _final("ghost.yaml")
    assert trace.reason.kind == "inappropriate-action"
    assert trace.reason.transition == "switch-off"
    assert trace.steps[-1].kind == "ghost"
    assert any(step.ghost == "switch-off" for step in trace.steps)
    assert trace.reason.precondition == "(light T)"


def test_selfloop_logging_never_prevents_burn_out():
    trace = _final("selfloop.yaml")
    assert trace.reason.kind == "deadline" and trace.reason.transition == "burn-out"
    assert any(step.transition == "log" and step.changed == () for step in trace.steps)
    light_on = next(k for k, step in enumerate(trace.steps) if step.transition == "light-on")
    assert sum(step.delay for step in trace.steps[light_on + 1:]) >= 10


def test_handover_split_misses_the_alarm_or_lands_ack_a_in_mode_b():
    trace = _final("handover-split.yaml")
    assert trace.reason.kind in ("deadline", "inappropriate-action")
    assert any(step.transition == "switch-mode" for step in trace.steps)


def test_iru_late_ties_at_10_seconds():
    trace = _final("iru-late.yaml")
    assert trace.reason.transition == "lost-in-space"
    power = next(k for k, s in enumerate(trace.steps) if s.transition == "power-iru")
    # lost-in-space fires while the unit is still warming: at most 8 s after power-iru
    assert sum(s.delay for s in trace.steps[power + 1:]) <= 8


# -- replay rejects what section 3 forbids ----------------------------------------


def _with_step(trace, k, **changes):
    steps = list(trace.steps)
    steps[k] = TraceStep(**{**steps[k].__dict__, **changes})
    return Trace(trace.engine, trace.initial, tuple(steps), trace.reason, trace.initial_rule)


def test_replay_rejects_an_early_deadline_and_a_broken_invariant():
    plan = load_plan(CASES / "emergency-tie.yaml")
    trace = verify_zone(plan).trace
    early = _with_step(trace, len(trace.steps) - 1, delay=Fraction(29999, 1000))
    result = replay_run(plan, early)
    assert not result.ok and "guard" in result.message
    late = _with_step(trace, len(trace.steps) - 1, delay=Fraction(30001, 1000))
    result = replay_run(plan, late)
    assert not result.ok and "invariant" in result.message


def test_replay_rejects_a_wrong_state_and_a_missing_ghost():
    plan = load_plan(CASES / "ghost.yaml")
    trace = verify_zone(plan).trace
    k = next(i for i, s in enumerate(trace.steps) if s.ghost is not None)
    assert not replay_run(plan, _with_step(trace, k, ghost=None)).ok
    wrong = _with_step(trace, 0, state=(("light", "nil"),))
    assert not replay_run(plan, wrong).ok


# -- certificates ------------------------------------------------------------------

VERIFIED = verified_by(ZONE)


def _evidence(name):
    plan = load_plan(CASES / name)
    verdict = verify_zone(plan, evidence=True)
    assert verdict.verified
    # JSON round trip: the evidence must be JSON-ready and deterministic
    text = json.dumps(verdict.evidence, sort_keys=True)
    assert text == json.dumps(verify_zone(plan, evidence=True).evidence, sort_keys=True)
    return plan, json.loads(text)


@pytest.mark.parametrize("name", VERIFIED)
def test_zone_certificate_checks(name):
    plan, evidence = _evidence(name)
    assert check_zone_certificate({"engine": "zone", "evidence": evidence}, plan) is None


@pytest.mark.parametrize("name", VERIFIED)
def test_every_missing_symbolic_state_is_caught(name):
    plan, evidence = _evidence(name)
    for k in range(len(evidence["symbolic_states"])):
        tampered = copy.deepcopy(evidence)
        del tampered["symbolic_states"][k]
        assert check_zone_certificate({"evidence": tampered}, plan) is not None


def test_a_shrunk_zone_is_caught():
    plan, evidence = _evidence("handover-one-rule.yaml")
    tampered = copy.deepcopy(evidence)
    names = ["0"] + tampered["clocks"]
    for entry in tampered["symbolic_states"]:
        if entry["state"]["alarm"] == "T":
            entry["zone"].append(["y", "0", "<=", "5"])  # y may in truth reach 6 s
            # restated in canonical form (every bound tight), as a certificate must state a zone
            zone = QZone.from_constraints(len(names) - 1, [(names.index(a), names.index(b), Fraction(c), op == "<")
                                                           for a, b, op, c in entry["zone"]])
            entry["zone"] = [[names[i], names[j], "<" if strict else "<=", str(c)] for i, j, c, strict in zone.entries()
                             if not (i == 0 and c == 0 and not strict)]
    problem = check_zone_certificate({"evidence": tampered}, plan)
    assert problem is not None and "leaves the stated zones" in problem


def test_a_certificate_for_other_bounds_is_stale_or_invalid():
    plan, evidence = _evidence("emergency-tight.yaml")
    tie = load_plan(CASES / "emergency-tie.yaml")
    assert "stale" in check_zone_certificate({"evidence": evidence}, tie)
    evidence.pop("response")
    assert check_zone_certificate({"evidence": evidence}, tie) is not None


def test_a_certificate_claiming_a_violating_plan_is_rejected():
    # the invariant of handover-one-rule does not prove handover-split
    _, evidence = _evidence("handover-one-rule.yaml")
    split = load_plan(CASES / "handover-split.yaml")
    assert check_zone_certificate({"evidence": evidence}, split) is not None


def test_wrong_engine_is_named():
    plan, evidence = _evidence("emergency.yaml")
    assert "latency" in check_zone_certificate({"engine": "latency", "evidence": evidence}, plan)


@pytest.mark.parametrize("name", violated_in(ZONE))
def test_json_counterexample_round_trips_and_replays(name):
    from circa_verify.reports.text import render_verdict
    from circa_verify.language.trace_json import trace_from_data

    plan = load_plan(str(CASES / name))
    verdict = verify_zone(plan)
    data = json.loads(render_verdict(plan, verdict, "json"))
    trace = trace_from_data(data)
    assert [s.delay for s in trace.steps] == [s.delay for s in verdict.trace.steps]
    result = replay_run(plan, trace)
    assert result.ok and result.reaches_failure, result.message
