"""The response bound ``R`` of each rule, derived from the TAP loop.

SEMANTICS.md section 2 (seed, "Actions" and Fig. 3): the runtime of rule
``i`` is ``r_i = test_time + WORST-CASE-EXEC-TIME(action_i)``; for two
consecutive occurrences ``p -> p'`` of rule ``i`` in the cyclic loop the
separation is the sum of the runtimes at positions ``p .. p'-1``; ``maxsep_i``
is the largest separation (one occurrence: the whole loop) and
``R_i = maxsep_i + r_i``. A plan may state ``R`` per action instead.

This module is the one place that computes ``R``: every engine, exporter,
simulator and the certificate writer call :func:`response_bounds`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from ..language.model import Domain, Rule, Schedule

__all__ = ["RuleTiming", "rule_runtimes", "default_loop", "max_separations", "response_bounds", "rule_timings"]


@dataclass(frozen=True)
class RuleTiming:
    """The timing of one rule: runtime, longest separation, response bound,
    and whether ``R`` was stated in the plan rather than derived."""

    rule: int
    runtime: Fraction
    max_separation: Fraction
    response: Fraction
    stated: bool


def rule_runtimes(domain: Domain, rules: Sequence[Rule], test_time: Fraction) -> tuple[Fraction, ...]:
    """``r_i = test_time + WCET(action_i)`` for every rule."""
    return tuple(test_time + (domain.transition(rule.action).wcet or Fraction(0)) for rule in rules)


def default_loop(rule_count: int) -> tuple[int, ...]:
    """Each rule once, in order (INTERFACE.md section 2)."""
    return tuple(range(rule_count))


def max_separations(loop: Sequence[int], runtimes: Sequence[Fraction]) -> tuple[Fraction, ...]:
    """The longest cyclic separation of each rule's occurrences in ``loop``.

    >>> from fractions import Fraction as F
    >>> max_separations([0, 1, 0], [F(1), F(2)])
    (Fraction(3, 1), Fraction(4, 1))
    """
    positions: dict[int, list[int]] = {}
    for position, rule in enumerate(loop):
        positions.setdefault(rule, []).append(position)
    length = len(loop)
    # prefix[k] = sum of runtimes of loop[0..k-1], over two turns of the loop
    prefix = [Fraction(0)]
    for position in range(2 * length):
        prefix.append(prefix[-1] + runtimes[loop[position % length]])
    result = []
    for rule in range(len(runtimes)):
        occurrences = positions.get(rule)
        if not occurrences:
            raise ValueError(f"rule {rule} does not occur in the loop")
        best = Fraction(0)
        for k, start in enumerate(occurrences):
            end = occurrences[k + 1] if k + 1 < len(occurrences) else occurrences[0] + length
            best = max(best, prefix[end] - prefix[start])
        result.append(best)
    return tuple(result)


def rule_timings(domain: Domain, rules: Sequence[Rule], schedule: Schedule,
                 response: dict[str, Fraction] | None = None) -> tuple[RuleTiming, ...]:
    """Runtime, separation and ``R`` of every rule (the plan is validated
    before this is called: every rule occurs in the loop, runtimes > 0)."""
    runtimes = rule_runtimes(domain, rules, schedule.test_time)
    loop = schedule.loop or default_loop(len(rules))
    separations = max_separations(loop, runtimes)
    stated = response or {}
    timings = []
    for rule, runtime, separation in zip(rules, runtimes, separations):
        if rule.action in stated:
            timings.append(RuleTiming(rule.index, runtime, separation, stated[rule.action], True))
        else:
            timings.append(RuleTiming(rule.index, runtime, separation, separation + runtime, False))
    return tuple(timings)


def response_bounds(plan) -> tuple[Fraction, ...]:
    """``R_i`` for every rule of a plan with a controller, in rule order."""
    if plan.rules is None:
        raise ValueError("the plan has no controller")
    timings = rule_timings(plan.domain, plan.rules, plan.schedule, dict(plan.response))
    return tuple(t.response for t in timings)
