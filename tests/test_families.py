"""The scaled families of circa_verify.language.families: the text they generate
parses, has the sizes and response bounds the module documents, and the
hand-derived latency threshold of the alarms family is the engines' answer.
"""

from __future__ import annotations

import doctest
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from circa_verify.language import families
from circa_verify.semantics.bounds import response_bounds
from circa_verify.language.grammar import load_domain, parse_domain
from circa_verify.latency.engine import verify_latency
from circa_verify.language.plan import load_plan
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.semantics.world import World
from circa_verify.zones.engine import verify_zone

MODELS = Path(__file__).resolve().parent.parent / "models"


def member(tmp_path: Path, family: str, size: int, *args, **options):
    domain_path, plan_path = families.write_member(tmp_path, family, size, *args, **options)
    return load_domain(str(domain_path)), load_plan(str(plan_path))


def test_doctests():
    assert doctest.testmod(families).failed == 0


# ---------------------------------------------------------------- alarms
@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_alarms_parse_with_three_to_the_n_states(tmp_path, n):
    domain, plan = member(tmp_path, "alarms", n, 40)
    assert domain.state_count() == 3**n
    assert sum(1 for _ in World(domain).all_states()) == 3**n
    assert [f.values for f in domain.features] == [("off", "on", "handled")] * n
    assert len(domain.transitions) == 3 * n
    assert len(plan.rules) == n
    assert [r.action for r in plan.rules] == [f"answer-{k}" for k in range(1, n + 1)]
    for k in range(1, n + 1):
        missed = domain.transition(f"alarm-{k}-missed")
        assert missed.min_delay == 40 and missed.leads_to_failure


@pytest.mark.parametrize("n", [1, 2, 4])
def test_alarms_controller_serves_the_lowest_ringing_alarm(tmp_path, n):
    """Exactly one rule holds where some alarm is on: the lowest one's."""
    domain, plan = member(tmp_path, "alarms", n, 40)
    world = World(domain, plan.rules)
    on = domain.feature("alarm-1").values.index("on")
    for state in world.all_states():
        holding = [i for i in range(n) if world.rule_holds(i, state)]
        ringing = [k for k in range(n) if state[k] == on]
        assert holding == ringing[:1], world.describe(state)


def test_alarms_response_bounds(tmp_path):
    _, plan = member(tmp_path, "alarms", 4, 60, wcet="500ms", test_time="10ms")
    assert response_bounds(plan) == (Fraction("2.55"),) * 4  # (n + 1) * (0.01 + 0.5)
    assert plan.schedule.test_time == Fraction("0.01")


def test_alarms_threshold_formula():
    assert families.alarms_latency_threshold(1) == 2
    assert families.alarms_latency_threshold(13) == 25 * 14
    assert families.alarms_min_whole_deadline(3) == 21
    assert families.alarms_min_whole_deadline(2, wcet="0.5", test_time="0.25") == 7  # 3 * 3 * 0.75 = 6.75


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_alarms_every_combination_is_reachable(tmp_path, n):
    _, plan = member(tmp_path, "alarms", n, families.alarms_min_whole_deadline(n))
    graph = explicit_plan_graph(plan)
    assert len({node.state for node in graph.nodes}) == 3**n


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_alarms_smallest_whole_deadline_is_the_latency_engines(tmp_path, n):
    """The smallest whole-second deadline verifies and one second less does
    not, with the symbolic engine and the explicit finest plan graph."""
    best = families.alarms_min_whole_deadline(n)
    _, good = member(tmp_path / "good", "alarms", n, best)
    _, bad = member(tmp_path / "bad", "alarms", n, best - 1)
    assert verify_latency(good).verified
    assert explicit_plan_graph(good).verified
    verdict = verify_latency(bad)
    assert not verdict.verified
    assert verdict.trace.reason.transition == f"alarm-{n}-missed"  # the one served last
    assert not explicit_plan_graph(bad).verified


@pytest.mark.parametrize("n", [1, 2, 3])
def test_alarms_exact_engine_agrees(tmp_path, n):
    """Latency-verified implies exact-verified (SEMANTICS.md section 5); for
    this family the exact threshold is the same (see the module docstring),
    and a deadline equal to R is missed too (a tie)."""
    best = families.alarms_min_whole_deadline(n)
    _, good = member(tmp_path / "good", "alarms", n, best)
    assert verify_zone(good).verified
    _, bad = member(tmp_path / "bad", "alarms", n, best - 1)
    assert not verify_zone(bad).verified
    _, tie = member(tmp_path / "tie", "alarms", n, n + 1)  # R = (n + 1) * 1 s
    verdict = verify_zone(tie)
    assert not verdict.verified and verdict.trace.reason.kind == "deadline"


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 3), slack=st.integers(-4, 4))
def test_alarms_latency_verdict_is_the_threshold(tmp_path_factory, n, slack):
    deadline = families.alarms_latency_threshold(n) + slack
    if deadline <= 0:
        return
    domain_text, plan_text = families.alarms(n, deadline)
    folder = tmp_path_factory.mktemp("alarms")
    _, plan_path = families.write_family(folder, f"alarms-{n}", domain_text, plan_text)
    assert verify_latency(load_plan(str(plan_path))).verified is (slack > 0)


