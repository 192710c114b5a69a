"""The latency-bound verifier: the seed's CIRCA model on BDD node sets.

Seed, "Definitions" and "Algorithm"; SEMANTICS.md section 4, exactly. The
verdict is the verdict of the *finest* plan graph (one node per reachable
``(state, pending ghost)``), computed without enumerating states:

1. **Coarse pass.** Nodes are the rule regions paired with a pending ghost
   (one node per rule, plus "no rule"), cut down to the states reachable when
   no transition is ever preempted (a superset of every plan graph's states,
   closed under every arc), with the seed's possibly/necessarily enabled
   readings. A coarse graph that verifies proves the finest one
   (SEMANTICS.md sections 4 and 5: refining never loses precision), and its
   nodes are the certificate.
2. **Counterexample-guided splitting.** When the coarse graph reaches
   FAILURE (or an ambiguous node), the last node on a shortest such path
   that is not yet a single state is split by one feature's values (the
   features the failing transition, the action or a reliable dwell read
   first), and the coarse graph is rebuilt; within a fixed budget of splits.
3. **The finest partition, symbolically.** Past the budget, the nodes are
   refined to the finest partition, held symbolically: node sets are BDDs
   over the world features plus ``@ghost``, and states that share their
   bound values stay together. For each nonvolitional ``t`` with
   ``dmin(t) > 0`` the sets ``Ge_s(t) = {n : W(t, n) >= s}``, where
   ``W(t, n) = D_max(n) + max over ep(t, n) of W(t, p)``, are computed for the
   finitely many sums ``s`` of dwell values below ``dmin(t)``; ``t`` is not
   preempted at ``n`` iff ``n in Ge_dmin(t)`` (equivalent to
   ``D_max(n) >= L_min(t, n)``). When those sums are many (fine-grained
   times against long deadlines) and the nodes enabling ``t`` few, the same
   definitions are evaluated on those nodes enumerated. Reachability given
   the preemption sets and preemption sets given the arcs alternate until
   stable (both monotone: the least fixpoint of section 4). A coarse
   counterexample that is real reappears here; one that is spurious does
   not.

The fixpoint returns its iterates (BFS layers); :func:`_witness` builds the
counterexample from them, backwards, with concrete states (omega style).
"""

from __future__ import annotations

import bisect
import math
import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Iterable, Iterator, Mapping, Sequence

from ..semantics.bounds import response_bounds
from ..model import Kind, Literal, Plan, Transition
from ..semantics.plangraph import Bound, PlanArc, PlanGraph, PlanNode, dwell, latency_lower_bounds, latency_weights, node_arcs
from ..results import Reason, Trace, TraceStep, Verdict
from ..symbolic import make_space
from ..language.times import format_time, time_lt
from ..semantics.world import World

__all__ = ["verify_latency", "GHOST"]

#: The engine's own feature: the pending ghost (``none`` or a rule index).
GHOST = "@ghost"

Set = Any


def _ghost_value(rule: int | None) -> str:
    return "none" if rule is None else str(rule)


# -- the closed loop of section 3, symbolically ------------------------------

