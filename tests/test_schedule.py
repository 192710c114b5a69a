"""The TAP scheduler (circa_verify.synthesis.schedule) against an exhaustive reference.

The reference decides schedulability by a greatest fixpoint over *every*
state of the box ``prod [0, m_i]`` ("time since the start of the last
occurrence"), with no pruning, no symmetry and no heuristics: a loop exists
iff some state lies on a cycle, i.e. iff the set of states with a live
successor, iterated to its fixpoint, is non-empty.
"""

from __future__ import annotations

import itertools
import random
from fractions import Fraction as F

import pytest
from hypothesis import given, settings, strategies as st

from circa_verify.semantics.bounds import max_separations
from circa_verify.synthesis.pinwheel import exact_search, harmonic_unit_loop, loop_is_valid, shortest_loop
from circa_verify.synthesis.schedule import find_loop, find_unit_loop


def reference_exists(runtimes: list[int], max_pers: list[int]) -> bool:
    """Brute force: does the "time since last start" graph have a cycle?"""
    n = len(runtimes)
    if any(r > m for r, m in zip(runtimes, max_pers)):
        return False
    box = list(itertools.product(*(range(m + 1) for m in max_pers)))

    def successors(state):
        for j in range(n):
            new = tuple(runtimes[j] if i == j else state[i] + runtimes[j] for i in range(n))
            if all(new[i] <= max_pers[i] for i in range(n)):
                yield new

    live = set(box)
    changed = True
    while changed:
        changed = False
        for state in list(live):
            if not any(s in live for s in successors(state)):
                live.discard(state)
                changed = True
    return bool(live)


def reference_enumerated(runtimes: list[int], max_pers: list[int], length: int) -> bool:
    """Some sequence of at most ``length`` positions is a valid loop."""
    n = len(runtimes)
    for size in range(n, length + 1):
        for loop in itertools.product(range(n), repeat=size):
            if len(set(loop)) == n and loop_is_valid(loop, [F(r) for r in runtimes], [F(m) for m in max_pers]):
                return True
    return False


def check(result, runtimes, max_pers):
    """A returned loop is valid by bounds.max_separations, the one function
    that computes separations."""
    assert result.loop is not None
    separations = max_separations(result.loop, [F(r) for r in runtimes])
    assert separations == result.separations
    assert all(s <= F(m) for s, m in zip(separations, max_pers)), (result.loop, separations, max_pers)
    assert set(result.loop) == set(range(len(runtimes)))


# -- known instances ---------------------------------------------------------------

@pytest.mark.parametrize("windows, exists", [
    ([1], True),
    ([2, 2], True),
    ([2, 3], True),              # density 5/6, the threshold instance
    ([2, 4, 8, 8], True),        # harmonic, density 1
    ([2, 3, 12], False),         # {2, 3, M} is never schedulable
    ([2, 3, 1000], False),
    ([2, 3, 7], False),          # density 41/42 < 1, still none
    ([3, 4, 5, 6], False),       # density 1.0833
    ([3, 3, 3], True),
    ([4, 4, 4, 4], True),
    ([2, 5, 5], True),
    ([2, 1], False),
])
def test_known_unit_instances(windows, exists):
    result = find_unit_loop(windows)
    assert result.exists is exists
    if max(windows) <= 50:
        assert reference_exists([1] * len(windows), windows) is exists
    if exists:
        check(result, [1] * len(windows), windows)
    else:
        assert result.loop is None
        assert "no loop exists" in result.explanation


def test_density_above_one_is_proved_impossible():
    result = find_unit_loop([2, 3, 5])
    assert result.exists is False
    assert result.method == "density"
    assert result.density == F(31, 30)
    assert "31/30" in result.explanation


def test_runtime_above_max_per():
    result = find_loop([F(3), F(1)], [F(2), F(10)])
    assert result.exists is False
    assert "TAP 0's runtime 3 exceeds its Max-per 2" in result.explanation
    assert result.core == (0,)


def test_floats_are_refused():
    with pytest.raises(TypeError):
        find_loop([0.5], [1])
    with pytest.raises(ValueError):
        find_loop([F(0)], [F(1)])


def test_fig3_numbers_in_microseconds():
    """The three TAPs of the seed's Fig. 3: one turn of each fits."""
    runtimes = [F(2520010, 10**6), F(3540010, 10**6), F(3520010, 10**6)]
    max_pers = [F(9984774, 10**6), F(12029856, 10**6), F(12029856, 10**6)]
    result = find_loop(runtimes, max_pers)
    check(result, runtimes, max_pers)


def test_unequal_runtimes_that_cannot_fit():
    # TAP 0 leaves room for 1 unit between its runs; TAP 1 needs 3
    result = find_loop([F(1), F(3)], [F(2), F(100)])
    assert result.exists is False
    assert reference_exists([1, 3], [2, 100]) is False
    assert result.core == (0, 1)


# -- what would have to give ---------------------------------------------------------

def test_relaxations_are_sufficient_and_minimal():
    windows = [2, 3, 7]
    result = find_unit_loop(windows)
    assert result.exists is False
    assert result.core == (0, 1, 2)  # {2, 3} alone fits (density 5/6), any third TAP breaks it
    max_per = [r for r in result.relaxations if r.kind == "max-per"]
    assert max_per
    for relax in max_per:
        if relax.needed is None:
            continue
        trial = list(windows)
        trial[relax.tap] = int(relax.needed)
        assert reference_exists([1, 1, 1], trial)
        if relax.proved_minimal:
            trial[relax.tap] = int(relax.needed) - 1
            assert not reference_exists([1, 1, 1], trial)
    assert "raise Max-per" in result.explanation


