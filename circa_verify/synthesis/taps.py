"""The TAP compiler: minimized tests, Max-per and Runtime, a loop, a plan.

Seed, "CIRCA" (Fig. 3 and 4) and "Actions"; SEMANTICS.md sections 2 and 4.
From a verified controller :func:`compile_taps` builds the test-action pairs
the RTS runs and the loop that runs them:

1. **Tests.** The latency engine's plan graph gives the reachable states.
   For each rule, the reachable states where it is the rule that applies
   (its *region*) become a short disjunction of feature cubes that holds on
   exactly that region among the reachable states; unreachable states are
   don't-cares. The minimizer (:func:`minimize`) is multi-valued,
   espresso-style: each uncovered region state is expanded into a maximal
   cube that meets no reachable state outside the region (raising whole
   features first, then single values), the cubes are made irredundant by a
   greedy cover; for small boolean encodings pyeda's espresso is run too
   (:func:`espresso_cubes`) and the shorter test kept; the result is checked
   against the state sets it came from. Regions
   are disjoint, so tests of different TAPs never hold together on a
   reachable state: the loop order cannot change what the controller does.
   A rule with an empty region needs no TAP and is dropped. Rules of the
   same action are then merged into one TAP, pair by pair, wherever the
   merged controller still verifies (the latency engine is re-run: merging
   changes episodes and ghosts).
2. **Runtime** ``r = test_time + WCET(action)`` (SEMANTICS.md section 2).
3. **Max-per.** Every preemption the verdict relied on (each ``Bound`` of
   the plan graph with ``preempted`` true, ``D_max(n) < L_min(t, n)``)
   reads, along each enabling-predecessor path ``n_k -> .. -> n_1 -> n``,
   ``D(n) + D(n_1) + .. + D(n_k) < dmin(t)``; each ``D`` is replaced by its
   source in the verified graph (``R`` of the node's rule or pending ghost,
   or a reliable temporal's constant ``dmax``), which bounds the new
   ``D_max`` from above. With ``R_i = maxsep_i + r_i`` these are linear
   inequalities in the separations, ``sum_i a_i (P_i + r_i) + c < dmin``
   (``a_i`` counts rule ``i``'s nodes on the path; only the non-dominated
   paths are kept). If every TAP's longest separation is at most ``P_i``,
   every one of them holds, the old plan graph stays closed under the new
   bounds (arcs only appear for transitions that are not preempted), and the
   compiled plan verifies.

   **Objective**: max-min fairness of ``P_i / r_i`` (progressive filling):
   raise every ``P_i = theta * r_i`` together until an inequality becomes
   tight, freeze the TAPs in it just below that point on the 1 us grid
   (strictness), and go on raising the others. This maximizes the smallest
   ``P_i / r_i``, then the next smallest, and so on: it minimizes the largest
   term ``r_i / P_i`` of the density the scheduler must fit. It is solved
   exactly over rationals (each step is a ratio of sums). A TAP in no
   inequality has no Max-per (none is needed). If no loop meets these
   Max-pers, the filling is redone from the original loop's separations as
   floors (``P_i >= P0_i``), for which the original loop is a witness.
4. **Loop**: :func:`circa_verify.synthesis.schedule.find_loop` on the 1 us grid.
5. **Check**: the compiled controller with the loop is written as a
   :class:`~circa_verify.model.Plan` and verified again by the latency
   engine; the report says so (and keeps the original loop if it failed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Iterable, Sequence

from ..semantics.bounds import max_separations, rule_runtimes, rule_timings
from ..model import Literal, Plan, Rule, Schedule
from ..semantics.plangraph import PlanGraph, explicit_plan_graph, iter_states_of
from ..results import Verdict
from .schedule import ScheduleResult, find_loop, loop_is_valid
from ..language.times import format_time, format_us
from ..semantics.world import World

__all__ = [
    "Tap",
    "Inequality",
    "TapReport",
    "compile_taps",
    "render_taps",
    "tap_plan",
    "tap_plan_text",
    "write_tap_plan",
    "minimize",
    "espresso_cubes",
    "preemption_inequalities",
    "fill_max_pers",
    "GRID",
    "EXPLICIT_LIMIT",
]

#: Max-per values lie on a 1 us grid.
GRID = Fraction(1, 10**6)
#: Domains with at most this many states use the explicit finest plan graph.
EXPLICIT_LIMIT = 20_000

OBJECTIVE = ("max-min fairness of Max-per/Runtime (progressive filling, exact): the smallest "
             "ratio as large as possible, then the next")


@dataclass(frozen=True)
class Tap:
    """A compiled test-action pair (seed, Fig. 3).

    ``rules``: the original rules it compiles; ``test``: cubes of literals
    (a disjunction); ``max_per`` None means no preemption depends on it;
    ``separation``: its longest separation in the loop; ``states``: the
    reachable states where it applies; ``binding``: the inequality that
    fixed its Max-per.
    """

    index: int
    rules: tuple[int, ...]
    action: str
    test: tuple[tuple[Literal, ...], ...]
    runtime: Fraction
    max_per: Fraction | None = None
    separation: Fraction | None = None
    states: int = 0
    binding: str = ""


@dataclass(frozen=True)
class Inequality:
    """``sum_i coefficients[i] * (P_i + r_i) + constant < bound``: one
    enabling-predecessor path of a preemption ``D_max(node) < L_min(t, node)``."""

    transition: str
    node: int
    coefficients: tuple[int, ...]
    constant: Fraction
    bound: Fraction

    def value(self, max_pers: Sequence[Fraction | None], runtimes: Sequence[Fraction]) -> Fraction | None:
        total = self.constant
        for a, p, r in zip(self.coefficients, max_pers, runtimes):
            if a:
                if p is None:
                    return None
                total += a * (p + r)
        return total

    def holds(self, max_pers: Sequence[Fraction | None], runtimes: Sequence[Fraction]) -> bool:
        total = self.value(max_pers, runtimes)
        return total is not None and total < self.bound

    def describe(self, actions: Sequence[str]) -> str:
        terms = [(f"{a} x " if a > 1 else "") + f"R({actions[i]})" for i, a in enumerate(self.coefficients) if a]
        if self.constant:
            terms.append(format_time(self.constant))
        return f"{' + '.join(terms)} < dmin({self.transition}) = {format_time(self.bound)}"


@dataclass(frozen=True)
class TapReport:
    """What :func:`compile_taps` found. ``schedulable`` is true when a loop
    meets every Max-per and the compiled plan re-verified."""

    plan: Plan
    verdict: Verdict
    taps: tuple[Tap, ...] = ()
    schedule: ScheduleResult | None = None
    compiled: Plan | None = None
    compiled_verdict: Verdict | None = None
    inequalities: tuple[Inequality, ...] = ()
    objective: str = OBJECTIVE
    notes: tuple[str, ...] = ()
    reachable_states: int = 0
    problem: str = ""

    @property
    def schedulable(self) -> bool:
        if self.compiled is not None and self.compiled.rules == () and self.compiled_verdict is not None:
            return self.compiled_verdict.verified      # no TAP: the empty loop, trivially
        return (self.compiled is not None and self.compiled_verdict is not None
                and self.compiled_verdict.verified and self.schedule is not None and self.schedule.schedulable)


# -- the multi-valued minimizer ---------------------------------------------------------

Cube = tuple[int, ...]   # per feature, a bitmask of allowed value indices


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
    full = tuple((1 << s) - 1 for s in sizes)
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
            cube = _expand(seed, off_list, full, order, sizes)
            gain = sum(1 for s in on_list if s not in covered and _inside(s, cube))
            key = (-gain, _cost(cube, full), cube)
            if best is None or key < best[0]:
                best = (key, cube)
        assert best is not None
        cube = best[1]
        cubes.append(cube)
        covered.update(s for s in on_list if _inside(s, cube))
    cubes = _irredundant(cubes, on_list)
    return tuple(sorted(set(cubes), key=lambda c: (_cost(c, full), c)))


def _inside(state: tuple[int, ...], cube: Cube) -> bool:
    return all(cube[k] >> v & 1 for k, v in enumerate(state))


def _cost(cube: Cube, full: Cube) -> int:
    return sum(1 for c, f in zip(cube, full) if c != f)


def _expand(seed: tuple[int, ...], off: list[tuple[int, ...]], full: Cube, order: list[int], sizes: Sequence[int]) -> Cube:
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
    members = [frozenset(s for s in on_list if _inside(s, c)) for c in cubes]
    keep = list(range(len(cubes)))
    for i in sorted(range(len(cubes)), key=lambda i: (len(members[i]), cubes[i])):
        others = set().union(*(members[j] for j in keep if j != i)) if len(keep) > 1 else set()
        if members[i] <= others:
            keep.remove(i)
    return [cubes[i] for i in keep]


def _literals(cube: Cube, world: World) -> tuple[Literal, ...]:
    """A cube as literals: ``(F v)``, ``(NOT (F v))`` or ``(F (ONE-OF ..))``."""
    out = []
    for k, feature in enumerate(world.features):
        mask = cube[k]
        if mask == (1 << len(feature.values)) - 1:
            continue
        allowed = tuple(v for j, v in enumerate(feature.values) if mask >> j & 1)
        excluded = tuple(v for j, v in enumerate(feature.values) if not mask >> j & 1)
        if len(allowed) == 1:
            out.append(Literal(feature.name, frozenset(allowed), False, allowed))
        elif len(excluded) == 1:
            out.append(Literal(feature.name, frozenset(allowed), True, excluded))
        else:
            out.append(Literal(feature.name, frozenset(allowed), False, allowed))
    return tuple(out)


# -- reachable states and regions ----------------------------------------------------------

def _graph(plan: Plan, backend: str) -> PlanGraph:
    """The plan graph the verdict rests on: the finest explicit one for
    small domains, else the latency engine's evidence."""
    if plan.domain.state_count() <= EXPLICIT_LIMIT:
        return explicit_plan_graph(plan)
    from ..latency.engine import verify_latency

    verdict = verify_latency(plan, backend=backend, evidence=True)
    if not isinstance(verdict.evidence, PlanGraph):
        raise RuntimeError("the latency engine returned no plan graph")
    return verdict.evidence


