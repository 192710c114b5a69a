"""SARIF 2.1.0 and JUnit XML, as code-scanning and test-report views read them.

The SARIF log is validated against the OASIS 2.1.0 schema shipped in
``tests/schemas/`` (see its README for where it comes from); each result
must point at the line a user would fix. The JUnit report is parsed with
``xml.etree`` and checked for the element structure JUnit consumers expect.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import pytest

from circa_verify.reports.ci_formats import render_junit, render_sarif
from circa_verify.latency.engine import verify_latency
from circa_verify.language.plan import load_plan
from circa_verify.language.times import exact_text
from circa_verify.results import Verdict
from circa_verify.simulator.engine import simulate

from casebook import CASES, SIMULATOR

HERE = Path(__file__).parent
SCHEMA = json.loads((HERE / "schemas" / "sarif-schema-2.1.0.json").read_text(encoding="utf-8"))

zones = pytest.importorskip("circa_verify.zones.engine")


def plan_of(name: str):
    return load_plan(str(CASES / f"{name}.yaml"))


def zone(name: str):
    plan = plan_of(name)
    return plan, zones.verify_zone(plan)


def simulated(name: str):
    plan = plan_of(name)
    report = simulate(plan, runs=50, seed=1, stop_at_first=True)
    return plan, Verdict("simulate", report.failures == 0, report.traces[0] if report.traces else None,
                         {"seconds": 0.5})


@pytest.fixture(scope="module")
def items():
    return [zone("emergency"), zone("fig2"), zone("ghost"), zone("handover-ambiguous"), simulated("handover-split"),
            (plan_of("emergency"), verify_latency(plan_of("emergency")))]


def validate(text: str) -> dict:
    log = json.loads(text)
    validator = jsonschema.Draft4Validator(SCHEMA, format_checker=jsonschema.Draft4Validator.FORMAT_CHECKER)
    errors = sorted(validator.iter_errors(log), key=lambda e: list(e.path))
    assert not errors, "\n".join(f"{list(e.path)}: {e.message}" for e in errors[:5])
    return log


def line_at(uri: str, line: int, base: Path) -> str:
    return (base / uri).read_text(encoding="utf-8").splitlines()[line - 1]


def test_schema_file_is_the_sarif_2_1_0_schema():
    assert SCHEMA["id"].endswith("sarif-schema-2.1.0.json")
    assert SCHEMA["properties"]["version"]["enum"] == ["2.1.0"]
    jsonschema.Draft4Validator.check_schema(SCHEMA)


def errors_of(run: dict) -> list[dict]:
    """The findings of a SARIF run: its error results (a verified plan's
    tightest preemption and its goals are notes)."""
    return [r for r in run["results"] if r["level"] == "error"]


def test_sarif_validates_and_has_one_result_per_violation(items):
    log = validate(render_sarif(items, base=str(HERE)))
    assert log["version"] == "2.1.0"
    assert len(log["runs"]) == 1
    run = log["runs"][0]
    driver = run["tool"]["driver"]
    assert driver["name"] == "circa-verify" and driver["version"]
    rule_ids = [rule["id"] for rule in driver["rules"]]
    violations = [verdict for _, verdict in items if not verdict.verified]
    assert len(errors_of(run)) == len(violations) == 4
    for result in errors_of(run):
        assert result["ruleId"] in rule_ids
        assert rule_ids[result["ruleIndex"]] == result["ruleId"]
        assert "Counterexample" in result["message"]["text"]
    # each verified plan's tightest preemption is a note at its transition's domain line
    notes = [r for r in run["results"] if r["level"] == "note"]
    slacks = [verdict.slack for _, verdict in items if verdict.verified and verdict.slack is not None]
    assert slacks and [r["ruleId"] for r in notes] == ["circa/slack"] * len(slacks)
    for note, slack in zip(notes, slacks):
        assert note["properties"]["slack"]["value"] == exact_text(slack.value)
        assert note["properties"]["slack"]["transition"] == slack.transition in note["message"]["text"]
        where = note["locations"][0]["physicalLocation"]
        assert slack.transition in line_at(where["artifactLocation"]["uri"], where["region"]["startLine"], HERE)


def test_sarif_results_point_at_the_line_at_fault(items):
    run = validate(render_sarif(items, base=str(HERE)))["runs"][0]
    by_plan = {r["properties"]["plan"]: r for r in run["results"]}
    # a missed deadline: the domain line of the transition to failure
    fig2 = by_plan["cases/fig2.yaml"]
    where = fig2["locations"][0]["physicalLocation"]
    assert where["artifactLocation"]["uri"] == "cases/fig2.circa"
    assert "TEMPORAL emergency-failure" in line_at(where["artifactLocation"]["uri"], where["region"]["startLine"], HERE)
    assert fig2["ruleId"] == "circa/deadline"
    # an inappropriate (ghost) action: the plan line of the rule that fires it
    ghost = by_plan["cases/ghost.yaml"]
    where = ghost["locations"][0]["physicalLocation"]
    assert where["artifactLocation"]["uri"] == "cases/ghost.yaml"
    assert "when: {light: T}" in line_at("cases/ghost.yaml", where["region"]["startLine"], HERE)
    related = ghost["relatedLocations"][0]["physicalLocation"]
    assert "ACTION switch-off" in line_at(related["artifactLocation"]["uri"], related["region"]["startLine"], HERE)
    # ambiguity: the first rule, the second as a related location
    ambiguous = by_plan["cases/handover-ambiguous.yaml"]
    first = ambiguous["locations"][0]["physicalLocation"]["region"]["startLine"]
    second = ambiguous["relatedLocations"][0]["physicalLocation"]["region"]["startLine"]
    lines = (CASES / "handover-ambiguous.yaml").read_text().splitlines()
    assert "when: {alarm: T}" in lines[first - 1] and "when: {alarm: T, mode: a}" in lines[second - 1]


def test_sarif_code_flow_follows_the_trace(items):
    run = validate(render_sarif(items, base=str(HERE)))["runs"][0]
    for result, (plan, verdict) in zip(errors_of(run), [i for i in items if not i[1].verified]):
        flow = result["codeFlows"][0]["threadFlows"][0]["locations"]
        assert len(flow) == len(verdict.trace.steps) + 1
        assert flow[-1]["location"]["message"]["text"].endswith("FAILURE") or verdict.trace.reason.kind == "ambiguous"


def test_sarif_without_violations_and_with_absolute_paths(tmp_path):
    plan, verdict = zone("emergency")
    log = validate(render_sarif([(plan, verdict)], base=str(tmp_path)))
    assert errors_of(log["runs"][0]) == []
    assert [r["ruleId"] for r in log["runs"][0]["results"]] == ["circa/slack"]
    assert log["runs"][0]["artifacts"][0]["location"]["uri"].startswith("file:///")
    validate(render_sarif([zone("fig2")], base=str(tmp_path)))


def test_junit_structure(items):
    text = render_junit(items)
    root = ET.fromstring(text.encode("utf-8"))
    assert root.tag == "testsuites"
    suites = root.findall("testsuite")
    assert len(suites) == 1
    suite = suites[0]
    cases = suite.findall("testcase")
    assert len(cases) == len(items) == int(suite.get("tests"))
    violations = sum(1 for _, verdict in items if not verdict.verified)
    assert int(suite.get("failures")) == violations == int(root.get("failures"))
    assert suite.get("errors") == "0"
    float(suite.get("time"))
    for case, (plan, verdict) in zip(cases, items):
        assert case.get("name") == plan.path
        assert case.get("classname", "").startswith("circa-verify.")
        float(case.get("time"))
        failures = case.findall("failure")
        if verdict.verified:
            assert failures == []
            assert "verified" in case.find("system-out").text
        else:
            assert len(failures) == 1
            failure = failures[0]
            assert failure.get("message") == verdict.trace.reason.message
            assert failure.get("type") == verdict.trace.reason.kind
            assert "Counterexample" in failure.text and "Why:" in failure.text


def test_cli_sarif_and_junit(capsys):
    from circa_verify.cli import main

    plans = [str(CASES / "emergency.yaml"), str(CASES / "fig2.yaml")]
    assert main(plans + ["--engine", "zone", "--format", "sarif"]) == 1
    log = validate(capsys.readouterr().out)
    assert len(errors_of(log["runs"][0])) == 1
    assert main(plans + ["--engine", "zone", "--format", "junit"]) == 1
    root = ET.fromstring(capsys.readouterr().out.encode("utf-8"))
    assert [c.get("name") for c in root.iter("testcase")] == plans


#: the emergency alone, failing 3 s after the alert while the button takes 2 s: no
#: controller is fast enough (tests/cases/emergency-slow.circa)
UNPLANNABLE = (CASES / "emergency-slow.circa").read_text(encoding="utf-8")


@pytest.fixture
def gate(tmp_path, monkeypatch):
    """Three plans a merge gate meets in one call: one with a typo (exit 2),
    one with no controller and none possible (R = 4 s is not < 3 s), one that
    verifies. Every report must show all three."""
    (tmp_path / "tight.circa").write_text(UNPLANNABLE)
    (tmp_path / "ok.circa").write_text(UNPLANNABLE.replace("3 [seconds]", "30 [seconds]"))
    (tmp_path / "noplan.yaml").write_text("domain: tight.circa\n")
    (tmp_path / "typo.yaml").write_text("domain: ok.circa\ncontroller:\n  - when: {emergncy: T}\n"
                                        "    do: push-emergency-button\n")
    (tmp_path / "ok.yaml").write_text("domain: ok.circa\ncontroller:\n  - when: {emergency: T}\n"
                                      "    do: push-emergency-button\n")
    monkeypatch.chdir(tmp_path)
    return ["noplan.yaml", "typo.yaml", "ok.yaml"]


def test_sarif_reports_unreadable_and_unplannable_plans(gate, capsys):
    from circa_verify.cli import main

    assert main(gate + ["--no-cert", "--format", "sarif"]) == 2
    run = validate(capsys.readouterr().out)["runs"][0]
    by_rule = {r["ruleId"]: r for r in errors_of(run)}
    assert set(by_rule) == {"circa/no-plan", "circa/input-error"}
    typo = by_rule["circa/input-error"]["locations"][0]["physicalLocation"]
    assert (typo["artifactLocation"]["uri"], typo["region"]) == ("typo.yaml", {"startLine": 3, "startColumn": 12})
    assert "did you mean emergency?" in by_rule["circa/input-error"]["message"]["text"]
    # the unplannable plan points at the transition nothing can preempt
    where = by_rule["circa/no-plan"]["locations"][0]["physicalLocation"]
    assert line_at(where["artifactLocation"]["uri"], where["region"]["startLine"], Path.cwd()) == \
        "TEMPORAL emergency-failure"
    assert "R(push-emergency-button) = 4 s" in by_rule["circa/no-plan"]["message"]["text"]
    assert run["invocations"][0]["executionSuccessful"] is False


def test_junit_reports_unreadable_and_unplannable_plans(gate, capsys):
    from circa_verify.cli import main

    assert main(gate + ["--no-cert", "--format", "junit"]) == 2
    root = ET.fromstring(capsys.readouterr().out.encode("utf-8"))
    cases = {c.get("name"): c for c in root.iter("testcase")}
    assert set(cases) == set(gate)
    assert cases["typo.yaml"].find("error") is not None
    assert cases["noplan.yaml"].find("failure").get("type") == "no-plan"
    assert cases["ok.yaml"].find("failure") is None and cases["ok.yaml"].find("error") is None
    suite = root.find("testsuite")
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("3", "1", "1")


def test_json_reports_unreadable_and_unplannable_plans(gate, capsys):
    from circa_verify.cli import main

    assert main(gate + ["--no-cert", "--format", "json"]) == 2
    data = json.loads(capsys.readouterr().out)
    assert [d["plan"] for d in data] == gate
    assert [d["verdict"] for d in data] == ["no plan found", "bad input", "verified"]
    assert data[1]["location"] == {"file": "typo.yaml", "line": 3, "column": 12}
    why = data[0]["why"]
    assert (why["kind"], why["transition"], why["needed"], why["best"]) == ("deadline", "emergency-failure", "3", "4")
    # a single unplannable plan is one JSON object, like a single verdict
    assert main(["noplan.yaml", "--format", "json"]) == 1
    assert json.loads(capsys.readouterr().out)["verdict"] == "no plan found"


@pytest.mark.parametrize("engine", ["latency", "zone"])
def test_sarif_and_junit_for_every_case_and_engine(engine):
    items = []
    for name in sorted(SIMULATOR):  # every plan the simulator runs on (tests/cases/expected.yaml)
        plan = load_plan(str(CASES / name))
        verdict = verify_latency(plan) if engine == "latency" else zones.verify_zone(plan)
        items.append((plan, verdict))
    run = validate(render_sarif(items, base=str(HERE)))["runs"][0]
    assert len(errors_of(run)) == sum(1 for _, v in items if not v.verified) > 0
    assert len(run["results"]) - len(errors_of(run)) == sum(1 for _, v in items if v.verified and v.slack is not None)
    for result in run["results"]:
        where = result["locations"][0]["physicalLocation"]
        # every result points into one of the user's files, at a real line
        text = line_at(where["artifactLocation"]["uri"], where["region"]["startLine"], HERE)
        assert text.strip()
    root = ET.fromstring(render_junit(items).encode("utf-8"))
    assert len(list(root.iter("testcase"))) == len(items)
    assert len(list(root.iter("failure"))) == len(errors_of(run))


def test_pre_commit_hooks_run_the_command():
    """.pre-commit-hooks.yaml: each hook is well formed, picks the files it
    should, and its entry + args is a working circa-verify invocation."""
    import re

    import yaml

    from circa_verify.cli import main

    hooks = {hook["id"]: hook for hook in yaml.safe_load((HERE.parent / ".pre-commit-hooks.yaml").read_text())}
    assert set(hooks) == {"circa-verify", "circa-verify-lint", "circa-verify-check"}
    for hook in hooks.values():
        assert {"id", "name", "entry", "language", "files"} <= set(hook)
        assert hook["entry"] == "circa-verify" and hook["language"] == "python" and hook["pass_filenames"] is True
    plans = re.compile(hooks["circa-verify"]["files"])
    assert plans.search("models/puma.yaml") and plans.search("robots/plans/arm.yml")
    assert not plans.search("tests/cases/ghost.yaml") and not plans.search("models/puma.circa")
    assert re.search(hooks["circa-verify-lint"]["files"], "models/puma.circa")
    assert re.search(hooks["circa-verify-check"]["files"], "proofs/puma.cert.json")
    verify = hooks["circa-verify"]["args"]
    assert main(verify + [str(CASES / "emergency.yaml")]) == 0
    assert main(verify + [str(CASES / "emergency.yaml"), str(CASES / "ghost.yaml")]) == 1
    assert main(hooks["circa-verify-lint"]["args"] + [str(CASES / "ghost.circa")]) == 0
