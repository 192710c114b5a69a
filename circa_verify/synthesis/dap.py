"""The Dynamic Abstraction Planner: synthesize a safe controller.

Seed, "Dynamic Abstraction Planning", "DAP Technique" (Fig. 4 and 5) and
"Actions"; SEMANTICS.md sections 2 and 4. The planner begins with every
non-failure state in one abstract node, assigns to each reachable node an
action necessarily enabled there (or no-op), and splits a node by one
feature where no assignment works.

**Nodes.** A split divides a node by one feature: into the values a
precondition literal admits and the rest, or into single values. Every node
is therefore a feature *cube*, held exactly as per-feature bit masks (cube
algebra is all the search needs: possibly/necessarily enabled, images,
meets). The symbolic layer (:mod:`circa_verify.symbolic`) holds the unions:
each action's region, the don't-cares, and the check that every test covers
its region and meets no other reachable node.

**The plan graph** the search keeps is SEMANTICS.md section 4 read on the
abstract nodes, built *incrementally* with a trail for undo (arcs only
grow, ``L_min`` only shrinks, so a violation found on a partial assignment
stays one under every extension and the search may prune there):

- a graph node is ``(node, pending ghost)``; ``D_max`` is the least of ``R``
  of the node's action, ``dmax`` of every reliable temporal *necessarily*
  enabled on it and ``R`` of the pending ghost;
- for each nonvolitional ``t`` with ``dmin(t) > 0`` and each graph node where
  ``t`` is possibly enabled, ``W(t, X) = max over ep(t, X) of W(t, X') +
  D_max(X')`` (capped at ``dmin(t)``) and ``L_min(t, X) = dmin(t) - W(t, X)``:
  the seed's depth-first search with its path-cost termination, kept up to
  date by relaxation as arcs appear (a self-loop inside a coarse node makes
  it its own enabling predecessor: ``L_min`` drops to 0, and DAP must split);
- ``t`` is preempted at ``X`` iff ``D_max(X) < L_min(t, X)`` (strict);
  otherwise its arcs go to every node meeting its image (FAILURE for a
  failure outcome, an inappropriate action or ghost: a *conflict*); ghosts
  follow section 4, rule identity being the action (one TAP per action).

**Search** (refinement search): depth first over the reachable unassigned
nodes in creation order. Alternatives at a node, best first: actions that
disable the most threats, then gain the most goal literals (GOALS counted
on the images), then the shortest WCET; no-op; then splits, ranked by what
the counterexamples name: the precondition of the transition that could not
be preempted, of the action the node needs, the features changed by
transitions looping inside the node. A conflict names its features; when it
lies in an *earlier* node, the search jumps back there and refines that
node. Otherwise backtracking is conflict-directed: each conflict rests on
the decisions that reached its node and lowered its ``L_min`` (parent
pointers and relaxation sources), and a dead end jumps to the latest of
them; a dead end resting on no decision proves there is no plan.

**Portfolio** (:func:`synthesize`): DAP refining ahead of the threats a
no-op walks into ("eager"), the classic planner over concrete states
(:mod:`circa_verify.synthesis.classic`, complete: it decides and explains when no plan
exists), DAP refining only where an assignment failed ("lazy"), with
budgets growing four-fold per round. ``stats.phase`` says which answered.

**Planner and scheduler in step** (seed, "Actions"): the search plans
against assumed response bounds ``H``: first each action's best bound
(``2 r``, its TAP alone in the loop), then the round-robin bounds of the
TAPs the last plan used, until the plan's TAPs have a loop meeting the
bounds it assumed (smaller ``R`` never removes a preemption, so the plan
stays safe; the latency engine re-verifies it). When planning fails at a
loop's bounds because one action is too slow, the scheduler
(:func:`circa_verify.synthesis.schedule.find_loop`) is asked for a loop giving that
action the bound the preemption needs (the others kept, else allowed twice
their bound) and planning is redone. When that does not help either, loops
that run some TAPs twice per turn and the others once are tried, shortest
turn first (:func:`_loop_shapes`; Fig. 3's loop is uneven for the same
reason). If the best bounds admit no plan, no loop can, and the reason says
why (:class:`NoPlanReason`).
"""

from __future__ import annotations

import heapq
import os
import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Callable, Iterable, Iterator, Sequence

from ..semantics.bounds import max_separations
from ..model import Domain, Kind, Literal, Plan, Rule, Schedule
from ..language.times import format_time

__all__ = [
    "render_synthesis",
    "render_no_plan",
    "synthesized_plan_text",
    "with_plan_settings",
    "NoPlanReason",
    "SynthesisStats",
    "SynthesisResult",
    "synthesize",
    "write_synthesized_plan",
    "plan_yaml",
    "plan_search",
    "DEFAULT_BUDGET",
]

#: Schedule revisions (a tighter bound for the action at fault) per planning run.
_TIGHTEN = 8
#: The time grid of revised bounds: 1 us below the bound a preemption needs.
_GRID = Fraction(1, 10**6)
#: Decisions (alternatives tried) the search may make per planning round.
DEFAULT_BUDGET = 200_000

NOOP = -1  # the no-op "action"
#: a debugging hook: a callable taking one line per search decision
_TRACE: Callable[[str], None] | None = None
_NV, _ACT, _GHOST = 0, 1, 2  # arc label kinds


# -- results ----------------------------------------------------------------------

@dataclass(frozen=True)
class NoPlanReason:
    """Why no plan exists, in the domain's terms (never a bare "no plan").

    ``kind``: ``unpreemptable-event`` (an event to failure is enabled in a
    reachable state), ``deadline`` (the best response bound any enabled action
    could get is not below the bound the transition allows), ``no-action``
    (no action enabled there disables the threat), ``unschedulable`` (no TAP
    loop meets the bounds), ``budget`` (the search ran out; the most specific
    dead end is given). ``cube`` is the state set as ``(feature, values)``.
    """

    kind: str
    message: str
    cube: tuple[tuple[str, tuple[str, ...]], ...] = ()
    transition: str | None = None
    needed: Fraction | None = None
    best: Fraction | None = None
    best_action: str | None = None
    proved: bool = True

    def __str__(self) -> str:
        return self.message


@dataclass
class SynthesisStats:
    """Figures for the report (issue 7, deliverable 3)."""

    planner: str = "dap"
    #: plan-graph nodes ``(node, pending ghost)`` the search created, counting
    #: each re-creation after a backtrack (the planner's work)
    nodes_created: int = 0
    #: distinct abstract nodes (state sets) made: split parts, or concrete
    #: states for the classic planner
    leaves_created: int = 0
    splits: int = 0
    backtracks: int = 0
    decisions: int = 0
    plan_nodes: int = 0
    graph_nodes: int = 0
    taps: int = 0
    #: concrete states in the reachable plan nodes: exact for the classic
    #: planner; for DAP an upper bound (a node is reachable when some of its
    #: states may be)
    reachable_states: int = 0
    #: reachable world states under the plan, as the latency engine counted
    #: them (None when it did not, or did not run)
    verified_reachable_states: int | None = None
    #: DAP plans the latency engine rejected (a planner bug; never returned)
    rejected: int = 0
    rounds: int = 0
    seconds: float = 0.0
    verified_by: str | None = None
    #: DAP gave up (budget or a dead end its refinements could not pass) and
    #: the classic planner over concrete states decided (SynthesisResult.why
    #: and the plan are then the classic planner's)
    fallback: bool = False
    dap_exhausted: bool = False
    #: planning rounds re-run with a loop the scheduler built for a tighter bound
    schedule_revisions: int = 0
    #: which phase of the portfolio answered: eager / lazy (DAP) or classic
    phase: str = ""
    #: seconds the latency engine took to re-verify the plan (not in ``seconds``)
    verify_seconds: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class SynthesisResult:
    """``plan`` (None when none was found), the figures, and ``why`` not."""

    plan: Plan | None
    stats: SynthesisStats
    why: NoPlanReason | None = None
    verdict: Any = None
    nodes: tuple[tuple[tuple[tuple[str, tuple[str, ...]], ...], str | None], ...] = ()
    response: tuple[tuple[str, Fraction], ...] = ()

    @property
    def found(self) -> bool:
        return self.plan is not None


# -- compiled domain ----------------------------------------------------------------