def _reachable(graph: PlanGraph, world: World) -> set[tuple[int, ...]]:
    states: set[tuple[int, ...]] = set()
    for node in graph.nodes:
        if node.state is not None:
            states.add(world.encode(dict(node.state)))
            continue
        for cube in node.cubes:
            for values in iter_states_of(cube, graph.features):
                states.add(world.encode(values))
    return states


#: Boolean encodings up to this many variables are also given to espresso.
ESPRESSO_VARIABLES = 12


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
    from pyeda.inter import espresso_tts, exprvars, truthtable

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
        return (tuple((1 << size) - 1 for size in sizes),)
    terms = minimized.to_dnf()
    terms = terms.xs if type(terms).__name__ == "OrOp" else (terms,)
    cubes = []
    for term in terms:
        literals = term.xs if type(term).__name__ == "AndOp" else (term,)
        cube = [(1 << size) - 1 for size in sizes]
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


def _test_cost(cubes: Sequence[Cube], sizes: Sequence[int]) -> tuple[int, int]:
    full = tuple((1 << s) - 1 for s in sizes)
    return len(cubes), sum(_cost(c, full) for c in cubes)


def _compile_test(world: World, region: set, reachable: set) -> tuple[tuple[Literal, ...], ...]:
    sizes = [len(f.values) for f in world.features]
    off = reachable - region
    cubes = minimize(sizes, region, off)
    other = espresso_cubes(sizes, region, off)
    if other is not None and all(any(_inside(s, c) for c in other) for s in region) and \
            not any(_inside(s, c) for s in off for c in other) and \
            _test_cost(other, sizes) < _test_cost(cubes, sizes):
        cubes = tuple(sorted(other, key=lambda c: (_cost(c, tuple((1 << z) - 1 for z in sizes)), c)))
    test = tuple(_literals(c, world) for c in cubes)
    # the check against the state sets it came from
    rule = Rule(0, test, "check")
    for state in reachable:
        if rule.holds(world.decode(state)) != (state in region):
            raise RuntimeError(f"minimized test disagrees with its region at {world.describe(state)}")
    return test


