"""The refinement search of DAP and the classic planner.

Seed, "Dynamic Abstraction Planning" and "DAP Technique" (Fig. 4 and 5);
SEMANTICS.md section 4. Depth first over the reachable unassigned nodes of
an :class:`~circa_verify.synthesis.graph.AbstractPlanGraph`, in creation
order. Alternatives at a node, best first: actions that disable the most
threats, then gain the most goal literals (GOALS counted on the images),
then the shortest WCET; no-op; then splits, ranked by what the
counterexamples name: the precondition of the transition that could not be
preempted, of the action the node needs, the features changed by
transitions looping inside the node. A conflict names its features; when it
lies in an *earlier* node, the search jumps back there and refines that
node. Otherwise backtracking is conflict-directed: each conflict rests on
the decisions that reached its node and lowered its ``L_min`` (parent
pointers and relaxation sources), and a dead end jumps to the latest of
them; a dead end resting on no decision proves there is no plan.

``concrete`` True is the classic CIRCA planner (Musliner, Durfee & Shin
1995): one node per reachable state, no splits. With ``toward`` (world
state -> fewest transitions to the goal region, :mod:`.goals`), the goal
ranks actions instead of the goal literals one step away: those that bring
the goal closer come first (after those that disable more threats), and
each one's conflict is kept in ``goal_conflicts`` (why it failed).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable, Iterable, Mapping, Sequence

from ..language.times import format_time
from ..semantics.budget import checkpoint
from ..semantics.cubes import NOOP, CompiledDomain
from .graph import ACT_ARC, GHOST_ARC, NV_ARC, AbstractPlanGraph, Conflict

__all__ = ["RefinementSearch", "DeadEnd"]

#: a debugging hook: a callable taking one line per search decision
_TRACE: Callable[[str], None] | None = None


@dataclass
class DeadEnd:
    """A leaf where every alternative failed: the conflicts, in the order tried."""

    leaf_cube: tuple[int, ...]
    conflicts: list[tuple[int | None, Conflict | None, tuple[int, ...]]]  # (alternative action, conflict, its cube)
    order: int
    reached_by: str = ""


class RefinementSearch:
    """Depth-first refinement search over a :class:`AbstractPlanGraph`."""

    def __init__(self, c: CompiledDomain, response: Sequence[Fraction | None], *, concrete: bool,
                 budget: int, deadline: float | None, eager: bool = False,
                 toward: Mapping[tuple[int, ...], int] | None = None) -> None:
        self.c = c
        self.g = AbstractPlanGraph(c, response, concrete)
        self.concrete = concrete
        self.budget = budget
        self.deadline = deadline
        self.decisions = 0
        self.backtracks = 0
        self.dead_ends: list[DeadEnd] = []
        self.exhausted = False
        self.start_conflict: Conflict | None = None
        #: refine no-threat nodes that walk into threats before trying no-op
        self.eager = eager
        #: goal-directed (concrete states only): distance to the goal per state
        self.toward = toward
        #: per leaf, the actions that bring the goal closer there
        self.goal_moves: dict[int, set[int]] = {}
        #: (state cube, action toward the goal, its conflict, the conflict's node cube), in the order met
        self.goal_conflicts: list[tuple[tuple[int, ...], int, Conflict, tuple[int, ...]]] = []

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
        far = len(self.toward) + 1 if self.toward is not None else 0  # beyond every distance
        closer: set[int] = set()
        for a in c.actions:
            if not c.within(cube, c.pre[a]) or None in c.effects[a]:
                continue
            images = [c.image(cube, a, e) for e in c.effects[a]]
            disables = sum(1 for t in timed_threats if not any(c.meets(img, c.pre[t]) for img in images))
            if self.toward is not None:
                # goal-directed: the distance to the goal gained (positive: closer) by
                # some outcome
                gain = self.toward.get(cube, far) - min(self.toward.get(img, far) for img in images)
                if gain > 0:
                    closer.add(a)
            else:
                gain = min(c.goal_count(img) for img in images) - here
            useful = 1 if c.post_features[a] & relevant else 0
            stays = sum(1 for img in images if c.meets(img, cube))
            actions.append(((-disables, -gain, -useful, stays, c.trans[a].wcet, c.trans[a].name), a))
        actions.sort()
        if self.toward is not None:
            self.goal_moves[leaf] = closer
        if timed_threats:
            ordered = [("act", a) for _, a in actions] + [("act", NOOP)]
            first = [("act", a) for key, a in actions if key[0] < 0][:1]
        else:
            gaining = [("act", a) for key, a in actions if key[1] < 0]
            useful = [("act", a) for key, a in actions if key[1] >= 0 and key[2] < 0] if ahead and (self.eager or self.concrete) else []
            if self.toward is not None:
                # goal-directed: an action that takes the goal further away comes after no-op
                useful = [("act", a) for key, a in actions if key[1] == 0 and ("act", a) in useful]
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

    def named_features(self, conflict: Conflict, leaf: int) -> set[int]:
        """Features a conflict points at, free in ``leaf``: the precondition
        of the transition not preempted (or of the action at fault)."""
        c = self.c
        cube = self.g.cubes[leaf]
        out = set()
        if conflict.transition is not None:
            out |= c.pre_features[conflict.transition]
            out |= c.post_features[conflict.transition]
        return {k for k in out if cube[k] & (cube[k] - 1)}

    def spurious_arcs(self, conflict: Conflict) -> list[tuple[int, set[int], int]]:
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
            if kind == NV_ARC and not c.within(cube, c.pre[t]):
                free = {k for k in c.pre_features[t] if cube[k] & (cube[k] - 1)}
                if free:
                    out.append((src[0], free, t))
            node = src
        return out

    def detail(self, conflict: Conflict) -> str:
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
            if kind == NV_ARC and c.trans[t].dmin > 0:
                return (f"reached from {where} by the {c.trans[t].kind} {name}, not preempted there: "
                        f"D_max = {format_time(g.dmax(src))} is not < L_min({name}) = {format_time(g.lmin(t, src))}")
            what = {NV_ARC: f"the {c.trans[t].kind} {name}", ACT_ARC: f"the action {name}", GHOST_ARC: f"the late action {name}"}[kind]
            return f"reached from {where} by {what}"
        return ""

    def _note_goal_conflict(self, stack: list[list], conflict: Conflict, cube: tuple[int, ...], depth: int) -> None:
        """Keep ``conflict`` if it rests on a decision for an action toward
        the goal (that decision, or one it made reachable, failed)."""
        for d in sorted(self.g.culprits(conflict) | {depth}):
            if 0 <= d < len(stack):
                leaf, alts, index = stack[d][0], stack[d][1], stack[d][2]
                kind, value = alts[index - 1]
                if kind == "act" and value in self.goal_moves.get(leaf, ()):
                    self.goal_conflicts.append((self.g.cubes[leaf], value, conflict, cube))

    # -- the loop -------------------------------------------------------------------
    def run(self) -> bool:
        g = self.g
        try:
            g.start()
        except Conflict as conflict:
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
                conflict = Conflict("event", node, event)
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
                    checkpoint(self.decisions, "planner decisions (synth)")
                    try:
                        if kind == "act":
                            g.assign_action(leaf, value)
                        else:
                            g.split(leaf, value)
                        success = True
                        if _TRACE:
                            _TRACE(f"{depth} {self.c.text(g.cubes[leaf])}: {self._alt_text(kind, value)} ok")
                        break
                    except Conflict as conflict:
                        if _TRACE:
                            _TRACE(f"{depth} {self.c.text(g.cubes[leaf])}: {self._alt_text(kind, value)} -> {conflict.kind} "
                                   f"{self.c.trans[conflict.transition].name if conflict.transition is not None else ''} at "
                                   f"{self.c.text(g.cubes[conflict.node[0]])} ghost={conflict.node[1]} D={conflict.dmax} L={conflict.lmin}"
                                   f" culprits={sorted(g.culprits(conflict) - {depth})}")
                        cset |= g.culprits(conflict) - {depth}
                        cube = g.cubes[conflict.node[0]]
                        conflict.detail = self.detail(conflict)
                        if self.toward is not None:
                            self._note_goal_conflict(stack, conflict, cube, depth)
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
                self.dead_ends.append(DeadEnd(g.cubes[leaf], conflicts, len(self.dead_ends),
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

