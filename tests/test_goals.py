"""Goals (issue 12, item 7): verify reports whether a goal state is reachable
under a verified controller, and synth prefers a plan under which it is.

The seed: the planner selects actions "to drive the system towards states
that satisfy as many goal propositions as possible". Goal reachability is
reported after the verdict in every format and never changes it.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from fractions import Fraction
from pathlib import Path

import jsonschema
import pytest

import circa_verify as cv
from circa_verify.cli import main

from casebook import CASES, MODELS

#: A robot whose start action can be overtaken by an obstacle event: its
#: ghost would land where its precondition (obstacle none) is false, so no
#: safe plan ever moves.
BLOCKED = """
FEATURES
  motion: stopped moving
  obstacle: none near
INITIAL ((motion stopped) (obstacle none))
GOALS ((motion moving))
EVENT obstacle-appears PRECONDS: ((obstacle none)) POSTCONDS: ((obstacle near))
EVENT obstacle-clears PRECONDS: ((obstacle near) (motion stopped)) POSTCONDS: ((obstacle none))
TEMPORAL collision PRECONDS: ((motion moving) (obstacle near)) POSTCONDS: ((failure T)) MIN-DELAY: 2
ACTION start-moving PRECONDS: ((motion stopped) (obstacle none)) POSTCONDS: ((motion moving))
  WORST-CASE-EXEC-TIME: 500 [ms]
