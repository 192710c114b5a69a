"""The models that ship (issue 2, item 6): they load, their plans state the
response bounds their comments derive, and every plan has the verdict its
name promises with both engines.

A plan promises a violation with the line ``# expect: violation`` (the
convention of ``.ci/models.py``), and ``# expect: zone verified`` where only
the latency bounds fail it; every plan that verifies must name a
certificate in ``proofs/``, written by the engine the plan asks for.
"""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import pytest

from circa_verify.semantics.bounds import response_bounds
from circa_verify.language.grammar import load_domain
from circa_verify.latency.engine import verify_latency
from circa_verify.language.model import Kind
from circa_verify.language.plan import load_plan
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.semantics.world import World
from circa_verify.zones.engine import verify_zone

from casebook import MODELS, SHIPPED, column

F = Fraction

#: domain -> (states of the domain, transitions by kind: event, temporal, reliable, action)
DOMAINS = {
    "puma.circa": (384, (2, 2, 0, 5)),
    "cassini.circa": (144, (1, 4, 3, 4)),
    "aircraft.circa": (288, (3, 5, 2, 4)),
    "reactor.circa": (16, (1, 3, 1, 5)),
    "rover.circa": (8, (2, 1, 0, 3)),
    "attitude.circa": (8, (1, 2, 2, 2)),
}

#: plan -> (R per rule as the plan's comments derive them, reachable states
#:          and finest plan-graph nodes)
BOUNDS = {
    "puma.yaml": ([F("7.55"), F("7.05"), F("6.55"), F("12.09"), F("12.09")], (96, 108)),
    "puma-slow.yaml": ([F("11.62"), F("11.12"), F("10.62"), F("10.62"), F("10.62")], None),
    "puma-once-per-loop.yaml": ([F("8.56"), F("8.06"), F("7.56"), F("7.56"), F("7.56")], None),
    "puma-no-table.yaml": ([F("5.53"), F("8.05"), F("7.55")], None),
    "cassini.yaml": ([F("7.55"), F("7.55"), F("6.05"), F("6.55")], (19, 20)),
    "cassini-reactive.yaml": ([F("7.55"), F("7.55"), F("6.05"), F("6.55")], None),
    "aircraft.yaml": ([F("7.05"), F("9.55"), F("8.55"), F("7.55")], (138, 184)),
    "aircraft-no-divert-on-fire.yaml": ([F("7.05"), F("9.55"), F("8.55"), F("7.55")], None),
    "aircraft-overlap.yaml": ([F("7.05"), F("9.55"), F("8.55"), F("7.55")], None),
    "reactor.yaml": ([F("3.4"), F("3.6"), F("3.4"), F("4.1"), F("4.1")], (10, 11)),
    "reactor-no-relief.yaml": ([F("3.3"), F("3.1"), F("3.8"), F("3.8")], None),
    "rover.yaml": ([F("0.75"), F("0.95"), F("0.9")], (6, 6)),
    "rover-slow.yaml": ([F("2.35"), F("2.55"), F("2.5")], None),
    "attitude.yaml": ([F("5"), F("4")], (8, 10)),
    "attitude-no-reacquire.yaml": ([F("4")], None),
}
#: plan -> (latency verdict, zone verdict, R per rule, sizes): the verdicts are
#: the "models" rows of tests/cases/expected.yaml (verified -> True)
LATENCY, ZONE = column("latency", SHIPPED), column("zone", SHIPPED)
PLANS = {name: (LATENCY[name] == "verified", ZONE[name] == "verified", *BOUNDS[name]) for name in BOUNDS}

#: why each violation fails: the reason kinds and transitions a trace may end with
WHY = {
    "puma-slow.yaml": ({"missed-preemption", "deadline"}, {"emergency-failure"}),
    "puma-once-per-loop.yaml": ({"missed-preemption"}, {"emergency-failure"}),
    "puma-no-table.yaml": ({"missed-preemption", "deadline"}, {"part-falls-off-conveyor"}),
    "cassini-reactive.yaml": ({"missed-preemption", "deadline"},
                              {"lost-attitude-on-primary", "insertion-window-missed"}),
    "aircraft-no-divert-on-fire.yaml": ({"missed-preemption", "deadline"}, {"single-engine-range-exceeded"}),
    "aircraft-overlap.yaml": ({"ambiguous"}, None),
    "reactor-no-relief.yaml": ({"missed-preemption", "deadline"}, {"core-damage", "vessel-rupture"}),
    "rover-slow.yaml": ({"missed-preemption", "deadline"}, {"collision"}),
    "attitude-no-reacquire.yaml": ({"missed-preemption", "deadline"}, {"attitude-lost"}),
}

#: plans whose rules are pairwise disjoint on every state, not only the reachable ones
GLOBALLY_DISJOINT = ("puma.yaml", "aircraft.yaml")


def test_every_file_in_models_is_listed():
    assert sorted(p.name for p in MODELS.glob("*.circa")) == sorted(DOMAINS)
    assert sorted(p.name for p in MODELS.glob("*.yaml")) == sorted(PLANS)


