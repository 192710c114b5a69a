"""Plan files (INTERFACE.md section 2): safe YAML with symbols kept, every
field validated with its YAML line and column, and R from the schedule
(SEMANTICS.md section 2, via circa_verify.semantics.bounds)."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from circa_verify.semantics.bounds import response_bounds, rule_timings
from casebook import input_error, located_errors
from circa_verify.language.errors import InputError
from circa_verify.language.model import Domain, Feature, Kind, Literal, Outcome, Transition
from circa_verify.language.plan import PlanLoader, load_plan, plan_from_data

DATA = Path(__file__).parent / "cases"

#: the lamp domain every plan of these tests names (tests/cases/lamp.circa)
LAMP = (DATA / "lamp.circa").read_text(encoding="utf-8")


def write_plan(tmp_path: Path, plan: str, domain: str = LAMP) -> str:
    (tmp_path / "lamp.circa").write_text(domain, encoding="utf-8")
    path = tmp_path / "plan.yaml"
    path.write_text(plan, encoding="utf-8")
    return str(path)


def plan_error(tmp_path: Path, plan: str, line: int, column: int, *fragments: str, domain: str = LAMP) -> str:
    path = write_plan(tmp_path, plan, domain)
    with pytest.raises(InputError) as caught:
        load_plan(path)
    text = str(caught.value)
    assert text.startswith(f"{path}:{line}:{column}: error: "), text
    for fragment in fragments:
        assert fragment in text, text
    return text


# -- loading ---------------------------------------------------------------------------


def test_figure2_plan():
    plan = load_plan(str(DATA / "fig2.yaml"))
    assert plan.domain.path.endswith("fig2.circa")
    (rule,) = plan.rules
    assert rule.action == "push-emergency-button"
    assert rule.describe_test() == "(AND (emergency T) (part-in-gripper nil))"
    assert response_bounds(plan) == (Fraction(4),)
    assert plan.engine is None and plan.certificate is None and plan.response == ()


def test_emergency_response_bounds_exact():
    assert response_bounds(load_plan(str(DATA / "emergency.yaml"))) == (Fraction(4),)
    tight = load_plan(str(DATA / "emergency-tight.yaml"))
    assert tight.response == (("push-emergency-button", Fraction(29999, 1000)),)
    assert response_bounds(tight) == (Fraction(29999, 1000),)
    assert response_bounds(load_plan(str(DATA / "emergency-tie.yaml"))) == (Fraction(30),)


def test_puma_plan_everything():
    plan = load_plan(str(DATA / "puma-interface.yaml"))
    assert [r.action for r in plan.rules] == ["push-emergency-button", "grab", "put-in-box"]
    grab = plan.rules[1]
    (cube,) = grab.test
    by_feature = {lit.feature: lit for lit in cube}
    assert by_feature["part-type"].allowed == {"square", "triangle"}
    assert by_feature["robot-position"].negated
    assert by_feature["robot-position"].allowed == {"over-button", "over-conveyor", "over-table"}
    assert len(plan.rules[2].test) == 2  # a disjunction of two cubes
    assert plan.rules[2].describe_test() == "(OR (part-in-gripper square) (AND (part-in-gripper triangle) (emergency nil)))"
    assert plan.schedule.test_time == Fraction(1, 2) and plan.schedule.loop == (0, 1, 0, 2)
    assert plan.engine == "zone" and plan.certificate == "../proofs/puma.cert.json"
    # r = 2.5, 1, 2; rule 0 at positions 0 and 2: separations 3.5 and 4.5
    timings = rule_timings(plan.domain, plan.rules, plan.schedule, dict(plan.response))
    assert [t.runtime for t in timings] == [Fraction(5, 2), Fraction(1), Fraction(2)]
    assert [t.max_separation for t in timings] == [Fraction(9, 2), Fraction(8), Fraction(8)]
    assert [t.response for t in timings] == [Fraction(7), Fraction(9), Fraction(25, 2)]
    assert [t.stated for t in timings] == [False, False, True]


def test_spans_name_plan_lines():
    plan = load_plan(str(DATA / "puma-interface.yaml"))
    spans = dict(plan.spans)
    assert (spans["domain"].line, spans["domain"].column) == (1, 9)
    assert spans["controller"].line == 2
    assert (spans["rule:0"].line, spans["rule:0"].column) == (3, 5)
    assert spans["rule:1:do"].line == 6 and spans["rule:2:when"].line == 7
    assert spans["schedule.loop"].line == 11 and spans["schedule.test-time"].line == 10
    assert spans["response:put-in-box"].line == 13
    assert spans["engine"].line == 14 and spans["certificate"].line == 15
    assert plan.rules[1].span.line == 5
    assert plan.span_of("rule:0").path == str(DATA / "puma-interface.yaml")


def test_loop_0_1_0_response_bounds(tmp_path):
    path = write_plan(tmp_path, """\