ACTION stop PRECONDS: ((motion moving)) POSTCONDS: ((motion stopped)) WORST-CASE-EXEC-TIME: 200 [ms]
"""


def run(capsys, *argv: str) -> tuple[int, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out + out.err


@pytest.fixture()
def blocked(tmp_path: Path) -> Path:
    domain = tmp_path / "blocked.circa"
    domain.write_text(BLOCKED)
    plan = tmp_path / "blocked.yaml"
    plan.write_text("domain: blocked.circa\ncontroller: []\n")
    return plan


def test_synth_gives_the_rover_a_plan_that_moves_and_verify_finds_the_goal(tmp_path, capsys):
    out_plan = tmp_path / "rover.yaml"
    code, text = run(capsys, "synth", str(MODELS / "rover.circa"), "-o", str(out_plan))
    assert code == 0, text
    assert "goal (motion moving): reachable under this plan" in text
    plan = cv.load_plan(out_plan)
    actions = {rule.action for rule in plan.rules}
    assert {"release-brake", "start-drive"} <= actions, actions
    for engine in ("latency", "zone"):
        code, text = run(capsys, str(out_plan), "--engine", engine, "--no-cert", "--format", "json")
        assert code == 0, text
        goals = json.loads(text)["goals"]
        assert goals["reachable"] is True and goals["unmet"] == []
        assert [step["transition"] for step in goals["run"]] == ["release-brake", "start-drive"]
        assert goals["run"][-1]["state"]["motion"] == "moving"


def test_verify_prints_the_goal_section_after_the_verdict(capsys):
    code, text = run(capsys, str(MODELS / "rover.yaml"), "--engine", "zone", "--no-cert")
    assert code == 0
    verdict_line, goal_line = text.splitlines()[0], text.splitlines()[2]
    assert "verified (zone engine)" in verdict_line
    assert goal_line.startswith("Goal (motion moving): reachable under this controller in the exact semantics, in 2 steps")
    assert "1. after 0 s: release-brake" in text and "2. after 0 s: start-drive" in text


def test_the_zone_run_to_the_goal_has_exact_delays_that_meet_the_bounds():
    goals = cv.verify(MODELS / "cassini.yaml", engine="zone").goals
    assert goals.reachable
    elapsed = Fraction(0)
    for step in goals.steps:
        assert isinstance(step.delay, Fraction) and step.delay >= 0
        elapsed += step.delay
    # the insertion begins no earlier than its MIN-DELAY of an hour, and the burn lasts 5700 s
    assert elapsed >= 3600 + 5700
    assert dict(goals.steps[-1].state)["phase"] == "orbit"
    latency = cv.verify(MODELS / "cassini.yaml", engine="latency").goals
    assert len(latency.steps) == len(goals.steps)   # both the fewest steps
    assert all(step.delay is None for step in latency.steps)


def test_an_unreachable_goal_is_reported_with_its_unmet_literal_and_the_verdict_stands(blocked, capsys):
    code, text = run(capsys, str(blocked), "--no-cert")
    assert code == 0
    assert "verified (latency engine)" in text
    assert "Goal (motion moving): NOT reachable under this controller" in text
    assert "no reachable state satisfies (motion moving)" in text
    code, text = run(capsys, str(blocked), "--no-cert", "--engine", "zone", "--format", "json")
    assert code == 0
    data = json.loads(text)
    assert data["verdict"] == "verified"
    assert data["goals"]["reachable"] is False
    assert data["goals"]["unmet"] == ["(motion moving)"]
    assert data["goals"]["run"] == []


def test_synth_says_which_threat_forbids_the_goal(blocked, tmp_path, capsys):
    code, text = run(capsys, "synth", str(blocked.with_suffix(".circa")), "-o", str(tmp_path / "out.yaml"))
    assert code == 0, text                       # a safe plan exists: it never moves
    assert "goal (motion moving): NOT reachable under this plan" in text
    why = next(line for line in text.splitlines() if line.strip().startswith("why:"))
    assert "start-moving" in why and "obstacle-appears" in why and "inappropriate" in why, why
    header = (tmp_path / "out.yaml").read_text().split("domain:")[0]
    assert "# goal (motion moving): NOT reachable under this plan" in header
    result = cv.synthesize(blocked.with_suffix(".circa"))
    assert result.found and result.goals is not None and not result.goals.reachable
    assert "start-moving" in result.goal_reason


def test_sarif_carries_the_goal_as_a_note_and_junit_as_properties(blocked, capsys):
    code, text = run(capsys, str(blocked), "--no-cert", "--format", "sarif")
    assert code == 0
    log = json.loads(text)
    schema = json.loads((Path(__file__).parent / "schemas" / "sarif-schema-2.1.0.json").read_text(encoding="utf-8"))
    assert not list(jsonschema.Draft4Validator(schema).iter_errors(log))
    results = log["runs"][0]["results"]
    assert [r["level"] for r in results] == ["note"]
    assert results[0]["ruleId"] == "circa/goal" and results[0]["properties"]["reachable"] is False
    code, text = run(capsys, str(MODELS / "rover.yaml"), "--no-cert", "--format", "junit")
    assert code == 0
    case = ET.fromstring(text).find(".//testcase")
    assert case.find("failure") is None
    props = {p.get("name"): p.get("value") for p in case.find("properties")}
    assert props == {"goal-reachable": "true", "goal-unmet": "", "slack": "3/5", "slack-transition": "collision",
                     "slack-node": "motion=moving, brake=released, obstacle=near"}   # and the tightest preemption


def test_no_goals_section_without_goals(capsys):
    plan = CASES / "emergency.yaml"
    assert not cv.load_plan(plan).domain.goals
    assert cv.verify(plan).goals is None and cv.verify(plan, engine="zone").goals is None
    code, text = run(capsys, str(plan), "--no-cert", "--format", "json")
    assert code == 0 and "goals" not in json.loads(text)
    code, text = run(capsys, str(plan), "--no-cert")
    assert code == 0 and "Goal" not in text
    code, text = run(capsys, str(plan), "--no-cert", "--format", "sarif")
    assert [r["ruleId"] for r in json.loads(text)["runs"][0]["results"]] == ["circa/slack"]   # no goal note


def test_a_violation_has_no_goal_report(capsys):
    verdict = cv.verify(MODELS / "rover-slow.yaml")
    assert not verdict.verified and verdict.goals is None
    code, text = run(capsys, str(MODELS / "rover-slow.yaml"), "--format", "json")
    assert code == 1 and "goals" not in json.loads(text)


@pytest.mark.parametrize("name", ["cassini.yaml", "rover.yaml", "aircraft.yaml"])
def test_the_zone_run_to_the_goal_replays_in_the_exact_semantics(name):
    """The independent replay of SEMANTICS.md section 3 accepts the run:
    every delay keeps the invariants, every step is an edge whose guard
    holds, and it ends in a goal state, not at FAILURE."""
    from circa_verify.results import Reason, Trace
    from circa_verify.zones.replay import replay_run

    plan = cv.load_plan(MODELS / name)
    goals = cv.verify(plan, engine="zone").goals
    assert goals.reachable and goals.steps
    run = Trace("zone", goals.initial, goals.steps, Reason("failure-outcome", "(a run to the goal)"), goals.initial_rule)
    check = replay_run(plan, run)
    assert check.ok and not check.reaches_failure, check.message
    last = dict(goals.steps[-1].state)
    assert all(lit.holds(last[lit.feature]) for lit in plan.domain.goals)