class _Loop:
    """The sets the latency semantics needs, on one state space."""

    def __init__(self, plan: Plan, backend: str) -> None:
        if plan.rules is None:
            raise ValueError("the plan has no controller: synthesize one first")
        self.plan = plan
        self.domain = domain = plan.domain
        self.rules = plan.rules
        self.response = response_bounds(plan)
        self.world = World(domain, plan.rules)
        n = len(self.rules)
        self.space = sp = make_space(domain, backend, extra=[(GHOST, ("none",) + tuple(str(i) for i in range(n)))])
        self.none = sp.assignment({GHOST: "none"})
        self.ghost_is = [sp.assignment({GHOST: str(i)}) for i in range(n)]
        holds = [self._test(rule.test) for rule in self.rules]
        self.region: list[Set] = []
        earlier = sp.empty
        for h in holds:
            self.region.append(sp.difference(h, earlier))
            earlier = sp.union(earlier, h)
        self.norule = sp.complement(earlier)
        self.ambiguous = sp.empty
        for a in range(n):
            for b in range(a + 1, n):
                if self.rules[a].action != self.rules[b].action:
                    self.ambiguous = sp.union(self.ambiguous, sp.intersect(holds[a], holds[b]))
        self.pre = {t.name: sp.conjunction(t.pre) for t in domain.transitions}
        self.init = sp.intersect(sp.conjunction(domain.initial), self.none)
        leave = sp.empty
        for i in range(n):
            leave = sp.union(leave, sp.difference(self.ghost_is[i], self.region[i]))
        #: ``(s', i)`` with ``rule(s') != i``: where a created ghost may land
        self.leave_tag = leave
        self.nonvolitional = domain.nonvolitional
        self.timed = tuple(t for t in domain.nonvolitional if t.dmin > 0)
        self.actions: dict[str, tuple[int, ...]] = {}
        for rule in self.rules:
            self.actions.setdefault(rule.action, ())
            self.actions[rule.action] += (rule.index,)
        #: nodes whose action (current, or pending ghost) is ``a``
        self.acting: dict[str, Set] = {}
        for name, indices in self.actions.items():
            current = sp.intersect(self.none, self._union(self.region[i] for i in indices))
            ghosts = self._union(self.ghost_is[i] for i in indices)
            self.acting[name] = sp.union(current, ghosts)
        #: nodes whose action can take effect (its precondition holds)
        self.acting_ok = {name: sp.intersect(self.acting[name], self.pre[name]) for name in self.actions}
        self._dwell_classes()

    def _union(self, sets: Iterable[Set]) -> Set:
        result = self.space.empty
        for s in sets:
            result = self.space.union(result, s)
        return result

    def _test(self, test: Sequence[Sequence[Literal]]) -> Set:
        return self._union(self.space.conjunction(cube) for cube in test)

    def _dwell_classes(self) -> None:
        """``D_max`` by value: ``at_least(d)`` = (no rule, or a rule with
        ``R >= d``) and no enabled reliable with ``dmax < d`` and (no ghost, or
        a ghost with ``R >= d``)."""
        sp = self.space
        reliables = self.domain.by_kind(Kind.RELIABLE)
        values = sorted(set(self.response) | {r.max_delay for r in reliables if r.max_delay is not None})

        def at_least(d: Fraction) -> Set:
            rules = sp.union(self.norule, self._union(self.region[i] for i, r in enumerate(self.response) if r >= d))
            ghosts = sp.union(self.none, self._union(self.ghost_is[i] for i, r in enumerate(self.response) if r >= d))
            result = sp.intersect(rules, ghosts)
            for r in reliables:
                if r.max_delay is not None and r.max_delay < d:
                    result = sp.difference(result, self.pre[r.name])
            return result

        #: the nodes with infinite dwell: no rule, no reliable, no ghost
        self.infinite = sp.intersect(self.norule, self.none)
        for r in reliables:
            self.infinite = sp.difference(self.infinite, self.pre[r.name])
        levels = [at_least(d) for d in values]
        #: ``(d, nodes with D_max = d)``, ascending
        self.dwell_classes: list[tuple[Fraction, Set]] = []
        for k, d in enumerate(values):
            upper = levels[k + 1] if k + 1 < len(values) else self.infinite
            part = sp.difference(levels[k], upper)
            if not sp.is_empty(part):
                self.dwell_classes.append((d, part))

    # -- arcs -----------------------------------------------------------------
    def tag(self, nodes: Set) -> Set:
        """``(s, i)`` for every ``(s, none)`` in ``nodes`` where rule ``i`` applies."""
        sp = self.space
        plain = sp.intersect(nodes, self.none)
        return self._union(
            sp.image(sp.intersect(plain, self.region[i]), {GHOST: str(i)}) for i in range(len(self.rules))
        )

    def allowed(self, t: Transition, sources: Set, unpreempted: Mapping[str, Set]) -> Set:
        """The nodes of ``sources`` with an arc of nonvolitional ``t``
        (``unpreempted[t]`` holds only nodes where ``t`` is enabled)."""
        if t.dmin > 0:
            return self.space.intersect(sources, unpreempted[t.name])
        return self.space.intersect(sources, self.pre[t.name])

    def post(self, sources: Set, unpreempted: Mapping[str, Set], tagged_unpreempted: Mapping[str, Set],
             exclude: str | None = None) -> Set:
        """Every node an arc from ``sources`` reaches (FAILURE aside), over
        arcs labelled other than ``exclude`` (a nonvolitional transition)."""
        sp = self.space
        out = []
        tagged = None
        for t in self.nonvolitional:
            if t.name == exclude:
                continue
            src = self.allowed(t, sources, unpreempted)
            if sp.is_empty(src):
                continue
            if tagged is None:
                tagged = self.tag(sources)
            tsrc = sp.intersect(tagged, tagged_unpreempted[t.name])
            for o in t.outcomes:
                if o.failure:
                    continue
                out.append(sp.image(src, o.as_dict()))
                if not sp.is_empty(tsrc):
                    out.append(sp.intersect(sp.image(tsrc, o.as_dict()), self.leave_tag))
        for name in self.actions:
            src = sp.intersect(sources, self.acting_ok[name])
            if sp.is_empty(src):
                continue
            for o in self.domain.transition(name).outcomes:
                if not o.failure:
                    out.append(sp.image(src, {**o.as_dict(), GHOST: "none"}))
        return self._union(out)

    def tagged(self, unpreempted: Mapping[str, Set]) -> dict[str, Set]:
        """``tag`` of every preemption set (events: of every node where they
        are enabled)."""
        everything = self.tag(self.space.full)
        return {t.name: (self.tag(unpreempted[t.name]) if t.dmin > 0
                         else self.space.intersect(everything, self.pre[t.name])) for t in self.nonvolitional}

    def bad(self, reached: Set, unpreempted: Mapping[str, Set]) -> Set:
        """Reached nodes with an arc to FAILURE, or an ambiguous state."""
        sp = self.space
        result = sp.intersect(reached, self.ambiguous)
        for t in self.nonvolitional:
            if t.leads_to_failure:
                result = sp.union(result, self.allowed(t, reached, unpreempted))
        for name in self.actions:
            acting = sp.intersect(reached, self.acting[name])
            result = sp.union(result, sp.difference(acting, self.pre[name]))
            if self.domain.transition(name).leads_to_failure:
                result = sp.union(result, sp.intersect(acting, self.pre[name]))
        return result


# -- the exact fixpoint -------------------------------------------------------

@dataclass
class _Fixpoint:
    """The iterates of the least fixpoint: BFS layers and preemption sets."""

    layers: list[Set]
    reached: Set
    unpreempted: dict[str, Set]
    tagged_unpreempted: dict[str, Set]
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


def _weight_sets(loop: _Loop, t: Transition, reached: Set, unpreempted: Mapping[str, Set],
                 tagged_unpreempted: Mapping[str, Set]) -> tuple[list[Fraction], dict[Fraction, Set], dict[Fraction, Set], Set]:
    """``Ge_s(t)`` for every threshold ``s``: the reached, ``t``-enabled nodes
    with ``W(t, n) >= s``, and the cached ``Post_{!=t}(Ge_s)``.

    ``n in Ge_s`` iff ``D_max(n) >= s`` or some enabling predecessor ``p`` has
    ``W(t, p) >= s - D_max(n)``; ``W(t, p)`` is a sum of dwell values, so
    ``s - D_max(n)`` rounds up to the next such sum, which is below ``s``.
    """
    sp = loop.space
    enabled = sp.intersect(reached, loop.pre[t.name])
    classes = [(d, sp.intersect(part, enabled)) for d, part in loop.dwell_classes]
    classes = [(d, part) for d, part in classes if not sp.is_empty(part)]
    infinite = sp.intersect(enabled, loop.infinite)
    sums = _sums_below([d for d, _ in classes], t.dmin)
    thresholds = (sums or []) + [t.dmin]
    ge: dict[Fraction, Set] = {}
    posts: dict[Fraction, Set] = {}

    def post_of(level: Fraction) -> Set:
        if level not in posts:
            posts[level] = sp.intersect(
                loop.post(ge[level], unpreempted, tagged_unpreempted, exclude=t.name), enabled)
        return posts[level]

    def ceil(x: Fraction) -> Fraction | None:
        k = bisect.bisect_left(thresholds, x)
        return thresholds[k] if k < len(thresholds) else None

    for s in thresholds:
        result = infinite
        for d, part in classes:
            if d >= s:
                result = sp.union(result, part)
                continue
            level = ceil(s - d)
            if level is None or level >= s:
                raise RuntimeError(f"threshold {s - d} has no smaller sum (internal error)")
            result = sp.union(result, sp.intersect(part, post_of(level)))
        ge[s] = result
    return thresholds, ge, posts, enabled


