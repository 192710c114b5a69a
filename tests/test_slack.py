"""The tightest preemption of a verified plan (issue 14, item 2).

Each slack is checked the way a user would act on it: the transition it
names, with its MIN-DELAY lowered by exactly the slack, makes the plan fail
(the preemption had no more to spare), and lowered by a little less keeps it
verified; on the alarms family the lowest-priority alarm is the tightest.
``--min-margin`` holds a CI gate in every format.
"""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from circa_verify import api
from circa_verify.cli import main
from circa_verify.language.families import alarms_latency_threshold, alarms_min_whole_deadline, load_member
from circa_verify.language.model import Plan
from circa_verify.latency.engine import verify_latency
from circa_verify.reports.ci_formats import render_junit, render_sarif
from circa_verify.reports.text import render_verdict
from circa_verify.semantics.plangraph import explicit_plan_graph
import circa_verify.latency.timed as timed
from circa_verify.latency.loop import Loop
from circa_verify.latency.slack import latency_slack
from circa_verify.latency.timed import least_fixpoint
from circa_verify.results import Slack
from circa_verify.zones.engine import verify_zone
from circa_verify.zones.exact import verify_exact

sys.path.insert(0, str(Path(__file__).parent))
import random_plans  # noqa: E402

HERE = Path(__file__).parent
ROOT = HERE.parent
CASES = HERE / "cases"
ENGINES = {"latency": verify_latency, "zone": verify_zone}


def with_min_delay(plan: Plan, name: str, value: Fraction) -> Plan:
    """``plan`` with the MIN-DELAY of transition ``name`` set to ``value``."""
    domain = plan.domain
    transitions = tuple(replace(t, min_delay=value) if t.name == name else t for t in domain.transitions)
    return replace(plan, domain=replace(domain, transitions=transitions))


def assert_slack_is_critical(plan: Plan, engine: str) -> None:
    """The slack is exactly how much the named transition's MIN-DELAY may
    shrink: by the slack, a violation; by a thousandth of it less, verified
    (for a transition whose every outcome is FAILURE: its own firing moves
    nothing else)."""
    verdict = ENGINES[engine](plan)
    assert verdict.verified and verdict.slack is not None and verdict.slack.engine == engine
    slack = verdict.slack
    t = plan.domain.transition(slack.transition)
    assert all(o.failure for o in t.outcomes)
    assert slack.value > 0
    at = ENGINES[engine](with_min_delay(plan, t.name, t.dmin - slack.value))
    assert not at.verified and at.trace.reason.transition == t.name
    above = ENGINES[engine](with_min_delay(plan, t.name, t.dmin - slack.value * Fraction(999, 1000)))
    assert above.verified


@pytest.mark.parametrize("engine", sorted(ENGINES))
@pytest.mark.parametrize("n", [2, 3, 4])
def test_alarms_tightest_is_the_lowest_priority_alarm(n, engine):
    deadline = alarms_min_whole_deadline(n)
    plan = load_member("alarms", n, deadline)
    verdict = ENGINES[engine](plan)
    assert verdict.slack.transition == f"alarm-{n}-missed"
    assert verdict.slack.value == 1     # the smallest whole deadline: one second above the tie
    assert verdict.slack.node.endswith(f"alarm-{n}=on")
    assert_slack_is_critical(plan, engine)


@pytest.mark.parametrize("engine", sorted(ENGINES))
@pytest.mark.parametrize("name", ["models/puma.yaml", "models/attitude.yaml", "models/reactor.yaml",
                                  "models/rover.yaml", "tests/cases/emergency-tight.yaml",
                                  "tests/cases/two-taps.yaml", "tests/cases/merge.yaml"])
def test_slack_of_shipped_plans_is_critical(name, engine):
    plan = api.load_plan(str(ROOT / name))
    assert_slack_is_critical(plan, engine)