def _verify(plan: Plan, backend: str) -> Verdict:
    from ..latency.engine import verify_latency

    return verify_latency(plan, backend=backend)


# -- Max-per: the preemption inequalities and their solution -------------------------------------

def preemption_inequalities(graph: PlanGraph, plan: Plan) -> tuple[Inequality, ...]:
    """Every preemption the verdict relied on, one inequality per
    non-dominated enabling-predecessor path (module docstring, step 3)."""
    n_rules = len(plan.rules or ())
    nodes = {node.id: node for node in graph.nodes}
    kinds = {t.name: t.kind.value for t in plan.domain.transitions}
    dmins = {t.name: t.dmin for t in plan.domain.transitions}
    by_transition: dict[str, set[int]] = {}
    for b in graph.bounds:
        by_transition.setdefault(b.transition, set()).add(b.node)

    def term(node_id: int) -> tuple[tuple[int, ...], Fraction] | None:
        node = nodes[node_id]
        source = node.dmax_source
        coefficients = [0] * n_rules
        if node.dmax is None:
            return None
        if source.startswith("R(") and source.endswith("of the pending ghost"):
            if node.ghost is None:
                raise RuntimeError(f"node {node_id}: a ghost dwell without a ghost")
            coefficients[node.ghost] = 1
            return tuple(coefficients), Fraction(0)
        if source.startswith("R("):
            if node.rule is None:
                raise RuntimeError(f"node {node_id}: a rule dwell without a rule")
            coefficients[node.rule] = 1
            return tuple(coefficients), Fraction(0)
        return tuple(coefficients), node.dmax     # dmax(reliable): a constant

    found: list[Inequality] = []
    for t, enabled in sorted(by_transition.items()):
        preds: dict[int, set[int]] = {n: set() for n in enabled}
        for arc in graph.arcs:
            if arc.target is None or arc.source not in enabled or arc.target not in enabled:
                continue
            if arc.transition == t and arc.kind == kinds[t]:
                continue
            preds[arc.target].add(arc.source)
        memo: dict[int, list[tuple[tuple[int, ...], Fraction]]] = {}
        active: set[int] = set()

        def paths(n: int) -> list[tuple[tuple[int, ...], Fraction]]:
            """Non-dominated sums of D terms over ep-paths ending at n
            (n's own term included)."""
            if n in memo:
                return memo[n]
            if n in active:
                raise RuntimeError(f"a cycle of enabling predecessors for {t} under a preemption")
            active.add(n)
            here = term(n)
            if here is None:
                raise RuntimeError(f"an infinite dwell on an enabling-predecessor path of {t}")
            below: list[tuple[tuple[int, ...], Fraction]] = []
            for p in sorted(preds[n]):
                below.extend(paths(p))
            if not below:
                result = [here]
            else:
                result = _pareto([(tuple(a + b for a, b in zip(here[0], v)), here[1] + c) for v, c in below])
            active.discard(n)
            memo[n] = result
            return result

        for b in graph.bounds:
            if b.transition != t or not b.preempted:
                continue
            for coefficients, constant in paths(b.node):
                found.append(Inequality(t, b.node, coefficients, constant, dmins[t]))
    # one inequality per distinct left side and bound, the dominated dropped
    unique: dict[tuple, Inequality] = {}
    for q in found:
        unique.setdefault((q.coefficients, q.constant, q.bound), q)
    kept = []
    items = list(unique.values())
    for q in items:
        if any(o is not q and o.bound <= q.bound and o.constant >= q.constant
               and all(x >= y for x, y in zip(o.coefficients, q.coefficients)) and
               (o.bound, o.constant, o.coefficients) != (q.bound, q.constant, q.coefficients)
               for o in items):
            continue
        kept.append(q)
    return tuple(sorted(kept, key=lambda q: (q.transition, q.node, q.coefficients, q.constant)))