class _Compiled:
    """A domain as bit masks: a cube is a tuple of per-feature value masks."""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.names = domain.feature_names
        self.index = {n: k for k, n in enumerate(self.names)}
        self.values = [f.values for f in domain.features]
        self.vindex = [{v: j for j, v in enumerate(vs)} for vs in self.values]
        self.full = tuple((1 << len(vs)) - 1 for vs in self.values)
        self.trans = domain.transitions
        self.pre = [self.cube_of(t.pre) for t in self.trans]
        self.effects: list[tuple[tuple[tuple[int, int], ...] | None, ...]] = []
        for t in self.trans:
            outs = []
            for o in t.outcomes:
                if o.failure:
                    outs.append(None)
                else:
                    outs.append(tuple((self.index[f], 1 << self.vindex[self.index[f]][v]) for f, v in o.assignments))
            self.effects.append(tuple(outs))
        self.nonvol = [i for i, t in enumerate(self.trans) if not t.volitional]
        self.timed = [i for i in self.nonvol if self.trans[i].dmin > 0]
        self.actions = [i for i, t in enumerate(self.trans) if t.volitional]
        self.reliable = [i for i in self.nonvol if self.trans[i].kind is Kind.RELIABLE]
        self.failing = {i for i, t in enumerate(self.trans) if t.leads_to_failure}
        self.initial = self.cube_of(domain.initial)
        self.goals = [self.cube_of((g,)) for g in domain.goals]
        self.pre_features = [frozenset(k for k in range(len(self.names)) if self.pre[i][k] != self.full[k])
                             for i in range(len(self.trans))]
        self.post_features = [frozenset(k for eff in self.effects[i] if eff for k, _ in eff)
                              for i in range(len(self.trans))]

    def cube_of(self, literals: Iterable[Literal]) -> tuple[int, ...]:
        masks = list(self.full)
        for lit in literals:
            k = self.index[lit.feature]
            allowed = 0
            for v in lit.allowed:
                allowed |= 1 << self.vindex[k][v]
            masks[k] &= allowed
        return tuple(masks)

    @staticmethod
    def meets(a: Sequence[int], b: Sequence[int]) -> bool:
        return all(x & y for x, y in zip(a, b))

    @staticmethod
    def within(a: Sequence[int], b: Sequence[int]) -> bool:
        return all(x & ~y == 0 for x, y in zip(a, b))

    def image(self, cube: Sequence[int], t: int, effect) -> tuple[int, ...]:
        out = [x & y for x, y in zip(cube, self.pre[t])]
        for k, bit in effect:
            out[k] = bit
        return tuple(out)

    def size(self, cube: Sequence[int]) -> int:
        n = 1
        for m in cube:
            n *= bin(m).count("1")
        return n

    def describe(self, cube: Sequence[int]) -> tuple[tuple[str, tuple[str, ...]], ...]:
        """The constrained features of a cube, with their values."""
        out = []
        for k, m in enumerate(cube):
            if m != self.full[k]:
                out.append((self.names[k], tuple(v for j, v in enumerate(self.values[k]) if m >> j & 1)))
        return tuple(out)

    def text(self, cube: Sequence[int]) -> str:
        parts = []
        for name, vs in self.describe(cube):
            parts.append(f"({name} {vs[0]})" if len(vs) == 1 else f"({name} (ONE-OF {' '.join(vs)}))")
        return " ".join(parts) if parts else "(any state)"

    def goal_count(self, cube: Sequence[int]) -> int:
        return sum(1 for g in self.goals if self.within(cube, g))


class _Conflict(Exception):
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


def _lt(a: Fraction | None, b: Fraction | None) -> bool:
    """``a < b`` with None as infinity."""
    if a is None:
        return False
    if b is None:
        return True
    return a < b


# -- the incremental plan graph ---------------------------------------------------

class _Graph:
    """SEMANTICS.md section 4 on a partition into cubes, with a trail for undo.

    ``concrete`` True: every leaf is one state, created on demand (the
    classic planner); otherwise leaves are the split tree's leaves (DAP).
    """

    def __init__(self, c: _Compiled, response: Sequence[Fraction | None], concrete: bool) -> None:
        self.c = c
        self.R = response            # by transition index (actions only)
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
            import itertools
            choices = [[1 << j for j in range(len(c.values[k])) if c.initial[k] >> j & 1] for k in range(len(c.names))]
            for combo in itertools.product(*choices):
                leaf = self.leaves_meeting(tuple(combo))[0]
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
        leaf, ghost = node
        best: Fraction | None = None
        act = self.assign.get(leaf, NOOP)
        if act != NOOP:
            best = self.R[act]
        cube = self.cubes[leaf]
        for r in self.c.reliable:
            if self.c.within(cube, self.c.pre[r]):
                d = self.c.trans[r].dmax
                if best is None or (d is not None and d < best):
                    best = d
        if ghost != NOOP:
            g = self.R[ghost]
            if best is None or (g is not None and g < best):
                best = g
        return best

    def lmin(self, t: int, node: tuple[int, int]) -> Fraction:
        return self.c.trans[t].dmin - self.W.get((t, node), Fraction(0))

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

    def _add_arc(self, source: tuple[int, int], kind: int, t: int, image: tuple[int, ...], ghost_mode: int) -> None:
        """Arcs from ``source`` to every leaf meeting ``image``.

        ``ghost_mode``: the ghost the target carries (NOOP: none); for a
        nonvolitional arc out of ``(S, none)`` where rule ``i`` applies, the
        target ``(S', i)`` is added where ``S'``'s rule is not ``i``.
        """
        for leaf in self.leaves_meeting(image):
            self._link(source, kind, t, image, (leaf, ghost_mode))
            if kind == _NV and source[1] == NOOP and ghost_mode == NOOP:
                rule = self.assign.get(source[0], NOOP)
                if rule != NOOP and leaf in self.assign and self.assign[leaf] != rule:
                    self._link(source, kind, t, image, (leaf, rule))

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
            if kind == _NV and u == t:
                continue
            if c.meets(cube, c.pre[u]):
                self.work.append(("relax", u, source, target, kind, t))

    def _relax(self, u: int, source, target, kind: int, t: int) -> None:
        c = self.c
        if not self.is_leaf(target[0]) or not c.meets(self.cubes[target[0]], c.pre[u]):
            return
        cap = c.trans[u].dmin
        d = self.dmax(source)
        base = self.W.get((u, source), Fraction(0))
        new = cap if d is None else min(cap, base + d)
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
                if kind2 == _NV and t2 == u:
                    continue
                self.work.append(("relax", u, target, nxt, kind2, t2))

    def _check(self, u: int, node) -> None:
        if (node, u) in self.fired:
            return
        if not _lt(self.dmax(node), self.lmin(u, node)):
            self._fire(node, u)

    def _fire(self, node, t: int) -> None:
        c = self.c
        key = (node, t)
        self.fired.add(key)
        self.trail.append(lambda: self.fired.discard(key))
        cube = self.cubes[node[0]]
        for effect in c.effects[t]:
            if effect is None:
                if c.trans[t].dmin == 0:
                    raise _Conflict("event", node, t)
                raise _Conflict("missed-preemption", node, t, self.dmax(node), self.lmin(t, node))
            self._add_arc(node, _NV, t, c.image(cube, t, effect), node[1])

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
            if c.trans[t].dmin == 0 or not _lt(d, self.lmin(t, node)):
                self._fire(node, t)
        acting = self.assign[leaf] if ghost == NOOP else ghost
        if acting == NOOP:
            return
        kind = _ACT if ghost == NOOP else _GHOST
        if not c.within(cube, c.pre[acting]):
            raise _Conflict("inappropriate", node, acting)
        for effect in c.effects[acting]:
            if effect is None:
                raise _Conflict("failure-outcome", node, acting)
            self._add_arc(node, kind, acting, c.image(cube, acting, effect), NOOP)

    def _run(self) -> None:
        work = self.work
        while work:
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
        """Give ``leaf`` an action (or NOOP); raises :class:`_Conflict`."""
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
                if kind != _NV or source[1] != NOOP:
                    continue
                rule = self.assign.get(source[0], NOOP)
                if rule != NOOP and rule != action:
                    self._link(source, kind, t, image, (leaf, rule))
            self._run()
        except _Conflict:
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
            if True:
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
        except _Conflict:
            self.work.clear()
            raise
        return list(kids.values())

    # -- provenance ---------------------------------------------------------------------
    def culprits(self, conflict: "_Conflict") -> set[int]:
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
                    if kind == _NV and t in timed:
                        stack.append(("w", t, src))
            else:
                _, u, node = item
                src = self.wsrc.get((u, node))
                if src is not None:
                    stack.append(("node", src))
                    stack.append(("w", u, src))
                    kind, t = self.wlabel[(u, node)]
                    if kind == _NV and t in timed:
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