@pytest.mark.parametrize("name", ["models/aircraft.yaml", "models/attitude.yaml", "models/cassini.yaml",
                                  "models/puma.yaml", "models/reactor.yaml", "models/rover.yaml",
                                  "tests/cases/puma-fig3.yaml", "tests/cases/two-taps-stated.yaml"])
def test_zone_slack_is_at_least_the_latency_slack(name):
    plan = api.load_plan(str(ROOT / name))
    latency, zone = verify_latency(plan), verify_zone(plan)
    assert latency.verified and zone.verified
    assert zone.slack.value >= latency.slack.value > 0


def test_latency_slack_reads_both_sides():
    plan = api.load_plan(str(ROOT / "models/puma.yaml"))
    slack = verify_latency(plan).slack
    assert (slack.value, slack.lmin, slack.dmax) == (Fraction(3, 10), Fraction(157, 20), Fraction(151, 20))
    assert slack.lmin - slack.dmax == slack.value
    assert "emergency=T" in slack.node and "robot-position=over-box" in slack.node


def test_coarse_pass_and_finest_fixpoint_agree_on_the_slack():
    plan = api.load_plan(str(ROOT / "models/puma.yaml"))
    assert verify_latency(plan, coarse=True).slack.value == verify_latency(plan, coarse=False).slack.value


def test_exact_engine_reports_its_routes_slack():
    plan = api.load_plan(str(ROOT / "models/puma.yaml"))
    verdict = verify_exact(plan)
    assert verdict.route == "latency-proof" and verdict.slack.engine == "latency"
    assert verdict.slack == verify_latency(plan).slack
    # a plan the latency bounds refute and the zone search verifies: the zone slack
    once = api.load_plan(str(ROOT / "models/puma-once-per-loop.yaml"))
    verdict = verify_exact(once)
    assert verdict.route == "zone" and verdict.verified and verdict.slack.engine == "zone"
    assert verdict.slack == verify_zone(once).slack


def test_no_slack_when_nothing_must_be_preempted():
    plan = api.load_plan(str(CASES / "iru.yaml"))
    for engine in ENGINES.values():
        verdict = engine(plan)
        assert verdict.verified and verdict.slack is None
    assert verify_latency(api.load_plan(str(CASES / "fig2.yaml"))).slack is None   # a violation has none


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(2, 3), st.sampled_from([Fraction(1, 2), Fraction(1), Fraction(7, 4)]),
       st.sampled_from([Fraction(0), Fraction(1, 4)]), st.sampled_from([Fraction(1, 10), Fraction(1), Fraction(7, 2)]))
def test_alarms_slack_is_the_deadline_above_the_threshold(n, wcet, test_time, extra):
    """The alarms family verifies under the latency bounds iff the deadline
    is above ``(2n - 1)(n + 1)(test_time + wcet)`` (families.py, derived by
    hand): the latency slack is the deadline's excess over it, exactly. The
    zone slack is never smaller (SEMANTICS.md section 5: ``L_min`` bounds
    from below how long the threat has been enabled, ``D_max`` from above how
    long a run stays); both are critical."""
    threshold = alarms_latency_threshold(n, wcet, test_time)
    plan = load_member("alarms", n, threshold + extra, wcet=wcet, test_time=test_time)
    latency, zone = verify_latency(plan), verify_zone(plan)
    assert latency.slack.value == extra and latency.slack.transition == f"alarm-{n}-missed"
    assert zone.slack.value >= latency.slack.value
    for engine in ENGINES:
        assert_slack_is_critical(plan, engine)


def reading(plan: Plan, backend: str = "auto") -> Slack | None:
    """:func:`latency_slack` on the finest fixpoint of any plan (verified or
    not: the preempted nodes of a failing plan have slacks too)."""
    loop = Loop(plan, backend)
    return latency_slack(loop, least_fixpoint(loop))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_plans.plans(times=[Fraction(1, 2), Fraction(1), Fraction(2), Fraction(3), Fraction(5), Fraction(8)],
                          wcets=[Fraction(1, 2), Fraction(1), Fraction(2)], need_temporal=True, failure_one_in=2))