def _pareto(vectors: list[tuple[tuple[int, ...], Fraction]]) -> list[tuple[tuple[int, ...], Fraction]]:
    unique = sorted(set(vectors), key=lambda v: (v[0], v[1]))
    kept = []
    for v in unique:
        if any(w != v and w[1] >= v[1] and all(a >= b for a, b in zip(w[0], v[0])) for w in unique):
            continue
        kept.append(v)
    return kept


def _grid_below(value: Fraction) -> Fraction:
    """The largest multiple of the grid strictly below ``value``."""
    return (math.ceil(value / GRID) - 1) * GRID


def fill_max_pers(inequalities: Sequence[Inequality], runtimes: Sequence[Fraction],
                  floors: Sequence[Fraction] | None = None) -> tuple[tuple[Fraction | None, ...], tuple[str, ...]]:
    """Max-per per TAP by progressive filling (module docstring, step 3):
    ``P_i = max(floor_i, theta * r_i)`` raised together, each TAP frozen
    (just below, on the grid) when an inequality it is in becomes tight.
    Returns the Max-pers (None: unconstrained) and the binding inequality of
    each."""
    n = len(runtimes)
    floors = list(floors) if floors is not None else [Fraction(0)] * n
    involved = {i for q in inequalities for i, a in enumerate(q.coefficients) if a}
    frozen: dict[int, Fraction] = {}
    binding = [""] * n
    free = set(involved)
    while free:
        best: Fraction | None = None
        tight: list[Inequality] = []
        for q in inequalities:
            if not any(q.coefficients[i] for i in free):
                continue
            theta = _tight_theta(q, runtimes, floors, frozen, free)
            if theta is None:
                continue
            if best is None or theta < best:
                best, tight = theta, [q]
            elif theta == best:
                tight.append(q)
        if best is None:
            # the free TAPs' inequalities never become tight: nothing binds them
            for i in free:
                frozen[i] = None  # type: ignore[assignment]
            break
        for q in tight:
            for i, a in enumerate(q.coefficients):
                if a and i in free:
                    frozen[i] = max(floors[i], _grid_below(best * runtimes[i]))
                    binding[i] = q.transition
                    free.discard(i)
    result = tuple(frozen.get(i) if i in involved else None for i in range(n))
    return result, tuple(binding)


