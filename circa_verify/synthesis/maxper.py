"""Max-per: the preemption inequalities of a verified plan and their solution.

Seed, "Actions" (Max-per: the longest a TAP may wait) and Fig. 3;
SEMANTICS.md sections 2 and 4. Every preemption the verdict relied on (each
``Bound`` of the plan graph with ``preempted`` true, ``D_max(n) < L_min(t,
n)``) reads, along each enabling-predecessor path ``n_k -> .. -> n_1 ->
n``, ``D(n) + D(n_1) + .. + D(n_k) < dmin(t)``; each ``D`` is replaced by
its source in the verified graph (``R`` of the node's rule or pending
ghost, or a reliable temporal's constant ``dmax``). With ``R_i = maxsep_i +
r_i`` these are linear inequalities in the separations, ``sum_i a_i (P_i +
r_i) + c < dmin`` (:func:`preemption_inequalities`; only the non-dominated
paths are kept).

**Objective** (:func:`fill_max_pers`): max-min fairness of ``P_i / r_i``
(progressive filling): raise every ``P_i = theta * r_i`` together until an
inequality becomes tight, freeze the TAPs in it just below that point on
the 1 us grid (strictness), and go on raising the others. Solved exactly
over rationals (each step is a ratio of sums). A TAP in no inequality has
no Max-per (none is needed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from ..language.times import format_time
from ..language.model import Plan
from ..semantics.plangraph import PlanGraph

__all__ = ["Inequality", "preemption_inequalities", "fill_max_pers", "GRID"]

#: Max-per values lie on a 1 us grid.
GRID = Fraction(1, 10**6)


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