def test_latency_slack_is_the_explicit_graphs(plan):
    """The symbolic reading equals the smallest ``L_min - D_max`` over the
    preempted bounds of the explicit finest plan graph (enumerated states,
    no BDD), threshold sets or enumerated bounds alike, and names a node
    that has it."""
    graph = explicit_plan_graph(plan)
    failing = {t.name for t in plan.domain.nonvolitional if t.leads_to_failure and t.dmin > 0}
    expected = [(b.lmin - b.dmax, b) for b in graph.bounds
                if b.transition in failing and b.preempted and b.dmax is not None]
    saved = timed.MAX_THRESHOLDS
    timed.MAX_THRESHOLDS = 0
    try:
        enumerated = reading(plan)
    finally:
        timed.MAX_THRESHOLDS = saved
    for slack in (reading(plan), enumerated):
        if not expected:
            assert slack is None
            continue
        value = min(v for v, _ in expected)
        assert slack.value == value > 0
        values = dict(part.split("=", 1) for part in slack.node.split(", ") if "=" in part)
        ghost = slack.node.split(", ghost ")[1] if ", ghost " in slack.node else None
        ghosts = [None] if ghost is None else [i for i, a in enumerate(graph.rule_actions) if a == ghost]
        nodes = [n for n in (graph.find(values, g) for g in ghosts) if n is not None]
        assert any(v == value and b.transition == slack.transition and b.node == n.id and b.lmin == slack.lmin
                   and b.dmax == slack.dmax for v, b in expected for n in nodes)


# -- reports and --min-margin --------------------------------------------------------

def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_text_shows_the_tightest_preemption(capsys):
    code, out, _ = run(capsys, "verify", str(ROOT / "models/puma.yaml"), "--no-cert")
    assert code == 0
    assert ("Tightest preemption: emergency-failure, slack 300 ms (L_min 7.85 s, D_max 7.55 s) at node "
            "emergency=T, button-pushed=nil") in out
    code, out, _ = run(capsys, "verify", str(ROOT / "models/puma.yaml"), "--no-cert", "--engine", "zone")
    assert "Tightest preemption: part-falls-off-conveyor, slack 6.22 s (its clock reaches at most 38.78 s of " \
           "its MIN-DELAY 45 s) at location" in out


def test_min_margin_fails_a_verified_plan_below_it(capsys):
    code, out, _ = run(capsys, "verify", str(ROOT / "models/puma.yaml"), "--no-cert", "--min-margin", "1s")
    assert code == 1
    assert ("MARGIN: verified, but the tightest preemption slack 300 ms is below --min-margin 1 s: "
            "emergency-failure at node emergency=T") in out
    code, out, _ = run(capsys, "verify", str(ROOT / "models/puma.yaml"), "--no-cert", "--min-margin", "300ms")
    assert code == 0 and "MARGIN" not in out      # at the margin is not below it
    code, out, _ = run(capsys, "verify", str(ROOT / "models/puma.yaml"), "--no-cert", "--min-margin", "301ms",
                       "--quiet")
    assert code == 1 and out.startswith(f"{ROOT / 'models/puma.yaml'}: MARGIN (latency engine): verified, but")


def test_min_margin_passes_a_plan_without_slack_and_leaves_violations_alone(capsys):
    code, out, _ = run(capsys, "verify", str(CASES / "iru.yaml"), "--no-cert", "--min-margin", "1s")
    assert code == 0
    assert "Tightest preemption: none" in out and "--min-margin 1 s holds: there is no slack" in out
    code, out, _ = run(capsys, "verify", str(CASES / "fig2.yaml"), "--min-margin", "1s")
    assert code == 1 and "VIOLATION" in out and "MARGIN" not in out