# -- the search -----------------------------------------------------------------------

@dataclass
class _DeadEnd:
    leaf_cube: tuple[int, ...]
    conflicts: list[tuple[int | None, _Conflict | None, tuple[int, ...]]]  # (alternative action, conflict, its cube)
    order: int
    reached_by: str = ""


class _Search:
    """Depth-first refinement search over a :class:`_Graph`."""

    def __init__(self, c: _Compiled, response: Sequence[Fraction | None], *, concrete: bool,
                 budget: int, deadline: float | None, eager: bool = False) -> None:
        self.c = c
        self.g = _Graph(c, response, concrete)
        self.concrete = concrete
        self.budget = budget
        self.deadline = deadline
        self.decisions = 0
        self.backtracks = 0
        self.dead_ends: list[_DeadEnd] = []
        self.exhausted = False
        self.start_conflict: _Conflict | None = None
        #: refine no-threat nodes that walk into threats before trying no-op
        self.eager = eager

    # -- heuristics ---------------------------------------------------------------
    def threats(self, cube) -> list[int]:
        c = self.c
        return [t for t in c.nonvol if t in c.failing and c.meets(cube, c.pre[t])]

    def lookahead(self, cube) -> set[int]:
        """Timed transitions to failure not enabled on ``cube`` but enabled
        one nonvolitional step away: the threats a no-op walks into."""
        c = self.c
        found: set[int] = set()
        for u in c.nonvol:
            if u in c.failing or not c.meets(cube, c.pre[u]):
                continue
            for e in c.effects[u]:
                img = c.image(cube, u, e)
                for t in c.timed:
                    if t in c.failing and t not in found and c.meets(img, c.pre[t]) and not c.meets(cube, c.pre[t]):
                        found.add(t)
        return found

    def relevant_features(self, threats: Iterable[int]) -> set[int]:
        """Features of the threats' preconditions and of the preconditions
        of actions that can disable them."""
        c = self.c
        out: set[int] = set()
        for t in threats:
            out |= c.pre_features[t]
            for a in c.actions:
                if any(e and any(not (bit & c.pre[t][k]) for k, bit in e) for e in c.effects[a]):
                    out |= c.pre_features[a]
        return out

    def alternatives(self, leaf: int, named: Iterable[int] = ()) -> list[tuple[str, int]]:
        """The alternatives at ``leaf``, best first (see the module text)."""
        c = self.c
        cube = self.g.cubes[leaf]
        threats = self.threats(cube)
        if any(c.trans[t].dmin == 0 and c.within(cube, c.pre[t]) for t in threats):
            return []             # an event to failure in every state: a dead end
        timed_threats = [t for t in threats if c.trans[t].dmin > 0]
        ahead = self.lookahead(cube) if not threats else set()
        relevant = self.relevant_features(ahead)
        actions: list[tuple[tuple, int]] = []
        here = c.goal_count(cube)
        for a in c.actions:
            if not c.within(cube, c.pre[a]) or None in c.effects[a]:
                continue
            images = [c.image(cube, a, e) for e in c.effects[a]]
            disables = sum(1 for t in timed_threats if not any(c.meets(img, c.pre[t]) for img in images))
            gain = min(c.goal_count(img) for img in images) - here
            useful = 1 if c.post_features[a] & relevant else 0
            stays = sum(1 for img in images if c.meets(img, cube))
            actions.append(((-disables, -gain, -useful, stays, c.trans[a].wcet, c.trans[a].name), a))
        actions.sort()
        if timed_threats:
            ordered = [("act", a) for _, a in actions] + [("act", NOOP)]
            first = [("act", a) for key, a in actions if key[0] < 0][:1]
        else:
            gaining = [("act", a) for key, a in actions if key[1] < 0]
            useful = [("act", a) for key, a in actions if key[1] >= 0 and key[2] < 0] if ahead and (self.eager or self.concrete) else []
            rest = [("act", a) for key, a in actions if ("act", a) not in gaining and ("act", a) not in useful]
            ordered = gaining + useful + [("act", NOOP)] + rest
            first = gaining + useful
        if self.concrete:
            return ordered
        splits = self.split_options(cube, self.split_features(cube, threats, named, relevant))
        if len(timed_threats) < len(threats):
            return splits + ordered   # an event to failure in some states: separate them
        if self.eager and ahead and not first:
            return splits + ordered
        # DAP: refine only where no assignment works (seed, "DAP Technique")
        return ordered + splits

    def split_options(self, cube, features: Iterable[int], prefer: Iterable[int] = ()) -> list[tuple[str, tuple[int, int | None]]]:
        """For each feature (in order): the binary splits by the value sets
        that preconditions name (``prefer``'s transitions first), then the
        split into single values."""
        c = self.c
        out: list[tuple[str, tuple[int, int | None]]] = []
        order = list(prefer) + [i for i in range(len(c.trans)) if i not in set(prefer)]
        for k in features:
            here = cube[k]
            if not here & (here - 1):
                continue
            seen: set[int] = set()
            for i in order:
                m = c.pre[i][k]
                part, rest = here & m, here & ~m
                if not part or not rest:
                    continue
                key = min(part, rest)
                if key in seen:
                    continue
                seen.add(key)
                out.append(("split", (k, part)))
            if len(seen) != 1 or bin(here).count("1") > 2:
                out.append(("split", (k, None)))
        return out

    def split_features(self, cube, threats, named: Iterable[int], relevant: Iterable[int] = ()) -> list[int]:
        c = self.c
        free = [k for k in range(len(cube)) if cube[k] & (cube[k] - 1)]
        if not free:
            return []
        score = {k: 0 for k in free}
        for t in threats:
            if not c.within(cube, c.pre[t]):
                for k in c.pre_features[t]:
                    if k in score:
                        score[k] += 8
        for a in c.actions:
            if c.meets(cube, c.pre[a]) and not c.within(cube, c.pre[a]):
                useful = any(not c.meets(c.image(cube, a, e), c.pre[t]) for t in threats for e in c.effects[a] if e)
                for k in c.pre_features[a]:
                    if k in score:
                        score[k] += 4 if useful else 1
        if threats:
            for u in c.nonvol:
                if c.meets(cube, c.pre[u]) and any(e and c.meets(c.image(cube, u, e), cube) for e in c.effects[u]):
                    for k in c.post_features[u]:
                        if k in score:
                            score[k] += 2
        for k in named:
            if k in score:
                score[k] += 3
        for k in relevant:
            if k in score:
                score[k] += 2
        for g in c.goals:
            for k in range(len(cube)):
                if k in score and g[k] != c.full[k]:
                    score[k] += 1
        ranked = sorted((k for k in free if score[k] > 0), key=lambda k: (-score[k], k))
        return ranked or free

    def named_features(self, conflict: _Conflict, leaf: int) -> set[int]:
        """Features a conflict points at, free in ``leaf``: the precondition
        of the transition not preempted (or of the action at fault)."""
        c = self.c
        cube = self.g.cubes[leaf]
        out = set()
        if conflict.transition is not None:
            out |= c.pre_features[conflict.transition]
            out |= c.post_features[conflict.transition]
        return {k for k in out if cube[k] & (cube[k] - 1)}

    def spurious_arcs(self, conflict: _Conflict) -> list[tuple[int, set[int], int]]:
        """Arcs on the chain of enabling predecessors that lowered the
        conflict's ``L_min`` which are only *possibly* enabled at their
        source (seed, "Dynamic Abstraction Planning": an abstract arc that
        some states of the node do not have). Splitting the source on the
        arc's precondition features may cut the chain, for instance a cycle
        of abstract nodes that no concrete run can go round (Puma: the light
        cannot come on again once the button is latched). Each is
        ``(source leaf, features free there, transition)``, read off the
        graph before the conflict is undone."""
        if conflict.kind != "missed-preemption" or conflict.transition is None:
            return []
        c, g = self.c, self.g
        u = conflict.transition
        out = []
        node = conflict.node
        seen = set()
        while (u, node) in g.wsrc and node not in seen:
            seen.add(node)
            src = g.wsrc[(u, node)]
            kind, t = g.wlabel[(u, node)]
            cube = g.cubes[src[0]]
            if kind == _NV and not c.within(cube, c.pre[t]):
                free = {k for k in c.pre_features[t] if cube[k] & (cube[k] - 1)}
                if free:
                    out.append((src[0], free, t))
            node = src
        return out

    def detail(self, conflict: _Conflict) -> str:
        """How the conflict came about, read off the graph before it is
        undone: the transition that made a ghost, or the enabling
        predecessor that lowered ``L_min``."""
        g, c = self.g, self.c
        node = conflict.node
        if conflict.kind == "inappropriate" and node[1] != NOOP:
            via = g.parent.get(node)
            if via is not None:
                src, _kind, t = via
                return (f"while {c.trans[node[1]].name} executes in {c.text(g.cubes[src[0]])}, "
                        f"the {c.trans[t].kind} {c.trans[t].name} may happen first")
        if conflict.kind == "missed-preemption" and conflict.transition is not None:
            t = conflict.transition
            src = g.wsrc.get((t, node))
            if src is not None:
                where = "the same states" if src == node else c.text(g.cubes[src[0]])
                return (f"{c.trans[t].name}'s clock may already have run in {where} "
                        f"(D_max there {format_time(g.dmax(src))})")
        return ""

    def _alt_text(self, kind: str, value: int) -> str:
        if kind == "split":
            k, mask = value
            if mask is None:
                return f"split on {self.c.names[k]}"
            vs = [v for j, v in enumerate(self.c.values[k]) if mask >> j & 1]
            return f"split on {self.c.names[k]} in {{{' '.join(vs)}}}"
        return "no-op" if value == NOOP else self.c.trans[value].name

    def reached_by(self, leaf: int) -> str:
        """How the search reached ``leaf``: the arc in, and, for a temporal
        not preempted there, the inequality that failed."""
        g, c = self.g, self.c
        for node in sorted(g.of_leaf.get(leaf, ())):
            via = g.parent.get(node)
            if via is None:
                return "an initial state"
            src, kind, t = via
            name = c.trans[t].name
            where = c.text(g.cubes[src[0]])
            if kind == _NV and c.trans[t].dmin > 0:
                return (f"reached from {where} by the {c.trans[t].kind} {name}, not preempted there: "
                        f"D_max = {format_time(g.dmax(src))} is not < L_min({name}) = {format_time(g.lmin(t, src))}")
            what = {_NV: f"the {c.trans[t].kind} {name}", _ACT: f"the action {name}", _GHOST: f"the late action {name}"}[kind]
            return f"reached from {where} by {what}"
        return ""

    # -- the loop -------------------------------------------------------------------
    def run(self) -> bool:
        g = self.g
        try:
            g.start()
        except _Conflict as conflict:
            self.start_conflict = conflict
            return False
        # entry: [leaf, alternatives, next index, mark, conflicts, named features, conflict set]
        stack: list[list] = []
        while True:
            leaf = g.frontier()
            if leaf is None:
                return True
            alternatives = self.alternatives(leaf)
            initial_conflicts: list = []
            initial_cset: set[int] = set()
            if not alternatives:
                # an event to failure is enabled in every state of the leaf:
                # the dead end rests on whatever made the leaf reachable
                cube = g.cubes[leaf]
                event = next(t for t in self.threats(cube) if self.c.trans[t].dmin == 0
                             and self.c.within(cube, self.c.pre[t]))
                node = min(g.of_leaf[leaf])
                conflict = _Conflict("event", node, event)
                initial_conflicts.append((None, conflict, cube))
                initial_cset = g.culprits(conflict)
            stack.append([leaf, alternatives, 0, g.mark(), initial_conflicts, set(), initial_cset, []])
            while True:
                depth = len(stack) - 1
                entry = stack[depth]
                leaf, alts, _, mark, conflicts, named, cset, requests = entry
                success = False
                while entry[2] < len(alts):
                    if self.decisions >= self.budget or (self.deadline is not None and time.perf_counter() > self.deadline):
                        self.exhausted = True
                        return False
                    kind, value = alts[entry[2]]
                    entry[2] += 1
                    g.undo(mark)
                    g.depth = depth
                    self.decisions += 1
                    try:
                        if kind == "act":
                            g.assign_action(leaf, value)
                        else:
                            g.split(leaf, value)
                        success = True
                        if _TRACE:
                            _TRACE(f"{depth} {self.c.text(g.cubes[leaf])}: {self._alt_text(kind, value)} ok")
                        break
                    except _Conflict as conflict:
                        if _TRACE:
                            _TRACE(f"{depth} {self.c.text(g.cubes[leaf])}: {self._alt_text(kind, value)} -> {conflict.kind} "
                                   f"{self.c.trans[conflict.transition].name if conflict.transition is not None else ''} at "
                                   f"{self.c.text(g.cubes[conflict.node[0]])} ghost={conflict.node[1]} D={conflict.dmax} L={conflict.lmin}"
                                   f" culprits={sorted(g.culprits(conflict) - {depth})}")
                        cset |= g.culprits(conflict) - {depth}
                        cube = g.cubes[conflict.node[0]]
                        conflict.detail = self.detail(conflict)
                        conflicts.append((value if kind == "act" else None, conflict, cube))
                        # arcs of the L_min chain that hold in part of their source only
                        chain_new: set[int] = set()
                        if not self.concrete:
                            for source, feats, t in self.spurious_arcs(conflict):
                                if source == leaf:
                                    chain_new |= feats
                                elif source in g.assign:
                                    dv = g.decided_by.get(source, -1)
                                    if 0 <= dv < depth and stack[dv][0] == source:
                                        requests.append((dv, feats, t))
                        chain_new -= named
                        if chain_new:
                            named |= chain_new
                            tried = set(alts[:entry[2]])
                            first = [alt for alt in self.split_options(g.cubes[leaf], sorted(chain_new))
                                     if alt not in tried]
                            alts[entry[2]:] = first + [alt for alt in alts[entry[2]:] if alt not in first]
                        at = conflict.node[0]
                        if at != leaf and not self.concrete and at in g.assign:
                            # the counterexample lies in an earlier node: refine
                            # that node (when it names features free there),
                            # not this one
                            feats = self.named_features(conflict, at)
                            dv = g.decided_by.get(at, -1)
                            if feats and 0 <= dv < depth and stack[dv][0] == at:
                                requests.append((dv, feats, conflict.transition))
                                alts[entry[2]:] = [alt for alt in alts[entry[2]:] if alt[0] != "split"]
                            continue
                        new = self.named_features(conflict, leaf) - named
                        if new and not self.concrete:
                            # the counterexample names the features to split on: try those next
                            named |= new
                            tried = set(alts[:entry[2]])
                            first = self.split_options(g.cubes[leaf], sorted(new), [conflict.transition])
                            first = [alt for alt in first if alt not in tried]
                            alts[entry[2]:] = first + [alt for alt in alts[entry[2]:] if alt not in first]
                if success:
                    break
                g.undo(mark)
                self.dead_ends.append(_DeadEnd(g.cubes[leaf], conflicts, len(self.dead_ends),
                                               self.reached_by(leaf)))
                self.backtracks += 1
                if not cset:
                    return False          # the conflicts rest on no decision: no plan
                if requests:
                    # jump to the most recent node a counterexample said to refine
                    target = max(dv for dv, _, _ in requests)
                    feats = set().union(*(f for dv, f, _ in requests if dv == target))
                    prefer = [t for dv, _, t in requests if dv == target and t is not None]
                    del stack[target + 1:]
                    back = stack[target]
                    back[6] |= {d for d in cset if d < target}
                    tried = set(back[1][:back[2]])
                    first = [alt for alt in self.split_options(g.cubes[back[0]], sorted(feats), prefer)
                             if alt not in tried]
                    back[1][back[2]:] = first + [alt for alt in back[1][back[2]:] if alt not in first]
                    continue
                target = max(cset)
                del stack[target + 1:]
                stack[target][6] |= cset - {target}


