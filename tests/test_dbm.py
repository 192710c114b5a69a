"""DBM operations (circa_verify.zones.dbm, and the exact-rational QZone)
against brute force on sampled clock valuations (exact Fraction points).

Each zone is a random conjunction of difference constraints with small
integer constants; the brute-force side never looks at a DBM: it evaluates
the constraints on a point, and decides "some delay / some value of the
reset clock works" by solving the one-variable interval exactly.
"""

from __future__ import annotations

import itertools
import random
from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from circa_verify.zones import dbm
from circa_verify.zones.qdbm import QZone

SETTINGS = settings(max_examples=80, deadline=None)

Constraint = tuple[int, int, int, bool]  # x_i - x_j < or <= c


@st.composite
def zones(draw, min_clocks=1, max_clocks=3):
    n = draw(st.integers(min_clocks, max_clocks))
    pairs = [(i, j) for i in range(n + 1) for j in range(n + 1) if i != j]
    constraints = draw(st.lists(
        st.tuples(st.sampled_from(pairs), st.integers(-3, 3), st.booleans()).map(lambda t: (t[0][0], t[0][1], t[1], t[2])),
        max_size=5,
    ))
    return n, constraints


def satisfies(point, constraints) -> bool:
    if any(v < 0 for v in point[1:]):
        return False
    for i, j, c, strict in constraints:
        diff = point[i] - point[j]
        if diff > c or (strict and diff == c):
            return False
    return True


_GRIDS: dict[int, list[tuple[Fraction, ...]]] = {}


def grid(n: int) -> list[tuple[Fraction, ...]]:
    """Every point with coordinates in [0, top] on a 1/(n+1) grid: a
    non-empty zone (or difference of two zones) with at most 5 integer
    constants in [-3, 3] has one of them."""
    if n not in _GRIDS:
        step = Fraction(1, n + 1)
        top = 8 if n <= 2 else 5
        values = [k * step for k in range(top * (n + 1) + 1)]
        _GRIDS[n] = [(Fraction(0),) + p for p in itertools.product(values, repeat=n)]
    return _GRIDS[n]


def sample(n: int, seed: int, size: int = 250) -> list[tuple[Fraction, ...]]:
    points = grid(n)
    rng = random.Random(seed)
    chosen = points if len(points) <= size else rng.sample(points, size)
    # and a few off-grid rationals
    chosen = list(chosen) + [(Fraction(0),) + tuple(Fraction(rng.randint(0, 40), 7) for _ in range(n)) for _ in range(20)]
    return chosen


def build(n, constraints):
    d = dbm.universe(n)
    for i, j, c, strict in constraints:
        if not dbm.constrain(d, i, j, dbm.bound(c, strict)):
            return None
    return d


def interval_feasible(lows, highs) -> bool:
    """Is there a t with every (a, strict) in lows: t > a (or >=), and every
    (b, strict) in highs: t < b (or <=)?"""
    lo = max(lows, key=lambda b: (b[0], b[1])) if lows else None
    hi = min(highs, key=lambda b: (b[0], not b[1])) if highs else None
    if lo is None or hi is None:
        return True
    if lo[0] < hi[0]:
        return True
    return lo[0] == hi[0] and not lo[1] and not hi[1]


def exists_delay(point, constraints) -> bool:
    """Some d >= 0 with point - d in the zone (point is in up(zone))."""
    lows = [(Fraction(0), False)]
    highs = [(min(point[1:]), False)] if len(point) > 1 else []
    for i, j, c, strict in constraints:
        if i and j:
            diff = point[i] - point[j]
            if diff > c or (strict and diff == c):
                return False
        elif j == 0:  # x_i - d <(=) c  ->  d >(=) x_i - c
            lows.append((point[i] - c, strict))
        else:  # -(x_j - d) <(=) c  ->  d <(=) c + x_j
            highs.append((c + point[j], strict))
    return interval_feasible(lows, highs)


