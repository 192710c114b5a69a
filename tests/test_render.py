"""Printed verdicts and traces, checked against golden files.

``tests/golden/latency-<case>.txt`` and ``.json`` hold what a user sees for
``circa-verify <case>.yaml`` (text) and ``--format json`` (JSON without the
run's figures, which vary). Regenerate after an intended change with
``python -m pytest tests/test_render.py --update-golden`` (conftest.py) and
review the diff.
"""

from __future__ import annotations

import json
import re
import os
from fractions import Fraction
from pathlib import Path

import pytest

from circa_verify.latency.engine import verify_latency
from circa_verify.language.plan import load_plan
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.reports.dot import render_dot
from circa_verify.reports.text import render_verdict
from circa_verify.results import Reason, Trace, TraceStep, Verdict

DATA = Path(__file__).parent / "cases"
CASES = ["fig2", "emergency-tie", "ghost", "selfloop", "handover-split", "iru-margin", "emergency",
         "handover-ambiguous"]


@pytest.fixture()
def in_data(monkeypatch):
    monkeypatch.chdir(DATA)


@pytest.mark.parametrize("case", CASES)
def test_text_trace_matches_golden(in_data, golden, case):
    plan = load_plan(f"{case}.yaml")
    verdict = verify_latency(plan)
    assert verdict.stats.pop("seconds") >= 0  # the one figure that differs between runs
    golden(f"latency-{case}.txt", render_verdict(plan, verdict, "text") + "\n")


def test_verified_report_gives_nodes_arcs_refinements_and_time(in_data):
    plan = load_plan("emergency.yaml")
    summary = render_verdict(plan, verify_latency(plan), "text").splitlines()[1]
    assert re.fullmatch(r"  \(2 plan-graph nodes, 2 arcs, 0 refinements, (\d+ reachable states, )?\d+\.\d{3} s\)", summary), summary


@pytest.mark.parametrize("case", CASES)
def test_json_trace_matches_golden(in_data, golden, case):
    plan = load_plan(f"{case}.yaml")
    verdict = verify_latency(plan)
    data = json.loads(render_verdict(plan, verdict, "json"))
    assert isinstance(data["stats"]["seconds"], float)
    del data["stats"]
    golden(f"latency-{case}.json", json.dumps(data, indent=2, sort_keys=True) + "\n")


def test_text_trace_reads_as_the_interface_asks(in_data):
    plan = load_plan("emergency-tie.yaml")
    text = render_verdict(plan, verify_latency(plan), "text")
    lines = text.splitlines()
    assert lines[0] == "emergency-tie.yaml: VIOLATION (latency engine)"
    assert lines[2].startswith("  0. initial: emergency=nil")
    assert "1. emergency-alert (event, delay in [0 s, inf]): emergency nil -> T" in lines[3]
    assert ("2. emergency-failure (temporal, delay in [30 s, inf]), after a dwell up to 30 s "
            "(R(push-emergency-button)) -> FAILURE") in lines[4]
    assert lines[-1] == ("Why: missed preemption: R(push-emergency-button) = 30 s is not < "
                         "L_min(emergency-failure) = 30 s")


def test_json_times_are_exact_strings(in_data):
    plan = load_plan("emergency-tie.yaml")
    data = json.loads(render_verdict(plan, verify_latency(plan), "json"))
    reason = data["trace"]["reason"]
    assert (reason["left"], reason["right"]) == ("30", "30")
    assert data["trace"]["steps"][-1]["failure"] is True and data["trace"]["steps"][-1]["state"] is None
    assert data["verdict"] == "violation" and data["engine"] == "latency"


def test_quiet_is_one_line(in_data):
    plan = load_plan("ghost.yaml")
    text = render_verdict(plan, verify_latency(plan), "text", quiet=True)
    assert "\n" not in text and text.startswith("ghost.yaml: VIOLATION (latency engine): the pending ghost")
    plan = load_plan("emergency.yaml")
    assert render_verdict(plan, verify_latency(plan), "text", quiet=True) == "emergency.yaml: verified (latency engine)"


def test_unknown_format_lists_the_choices(in_data):
    plan = load_plan("emergency.yaml")
    with pytest.raises(ValueError, match="text, json"):
        render_verdict(plan, verify_latency(plan), "yaml")