# -- the why ------------------------------------------------------------------------------

def _best_bound(c: _Compiled, cube, t: int, response) -> tuple[Fraction | None, str | None]:
    """The least response bound of an action necessarily enabled on ``cube``
    whose every outcome disables ``t`` (None: no such action)."""
    best: tuple[Fraction, str] | None = None
    for a in c.actions:
        if not c.within(cube, c.pre[a]) or None in c.effects[a]:
            continue
        if any(c.meets(c.image(cube, a, e), c.pre[t]) for e in c.effects[a]):
            continue
        r = response[a]
        if best is None or r < best[0]:
            best = (r, c.trans[a].name)
    return (best[0], best[1]) if best else (None, None)


def _reason(search: _Search, response, proved: bool) -> NoPlanReason:
    """The located why of a failed search: the most specific dead end, and
    there the conflict of its best alternative (actions before no-op)."""
    c = search.c
    if search.start_conflict is not None:
        cf = search.start_conflict
        return _explain(c, search.g.cubes[cf.node[0]], cf, response, proved, "")
    dead = sorted(search.dead_ends, key=lambda d: (c.size(d.leaf_cube), d.order))
    for end in dead:
        tried = [(alt, cf, cube) for alt, cf, cube in end.conflicts if cf is not None]
        if not tried:
            continue
        # the conflict of the first action tried (the heuristic's best), else no-op's
        acts = [item for item in tried if item[0] is not None and item[0] != NOOP]
        alt, cf, cube = (acts or tried)[0]
        return _explain(c, end.leaf_cube, cf, response, proved, end.reached_by, cube)
    cube = dead[0].leaf_cube if dead else c.full
    threats = search.threats(cube)
    name = c.trans[threats[0]].name if threats else None
    msg = (f"in the reachable state(s) {c.text(cube)}, no assignment and no refinement passed"
           + (f" ({name} leads to failure there)" if name else ""))
    return _finish(NoPlanReason("no-action", msg, c.describe(cube), name, proved=proved), proved)