def test_alarms_domain_only_has_no_controller(tmp_path):
    domain, plan = member(tmp_path, "alarms-domain-only", 3, 25)
    assert plan.rules is None
    assert domain.state_count() == 27
    assert plan.domain.feature_names == domain.feature_names


def test_alarms_reject_bad_parameters():
    with pytest.raises(ValueError):
        families.alarms(0, 10)
    with pytest.raises(TypeError):
        families.alarms(2.0, 10)
    with pytest.raises(ValueError):
        families.alarms(2, Fraction(1, 3))  # no decimal form
    with pytest.raises(ValueError):
        families.alarms(2, 0)
    with pytest.raises(ValueError):
        families.alarms(2, "soon")


# ---------------------------------------------------------------- puma
def test_puma_with_four_shapes_is_the_shipped_model():
    generated = parse_domain(families.puma(4)[0], "puma-4.circa")
    shipped = load_domain(str(MODELS / "puma.circa"))
    assert generated.features == shipped.features
    assert generated.transitions == shipped.transitions
    assert generated.initial == shipped.initial
    assert generated.goals == shipped.goals
    generated_plan = families.puma(4)[1]
    assert "loop: [0, 1, 2, 3, 0, 1, 2, 4]" in generated_plan


@pytest.mark.parametrize("k,known", [(1, None), (2, None), (3, 1), (6, None), (9, 4), (5, 5)])
def test_puma_family_sizes_and_split(tmp_path, k, known):
    domain, plan = member(tmp_path, "puma", k, known)
    assert domain.state_count() == 96 * k
    shapes = domain.feature("type-of-conveyor-part").values
    assert shapes == families.puma_shapes(k)
    count = k // 2 if known is None else known
    names = {t.name for t in domain.actions}
    assert ("pickup-known-part-from-conveyor" in names) == (count > 0)
    assert ("pickup-unknown-part-from-conveyor" in names) == (count < k)
    if count:
        pick = domain.transition("pickup-known-part-from-conveyor")
        type_literal = [lit for lit in pick.pre if lit.feature == "type-of-conveyor-part"][0]
        assert type_literal.allowed == frozenset(shapes[:count])


@pytest.mark.parametrize("k", [1, 2, 6, 12])
def test_puma_family_verifies(tmp_path, k):
    _, plan = member(tmp_path, "puma", k)
    latency = verify_latency(plan)
    assert latency.verified
    graph = explicit_plan_graph(plan)
    assert graph.verified
    # 24 reachable states per shape (18 when no shape is known: nothing is packed)
    reachable = len({node.state for node in graph.nodes})
    assert reachable == (18 if k == 1 else 24 * k)
    assert verify_zone(plan).verified


def test_puma_domain_only(tmp_path):
    domain, plan = member(tmp_path, "puma-domain-only", 5)
    assert plan.rules is None and domain.state_count() == 480


def test_puma_shape_names():
    assert families.puma_shapes(3) == ("square", "rectangle", "triangle")
    many = families.puma_shapes(14)
    assert len(set(many)) == 14 and many[-1] == "shape-14"


# ---------------------------------------------------------------- files
def test_write_family_refuses_a_plan_naming_another_domain(tmp_path):
    domain_text, plan_text = families.alarms(2, 10)
    with pytest.raises(ValueError, match="alarms-2.circa"):
        families.write_family(tmp_path, "other", domain_text, plan_text)


def test_write_member_names_the_families():
    with pytest.raises(ValueError, match="alarms"):
        families.write_member("/nonexistent", "no-such-family", 2)


@pytest.mark.parametrize("family, size, args", [("alarms", 3, (21,)), ("alarms-domain-only", 2, (10,)),
                                                ("puma", 4, ()), ("puma-domain-only", 3, ())])
def test_load_member_is_the_written_member_loaded(tmp_path, family, size, args):
    loaded = families.load_member(family, size, *args)
    read = load_plan(str(families.write_member(tmp_path, family, size, *args)[1]))
    assert loaded.path == read.path.rsplit("/", 1)[1]
    assert (loaded.rules, loaded.schedule.test_time, loaded.schedule.loop) == (read.rules, read.schedule.test_time,
                                                                              read.schedule.loop)
    assert loaded.domain.transitions == read.domain.transitions and loaded.domain.features == read.domain.features
    if loaded.rules is not None:
        assert verify_latency(loaded).verified is verify_latency(read).verified
    with pytest.raises(ValueError, match="alarms"):
        families.load_member("no-such-family", 2)