#: more threshold sets than this for one transition, and at most
#: EXPLICIT_NODES reached nodes enabling it: compute W on those nodes
#: enumerated instead (fine-grained times against long deadlines make the
#: thresholds many; the sets involved are then small)
MAX_THRESHOLDS = 256
EXPLICIT_NODES = 50_000


class _TimedBounds:
    """``W(t, .)`` and ``L_min(t, .)`` on the reached nodes enabling ``t``,
    on the arcs of the current graph (SEMANTICS.md section 4): the symbolic
    threshold sets, or the same definitions on enumerated nodes."""

    def __init__(self, loop: _Loop, t: Transition, reached: Set, unpreempted: Mapping[str, Set],
                 tagged_unpreempted: Mapping[str, Set]) -> None:
        self.loop, self.t = loop, t
        self.unpreempted_arcs, self.tagged_arcs = unpreempted, tagged_unpreempted
        sp = loop.space
        self.enabled = enabled = sp.intersect(reached, loop.pre[t.name])
        present = [d for d, part in loop.dwell_classes if not sp.is_empty(sp.intersect(part, enabled))]
        many = _sums_below(present, t.dmin, cap=MAX_THRESHOLDS) is None
        self.explicit = many and sp.count(enabled) <= EXPLICIT_NODES
        if self.explicit:
            self.thresholds = 0
            self._explicit()
        else:
            self.levels, self.ge, self.posts, _ = _weight_sets(loop, t, reached, unpreempted, tagged_unpreempted)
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
        edges = []
        for key in nodes:
            def allowed(u: Transition, key=key) -> bool:
                return u.dmin == 0 or key in allowed_at[u.name]
            for name, kind, target, _why in node_arcs(loop.world, key, allowed):
                if target is not None and target in nodes and not (name == t.name and kind == t.kind.value):
                    edges.append((key, target))
        self._dwells = {key: dwell(loop.world, loop.response, key[0], key[1])[0] for key in nodes}
        self._weights, graph = latency_weights(nodes, edges, self._dwells)
        self._lmins: dict[Any, Fraction] = {}
        for key in nodes:
            preds = [self._weights[p] for p in graph.predecessors(key)]
            if not preds:
                self._lmins[key] = t.dmin
            elif any(w is None for w in preds):
                self._lmins[key] = Fraction(0)
            else:
                self._lmins[key] = max(Fraction(0), t.dmin - max(preds))  # type: ignore[type-var]
        keep = [nodes[k] for k in nodes if not time_lt(self._dwells[k], self._lmins[k])]
        self.unpreempted = loop._union(sp.state(n) for n in keep)
        self._nodes = nodes

    # -- reading the bounds -----------------------------------------------------
    def _post(self, level: Fraction) -> Set:
        sp = self.loop.space
        if level not in self.posts:
            self.posts[level] = sp.intersect(
                self.loop.post(self.ge[level], self.unpreempted_arcs, self.tagged_arcs, exclude=self.t.name),
                self.enabled)
        return self.posts[level]

    def weight(self, node: Mapping[str, str]) -> Fraction:
        """``min(W(t, node), dmin(t))`` (``node`` enables ``t``)."""
        if self.explicit:
            w = self._weights[self._key(node)]
            return self.t.dmin if w is None else min(w, self.t.dmin)
        single = self.loop.space.state(node)
        return max((level for level in self.levels if self.loop.space.subset(single, self.ge[level])),
                   default=Fraction(0))

    def lmin(self, node: Mapping[str, str]) -> Fraction:
        """``L_min(t, node)``."""
        if self.explicit:
            return self._lmins[self._key(node)]
        single = self.loop.space.state(node)
        for level in reversed(self.levels):
            if self.loop.space.subset(single, self._post(level)):
                return max(Fraction(0), self.t.dmin - level)
        return self.t.dmin

    def lmin_classes(self) -> list[tuple[Fraction, Set]]:
        """The enabled nodes by their ``L_min`` value."""
        sp = self.loop.space
        if self.explicit:
            by_value: dict[Fraction, list[Mapping[str, str]]] = {}
            for key, node in self._nodes.items():
                by_value.setdefault(self._lmins[key], []).append(node)
            return [(value, self.loop._union(sp.state(n) for n in members))
                    for value, members in sorted(by_value.items())]
        table: list[tuple[Fraction, Set]] = []
        covered = sp.empty
        for level in reversed(self.levels):
            post = self._post(level)
            piece = sp.difference(post, covered)
            if not sp.is_empty(piece):
                table.append((max(Fraction(0), self.t.dmin - level), piece))
            covered = sp.union(covered, post)
        rest = sp.difference(self.enabled, covered)
        if not sp.is_empty(rest):
            table.append((self.t.dmin, rest))
        return table


def _fixpoint(loop: _Loop) -> _Fixpoint:
    """The least plan graph: reachability and preemption, alternated."""
    sp = loop.space
    unpreempted = {t.name: sp.empty for t in loop.timed}
    iterations = 0
    thresholds = 0
    explicit = 0
    while True:
        iterations += 1
        tagged = loop.tagged(unpreempted)
        layers = [loop.init]
        reached = loop.init
        frontier = loop.init
        while not sp.is_empty(frontier):
            frontier = sp.difference(loop.post(frontier, unpreempted, tagged), reached)
            if sp.is_empty(frontier):
                break
            layers.append(frontier)
            reached = sp.union(reached, frontier)
        fresh = {}
        for t in loop.timed:
            bounds = _TimedBounds(loop, t, reached, unpreempted, tagged)
            thresholds = max(thresholds, bounds.thresholds)
            explicit += bounds.explicit
            fresh[t.name] = bounds.unpreempted
        if all(sp.equal(fresh[name], unpreempted[name]) for name in fresh):
            return _Fixpoint(layers, reached, unpreempted, tagged, iterations, thresholds, explicit)
        unpreempted = fresh


# -- the coarse pass and its counterexample-guided refinement -----------------

#: refinement budget of the coarse pass (counts only, so that the evidence,
#: and the certificate, are the same on every run): at most MAX_SPLITS
#: splits and MAX_BLOCKS nodes, and none when the first coarse graph already
#: has more than SPLIT_FROM nodes; then the finest symbolic partition takes over
MAX_SPLITS = 8
MAX_BLOCKS = 64
SPLIT_FROM = 48

