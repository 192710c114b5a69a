"""Property: on random small domains and controllers, the latency engine's
verdict is the verdict of the obviously-correct reference of section 4, on
every installed BDD backend, with and without the coarse pass; every
counterexample replays on the explicit finest plan graph, and every proof
yields a certificate the separate checker accepts."""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import circa_verify.latency as latency
from circa_verify.certificate import write_certificate
from circa_verify.checker import check_certificate
from circa_verify.latency import verify_latency
from circa_verify.model import Domain, Feature, Kind, Literal, Outcome, Plan, Rule, Schedule, Transition
from circa_verify.plangraph import explicit_plan_graph
from circa_verify.symbolic import available_backends

sys.path.insert(0, str(Path(__file__).parent))
from reference_latency import reference_verdict  # noqa: E402
from test_latency import replay  # noqa: E402

BACKENDS = available_backends()
TIMES = [Fraction(1, 2), Fraction(1), Fraction(2), Fraction(3), Fraction(5), Fraction(8), Fraction(12)]


@st.composite
def literals(draw, features, max_size=2):
    chosen = draw(st.lists(st.sampled_from(features), max_size=max_size, unique_by=lambda f: f.name))
    out = []
    for f in chosen:
        allowed = draw(st.lists(st.sampled_from(f.values), min_size=1, max_size=len(f.values) - 1, unique=True))
        out.append(Literal(f.name, frozenset(allowed)))
    return tuple(out)


@st.composite
def outcomes(draw, features, may_fail):
    if may_fail and draw(st.integers(0, 4)) == 0:
        return (Outcome(failure=True),)
    count = draw(st.integers(1, 2))
    result = []
    for _ in range(count):
        chosen = draw(st.lists(st.sampled_from(features), min_size=1, max_size=2, unique_by=lambda f: f.name))
        result.append(Outcome(tuple((f.name, draw(st.sampled_from(f.values))) for f in chosen)))
    return tuple(result)


@st.composite
def plans(draw):
    nfeatures = draw(st.integers(1, 3))
    features = [Feature(f"f{k}", tuple(f"v{j}" for j in range(draw(st.integers(2, 3))))) for k in range(nfeatures)]
    transitions = []
    kinds = draw(st.lists(st.sampled_from([Kind.EVENT, Kind.TEMPORAL, Kind.RELIABLE, Kind.ACTION]),
                          min_size=1, max_size=5))
    kinds.append(Kind.ACTION)
    for k, kind in enumerate(kinds):
        pre = draw(literals(features))
        outs = draw(outcomes(features, may_fail=kind is not Kind.ACTION))
        if kind is Kind.EVENT:
            transitions.append(Transition(f"e{k}", kind, pre, outs))
        elif kind is Kind.TEMPORAL:
            transitions.append(Transition(f"t{k}", kind, pre, outs, min_delay=draw(st.sampled_from(TIMES))))
        elif kind is Kind.RELIABLE:
            low = draw(st.sampled_from(TIMES))
            high = draw(st.sampled_from([t for t in TIMES if t >= low]))
            transitions.append(Transition(f"r{k}", kind, pre, outs, min_delay=low, max_delay=high))
        else:
            transitions.append(Transition(f"a{k}", kind, pre, outs, wcet=draw(st.sampled_from(TIMES[:3]))))
    initial = draw(literals(features, max_size=1))
    domain = Domain("random", "random.circa", tuple(features), initial, (), tuple(transitions), has_initial=True)
    actions = [t.name for t in transitions if t.kind is Kind.ACTION]
    nrules = draw(st.integers(0, 3))
    rules = tuple(
        Rule(i, tuple(draw(literals(features)) for _ in range(draw(st.integers(1, 2)))), draw(st.sampled_from(actions)))
        for i in range(nrules)
    )
    response = ()
    if rules and draw(st.booleans()):
        action = rules[0].action
        wcet = domain.transition(action).wcet
        response = ((action, wcet * draw(st.sampled_from([1, 2, 3]))),)
    return Plan("random.yaml", domain, rules, Schedule(), response)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plans())
def test_engine_equals_reference(plan):
    expected, why = reference_verdict(plan)
    graph = explicit_plan_graph(plan)
    assert graph.verified is expected, why
    for backend in BACKENDS:
        for coarse in (True, False):
            verdict = verify_latency(plan, backend=backend, coarse=coarse)
            assert verdict.verified is expected, (backend, coarse, why)
            if not verdict.verified:
                replay(graph, verdict.trace)
    # the bounds evaluated on enumerated nodes instead of threshold sets
    saved = latency.MAX_THRESHOLDS
    latency.MAX_THRESHOLDS = 0
    try:
        verdict = verify_latency(plan, coarse=False)
    finally:
        latency.MAX_THRESHOLDS = saved
    assert verdict.verified is expected, ("enumerated bounds", why)
    if not verdict.verified:
        replay(graph, verdict.trace)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(plans())
def test_every_proof_is_a_valid_certificate(tmp_path_factory, plan):
    expected, _ = reference_verdict(plan)
    if not expected:
        return
    folder = tmp_path_factory.mktemp("cert")
    domain_file = folder / "random.circa"
    plan_file = folder / "random.yaml"
    domain_file.write_text("; generated\n")
    plan_file.write_text("# generated\n")
    from dataclasses import replace

    located = replace(plan, path=str(plan_file), domain=replace(plan.domain, path=str(domain_file)))
    import circa_verify.plan as plan_module

    for coarse, thresholds in ((True, latency.MAX_THRESHOLDS), (False, latency.MAX_THRESHOLDS), (False, 0)):
        saved = latency.MAX_THRESHOLDS
        latency.MAX_THRESHOLDS = thresholds
        try:
            verdict = verify_latency(located, coarse=coarse, evidence=True)
        finally:
            latency.MAX_THRESHOLDS = saved
        write_certificate(located, verdict, folder / "random.cert.json")
        original = plan_module.load_plan
        plan_module.load_plan = lambda path: located  # the files are stand-ins for the in-memory plan
        try:
            result = check_certificate(str(folder / "random.cert.json"))
        finally:
            plan_module.load_plan = original
        assert result.ok, result.message
