"""The least fixpoint of section 4 on the finest partition, symbolically.

SEMANTICS.md section 4 (seed, "Algorithm"). For each nonvolitional ``t``
with ``dmin(t) > 0`` the sets ``Ge_s(t) = {n : W(t, n) >= s}``, where
``W(t, n) = D_max(n) + max over ep(t, n) of W(t, p)``
(:func:`circa_verify.semantics.definitions.latency_weights`), are computed for
the finitely many sums ``s`` of dwell values below ``dmin(t)``; ``t`` is not
preempted at ``n`` iff ``n in Ge_dmin(t)`` (equivalent to
``D_max(n) >= L_min(t, n)``). ``L_min`` is read off these sets with the one
formula, :func:`circa_verify.semantics.definitions.lmin_from_weights`. When
the sums are many (fine-grained times against long deadlines) and the nodes
enabling ``t`` few, the same definitions are evaluated on those nodes
enumerated. Reachability given the preemption sets and preemption sets given
the arcs alternate until stable (:func:`least_fixpoint`).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Mapping, Sequence

from ..language.model import Transition
from ..semantics.definitions import enabling_edges, is_preempted, latency_weights, lmin_from_weights, weight_needed
from ..semantics.plangraph import node_arcs
from .loop import GHOST, Loop, Set

__all__ = ["Fixpoint", "TimedBounds", "timed_bounds", "least_fixpoint", "MAX_THRESHOLDS", "EXPLICIT_NODES"]


@dataclass
class Fixpoint:
    """The iterates of the least fixpoint: BFS layers and preemption sets."""

    layers: list[Set]
    reached: Set
    unpreempted: dict[str, Set]
    iterations: int
    thresholds: int
    explicit: int = 0


def _sums_below(values: Sequence[Fraction], limit: Fraction, cap: int | None = None) -> list[Fraction] | None:
    """Every sum of one or more of ``values`` (with repetition) below
    ``limit``, ascending; None once there are more than ``cap`` of them.
    (Integer arithmetic on a common denominator: these can be many.)"""
    scale = math.lcm(limit.denominator, *(v.denominator for v in values))
    top = int(limit * scale)
    steps = sorted({int(v * scale) for v in values if v < limit})
    found: set[int] = set(steps)
    frontier = list(steps)
    while frontier:
        if cap is not None and len(found) > cap:
            return None
        following = []
        for total in frontier:
            for step in steps:
                more = total + step
                if more < top and more not in found:
                    found.add(more)
                    following.append(more)
        frontier = following
    if cap is not None and len(found) > cap:
        return None
    return [Fraction(x, scale) for x in sorted(found)]


def _weight_sets(loop: Loop, t: Transition, reached: Set, unpreempted: Mapping[str, Set]) -> tuple[list[Fraction], dict[Fraction, Set], dict[Fraction, Set], Set]:
    """``Ge_s(t)`` for every threshold ``s``: the reached, ``t``-enabled nodes
    with ``W(t, n) >= s``, and the cached ``Post_{!=t}(Ge_s)``.

    ``n in Ge_s`` iff ``D_max(n) >= s`` or some enabling predecessor ``p`` has
    ``W(t, p) >= s - D_max(n)``
    (:func:`~circa_verify.semantics.definitions.weight_needed`); ``W(t, p)`` is a sum of dwell values, so
    ``s - D_max(n)`` rounds up to the next such sum, which is below ``s``.
    """
    sp = loop.space
    enabled = sp.intersect(reached, loop.pre[t.name])
    classes = [(d, sp.intersect(part, enabled)) for d, part in loop.dwell_classes]
    classes = [(d, part) for d, part in classes if not sp.is_empty(part)]
    infinite = sp.intersect(enabled, loop.infinite)
    weightless = loop.union_of(part for d, part in classes if d == 0)
    if not sp.is_empty(weightless):
        # a cycle of enabling predecessors makes W infinite (latency_weights); one of
        # dwell 0 never climbs the thresholds: the nodes of dwell 0 with enabling
        # predecessors of dwell 0 without end (on or after such a cycle) weigh infinite
        chained = weightless
        while True:
            fewer = sp.intersect(weightless, loop.post(chained, unpreempted, exclude=t, within=enabled))
            if sp.equal(fewer, chained):
                break
            chained = fewer
        infinite = sp.union(infinite, chained)
    sums = _sums_below([d for d, _ in classes], t.dmin)
    thresholds = (sums or []) + [t.dmin]
    ge: dict[Fraction, Set] = {}
    posts: dict[Fraction, Set] = {}

    def post_of(level: Fraction) -> Set:
        if level not in posts:
            posts[level] = loop.post(ge[level], unpreempted, exclude=t, within=enabled)
        return posts[level]

    def ceil(x: Fraction) -> Fraction | None:
        k = bisect.bisect_left(thresholds, x)
        return thresholds[k] if k < len(thresholds) else None

    for s in thresholds:
        result = infinite
        zero_dwell = None   # nodes of dwell 0: they weigh what their heaviest enabling predecessor weighs
        for d, part in classes:
            needed = weight_needed(d, s)
            if needed is None:
                result = sp.union(result, part)
                continue
            if needed == s:
                zero_dwell = part if zero_dwell is None else sp.union(zero_dwell, part)
                continue
            level = ceil(needed)
            if level is None or level >= s:
                raise RuntimeError(f"threshold {needed} has no smaller sum (internal error)")
            result = sp.union(result, sp.intersect(part, post_of(level)))
        if zero_dwell is not None:
            # W(t, n) >= s at a node of dwell 0 iff some enabling predecessor's is:
            # the least set closed under that, grown from the other nodes of Ge_s
            while True:
                grown = sp.union(result, sp.intersect(zero_dwell, loop.post(result, unpreempted, exclude=t,
                                                                              within=enabled)))
                if sp.equal(grown, result):
                    break
                result = grown
        ge[s] = result
    return thresholds, ge, posts, enabled


#: more threshold sets than this for one transition, and at most
#: EXPLICIT_NODES reached nodes enabling it: compute W on those nodes
#: enumerated instead (fine-grained times against long deadlines make the
#: thresholds many; the sets involved are then small)
MAX_THRESHOLDS = 256
EXPLICIT_NODES = 50_000


class TimedBounds:
    """``W(t, .)`` and ``L_min(t, .)`` on the reached nodes enabling ``t``,
    on the arcs of the current graph (SEMANTICS.md section 4): the symbolic
    threshold sets, or the same definitions on enumerated nodes."""

    def __init__(self, loop: Loop, t: Transition, reached: Set, unpreempted: Mapping[str, Set]) -> None:
        self.loop, self.t = loop, t
        self.unpreempted_arcs = unpreempted
        sp = loop.space
        self.enabled = enabled = sp.intersect(reached, loop.pre[t.name])
        present = [d for d, part in loop.dwell_classes if not sp.is_empty(sp.intersect(part, enabled))]
        many = _sums_below(present, t.dmin, cap=MAX_THRESHOLDS) is None
        self.explicit = many and sp.count(enabled) <= EXPLICIT_NODES
        if self.explicit:
            self.thresholds = 0
            self._explicit()
        else:
            self.levels, self.ge, self.posts, _ = _weight_sets(loop, t, reached, unpreempted)
            self.thresholds = len(self.levels)
            #: the nodes where ``t`` is not preempted: ``W(t, n) >= dmin(t)``
            self.unpreempted = self.ge[t.dmin]

    # -- enumerated ------------------------------------------------------------
    def _key(self, node: Mapping[str, str]) -> tuple[tuple[int, ...], int | None]:
        world = self.loop.world
        state = world.encode({f.name: node[f.name] for f in self.loop.domain.features})
        return state, (None if node[GHOST] == "none" else int(node[GHOST]))

    def _explicit(self) -> None:
        loop, t, sp = self.loop, self.t, self.loop.space
        nodes = {self._key(n): n for n in sp.iter_states(self.enabled)}
        allowed_at = {u.name: {self._key(n) for n in sp.iter_states(sp.intersect(self.unpreempted_arcs[u.name],
                                                                                   self.enabled))}
                      for u in loop.timed}
        arcs = []
        for key in nodes:
            def allowed(u: Transition, key=key) -> bool:
                return u.dmin == 0 or key in allowed_at[u.name]
            arcs.extend((key, name, kind, target) for name, kind, target, _why
                        in node_arcs(loop.world, key, allowed, loop.state_regions))
        edges = enabling_edges(t, arcs, nodes)
        self._dwells = {key: loop.dwell_of(key[0], key[1])[0] for key in nodes}
        self._weights, graph = latency_weights(nodes, edges, self._dwells)
        self._lmins: dict[Any, Fraction] = {
            key: lmin_from_weights(t.dmin, [self._weights[p] for p in graph.predecessors(key)]) for key in nodes}
        keep = [nodes[k] for k in nodes if not is_preempted(self._dwells[k], self._lmins[k])]
        self.unpreempted = loop.union_of(sp.state(n) for n in keep)
        self._nodes = nodes

    # -- reading the bounds -----------------------------------------------------
    def _post(self, level: Fraction) -> Set:
        sp = self.loop.space
        if level not in self.posts:
            self.posts[level] = self.loop.post(self.ge[level], self.unpreempted_arcs, exclude=self.t,
                                               within=self.enabled)
        return self.posts[level]

    def weight(self, node: Mapping[str, str]) -> Fraction:
        """``min(W(t, node), dmin(t))`` (``node`` enables ``t``)."""
        if self.explicit:
            w = self._weights[self._key(node)]
            return self.t.dmin if w is None else min(w, self.t.dmin)
        single = self.loop.space.state(node)
        return max((level for level in self.levels if self.loop.space.subset(single, self.ge[level])),
                   default=Fraction(0))

    def at_least(self, weight: Fraction) -> Set:
        """The enabled nodes with ``W(t, n) >= weight`` (``0 < weight <=
        dmin(t)``): a threshold set (``W`` is a sum of dwell values, so
        ``weight`` rounds up to the next threshold), or the enumerated
        nodes' weights read."""
        sp = self.loop.space
        if self.explicit:
            return self.loop.union_of(sp.state(node) for key, node in self._nodes.items()
                                      if self._weights[key] is None or self._weights[key] >= weight)
        k = bisect.bisect_left(self.levels, weight)
        if k == len(self.levels):
            return sp.empty
        return self.ge[self.levels[k]]

    def lmin(self, node: Mapping[str, str]) -> Fraction:
        """``L_min(t, node)``."""
        if self.explicit:
            return self._lmins[self._key(node)]
        single = self.loop.space.state(node)
        for level in reversed(self.levels):
            if self.loop.space.subset(single, self._post(level)):
                return lmin_from_weights(self.t.dmin, [level])
        return lmin_from_weights(self.t.dmin, [])

    def tightest(self, part: Set, dwell: Fraction) -> tuple[Fraction, Set] | None:
        """The smallest ``L_min(t, n)`` above ``dwell`` over the nodes ``n``
        of ``part`` (enabled nodes of ``D_max = dwell``) where ``t`` is
        preempted, and those nodes; None when it is preempted at none.
        Symbolically: the preempted ones have no enabling predecessor in
        ``Ge_c``, ``c`` the threshold of ``dmin - dwell``; the heaviest
        predecessor among them is the largest level whose ``Post`` meets
        them, found by bisection (``Post(Ge_s)`` shrinks as ``s`` grows), so
        only a few images are made, not one per level."""
        sp = self.loop.space
        if dwell >= self.t.dmin:   # L_min <= dmin: preempted nowhere
            return None
        if self.explicit:
            found = [(lmin, sp.intersect(piece, part)) for lmin, piece in self.lmin_classes() if lmin > dwell]
            found = [(lmin, where) for lmin, where in found if not sp.is_empty(where)]
            return found[0] if found else None
        k = bisect.bisect_left(self.levels, self.t.dmin - dwell)
        preempted = part if k == len(self.levels) else sp.difference(part, self._post(self.levels[k]))
        if sp.is_empty(preempted):
            return None
        low, high = 0, k   # the levels below index k: find the largest whose Post meets ``preempted``
        while low < high:
            middle = (low + high) // 2
            if sp.is_empty(sp.intersect(preempted, self._post(self.levels[middle]))):
                high = middle
            else:
                low = middle + 1
        if low == 0:   # no enabling predecessor there
            return lmin_from_weights(self.t.dmin, []), sp.difference(preempted, self._post(self.levels[0]))
        level = self.levels[low - 1]
        where = sp.intersect(preempted, self._post(level))
        if low < len(self.levels):
            where = sp.difference(where, self._post(self.levels[low]))
        return lmin_from_weights(self.t.dmin, [level]), where

    def lmin_classes(self) -> list[tuple[Fraction, Set]]:
        """The enabled nodes by their ``L_min`` value."""
        sp = self.loop.space
        if self.explicit:
            by_value: dict[Fraction, list[Mapping[str, str]]] = {}
            for key, node in self._nodes.items():
                by_value.setdefault(self._lmins[key], []).append(node)
            return [(value, self.loop.union_of(sp.state(n) for n in members))
                    for value, members in sorted(by_value.items())]
        table: list[tuple[Fraction, Set]] = []
        covered = sp.empty
        for level in reversed(self.levels):
            post = self._post(level)
            piece = sp.difference(post, covered)
            if not sp.is_empty(piece):
                table.append((lmin_from_weights(self.t.dmin, [level]), piece))
            covered = sp.union(covered, post)
        rest = sp.difference(self.enabled, covered)
        if not sp.is_empty(rest):
            table.append((lmin_from_weights(self.t.dmin, []), rest))
        return table