def _explain(c: _Compiled, where_cube, cf: _Conflict, response, proved: bool, reached: str,
             at_cube=None) -> NoPlanReason:
    at_cube = at_cube if at_cube is not None else where_cube
    where = c.text(where_cube)
    name = c.trans[cf.transition].name if cf.transition is not None else None
    tail = f" ({reached})" if reached and reached != "an initial state" else (" (an initial state)" if reached else "")
    detail = f"; {cf.detail}" if cf.detail else ""
    if cf.kind == "event":
        msg = (f"in the reachable state(s) {c.text(at_cube)}{tail}, the event {name} leads to failure; "
               f"an event may happen at once (delay 0), so nothing can preempt it")
        return _finish(NoPlanReason("unpreemptable-event", msg, c.describe(at_cube), name, Fraction(0), None,
                                    None, proved), proved)
    if cf.kind == "missed-preemption":
        t = cf.transition
        needed = cf.lmin if cf.lmin is not None else c.trans[t].dmin
        best, best_action = _best_bound(c, at_cube, t, response)
        kind_text = f"{c.trans[t].kind} {name}"
        if best is None:
            msg = (f"in the reachable state(s) {c.text(at_cube)}{tail}, the {kind_text} leads to failure after "
                   f"MIN-DELAY {format_time(c.trans[t].dmin)} and no action enabled in all of them disables it "
                   f"(its precondition {c.text(c.pre[t])} stays true after each){detail}")
            return _finish(NoPlanReason("no-action", msg, c.describe(at_cube), name, needed, None, None, proved), proved)
        msg = (f"in the reachable state(s) {c.text(at_cube)}{tail}, the {kind_text} leads to failure: "
               f"it must be preempted within L_min = {format_time(needed)}")
        if needed < c.trans[t].dmin:
            msg += f" (its MIN-DELAY {format_time(c.trans[t].dmin)} less the time its clock may already have run)"
        msg += (f", but the best response bound any action that disables it could get is "
                f"R({best_action}) = {format_time(best)}")
        if not best < needed:
            msg += f", which is not < {format_time(needed)}"
        else:
            msg += (f" < {format_time(needed)}, and with it the plan fails elsewhere"
                    + (f": {cf.detail}" if cf.detail else ""))
        if cf.dmax is not None and best < needed and best_action is not None:
            pass
        return _finish(NoPlanReason("deadline", msg + ("" if best < needed else detail), c.describe(at_cube), name,
                                    needed, best, best_action, proved), proved)
    if cf.kind == "inappropriate":
        msg = (f"in the reachable state(s) {where}{tail}, the action {name} can take effect late, where its "
               f"precondition {c.text(c.pre[cf.transition])} is false ({c.text(at_cube)}){detail}: "
               f"an inappropriate action")
        return _finish(NoPlanReason("inappropriate", msg, c.describe(where_cube), name, proved=proved), proved)
    msg = f"in the reachable state(s) {c.text(at_cube)}{tail}, the action {name} has an outcome to failure"
    return _finish(NoPlanReason("failure-outcome", msg, c.describe(at_cube), name, proved=proved), proved)


def _finish(reason: NoPlanReason, proved: bool) -> NoPlanReason:
    if proved:
        return reason
    return NoPlanReason("budget", "the search budget ran out before a plan was found; the most specific dead end: "
                        + reason.message, reason.cube, reason.transition, reason.needed, reason.best,
                        reason.best_action, False)


# -- from nodes to rules --------------------------------------------------------------

def _expand(c: _Compiled, cube: tuple[int, ...], off: Sequence[tuple[int, ...]]) -> tuple[int, ...]:
    """Widen each feature of ``cube`` to its whole domain where that keeps it
    clear of ``off`` (espresso's EXPAND step, greedy, feature order)."""
    cur = list(cube)
    for k in range(len(cur)):
        if cur[k] == c.full[k]:
            continue
        trial = list(cur)
        trial[k] = c.full[k]
        if not any(c.meets(trial, o) for o in off):
            cur = trial
    return tuple(cur)


def _merge(cubes: list[tuple[int, ...]]) -> list[tuple[int, ...]]:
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


#: Up to this many states in reachable nodes, tests are minimized by the TAP
#: compiler's minimizer over explicit states; above, by cube expansion.
EXPLICIT_MINIMIZE = 1_000


def _states_of(cube: tuple[int, ...]) -> Iterable[tuple[int, ...]]:
    import itertools

    return itertools.product(*([j for j in range(m.bit_length()) if m >> j & 1] for m in cube))


def _expanded(c: _Compiled, cubes: Iterable[tuple[int, ...]], off: Sequence[tuple[int, ...]]) -> list[tuple[int, ...]]:
    """Cube expansion: merge, widen each cube clear of ``off``, drop the
    cubes another one contains."""
    chosen: list[tuple[int, ...]] = []
    for cube in _merge(list(cubes)):
        if any(c.within(cube, done) for done in chosen):
            continue
        wide = _expand(c, cube, off)
        chosen = [x for x in chosen if not c.within(x, wide)]
        chosen.append(wide)
    return [cube for cube in _merge(chosen) if not any(cube != other and c.within(cube, other) for other in chosen)]


