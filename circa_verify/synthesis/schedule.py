"""The TAP scheduler: a cyclic loop in which every TAP meets its Max-per.

Seed, "CIRCA" (Fig. 3 and 4) and "Actions"; SEMANTICS.md section 2. The loop
is a cyclic sequence of TAP indices (a TAP may occur several times). TAP
``i`` has a runtime ``r_i > 0`` and a Max-per ``m_i``; for two cyclically
consecutive occurrences ``p -> p'`` of ``i`` its separation is the sum of
the runtimes at positions ``p .. p'-1`` (:func:`circa_verify.semantics.bounds.max_separations`,
the one function that computes it, checks every loop returned here). A loop
is *valid* when every TAP's largest separation is at most its Max-per. This
is pinwheel scheduling, with unequal runtimes.

How a loop is found (:func:`find_loop`), in this order:

1. **Necessary conditions**: ``r_i <= m_i`` for every TAP, and the density
   ``sum r_i / m_i <= 1`` (in a loop of length ``T`` TAP ``i`` occurs at
   least ``T / m_i`` times, so ``T >= T * density``). Failing either: none
   exists, proved.
2. **Short loops first** (up to 10 TAPs): the loop with the fewest
   positions, up to ``2n + 2``, by iterative deepening within a budget (the
   loop a user wants to read); then **a short exact search** (below) with a
   small state budget.
3. **Harmonic constructions** (Holte et al. 1989, Chan & Chin 1993): cut time
   into slots of length ``q = max r_i``; TAP ``i`` then needs a slot at least
   every ``w_i = floor(m_i / q)`` slots. Round every window down to
   ``x * 2^k`` (Sx: the base ``x`` ranges over the critical values in
   ``(w_min / 2, w_min]``, which includes Sa's powers of two); windows of
   the form ``x * 2^k`` are harmonic, and harmonic windows of density ``<= 1``
   are always schedulable, by giving each TAP a residue class. With unit
   runtimes this schedules every instance of density ``<= 1/2`` (Sa) and
   more with the best base (Sx). The loop is then checked.
4. **Merged TAPs**: TAPs of equal-sized groups with close windows are
   merged, pair by pair, into virtual TAPs that serve their members in
   round robin (a virtual TAP of ``k`` members and window
   ``min(w) // k`` serves each member within its window); once few enough
   remain, the coarser instance is searched exactly and its loop expanded
   (group sizes are powers of two, so the round robins close within ``k``
   turns). This is what schedules the band between the harmonic bound and
   5/6 (every unit instance of density ``<= 5/6`` is schedulable: Kawamura
   2024), and instances of hundreds of TAPs.
5. **The exact search** with the full budget ``exact_limit`` (up to 24
   TAPs; above that a failure of the constructions is reported as unknown).

The integer engines (the short-loop and exact searches, the harmonic and
merged constructions) are in :mod:`circa_verify.synthesis.pinwheel`; what
would have to give when no loop exists, in
:mod:`circa_verify.synthesis.relaxation`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Iterable, Sequence

from ..semantics.bounds import max_separations
from .pinwheel import DEFAULT_EXACT_LIMIT, common_scale, loop_density, solve
from .relaxation import Relaxation, clashing_core, explain_failure, ratio_text, relax_each

__all__ = [
    "ScheduleResult",
    "find_loop",
    "find_unit_loop",
]


@dataclass(frozen=True)
class ScheduleResult:
    """The scheduler's answer.

    ``exists`` is True (``loop`` is a valid loop, ``separations`` its largest
    separation per TAP, by :func:`circa_verify.semantics.bounds.max_separations`),
    False (none exists: proved) or None (the search budget ran out).
    ``method`` names what found the loop or the proof; ``core`` is a minimal
    set of TAPs without a loop and ``relaxations`` what would have to give.
    """

    loop: tuple[int, ...] | None
    method: str
    density: Fraction
    separations: tuple[Fraction, ...] | None
    explanation: str
    exists: bool | None
    runtimes: tuple[Fraction, ...] = ()
    max_pers: tuple[Fraction, ...] = ()
    states: int = 0
    seconds: float = 0.0
    core: tuple[int, ...] = ()
    relaxations: tuple[Relaxation, ...] = field(default=())

    @property
    def schedulable(self) -> bool:
        return self.exists is True


def _fractions(values: Iterable, what: str) -> tuple[Fraction, ...]:
    result = []
    for value in values:
        if isinstance(value, float):
            raise TypeError(f"{what} must be exact (Fraction or int), not the float {value!r}")
        result.append(Fraction(value))
    return tuple(result)


def _grid_of(values: Sequence[Fraction]) -> Fraction:
    """The coarsest grid every value lies on (the gcd of the values)."""
    scale = common_scale(values)
    g = 0
    for value in values:
        g = math.gcd(g, int(value * scale))
    return Fraction(g or 1, scale)


# -- the public entry points ------------------------------------------------------------

def find_unit_loop(windows: Sequence[int], *, exact_limit: int = DEFAULT_EXACT_LIMIT, explain: bool = True) -> ScheduleResult:
    """Unit-runtime pinwheel: TAP ``i`` must occur at least once in every
    ``windows[i]`` consecutive slots (runtimes 1, Max-per ``windows[i]``)."""
    return find_loop([Fraction(1)] * len(windows), [Fraction(w) for w in windows], exact_limit=exact_limit, explain=explain)


def find_loop(runtimes: Sequence[Fraction], max_pers: Sequence[Fraction], *, exact_limit: int = DEFAULT_EXACT_LIMIT,
              explain: bool = True, grid: Fraction | None = None, budget_seconds: float = 10.0) -> ScheduleResult:
    """A loop in which every TAP's longest separation is within its Max-per.

    ``runtimes`` and ``max_pers`` are exact (Fraction or int, seconds or any
    unit). ``exact_limit`` bounds the states of the exact search. With
    ``explain``, a failure names a minimal clashing set of TAPs and what
    would have to give, searched on ``grid`` (default: the gcd of the
    inputs) within ``budget_seconds``. See the module docstring.
    """
    started = time.perf_counter()
    r = _fractions(runtimes, "runtimes")
    m = _fractions(max_pers, "max_pers")
    if len(r) != len(m):
        raise ValueError(f"{len(r)} runtimes but {len(m)} Max-pers")
    if not r:
        raise ValueError("no TAPs to schedule")
    bad = [i for i, x in enumerate(r) if x <= 0]
    if bad:
        raise ValueError(f"runtimes must be positive (a zero-time loop would let time stop): TAP {bad[0]} has {r[bad[0]]}")
    density = loop_density(r, m)
    outcome = solve(r, m, exact_limit)
    loop, method, exists, states = outcome
    elapsed = time.perf_counter() - started
    if loop is not None:
        loop = _prune(loop, r, m)
        separations = max_separations(loop, r)
        if not all(s <= b for s, b in zip(separations, m)) or len(set(loop)) != len(r):
            raise RuntimeError(f"scheduler bug: {method} produced an invalid loop {loop}")
        return ScheduleResult(loop, method, density, separations,
                              f"loop of {len(loop)} positions found by {method}; density {ratio_text(density)}",
                              True, r, m, states, elapsed)
    if grid is None:
        grid = _grid_of(r + m)
    core: tuple[int, ...] = ()
    relaxations: tuple[Relaxation, ...] = ()
    if explain and exists is False:
        deadline = started + budget_seconds
        core = clashing_core(r, m, exact_limit, deadline)
        relaxations = relax_each(r, m, core, grid, exact_limit, deadline)
    elapsed = time.perf_counter() - started
    text = explain_failure(r, m, density, method, exists, core, relaxations, exact_limit)
    return ScheduleResult(None, method, density, None, text, exists, r, m, states, elapsed, core, relaxations)


def _prune(loop: tuple[int, ...], r: Sequence[Fraction], m: Sequence[Fraction], limit: int = 600) -> tuple[int, ...]:
    """Drop repeated occurrences the loop does not need: removing a position
    only shortens the other TAPs' separations, and is kept when the removed
    TAP's merged separation stays within its Max-per. Loops longer than
    ``limit`` are left as they are."""
    if len(loop) > limit:
        return loop
    scale = common_scale(list(r) + list(m))
    ri = [int(x * scale) for x in r]
    mi = [int(x * scale) for x in m]
    current = list(loop)
    changed = True
    while changed:
        changed = False
        for p in range(len(current)):
            j = current[p]
            if current.count(j) < 2:
                continue
            trial = current[:p] + current[p + 1:]
            # the separation of j across the removed position
            length = len(trial)
            q = (p - 1) % length
            while trial[q] != j:
                q = (q - 1) % length
            gap = 0
            k = q
            while True:
                gap += ri[trial[k]]
                k = (k + 1) % length
                if trial[k] == j:
                    break
            if gap <= mi[j]:
                current = trial
                changed = True
                break
    return tuple(current)