def _tight_theta(q: Inequality, runtimes, floors, frozen, free) -> Fraction | None:
    """The theta at which ``q`` becomes an equality with the free TAPs at
    ``max(floor_i, theta r_i)``; None if it never does."""
    base = q.constant
    for i, a in enumerate(q.coefficients):
        if not a:
            continue
        if i in free:
            base += a * runtimes[i]
        else:
            value = frozen.get(i)
            if value is None:
                return None
            base += a * (value + runtimes[i])
    # f(theta) = base + sum_{free} a_i max(floor_i, theta r_i): piecewise linear, increasing
    terms = [(floors[i] / runtimes[i], q.coefficients[i], i) for i in free if q.coefficients[i]]
    terms.sort()
    # walk the breakpoints from theta = 0
    slope_terms = [(bp, a, i) for bp, a, i in terms]
    fixed = sum(a * floors[i] for bp, a, i in slope_terms)
    slope = Fraction(0)
    previous = Fraction(0)
    total_at_prev = base + fixed
    if total_at_prev >= q.bound:
        return Fraction(0)
    for bp, a, i in slope_terms:
        # between previous and bp the slope is `slope`
        if slope > 0:
            theta = previous + (q.bound - total_at_prev) / slope
            if theta <= bp:
                return theta
        total_at_prev += slope * (bp - previous)
        previous = bp
        # from bp on, term i grows: a r_i theta replaces a floor_i
        slope += a * runtimes[i]
    if slope == 0:
        return None
    return previous + (q.bound - total_at_prev) / slope


# -- the compiler -------------------------------------------------------------------------------