Block = tuple[int | None, int | None, Set]  # (rule, ghost, states)
Succ = tuple[str, str, str, Set | None]  # (transition, kind, why, image or None for FAILURE)


def _block_dwell(loop: _Loop, block: Block) -> tuple[Fraction | None, str]:
    """``D_max`` of a block with the seed's *necessarily enabled* reliables."""
    sp = loop.space
    r, g, part = block
    cands: list[tuple[Fraction, str]] = []
    if r is not None:
        cands.append((loop.response[r], f"R({loop.rules[r].action})"))
    for rel in loop.domain.by_kind(Kind.RELIABLE):
        if rel.max_delay is not None and sp.subset(part, loop.pre[rel.name]):
            cands.append((rel.max_delay, f"dmax({rel.name})"))
    if g is not None:
        cands.append((loop.response[g], f"R({loop.rules[g].action}) of the pending ghost"))
    if not cands:
        return None, "D_max (no rule applies)"
    best = min(v for v, _ in cands)
    return best, next(src for v, src in cands if v == best)


def _block_successors(loop: _Loop, block: Block) -> list[Succ]:
    """Every arc out of a block if nothing were preempted, with its image."""
    sp = loop.space
    r, g, part = block
    out: list[Succ] = []
    for t in loop.nonvolitional:
        src = sp.intersect(part, loop.pre[t.name])
        if sp.is_empty(src):
            continue
        for o in t.outcomes:
            if o.failure:
                out.append((t.name, t.kind.value, "failure-outcome", None))
                continue
            out.append((t.name, t.kind.value, "", sp.image(src, o.as_dict())))
            if g is None and r is not None:
                created = sp.intersect(sp.image(sp.image(src, {GHOST: str(r)}), o.as_dict()), loop.leave_tag)
                if not sp.is_empty(created):
                    out.append((t.name, t.kind.value, "ghost-created", created))
    acting = g if g is not None else r
    if acting is not None:
        name = loop.rules[acting].action
        kind = "action" if g is None else "ghost"
        if not sp.subset(part, loop.pre[name]):
            out.append((name, kind, "inappropriate", None))
        src = sp.intersect(part, loop.pre[name])
        if not sp.is_empty(src):
            for o in loop.domain.transition(name).outcomes:
                if o.failure:
                    out.append((name, kind, "failure-outcome", None))
                else:
                    out.append((name, kind, "", sp.image(src, {**o.as_dict(), GHOST: "none"})))
    return out


@dataclass
class _BlockGraph:
    nodes: set[int]
    arcs: set[tuple[int, str, str, int | None, str]]
    lmins: dict[str, dict[int, Fraction]]
    initial: set[int]
    ambiguous: set[int]

    @property
    def failing(self) -> bool:
        return bool(self.ambiguous) or any(a[3] is None for a in self.arcs)


def _block_lfp(loop: _Loop, blocks: list[Block], succs: list[list[Succ]],
               dwells: list[Fraction | None]) -> _BlockGraph:
    """The least plan graph over the blocks (SEMANTICS.md section 4)."""
    sp = loop.space
    groups: dict[tuple[int | None, int | None], list[int]] = {}
    for k, (r, g, _) in enumerate(blocks):
        groups.setdefault((r, g), []).append(k)
    regions = {r: (loop.norule if r is None else loop.region[r]) for r, _ in groups}
    ghosts = sorted({g for _, g in groups}, key=lambda g: -1 if g is None else g)

    def meets(target: Set) -> list[int]:
        """The blocks ``target`` meets, looked up by ghost, then rule."""
        found = []
        for g in ghosts:
            piece = sp.intersect(target, loop.none if g is None else loop.ghost_is[g])
            if sp.is_empty(piece):
                continue
            for (r, g2), members in groups.items():
                if g2 != g or sp.is_empty(sp.intersect(piece, regions[r])):
                    continue
                if len(members) == 1:
                    found.append(members[0])
                else:
                    found.extend(k for k in members if not sp.is_empty(sp.intersect(blocks[k][2], piece)))
        return sorted(found)

    candidates: list[list[tuple[str, str, int | None, str]]] = []
    for k in range(len(blocks)):
        arcs: set[tuple[str, str, int | None, str]] = set()
        for name, kind, why, image in succs[k]:
            if image is None:
                arcs.add((name, kind, None, why))
            else:
                arcs.update((name, kind, j, why) for j in meets(image))
        candidates.append(sorted(arcs, key=lambda a: (a[0], a[1], -1 if a[2] is None else a[2], a[3])))
    timed = {t.name: t for t in loop.timed}
    possibly = {(t.name, k): not sp.is_empty(sp.intersect(blocks[k][2], loop.pre[t.name]))
                for t in loop.timed for k in range(len(blocks))}
    initial = set(meets(loop.init))
    nodes = set(initial)
    arcs_in: set[tuple[int, str, str, int | None, str]] = set()
    while True:
        lmins: dict[str, dict[int, Fraction]] = {}
        for t in loop.timed:
            enabled = {k for k in nodes if possibly[(t.name, k)]}
            edges = [(a, d) for a, name, kind, d, _ in arcs_in
                     if d is not None and not (name == t.name and kind == t.kind.value)]
            lmins[t.name] = latency_lower_bounds(enabled, edges, {k: dwells[k] for k in enabled}, t.dmin)
        new = set()
        for k in nodes:
            for name, kind, d, why in candidates[k]:
                t = timed.get(name)
                if t is not None and kind == t.kind.value and time_lt(dwells[k], lmins[name][k]):
                    continue
                new.add((k, name, kind, d, why))
        if new <= arcs_in:
            break
        arcs_in |= new
        nodes |= {a[3] for a in new if a[3] is not None}
    ambiguous = {k for k in nodes if not sp.is_empty(sp.intersect(blocks[k][2], loop.ambiguous))}
    return _BlockGraph(nodes, arcs_in, lmins, initial, ambiguous)


