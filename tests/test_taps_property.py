"""Property: on random small domains and controllers (the latency property
tests' generator), a controller the latency engine verifies compiles into
TAPs whose tests are exact on the reachable states and exclusive across
actions, and whose plan, with the scheduler's loop, verifies again. With
the loop-derived response bounds (no stated R) a loop always exists: the
original loop meets the Max-pers filled above its own separations."""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

from fractions import Fraction

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from circa_verify.semantics.bounds import max_separations
from circa_verify.latency.engine import verify_latency
from circa_verify.language.model import Domain, Feature, Kind, Literal, Outcome, Plan, Rule, Schedule, Transition
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.synthesis.taps import compile_taps
from circa_verify.semantics.world import World

sys.path.insert(0, str(Path(__file__).parent))
from test_latency_property import plans  # noqa: E402


def holds(tap, world, state):
    values = world.decode(state)
    return any(all(lit.holds(values[lit.feature]) for lit in cube) for cube in tap.test)


@st.composite
def guarded_plans(draw):
    """Domains with one-shot threats (temporals to failure) and an action
    that fixes each, controllers with a rule per threat (sometimes split in two by
    another feature, which the compiler may merge), random events that make
    threats and move other features under pending actions (ghosts)."""
    n = draw(st.integers(2, 3))
    threats = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True))
    # a threat feature goes v0 -> v2 (bad) once, and the fix leaves it at v1
    features = [Feature(f"f{k}", ("v0", "v1", "v2") if k in threats else
                        tuple(f"v{j}" for j in range(draw(st.integers(2, 3))))) for k in range(n)]
    transitions = []
    rules = []
    for k in threats:
        f = features[k]
        bad = f.values[2]
        transitions.append(Transition(f"fail{k}", Kind.TEMPORAL, (Literal(f.name, frozenset({bad})),),
                                      (Outcome(failure=True),), min_delay=draw(st.sampled_from([Fraction(30), Fraction(60), Fraction(150)]))))
        transitions.append(Transition(f"fix{k}", Kind.ACTION, (Literal(f.name, frozenset({bad})),),
                                      (Outcome(((f.name, f.values[1]),)),), wcet=draw(st.sampled_from([Fraction(1), Fraction(2), Fraction(3)]))))
        transitions.append(Transition(f"threat{k}", Kind.EVENT, (Literal(f.name, frozenset({f.values[0]})),),
                                      (Outcome(((f.name, bad),)),)))
        # exclusive: a threat defers to the threats listed before it
        before = tuple(Literal(features[j].name, frozenset(features[j].values[:2])) for j in threats[:threats.index(k)])
        other = features[(k + 1) % n]
        if draw(st.booleans()):
            u = other.values[0]
            rules.append(((Literal(f.name, frozenset({bad})), Literal(other.name, frozenset({u}))) + before, f"fix{k}"))
            rules.append(((Literal(f.name, frozenset({bad})), Literal(other.name, frozenset(other.values) - {u})) + before,
                          f"fix{k}"))
        else:
            rules.append(((Literal(f.name, frozenset({bad})),) + before, f"fix{k}"))
    # one-way events on the other features (no cycles): they move the world
    # under pending actions, which makes ghosts
    others = [f for k, f in enumerate(features) if k not in threats]
    for e in range(draw(st.integers(0, 2)) if others else 0):
        g = draw(st.sampled_from(others))
        j = draw(st.integers(0, len(g.values) - 2))
        transitions.append(Transition(f"ev{e}", Kind.EVENT, (Literal(g.name, frozenset({g.values[j]})),),
                                      (Outcome(((g.name, g.values[j + 1]),)),)))
    rules = draw(st.permutations(rules))
    domain = Domain("guarded", "guarded.circa", tuple(features),
                    tuple(Literal(f.name, frozenset({f.values[0]})) for f in features), (), tuple(transitions))
    test_time = draw(st.sampled_from([Fraction(0), Fraction(1, 2)]))
    return Plan("guarded.yaml", domain, tuple(Rule(i, (cube,), action) for i, (cube, action) in enumerate(rules)),
                Schedule(test_time, ()))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(plans())
def test_random_controllers_reverify(plan):
    check_compiled(plan)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(guarded_plans())
def test_guarded_controllers_reverify(plan):
    check_compiled(plan)


def check_compiled(plan):
    if not plan.rules or not verify_latency(plan).verified:
        return
    report = compile_taps(plan)
    event(f"taps={len(report.taps)} stated-R={bool(plan.response)} schedulable={report.schedulable}")
    if not report.taps:
        # no rule applies anywhere reachable: nothing to run, and said so
        assert report.problem
        return
    world = World(plan.domain, plan.rules)
    reachable = {world.encode(dict(n.state)) for n in explicit_plan_graph(plan).nodes}
    for tap in report.taps:
        region = {s for s in reachable if world.rule_of(s) in tap.rules}
        assert {s for s in reachable if holds(tap, world, s)} == region
    for a, b in itertools.combinations(report.taps, 2):
        if a.action != b.action:
            assert not any(holds(a, world, s) and holds(b, world, s) for s in reachable)
    if not plan.response:
        assert report.schedulable, report.problem
    if report.schedulable:
        assert verify_latency(report.compiled).verified
        runtimes = [t.runtime for t in report.taps]
        for tap, sep in zip(report.taps, max_separations(report.schedule.loop, runtimes)):
            assert tap.max_per is None or sep <= tap.max_per
    else:
        assert report.problem