def _minimized_tests(c: _Compiled, regions: dict[int, list[tuple[int, ...]]],
                     backend: str = "auto") -> dict[int, list[tuple[int, ...]]]:
    """A test per action: cubes covering its nodes, clear of every other
    reachable node (unreachable states are don't-cares).

    Candidates, the shortest kept: the TAP compiler's espresso-style
    :func:`circa_verify.synthesis.taps.minimize` over explicit states (small spaces);
    the cubes of the BDD of ``region | unreachable`` (symbolic layer), then
    expanded; plain cube expansion. Each is checked on BDDs: it covers the
    region and meets no other reachable node."""
    total = sum(c.size(cube) for cubes in regions.values() for cube in cubes)
    space = None
    try:
        from ..symbolic import make_space

        space = make_space(c.domain, backend=backend)
    except ImportError:
        space = None
    explicit = None
    if total <= EXPLICIT_MINIMIZE:
        try:
            from .taps import minimize as explicit
        except ImportError:
            explicit = None
    sizes = [len(vs) for vs in c.values]
    care = None
    if space is not None:
        care = space.union_all(_bdd(c, space, cube) for cubes in regions.values() for cube in cubes)
    tests: dict[int, list[tuple[int, ...]]] = {}
    for a, cubes in regions.items():
        if a == NOOP:
            continue
        off = [cube for b, cs in regions.items() if b != a for cube in cs]
        candidates = [_expanded(c, cubes, off)]
        if explicit is not None:
            on_states = [st for cube in cubes for st in _states_of(cube)]
            off_states = [st for cube in off for st in _states_of(cube)]
            candidates.append([tuple(cube) for cube in explicit(sizes, on_states, off_states)])
        if space is not None:
            on = space.union_all(_bdd(c, space, cube) for cube in cubes)
            loose = space.union(on, space.complement(care))
            from_bdd = [_mask_of(c, cube) for cube in space.cubes(loose)]
            candidates.append(_expanded(c, from_bdd, off))
        best = min(candidates, key=lambda cs: (len(cs), sum(_literal_count(c, x) for x in cs)))
        if space is not None:
            test = space.union_all(_bdd(c, space, cube) for cube in best)
            off_set = space.union_all(_bdd(c, space, cube) for cube in off) if off else space.empty
            if not space.subset(on, test) or not space.disjoint(test, off_set):
                raise RuntimeError(f"planner bug: the test of {c.trans[a].name} does not fit its region")
        tests[a] = sorted(best)
    return tests


def _bdd(c: _Compiled, space, cube: tuple[int, ...]):
    return space.cube({c.names[k]: frozenset(v for j, v in enumerate(c.values[k]) if m >> j & 1)
                       for k, m in enumerate(cube) if m != c.full[k]})


def _mask_of(c: _Compiled, cube) -> tuple[int, ...]:
    masks = list(c.full)
    for name, values in cube.items():
        k = c.index[name]
        masks[k] = sum(1 << c.vindex[k][v] for v in values)
    return tuple(masks)


def _literal_count(c: _Compiled, cube: tuple[int, ...]) -> int:
    return sum(1 for k, m in enumerate(cube) if m != c.full[k])


def _literals(c: _Compiled, cube: tuple[int, ...]) -> tuple[Literal, ...]:
    lits = []
    for k, m in enumerate(cube):
        if m == c.full[k]:
            continue
        allowed = frozenset(v for j, v in enumerate(c.values[k]) if m >> j & 1)
        lits.append(Literal(c.names[k], allowed, False, tuple(v for v in c.values[k] if v in allowed)))
    return tuple(lits)


def _build_plan(c: _Compiled, g: _Graph, test_time: Fraction, domain: Domain,
                backend: str = "auto") -> tuple[Plan, dict, list[int]]:
    regions: dict[int, list[tuple[int, ...]]] = {}
    for leaf in g.live_leaves():
        regions.setdefault(g.assign[leaf], []).append(g.cubes[leaf])
    tests = _minimized_tests(c, regions, backend)
    used = sorted(tests, key=lambda a: c.trans[a].name)
    rules = tuple(Rule(i, tuple(_literals(c, cube) for cube in tests[a]), c.trans[a].name) for i, a in enumerate(used))
    plan = Plan(path=os.path.join(os.path.dirname(domain.path) or ".", "synthesized.yaml"), domain=domain,
                rules=rules, schedule=Schedule(test_time=test_time, loop=tuple(range(len(rules)))))
    return plan, regions, used


# -- scheduling -------------------------------------------------------------------------

def _round_robin(c: _Compiled, used: Sequence[int], test_time: Fraction) -> dict[int, Fraction]:
    total = sum((test_time + c.trans[a].wcet for a in used), Fraction(0))
    return {a: total + test_time + c.trans[a].wcet for a in used}


def _loop_for(c: _Compiled, used: Sequence[int], test_time: Fraction, bounds: dict[int, Fraction]):
    """A loop of the rules ``used`` (in order) whose ``R_i <= bounds[a_i]``,
    or None. The scheduler builds it; round robin is tried first."""
    if not used:
        return ()
    runtimes = [test_time + c.trans[a].wcet for a in used]
    rr = tuple(range(len(used)))
    seps = max_separations(rr, runtimes)
    if all(s + r <= bounds[a] for s, r, a in zip(seps, runtimes, used)):
        return rr
    try:
        from .schedule import find_loop
    except ImportError:
        return None
    max_pers = [bounds[a] - r for a, r in zip(used, runtimes)]
    if any(m < r for m, r in zip(max_pers, runtimes)):
        return None
    result = find_loop(runtimes, max_pers, explain=False)
    return tuple(result.loop) if result.exists else None


#: The most TAPs whose loop shapes :func:`_loop_shapes` enumerates (2^k - 1 shapes).
_SHAPE_TAPS = 6
#: An abstract round that ran out of budget at a loop's bounds moves on to the
#: next loop shape with ``budget // _SHAPE_BUDGET_SHARE`` decisions (at least
#: ``_SHAPE_BUDGET_MIN``).
_SHAPE_BUDGET_SHARE = 16
_SHAPE_BUDGET_MIN = 2_000


def _loop_shapes(c: _Compiled, used: Sequence[int], test_time: Fraction) -> list[dict[int, Fraction]]:
    """Response bounds of loops in which each TAP of ``used`` appears once
    or twice per turn, its occurrences spread evenly; shortest turn first,
    round robin (all once) left out: the planner has tried it. The seed's
    Fig. 3 loop runs a TAP twice for the same reason (a tight deadline).
    Empty beyond :data:`_SHAPE_TAPS` TAPs."""
    if not 1 < len(used) <= _SHAPE_TAPS:
        return []
    runtimes = [test_time + c.trans[a].wcet for a in used]
    shapes = []
    for mask in range(1, 2 ** len(used)):
        counts = [2 if mask >> k & 1 else 1 for k in range(len(used))]
        if all(n == 2 for n in counts):
            continue  # the same separations as round robin
        # staggered phases: the twice-run TAPs spread over each half turn,
        # the once-run ones over the whole turn, so both halves weigh alike
        doubles = [k for k, n in enumerate(counts) if n == 2]
        singles = [k for k, n in enumerate(counts) if n == 1]
        slots = [(Fraction(2 * i + 1, 4 * len(doubles)) + half, 0, k)
                 for i, k in enumerate(doubles) for half in (Fraction(0), Fraction(1, 2))]
        slots += [(Fraction(2 * j + 1, 2 * len(singles)), 1, k) for j, k in enumerate(singles)]
        loop = tuple(k for _, _, k in sorted(slots))
        seps = max_separations(loop, runtimes)
        turn = sum(runtimes[k] for k in loop)
        shapes.append((turn, mask, {a: sep + r for a, sep, r in zip(used, seps, runtimes)}))
    shapes.sort(key=lambda shape: (shape[0], shape[1]))
    return [bounds for _, _, bounds in shapes]


# -- entry points ------------------------------------------------------------------------

def _verify(plan: Plan, backend: str):
    """The latency engine's verdict on ``plan`` (None when not available)."""
    try:
        from ..latency.engine import verify_latency
    except ImportError:
        verify_latency = None
    if verify_latency is not None:
        return verify_latency(plan, backend=backend), "latency"
    from ..semantics.plangraph import explicit_plan_graph
    graph = explicit_plan_graph(plan)
    from ..results import Verdict
    return Verdict("latency", graph.verified, None, dict(graph.stats)), "plangraph"