def _split(loop: _Loop, blocks: list[Block], graph: _BlockGraph) -> tuple[int, list[Block]] | None:
    """Where the coarse counterexample points: the last node on a shortest
    path to FAILURE (or to an ambiguous node) that is not yet a single state,
    split by one feature's values, preferring the features the failing
    transition, the action or a reliable dwell read."""
    sp = loop.space
    bad = graph.ambiguous | {a[0] for a in graph.arcs if a[3] is None}
    parent: dict[int, int | None] = {k: None for k in sorted(graph.initial)}
    frontier = sorted(graph.initial)
    found = next((k for k in frontier if k in bad), None)
    while found is None and frontier:
        following = []
        for k in frontier:
            for a in sorted(graph.arcs, key=repr):
                if a[0] == k and a[3] is not None and a[3] not in parent:
                    parent[a[3]] = k
                    following.append(a[3])
        frontier = following
        found = next((k for k in frontier if k in bad), None)
    if found is None:
        return None
    path = [found]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])  # type: ignore[arg-type]
    features = [f.name for f in loop.domain.features]
    reading: list[str] = []
    for a in graph.arcs:
        if a[0] == found and a[3] is None:
            reading += [lit.feature for lit in loop.domain.transition(a[1]).pre]
    for rel in loop.domain.by_kind(Kind.RELIABLE):
        reading += [lit.feature for lit in rel.pre]
    order = list(dict.fromkeys(reading + features))
    for k in path:
        r, g, part = blocks[k]
        for feature in order if k == found else features:
            pieces = sp.split(part, feature)
            if len(pieces) > 1:
                return k, [(r, g, pieces[v]) for v in sorted(pieces)]
    return None


def _coarse(loop: _Loop) -> tuple[bool, PlanGraph | None, dict[str, int]]:
    """The plan graph with one node per rule region and pending ghost, split
    where its counterexamples point, within the refinement budget."""
    sp = loop.space
    n = len(loop.rules)
    # Blocks cover the untimed reachable set (every arc present): it holds
    # every node of the finest graph and is closed under every arc, so the
    # coarse graph's nodes cover every image.
    everything = {t.name: loop.pre[t.name] for t in loop.timed}
    tagged_all = loop.tagged(everything)
    untimed = frontier = loop.init
    while not sp.is_empty(frontier):
        frontier = sp.difference(loop.post(frontier, everything, tagged_all), untimed)
        untimed = sp.union(untimed, frontier)
    blocks: list[Block] = []
    regions = [(i, loop.region[i]) for i in range(n)] + [(None, loop.norule)]
    for r, region in regions:
        for g in [None] + list(range(n)):
            part = sp.intersect(sp.intersect(region, untimed), loop.none if g is None else loop.ghost_is[g])
            if not sp.is_empty(part):
                blocks.append((r, g, part))
    succs = [_block_successors(loop, b) for b in blocks]
    dwell_info = [_block_dwell(loop, b) for b in blocks]
    stats = {"coarse_nodes": len(blocks), "coarse_splits": 0}
    splits = 0
    while True:
        graph = _block_lfp(loop, blocks, succs, [d for d, _ in dwell_info])
        stats.update(coarse_nodes=len(graph.nodes), coarse_arcs=len(graph.arcs), coarse_splits=splits)
        if not graph.failing:
            break
        if splits >= MAX_SPLITS or len(blocks) >= MAX_BLOCKS or (splits == 0 and len(blocks) > SPLIT_FROM):
            return False, None, stats
        where = _split(loop, blocks, graph)
        if where is None:
            return False, None, stats
        k, pieces = where
        blocks[k:k + 1] = pieces
        succs[k:k + 1] = [_block_successors(loop, b) for b in pieces]
        dwell_info[k:k + 1] = [_block_dwell(loop, b) for b in pieces]
        splits += 1
    order = sorted(graph.nodes)
    ids = {k: j for j, k in enumerate(order)}
    features = tuple((f.name, tuple(f.values)) for f in loop.domain.features)
    plan_nodes = tuple(
        PlanNode(id=ids[k], cubes=_cubes(loop, blocks[k][2]), ghost=blocks[k][1], rule=blocks[k][0],
                 dmax=dwell_info[k][0], dmax_source=dwell_info[k][1], initial=k in graph.initial)
        for k in order
    )
    plan_arcs = tuple(sorted(
        (PlanArc(ids[a], ids[d], name, kind, why) for a, name, kind, d, why in graph.arcs if d is not None),
        key=lambda a: (a.source, a.target, a.transition, a.kind, a.why)))
    bounds = tuple(sorted(
        (Bound(name, ids[k], value, dwell_info[k][0], time_lt(dwell_info[k][0], value))
         for name, table in graph.lmins.items() for k, value in table.items()),
        key=lambda b: (b.node, b.transition)))
    result = PlanGraph(features=features, response=loop.response, nodes=plan_nodes, arcs=plan_arcs,
                       bounds=bounds, finest=False, stats=dict(stats),
                       rule_actions=tuple(rule.action for rule in loop.rules))
    return True, result, stats


def _cubes(loop: _Loop, nodes: Set) -> tuple[tuple[tuple[str, tuple[str, ...]], ...], ...]:
    """The world part of a node set as sorted, disjoint feature cubes."""
    sp = loop.space
    world = sp.image(nodes, {GHOST: "none"})
    order = {f.name: f.values for f in loop.domain.features}
    result = []
    for cube in sp.cubes(world):
        result.append(tuple(
            (name, tuple(v for v in order[name] if v in cube[name]))
            for name in order if name in cube and set(cube[name]) != set(order[name])))
    return tuple(sorted(result))


# -- the finest graph as evidence -----------------------------------------------