def compile_taps(plan: Plan, *, backend: str = "auto") -> TapReport:
    """Compile a verified controller into TAPs with Max-per, Runtime and a
    loop, and re-verify the result (module docstring)."""
    if plan.rules is None:
        raise ValueError("the plan has no controller to compile")
    verdict = _verify(plan, backend)
    if not verdict.verified:
        why = verdict.trace.reason.message if verdict.trace is not None else "a violation"
        return TapReport(plan, verdict, problem=f"the controller does not verify under the latency engine, on whose "
                                                f"plan graph Max-per rests ({why}): fix the plan first")
    world = World(plan.domain, plan.rules)
    graph = _graph(plan, backend)
    if not graph.verified:
        raise RuntimeError("the plan graph disagrees with the latency verdict")
    reachable = _reachable(graph, world)
    regions: dict[int, set] = {i: set() for i in range(len(plan.rules))}
    for state in reachable:
        rule = world.rule_of(state)
        if rule is not None:
            regions[rule].add(state)
    notes: list[str] = []
    groups = [(i,) for i in range(len(plan.rules)) if regions[i]]
    for i in range(len(plan.rules)):
        if not regions[i]:
            notes.append(f"rule {i} (do {plan.rules[i].action}) applies in no reachable state: no TAP")
    if not groups:
        # the controller never acts on a reachable state: the empty controller
        # is the same controller there, and it verifies (checked, not assumed)
        empty = replace(plan, rules=(), schedule=Schedule(plan.schedule.test_time, ()), response=())
        empty_verdict = _verify(empty, backend)
        return TapReport(plan, verdict, compiled=empty, compiled_verdict=empty_verdict, notes=tuple(notes),
                         reachable_states=len(reachable),
                         problem="no rule applies in any reachable state: no TAP, nothing to schedule")

    def build(groups_now: list[tuple[int, ...]]) -> tuple[Plan, list[tuple[tuple[Literal, ...], ...]]]:
        """The compiled controller, with the original loop (relabelled) and
        response bounds: the plan graph over reachable states is unchanged."""
        tests = []
        rules = []
        for k, members in enumerate(groups_now):
            region = set().union(*(regions[i] for i in members))
            test = _compile_test(world, region, reachable)
            tests.append(test)
            rules.append(Rule(k, test, plan.rules[members[0]].action))
        where = {i: k for k, members in enumerate(groups_now) for i in members}
        loop = tuple(where[i] for i in (plan.schedule.loop or range(len(plan.rules))) if i in where)
        return replace(plan, rules=tuple(rules), schedule=Schedule(plan.schedule.test_time, loop)), tests

    first, _tests = build(groups)
    first_verdict = _verify(first, backend)
    if not first_verdict.verified:
        raise RuntimeError("the compiled tests do not verify with the original loop (internal error)")
    # merge rules of the same action while the merged controller verifies
    merged = True
    while merged:
        merged = False
        for a in range(len(groups)):
            for b in range(a + 1, len(groups)):
                if plan.rules[groups[a][0]].action != plan.rules[groups[b][0]].action:
                    continue
                trial_groups = [g for k, g in enumerate(groups) if k not in (a, b)]
                trial_groups.insert(a, tuple(sorted(groups[a] + groups[b])))
                trial, _ = build(trial_groups)
                if _verify(trial, backend).verified:
                    notes.append(f"rules {', '.join(map(str, trial_groups[a]))} (do {plan.rules[groups[a][0]].action}) "
                                 f"merged into one TAP: the merged controller verifies")
                    groups = trial_groups
                    first = trial
                    merged = True
                    break
            if merged:
                break
    return _schedule_and_check(plan, verdict, first, groups, backend, notes, len(reachable), regions)


