"""``circa-verify margin`` (issue 14, item 1): exact critical values.

Every critical value asserted here is also confirmed by verifying the plan
at it and just on the other side (``_confirm``), so a wrong boundary fails
even where the expected value was derived by hand.
"""

from __future__ import annotations

import json
import sys
from fractions import Fraction
from pathlib import Path

import jsonschema
import pytest
from hypothesis import HealthCheck, given, settings

from circa_verify import api
from circa_verify.cli import main
from circa_verify.language.errors import InputError
from circa_verify.language.families import alarms_latency_threshold, load_member, write_member
from circa_verify.margins import parameter_range, plan_parameters, simplest_between, with_value
from circa_verify.margins.parameters import HURTING, Parameter

sys.path.insert(0, str(Path(__file__).parent))
import random_plans  # noqa: E402

SCHEMA = json.loads((Path(__file__).parent / "schemas" / "margin.schema.json").read_text())
TINY = Fraction(1, 10**6)   # far nearer than any change of the plans below (grids of 1 s and 10 ms)


def _parameter(plan, kind: str, name: str | None) -> Parameter:
    return next(p for p in plan_parameters(plan) if p.kind == kind and p.name == name)


def _verified(plan, parameter: Parameter, value: Fraction, engine: str) -> bool:
    return api.verify(with_value(plan, parameter, value), engine, evidence=False).verified


def _confirm(plan, parameter: Parameter, margin, engine: str, plan_verified: bool) -> None:
    """At the critical value the verdict is ``critical_verdict``; on the plan's
    side of it the plan's verdict, beyond it the other."""
    way = HURTING[parameter.kind] * (1 if plan_verified else -1)
    at = margin.critical
    legal = parameter_range(plan, parameter)
    assert _verified(plan, parameter, at, engine) == (margin.critical_verdict == "verified")
    before, beyond = at - way * TINY, at + way * TINY
    if at != parameter.value and legal.contains(before):
        assert _verified(plan, parameter, before, engine) == plan_verified
    if margin.critical_verdict == ("verified" if plan_verified else "violation"):
        assert legal.contains(beyond) and _verified(plan, parameter, beyond, engine) != plan_verified


def _margin(plan, engine: str, selector: str):
    report = api.margins(plan, engine, params=[selector])
    assert len(report.margins) == 1
    return report, report.margins[0]


# -- the alarms family: the lowest-priority alarm's deadline ------------------

@pytest.mark.parametrize("engine", ["latency", "zone"])
@pytest.mark.parametrize("n", [2, 3])
def test_alarms_deadline_critical_is_the_latency_threshold(n, engine):
    threshold = alarms_latency_threshold(n)
    plan = load_member("alarms", n, threshold + 1)
    report, margin = _margin(plan, engine, f"min-delay(alarm-{n}-missed)")
    assert report.verdict == "verified"
    assert (margin.value, margin.critical, margin.critical_verdict) == (threshold + 1, threshold, "violation")
    assert margin.margin == 1
    assert margin.method in ("structure", "search")
    # confirmed: a violation at D*, verified just above it
    parameter = _parameter(plan, "min-delay", f"alarm-{n}-missed")
    assert not _verified(plan, parameter, threshold, engine)
    assert _verified(plan, parameter, threshold + TINY, engine)


