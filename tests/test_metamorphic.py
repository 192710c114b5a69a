"""Metamorphic properties of both engines on random plans.

Neither SEMANTICS.md section 3 nor section 4 has a unit of time: every
guard, invariant, bound and inequality compares sums of delay bounds,
execution times, test times and stated response bounds, all linear and
homogeneous. Multiplying every time of a plan by the same positive factor
therefore cannot change a verdict, nor why a plan fails. Nor can the order
in which features are declared (which only moves BDD variables and the
order of the explicit search), nor the order of the transitions.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import random_plans
from circa_verify.latency.engine import verify_latency
from circa_verify.language.model import Plan, Schedule
from circa_verify.zones.engine import verify_zone

TIMES = [Fraction(1, 2), Fraction(1), Fraction(3, 2), Fraction(2), Fraction(5)]
WCETS = [Fraction(1, 2), Fraction(1)]
FACTORS = [Fraction(1, 3), Fraction(2), Fraction(7, 4), Fraction(1000)]


def _times(value: Fraction | None, factor: Fraction) -> Fraction | None:
    return None if value is None else value * factor


def scaled(plan: Plan, factor: Fraction) -> Plan:
    """The same plan with every time multiplied by ``factor``."""
    transitions = tuple(
        dataclasses.replace(t, min_delay=_times(t.min_delay, factor), max_delay=_times(t.max_delay, factor),
                            wcet=_times(t.wcet, factor))
        for t in plan.domain.transitions)
    domain = dataclasses.replace(plan.domain, transitions=transitions)
    schedule = Schedule(plan.schedule.test_time * factor, plan.schedule.loop)
    response = tuple((action, bound * factor) for action, bound in plan.response)
    return dataclasses.replace(plan, domain=domain, schedule=schedule, response=response)


def reordered(plan: Plan) -> Plan:
    """The same plan with features and transitions declared in reverse."""
    domain = dataclasses.replace(plan.domain, features=plan.domain.features[::-1],
                                 transitions=plan.domain.transitions[::-1])
    return dataclasses.replace(plan, domain=domain)


@st.composite
def timed_plans(draw):
    plan = draw(random_plans.plans(times=TIMES, wcets=WCETS, max_features=2, max_transitions=4,
                                   need_temporal=True, precondition_tests=True))
    test_time = draw(st.sampled_from([Fraction(0), Fraction(0), Fraction(1, 4)]))
    return dataclasses.replace(plan, schedule=Schedule(test_time, ()))


def outcome(verdict) -> tuple[bool, str | None]:
    return verdict.verified, None if verdict.trace is None else verdict.trace.reason.kind


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(timed_plans(), st.sampled_from(FACTORS))
def test_scaling_every_time_keeps_the_latency_verdict(plan, factor):
    assert outcome(verify_latency(scaled(plan, factor))) == outcome(verify_latency(plan))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(timed_plans(), st.sampled_from(FACTORS))
def test_scaling_every_time_keeps_the_zone_verdict(plan, factor):
    assert verify_zone(scaled(plan, factor)).verified == verify_zone(plan).verified


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(timed_plans())
def test_declaration_order_does_not_matter(plan):
    other = reordered(plan)
    assert verify_latency(other).verified == verify_latency(plan).verified
    assert verify_zone(other).verified == verify_zone(plan).verified