def _schedule_and_check(plan: Plan, verdict: Verdict, compiled: Plan, groups, backend: str, notes: list[str],
                        reachable_count: int, regions) -> TapReport:
    rules = compiled.rules or ()
    runtimes = rule_runtimes(compiled.domain, rules, compiled.schedule.test_time)
    graph = _graph(compiled, backend)
    inequalities = preemption_inequalities(graph, compiled)
    timings = rule_timings(compiled.domain, rules, compiled.schedule, dict(compiled.response))
    floors = [t.response - t.runtime for t in timings]          # what the verified plan used
    for q in inequalities:
        if not q.holds(floors, runtimes):
            raise RuntimeError(f"a preemption the verdict relied on fails at its own bounds: {q}")
    attempts = [(None, "max-min fairness"), (floors, "max-min fairness above the original loop's separations")]
    result: ScheduleResult | None = None
    max_pers: tuple[Fraction | None, ...] = ()
    binding: tuple[str, ...] = ()
    final_plan = None
    final_verdict = None
    for floor_values, label in attempts:
        max_pers, binding = fill_max_pers(inequalities, runtimes, floor_values)
        if any(q.value(max_pers, runtimes) is None or not q.holds(max_pers, runtimes) for q in inequalities):
            raise RuntimeError("Max-per filling broke an inequality (internal error)")
        finite = [p for p in max_pers if p is not None]
        roomy = (max(finite) if finite else Fraction(0)) + sum(runtimes)
        windows = [p if p is not None else roomy for p in max_pers]
        last = floor_values is not None
        result = find_loop(runtimes, windows, grid=GRID, explain=False, exact_limit=50_000)
        if not result.schedulable and last:
            original = compiled.schedule.loop or tuple(range(len(rules)))
            if loop_is_valid(original, runtimes, windows):
                result = replace(result, loop=tuple(original), method="the original loop", exists=True,
                                 separations=max_separations(original, runtimes),
                                 explanation="the original loop meets these Max-pers")
        if result.schedulable:
            candidate = replace(compiled, schedule=Schedule(compiled.schedule.test_time, result.loop), response=())
            candidate_verdict = _verify(candidate, backend)
            if candidate_verdict.verified:
                final_plan, final_verdict = candidate, candidate_verdict
                if floor_values is not None:
                    notes.append("no loop met the max-min Max-pers; filled again above the original separations")
                break
            notes.append(f"the loop for '{label}' did not re-verify (this should not happen); trying again")
        elif last:
            # the report explains the max-min Max-pers (the primary choice):
            # which TAPs clash and what would have to give
            max_pers, binding = fill_max_pers(inequalities, runtimes, None)
            finite = [p for p in max_pers if p is not None]
            roomy = (max(finite) if finite else Fraction(0)) + sum(runtimes)
            result = find_loop(runtimes, [p if p is not None else roomy for p in max_pers], grid=GRID, explain=True)
    separations = result.separations if result is not None and result.schedulable else None
    taps = []
    for k, rule in enumerate(rules):
        members = groups[k]
        taps.append(Tap(
            index=k, rules=tuple(members), action=rule.action, test=rule.test, runtime=runtimes[k],
            max_per=max_pers[k] if max_pers else None,
            separation=separations[k] if separations else None,
            states=sum(len(regions[i]) for i in members),
            binding=binding[k] if binding else "",
        ))
    problem = ""
    if final_plan is None:
        problem = "no loop meets every Max-per" if result is None or not result.schedulable else \
            "the compiled plan did not re-verify"
    return TapReport(plan, verdict, tuple(taps), result, final_plan, final_verdict, tuple(inequalities),
                     OBJECTIVE, tuple(notes), reachable_count, problem)


# -- rendering (seed, Fig. 3) ------------------------------------------------------------------------

def _paper_literal(lit: Literal) -> str:
    name = lit.feature.upper().replace("-", "_")

    def value(v: str) -> str:
        return v.upper().replace("-", "_")

    shown = lit.written or tuple(sorted(lit.allowed))
    text = f"({name} {value(shown[0])})" if len(shown) == 1 else \
        f"({name} (ONE-OF {' '.join(value(v) for v in shown)}))"
    return f"(NOT {text})" if lit.negated else text


def _paper_test(test: tuple[tuple[Literal, ...], ...], indent: int) -> str:
    def cube_text(cube: tuple[Literal, ...], column: int) -> str:
        if not cube:
            return "T"
        if len(cube) == 1:
            return _paper_literal(cube[0])
        pad = "\n" + " " * (column + 5)
        return "(AND " + pad.join(_paper_literal(lit) for lit in cube) + ")"

    if len(test) == 1:
        return cube_text(test[0], indent)
    pad = "\n" + " " * (indent + 4)
    return "(OR " + pad.join(cube_text(c, indent + 4) for c in test) + ")"


