"""The TAP loops the planner plans against, and their response bounds.

Seed, "Actions" (the planner and the scheduler in step) and Fig. 3 (a loop
may run a TAP twice); SEMANTICS.md section 2. The planner assumes response
bounds ``H`` per action and asks for a loop of the TAPs it used meeting
them. Every ``R`` here is computed by
:func:`circa_verify.semantics.bounds.rule_timings` (the one place that
computes ``R``) on a loop of placeholder rules, one per action used; loops
the round robin does not give come from
:func:`circa_verify.synthesis.schedule.find_loop`.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

from ..language.model import Rule, Schedule
from ..semantics.bounds import default_loop, rule_runtimes, rule_timings
from ..semantics.cubes import CompiledDomain
from .schedule import find_loop

__all__ = ["loop_responses", "alone_response", "round_robin_responses", "runtimes_of", "loop_meeting", "loop_shapes",
           "SHAPE_TAPS"]

#: The most TAPs whose loop shapes :func:`loop_shapes` enumerates (2^k - 1 shapes).
SHAPE_TAPS = 6


def _rules(c: CompiledDomain, used: Sequence[int]) -> tuple[Rule, ...]:
    """One rule per action of ``used``, in order (their tests do not matter to ``R``)."""
    return tuple(Rule(k, (), c.trans[a].name) for k, a in enumerate(used))


def runtimes_of(c: CompiledDomain, used: Sequence[int], test_time: Fraction) -> tuple[Fraction, ...]:
    """``r = test_time + WCET`` of each action of ``used``."""
    return rule_runtimes(c.domain, _rules(c, used), test_time)


def loop_responses(c: CompiledDomain, used: Sequence[int], test_time: Fraction,
                   loop: Sequence[int]) -> dict[int, Fraction]:
    """``R`` of each action of ``used`` when ``loop`` (positions into
    ``used``) runs their TAPs."""
    timings = rule_timings(c.domain, _rules(c, used), Schedule(test_time=test_time, loop=tuple(loop)))
    return {a: timing.response for a, timing in zip(used, timings)}


def alone_response(c: CompiledDomain, action: int, test_time: Fraction) -> Fraction:
    """``R`` of an action whose TAP runs alone in the loop (``2 r``): the best bound it can get."""
    return loop_responses(c, [action], test_time, (0,))[action]


def round_robin_responses(c: CompiledDomain, used: Sequence[int], test_time: Fraction) -> dict[int, Fraction]:
    """``R`` of each action of ``used`` in the round robin (each TAP once)."""
    return loop_responses(c, used, test_time, default_loop(len(used)))


def loop_meeting(c: CompiledDomain, used: Sequence[int], test_time: Fraction,
                 bounds: dict[int, Fraction]) -> tuple[int, ...] | None:
    """A loop of the rules ``used`` (in order) whose ``R_i <= bounds[a_i]``,
    or None. The scheduler builds it; round robin is tried first."""
    if not used:
        return ()
    rr = default_loop(len(used))
    responses = round_robin_responses(c, used, test_time)
    if all(responses[a] <= bounds[a] for a in used):
        return rr
    runtimes = runtimes_of(c, used, test_time)
    # the scheduler's Max-per is the separation R allows: R = maxsep + r
    max_pers = [bounds[a] - r for a, r in zip(used, runtimes)]
    if any(m < r for m, r in zip(max_pers, runtimes)):
        return None
    result = find_loop(runtimes, max_pers, explain=False)
    return tuple(result.loop) if result.exists else None


def loop_shapes(c: CompiledDomain, used: Sequence[int], test_time: Fraction) -> list[dict[int, Fraction]]:
    """Response bounds of loops in which each TAP of ``used`` appears once
    or twice per turn, its occurrences spread evenly; shortest turn first,
    round robin (all once) left out: the planner has tried it. The seed's
    Fig. 3 loop runs a TAP twice for the same reason (a tight deadline).
    Empty beyond :data:`SHAPE_TAPS` TAPs."""
    if not 1 < len(used) <= SHAPE_TAPS:
        return []
    runtimes = runtimes_of(c, used, test_time)
    shapes = []
    for mask in range(1, 2 ** len(used)):
        counts = [2 if mask >> k & 1 else 1 for k in range(len(used))]
        if all(n == 2 for n in counts):
            continue  # the same separations as round robin
        # staggered phases: the twice-run TAPs spread over each half turn,
        # the once-run ones over the whole turn, so both halves weigh alike
        doubles = [k for k, n in enumerate(counts) if n == 2]
        singles = [k for k, n in enumerate(counts) if n == 1]
        slots = [(Fraction(2 * i + 1, 4 * len(doubles)) + half, 0, k)
                 for i, k in enumerate(doubles) for half in (Fraction(0), Fraction(1, 2))]
        slots += [(Fraction(2 * j + 1, 2 * len(singles)), 1, k) for j, k in enumerate(singles)]
        loop = tuple(k for _, _, k in sorted(slots))
        turn = sum(runtimes[k] for k in loop)
        shapes.append((turn, mask, loop_responses(c, used, test_time, loop)))
    shapes.sort(key=lambda shape: (shape[0], shape[1]))
    return [bounds for _, _, bounds in shapes]
