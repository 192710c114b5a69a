"""The simulator's exact time grid, its default horizon, and what a plan
needs to be simulated.

SEMANTICS.md section 1: times are exact. The simulator and its replay count
time in integer ticks of a grid at least as fine as :data:`BASE_TICK` that
divides every bound of the plan (MIN-DELAY, MAX-DELAY, WCET, test time, R).
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Sequence

from ..language.errors import InputError
from ..language.model import Plan
from ..semantics.bounds import response_bounds, rule_runtimes

__all__ = ["BASE_TICK", "plan_times", "largest_finite_bound", "default_horizon", "time_grid", "to_ticks",
           "check_simulable"]

#: The coarsest time grid the simulator draws on (1 us).
BASE_TICK = Fraction(1, 1_000_000)


def plan_times(plan: Plan) -> list[Fraction]:
    """Every finite time bound of the domain and plan (MIN-DELAY, MAX-DELAY,
    WCET, test time, the stated and derived response bounds)."""
    times: list[Fraction] = [plan.schedule.test_time]
    for t in plan.domain.transitions:
        for value in (t.min_delay, t.max_delay, t.wcet):
            if value is not None:
                times.append(value)
    times.extend(value for _, value in plan.response)
    if plan.rules:
        times.extend(response_bounds(plan))
    return times


def largest_finite_bound(plan: Plan) -> Fraction:
    """The largest finite delay bound of the domain and plan: MIN-DELAY,
    MAX-DELAY, WCET, test time and every response bound ``R``."""
    return max(plan_times(plan), default=Fraction(0))


def default_horizon(plan: Plan) -> Fraction:
    """Three times :func:`largest_finite_bound` (1 s if every bound is 0)."""
    largest = largest_finite_bound(plan)
    return 3 * largest if largest > 0 else Fraction(1)


def time_grid(values: Sequence[Fraction]) -> Fraction:
    """The coarsest grid, at least as fine as :data:`BASE_TICK`, that divides every value."""
    denominator = BASE_TICK.denominator
    for value in values:
        denominator = denominator * value.denominator // math.gcd(denominator, value.denominator)
    return Fraction(1, denominator)


def to_ticks(value: Fraction, tick: Fraction) -> int:
    """``value`` in whole ticks; ``ValueError`` if it is not on the grid."""
    scaled = value / tick
    if scaled.denominator != 1:
        raise ValueError(f"{value} is not on the grid {tick}")
    return scaled.numerator


def check_simulable(plan: Plan) -> None:
    """Raise :class:`InputError` unless ``plan`` has a controller whose every rule takes time."""
    if plan.rules is None:
        raise InputError(f"{plan.path} has no controller to simulate", hint="run 'circa-verify synth' first")
    runtimes = rule_runtimes(plan.domain, plan.rules, plan.schedule.test_time)
    for rule, runtime in zip(plan.rules, runtimes):
        if runtime <= 0:
            raise InputError(f"rule {rule.index} ({rule.action}) has runtime 0: the loop would stop time")