def render_taps(report: TapReport) -> str:
    """The TAPs as the seed's Fig. 3 prints them (times in microseconds,
    readable units beside), then the loop and the check."""
    lines: list[str] = []
    if report.problem and not report.taps:
        lines.append(f"{report.plan.path}: {report.problem}")
        for note in report.notes:
            lines.append(f"  note: {note}")
        return "\n".join(lines)
    for tap in report.taps:
        lines.append(f"#<TAP {tap.index}>")
        lines.append(f"  Tests : {_paper_test(tap.test, len('  Tests : '))}")
        lines.append(f"  Acts  : {tap.action.replace('-', '_')}")
        if tap.max_per is None:
            lines.append("  Max-per : none (no preemption depends on it)")
        else:
            lines.append(f"  Max-per : {format_us(tap.max_per):<10} ({format_time(tap.max_per)})")
        lines.append(f"  Runtime : {format_us(tap.runtime):<10} ({format_time(tap.runtime)})")
        lines.append("")
    result = report.schedule
    if result is not None and result.schedulable:
        total = sum(report.taps[j].runtime for j in result.loop)
        lines.append(f"Loop : {' '.join(str(j) for j in result.loop)}")
        positions = f"{len(result.loop)} position" + ("" if len(result.loop) == 1 else "s")
        lines.append(f"  {positions}, {format_time(total)} per turn, density "
                     f"{float(result.density):.4f}, found by {result.method}")
        for tap in report.taps:
            bound = "no Max-per" if tap.max_per is None else f"Max-per {format_time(tap.max_per)}"
            lines.append(f"  TAP {tap.index}: longest separation {format_time(tap.separation)} ({bound}), "
                         f"R = {format_time(tap.separation + tap.runtime)}")
    elif result is not None:
        lines.append("Loop : none")
        lines.extend("  " + line for line in result.explanation.splitlines())
    lines.append(f"Max-per objective: {report.objective}")
    binding = [q for q in report.inequalities]
    if binding:
        lines.append(f"Preemptions relied on ({len(binding)} path inequalities), for example:")
        actions = [tap.action for tap in report.taps]
        for q in binding[:6]:
            lines.append(f"  {q.describe(actions)}")
    for note in report.notes:
        lines.append(f"Note: {note}")
    if report.compiled_verdict is not None:
        state = "verified" if report.compiled_verdict.verified else "NOT verified"
        lines.append(f"Compiled plan re-verified by the latency engine: {state} "
                     f"({report.reachable_states} reachable states)")
    if report.problem:
        lines.append(f"Problem: {report.problem}")
    return "\n".join(lines)


# -- writing the plan back ---------------------------------------------------------------------------

def tap_plan(report: TapReport) -> Plan:
    """The compiled controller with its loop, as a plan (verified)."""
    if report.compiled is None:
        raise ValueError(report.problem or "nothing was compiled")
    return report.compiled


def _header(report: TapReport) -> list[str]:
    lines = [f"TAPs compiled by circa-verify from {report.plan.path} (seed Fig. 3): tests minimized on the",
             f"{report.reachable_states} reachable states; the loop meets every Max-per.", ""]
    for tap in report.taps:
        max_per = "none needed" if tap.max_per is None else f"{format_us(tap.max_per)} us ({format_time(tap.max_per)})"
        lines.append(f"TAP {tap.index}: {tap.action}: Max-per {max_per}, Runtime {format_us(tap.runtime)} us "
                     f"({format_time(tap.runtime)})")
    return lines


def tap_plan_text(report: TapReport, path: str) -> str:
    """The text of :func:`tap_plan`, to be written at ``path``."""
    from ..language.planwriter import plan_text

    plan = tap_plan(report)
    return plan_text(plan, path, header=_header(report))


def write_tap_plan(report: TapReport, path: str) -> None:
    """Write the compiled tests, the loop and the schedule as a plan file
    that ``circa-verify`` verifies."""
    text = tap_plan_text(report, path)
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(text)
