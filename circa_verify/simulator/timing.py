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
from ..language.times import format_time
from ..semantics.bounds import default_loop, response_bounds, rule_runtimes

__all__ = ["BASE_TICK", "plan_times", "largest_finite_bound", "default_horizon", "time_grid", "to_ticks",
           "check_simulable", "MAX_RUNS", "MAX_LOOP_TURNS", "loop_turn", "check_workload"]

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



#: The most runs one simulation does (INTERFACE.md section 3: no work that
#: cannot finish); ``--timeout`` bounds the time as well.
MAX_RUNS = 1_000_000
#: The most turns of the TAP loop one simulation simulates, over all runs
#: (``runs * horizon / loop_turn``): about 200 us each (BENCHMARKS.md,
#: simulator), so the bound is some hours of work.
MAX_LOOP_TURNS = 100_000_000


def loop_turn(plan: Plan) -> Fraction:
    """The time one turn of the TAP loop takes when every test holds: the
    sum of ``r_i`` over ``schedule.loop`` (SEMANTICS.md section 2)."""
    rules = plan.rules or ()
    runtimes = rule_runtimes(plan.domain, rules, plan.schedule.test_time)
    return sum((runtimes[i] for i in (plan.schedule.loop or default_loop(len(rules)))), Fraction(0))


def check_workload(plan: Plan, runs: int, horizon: Fraction) -> None:
    """Raise :class:`InputError` for a simulation it would take days to
    finish: more than :data:`MAX_RUNS` runs, or more than
    :data:`MAX_LOOP_TURNS` loop turns in all."""
    if runs > MAX_RUNS:
        raise InputError(f"{runs:,} runs is more than simulate does in one command (at most {MAX_RUNS:,})",
                         hint="run fewer (the seed picks other runs: --seed), or several commands")
    turn = loop_turn(plan)
    if turn <= 0:
        return
    turns = runs * horizon / turn
    if turns > MAX_LOOP_TURNS:
        per_run = horizon / turn
        shown = f"{float(per_run):.3g}" if per_run >= 10**6 else f"{int(per_run):,}"
        raise InputError(f"{runs:,} runs of {format_time(horizon)} are {float(turns):.3g} turns of the TAP loop "
                         f"(one turn takes {format_time(turn)}, {shown} per run): more than the "
                         f"{MAX_LOOP_TURNS:,} turns simulate does in one command",
                         hint="give a shorter --horizon or fewer --runs (the default horizon is 3 times "
                              "the largest finite bound)")