def _evidence(loop: _Loop, fix: _Fixpoint) -> PlanGraph:
    """The finest plan graph with nodes grouped by everything its local
    conditions read: rule, ghost, enabled timed and reliable transitions,
    ``D_max`` and ``L_min`` of every enabled timed transition."""
    sp = loop.space
    blocks: list[tuple[tuple, Set]] = []
    for r in list(range(len(loop.rules))) + [None]:
        region = loop.norule if r is None else loop.region[r]
        for g in [None] + list(range(len(loop.rules))):
            part = sp.intersect(sp.intersect(fix.reached, region), loop.none if g is None else loop.ghost_is[g])
            if not sp.is_empty(part):
                blocks.append(((("rule", r), ("ghost", g)), part))

    def split(pieces: list[tuple[Fraction | str, Set]]) -> None:
        nonlocal blocks
        out = []
        for key, part in blocks:
            for label, piece in pieces:
                inter = sp.intersect(part, piece)
                if not sp.is_empty(inter):
                    out.append((key + ((label,),), inter))
        blocks = out

    split([(d, part) for d, part in loop.dwell_classes] + [("inf", loop.infinite)])
    for rel in loop.domain.by_kind(Kind.RELIABLE):
        split([("on", loop.pre[rel.name]), ("off", sp.complement(loop.pre[rel.name]))])
    lmin_classes: dict[str, list[tuple[Fraction, Set]]] = {}
    for t in loop.timed:
        bounds = _TimedBounds(loop, t, fix.reached, fix.unpreempted, fix.tagged_unpreempted)
        table = bounds.lmin_classes()
        enabled = bounds.enabled
        lmin_classes[t.name] = table
        split([(value, piece) for value, piece in table] + [("off", sp.complement(enabled))])
    blocks.sort(key=lambda item: repr(item[0]))
    # node facts
    nodes = []
    for k, (key, part) in enumerate(blocks):
        sample = sp.pick(part)
        if sample is None:
            raise RuntimeError("an empty evidence node (internal error)")
        ghost = None if sample[GHOST] == "none" else int(sample[GHOST])
        state = loop.world.encode({f.name: sample[f.name] for f in loop.domain.features})
        d, source = dwell(loop.world, loop.response, state, ghost)
        initial = not sp.is_empty(sp.intersect(part, loop.init))
        nodes.append(PlanNode(id=k, cubes=_cubes(loop, part), ghost=ghost, rule=loop.world.rule_of(state),
                              dmax=d, dmax_source=source, initial=initial))
    arcs: set[tuple[int, int, str, str, str]] = set()

    def targets(image: Set) -> list[int]:
        return [j for j, (_, part) in enumerate(blocks) if not sp.is_empty(sp.intersect(part, image))]

    bounds = []
    for k, (key, part) in enumerate(blocks):
        for t in loop.nonvolitional:
            src = loop.allowed(t, part, fix.unpreempted)
            if sp.is_empty(src):
                continue
            tsrc = sp.intersect(sp.intersect(loop.tag(src), loop.pre[t.name]), fix.tagged_unpreempted[t.name])
            for o in t.outcomes:
                if o.failure:
                    continue
                arcs.update((k, j, t.name, t.kind.value, "") for j in targets(sp.image(src, o.as_dict())))
                created = sp.intersect(sp.image(tsrc, o.as_dict()), loop.leave_tag)
                arcs.update((k, j, t.name, t.kind.value, "ghost-created") for j in targets(created))
        for name in loop.actions:
            src = sp.intersect(sp.intersect(part, loop.acting[name]), loop.pre[name])
            if sp.is_empty(src):
                continue
            kind = "action" if nodes[k].ghost is None else "ghost"
            for o in loop.domain.transition(name).outcomes:
                if not o.failure:
                    arcs.update((k, j, name, kind, "") for j in targets(sp.image(src, {**o.as_dict(), GHOST: "none"})))
        for t in loop.timed:
            for value, piece in lmin_classes[t.name]:
                if not sp.is_empty(sp.intersect(part, piece)):
                    bounds.append(Bound(t.name, k, value, nodes[k].dmax, time_lt(nodes[k].dmax, value)))
                    break
    plan_arcs = tuple(sorted((PlanArc(s, d, name, kind, why) for s, d, name, kind, why in arcs),
                             key=lambda a: (a.source, a.target, a.transition, a.kind, a.why)))
    return PlanGraph(
        features=tuple((f.name, tuple(f.values)) for f in loop.domain.features),
        response=loop.response, nodes=tuple(nodes), arcs=plan_arcs,
        bounds=tuple(sorted(bounds, key=lambda b: (b.node, b.transition))), finest=True,
        rule_actions=tuple(rule.action for rule in loop.rules),
    )


# -- the counterexample ---------------------------------------------------------

def _false_literal(pre: Sequence[Literal], values: Mapping[str, str]) -> Literal | None:
    for lit in pre:
        if not lit.holds(values[lit.feature]):
            return lit
    return None


def _witness(loop: _Loop, fix: _Fixpoint) -> Trace:
    """A shortest counterexample, from the BFS layers backwards."""
    sp = loop.space
    bad = loop.bad(fix.reached, fix.unpreempted)
    depth = next(k for k, layer in enumerate(fix.layers) if not sp.is_empty(sp.intersect(layer, bad)))
    target = sp.pick(sp.intersect(fix.layers[depth], bad))
    if target is None:
        raise RuntimeError("no witness node (internal error)")
    chain: list[tuple[dict[str, str], tuple[str, str, str] | None]] = [(target, None)]
    current = target
    for j in range(depth - 1, -1, -1):
        step = _predecessor(loop, fix, current, fix.layers[j])
        if step is None:
            raise RuntimeError("no predecessor in the previous layer (internal error)")
        previous, label = step
        chain[-1] = (chain[-1][0], label)
        chain.append((previous, None))
        current = previous
    chain.reverse()
    # chain[k] = (node, label of the arc from chain[k - 1] into it)
    features = [f.name for f in loop.domain.features]

    def world_of(node: Mapping[str, str]) -> tuple[tuple[str, str], ...]:
        return tuple((f, node[f]) for f in features)

    def ghost_of(node: Mapping[str, str]) -> int | None:
        return None if node[GHOST] == "none" else int(node[GHOST])

    steps: list[TraceStep] = []
    for k in range(len(chain) - 1):
        before = chain[k][0]
        after, label = chain[k + 1]
        if label is None:
            raise RuntimeError("a trace step without a label (internal error)")
        name, kind, why = label
        steps.append(_step(loop, before, after, name, kind, why))
    last = chain[-1][0]
    reason, final = _reason(loop, fix, last)
    if final is not None:
        steps.append(final)
    first = chain[0][0]
    state0 = loop.world.encode(dict(world_of(first)))
    return Trace(engine="latency", initial=world_of(first), steps=tuple(steps), reason=reason,
                 initial_rule=loop.world.rule_of(state0))


def _timing(loop: _Loop, name: str, kind: str, rule: int | None) -> tuple[Fraction | None, Fraction | None]:
    if kind in ("action", "ghost"):
        return Fraction(0), (loop.response[rule] if rule is not None else None)
    t = loop.domain.transition(name)
    return t.dmin, t.dmax


