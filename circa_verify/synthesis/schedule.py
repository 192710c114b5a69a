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

The exact search walks the graph of states "time since the start of each
TAP's last occurrence" ``a = (a_1..a_n)``, integers on a common grid.
Appending TAP ``j`` leads to ``a_j := r_j``, ``a_i := a_i + r_j`` (``i != j``);
a state is alive only while ``a_i <= m_i`` for every ``i``, since ``a_i`` only
grows until ``i`` runs again and its separation is then ``a_i``. A valid loop
is exactly a cycle of this graph (every TAP occurs in a cycle, since its
``a_i`` would grow without bound otherwise, and going around the cycle
repeats each separation), and every cycle is reachable from the all-zero
start (one turn of a valid loop from there ends in that loop's own states).
**Termination**: every ``a_i`` is a sum of runtimes in ``[0, m_i]``, so at
most ``prod (m_i / g + 1)`` states exist on the grid ``g``; the depth-first
search visits each at most once (states are coloured on the path / dead) and
stops at the first back edge (a loop) or when every reachable state is dead
(no loop: proved). States that fail a one-shot deadline test (the next
occurrence of every TAP, by Jackson's earliest-due-date rule, which is exact
for one job per TAP) are dead and pruned; TAPs with equal runtime and
Max-per are interchangeable, and states are taken up to that symmetry.

When no loop exists, :func:`find_loop` says which TAPs clash (a minimal
unschedulable subset, by deletion), the density, and what would have to
give: for each TAP of that subset, the smallest Max-per, and the smallest
runtime, on the grid, that alone would make the whole set schedulable (by
search, with the same exact engine; "at most" when a budget ran out).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Iterable, Sequence

from ..semantics.bounds import max_separations
from ..language.times import format_time

__all__ = [
    "ScheduleResult",
    "Relaxation",
    "find_loop",
    "find_unit_loop",
    "loop_is_valid",
    "exact_search",
    "ExactResult",
    "shortest_loop",
    "harmonic_unit_loop",
    "DEFAULT_EXACT_LIMIT",
]

#: States the exact search may visit before it answers "unknown".
DEFAULT_EXACT_LIMIT = 200_000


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


# -- checking -----------------------------------------------------------------

def loop_is_valid(loop: Sequence[int], runtimes: Sequence[Fraction], max_pers: Sequence[Fraction]) -> bool:
    """Every TAP occurs and its longest separation is within its Max-per."""
    if not loop or any(not 0 <= j < len(runtimes) for j in loop):
        return False
    if len(set(loop)) != len(runtimes):
        return False
    separations = max_separations(loop, runtimes)
    return all(s <= m for s, m in zip(separations, max_pers))


def _density(runtimes: Sequence[Fraction], max_pers: Sequence[Fraction]) -> Fraction:
    return sum((Fraction(r) / Fraction(m) for r, m in zip(runtimes, max_pers)), Fraction(0))


def _fractions(values: Iterable, what: str) -> tuple[Fraction, ...]:
    result = []
    for value in values:
        if isinstance(value, float):
            raise TypeError(f"{what} must be exact (Fraction or int), not the float {value!r}")
        result.append(Fraction(value))
    return tuple(result)


def _scale(values: Sequence[Fraction]) -> int:
    """The least common denominator: every value times it is an integer."""
    scale = 1
    for value in values:
        scale = scale * value.denominator // math.gcd(scale, value.denominator)
    return scale


def _grid_of(values: Sequence[Fraction]) -> Fraction:
    """The coarsest grid every value lies on (the gcd of the values)."""
    scale = _scale(values)
    g = 0
    for value in values:
        g = math.gcd(g, int(value * scale))
    return Fraction(g or 1, scale)


# -- the exact search -----------------------------------------------------------

@dataclass(frozen=True)
class ExactResult:
    """What :func:`exact_search` found: a loop, or (``complete``) a proof
    that none exists, and the states visited."""

    loop: tuple[int, ...] | None
    complete: bool          # False: the budget ran out
    states: int


def exact_search(runtimes: Sequence[int], max_pers: Sequence[int], limit: int = DEFAULT_EXACT_LIMIT) -> ExactResult:
    """Depth-first search of the "time since last start" graph (module doc).

    Integer runtimes and Max-pers. Returns a loop (a cycle of the graph) or,
    with ``complete`` true, proof that none exists; ``complete`` false means
    ``limit`` states were visited without an answer.
    """
    n = len(runtimes)
    r = list(runtimes)
    m = list(max_pers)
    if any(x <= 0 for x in r):
        raise ValueError(f"runtimes must be positive: {r}")
    if any(r[i] > m[i] for i in range(n)):
        return ExactResult(None, True, 0)
    # Interchangeable TAPs (equal runtime and Max-per): states are taken up
    # to permutations inside each class. Canonical form: the a-values of a
    # class in ascending order, classes in a fixed order.
    classes: dict[tuple[int, int], list[int]] = {}
    for i in range(n):
        classes.setdefault((r[i], m[i]), []).append(i)
    groups = list(classes.values())
    order = [i for g in groups for i in g]          # canonical slot -> a representative TAP
    sizes = [len(g) for g in groups]
    bounds = []
    start = 0
    for size in sizes:
        bounds.append((start, start + size))
        start += size
    slot_r = [r[i] for i in order]
    slot_m = [m[i] for i in order]
    slot_class = [c for c, size in enumerate(sizes) for _ in range(size)]
    unit = all(x == 1 for x in r)

    index = range(n)

    def successor(state: tuple[int, ...], slot: int) -> tuple[int, ...] | None:
        rj = slot_r[slot]
        new = [a + rj for a in state]
        new[slot] = rj
        for k in index:
            if new[k] > slot_m[k]:
                return None
        lo, hi = bounds[slot_class[slot]]
        if hi - lo > 1:
            part = new[lo:hi]
            part.sort()
            new[lo:hi] = part
        # Jackson's rule for the next occurrence of every TAP: it must start
        # by m_k - a_k, i.e. finish by m_k - a_k + r_k.
        if unit:
            due = sorted([slot_m[k] - new[k] for k in index])
            for position, deadline in enumerate(due):
                if position > deadline:
                    return None
        else:
            clock = 0
            for deadline, run in sorted([(slot_m[k] - new[k] + slot_r[k], slot_r[k]) for k in index]):
                clock += run
                if clock > deadline:
                    return None
        return tuple(new)

    def moves(state: tuple[int, ...]) -> list[int]:
        # one slot per (class, distinct value); the most urgent first
        candidates = []
        for c, (lo, hi) in enumerate(bounds):
            previous = None
            for k in range(lo, hi):
                if state[k] != previous:
                    candidates.append(k)
                    previous = state[k]
        candidates.sort(key=lambda k: (slot_m[k] - state[k], -state[k], k))
        return candidates

    start_state = tuple([0] * n)
    on_path: dict[tuple[int, ...], int] = {start_state: 0}
    path_states = [start_state]
    path_moves: list[int] = []
    dead: set[tuple[int, ...]] = set()
    stack = [iter(moves(start_state))]
    visited = 1
    while stack:
        state = path_states[-1]
        advanced = False
        for slot in stack[-1]:
            nxt = successor(state, slot)
            if nxt is None or nxt in dead:
                continue
            if nxt in on_path:
                cycle_from = on_path[nxt]
                slots = path_moves[cycle_from:] + [slot]
                loop = _unfold(path_states[cycle_from], slots, path_states, cycle_from, groups, bounds, slot_r, slot_class, n)
                return ExactResult(loop, True, visited)
            visited += 1
            if visited > limit:
                return ExactResult(None, False, visited)
            on_path[nxt] = len(path_states)
            path_states.append(nxt)
            path_moves.append(slot)
            stack.append(iter(moves(nxt)))
            advanced = True
            break
        if not advanced:
            stack.pop()
            done = path_states.pop()
            del on_path[done]
            dead.add(done)
            if path_moves:
                path_moves.pop()
    return ExactResult(None, True, visited)


def _unfold(start: tuple[int, ...], slots: list[int], path_states, cycle_from, groups, bounds, slot_r, slot_class, n) -> tuple[int, ...]:
    """Turn a cycle of canonical states into a loop of real TAP indices.

    Replays the cycle on labelled states (TAP -> time since its start); after
    one turn the labelled state is a permutation (inside classes) of the
    first, so turns are repeated until a labelled state recurs; the moves in
    between form a closed walk of the real graph: a valid loop.
    """
    # labelled state: TAP -> time since its start; slot k of class c is
    # held by the class's (k - lo)-th TAP at first
    labels = [groups[slot_class[k]][k - bounds[slot_class[k]][0]] for k in range(n)]
    values = dict(zip(labels, start))
    seen: dict[tuple[tuple[int, int], ...], int] = {}
    loop: list[int] = []
    for _turn in range(10_000):
        key = tuple(sorted(values.items()))
        if key in seen:
            return tuple(loop[seen[key]:])
        seen[key] = len(loop)
        state = list(start)
        for slot in slots:
            c = slot_class[slot]
            value = state[slot]
            # the TAP of class c whose time since start equals that value;
            # ties are interchangeable, take the smallest index
            tap = min(t for t in groups[c] if values[t] == value)
            loop.append(tap)
            rj = slot_r[slot]
            for t in values:
                values[t] += rj
            values[tap] = rj
            # recompute the canonical state from the labelled one
            state = []
            for g in groups:
                state.extend(sorted(values[t] for t in g))
    raise RuntimeError("symmetric cycle did not close")  # pragma: no cover


# -- harmonic constructions --------------------------------------------------------

def harmonic_unit_loop(windows: Sequence[int]) -> tuple[int, ...] | None:
    """A unit-time loop for harmonic windows (sorted, each divides the next
    one up) of density ``<= 1``: each TAP gets a residue class modulo its
    window, smallest windows first; free slots go to the smallest window.
    None if the windows are not harmonic or the density exceeds 1."""
    n = len(windows)
    if n == 0:
        return None
    order = sorted(range(n), key=lambda i: (windows[i], i))
    period = windows[order[0]]
    if period < 1:
        return None
    free = list(range(period))
    assigned: list[tuple[int, int, int]] = []  # (tap, offset, window)
    for i in order:
        w = windows[i]
        if w % period:
            return None
        if w > period:
            factor = w // period
            free = sorted(o + k * period for o in free for k in range(factor))
            period = w
        if not free:
            return None
        assigned.append((i, free.pop(0), w))
    length = period
    slots: list[int | None] = [None] * length
    for tap, offset, w in assigned:
        for p in range(offset, length, w):
            if slots[p] is not None:  # pragma: no cover - residue classes are disjoint
                raise RuntimeError("harmonic construction overlapped")
            slots[p] = tap
    filler = order[0]
    return tuple(filler if s is None else s for s in slots)


def _sx_windows(windows: Sequence[int]) -> list[tuple[Fraction, list[int]]]:
    """Sx (Chan & Chin): every window rounded down to ``x * 2^k`` for each
    critical base ``x`` in ``(w_min/2, w_min]``, best density first."""
    w_min = min(windows)
    bases = set()
    for w in windows:
        v = w
        while v > w_min:
            v //= 2
        # the base floor(w / 2^j) that lands in (w_min / 2, w_min]; a base
        # at or below w_min / 2 gives the same family as its double
        while 0 < v and 2 * v <= w_min:
            v *= 2
        if v >= 1:
            bases.add(v)
    bases.add(w_min)
    options = []
    for x in sorted(bases):
        rounded = []
        for w in windows:
            k = w // x
            rounded.append(x * (1 << (k.bit_length() - 1)))
        # floats only rank the bases; the construction itself is exact
        options.append((sum(1.0 / v for v in rounded), x, rounded))
    options.sort(key=lambda item: (item[0], item[1]))
    return [(density, rounded) for density, _x, rounded in options]


def _harmonic_slots(windows: Sequence[int]) -> tuple[tuple[int, ...], str] | None:
    for density, rounded in _sx_windows(windows):
        if density > 1 + 1e-9:
            break
        loop = harmonic_unit_loop(rounded)
        if loop is not None:
            name = "Sa" if (rounded[0] & (rounded[0] - 1)) == 0 and all((v & (v - 1)) == 0 for v in rounded) else "Sx"
            return loop, name
    return None


def _valid_int(loop: Sequence[int], runtimes: Sequence[int], max_pers: Sequence[int]) -> bool:
    """A quick integer check of a candidate loop (the result of find_loop is
    checked again by bounds.max_separations)."""
    n = len(runtimes)
    last = [-1] * n
    first = [-1] * n
    clock = 0
    starts = []
    for j in loop:
        starts.append(clock)
        clock += runtimes[j]
    for position, j in enumerate(loop):
        if last[j] >= 0 and starts[position] - last[j] > max_pers[j]:
            return False
        if first[j] < 0:
            first[j] = starts[position]
        last[j] = starts[position]
    return all(first[j] >= 0 and clock - last[j] + first[j] <= max_pers[j] for j in range(n))


def _merge_stages(windows: Sequence[int]) -> list[list[tuple[int, tuple[int, ...]]]]:
    """Coarser instances: TAPs merged into virtual TAPs that serve their
    members in round robin. A virtual TAP of ``k`` members with window
    ``v = min(member windows) // k`` serves each member at least every
    ``k * v`` slots. Greedy: each stage merges the pair of equal-sized groups
    whose merge adds the least density, while the density stays ``<= 1``
    (sizes are powers of two, so the round robins close within ``max k``
    turns of the loop)."""
    items = [(w, (i,)) for i, w in enumerate(windows)]
    density = sum((Fraction(1, w) for w in windows), Fraction(0))
    stages = []
    while len(items) > 2:
        best = None
        # pairs of equal-sized groups, adjacent by window (the cheap merges)
        by_size: dict[int, list[int]] = {}
        for k, (w, members) in enumerate(items):
            by_size.setdefault(len(members), []).append(k)
        for indices in by_size.values():
            indices.sort(key=lambda k: (items[k][0], items[k][1]))
            for a, b in zip(indices, indices[1:]):
                members = items[a][1] + items[b][1]
                v = min(windows[i] for i in members) // len(members)
                if v < 1:
                    continue
                added = 1.0 / v - 1.0 / items[a][0] - 1.0 / items[b][0]
                key = (added, v, members)
                if best is None or key < best[0]:
                    best = (key, a, b, v, members)
        if best is None:
            break
        _key, a, b, v, members = best
        density += Fraction(1, v) - Fraction(1, items[a][0]) - Fraction(1, items[b][0])
        if density > 1:
            break
        items = [item for k, item in enumerate(items) if k not in (a, b)] + [(v, tuple(sorted(members)))]
        stages.append(list(items))
    return stages


def _expand_merged(loop: Sequence[int], items: Sequence[tuple[int, tuple[int, ...]]],
                   max_length: int = 200_000) -> tuple[int, ...] | None:
    """Replace each virtual TAP's occurrences by its members in round robin,
    repeating the loop until every round robin closes (None if that makes
    the loop longer than ``max_length``)."""
    repeats = 1
    for index, (_w, members) in enumerate(items):
        count = sum(1 for j in loop if j == index)
        k = len(members)
        need = k // math.gcd(count, k)
        repeats = repeats * need // math.gcd(repeats, need)
    if repeats * len(loop) > max_length:
        return None
    turn = [0] * len(items)
    expanded = []
    for _ in range(repeats):
        for j in loop:
            members = items[j][1]
            expanded.append(members[turn[j] % len(members)])
            turn[j] += 1
    return tuple(expanded)


def _merged_unit_loop(windows: Sequence[int], budget: int) -> tuple[int, ...] | None:
    """Merge stages (:func:`_merge_stages`), each searched exactly within
    ``budget`` states; the first loop found, expanded."""
    for items in _merge_stages(windows):
        if len(items) > 12:
            continue          # still too many TAPs for the exact search
        reduced = [w for w, _ in items]
        found = exact_search([1] * len(reduced), reduced, budget)
        if found.loop is not None:
            loop = _expand_merged(found.loop, items)
            if loop is not None and _valid_int(loop, [1] * len(windows), windows):
                return loop
        elif found.complete:
            continue
    return None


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
    density = _density(r, m)
    outcome = _solve(r, m, exact_limit)
    loop, method, exists, states = outcome
    elapsed = time.perf_counter() - started
    if loop is not None:
        loop = _prune(loop, r, m)
        separations = max_separations(loop, r)
        if not all(s <= b for s, b in zip(separations, m)) or len(set(loop)) != len(r):
            raise RuntimeError(f"scheduler bug: {method} produced an invalid loop {loop}")
        return ScheduleResult(loop, method, density, separations,
                              f"loop of {len(loop)} positions found by {method}; density {_ratio(density)}",
                              True, r, m, states, elapsed)
    if grid is None:
        grid = _grid_of(r + m)
    core: tuple[int, ...] = ()
    relaxations: tuple[Relaxation, ...] = ()
    if explain and exists is False:
        deadline = started + budget_seconds
        core = _core(r, m, exact_limit, deadline)
        relaxations = _relax(r, m, core, grid, exact_limit, deadline)
    elapsed = time.perf_counter() - started
    text = _explain(r, m, density, method, exists, core, relaxations, exact_limit)
    return ScheduleResult(None, method, density, None, text, exists, r, m, states, elapsed, core, relaxations)


def _prune(loop: tuple[int, ...], r: Sequence[Fraction], m: Sequence[Fraction], limit: int = 600) -> tuple[int, ...]:
    """Drop repeated occurrences the loop does not need: removing a position
    only shortens the other TAPs' separations, and is kept when the removed
    TAP's merged separation stays within its Max-per. Loops longer than
    ``limit`` are left as they are."""
    if len(loop) > limit:
        return loop
    scale = _scale(list(r) + list(m))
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


def shortest_loop(runtimes: Sequence[int], max_pers: Sequence[int], max_length: int,
                  budget: int = 50_000) -> tuple[tuple[int, ...] | None, bool]:
    """The loop with the fewest positions, up to ``max_length``, by
    iterative deepening (loops are rotated to start with TAP 0; a prefix is
    cut off as soon as a separation, or the wait before a TAP's first
    occurrence, exceeds its Max-per). Returns the loop, and whether the
    search finished within ``budget`` prefixes (so that None means "none
    this short")."""
    n = len(runtimes)
    nodes = 0
    for length in range(n, max_length + 1):
        sequence = [0]
        last = [-1] * n
        last[0] = 0
        first = [-1] * n
        first[0] = 0

        def extend(clock: int, seen: int) -> tuple[int, ...] | None:
            nonlocal nodes
            nodes += 1
            if nodes > budget:
                raise _Budget
            if len(sequence) == length:
                if seen == n and _valid_int(sequence, runtimes, max_pers):
                    return tuple(sequence)
                return None
            if n - seen > length - len(sequence):
                return None
            for j in range(n):
                if last[j] >= 0:
                    if clock - last[j] > max_pers[j]:
                        continue
                elif clock > max_pers[j]:
                    continue
                saved = (last[j], first[j])
                if first[j] < 0:
                    first[j] = clock
                last[j] = clock
                sequence.append(j)
                found = extend(clock + runtimes[j], seen + (saved[1] < 0))
                sequence.pop()
                last[j], first[j] = saved
                if found is not None:
                    return found
            return None

        try:
            found = extend(runtimes[0], 1)
        except _Budget:
            return None, False
        if found is not None:
            return found, True
    return None, True


class _Budget(Exception):
    """The short-loop search ran out of its budget."""


def _solve(r: tuple[Fraction, ...], m: tuple[Fraction, ...], exact_limit: int):
    """(loop, method, exists, states) for the instance."""
    n = len(r)
    over = [i for i in range(n) if r[i] > m[i]]
    if over:
        return None, "runtime-exceeds-max-per", False, 0
    if _density(r, m) > 1:
        return None, "density", False, 0
    if n == 1:
        return (0,), "one TAP alone in the loop", True, 0
    scale = _scale(r + m)
    ri = [int(x * scale) for x in r]
    mi = [int(x * scale) for x in m]
    states = 0
    if n <= 10:
        short, _done = shortest_loop(ri, mi, min(2 * n + 2, 16))
        if short is not None:
            return short, "shortest loop search", True, states
    if n <= 16:
        first = exact_search(ri, mi, min(exact_limit, 2_000))
        states += first.states
        if first.loop is not None:
            return first.loop, "exact search", True, states
        if first.complete:
            return None, "exact search", False, states
    # constructions on slots of length q = max runtime: TAP i needs a slot
    # at least every floor(m_i / q) slots (each slot lasts at most q)
    q = max(ri)
    windows = [x // q for x in mi]
    if min(windows) >= 1:
        built = _harmonic_slots(windows)
        if built is not None:
            loop, name = built
            if loop_is_valid(loop, r, m):
                return loop, f"harmonic rounding ({name})", True, states
        if any(x != q for x in ri) and n <= 16:
            slot = exact_search([1] * n, windows, min(exact_limit, 20_000))
            states += slot.states
            if slot.loop is not None and loop_is_valid(slot.loop, r, m):
                return slot.loop, "slots of the longest runtime, exact search", True, states
        merged = _merged_unit_loop(windows, min(exact_limit, 10_000)) if n <= 4096 else None
        if merged is not None and loop_is_valid(merged, r, m):
            return merged, "merged TAPs (round robin), exact search", True, states
    if n > 24:
        return None, "constructions (exact search not tried above 24 TAPs)", None, states
    full = exact_search(ri, mi, exact_limit)
    states += full.states
    if full.loop is not None:
        return full.loop, "exact search", True, states
    if full.complete:
        return None, "exact search", False, states
    return None, "exact search (state limit reached)", None, states


def _feasible(r: Sequence[Fraction], m: Sequence[Fraction], exact_limit: int) -> bool | None:
    loop, _method, exists, _states = _solve(tuple(r), tuple(m), exact_limit)
    return exists


def _core(r, m, exact_limit, deadline) -> tuple[int, ...]:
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


def _relax(r, m, core, grid, exact_limit, deadline) -> tuple[Relaxation, ...]:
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
    while high - low > grid and time.perf_counter() <= deadline:
        mid = low + ((high - low) / grid // 2) * grid
        answer = ok(mid)
        if answer is True:
            high = mid
        else:
            unknown_below = unknown_below or answer is None
            low = mid
    proved = not unknown_below and high - low <= grid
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
    good, bad = smallest, r[i]       # ok(good), not ok(bad)
    unknown = False
    while bad - good > grid and time.perf_counter() <= deadline:
        mid = good + ((bad - good) / grid // 2) * grid
        answer = ok(mid)
        if answer is True:
            good = mid
        else:
            unknown = unknown or answer is None
            bad = mid
    proved = not unknown and bad - good <= grid
    return Relaxation(i, "runtime", r[i], good, proved, "" if proved else "perhaps less of a cut suffices")


def _ratio(value: Fraction) -> str:
    if value.denominator == 1:
        return str(value.numerator)
    if value.denominator < 10_000:
        return f"{value.numerator}/{value.denominator} = {float(value):.4f}"
    return f"{float(value):.4f}"


def _explain(r, m, density, method, exists, core, relaxations, exact_limit) -> str:
    lines = []
    n = len(r)
    if exists is None:
        if method.startswith("constructions"):
            lines.append(f"no loop found by the constructions, and {len(r)} TAPs are too many for the exact search "
                         f"(unknown, not proved impossible); density {_ratio(density)}")
        else:
            lines.append(f"no loop found within {exact_limit} states of the exact search (unknown, not proved "
                         f"impossible); density {_ratio(density)}")
        return "\n".join(lines)
    over = [i for i in range(n) if r[i] > m[i]]
    if over:
        lines.append("no loop exists: " + "; ".join(f"TAP {i}'s runtime {_time(r[i])} exceeds its Max-per {_time(m[i])}"
                                                    for i in over))
    elif method == "density":
        lines.append(f"no loop exists: the density sum(runtime/Max-per) = {_ratio(density)} exceeds 1")
    else:
        lines.append(f"no loop exists (exhaustive search); density {_ratio(density)}")
    if core:
        core_density = _density([r[i] for i in core], [m[i] for i in core])
        lines.append(f"TAPs that cannot share a loop: {', '.join(str(i) for i in core)} (their density {_ratio(core_density)})")
    for relax in relaxations:
        if relax.kind == "all-max-per":
            if relax.needed is not None:
                qualifier = "" if relax.proved_minimal else "at most "
                lines.append(f"  all Max-pers times {qualifier}{_ratio(relax.needed)} would do "
                             f"(density {_ratio(density / relax.needed)})")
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
