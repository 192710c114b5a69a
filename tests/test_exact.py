"""Engine ``exact`` (issue 13, items 1 and 5; INTERFACE.md section 3): the
zone engine's verdict by the fastest sound route.

- every case and shipped plan with a zone verdict in expected.yaml gets that
  verdict under ``exact``, including those where the latency bounds are
  pessimistic (latency: violation, zone: verified);
- on random plans, ``exact`` equals ``zone`` always; every exact
  counterexample replays (:mod:`circa_verify.zones.replay`); the route is
  ``latency-proof`` exactly when the latency engine verifies; every zone
  proof is an invariant the separate checker accepts;
- the cut search is only a shortcut: with no room for it, the whole zone
  search answers the same verdict;
- the command line: ``--engine exact``, ``engine: exact`` in a plan, the
  route in text, JSON, SARIF and JUnit, certificates ``check`` accepts and
  counterexamples ``check`` replays.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from hypothesis import HealthCheck, given, settings

import circa_verify as cv
import circa_verify.zones.exact as exact
from circa_verify.cli import main
from circa_verify.latency.engine import verify_latency
from circa_verify.zones.certcheck import check_zone_certificate
from circa_verify.zones.engine import verify_zone
from circa_verify.zones.replay import replay_run

import random_plans
from casebook import CASES, MODELS, SHIPPED, ZONE, column
from test_ci_formats import validate

SHIPPED_ZONE = column("zone", SHIPPED)
SHIPPED_LATENCY = column("latency", SHIPPED)
LATENCY_OF_CASES = column("latency")


def _assert_replays(plan, verdict) -> None:
    result = replay_run(plan, verdict.trace)
    assert result.ok, result.message
    assert result.reaches_failure
    assert verdict.trace.engine == "zone"   # the exact timed run `check` replays


@pytest.mark.parametrize("name", sorted(ZONE))
def test_every_case_gets_its_zone_verdict(name):
    plan = cv.load_plan(CASES / name)
    verdict = cv.verify(plan, engine="exact", evidence=False)
    assert verdict.engine == "exact"
    assert ("verified" if verdict.verified else "violation") == ZONE[name]
    latency_verified = LATENCY_OF_CASES.get(name) == "verified"
    assert (verdict.route == "latency-proof") is latency_verified
    if not verdict.verified:
        _assert_replays(plan, verdict)


@pytest.mark.parametrize("name", sorted(SHIPPED_ZONE))
def test_every_shipped_plan_gets_its_zone_verdict(name):
    verdict = cv.verify(MODELS / name, engine="exact", evidence=False)
    assert ("verified" if verdict.verified else "violation") == SHIPPED_ZONE[name]
    if SHIPPED_LATENCY.get(name) == "violation" and verdict.verified:
        assert verdict.route == "zone"   # only the exact semantics proves it


# -- random plans ------------------------------------------------------------------

TIMES = random_plans.Fraction(1, 2), random_plans.Fraction(1), random_plans.Fraction(3, 2), \
    random_plans.Fraction(2), random_plans.Fraction(3)


def plans():
    return random_plans.plans(times=list(TIMES), wcets=list(TIMES[:2]), max_features=2, max_transitions=4,
                              failure_one_in=4, need_temporal=True, precondition_tests=True, max_cubes=1)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plans())
def test_exact_equals_zone_on_random_plans(plan):
    zone = verify_zone(plan)
    latency = verify_latency(plan)
    verdict = exact.verify_exact(plan, evidence=True)
    assert verdict.engine == "exact"
    assert verdict.verified is zone.verified, (verdict.route, latency.verified)
    assert (verdict.route == "latency-proof") is latency.verified
    if verdict.verified:
        if verdict.route == "zone":   # latency pessimistic here: the zone invariant is the proof
            assert check_zone_certificate({"engine": "zone", "evidence": verdict.evidence}, plan) is None
    else:
        assert verdict.route in ("zone-restricted", "zone")
        _assert_replays(plan, verdict)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plans())
def test_without_the_cut_search_the_whole_zone_search_answers(plan):
    saved = exact.RESTRICTED_ZONES
    exact.RESTRICTED_ZONES = 0
    try:
        verdict = exact.verify_exact(plan)
    finally:
        exact.RESTRICTED_ZONES = saved
    assert verdict.verified is verify_zone(plan).verified
    if verdict.route != "latency-proof":
        assert verdict.route == "zone"
    if not verdict.verified:
        _assert_replays(plan, verdict)


def test_the_cut_search_finds_the_violation_of_the_latency_counterexample():
    plan = cv.load_plan(MODELS / "puma-slow.yaml")
    verdict = cv.verify(plan, engine="exact", evidence=False)
    assert not verdict.verified and verdict.route == "zone-restricted"
    assert verdict.stats["restricted zones explored"] > 0
    # the cut automaton is much smaller than the whole one
    assert verdict.stats["restricted zones explored"] < verify_zone(plan).stats["zones explored"]
    _assert_replays(plan, verdict)


# -- the command line ---------------------------------------------------------------

def test_cli_exact_latency_route_writes_a_latency_certificate_check_accepts(work, capsys):
    cert = work / "emergency.exact.cert.json"
    assert main([str(work / "emergency.yaml"), "--engine", "exact", "--cert", str(cert)]) == 0
    out = capsys.readouterr().out
    assert "verified (exact engine, by the latency engine's proof (SEMANTICS.md s.5" in out
    data = json.loads(cert.read_text())
    assert data["engine"] == "latency"   # the engine whose proof it is
    assert main(["check", str(cert)]) == 0


def test_cli_exact_zone_route_on_a_pessimistic_plan(work, capsys):
    cert = work / "iru-margin.exact.cert.json"
    assert main([str(work / "iru-margin.yaml"), "--engine", "exact", "--cert", str(cert)]) == 0
    out = capsys.readouterr().out
    assert "verified (exact engine, by the whole zone search" in out
    assert json.loads(cert.read_text())["engine"] == "zone"
    assert main(["check", str(cert)]) == 0
    capsys.readouterr()
    assert main([str(work / "iru-margin.yaml"), "--engine", "exact", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["engine"] == "exact" and data["route"] == "zone" and data["verdict"] == "verified"


def test_cli_exact_counterexample_is_timed_and_check_replays_it(work, capsys):
    assert main([str(work / "fig2.yaml"), "--engine", "exact"]) == 1
    out = capsys.readouterr().out
    assert "VIOLATION (exact engine, by a zone search cut to the latency counterexample's states" in out
    assert "after " in out   # exact delays before each step
    trace = work / "fig2.trace.json"
    assert main([str(work / "fig2.yaml"), "--engine", "exact", "--format", "json", "-o", str(trace)]) == 1
    data = json.loads(trace.read_text())
    assert data["route"] == "zone-restricted" and data["verdict"] == "violation"
    capsys.readouterr()
    assert main(["check", str(trace)]) == 0
    assert "valid" in capsys.readouterr().out.lower()


def test_cli_route_in_sarif_and_junit(work, capsys):
    assert main([str(work / "fig2.yaml"), str(work / "emergency.yaml"), "--engine", "exact",
                 "--format", "sarif"]) == 1
    sarif = validate(capsys.readouterr().out)   # the OASIS SARIF 2.1.0 schema
    results = sarif["runs"][0]["results"]
    assert any(r["properties"].get("route") == "zone-restricted" and r["properties"]["engine"] == "exact"
               for r in results)
    assert main([str(work / "fig2.yaml"), str(work / "emergency.yaml"), "--engine", "exact",
                 "--format", "junit"]) == 1
    root = ET.fromstring(capsys.readouterr().out.split("\n", 1)[1])
    routes = {case.get("name").rsplit("/", 1)[-1]: case.find("properties/property[@name='route']").get("value")
              for case in root.iter("testcase")}
    assert routes == {"fig2.yaml": "zone-restricted", "emergency.yaml": "latency-proof"}


def test_engine_exact_in_a_plan_file(work, capsys):
    text = (work / "iru-margin.yaml").read_text()
    plan = work / "iru-margin-exact.yaml"
    plan.write_text(text + "\nengine: exact\n")
    assert main([str(plan), "--no-cert"]) == 0
    assert "verified (exact engine, by the whole zone search" in capsys.readouterr().out
    assert cv.verify(plan, evidence=False).route == "zone"
    misspelt = work / "iru-margin-exakt.yaml"
    misspelt.write_text(text + "\nengine: exakt\n")
    assert main([str(misspelt)]) == 2
    err = capsys.readouterr().err
    assert "unknown engine exakt" in err and "exact" in err


def test_check_refuses_an_exact_counterexample_with_a_wrong_route(work, capsys):
    trace = work / "fig2.trace.json"
    assert main([str(work / "fig2.yaml"), "--engine", "exact", "--format", "json", "-o", str(trace)]) == 1
    data = json.loads(trace.read_text())
    data["route"] = "latency-proof"   # a proof route cannot have found a violation
    trace.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["check", str(trace)]) == 1
    assert "`route` is \"latency-proof\"" in capsys.readouterr().out
    data["engine"], data["route"] = "zone", "zone"   # a route on a zone verdict is not in the format
    trace.write_text(json.dumps(data))
    assert main(["check", str(trace)]) == 1
    assert "only engine exact has a route" in capsys.readouterr().out


def test_exact_stopped_at_a_limit_exits_4_and_says_what_might_answer(work, capsys):
    assert main([str(work / "iru-margin.yaml"), "--engine", "exact", "--timeout", "1us", "--no-cert"]) == 4
    err = capsys.readouterr().err
    assert "stopped at the time limit (--timeout)" in err
    assert "--engine latency alone decides the seed's model" in err
