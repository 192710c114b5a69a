"""The incremental abstract plan graph DAP and the classic planner search on.

SEMANTICS.md section 4 read on abstract nodes (seed, "Dynamic Abstraction
Planning", Fig. 4 and 5), built *incrementally* with a trail for undo (arcs
only grow, ``L_min`` only shrinks, so a violation found on a partial
assignment stays one under every extension and the search may prune there):

- a graph node is ``(node, pending ghost)``; its ``D_max``, the weights
  ``W`` and ``L_min`` of the nonvolitional transitions possibly enabled on
  it, and the preemption test are the semantic core's
  (:mod:`circa_verify.semantics.definitions`: ``node_dwell`` over the cube
  algebra's :class:`~circa_verify.semantics.regions.CubeRegions`,
  ``node_weight``, ``lmin_from_weights``, ``is_preempted``), read on the
  node's cube with its assigned action and pending ghost
  (:meth:`AbstractPlanGraph.dmax`, :meth:`AbstractPlanGraph.lmin`);
- this class keeps them up to date *incrementally*: the largest ``W(t, p)``
  over the enabling predecessors found so far, capped at ``dmin(t)``, is
  relaxed as arcs appear (:meth:`AbstractPlanGraph._relax`; a self-loop
  inside a coarse node makes it its own enabling predecessor: ``L_min``
  drops to 0, and DAP must split);
- ``t`` is preempted at ``X`` iff ``D_max(X) < L_min(t, X)`` (strict);
  otherwise its arcs go to every node meeting its image (FAILURE for a
  failure outcome, an inappropriate action or ghost: a :class:`Conflict`);
  ghosts follow section 4, rule identity being the action (one TAP per
  action).

The response bounds ``R`` it reads are given (computed by
:mod:`circa_verify.semantics.bounds`, see :mod:`circa_verify.synthesis.loops`).
"""

from __future__ import annotations

import heapq
from fractions import Fraction
from typing import Callable, Iterator, Sequence

from ..semantics.budget import checkpoint
from ..semantics.cubes import NOOP, CompiledDomain, states_of
from ..semantics.definitions import (Arc, DwellTerm, OneNode, action_dwell_terms, arcs_of, is_preempted,
                                     lmin_from_weights, node_dwell, node_weight)
from ..semantics.regions import CubeRegions

__all__ = ["AbstractPlanGraph", "Conflict", "NV_ARC", "ACT_ARC", "GHOST_ARC"]

NV_ARC, ACT_ARC, GHOST_ARC = 0, 1, 2  # arc label kinds: nonvolitional, action, late action (ghost)


class Conflict(Exception):
    """A violation on the current (partial) plan graph."""

    def __init__(self, kind: str, node: tuple[int, int], transition: int | None,
                 dmax: Fraction | None = None, lmin: Fraction | None = None) -> None:
        super().__init__(kind)
        self.kind = kind          # missed-preemption | event | inappropriate | failure-outcome
        self.node = node
        self.transition = transition
        self.dmax = dmax
        self.lmin = lmin
        self.detail = ""