def test_zone_steps_print_their_delay(in_data):
    plan = load_plan("emergency-tie.yaml")
    trace = Trace(
        engine="zone",
        initial=(("emergency", "nil"), ("part-in-gripper", "nil"), ("robot-position", "over-button")),
        steps=(
            TraceStep("emergency-alert", "event", Fraction(0), None,
                      (("emergency", "T"), ("part-in-gripper", "nil"), ("robot-position", "over-button")),
                      (("emergency", "nil", "T"),), delay=Fraction(0), rule=0),
            TraceStep("emergency-failure", "temporal", Fraction(30), None, None, delay=Fraction(30),
                      note="x(emergency-failure) = 30 s"),
        ),
        reason=Reason("deadline", "emergency-failure fires at 30 s"),
    )
    text = render_verdict(plan, Verdict("zone", False, trace), "text")
    assert "VIOLATION (zone engine)" in text and "exact timed run" in text
    assert "  2. after 30 s: emergency-failure (temporal, delay in [30 s, inf]) -> FAILURE" in text
    assert "     (x(emergency-failure) = 30 s)" in text
    data = json.loads(render_verdict(plan, Verdict("zone", False, trace), "json"))
    assert [s["delay"] for s in data["trace"]["steps"]] == ["0", "30"]


def test_a_long_cycle_prints_once_and_folds(monkeypatch):
    """A run that must go round a cycle (tests/cases/flicker.yaml: a mode
    switch restarting episodes until the light burns out) prints the cycle
    once and says how often and how long it repeats; JSON keeps every step."""
    from circa_verify.reports.text import render_trace
    from circa_verify.zones.engine import verify_zone

    monkeypatch.chdir(DATA)
    plan = load_plan("flicker.yaml")
    verdict = verify_zone(plan)
    assert not verdict.verified and len(verdict.trace.steps) == 21
    text = render_verdict(plan, verdict, "text")
    assert "  4-19. the 2 steps above, 8 more times (240 ms in all)" in text
    assert "  20. after 12 ms: flip" in text and "  21. after 18 ms: burn-out" in text
    assert len(text.splitlines()) < 12
    # the delays printed and folded add up to the deadline crossed
    assert sum(step.delay for step in verdict.trace.steps) == Fraction(3, 10)
    data = json.loads(render_verdict(plan, verdict, "json"))
    assert [s["step"] for s in data["trace"]["steps"]] == list(range(1, 22))
    unfolded = render_trace(plan, verdict.trace, fold=False)
    assert all(f"  {n}. " in unfolded for n in range(1, 22))


def test_folding_needs_three_identical_blocks(in_data):
    from circa_verify.reports.text import render_trace

    plan = load_plan("emergency-tie.yaml")
    state = (("emergency", "T"), ("part-in-gripper", "nil"), ("robot-position", "over-button"))
    same = TraceStep("emergency-alert", "event", Fraction(0), None, state, (), rule=0)
    end = TraceStep("emergency-failure", "temporal", Fraction(30), None, None)
    reason = Reason("missed-preemption", "R = 30 s is not < 30 s")
    twice = render_trace(plan, Trace("latency", state, (same, same, end), reason))
    assert "  1. " in twice and "  2. " in twice and "more times" not in twice
    thrice = render_trace(plan, Trace("latency", state, (same, same, same, same, end), reason))
    # latency steps have no delay: the fold says nothing of time
    assert "  2-4. the step above, 3 more times\n" in thrice + "\n"
    assert "  5. emergency-failure" in thrice


def test_dot_highlights_the_trace(in_data):
    plan = load_plan("ghost.yaml")
    verdict = verify_latency(plan)
    dot = render_dot(explicit_plan_graph(plan), verdict.trace)
    assert dot.startswith("digraph plan_graph {") and dot.rstrip().endswith("}")
    highlighted = [line for line in dot.splitlines() if "#d62728" in line and "->" in line]
    assert len(highlighted) == len(verdict.trace.steps)
    assert any("FAILURE" in line and "inappropriate" in line for line in highlighted)
    plain = render_dot(explicit_plan_graph(plan))
    assert "#d62728" not in plain