def _step(loop: _Loop, before: Mapping[str, str], after: Mapping[str, str] | None, name: str, kind: str,
          why: str) -> TraceStep:
    features = [f.name for f in loop.domain.features]
    g_before = None if before[GHOST] == "none" else int(before[GHOST])
    s_before = loop.world.encode({f: before[f] for f in features})
    acting = g_before if kind == "ghost" else loop.world.rule_of(s_before)
    dmin, dmax = _timing(loop, name, kind, acting)
    if after is None:
        return TraceStep(transition=name, kind=kind, dmin=dmin, dmax=dmax, state=None, rule=None,
                         ghost=None, note=why)
    changed = tuple((f, before[f], after[f]) for f in features if before[f] != after[f])
    g_after = None if after[GHOST] == "none" else int(after[GHOST])
    s_after = loop.world.encode({f: after[f] for f in features})
    note = why
    if why == "ghost-created":
        note = f"{loop.rules[g_after].action} of rule {g_after} may already be executing: it is left pending (ghost)"
    return TraceStep(
        transition=name, kind=kind, dmin=dmin, dmax=dmax, state=tuple((f, after[f]) for f in features),
        changed=changed, ghost=None if g_after is None else loop.rules[g_after].action,
        rule=loop.world.rule_of(s_after), note=note,
    )


def _predecessor_sets(loop: _Loop, fix: _Fixpoint, node: Mapping[str, str], sources: Set,
                      exclude: str | None = None) -> Iterator[tuple[Set, tuple[str, str, str]]]:
    """The nodes of ``sources`` with an arc to ``node``, per arc label
    (transition, kind, why), over labels other than ``exclude``."""
    sp = loop.space
    here = sp.state(node)
    ghost = node[GHOST]
    for t in loop.nonvolitional:
        if t.name == exclude:
            continue
        src_ok = loop.allowed(t, sources, fix.unpreempted)
        if sp.is_empty(src_ok):
            continue
        for o in t.outcomes:
            if o.failure:
                continue
            kept = sp.intersect(sp.preimage(here, o.as_dict()), src_ok)
            kept = sp.intersect(kept, loop.none if ghost == "none" else loop.ghost_is[int(ghost)])
            if not sp.is_empty(kept):
                yield kept, (t.name, t.kind.value, "")
            if ghost != "none" and sp.subset(here, loop.leave_tag):
                i = int(ghost)
                created = sp.preimage(here, {**o.as_dict(), GHOST: ghost})
                created = sp.intersect(sp.intersect(created, sp.intersect(loop.none, loop.region[i])), src_ok)
                if not sp.is_empty(created):
                    yield created, (t.name, t.kind.value, "ghost-created")
    if ghost == "none":
        for name in loop.actions:
            for o in loop.domain.transition(name).outcomes:
                if o.failure:
                    continue
                src = sp.preimage(here, {**o.as_dict(), GHOST: "none"})
                src = sp.intersect(sp.intersect(src, sources), loop.acting_ok[name])
                current = sp.intersect(src, loop.none)
                if not sp.is_empty(current):
                    yield current, (name, "action", "")
                ghosts = sp.difference(src, loop.none)
                if not sp.is_empty(ghosts):
                    yield ghosts, (name, "ghost", "")


def _predecessor(loop: _Loop, fix: _Fixpoint, node: Mapping[str, str], layer: Set
                 ) -> tuple[dict[str, str], tuple[str, str, str]] | None:
    """A node of ``layer`` with an arc to ``node``, and that arc's label."""
    for found, label in _predecessor_sets(loop, fix, node, layer):
        picked = loop.space.pick(found)
        if picked is not None:
            return picked, label
    return None


def _lmin_at(loop: _Loop, fix: _Fixpoint, t: Transition, node: Mapping[str, str]) -> tuple[Fraction, str]:
    """``L_min(t, node)`` of the finest graph, from the weight sets, and the
    chain of enabling predecessors it comes from (the seed's DFS path)."""
    sp = loop.space
    bounds = _TimedBounds(loop, t, fix.reached, fix.unpreempted, fix.tagged_unpreempted)
    enabled = bounds.enabled
    weight = bounds.weight

    chain: list[tuple[dict[str, str], Fraction | None, str]] = []
    current = dict(node)
    seen = {tuple(sorted(current.items()))}
    cycle = False
    total = Fraction(0)
    while len(chain) < 6 and total < t.dmin and not cycle:
        best: tuple[Fraction, dict[str, str], str] | None = None
        for found, label in _predecessor_sets(loop, fix, current, enabled, exclude=t.name):
            for candidate in sp.iter_states(found):
                w = weight(candidate)
                if best is None or w > best[0]:
                    best = (w, dict(candidate), label[0])
        if best is None:
            break
        previous = best[1]
        key = tuple(sorted(previous.items()))
        cycle = key in seen
        seen.add(key)
        state = loop.world.encode({f.name: previous[f.name] for f in loop.domain.features})
        ghost = None if previous[GHOST] == "none" else int(previous[GHOST])
        d, _source = dwell(loop.world, loop.response, state, ghost)
        chain.append((previous, d, best[2]))
        if d is None:
            break
        total += d
        current = previous
    lmin = bounds.lmin(node)
    if not chain:
        return lmin, f"no enabling predecessor: L_min({t.name}) = dmin = {format_time(t.dmin)}"
    features = [f.name for f in loop.domain.features]
    parts = []
    for previous, d, label in chain:
        where = ", ".join(f"{f}={previous[f]}" for f in features)
        if previous[GHOST] != "none":
            where += f", ghost {loop.rules[int(previous[GHOST])].action}"
        parts.append(f"{where} (D_max {format_time(d)}, then {label})")
    text = (f"L_min({t.name}) = {format_time(lmin)}: {format_time(t.dmin)} less the dwell of its enabling "
            f"predecessors, latest first: " + "; ".join(parts))
    if cycle:
        text += " (a cycle of enabling predecessors: the path cost reaches dmin, L_min is 0)"
    return lmin, text