domain: lamp.circa
controller:
  - when: {light: T}
    do: switch-off
  - when: {light: nil, switch: {not: on}}
    do: flip
schedule:
  test-time: 250us
  loop: [0, 1, 0]
""")
    plan = load_plan(path)
    r0 = Fraction(1) + Fraction(1, 4000)
    r1 = Fraction(1, 2) + Fraction(1, 4000)
    # rule 0 at positions 0, 2: separations r0 + r1 and r0; rule 1 once: the whole loop
    assert response_bounds(plan) == (r0 + r1 + r0, (2 * r0 + r1) + r1)


@pytest.mark.parametrize("symbol", ["on", "off", "yes", "no", "true", "false"])
def test_yaml_symbols_stay_symbols(tmp_path, symbol):
    plan = load_plan(write_plan(tmp_path, f"domain: lamp.circa\ncontroller:\n  - when: {{switch: {symbol}}}\n    do: flip\n"))
    (lit,) = plan.rules[0].test[0]
    assert lit.allowed == {symbol} and lit.written == (symbol,)


def test_t_and_nil_are_symbols(tmp_path):
    plan = load_plan(write_plan(tmp_path, "domain: lamp.circa\ncontroller:\n  - when: {light: [T, NIL]}\n    do: flip\n"))
    assert plan.rules[0].test[0][0].allowed == {"T", "nil"}


def test_loader_keeps_booleans_as_strings():
    import yaml

    assert yaml.load("a: off\nb: [yes, no, on, true, False]\nc: 3", Loader=PlanLoader) == {
        "a": "off", "b": ["yes", "no", "on", "true", "False"], "c": 3}


@pytest.mark.parametrize(
    "written, seconds",
    [
        ("29999ms", Fraction(29999, 1000)),
        ("30s", Fraction(30)),
        ("0.1", Fraction(1, 10)),
        ("2.0", Fraction(2)),
        ("12.5s", Fraction(25, 2)),
        ("250us", Fraction(1, 4000)),
        ("'500 ms'", Fraction(1, 2)),
        ("30", Fraction(30)),
        ("1.000001", Fraction(1000001, 1000000)),
    ],
)
def test_times_read_from_text(tmp_path, written, seconds):
    plan = load_plan(write_plan(tmp_path, f"domain: lamp.circa\nschedule:\n  test-time: {written}\n"
                                          f"response:\n  flip: {written}\n"))
    assert plan.schedule.test_time == seconds and isinstance(plan.schedule.test_time, Fraction)
    assert plan.response == (("flip", seconds),)


def test_empty_when_holds_everywhere_and_no_controller(tmp_path):
    plan = load_plan(write_plan(tmp_path, "domain: lamp.circa\ncontroller:\n  - when: {}\n    do: flip\n"))
    assert plan.rules[0].test == ((),) and plan.rules[0].describe_test() == "T"
    bare = load_plan(write_plan(tmp_path, "domain: lamp.circa\nschedule: {test-time: 1ms}\n"))
    assert bare.rules is None and bare.schedule.test_time == Fraction(1, 1000)


def test_keys_are_case_and_underscore_insensitive(tmp_path):
    plan = load_plan(write_plan(tmp_path, "domain: lamp.circa\ncontroller:\n  - when: {LIGHT: t}\n    do: Switch_Off\n"
                                          "schedule:\n  test_time: 1ms\n"))
    assert plan.rules[0].action == "switch-off" and plan.schedule.test_time == Fraction(1, 1000)


def test_plan_from_data_with_fractions(tmp_path):
    write_plan(tmp_path, "domain: lamp.circa\n")
    plan = plan_from_data(
        {"domain": "lamp.circa", "controller": [{"when": {"light": "T"}, "do": "switch-off"}],
         "schedule": {"test-time": Fraction(1, 3), "loop": [0]}, "response": {"switch-off": Fraction(7, 3)}},
        str(tmp_path / "synth.yaml"))
    assert plan.schedule.test_time == Fraction(1, 3)
    assert response_bounds(plan) == (Fraction(7, 3),)
    with pytest.raises(InputError) as caught:
        plan_from_data({"domain": "lamp.circa", "controller": [{"when": {"lihgt": "T"}, "do": "flip"}]},
                       str(tmp_path / "synth.yaml"))
    assert "no feature lihgt (did you mean light?)" in str(caught.value)


def test_plan_from_data_with_given_domain(tmp_path):
    write_plan(tmp_path, "domain: lamp.circa\n")
    from circa_verify.language.grammar import load_domain

    domain = load_domain(str(tmp_path / "lamp.circa"))
    plan = plan_from_data({"controller": [{"when": [{"light": "T"}], "do": "switch-off"}]}, "x.yaml", domain=domain)
    assert plan.domain is domain and plan.rules[0].action == "switch-off"


def test_zero_runtime_rule_is_rejected():
    domain = Domain(
        name=None, path="hand.circa",
        features=(Feature("x", ("T", "nil")),), initial=(), goals=(),
        transitions=(Transition("a", Kind.ACTION, (), (Outcome((("x", "T"),)),), wcet=Fraction(0)),),
    )
    with pytest.raises(InputError) as caught:
        plan_from_data({"controller": [{"when": {"x": "nil"}, "do": "a"}]}, "p.yaml", domain=domain)
    assert "rule 0 takes no time" in str(caught.value)
    lit = Literal("x", frozenset({"nil"}))
    assert lit.holds("nil")


# -- errors, each at its YAML line and column --------------------------------------------------


def test_conformance_bad_name_line_3():
    path = str(DATA / "bad-name.yaml")
    with pytest.raises(InputError) as caught:
        load_plan(path)
    text = str(caught.value)
    assert text.startswith(f"{path}:3:12: error: no feature emergncy (did you mean emergency?)"), text
    assert "  - when: {emergncy: T}" in text and "\n             ^^^^^^^^" in text


#: the errors in plans over the lamp domain: plan text -> where the error is and what it says
#: (tests/located-errors.yaml, section plan, read by casebook.located_errors)
PLAN_ERRORS = located_errors("plan")


@pytest.mark.parametrize("name", list(PLAN_ERRORS))
def test_plan_error_is_located(tmp_path, name):
    text, line, column, fragments = PLAN_ERRORS[name]
    plan_error(tmp_path, text, line, column, *fragments)


def test_loop_checks(tmp_path):
    rules = "domain: lamp.circa\ncontroller:\n  - when: {light: T}\n    do: switch-off\n  - when: {light: nil}\n    do: flip\n"
    plan_error(tmp_path, rules + "schedule:\n  loop: [0, 2]\n", 8, 13, "rule index 2 is out of range",
               "0..1")
    plan_error(tmp_path, rules + "schedule:\n  loop: [0, 0]\n", 8, 9, "rule 1 (do flip) never runs in the loop")
    plan_error(tmp_path, rules + "schedule:\n  loop: []\n", 8, 9, "schedule.loop is empty")
    plan_error(tmp_path, rules + "schedule:\n  loop: [0, one]\n", 8, 13, "a loop entry is a rule index")
    plan_error(tmp_path, rules + "schedule:\n  loop: [0, 1.0]\n", 8, 13, "a loop entry is a rule index")
    plan_error(tmp_path, rules + "schedule:\n  loop: 0\n", 8, 9, "schedule.loop must be a list")
    plan_error(tmp_path, "domain: lamp.circa\nschedule:\n  loop: [0]\n", 3, 9,
               "schedule.loop names rules, but the plan has no controller")


def test_stated_response_below_runtime(tmp_path):
    text = plan_error(tmp_path, "domain: lamp.circa\ncontroller:\n  - when: {light: T}\n    do: switch-off\n"
                                "schedule:\n  test-time: 1ms\nresponse:\n  switch-off: 1s\n", 8, 15,
                      "the response bound 1 s of switch-off is below the runtime of rule 0",
                      "r_0 = test time 1 ms + WORST-CASE-EXEC-TIME 1 s = 1.001 s")
    assert "SEMANTICS.md section 2" in text


def test_stated_response_equal_to_runtime_is_fine(tmp_path):
    plan = load_plan(write_plan(tmp_path, "domain: lamp.circa\ncontroller:\n  - when: {light: T}\n    do: switch-off\n"
                                          "response:\n  switch-off: 1000ms\n"))
    assert response_bounds(plan) == (Fraction(1),)


@pytest.mark.parametrize(
    "written, fragment",
    [
        ("soon", "malformed time 'soon'"),
        ("1:30", "malformed time '1:30'"),
        ("5 parsecs", "unknown time unit 'parsecs'"),
        ("5msec", "unknown time unit 'msec' in '5msec' (did you mean"),
        ("-2s", "cannot be negative"),
        ("[1, 2]", "must be a single value, not a list"),
    ],
)
def test_malformed_times(tmp_path, written, fragment):
    plan_error(tmp_path, f"domain: lamp.circa\nschedule:\n  test-time: {written}\n", 3, 14, fragment)


def test_domain_errors_point_into_the_domain(tmp_path):
    path = write_plan(tmp_path, "domain: lamp.circa\n", domain="EVENT a\n  POSTCONDS: ((x T)\n")
    assert input_error(load_plan, path).startswith(f"{tmp_path / 'lamp.circa'}:2:")


def test_missing_plan_and_bad_bytes(tmp_path):
    assert "no such plan file" in input_error(load_plan, tmp_path / "missing.yaml")
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"domain: lamp.circa\nengine: \xff\n")
    assert input_error(load_plan, path).startswith(f"{path}:2:9: error: the file is not valid UTF-8")
    path.write_bytes(b"domain: lamp.circa\nengine: \x07\n")
    assert input_error(load_plan, path).startswith(f"{path}:2:9: error:")


def test_windows_line_endings_and_lone_cr(tmp_path):
    path = write_plan(tmp_path, "domain: lamp.circa\r\ncontroller:\r\n  - when: {light: on}\r\n    do: flip\r\n")
    with pytest.raises(InputError) as caught:
        load_plan(path)
    text = str(caught.value)
    assert text.startswith(f"{path}:3:19: error: light has no value on"), text
    assert text.split("\n")[1] == "    - when: {light: on}"
    (tmp_path / "plan.yaml").write_bytes(b"# old mac\rdomain: lamp.circa\rengine: \x07\r")
    with pytest.raises(InputError) as caught:
        load_plan(path)
    assert str(caught.value).startswith(f"{path}:3:9: error: YAML cannot contain the character U+0007")


def test_odd_yaml_shapes(tmp_path):
    plan_error(tmp_path, "domain: lamp.circa\ncontroller:\n  - when: {light: {}}\n    do: flip\n", 3, 19,
               "the test of light must be {not: value} or {not: [values]}")
    plan_error(tmp_path, "domain: lamp.circa\n? [a, b]\n: 1\n", 2, 3, "a key of the plan must be a plain name")
    plan_error(tmp_path, "domain: lamp.circa\nengine: " + "[" * 600 + "]" * 600 + "\n", 1, 1,
               "the YAML is nested too deeply")
    with pytest.raises(InputError) as caught:
        load_plan(str(tmp_path))
    assert "is a directory, not a plan file" in str(caught.value)
    with pytest.raises(InputError) as caught:
        plan_from_data(["domain"], str(tmp_path / "p.yaml"))  # type: ignore[arg-type]
    assert "a plan is a mapping" in str(caught.value)


def test_plan_from_data_reads_booleans_as_t_and_nil(tmp_path):
    write_plan(tmp_path, "domain: lamp.circa\n")
    plan = plan_from_data({"domain": "lamp.circa", "controller": [{"when": {"light": True}, "do": "switch-off"},
                                                                  {"when": {"light": False}, "do": "flip"}],
                           "engine": None}, str(tmp_path / "p.yaml"))
    assert [r.test[0][0].allowed for r in plan.rules] == [{"T"}, {"nil"}]
    assert plan.engine is None
    bare = load_plan(write_plan(tmp_path, "domain: lamp.circa\nengine:\ncertificate: ~\ncontroller:\n"))
    assert bare.engine is None and bare.certificate is None and bare.rules is None