def plan_search(domain: Domain, *, concrete: bool, backend: str = "auto", budget: int = DEFAULT_BUDGET,
                test_time: Fraction = Fraction(0), seconds: float | None = None, verify: bool = True,
                planner: str = "dap", eager: bool = False) -> SynthesisResult:
    """The shared planning loop of :func:`synthesize` and the classic planner."""
    started = time.perf_counter()
    deadline = None if seconds is None else started + seconds
    c = _Compiled(domain)
    stats = SynthesisStats(planner=planner)
    bad_wcet = [c.trans[a].name for a in c.actions if not (test_time + (c.trans[a].wcet or 0)) > 0]
    if bad_wcet:
        raise ValueError(f"runtimes must be positive: action {bad_wcet[0]} has none")
    # H0: every action at its best bound (its TAP alone in the loop)
    hypothesis: dict[int, Fraction] = {a: 2 * (test_time + c.trans[a].wcet) for a in c.actions}
    assumed: set[int] = set()
    seen: list[frozenset[int]] = []
    tightened = 0
    shapes_for: frozenset[int] | None = None
    shapes: Iterator[dict[int, Fraction]] = iter(())
    round_budget = budget
    while True:
        stats.rounds += 1
        response: list[Fraction | None] = [None] * len(c.trans)
        for a in c.actions:
            response[a] = hypothesis[a]
        search = _Search(c, response, concrete=concrete, budget=round_budget, deadline=deadline, eager=eager)
        ok = search.run()
        stats.nodes_created += search.g.created
        stats.leaves_created += len(search.g.cubes)
        stats.splits += search.g.splits
        stats.backtracks += search.backtracks
        stats.decisions += search.decisions
        if not ok:
            stats.seconds = time.perf_counter() - started
            proved = not search.exhausted
            stats.dap_exhausted = search.exhausted
            why = _reason(search, response, proved)
            timed_out = deadline is not None and time.perf_counter() > deadline
            # an abstract round that ran out moves on to other loop shapes only
            # within this call's budget (the portfolio counts on it)
            budget_left = budget - stats.decisions
            if assumed and (proved or (not concrete and budget_left >= _SHAPE_BUDGET_MIN)) and not timed_out:
                # planner and scheduler in step: ask the scheduler for a loop
                # that gives the action at fault the bound the plan needs
                names = {c.trans[a].name: a for a in c.actions}
                fault = names.get(why.best_action) if why.kind == "deadline" else None
                if proved and fault in assumed and why.needed is not None and tightened < _TIGHTEN:
                    tightened += 1
                    wanted = dict(hypothesis)
                    wanted[fault] = why.needed - _GRID
                    order = sorted(assumed)
                    loop = _loop_for(c, order, test_time, wanted)
                    if loop is None:
                        # let the other TAPs run less often (twice their bound)
                        relaxed = {a: (wanted[a] if a == fault else 2 * hypothesis[a]) for a in wanted}
                        loop = _loop_for(c, order, test_time, relaxed)
                    if loop is not None:
                        runtimes = [test_time + c.trans[a].wcet for a in order]
                        seps = max_separations(loop, runtimes)
                        for a, sep, r in zip(order, seps, runtimes):
                            hypothesis[a] = sep + r
                        stats.schedule_revisions += 1
                        continue
                # the loop shapes the two revisions above do not reach: some
                # TAPs twice per turn (Puma's button rule), the others once
                key = frozenset(assumed)
                if shapes_for != key:
                    shapes_for, shapes = key, iter(_loop_shapes(c, sorted(assumed), test_time))
                fault = names.get(why.best_action)
                if fault in assumed and why.needed is not None:
                    # the shapes that give the action at fault the bound it needs first
                    pending = list(shapes)
                    pending.sort(key=lambda shape: not shape[fault] < why.needed)
                    shapes = iter(pending)
                shape = next(shapes, None)
                if shape is not None:
                    hypothesis.update(shape)
                    stats.schedule_revisions += 1
                    if not proved:
                        # abstract search that ran out at these bounds (it
                        # proves infeasibility slowly): try the next shape
                        # with a share of what is left
                        round_budget = min(budget_left, max(_SHAPE_BUDGET_MIN, budget // _SHAPE_BUDGET_SHARE))
                    continue
                bounds = ", ".join(f"R({c.trans[a].name}) = {format_time(hypothesis[a])}" for a in sorted(assumed))
                why = NoPlanReason(
                    "unschedulable",
                    f"each action alone would be fast enough, but with the TAPs the plan needs in one loop "
                    f"({bounds}) planning fails: {why.message}"
                    + (f"; the scheduler was asked {tightened} time(s) for tighter bounds"
                       if tightened else ""),
                    why.cube, why.transition, why.needed, why.best, why.best_action, False)
            return SynthesisResult(None, stats, why)
        g = search.g
        plan, regions, used = _build_plan(c, g, test_time, domain, backend)
        loop = _loop_for(c, used, test_time, hypothesis)
        if loop is None:
            key = frozenset(used) | frozenset(assumed)
            if key in seen:
                stats.seconds = time.perf_counter() - started
                return SynthesisResult(None, stats, NoPlanReason(
                    "unschedulable", "no TAP loop of the actions "
                    + ", ".join(c.trans[a].name for a in sorted(key)) + " meets the response bounds the plan needs",
                    proved=False))
            seen.append(key)
            assumed |= set(used)
            # the bounds a round-robin loop of every action used so far gives
            rr = _round_robin(c, sorted(assumed), test_time)
            hypothesis = {a: rr.get(a, hypothesis[a]) for a in c.actions}
            for a in c.actions:
                if a not in assumed:
                    hypothesis[a] = rr[next(iter(rr))] - (test_time + c.trans[next(iter(rr))].wcet) + 2 * (test_time + c.trans[a].wcet)
            continue
        plan = Plan(path=plan.path, domain=domain, rules=plan.rules,
                    schedule=Schedule(test_time=test_time, loop=loop))
        stats.plan_nodes = len(g.live_leaves())
        stats.graph_nodes = len([n for n in g.reached if g.is_leaf(n[0])])
        stats.taps = len(plan.rules or ())
        stats.reachable_states = sum(c.size(g.cubes[leaf]) for leaf in g.live_leaves())
        nodes = tuple((c.describe(g.cubes[leaf]), None if g.assign[leaf] == NOOP else c.trans[g.assign[leaf]].name)
                      for leaf in g.live_leaves())
        result = SynthesisResult(plan, stats, None, None, nodes,
                                 tuple((c.trans[a].name, hypothesis[a]) for a in used))
        stats.seconds = time.perf_counter() - started
        if verify:
            before = time.perf_counter()
            verdict, engine = _verify(plan, backend)
            stats.verify_seconds = time.perf_counter() - before
            result.verdict = verdict
            stats.verified_by = engine if verdict.verified else None
            stats.verified_reachable_states = (verdict.stats or {}).get("reachable_states")
            if not verdict.verified and concrete:
                reason = getattr(getattr(verdict, "trace", None), "reason", None)
                raise RuntimeError(f"planner bug: the synthesized plan does not verify ({engine}): "
                                   f"{getattr(reason, 'message', reason)}")
        return result


def synthesize(domain: Domain, *, backend: str = "auto", abstraction: bool = True, budget: int = DEFAULT_BUDGET,
               test_time: Fraction = Fraction(0), seconds: float | None = None, verify: bool = True) -> SynthesisResult:
    """Synthesize a controller for ``domain`` (issue 7).

    ``abstraction`` False runs the classic CIRCA planner over concrete
    states. ``budget`` bounds the decisions per round, ``seconds`` the time.
    With ``verify`` the plan is checked by the latency engine before it is
    returned (a plan it rejects is a planner bug and raises).

    >>> from circa_verify.language.grammar import parse_domain
    >>> d = parse_domain('''
    ... EVENT alert PRECONDS: ((emergency nil)) POSTCONDS: ((emergency T))
    ... TEMPORAL fail PRECONDS: ((emergency T)) POSTCONDS: ((failure T)) MIN-DELAY: 30
    ... ACTION push PRECONDS: ((emergency T)) POSTCONDS: ((emergency nil)) WORST-CASE-EXEC-TIME: 2
    ... INITIAL ((emergency nil))''', 'e.circa')
    >>> r = synthesize(d, verify=False)
    >>> [rule.action for rule in r.plan.rules]
    ['push']
    """
    if not abstraction:
        from .classic import synthesize_classic

        return synthesize_classic(domain, backend=backend, budget=budget, test_time=test_time,
                                  seconds=seconds, verify=verify)
    started = time.perf_counter()
    deadline = None if seconds is None else started + seconds
    total = _Totals()
    # DAP's refinements are heuristic (it splits where counterexamples
    # point), so it runs as a portfolio with growing budgets: DAP refining
    # ahead of the threats a no-op walks into ("eager"), the classic planner
    # over concrete states (complete: it decides, and explains, when no plan
    # exists; and where the latency model forces concrete nodes anyway, as in
    # the alarms family, it is the faster), and DAP refining only where an
    # assignment failed ("lazy"). Each round's budget is four times the last
    # one's, so the total work stays within a small factor of the best phase's.
    step = min(_FIRST_STEP, budget)
    slice_seconds = _FIRST_SLICE
    spent = 0
    result: SynthesisResult | None = None
    while True:
        last = spent + 3 * step >= budget or step >= budget
        share = budget - spent if last else step
        for phase in ("eager", "classic", "lazy"):
            left = None if deadline is None else max(0.0, deadline - time.perf_counter())
            if step > _FIRST_STEP and not (last and phase == "classic"):
                # after the first round, a round's phases also share a time
                # slice (a DAP decision on coarse nodes costs more than a
                # classic one)
                left = slice_seconds if left is None else min(left, slice_seconds)
            part = share if phase == "classic" and last else min(share, step)
            result = plan_search(domain, concrete=phase == "classic", backend=backend, budget=max(1, part),
                                 test_time=test_time, seconds=left, verify=verify, planner="dap",
                                 eager=phase == "eager")
            total.add(result.stats)
            spent += result.stats.decisions
            unverified = result.found and result.verdict is not None and not result.verdict.verified
            total.rejected += 1 if unverified else 0
            if result.found and not unverified:
                total.into(result.stats, started)
                result.stats.fallback = phase == "classic"
                result.stats.phase = phase
                return result
            # a plan the latency engine rejects would be a planner bug: never returned
            decided = phase == "classic" and not result.stats.dap_exhausted
            out_of_time = deadline is not None and time.perf_counter() >= deadline
            if decided or out_of_time:
                total.into(result.stats, started)
                result.stats.fallback = True
                result.stats.phase = phase
                return result
        if last or spent >= budget:
            total.into(result.stats, started)
            result.stats.fallback = True
            result.stats.phase = "classic"
            return result
        step *= 4
        slice_seconds *= 4


#: The first phase time slice of :func:`synthesize`'s portfolio (seconds).
_FIRST_SLICE = 0.5  # (the second round's slice is four times this)
#: The first phase budget of :func:`synthesize`'s portfolio (decisions).
_FIRST_STEP = 500


class _Totals:
    """Figures summed over the phases of :func:`synthesize`."""

    NAMES = ("nodes_created", "leaves_created", "splits", "backtracks", "decisions", "rounds", "schedule_revisions")

    def __init__(self) -> None:
        self.sums = {name: 0 for name in self.NAMES}
        self.exhausted = False
        self.verify_seconds = 0.0
        self.rejected = 0

    def add(self, stats: SynthesisStats) -> None:
        for name in self.NAMES:
            self.sums[name] += getattr(stats, name)
        self.exhausted = self.exhausted or stats.dap_exhausted
        self.verify_seconds += stats.verify_seconds

    def into(self, stats: SynthesisStats, started: float) -> None:
        for name in self.NAMES:
            setattr(stats, name, self.sums[name])
        stats.dap_exhausted = self.exhausted
        stats.verify_seconds = self.verify_seconds
        stats.rejected = self.rejected
        stats.seconds = time.perf_counter() - started - self.verify_seconds


# -- writing the plan file -------------------------------------------------------------------

def plan_yaml(plan: Plan, path: str, domain_path: str, stats: SynthesisStats | None = None) -> str:
    """The plan file text (INTERFACE.md section 2), by :mod:`circa_verify.language.planwriter`."""
    from dataclasses import replace

    from ..language.planwriter import plan_text

    header = ["synthesized by circa-verify synth"]
    if stats is not None:
        header.append(_stats_line(stats))
    placed = replace(plan, domain=replace(plan.domain, path=domain_path))
    return plan_text(placed, path, header=header)


def write_synthesized_plan(result: SynthesisResult, path: str, domain_path: str) -> str:
    """Write ``result.plan`` to ``path`` (``domain:`` relative to it) and
    return the text. Raises ValueError when there is no plan."""
    text = synthesized_plan_text(result, path, domain_path)
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(text)
    return text


def synthesized_plan_text(result: SynthesisResult, path: str, domain_path: str) -> str:
    """The plan file :func:`write_synthesized_plan` would write (nothing written)."""
    if result.plan is None:
        raise ValueError(f"no plan to write: {result.why}")
    return plan_yaml(result.plan, path, domain_path, result.stats)


def with_plan_settings(synthesized: Plan, original: Plan) -> Plan:
    """The synthesized controller and loop in the place of ``original``
    (its path, engine and certificate kept; a stated ``response`` is not
    carried over, since the loop was built for the synthesized rules)."""
    return Plan(path=original.path, domain=original.domain, rules=synthesized.rules,
                schedule=synthesized.schedule, response=(), engine=original.engine,
                certificate=original.certificate, spans=original.spans)


def _stats_line(stats: SynthesisStats) -> str:
    line = (f"{stats.planner}: {stats.nodes_created} nodes created, {stats.splits} splits, "
            f"{stats.backtracks} backtracks, {stats.plan_nodes} plan nodes, {stats.taps} TAPs, "
            f"{stats.reachable_states} states in reachable nodes, {stats.seconds:.3f} s")
    if stats.verified_reachable_states is not None:
        line += f"; {stats.verified_reachable_states} reachable states (latency engine)"
    if stats.fallback:
        line += " (DAP gave up; the classic planner over concrete states decided)"
    return line


def render_no_plan(result: SynthesisResult) -> str:
    """Why no plan exists, in words (issue 7, deliverable 4)."""
    why = result.why
    # The search prunes on partial plans, and a property test found a domain
    # where it missed a plan that exists: an exhausted search is reported as
    # "none found", never as a proof that none exists.
    head = "NO PLAN FOUND"
    text = f"{head}: {why.message if why else 'the planner found no controller'}"
    text += "\n  " + _stats_line(result.stats)
    if why is None or why.kind in LATENCY_BOUND_REASONS:
        text += ("\n  note: the planner plans against the seed's latency bounds (SEMANTICS.md section 4); "
                 "a controller that only the exact zone engine proves safe is beyond it")
    return text


#: reasons for "no plan" that rest on the latency bounds' pessimism, so a
#: controller the exact semantics proves safe may still exist
LATENCY_BOUND_REASONS = ("deadline", "unschedulable", "budget")


def no_plan_data(result: SynthesisResult) -> dict[str, Any]:
    """Why no plan was found, as JSON-ready data (``--format json``)."""
    why = result.why
    data: dict[str, Any] = {"stats": {k: (str(v) if isinstance(v, Fraction) else v)
                                      for k, v in result.stats.as_dict().items()}}
    if why is not None:
        data.update({
            "kind": why.kind,
            "message": why.message,
            "transition": why.transition,
            "state": {feature: list(values) for feature, values in why.cube},
            "needed": None if why.needed is None else str(why.needed),
            "best": None if why.best is None else str(why.best),
            "best_action": why.best_action,
            "proved": why.proved,
        })
    return data


#: Plan nodes :func:`render_synthesis` lists before it abbreviates.
_SHOWN_NODES = 40


def render_synthesis(result: SynthesisResult) -> str:
    """The planner's answer as text: the nodes and their actions, the TAPs,
    the loop and the figures; or why there is no plan."""
    if result.plan is None:
        return render_no_plan(result)
    lines = [f"PLAN FOUND: {len(result.plan.rules or ())} TAPs over {result.stats.plan_nodes} plan nodes",
             "  " + _stats_line(result.stats)]
    if result.stats.verified_by:
        lines.append(f"  re-verified by the {result.stats.verified_by} engine ({result.stats.verify_seconds:.3f} s)")
    lines.append("  nodes (reachable abstract states -> action):")
    shown = result.nodes[:_SHOWN_NODES]
    for cube, action in shown:
        text = " ".join(f"({f} {vs[0]})" if len(vs) == 1 else f"({f} (ONE-OF {' '.join(vs)}))" for f, vs in cube)
        lines.append(f"    {text or '(any state)'} -> {action or 'no-op'}")
    if len(result.nodes) > len(shown):
        lines.append(f"    ... and {len(result.nodes) - len(shown)} more")
    bounds = dict(result.response)
    lines.append("  TAPs:")
    for rule in result.plan.iter_rules():
        lines.append(f"    #{rule.index} {rule.describe_test()} -> {rule.action}"
                     + (f" (planned with R <= {format_time(bounds[rule.action])})" if rule.action in bounds else ""))
    loop = result.plan.schedule.loop
    if loop:
        lines.append("  loop: [" + ", ".join(str(i) for i in loop) + f"], test time {format_time(result.plan.schedule.test_time)}")
    return "\n".join(lines)