def exists_value(point, constraints, x) -> bool:
    """Some v >= 0 such that point with x := v is in the zone."""
    lows = [(Fraction(0), False)]
    highs = []
    for i, j, c, strict in constraints:
        if i == x and j == x:
            continue
        if i == x:  # v - p_j <(=) c
            highs.append((c + point[j], strict))
        elif j == x:  # p_i - v <(=) c  ->  v >(=) p_i - c
            lows.append((point[i] - c, strict))
        else:
            diff = point[i] - point[j]
            if diff > c or (strict and diff == c):
                return False
    others_ok = all(point[k] >= 0 for k in range(1, len(point)) if k != x)
    return others_ok and interval_feasible(lows, highs)


@SETTINGS
@given(zones(), st.integers(0, 10**6))
def test_constrain_and_emptiness_agree_with_the_constraints(zone, seed):
    n, constraints = zone
    d = build(n, constraints)
    if d is None or dbm.is_empty(d):
        assert not any(satisfies(p, constraints) for p in grid(n)), "an empty DBM with a solution"
        return
    for p in sample(n, seed):
        assert dbm.contains_point(d, p) == satisfies(p, constraints), p
    # canonical form is a fixpoint of closure
    again = d.copy()
    assert dbm.close(again) and (again == d).all()
    # the exact-rational zone agrees
    q = QZone.from_constraints(n, [(i, j, Fraction(c), s) for i, j, c, s in constraints])
    assert not q.is_empty()
    witness = q.pick()
    assert satisfies(witness, constraints)


@SETTINGS
@given(zones(), st.integers(0, 10**6))
def test_up_is_the_set_of_time_successors(zone, seed):
    n, constraints = zone
    d = build(n, constraints)
    if d is None:
        return
    dbm.up(d)
    for p in sample(n, seed):
        assert dbm.contains_point(d, p) == exists_delay(p, constraints), p


@SETTINGS
@given(zones(), st.integers(0, 10**6), st.data())
def test_reset_free_and_copy(zone, seed, data):
    n, constraints = zone
    d = build(n, constraints)
    if d is None:
        return
    x = data.draw(st.integers(1, n))
    reset, freed = d.copy(), d.copy()
    dbm.reset(reset, x)
    dbm.free(freed, x)
    for p in sample(n, seed):
        assert dbm.contains_point(freed, p) == exists_value(p, constraints, x), p
        assert dbm.contains_point(reset, p) == (p[x] == 0 and exists_value(p, constraints, x)), p
    if n >= 2:
        src = data.draw(st.integers(1, n).filter(lambda k: k != x))
        copied = d.copy()
        dbm.copy_clock(copied, x, src)
        q = QZone.from_constraints(n, [(i, j, Fraction(c), s) for i, j, c, s in constraints])
        q.copy_clock(x, src)
        for p in sample(n, seed):
            expected = p[x] == p[src] and exists_value(p, constraints, x)
            assert dbm.contains_point(copied, p) == expected, p
            assert q.contains(p) == expected, p


@SETTINGS
@given(zones(max_clocks=2), zones(max_clocks=2))
def test_inclusion_is_set_inclusion(first, second):
    n = first[0]
    if second[0] != n:
        return
    a, b = build(n, first[1]), build(n, second[1])
    if a is None or b is None:
        return
    points = grid(n)
    in_a = [satisfies(p, first[1]) for p in points]
    in_b = [satisfies(p, second[1]) for p in points]
    brute = all(x or not y for x, y in zip(in_a, in_b))
    assert dbm.includes(a, b) == brute
    qa = QZone.from_constraints(n, [(i, j, Fraction(c), s) for i, j, c, s in first[1]])
    qb = QZone.from_constraints(n, [(i, j, Fraction(c), s) for i, j, c, s in second[1]])
    assert qa.includes(qb) == brute


NEG = -(1 << 40)
BIG = 1 << 40


@st.composite
def lu_bounds(draw, n):
    lower = [BIG] + [draw(st.sampled_from([NEG, 0, 1, 2, 3])) for _ in range(n)]
    upper = [BIG] + [draw(st.sampled_from([NEG, 0, 1, 2, 3])) for _ in range(n)]
    return np.array(lower, dtype=np.int64), np.array(upper, dtype=np.int64)