def test_alarms_deadline_through_the_command_line(tmp_path, capsys):
    _, plan_path = write_member(tmp_path, "alarms", 3, alarms_latency_threshold(3) + 1)
    assert main(["margin", str(plan_path), "--engine", "zone", "--param", "min-delay(alarm-3-missed)",
                 "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    jsonschema.Draft4Validator(SCHEMA).validate(data)
    assert data["engine"] == "zone" and data["verdict"] == "verified"
    assert [(m["kind"], m["name"], m["value"], m["critical"], m["critical_verdict"]) for m in data["margins"]] == \
        [("min-delay", "alarm-3-missed", "21", "20", "violation")]


def test_alarms_test_time_against_the_closed_form():
    # R = (n + 1)(test_time + wcet) and the latency bounds verify iff deadline > (2n - 1) R
    for n in (2, 3):
        deadline = alarms_latency_threshold(n) + 1
        plan = load_member("alarms", n, deadline)
        _, margin = _margin(plan, "latency", "test-time")
        expected = deadline / ((2 * n - 1) * (n + 1)) - 1
        assert (margin.critical, margin.critical_verdict) == (expected, "violation")
        _confirm(plan, _parameter(plan, "test-time", None), margin, "latency", True)


def test_alarms_wcet_against_the_closed_form():
    # n = 1: R = 2 * wcet and the plan verifies iff deadline > R
    plan = load_member("alarms", 1, 3)
    _, margin = _margin(plan, "latency", "wcet(answer-1)")
    assert (margin.critical, margin.critical_verdict) == (Fraction(3, 2), "violation")
    _confirm(plan, _parameter(plan, "wcet", "answer-1"), margin, "latency", True)
    # n >= 2, only answer-n's wcet w moving: R_i = S + r_i with S = (n - 1) + w; the chain of
    # alarm n dwells n times in R_n and once in each other R_k: deadline > 2n(n - 1) + (3n - 1) w
    for n in (2, 3):
        deadline = alarms_latency_threshold(n) + 1
        plan = load_member("alarms", n, deadline)
        _, margin = _margin(plan, "latency", f"wcet(answer-{n})")
        assert (margin.critical, margin.critical_verdict) == ((deadline - 2 * n * (n - 1)) / (3 * n - 1), "violation")
        _confirm(plan, _parameter(plan, "wcet", f"answer-{n}"), margin, "latency", True)


def test_zone_criticals_are_true_boundaries_on_alarms():
    plan = load_member("alarms", 2, alarms_latency_threshold(2) + 1)
    report = api.margins(plan, "zone")
    assert report.verdict == "verified" and len(report.margins) == 5
    for margin in report.margins:
        assert margin.critical is not None
        _confirm(plan, _parameter(plan, margin.kind, margin.name), margin, "zone", True)
    # the latency bounds are sound for the exact semantics: they cannot allow more
    latency = {(m.kind, m.name): m.critical for m in api.margins(plan, "latency").margins}
    for margin in report.margins:
        if HURTING[margin.kind] > 0:
            assert latency[margin.kind, margin.name] <= margin.critical
        else:
            assert latency[margin.kind, margin.name] >= margin.critical


# -- repair hints ---------------------------------------------------------------

def test_repair_hint_on_a_failing_alarms_plan(capsys, tmp_path):
    # at deadline D* the latency bounds tie: answer-2's wcet must go below its 1 s
    plan = load_member("alarms", 2, alarms_latency_threshold(2))
    report, margin = _margin(plan, "latency", "wcet(answer-2)")
    assert report.verdict == "violation"
    assert (margin.critical, margin.critical_verdict, margin.margin) == (1, "violation", 0)
    _confirm(plan, _parameter(plan, "wcet", "answer-2"), margin, "latency", False)
    _, plan_path = write_member(tmp_path, "alarms", 2, alarms_latency_threshold(2))
    assert main(["margin", str(plan_path), "--param", "wcet(answer-2)", "--param", "min-delay(alarm-2-missed)"]) == 0
    out = capsys.readouterr().out
    assert "Repair hints" in out
    assert "verifies if WORST-CASE-EXEC-TIME of answer-2 is below 1 s" in out
    assert "verifies if MIN-DELAY of alarm-2-missed is above 9 s" in out


def test_puma_slow_repair_hints():
    plan = api.load_plan("models/puma-slow.yaml")
    report = api.margins(plan, "latency", params=["min-delay(emergency-failure)", "wcet(pack-part-in-box)",
                                                  "wcet(push-emergency-button)"])
    assert report.verdict == "violation"
    by = {m.name: m for m in report.margins}
    # the chain of its comment: ghost pick-up 10.62 + pack 11.12 + push 11.62, and the node's own 11.62
    light = by["emergency-failure"]
    assert (light.critical, light.critical_verdict) == (Fraction("44.98"), "violation")
    _confirm(plan, _parameter(plan, "min-delay", "emergency-failure"), light, "latency", False)
    # no execution time alone repairs it: even 1 us leaves the chain above 30 s
    for name in ("pack-part-in-box", "push-emergency-button"):
        assert by[name].critical is None and "down to 0 s" in by[name].note
        assert not _verified(plan, _parameter(plan, "wcet", name), Fraction(1, 10**6), "latency")


# -- --param and bad input -------------------------------------------------------

def test_param_selects_in_plan_order():
    report = api.margins("models/puma.yaml", params=["test-time", "WCET(Pack_Part_In_Box)"])
    assert [(m.kind, m.name) for m in report.margins] == [("wcet", "pack-part-in-box"), ("test-time", None)]


@pytest.mark.parametrize("selector, expected", [
    ("wcet(pack-part-in-bx)", "did you mean pack-part-in-box"),
    ("wecet(grab)", "unknown parameter kind 'wecet'"),
    ("test-time(x)", "takes no name"),
    ("max-delay(emergency-failure)", "only a reliable-temporal has a MAX-DELAY"),
    ("min-delay", "min-delay names a transition"),
    ("response(push-emergency-button)", "states no response bound"),
    ("wcet(", "is not KIND(NAME)"),
])
def test_bad_param_is_bad_input(selector, expected, capsys):
    assert main(["margin", "models/puma.yaml", "--param", selector]) == 2
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err


def test_bad_param_from_the_api_raises_input_error():
    with pytest.raises(InputError, match="did you mean"):
        api.margins("models/puma.yaml", params=["min-delay(emergency-failur)"])


def test_several_plans_give_a_list_and_a_bad_one_exit_2(tmp_path, capsys):
    missing = tmp_path / "missing.yaml"
    assert main(["margin", "models/rover.yaml", str(missing), "--param", "test-time", "--format", "json"]) == 2
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert isinstance(data, list) and len(data) == 2
    jsonschema.Draft4Validator(SCHEMA).validate(data[0])
    assert data[1]["verdict"] == "bad input" and "missing.yaml" in captured.err


def test_text_table_has_units_and_methods(capsys):
    assert main(["margin", "models/puma.yaml", "--param", "min-delay(emergency-failure)", "--param", "test-time"]) == 0
    out = capsys.readouterr().out
    assert "models/puma.yaml: verified (latency engine)" in out
    assert "MIN-DELAY of emergency-failure" in out and "30 s" in out and "29.7 s" in out
    assert "the test time" in out and "10 ms" in out and "25 ms" in out
    assert "violation" in out


def test_ranges_and_simplest_fraction():
    plan = api.load_plan("models/puma.yaml")
    wcet = parameter_range(plan, _parameter(plan, "wcet", "pack-part-in-box"))
    assert wcet.low == 0 and wcet.low_open and wcet.high is None
    assert not wcet.contains(Fraction(0)) and wcet.contains(TINY)
    deadline = parameter_range(plan, _parameter(plan, "min-delay", "emergency-failure"))
    assert deadline.contains(Fraction(0)) and not deadline.contains(Fraction(-1))
    assert simplest_between(Fraction(21, 10), Fraction(215, 100)) == Fraction(15, 7)
    assert simplest_between(Fraction(21, 10), Fraction(22, 10)) == Fraction(11, 5)
    assert simplest_between(Fraction(1, 3), Fraction(1, 3)) == Fraction(1, 3)


# -- property: on random plans, every critical value is a true boundary ----------

TIMES = [Fraction(1, 2), Fraction(1), Fraction(2), Fraction(3), Fraction(5), Fraction(8)]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_plans.plans(times=TIMES, wcets=TIMES[:3], need_temporal=True, max_transitions=4))
def test_random_plans_critical_values_are_boundaries(plan):
    verdict = api.verify(plan, "latency", evidence=False)
    report = api.margins(plan, "latency")
    assert report.verdict == ("verified" if verdict.verified else "violation")
    for margin in report.margins:
        parameter = _parameter(plan, margin.kind, margin.name)
        if margin.critical is None:
            continue
        assert parameter_range(plan, parameter).contains(margin.critical)
        _confirm(plan, parameter, margin, "latency", verdict.verified)


def test_margin_honours_the_timeout(capsys):
    assert main(["margin", "models/puma.yaml", "--timeout", "1us"]) == 4
    captured = capsys.readouterr()
    assert "stopped at the time limit (--timeout)" in captured.err and "no verdict" in captured.err
    assert "fewer parameters (--param KIND(NAME))" in captured.err
    assert "critical" not in captured.out


def test_a_plan_without_controller_is_synthesized_first(tmp_path):
    (tmp_path / "puma.circa").write_text(Path("models/puma.circa").read_text())
    (tmp_path / "plan.yaml").write_text("domain: puma.circa\nschedule:\n  test-time: 10ms\n")
    report = api.margins(tmp_path / "plan.yaml", "latency", params=["test-time"])
    assert report.stats["synthesized"] and report.verdict == "verified"
    margin = report.margins[0]
    assert margin.critical is not None and margin.critical > margin.value
    synthesized = api.synthesize(api.load_plan(tmp_path / "plan.yaml")).plan
    _confirm(synthesized, _parameter(synthesized, "test-time", None), margin, "latency", True)


def test_engine_exact_agrees_with_zone_on_a_margin():
    plan = load_member("alarms", 2, alarms_latency_threshold(2) + 1)
    exact = _margin(plan, "exact", "wcet(answer-1)")[1]
    zone = _margin(plan, "zone", "wcet(answer-1)")[1]
    assert (exact.critical, exact.critical_verdict) == (zone.critical, zone.critical_verdict) == (Fraction(5, 4), "violation")


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_plans.plans(times=TIMES, wcets=TIMES[:3], need_temporal=True, max_transitions=3, max_features=2))
def test_random_plans_zone_critical_values_are_boundaries(plan):
    verdict = api.verify(plan, "zone", evidence=False)
    report = api.margins(plan, "zone")
    for margin in report.margins:
        if margin.critical is not None:
            _confirm(plan, _parameter(plan, margin.kind, margin.name), margin, "zone", verdict.verified)


def test_quiet_is_one_line_per_plan(capsys):
    assert main(["margin", "models/rover.yaml", "models/rover-slow.yaml", "--param", "test-time", "--quiet"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == ["models/rover.yaml: verified (latency engine): tightest the test time, critical 150 ms "
                     "(margin 150 ms)",
                     "models/rover-slow.yaml: violation (latency engine): nearest repair: verifies if the test "
                     "time is below 150 ms"]
