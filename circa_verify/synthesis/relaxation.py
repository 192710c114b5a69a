"""What would have to give when no TAP loop exists, in words.

Seed, "Actions" and Fig. 3; SEMANTICS.md section 2. When no loop exists, :func:`circa_verify.synthesis.schedule.find_loop` says which TAPs clash (a minimal
unschedulable subset, by deletion), the density, and what would have to
give: for each TAP of that subset, the smallest Max-per, and the smallest
runtime, on the grid, that alone would make the whole set schedulable (by
search, with the same exact engine; "at most" when a budget ran out).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from ..language.times import format_time
from .pinwheel import loop_density, solve

__all__ = ["Relaxation", "clashing_core", "relax_each", "explain_failure", "ratio_text"]


@dataclass(frozen=True)
class Relaxation:
    """What would have to give for one TAP, all others unchanged.

    ``kind`` is ``max-per`` (raise the Max-per to ``needed``), ``runtime``
    (lower the runtime to ``needed``) or ``all-max-per`` (``tap`` -1: every
    Max-per times the factor ``needed``). ``needed`` is ``None`` when
    changing this alone does not help, or no value was found within the
    budget (``note`` says which).
    ``proved_minimal`` is false when a budget ran out below ``needed`` (the
    value is then sufficient, perhaps not the smallest change).
    """

    tap: int
    kind: str
    current: Fraction
    needed: Fraction | None
    proved_minimal: bool
    note: str = ""


def _feasible(r: Sequence[Fraction], m: Sequence[Fraction], exact_limit: int) -> bool | None:
    loop, _method, exists, _states = solve(tuple(r), tuple(m), exact_limit)
    return exists


def clashing_core(r, m, exact_limit, deadline) -> tuple[int, ...]:
    """A minimal unschedulable subset of TAPs, by deletion."""
    over = [i for i in range(len(r)) if r[i] > m[i]]
    if over:
        return (over[0],)
    core = list(range(len(r)))
    for i in list(core):
        if time.perf_counter() > deadline or len(core) == 1:
            break
        trial = [j for j in core if j != i]
        if _feasible([r[j] for j in trial], [m[j] for j in trial], exact_limit) is False:
            core = trial
    return tuple(core)


def relax_each(r, m, core, grid, exact_limit, deadline) -> tuple[Relaxation, ...]:
    found = [_relax_all(r, m, exact_limit, deadline)]
    for i in core:
        if time.perf_counter() > deadline:
            break
        found.append(_relax_max_per(r, m, i, grid, exact_limit, deadline))
        if time.perf_counter() > deadline:
            break
        found.append(_relax_runtime(r, m, i, grid, exact_limit, deadline))
    return tuple(found)


def _relax_all(r, m, exact_limit, deadline) -> Relaxation:
    """The smallest common factor (to 1/1000) on every Max-per that makes
    the set schedulable; each TAP once in the loop works from
    ``sum(r) / min(m)`` on, so the search is bounded."""
    step = Fraction(1, 1000)
    high = max(Fraction(1), sum(r) / min(m))
    high = math.ceil(high / step) * step
    low = Fraction(1)
    unknown = False
    while high - low > step and time.perf_counter() <= deadline:
        mid = low + ((high - low) / step // 2) * step
        answer = _feasible(r, [x * mid for x in m], exact_limit)
        if answer is True:
            high = mid
        else:
            unknown = unknown or answer is None
            low = mid
    proved = not unknown and high - low <= step
    return Relaxation(-1, "all-max-per", Fraction(1), high, proved,
                      "" if proved else "the search budget ran out: a smaller factor may do")


def _relax_max_per(r, m, i, grid, exact_limit, deadline) -> Relaxation:
    """The smallest Max-per of TAP ``i`` (on the grid) that makes the set
    schedulable: raising a Max-per never hurts, so the answer is a threshold,
    found by doubling steps and then bisection."""
    def ok(value: Fraction) -> bool | None:
        trial = list(m)
        trial[i] = value
        return _feasible(r, trial, exact_limit)

    low = m[i]                       # known not schedulable
    cap = sum(r) * 4 + max(m)        # beyond this, raising m_i alone is taken not to help
    step = max(grid, math.floor(min(r) / 8 / grid) * grid)
    high = None
    unknown_below = False
    ran_out = False
    while True:
        candidate = m[i] + step
        if candidate > cap:
            break
        if time.perf_counter() > deadline:
            ran_out = True
            break
        answer = ok(candidate)
        if answer is True:
            high = candidate
            break
        if answer is None:
            unknown_below = True
        low = candidate
        step *= 2
    if high is None:
        note = "the search budget ran out" if ran_out else \
            (f"no Max-per up to {_time(cap)} helps" if not unknown_below else "none found (search budget per try ran out)")
        return Relaxation(i, "max-per", m[i], None, False, note)
    high, low, unknown = _bisect(high, low, grid, ok, deadline)
    proved = not (unknown_below or unknown) and high - low <= grid
    return Relaxation(i, "max-per", m[i], high, proved, "" if proved else "a smaller value may do")


def _relax_runtime(r, m, i, grid, exact_limit, deadline) -> Relaxation:
    """The largest runtime of TAP ``i`` below the current one (on the grid)
    that makes the set schedulable: the smallest decrease."""
    def ok(value: Fraction) -> bool | None:
        trial = list(r)
        trial[i] = value
        return _feasible(trial, m, exact_limit)

    smallest = grid
    if smallest >= r[i]:
        return Relaxation(i, "runtime", r[i], None, False, "already on the smallest grid value")
    answer = ok(smallest)
    if answer is not True:
        return Relaxation(i, "runtime", r[i], None, False,
                          "even a runtime of one grid step does not help" if answer is False else
                          "none found (search budget ran out)")
    good, bad, unknown = _bisect(smallest, r[i], grid, ok, deadline)
    proved = not unknown and bad - good <= grid
    return Relaxation(i, "runtime", r[i], good, proved, "" if proved else "perhaps less of a cut suffices")


def _bisect(good: Fraction, bad: Fraction, grid: Fraction, ok, deadline: float) -> tuple[Fraction, Fraction, bool]:
    """Bisect on ``grid`` between a value ``ok`` accepts and one it does not
    (either may be the larger) until they are one grid step apart or time
    is up. Returns the two ends and whether some answer was unknown."""
    unknown = False
    while abs(bad - good) > grid and time.perf_counter() <= deadline:
        low = min(good, bad)
        mid = low + ((abs(bad - good)) / grid // 2) * grid
        answer = ok(mid)
        if answer is True:
            good = mid
        else:
            unknown = unknown or answer is None
            bad = mid
    return good, bad, unknown


def ratio_text(value: Fraction) -> str:
    if value.denominator == 1:
        return str(value.numerator)
    if value.denominator < 10_000:
        return f"{value.numerator}/{value.denominator} = {float(value):.4f}"
    return f"{float(value):.4f}"


def explain_failure(r, m, density, method, exists, core, relaxations, exact_limit) -> str:
    lines = []
    n = len(r)
    if exists is None:
        if method.startswith("constructions"):
            lines.append(f"no loop found by the constructions, and {len(r)} TAPs are too many for the exact search "
                         f"(unknown, not proved impossible); density {ratio_text(density)}")
        else:
            lines.append(f"no loop found within {exact_limit} states of the exact search (unknown, not proved "
                         f"impossible); density {ratio_text(density)}")
        return "\n".join(lines)
    over = [i for i in range(n) if r[i] > m[i]]
    if over:
        lines.append("no loop exists: " + "; ".join(f"TAP {i}'s runtime {_time(r[i])} exceeds its Max-per {_time(m[i])}"
                                                    for i in over))
    elif method == "density":
        lines.append(f"no loop exists: the density sum(runtime/Max-per) = {ratio_text(density)} exceeds 1")
    else:
        lines.append(f"no loop exists (exhaustive search); density {ratio_text(density)}")
    if core:
        core_density = loop_density([r[i] for i in core], [m[i] for i in core])
        lines.append(f"TAPs that cannot share a loop: {', '.join(str(i) for i in core)} (their density {ratio_text(core_density)})")
    for relax in relaxations:
        if relax.kind == "all-max-per":
            if relax.needed is not None:
                qualifier = "" if relax.proved_minimal else "at most "
                lines.append(f"  all Max-pers times {qualifier}{ratio_text(relax.needed)} would do "
                             f"(density {ratio_text(density / relax.needed)})")
            continue
        if relax.needed is None:
            lines.append(f"  TAP {relax.tap}: changing its {relax.kind} alone: {relax.note or 'does not help'}")
            continue
        qualifier = "" if relax.proved_minimal else "at most "
        if relax.kind == "max-per":
            lines.append(f"  TAP {relax.tap}: raise Max-per from {_time(relax.current)} to {qualifier}{_time(relax.needed)}")
        else:
            lines.append(f"  TAP {relax.tap}: cut runtime from {_time(relax.current)} to {_time(relax.needed)}"
                         + ("" if relax.proved_minimal else " (perhaps less of a cut suffices)"))
    return "\n".join(lines)


def _time(value: Fraction) -> str:
    return str(value.numerator) if value.denominator == 1 else format_time(value)