def simulated_by_zone(point, constraints, lower, upper) -> bool:
    """Some v in the zone simulates ``point`` for guards x >= c (c <= L) and
    invariants x <= c (c <= U): per clock v = p, or L < v < p, or U < p < v."""
    n = len(point) - 1
    q = QZone.from_constraints(n, [(i, j, Fraction(c), s) for i, j, c, s in constraints])
    for x in range(1, n + 1):
        p = point[x]
        if lower[x] == NEG or p > lower[x]:
            low = None if lower[x] == NEG else (Fraction(int(lower[x])), True)
        else:
            low = (p, False)
        high = None if (upper[x] == NEG or p > upper[x]) else (p, False)
        if low is not None and not q.constrain(0, x, -low[0], low[1]):
            return False
        if high is not None and not q.constrain(x, 0, high[0], high[1]):
            return False
    return not q.is_empty()


@settings(max_examples=60, deadline=None)
@given(zones(max_clocks=2), st.data())
def test_extrapolation_only_adds_simulated_valuations(zone, data):
    n, constraints = zone
    d = build(n, constraints)
    if d is None or dbm.is_empty(d):
        return
    lower, upper = data.draw(lu_bounds(n))
    extra = d.copy()
    assert dbm.extrapolate_lu(extra, lower, upper)
    assert dbm.includes(extra, d), "extrapolation must not lose valuations"
    for p in grid(n):
        if dbm.contains_point(extra, p) and not satisfies(p, constraints):
            assert simulated_by_zone(p, constraints, lower, upper), p


# -- stacks (issue 13, item 2): one batch of zones, each with its own
# operation, must give what the single-zone operation gives zone by zone,
# and the int32 stack what the int64 one gives.

@st.composite
def stacks(draw):
    n = draw(st.integers(1, 3))
    members = []
    while len(members) < draw(st.integers(2, 6)):
        constraints = draw(zones(min_clocks=n, max_clocks=n))[1]
        d = build(n, constraints)
        if d is not None and not dbm.is_empty(d):
            members.append(d)
    return n, members


def both_widths(members):
    wide = np.stack(members)
    narrow = wide.astype(np.int32)
    narrow[wide >= dbm.INF] = dbm.INF32
    return wide, narrow


@SETTINGS
@given(stacks(), st.data())
def test_stack_operations_equal_the_single_zone_ones_in_both_widths(stack, data):
    n, members = stack
    k = len(members)
    clock = st.integers(0, n)
    atoms = [(data.draw(clock), data.draw(clock), data.draw(st.integers(-3, 3)), data.draw(st.booleans()))
             for _ in range(k)]
    atoms = [(i, j if j != i else (i + 1) % (n + 1), c, s) for i, j, c, s in atoms]
    masks = np.array([[False] + [data.draw(st.booleans()) for _ in range(n)] for _ in range(k)])
    lower, upper = data.draw(lu_bounds(n))
    for d in both_widths(members):
        # constrain, one atom per zone
        stacked = d.copy()
        ok = dbm.constrain_all(stacked, np.array([a[0] for a in atoms]), np.array([a[1] for a in atoms]),
                               np.array([dbm.bound(a[2], a[3]) for a in atoms], dtype=np.int64))
        for r, (i, j, c, s) in enumerate(atoms):
            single = members[r].copy()
            assert ok[r] == dbm.constrain(single, i, j, dbm.bound(c, s))
            if ok[r]:
                assert (dbm.widen(stacked[r]) == single).all()
        # resets, frees, delays and extrapolation, per zone its own clocks
        for operation, one in ((dbm.reset_all, dbm.reset), (dbm.free_all, dbm.free)):
            stacked = d.copy()
            operation(stacked, masks)
            for r in range(k):
                single = members[r].copy()
                for x in np.flatnonzero(masks[r]):
                    one(single, int(x))
                assert (dbm.widen(stacked[r]) == single).all()
        stacked = d.copy()
        dbm.up_all(stacked)
        nonempty = dbm.extrapolate_lu_all(stacked, lower, upper)
        for r in range(k):
            single = members[r].copy()
            dbm.up(single)
            assert nonempty[r] == dbm.extrapolate_lu(single, lower, upper)
            assert (dbm.widen(stacked[r]) == single).all()
        assert (dbm.includes_all(d, d[::-1]) == [dbm.includes(a, b) for a, b in zip(members, members[::-1])]).all()


def test_compact_dtype_only_when_the_constants_fit():
    assert dbm.compact_dtype(210, 12) == np.int32
    assert dbm.compact_dtype(10**7, 12) == np.int64
