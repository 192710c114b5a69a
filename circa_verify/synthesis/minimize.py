"""The one test minimizer: short covers of a region by cubes.

Seed, "CIRCA" (Fig. 3: a TAP's test is a short disjunction of feature
conditions) and "DAP Technique" (each action's test covers the nodes that
assigned it). Both the planner and the TAP compiler ask the same question:
a short union of cubes (:mod:`circa_verify.semantics.cubes`) that covers
every *on* state and meets no *off* state, states in neither being
don't-cares. The algebra is espresso's:

- :func:`minimize` over explicit states: each uncovered on state is
  expanded into a maximal cube clear of the off states (whole features
  first, then single values, in several feature orders), then the cover is
  made irredundant;
- :func:`espresso_cubes`: pyeda's espresso on a boolean encoding (small
  domains);
- :func:`expand_cubes` over cubes: merge, widen each cube clear of the off
  cubes, drop the contained ones (for regions too large to list).

A cover's cost is :func:`cover_cost` (cubes, then literals); the cheaper
candidate wins, the first on a tie. The two callers differ only in their
inputs: :func:`state_test` (the TAP compiler) gets the reachable states of
a verified plan graph; :func:`plan_tests` (the planner) gets the abstract
nodes of each action, where the unreachable states are the don't-cares and
the result is checked on BDDs.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from pyeda.inter import espresso_tts, exprvars, truthtable

from ..symbolic import make_space
from ..semantics.cubes import NOOP, CompiledDomain, Cube, contains_state, full_cube, literal_count, meets, states_of, within

__all__ = [
    "minimize",
    "espresso_cubes",
    "expand_cubes",
    "cover_cost",
    "state_test",
    "plan_tests",
    "ESPRESSO_VARIABLES",
    "EXPLICIT_MINIMIZE",
]

#: Boolean encodings up to this many variables are also given to espresso.
ESPRESSO_VARIABLES = 12
#: Up to this many states in the planner's reachable nodes, its tests are
#: also minimized over explicit states (:func:`minimize`).
EXPLICIT_MINIMIZE = 1_000


def cover_cost(cubes: Sequence[Cube], full: Cube) -> tuple[int, int]:
    """Cubes, then literals: what "shorter" means for a test."""
    return len(cubes), sum(literal_count(c, full) for c in cubes)


# -- over explicit states ---------------------------------------------------------------

def minimize(sizes: Sequence[int], on: Iterable[tuple[int, ...]], off: Iterable[tuple[int, ...]]) -> tuple[Cube, ...]:
    """A short cover of ``on`` by cubes that meet no state of ``off``
    (states not in either are don't-cares). ``sizes``: values per feature.

    >>> minimize([2, 3], [(0, 0), (0, 1)], [(1, 0), (0, 2)])
    ((1, 3),)
    """
    on_list = sorted(set(on))
    off_list = sorted(set(off))
    if set(on_list) & set(off_list):
        raise ValueError("a state is both in and out of the region")
    n = len(sizes)
    full = full_cube(sizes)
    orders = [list(range(n)), list(reversed(range(n)))]
    # features that separate the region from the rest most often go last
    if on_list and off_list:
        weight = [0] * n
        probe = on_list[: min(len(on_list), 64)]
        for k in range(n):
            weight[k] = sum(1 for s in probe for o in off_list[:512] if s[k] != o[k])
        orders.append(sorted(range(n), key=lambda k: (weight[k], k)))
    covered: set[tuple[int, ...]] = set()
    cubes: list[Cube] = []
    for seed in on_list:
        if seed in covered:
            continue
        best = None
        for order in orders:
            cube = _expand_state(seed, off_list, full, order, sizes)
            gain = sum(1 for s in on_list if s not in covered and contains_state(s, cube))
            key = (-gain, literal_count(cube, full), cube)
            if best is None or key < best[0]:
                best = (key, cube)
        if best is None:
            raise RuntimeError(f"no feature order expanded the state {seed}")
        cube = best[1]
        cubes.append(cube)
        covered.update(s for s in on_list if contains_state(s, cube))
    cubes = _irredundant(cubes, on_list)
    return tuple(sorted(set(cubes), key=lambda c: (literal_count(c, full), c)))


def _expand_state(seed: tuple[int, ...], off: list[tuple[int, ...]], full: Cube, order: list[int],
                  sizes: Sequence[int]) -> Cube:
    """Widen the minterm ``seed`` feature by feature (whole features, then
    single values) while it meets no ``off`` state."""
    cube = [1 << v for v in seed]
    # misses[j]: features where off state j lies outside the cube; an off
    # state with exactly one miss blocks widening that feature to its value
    misses = [sum(1 for k in range(len(seed)) if not cube[k] >> o[k] & 1) for o in off]

    def blocked(k: int, mask: int) -> bool:
        for j, o in enumerate(off):
            if misses[j] == 1 and not cube[k] >> o[k] & 1 and mask >> o[k] & 1:
                return True
        return False

    def widen(k: int, mask: int) -> None:
        for j, o in enumerate(off):
            if not cube[k] >> o[k] & 1 and mask >> o[k] & 1:
                misses[j] -= 1
        cube[k] |= mask

    for k in order:
        extra = full[k] & ~cube[k]
        if extra and not blocked(k, extra):
            widen(k, extra)
    for k in order:
        for v in range(sizes[k]):
            bit = 1 << v
            if not cube[k] & bit and not blocked(k, bit):
                widen(k, bit)
    return tuple(cube)


def _irredundant(cubes: list[Cube], on_list: list[tuple[int, ...]]) -> list[Cube]:
    """Drop cubes whose region states the others cover (largest kept first)."""
    members = [frozenset(s for s in on_list if contains_state(s, c)) for c in cubes]
    keep = list(range(len(cubes)))
    for i in sorted(range(len(cubes)), key=lambda i: (len(members[i]), cubes[i])):
        others = set().union(*(members[j] for j in keep if j != i)) if len(keep) > 1 else set()
        if members[i] <= others:
            keep.remove(i)
    return [cubes[i] for i in keep]


def espresso_cubes(sizes: Sequence[int], on: Iterable[tuple[int, ...]],
                   off: Iterable[tuple[int, ...]]) -> tuple[Cube, ...] | None:
    """pyeda's espresso on a boolean encoding: one variable per feature of
    two values (set: the first value), one per value (one-hot) otherwise;
    codes that are no state, and states in neither set, are don't-cares.
    None when the encoding has more than ``ESPRESSO_VARIABLES`` variables."""
    columns: list[tuple[int, int]] = []          # variable -> (feature, value it asserts)
    for k, size in enumerate(sizes):
        if size == 2:
            columns.append((k, 0))
        else:
            columns.extend((k, v) for v in range(size))
    if len(columns) > ESPRESSO_VARIABLES:
        return None

    def code(state: tuple[int, ...]) -> int:
        bits = 0
        for bit, (k, v) in enumerate(columns):
            if state[k] == v:
                bits |= 1 << bit
        return bits

    table = ["-"] * (1 << len(columns))
    for state in off:
        table[code(state)] = "0"
    for state in on:
        table[code(state)] = "1"
    if "1" not in table:
        return ()
    variables = exprvars("x", len(columns))
    (minimized,) = espresso_tts(truthtable(variables, "".join(table)))
    text = str(minimized.to_dnf())
    if text == "1":
        return (full_cube(sizes),)
    terms = minimized.to_dnf()
    terms = terms.xs if type(terms).__name__ == "OrOp" else (terms,)
    cubes = []
    for term in terms:
        literals = term.xs if type(term).__name__ == "AndOp" else (term,)
        cube = list(full_cube(sizes))
        for literal in literals:
            name = str(literal)
            negative = name.startswith("~")
            k, v = columns[int(name.strip("~x[]"))]
            mask = 1 << v
            if sizes[k] == 2 and negative:
                mask = 1 << (1 - v)
            elif negative:
                mask = ((1 << sizes[k]) - 1) & ~mask
            cube[k] &= mask
        cubes.append(tuple(cube))
    return tuple(cubes)


def state_test(sizes: Sequence[int], on: set[tuple[int, ...]], off: set[tuple[int, ...]]) -> tuple[Cube, ...]:
    """The TAP compiler's test: the shorter of :func:`minimize` and (when it
    fits the states it came from) :func:`espresso_cubes`, cheapest cube first."""
    full = full_cube(sizes)
    candidates = [minimize(sizes, on, off)]
    other = espresso_cubes(sizes, on, off)
    if other is not None and all(any(contains_state(s, c) for c in other) for s in on) and \
            not any(contains_state(s, c) for s in off for c in other):
        candidates.append(other)
    best = min(candidates, key=lambda cubes: cover_cost(cubes, full))
    return tuple(sorted(best, key=lambda c: (literal_count(c, full), c)))


# -- over cubes ----------------------------------------------------------------------------

def _widen(full: Cube, cube: Cube, off: Sequence[Cube]) -> Cube:
    """Widen each feature of ``cube`` to its whole domain where that keeps it
    clear of ``off`` (espresso's EXPAND step, greedy, feature order)."""
    cur = list(cube)
    for k in range(len(cur)):
        if cur[k] == full[k]:
            continue
        trial = list(cur)
        trial[k] = full[k]
        if not any(meets(trial, o) for o in off):
            cur = trial
    return tuple(cur)


def _merge(cubes: list[Cube]) -> list[Cube]:
    """Merge cubes equal but in one feature (their union is then a cube),
    until none merge: the union stays exactly the same set of states."""
    cubes = sorted(set(cubes))
    changed = True
    while changed:
        changed = False
        for i in range(len(cubes)):
            for j in range(i + 1, len(cubes)):
                a, b = cubes[i], cubes[j]
                diff = [k for k in range(len(a)) if a[k] != b[k]]
                if len(diff) == 1:
                    k = diff[0]
                    merged = a[:k] + (a[k] | b[k],) + a[k + 1:]
                    cubes = [x for n, x in enumerate(cubes) if n not in (i, j)] + [merged]
                    changed = True
                    break
            if changed:
                break
    return sorted(cubes)


def expand_cubes(full: Cube, cubes: Iterable[Cube], off: Sequence[Cube]) -> list[Cube]:
    """Cube expansion: merge, widen each cube clear of ``off``, drop the
    cubes another one contains."""
    chosen: list[Cube] = []
    for cube in _merge(list(cubes)):
        if any(within(cube, done) for done in chosen):
            continue
        wide = _widen(full, cube, off)
        chosen = [x for x in chosen if not within(x, wide)]
        chosen.append(wide)
    return [cube for cube in _merge(chosen) if not any(cube != other and within(cube, other) for other in chosen)]


def plan_tests(c: CompiledDomain, regions: dict[int, list[Cube]], backend: str = "auto") -> dict[int, list[Cube]]:
    """The planner's test per action: cubes covering its nodes, clear of
    every other reachable node (unreachable states are don't-cares).

    Candidates, the cheapest kept: cube expansion; :func:`minimize` over
    explicit states (small spaces); the cubes of the BDD of ``region |
    unreachable`` (symbolic layer), then expanded. Each is checked on BDDs:
    it covers the region and meets no other reachable node. (Unlike
    :func:`state_test`, no espresso candidate, and the cubes are sorted by
    their masks: the planner's plan files stay as they are.)"""
    total = sum(c.size(cube) for cubes in regions.values() for cube in cubes)
    try:
        space = make_space(c.domain, backend=backend)
    except ImportError:
        space = None
    explicit = total <= EXPLICIT_MINIMIZE
    sizes = [len(vs) for vs in c.values]
    care = None
    if space is not None:
        care = space.union_all(space.cube(c.named(cube)) for cubes in regions.values() for cube in cubes)
    tests: dict[int, list[Cube]] = {}
    for a, cubes in regions.items():
        if a == NOOP:
            continue
        off = [cube for b, cs in regions.items() if b != a for cube in cs]
        candidates = [expand_cubes(c.full, cubes, off)]
        if explicit:
            on_states = [st for cube in cubes for st in states_of(cube)]
            off_states = [st for cube in off for st in states_of(cube)]
            candidates.append([tuple(cube) for cube in minimize(sizes, on_states, off_states)])
        if space is not None:
            on = space.union_all(space.cube(c.named(cube)) for cube in cubes)
            loose = space.union(on, space.complement(care))
            from_bdd = [c.mask_of(cube) for cube in space.cubes(loose)]
            candidates.append(expand_cubes(c.full, from_bdd, off))
        best = min(candidates, key=lambda cs: cover_cost(cs, c.full))
        if space is not None:
            test = space.union_all(space.cube(c.named(cube)) for cube in best)
            off_set = space.union_all(space.cube(c.named(cube)) for cube in off) if off else space.empty
            if not space.subset(on, test) or not space.disjoint(test, off_set):
                raise RuntimeError(f"planner bug: the test of {c.trans[a].name} does not fit its region")
        tests[a] = sorted(best)
    return tests
