"""Pinwheel engines on an integer grid: the searches and constructions behind
:func:`circa_verify.synthesis.schedule.find_loop`.

Seed, "CIRCA" (Fig. 3 and 4); SEMANTICS.md section 2 (separations, by
:func:`circa_verify.semantics.bounds.max_separations`). :func:`solve` tries,
in order, the necessary conditions, the shortest loop, a short exact
search, the harmonic constructions (Holte et al. 1989, Chan & Chin 1993),
merged TAPs and the full exact search (see the
:mod:`~circa_verify.synthesis.schedule` docstring).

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from ..semantics.bounds import max_separations

__all__ = [
    "DEFAULT_EXACT_LIMIT",
    "ExactResult",
    "exact_search",
    "shortest_loop",
    "harmonic_unit_loop",
    "loop_is_valid",
    "loop_density",
    "common_scale",
    "solve",
]

#: States the exact search may visit before it answers "unknown".
DEFAULT_EXACT_LIMIT = 200_000


# -- checking -----------------------------------------------------------------

def loop_is_valid(loop: Sequence[int], runtimes: Sequence[Fraction], max_pers: Sequence[Fraction]) -> bool:
    """Every TAP occurs and its longest separation is within its Max-per."""
    if not loop or any(not 0 <= j < len(runtimes) for j in loop):
        return False
    if len(set(loop)) != len(runtimes):
        return False
    separations = max_separations(loop, runtimes)
    return all(s <= m for s, m in zip(separations, max_pers))


def loop_density(runtimes: Sequence[Fraction], max_pers: Sequence[Fraction]) -> Fraction:
    return sum((Fraction(r) / Fraction(m) for r, m in zip(runtimes, max_pers)), Fraction(0))


def common_scale(values: Sequence[Fraction]) -> int:
    """The least common denominator: every value times it is an integer."""
    scale = 1
    for value in values:
        scale = scale * value.denominator // math.gcd(scale, value.denominator)
    return scale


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


# -- the shortest loop --------------------------------------------------------------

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


# -- the strategy -----------------------------------------------------------------------

def solve(r: tuple[Fraction, ...], m: tuple[Fraction, ...], exact_limit: int):
    """(loop, method, exists, states) for the instance."""
    n = len(r)
    over = [i for i in range(n) if r[i] > m[i]]
    if over:
        return None, "runtime-exceeds-max-per", False, 0
    if loop_density(r, m) > 1:
        return None, "density", False, 0
    if n == 1:
        return (0,), "one TAP alone in the loop", True, 0
    scale = common_scale(r + m)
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