@pytest.mark.parametrize("name", sorted(DOMAINS))
def test_domain_loads_with_declared_features(name):
    domain = load_domain(str(MODELS / name))
    states, kinds = DOMAINS[name]
    assert domain.state_count() == states
    assert sum(1 for _ in World(domain).all_states()) == states
    counted = tuple(len(domain.by_kind(k)) for k in (Kind.EVENT, Kind.TEMPORAL, Kind.RELIABLE, Kind.ACTION))
    assert counted == kinds
    assert all(f.declared for f in domain.features), "the shipped models declare every feature"
    assert domain.has_initial and domain.goals, "each model has INITIAL and GOALS"
    assert any(t.leads_to_failure for t in domain.transitions)


@pytest.mark.parametrize("name", sorted(PLANS))
def test_plan_loads_and_keeps_its_promise_in_the_file(name):
    text = (MODELS / name).read_text()
    plan = load_plan(str(MODELS / name))
    latency, zone, _, _ = PLANS[name]
    lines = [line.strip() for line in text.splitlines()]
    assert ("# expect: violation" in lines) == (not latency)
    assert ("# expect: zone verified" in lines) == (zone and not latency)
    assert latency <= zone, "latency-verified implies exact-verified (SEMANTICS.md section 5)"
    assert plan.rules, "every shipped plan has a controller"
    if zone:
        # a plan that verifies asks for the engine that proves it, and names its proof
        assert (plan.engine or "latency") == ("latency" if latency else "zone")
        assert plan.certificate is not None
        assert (MODELS / plan.certificate).resolve().parent == (MODELS.parent / "proofs").resolve()


@pytest.mark.parametrize("name", sorted(name for name, (_, zone, _, _) in PLANS.items() if zone))
def test_shipped_proofs_are_fresh(name, tmp_path, capsys):
    """What CI checks in proofs/: the certificate a run writes today is the
    one that ships, byte for byte, and the checker accepts it."""
    from circa_verify.cli import main

    plan = load_plan(str(MODELS / name))
    shipped = (MODELS / plan.certificate).resolve()
    fresh = tmp_path / "fresh.cert.json"
    assert main([str(MODELS / name), "--cert", str(fresh), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["check", str(shipped)]) == 0
    assert "valid" in capsys.readouterr().out
    fresh_data = json.loads(fresh.read_text())
    shipped_data = json.loads(shipped.read_text())
    # the file paths are relative to each certificate; everything else is the same
    for data in (fresh_data, shipped_data):
        data.pop("files", None)
    assert fresh_data == shipped_data


@pytest.mark.parametrize("name", sorted(PLANS))
def test_response_bounds_are_those_the_comments_derive(name):
    plan = load_plan(str(MODELS / name))
    assert list(response_bounds(plan)) == PLANS[name][2]


@pytest.mark.parametrize("name", GLOBALLY_DISJOINT)
def test_no_two_rules_overlap_anywhere(name):
    plan = load_plan(str(MODELS / name))
    world = World(plan.domain, plan.rules)
    for state in world.all_states():
        holding = [i for i in range(len(plan.rules)) if world.rule_holds(i, state)]
        assert len(holding) <= 1, (world.describe(state), holding)


def _check_verdict(name, verdict):
    latency, zone, _, _ = PLANS[name]
    verified = latency if verdict.engine == "latency" else zone
    assert verdict.verified is verified, (name, verdict.engine, verdict.trace and verdict.trace.reason.message)
    if verified:
        assert verdict.trace is None
        return
    assert verdict.trace is not None
    kinds, transitions = WHY[name]
    reason = verdict.trace.reason
    assert reason.kind in kinds, reason.message
    if transitions is not None:
        assert reason.transition in transitions, reason.message


@pytest.mark.parametrize("name", sorted(PLANS))
def test_zone_engine_gives_the_promised_verdict(name):
    _check_verdict(name, verify_zone(load_plan(str(MODELS / name))))


@pytest.mark.parametrize("name", sorted(PLANS))
def test_latency_engine_gives_the_promised_verdict(name):
    _check_verdict(name, verify_latency(load_plan(str(MODELS / name))))


@pytest.mark.parametrize("name", sorted(PLANS))
def test_finest_plan_graph_gives_the_promised_verdict(name):
    verified, _, _, sizes = PLANS[name]
    graph = explicit_plan_graph(load_plan(str(MODELS / name)))
    assert graph.verified is verified
    if sizes is not None:
        states, nodes = sizes
        assert len({node.state for node in graph.nodes}) == states
        assert len(graph.nodes) == nodes


def test_puma_emergency_margin_is_the_one_the_plan_derives():
    """puma.yaml says the tightest chain leaves L_min = 7.85 s against
    R(push) = 7.55 s; the finest plan graph must agree."""
    plan = load_plan(str(MODELS / "puma.yaml"))
    graph = explicit_plan_graph(plan)
    lows = [b.lmin for b in graph.bounds if b.transition == "emergency-failure"]
    assert min(lows) == F("7.85")
    falls = [b.lmin for b in graph.bounds if b.transition == "part-falls-off-conveyor"]
    assert min(falls) == F("18.31")


def test_lint_accepts_every_shipped_file(capsys):
    from circa_verify.cli import main

    files = sorted(str(p) for p in MODELS.glob("*.circa")) + sorted(str(p) for p in MODELS.glob("*.yaml"))
    assert main(["lint", *files]) == 0
    out = capsys.readouterr().out
    assert "states: 384" in out and "states: 144" in out and "states: 288" in out
