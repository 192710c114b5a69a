"""The smallest whole-second deadline that verifies a family member, found
by bisection (a member's verdict is monotone in its deadline: a later
deadline leaves every bound of SEMANTICS.md section 4 as it is and only
raises the minimum delay it is compared with). Shared by the scaling
benchmarks of the alarms family (bench_latency.py, bench_zone.py)."""

from __future__ import annotations

from typing import Callable


def smallest_whole_deadline(verifies: Callable[[int], bool], guess: int | None = None) -> int:
    """The smallest whole second ``d`` with ``verifies(d)``; with a guess,
    only ``guess`` and ``guess - 1`` are tried first (0 s is a known
    violation: nothing can preempt in no time)."""
    if guess is not None and verifies(guess) and not verifies(guess - 1):
        return guess
    low, high = 0, 1  # low: known violation, high: to find
    while not verifies(high):
        low, high = high, high * 2
    while high - low > 1:
        middle = (low + high) // 2
        if verifies(middle):
            high = middle
        else:
            low = middle
    return high