class AbstractPlanGraph:
    """SEMANTICS.md section 4 on a partition into cubes, with a trail for undo.

    ``concrete`` True: every leaf is one state, created on demand (the
    classic planner); otherwise leaves are the split tree's leaves (DAP).
    """

    def __init__(self, c: CompiledDomain, response: Sequence[Fraction | None], concrete: bool) -> None:
        self.c = c
        self.R = response            # by transition index (actions only)
        #: section 4's definitions read this graph's cubes through the core
        self.regions = CubeRegions(c.domain, compiled=c)
        self.dwell_terms = action_dwell_terms(c.domain, response)
        #: a rule is named by its action's transition index (one TAP per action)
        self._action_of = c.trans.__getitem__
        self._dwell_candidates: dict[tuple[int | None, int | None], tuple[DwellTerm, ...]] = {}
        self.concrete = concrete
        self.cubes: list[tuple[int, ...]] = []
        self.children: dict[int, tuple[int, dict[int, int]]] = {}
        self.state_ids: dict[tuple[int, ...], int] = {}
        self.assign: dict[int, int] = {}
        self.reached: set[tuple[int, int]] = set()
        self.of_leaf: dict[int, set[tuple[int, int]]] = {}
        self.out: dict[tuple[int, int], list[tuple[int, int, tuple[int, int]]]] = {}
        self.inn: dict[tuple[int, int], list[tuple[tuple[int, int], int, int, tuple[int, ...]]]] = {}
        self.W: dict[tuple[int, tuple[int, int]], Fraction] = {}
        self.fired: set[tuple[tuple[int, int], int]] = set()
        self.active: set[tuple[int, int]] = set()
        # provenance, for conflict-directed backjumping
        self.parent: dict[tuple[int, int], tuple[tuple[int, int], int, int] | None] = {}
        self.wsrc: dict[tuple[int, tuple[int, int]], tuple[int, int]] = {}
        #: the label ``(kind, t)`` of the arc ``wsrc -> node`` that set ``W``: a
        #: timed nonvolitional arc exists only while ``t`` is not preempted
        #: at its source, so the explanation must follow ``W(t, source)`` too
        self.wlabel: dict[tuple[int, tuple[int, int]], tuple[int, int]] = {}
        self.leaf_parent: dict[int, int] = {}
        self.created_by: dict[int, int] = {}
        self.decided_by: dict[int, int] = {}
        self.depth = -1
        self.initial_nodes: set[tuple[int, int]] = set()
        self.trail: list[Callable[[], None]] = []
        self.heap: list[int] = []
        self.work: list[tuple] = []
        self.splits = 0
        #: plan-graph nodes created, counting re-creations after backtracking
        self.created = 0

    # -- trail ----------------------------------------------------------------
    def mark(self) -> int:
        return len(self.trail)

    def undo(self, mark: int) -> None:
        trail = self.trail
        while len(trail) > mark:
            trail.pop()()
        self.work.clear()

    # -- leaves -----------------------------------------------------------------
    def new_leaf(self, cube: tuple[int, ...]) -> int:
        self.cubes.append(cube)
        return len(self.cubes) - 1

    def leaves_meeting(self, cube: tuple[int, ...]) -> list[int]:
        if self.concrete:
            key = tuple(cube)
            leaf = self.state_ids.get(key)
            if leaf is None:
                leaf = self.state_ids[key] = self.new_leaf(key)
            return [leaf]
        result = []
        stack = [0]
        while stack:
            n = stack.pop()
            split = self.children.get(n)
            if split is None:
                result.append(n)
                continue
            k, kids = split
            mask = cube[k]
            for bit, child in kids.items():
                if mask & bit:
                    stack.append(child)
        result.sort()
        return result

    def is_leaf(self, n: int) -> bool:
        return n not in self.children

    def start(self) -> None:
        """Reach the initial nodes."""
        c = self.c
        if self.concrete:
            for count, state in enumerate(states_of(c.initial), 1):
                checkpoint(count, "initial states enumerated (classic planner)")
                leaf = self.leaves_meeting(tuple(1 << j for j in state))[0]
                self.initial_nodes.add((leaf, NOOP))
        else:
            root = self.new_leaf(c.full)
            if c.meets(c.full, c.initial):
                self.initial_nodes.add((root, NOOP))
        for node in sorted(self.initial_nodes):
            self._reach(node)
        self._run()

    # -- frontier ---------------------------------------------------------------
    def _is_frontier(self, leaf: int) -> bool:
        return leaf not in self.assign and leaf not in self.children and bool(self.of_leaf.get(leaf))

    def frontier(self) -> int | None:
        heap = self.heap
        while heap:
            leaf = heap[0]
            if self._is_frontier(leaf):
                return leaf
            heapq.heappop(heap)
        return None

    # -- the graph --------------------------------------------------------------
    def dmax(self, node: tuple[int, int]) -> Fraction | None:
        """``D_max`` of an abstract node: :func:`~circa_verify.semantics.definitions.node_dwell`
        on its cube, with the action assigned to its leaf and its pending ghost."""
        leaf, ghost = node
        act = self.assign.get(leaf, NOOP)
        rule = None if act == NOOP else act
        pending = None if ghost == NOOP else ghost
        terms = self._dwell_candidates.get((rule, pending))
        if terms is None:
            terms = self._dwell_candidates[(rule, pending)] = tuple(
                term for term in self.dwell_terms if term.bounds == "reliable" or term.key in (rule, pending))
        return node_dwell(self.regions, self.cubes[leaf], terms, rule, pending)[0]

    def lmin(self, t: int, node: tuple[int, int]) -> Fraction:
        """``L_min(t, node)`` from the weight the relaxation keeps (the
        largest ``W(t, p)`` over the enabling predecessors found so far)."""
        weight = self.W.get((t, node))
        return lmin_from_weights(self.c.trans[t].dmin, [] if weight is None else [weight])

    def _reach(self, node: tuple[int, int], via: tuple[tuple[int, int], int, int] | None = None) -> None:
        if node in self.reached:
            return
        self.reached.add(node)
        self.created += 1
        self.parent[node] = via
        leaf = node[0]
        group = self.of_leaf.setdefault(leaf, set())
        group.add(node)

        def undo() -> None:
            self.reached.discard(node)
            self.parent.pop(node, None)
            group.discard(node)
            heapq.heappush(self.heap, leaf)
        self.trail.append(undo)
        if leaf in self.assign:
            self.work.append(("activate", node))
        else:
            heapq.heappush(self.heap, leaf)

    def _follow(self, source: tuple[int, int], kind: int, t: int, arc: Arc) -> None:
        """Link ``source`` along one arc of the core (:func:`arcs_of`) to every
        leaf meeting its image; FAILURE is a :class:`Conflict`.

        A ``ghost-created`` arc out of ``(S, none)`` with rule ``i`` reaches
        ``(S', i)`` for the leaves whose action is known and is not ``i``
        (a cube cannot hold "where the rule is not ``i``"; a leaf without an
        action yet gets its ghosts when it gets one, :meth:`assign_action`).
        """
        if arc.failure:
            if arc.why == "inappropriate":
                raise Conflict("inappropriate", source, t)
            if kind != NV_ARC:
                raise Conflict("failure-outcome", source, t)
            if self.c.trans[t].dmin == 0:
                raise Conflict("event", source, t)
            raise Conflict("missed-preemption", source, t, self.dmax(source), self.lmin(t, source))
        image = arc.image
        if arc.why == "ghost-created":
            rule = self.assign[source[0]]
            for leaf in self.leaves_meeting(image):
                if leaf in self.assign and self.assign[leaf] != rule:
                    self._link(source, kind, t, image, (leaf, rule))
            return
        ghost = NOOP if arc.ghost is None else arc.ghost
        for leaf in self.leaves_meeting(image):
            self._link(source, kind, t, image, (leaf, ghost))

    def _arcs(self, node: tuple[int, int], nonvolitional: Sequence[int], acting: bool) -> Iterator[Arc]:
        """The core's arcs out of ``node`` (its cube, assigned action and
        pending ghost): of the nonvolitional ``nonvolitional``, then, if
        ``acting``, of the acting action."""
        leaf, ghost = node
        act = self.assign.get(leaf, NOOP)
        rule = None if act == NOOP else act
        pending = None if ghost == NOOP else ghost
        nodes = OneNode(self.regions, rule, pending, self._action_of, lambda t: True, acting)
        return arcs_of(nodes, self.cubes[leaf], [self.c.trans[t] for t in nonvolitional])

    def _link(self, source, kind, t, image, target) -> None:
        outs = self.out.setdefault(source, [])
        ins = self.inn.setdefault(target, [])
        outs.append((kind, t, target))
        ins.append((source, kind, t, image))

        def undo() -> None:
            outs.pop()
            ins.pop()
        self.trail.append(undo)
        self._reach(target, (source, kind, t))
        self._relax_all(source, kind, t, target)

    def _relax_all(self, source, kind, t, target) -> None:
        c = self.c
        cube = self.cubes[source[0]]
        for u in c.timed:
            if kind == NV_ARC and u == t:
                continue
            if c.meets(cube, c.pre[u]):
                self.work.append(("relax", u, source, target, kind, t))

    def _relax(self, u: int, source, target, kind: int, t: int) -> None:
        c = self.c
        if not self.is_leaf(target[0]) or not c.meets(self.cubes[target[0]], c.pre[u]):
            return
        cap = c.trans[u].dmin
        weight = node_weight(self.dmax(source), [self.W.get((u, source), Fraction(0))])
        new = cap if weight is None else min(cap, weight)
        key = (u, target)
        old = self.W.get(key)
        if old is not None and new <= old:
            return
        if old is None and new <= 0:
            return
        self.W[key] = new
        old_src = self.wsrc.get(key)
        old_label = self.wlabel.get(key)
        self.wsrc[key] = source
        self.wlabel[key] = (kind, t)

        def undo() -> None:
            if old is None:
                del self.W[key]
                del self.wsrc[key]
                del self.wlabel[key]
            else:
                self.W[key] = old
                self.wsrc[key] = old_src
                self.wlabel[key] = old_label
        self.trail.append(undo)
        if target[0] in self.assign and target in self.reached:
            self.work.append(("check", u, target))
            for kind2, t2, nxt in self.out.get(target, ()):
                if kind2 == NV_ARC and t2 == u:
                    continue
                self.work.append(("relax", u, target, nxt, kind2, t2))

    def _check(self, u: int, node) -> None:
        if (node, u) in self.fired:
            return
        if not is_preempted(self.dmax(node), self.lmin(u, node)):
            self._fire(node, u)

    def _fire(self, node, t: int) -> None:
        """The arcs of nonvolitional ``t`` out of ``node`` (not preempted there)."""
        key = (node, t)
        self.fired.add(key)
        self.trail.append(lambda: self.fired.discard(key))
        for arc in self._arcs(node, (t,), acting=False):
            self._follow(node, NV_ARC, t, arc)

    def _activate(self, node) -> None:
        c = self.c
        if node in self.active:
            return
        self.active.add(node)
        self.trail.append(lambda: self.active.discard(node))
        leaf, ghost = node
        cube = self.cubes[leaf]
        d = self.dmax(node)
        for t in c.nonvol:
            if not c.meets(cube, c.pre[t]) or (node, t) in self.fired:
                continue
            if c.trans[t].dmin == 0 or not is_preempted(d, self.lmin(t, node)):
                self._fire(node, t)
        kind = ACT_ARC if ghost == NOOP else GHOST_ARC
        for arc in self._arcs(node, (), acting=True):
            self._follow(node, kind, self.regions.position[arc.transition], arc)

    def _run(self) -> None:
        work = self.work
        polled = 0
        while work:
            polled += 1
            if not polled & 255:   # the budget is polled every 256 tasks: this loop is the planner's core
                checkpoint(len(self.reached), "plan-graph nodes reached (synth)")
            task = work.pop()
            op = task[0]
            if op == "relax":
                self._relax(task[1], task[2], task[3], task[4], task[5])
            elif op == "check":
                self._check(task[1], task[2])
            else:
                node = task[1]
                if node in self.reached and node[0] in self.assign and self.is_leaf(node[0]):
                    self._activate(node)

    # -- decisions ----------------------------------------------------------------
    def assign_action(self, leaf: int, action: int) -> None:
        """Give ``leaf`` an action (or NOOP); raises :class:`Conflict`."""
        self.assign[leaf] = action
        self.decided_by[leaf] = self.depth

        def undo() -> None:
            del self.assign[leaf]
            heapq.heappush(self.heap, leaf)
        self.trail.append(undo)
        try:
            for node in sorted(self.of_leaf.get(leaf, ())):
                self.work.append(("activate", node))
            # ghosts into this leaf, deferred until its rule was known
            for source, kind, t, image in list(self.inn.get((leaf, NOOP), ())):
                if kind != NV_ARC or source[1] != NOOP:
                    continue
                rule = self.assign.get(source[0], NOOP)
                if rule != NOOP and rule != action:
                    self._link(source, kind, t, image, (leaf, rule))
            self._run()
        except Conflict:
            self.work.clear()
            raise

    def split(self, leaf: int, how: tuple[int, int | None]) -> list[int]:
        """Split an unassigned leaf by feature ``k``: into the values in
        ``mask`` and the rest, or (mask None) into one part per value."""
        k, mask = how
        cube = self.cubes[leaf]
        if mask is None:
            parts = [1 << j for j in range(len(self.c.values[k])) if cube[k] >> j & 1]
        else:
            parts = [cube[k] & mask, cube[k] & ~mask]
        if len(parts) < 2 or not all(parts):
            raise ValueError(f"split of leaf {leaf} by {how} does not divide it")
        kids: dict[int, int] = {}
        for bit in parts:
            child = list(cube)
            child[k] = bit
            kids[bit] = self.new_leaf(tuple(child))
            self.leaf_parent[kids[bit]] = leaf
            self.created_by[kids[bit]] = self.depth
        self.children[leaf] = (k, kids)
        self.splits += 1

        def undo() -> None:
            del self.children[leaf]
            self.splits -= 1
            heapq.heappush(self.heap, leaf)
        self.trail.append(undo)
        try:
            for node in sorted(self.of_leaf.get(leaf, ())):
                for source, kind, t, image in list(self.inn.get(node, ())):
                    for child in kids.values():
                        if self.c.meets(self.cubes[child], image):
                            target = (child, node[1])
                            self._link(source, kind, t, image, target)
                if node in self.initial_nodes:
                    for child in kids.values():
                        if self.c.meets(self.cubes[child], self.c.initial):
                            cnode = (child, NOOP)
                            if cnode not in self.initial_nodes:
                                self.initial_nodes.add(cnode)
                                self.trail.append(lambda cnode=cnode: self.initial_nodes.discard(cnode))
                            self._reach(cnode)
            self._run()
        except Conflict:
            self.work.clear()
            raise
        return list(kids.values())

    # -- provenance ---------------------------------------------------------------------
    def culprits(self, conflict: "Conflict") -> set[int]:
        """The decisions (stack depths) a conflict rests on: the leaves on the
        path that reached its node, the enabling predecessors that lowered
        ``L_min``, recursively (with, for an arc of a timed transition, what
        kept it unpreempted at its source), and the splits that created
        those leaves.
        Keeping these decisions keeps the conflict (the graph is monotone)."""
        leaves: set[int] = set()
        seen: set = set()
        timed = set(self.c.timed)
        stack: list[tuple] = [("node", conflict.node)]
        if conflict.kind == "missed-preemption" and conflict.transition is not None:
            stack.append(("w", conflict.transition, conflict.node))
        while stack:
            item = stack.pop()
            if item in seen:
                continue
            seen.add(item)
            if item[0] == "node":
                node = item[1]
                leaves.add(node[0])
                via = self.parent.get(node)
                if via is not None:
                    src, kind, t = via
                    stack.append(("node", src))
                    if kind == NV_ARC and t in timed:
                        stack.append(("w", t, src))
            else:
                _, u, node = item
                src = self.wsrc.get((u, node))
                if src is not None:
                    stack.append(("node", src))
                    stack.append(("w", u, src))
                    kind, t = self.wlabel[(u, node)]
                    if kind == NV_ARC and t in timed:
                        stack.append(("w", t, src))
        out: set[int] = set()
        for leaf in leaves:
            if leaf in self.assign:
                out.add(self.decided_by[leaf])
            n = leaf
            while n in self.created_by:
                out.add(self.created_by[n])
                n = self.leaf_parent[n]
        out.discard(-1)
        return out

    # -- reading the result ---------------------------------------------------------
    def live_leaves(self) -> list[int]:
        return sorted({n[0] for n in self.reached if self.is_leaf(n[0])})