def _reason(loop: _Loop, fix: _Fixpoint, node: Mapping[str, str]) -> tuple[Reason, TraceStep | None]:
    """Why the last node of the trace is a violation (and the step to FAILURE)."""
    sp = loop.space
    features = [f.name for f in loop.domain.features]
    values = {f: node[f] for f in features}
    state = loop.world.encode(values)
    ghost = None if node[GHOST] == "none" else int(node[GHOST])
    pair = loop.world.ambiguity(state)
    if pair is not None:
        a, b = pair
        message = (f"rules {a} ({loop.rules[a].action}) and {b} ({loop.rules[b].action}) both hold in "
                   f"{loop.world.describe(state)}")
        return Reason("ambiguous", message, rules=(a, b)), None
    here = sp.state(node)
    for t in loop.nonvolitional:
        if not t.leads_to_failure or not sp.subset(here, loop.allowed(t, fix.reached, fix.unpreempted)):
            continue
        d, source = dwell(loop.world, loop.response, state, ghost)
        lmin, story = _lmin_at(loop, fix, t, node) if t.dmin > 0 else (Fraction(0), ("an event: L_min = 0" if t.kind is Kind.EVENT else "MIN-DELAY 0: L_min = 0"))
        if d is None:
            left_text = "D_max = inf (no rule applies)"
            label = "D_max"
        else:
            left_text = f"{source} = {format_time(d)}"
            label = source
        message = f"{left_text} is not < L_min({t.name}) = {format_time(lmin)}"
        return (Reason("missed-preemption", message, transition=t.name, left=d, right=lmin,
                       left_label=label, right_label=f"L_min({t.name})"),
                _step(loop, node, None, t.name, t.kind.value, story))
    acting = ghost if ghost is not None else loop.world.rule_of(state)
    if acting is not None:
        action = loop.domain.transition(loop.rules[acting].action)
        kind = "action" if ghost is None else "ghost"
        literal = _false_literal(action.pre, values)
        if literal is not None:
            who = f"the pending ghost of {action.name} (rule {acting})" if ghost is not None else \
                f"{action.name} (rule {acting})"
            message = (f"{who} takes effect where its precondition {literal} is false "
                       f"({literal.feature}={values[literal.feature]})")
            return (Reason("inappropriate-action", message, transition=action.name, rules=(acting,),
                           precondition=str(literal)),
                    _step(loop, node, None, action.name, kind, "inappropriate"))
        if action.leads_to_failure:
            message = f"{action.name} (rule {acting}) has the outcome failure"
            return (Reason("failure-outcome", message, transition=action.name, rules=(acting,)),
                    _step(loop, node, None, action.name, kind, "failure-outcome"))
    raise RuntimeError("the witness node is not a violation (internal error)")


# -- the entry point ---------------------------------------------------------------

def _arc_count(loop: _Loop, fix: _Fixpoint) -> int:
    """Arcs of the finest graph: one per source node, label and outcome."""
    sp = loop.space
    total = 0
    for t in loop.nonvolitional:
        src = loop.allowed(t, fix.reached, fix.unpreempted)
        if sp.is_empty(src):
            continue
        tsrc = sp.intersect(sp.intersect(loop.tag(src), loop.pre[t.name]), fix.tagged_unpreempted[t.name])
        for o in t.outcomes:
            total += sp.count(src)
            if not o.failure and not sp.is_empty(tsrc):
                total += sp.count(sp.intersect(sp.image(tsrc, o.as_dict()), loop.leave_tag))
    for name in loop.actions:
        acting = sp.intersect(fix.reached, loop.acting[name])
        ok = sp.intersect(acting, loop.pre[name])
        total += sp.count(sp.difference(acting, loop.pre[name]))
        total += sp.count(ok) * len(loop.domain.transition(name).outcomes)
    return total


def verify_latency(plan: Plan, *, backend: str = "auto", evidence: bool = False, coarse: bool = True) -> Verdict:
    """Verify ``plan`` under the latency-bound semantics (SEMANTICS.md s. 4).

    Returns a :class:`~circa_verify.results.Verdict` with ``engine="latency"``:
    verified, or a counterexample :class:`~circa_verify.results.Trace` whose
    last step is the violation. ``evidence=True`` attaches the
    :class:`~circa_verify.semantics.plangraph.PlanGraph` a certificate is written from
    (coarse nodes when the coarse pass proved it, else the finest graph with
    nodes grouped by their bound values). ``coarse=False`` skips the coarse
    pass (the verdict is the same; for tests and measurements).

    ``stats``: ``nodes`` and ``arcs`` of the final graph (the coarse graph
    when it proved the plan; else the finest graph: reachable
    ``(state, ghost)`` pairs and arcs counted per source and outcome),
    ``reachable_states`` (world states of the finest graph; None when the
    coarse pass decided), ``coarse_nodes``/``coarse_arcs``/``coarse_splits``
    (the last coarse graph), ``refinements`` (coarse splits, plus one for
    the step to the finest partition), ``iterations`` (alternations of
    reachability and preemption), ``thresholds`` (most ``W`` threshold sets
    for one transition), ``layers``, ``bdd_nodes``, ``seconds``, ``backend``.
    """
    started = time.perf_counter()
    loop = _Loop(plan, backend)
    stats: dict[str, Any] = {"backend": loop.space.backend}
    if coarse:
        ok, graph, coarse_stats = _coarse(loop)
        stats.update(coarse_stats)
        if ok:
            if graph is None:
                raise RuntimeError("a verified coarse pass without its graph (internal error)")
            stats.update(nodes=len(graph.nodes), arcs=len(graph.arcs), refinements=stats["coarse_splits"],
                         reachable_states=None, iterations=None, seconds=time.perf_counter() - started)
            return Verdict("latency", True, None, stats, graph if evidence else None)
    fix = _fixpoint(loop)
    sp = loop.space
    stats.update(
        refinements=stats.get("coarse_splits", 0) + (1 if coarse else 0),
        nodes=sp.count(fix.reached),
        reachable_states=sp.count(sp.image(fix.reached, {GHOST: "none"})),
        iterations=fix.iterations,
        thresholds=fix.thresholds,
        explicit_bounds=fix.explicit,
        layers=len(fix.layers),
        bdd_nodes=sp.node_count([fix.reached] + list(fix.unpreempted.values())),
    )
    bad = loop.bad(fix.reached, fix.unpreempted)
    if sp.is_empty(bad):
        stats["arcs"] = _arc_count(loop, fix)
        graph = _evidence(loop, fix) if evidence else None
        stats["seconds"] = time.perf_counter() - started
        return Verdict("latency", True, None, stats, graph)
    trace = _witness(loop, fix)
    stats["arcs"] = _arc_count(loop, fix)
    stats["seconds"] = time.perf_counter() - started
    return Verdict("latency", False, trace, stats, None)