def test_runtime_relaxation():
    # runtimes on a 1/10 grid: TAP 1 must come down from 3 to 1 to fit
    runtimes = [F(1), F(3)]
    max_pers = [F(2), F(100)]
    result = find_loop(runtimes, max_pers, grid=F(1, 10))
    cut = [r for r in result.relaxations if r.kind == "runtime" and r.tap == 1]
    assert cut and cut[0].needed == F(1) and cut[0].proved_minimal
    assert find_loop([F(1), cut[0].needed], max_pers).exists
    assert not find_loop([F(1), cut[0].needed + F(1, 10)], max_pers).exists


# -- constructions -----------------------------------------------------------------

def test_shortest_loop_is_shortest():
    # {2, 4, 4}: 0 1 0 2 (4 positions) is the shortest
    loop, done = shortest_loop([1, 1, 1], [2, 4, 4], 8)
    assert done and loop == (0, 1, 0, 2)
    # the Puma numbers of Fig. 3 fit in one turn of 3 positions
    assert find_loop([F(252001, 10**5), F(354001, 10**5), F(352001, 10**5)],
                     [F(9984774, 10**6), F(12029856, 10**6), F(12029856, 10**6)]).loop == (0, 1, 2)


def test_harmonic_construction():
    loop = harmonic_unit_loop([2, 4, 8, 8])
    assert loop is not None and len(loop) == 8
    assert loop_is_valid(loop, [F(1)] * 4, [F(2), F(4), F(8), F(8)])
    assert harmonic_unit_loop([2, 3]) is None          # not harmonic
    assert harmonic_unit_loop([2, 2, 2]) is None       # density 3/2


def test_low_density_large_instance_uses_a_construction():
    windows = [1024 + 7 * i for i in range(400)]      # density about 0.17
    result = find_unit_loop(windows, exact_limit=2000)
    check(result, [1] * len(windows), windows)


def test_exact_search_reports_its_budget():
    # {2, 3, M}: no loop; a tiny budget cannot prove it, the full one does
    found = exact_search([1, 1, 1], [2, 3, 60], limit=3)
    assert found.loop is None and not found.complete
    result = find_unit_loop([2, 3, 60], exact_limit=3, explain=False)
    assert result.exists is None and "not proved impossible" in result.explanation
    assert find_unit_loop([2, 3, 60], explain=False).exists is False


# -- property tests ------------------------------------------------------------------

@st.composite
def unit_instances(draw, max_taps=10, low=2, high=50, density=F(5, 6)):
    n = draw(st.integers(1, max_taps))
    windows = draw(st.lists(st.integers(low, high), min_size=n, max_size=n))
    total = sum(F(1, w) for w in windows)
    if total > density:
        # scale the windows up until the density is within the bound
        factor = total / density
        windows = [min(10 * high, -(-w * factor.numerator // factor.denominator)) for w in windows]
    return windows


@settings(max_examples=60, deadline=None)
@given(unit_instances())
def test_density_at_most_five_sixths_always_schedules(windows):
    """Kawamura (2024): every unit pinwheel instance of density <= 5/6 is
    schedulable; the scheduler must find a loop for each."""
    if sum(F(1, w) for w in windows) > F(5, 6):
        return
    result = find_unit_loop(windows, explain=False)
    assert result.exists is True, (windows, result.explanation)
    check(result, [1] * len(windows), windows)


def test_the_hard_band_below_five_sixths():
    """Seeded instances of density in (3/4, 5/6], 10 TAPs, windows 2..50:
    the band the harmonic roundings do not reach."""
    rng = random.Random(6)
    done = 0
    while done < 40:
        windows = [rng.randint(2, 50) for _ in range(rng.randint(6, 10))]
        if not F(3, 4) < sum(F(1, w) for w in windows) <= F(5, 6):
            continue
        done += 1
        result = find_unit_loop(windows, explain=False)
        assert result.exists is True, windows
        check(result, [1] * len(windows), windows)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(1, 7), min_size=1, max_size=4))
def test_none_exists_agrees_with_the_reference(windows):
    result = find_unit_loop(windows, explain=False)
    expected = reference_exists([1] * len(windows), windows)
    assert result.exists is expected, (windows, result)
    if expected:
        check(result, [1] * len(windows), windows)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(1, 3), st.integers(1, 8)), min_size=1, max_size=3))
def test_unequal_runtimes_agree_with_the_reference(taps):
    runtimes = [r for r, _ in taps]
    max_pers = [m for _, m in taps]
    result = find_loop([F(r) for r in runtimes], [F(m) for m in max_pers], explain=False)
    expected = reference_exists(runtimes, max_pers)
    assert result.exists is expected, (taps, result)
    if expected:
        check(result, runtimes, max_pers)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(1, 4), min_size=1, max_size=3), st.integers(4, 7))
def test_short_loops_found_by_enumeration_are_found(windows, length):
    if reference_enumerated([1] * len(windows), windows, min(length, 6)):
        assert find_unit_loop(windows, explain=False).exists is True


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.integers(1, 20), st.integers(1, 400)), min_size=1, max_size=8))
def test_returned_loops_always_check(taps):
    runtimes = [F(r, 10) for r, _ in taps]
    max_pers = [F(m, 10) for _, m in taps]
    result = find_loop(runtimes, max_pers, explain=False, exact_limit=20_000)
    if result.loop is not None:
        check(result, runtimes, max_pers)
    else:
        assert result.exists in (False, None)
        assert result.separations is None