def test_min_margin_json(capsys):
    code, out, _ = run(capsys, "verify", str(ROOT / "models/puma.yaml"), str(CASES / "iru.yaml"), "--no-cert",
                       "--format", "json", "--min-margin", "0.5s")
    assert code == 1
    puma, iru = json.loads(out)
    assert puma["slack"] == {"engine": "latency", "value": "3/10", "transition": "emergency-failure",
                             "node": puma["slack"]["node"], "lmin": "157/20", "dmax": "151/20"}
    assert puma["min_margin"]["required"] == "1/2" and puma["min_margin"]["met"] is False
    assert "below --min-margin 500 ms" in puma["min_margin"]["message"]
    assert iru["slack"] is None and iru["min_margin"] == {"required": "1/2", "met": True, "message": None}


def test_min_margin_sarif_and_junit(capsys):
    plan = api.load_plan(str(ROOT / "models/puma.yaml"))
    verdict = api.verify(plan, "latency", evidence=False)
    items = [(plan, verdict)]
    run_ = json.loads(render_sarif(items, base=str(ROOT)))["runs"][0]
    # the slack is a note (no finding), at the domain line of the transition it preempts
    assert [(r["ruleId"], r["level"]) for r in run_["results"]] == [("circa/goal", "note"), ("circa/slack", "note")]
    note = run_["results"][1]
    assert "emergency-failure, slack 300 ms" in note["message"]["text"]
    line = note["locations"][0]["physicalLocation"]["region"]["startLine"]
    assert "emergency-failure" in (ROOT / "models/puma.circa").read_text().splitlines()[line - 1]
    assert run_["properties"]["slack"] == [{"plan": "models/puma.yaml", "engine": "latency", "value": "3/10",
                                            "transition": "emergency-failure", "node": verdict.slack.node,
                                            "lmin": "157/20", "dmax": "151/20"}]
    failing = json.loads(render_sarif(items, base=str(ROOT), min_margin=Fraction(1)))["runs"][0]["results"]
    assert [(r["ruleId"], r["level"]) for r in failing] == [("circa/goal", "note"), ("circa/min-margin", "error")]
    assert "below --min-margin 1 s" in failing[1]["message"]["text"]
    where = failing[1]["locations"][0]["physicalLocation"]
    assert where["artifactLocation"]["uri"] == "models/puma.circa"
    line = (ROOT / "models/puma.circa").read_text().splitlines()[where["region"]["startLine"] - 1]
    assert "emergency-failure" in line
    root = ET.fromstring(render_junit(items).split("\n", 1)[1])
    props = {p.get("name"): p.get("value") for p in root.iter("property")}
    assert props["slack"] == "3/10" and props["slack-transition"] == "emergency-failure"
    assert root.find("testsuite").get("failures") == "0"
    root = ET.fromstring(render_junit(items, min_margin=Fraction(1)).split("\n", 1)[1])
    failure = root.find("testsuite/testcase/failure")
    assert failure is not None and failure.get("type") == "min-margin" and "below --min-margin 1 s" in failure.get("message")
    assert root.find("testsuite").get("failures") == "1"
    code, out, _ = run(capsys, "verify", str(ROOT / "models/puma.yaml"), "--no-cert", "--format", "junit",
                       "--min-margin", "1s")
    assert code == 1 and 'type="min-margin"' in out


def test_min_margin_bad_input(capsys):
    code, _, err = run(capsys, "verify", str(ROOT / "models/puma.yaml"), "--no-cert", "--min-margin", "soon")
    assert code == 2 and "--min-margin 'soon' is not a time" in err and "Traceback" not in err


def test_render_verdict_without_margin_is_unchanged_for_violations():
    plan = api.load_plan(str(CASES / "fig2.yaml"))
    verdict = verify_latency(plan)
    assert render_verdict(plan, verdict, min_margin=Fraction(1)) == render_verdict(plan, verdict)