def timed_bounds(loop: Loop, t: Transition, reached: Set, unpreempted: Mapping[str, Set]) -> TimedBounds:
    """:class:`TimedBounds` of ``t``, made once per reached set and what of
    ``unpreempted`` the arcs read (:meth:`Loop.moving_key`): the fixpoint's
    last iteration, the witness and the evidence share them."""
    key = (t.name, reached, loop.moving_key(unpreempted))
    bounds = loop.bounds_cache.get(key)
    if bounds is None:
        bounds = loop.bounds_cache[key] = TimedBounds(loop, t, reached, unpreempted)
    return bounds


def least_fixpoint(loop: Loop) -> Fixpoint:
    """The least plan graph: reachability and preemption, alternated (an
    iteration whose arcs are those of an earlier one repeats its sets from
    the caches of :meth:`Loop.reachable` and :func:`timed_bounds`)."""
    sp = loop.space
    unpreempted = {t.name: sp.empty for t in loop.timed}
    iterations = 0
    thresholds = 0
    explicit = 0
    while True:
        iterations += 1
        layers, reached = loop.reachable(unpreempted,
                                         f"reachability layers of fixpoint iteration {iterations} (latency engine)")
        fresh = {}
        for t in loop.timed:
            bounds = timed_bounds(loop, t, reached, unpreempted)
            thresholds = max(thresholds, bounds.thresholds)
            explicit += bounds.explicit
            fresh[t.name] = bounds.unpreempted
        if all(sp.equal(fresh[name], unpreempted[name]) for name in fresh):
            return Fixpoint(layers, reached, unpreempted, iterations, thresholds, explicit)
        unpreempted = fresh


