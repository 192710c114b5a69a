"""The planner: synthesize a safe controller (issue 7).

Seed, "Dynamic Abstraction Planning", "DAP Technique" (Fig. 4 and 5) and
"Actions"; SEMANTICS.md sections 2 and 4. The planner begins with every
non-failure state in one abstract node, assigns to each reachable node an
action necessarily enabled there (or no-op), and splits a node by one
feature where no assignment works. The pieces: the cube algebra
(:mod:`~circa_verify.semantics.cubes`), the incremental plan graph
(:mod:`~circa_verify.synthesis.graph`), the refinement search
(:mod:`~circa_verify.synthesis.search`), why no plan exists
(:mod:`~circa_verify.synthesis.explain`), the tests
(:mod:`~circa_verify.synthesis.minimize`) and the loops
(:mod:`~circa_verify.synthesis.loops`). This module runs them.

**The classic planner** (:func:`synthesize_classic`, ``circa-verify synth
--no-abstraction``; seed, "DAP Technique": "the original CIRCA planner
assigned these actions working forward from a set of start states",
Musliner, Durfee & Shin 1995): the same search with one node per reachable
world state. It is complete over memoryless controllers with one TAP per
action: when it fails within its budget in the first round (each action at
its best response bound, ``2 r``), no plan exists for any TAP loop, and the
reason names the state.

**Portfolio** (:func:`synthesize`): DAP refining ahead of the threats a
no-op walks into ("eager"), the classic planner over concrete states
(complete: it decides and explains when no plan exists), DAP refining only
where an assignment failed ("lazy"), with budgets growing four-fold per
round. When the first eager round fails (the structure is in the timing,
not in the features: the alarms family), the symbolic phase
(:mod:`~circa_verify.synthesis.symbolic`: actions assigned to BDD regions of
the latency engine's finest plan graph; issue 15) is tried once, at most
:data:`SYMBOLIC_SECONDS`, before the classic planner; a plan of it that the
latency engine does not verify is never returned. ``stats.phase`` says
which answered.

**Planner and scheduler in step** (seed, "Actions"; :func:`plan_search`):
the search plans against assumed response bounds ``H``: first each action's
best bound (``2 r``, its TAP alone in the loop), then the round-robin
bounds of the TAPs the last plan used, until the plan's TAPs have a loop
meeting the bounds it assumed (smaller ``R`` never removes a preemption, so
the plan stays safe; the latency engine re-verifies it). When planning
fails at a loop's bounds because one action is too slow, the scheduler
(:func:`circa_verify.synthesis.schedule.find_loop`) is asked for a loop
giving that action the bound the preemption needs (the others kept, else
allowed twice their bound) and planning is redone. When that does not help
either, loops that run some TAPs twice per turn and the others once are
tried, shortest turn first
(:func:`circa_verify.synthesis.loops.loop_shapes`; Fig. 3's loop is uneven
for the same reason). If the best bounds admit no plan, no loop can, and
the reason says why (:class:`~circa_verify.synthesis.explain.NoPlanReason`).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Iterator

from ..language.times import format_time
from ..latency.engine import verify_latency
from ..language.model import Domain, Plan, Rule, Schedule
from ..semantics.cubes import NOOP, CompiledDomain
from ..results import GoalReport
from .explain import NoPlanReason, no_plan_reason
from .goals import GOAL_SECONDS, GOAL_STATE_LIMIT, goal_distances, goal_rank, goal_reason
from .graph import AbstractPlanGraph
from .loops import alone_response, loop_meeting, loop_responses, loop_shapes, round_robin_responses
from .minimize import plan_tests
from .search import RefinementSearch
from .symbolic import symbolic_plan
from ..semantics.bounds import response_bounds

__all__ = [
    "NoPlanReason",
    "SynthesisStats",
    "SynthesisResult",
    "synthesize",
    "synthesize_classic",
    "plan_search",
    "build_plan",
    "with_plan_settings",
    "toward_goal",
    "DEFAULT_BUDGET",
]

#: Schedule revisions (a tighter bound for the action at fault) per planning run.
_TIGHTEN = 8
#: The time grid of revised bounds: 1 us below the bound a preemption needs.
_GRID = Fraction(1, 10**6)
#: Decisions (alternatives tried) the search may make per planning round.
DEFAULT_BUDGET = 200_000
#: An abstract round that ran out of budget at a loop's bounds moves on to the
#: next loop shape with ``budget // SHAPE_BUDGET_SHARE`` decisions (at least
#: ``SHAPE_BUDGET_MIN``).
SHAPE_BUDGET_SHARE = 16
SHAPE_BUDGET_MIN = 2_000


# -- results ----------------------------------------------------------------------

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
    #: seconds of the goal-directed search (run when the goal is not reachable
    #: under the first safe plan; not in ``seconds``)
    goal_seconds: float = 0.0
    #: fixpoint computations of the symbolic phase (issue 15; 0: not run)
    symbolic_steps: int = 0
    #: seconds of the symbolic phase (in ``seconds``)
    symbolic_seconds: float = 0.0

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
    #: goal reachability under ``plan`` (the latency engine's; None without GOALS)
    goals: GoalReport | None = None
    #: when the goal is not reachable under ``plan``: why (issue 12, item 7)
    goal_reason: str = ""
    #: the goal-directed search's conflicts: (state cube, action, Conflict)
    goal_conflicts: tuple = ()

    @property
    def found(self) -> bool:
        return self.plan is not None


# -- from nodes to rules --------------------------------------------------------------

def build_plan(c: CompiledDomain, g: AbstractPlanGraph, test_time: Fraction, domain: Domain,
               backend: str = "auto") -> tuple[Plan, dict, list[int]]:
    """The plan of a finished search: one rule per action used, its test
    covering the action's reachable nodes, rules in the round robin."""
    regions: dict[int, list[tuple[int, ...]]] = {}
    for leaf in g.live_leaves():
        regions.setdefault(g.assign[leaf], []).append(g.cubes[leaf])
    tests = plan_tests(c, regions, backend)
    used = sorted(tests, key=lambda a: c.trans[a].name)
    rules = tuple(Rule(i, tuple(c.literals(cube) for cube in tests[a]), c.trans[a].name) for i, a in enumerate(used))
    plan = Plan(path=os.path.join(os.path.dirname(domain.path) or ".", "synthesized.yaml"), domain=domain,
                rules=rules, schedule=Schedule(test_time=test_time, loop=tuple(range(len(rules)))))
    return plan, regions, used

# -- the planning loop ---------------------------------------------------------------------

def _verify(plan: Plan, backend: str):
    """The latency engine's verdict on ``plan``, and the engine's name."""
    return verify_latency(plan, backend=backend), "latency"


def plan_search(domain: Domain, *, concrete: bool, backend: str = "auto", budget: int = DEFAULT_BUDGET,
                test_time: Fraction = Fraction(0), seconds: float | None = None, verify: bool = True,
                planner: str = "dap", eager: bool = False, toward=None) -> SynthesisResult:
    """The shared planning loop of :func:`synthesize` and the classic planner
    (``toward``: goal distances, :func:`circa_verify.synthesis.goals.goal_distances`)."""
    started = time.perf_counter()
    deadline = None if seconds is None else started + seconds
    c = CompiledDomain(domain)
    stats = SynthesisStats(planner=planner)
    bad_wcet = [c.trans[a].name for a in c.actions if not (test_time + (c.trans[a].wcet or 0)) > 0]
    if bad_wcet:
        raise ValueError(f"runtimes must be positive: action {bad_wcet[0]} has none")
    # H0: every action at its best bound (its TAP alone in the loop)
    hypothesis: dict[int, Fraction] = {a: alone_response(c, a, test_time) for a in c.actions}
    assumed: set[int] = set()
    seen: list[frozenset[int]] = []
    tightened = 0
    shapes_for: frozenset[int] | None = None
    shapes: Iterator[dict[int, Fraction]] = iter(())
    round_budget = budget
    goal_conflicts: list = []
    while True:
        stats.rounds += 1
        response: list[Fraction | None] = [None] * len(c.trans)
        for a in c.actions:
            response[a] = hypothesis[a]
        search = RefinementSearch(c, response, concrete=concrete, budget=round_budget, deadline=deadline, eager=eager,
                                  toward=toward)
        ok = search.run()
        goal_conflicts.extend(search.goal_conflicts)
        stats.nodes_created += search.g.created
        stats.leaves_created += len(search.g.cubes)
        stats.splits += search.g.splits
        stats.backtracks += search.backtracks
        stats.decisions += search.decisions
        if not ok:
            stats.seconds = time.perf_counter() - started
            proved = not search.exhausted
            stats.dap_exhausted = search.exhausted
            why = no_plan_reason(search, response, proved)
            timed_out = deadline is not None and time.perf_counter() > deadline
            # an abstract round that ran out moves on to other loop shapes only
            # within this call's budget (the portfolio counts on it)
            budget_left = budget - stats.decisions
            if assumed and (proved or (not concrete and budget_left >= SHAPE_BUDGET_MIN)) and not timed_out:
                # planner and scheduler in step: ask the scheduler for a loop
                # that gives the action at fault the bound the plan needs
                names = {c.trans[a].name: a for a in c.actions}
                fault = names.get(why.best_action) if why.kind == "deadline" else None
                if proved and fault in assumed and why.needed is not None and tightened < _TIGHTEN:
                    tightened += 1
                    wanted = dict(hypothesis)
                    wanted[fault] = why.needed - _GRID
                    order = sorted(assumed)
                    loop = loop_meeting(c, order, test_time, wanted)
                    if loop is None:
                        # let the other TAPs run less often (twice their bound)
                        relaxed = {a: (wanted[a] if a == fault else 2 * hypothesis[a]) for a in wanted}
                        loop = loop_meeting(c, order, test_time, relaxed)
                    if loop is not None:
                        hypothesis.update(loop_responses(c, order, test_time, loop))
                        stats.schedule_revisions += 1
                        continue
                # the loop shapes the two revisions above do not reach: some
                # TAPs twice per turn (Puma's button rule), the others once
                key = frozenset(assumed)
                if shapes_for != key:
                    shapes_for, shapes = key, iter(loop_shapes(c, sorted(assumed), test_time))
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
                        round_budget = min(budget_left, max(SHAPE_BUDGET_MIN, budget // SHAPE_BUDGET_SHARE))
                    continue
                bounds = ", ".join(f"R({c.trans[a].name}) = {format_time(hypothesis[a])}" for a in sorted(assumed))
                why = NoPlanReason(
                    "unschedulable",
                    f"each action alone would be fast enough, but with the TAPs the plan needs in one loop "
                    f"({bounds}) planning fails: {why.message}"
                    + (f"; the scheduler was asked {tightened} time(s) for tighter bounds"
                       if tightened else ""),
                    why.cube, why.transition, why.needed, why.best, why.best_action, False)
            return SynthesisResult(None, stats, why, goal_conflicts=tuple(goal_conflicts))
        g = search.g
        plan, regions, used = build_plan(c, g, test_time, domain, backend)
        loop = loop_meeting(c, used, test_time, hypothesis)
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
            # (an action not used yet: as if it joined that round robin)
            order = sorted(assumed)
            rr = round_robin_responses(c, order, test_time)
            hypothesis = {a: rr[a] if a in rr else round_robin_responses(c, order + [a], test_time)[a]
                          for a in c.actions}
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
                                 tuple((c.trans[a].name, hypothesis[a]) for a in used),
                                 goal_conflicts=tuple(goal_conflicts))
        stats.seconds = time.perf_counter() - started
        if verify:
            before = time.perf_counter()
            verdict, engine = _verify(plan, backend)
            stats.verify_seconds = time.perf_counter() - before
            result.verdict = verdict
            result.goals = verdict.goals
            stats.verified_by = engine if verdict.verified else None
            stats.verified_reachable_states = (verdict.stats or {}).get("reachable_states")
            if not verdict.verified and concrete:
                reason = getattr(getattr(verdict, "trace", None), "reason", None)
                raise RuntimeError(f"planner bug: the synthesized plan does not verify ({engine}): "
                                   f"{getattr(reason, 'message', reason)}")
        return result


def synthesize(domain: Domain, *, backend: str = "auto", abstraction: bool = True, budget: int = DEFAULT_BUDGET,
               test_time: Fraction = Fraction(0), seconds: float | None = None, verify: bool = True,
               symbolic: bool = True) -> SynthesisResult:
    """Synthesize a controller for ``domain`` (issue 7), preferring one
    under which the goal is reachable (:func:`toward_goal`).

    ``abstraction`` False runs the classic CIRCA planner over concrete
    states. ``budget`` bounds the decisions per round, ``seconds`` the time.
    With ``verify`` the plan is checked by the latency engine before it is
    returned (a plan it rejects is a planner bug and raises), and for a
    domain with GOALS the result's ``goals`` says whether the goal is
    reachable under it (``goal_reason``: why not). ``symbolic`` False
    leaves the symbolic phase out of the portfolio (as it was before issue 15).
    """
    result = _safe_plan(domain, backend=backend, abstraction=abstraction, budget=budget, test_time=test_time,
                        seconds=seconds, verify=verify, symbolic=symbolic)
    if not (verify and domain.goals and result.found):
        return result
    return toward_goal(domain, result, backend=backend, budget=budget, test_time=test_time, seconds=seconds)


def toward_goal(domain: Domain, result: SynthesisResult, *, backend: str = "auto", budget: int = DEFAULT_BUDGET,
                test_time: Fraction = Fraction(0), seconds: float | None = None) -> SynthesisResult:
    """``result`` if the goal is reachable under its plan; else the plan of
    a goal-directed search over concrete states (:mod:`.goals`) when it
    ranks higher (:func:`~.goals.goal_rank`), with ``goal_reason`` saying
    why the goal stays unreachable when it does."""
    if result.goals is None or result.goals.reachable:
        return result
    c = CompiledDomain(domain)
    distances = goal_distances(c)
    if distances is None:
        result.goal_reason = (f"the goal-directed search was not run: the domain has {domain.state_count()} world "
                              f"states, over its limit of {GOAL_STATE_LIMIT}")
        return result
    if not any(c.within(state, c.initial) for state in distances):
        result.goal_reason = "no run of the domain reaches the goal from an initial state, whatever the controller does"
        return result
    started = time.perf_counter()
    limit = GOAL_SECONDS if seconds is None else min(seconds, GOAL_SECONDS)
    directed = plan_search(domain, concrete=True, backend=backend, budget=budget, test_time=test_time,
                           seconds=limit, verify=True, planner=result.stats.planner, toward=distances)
    chosen = result
    if directed.found and directed.verdict is not None and directed.verdict.verified and \
            goal_rank(directed.goals, directed.plan.rules) > goal_rank(result.goals, result.plan.rules):
        chosen = directed
        chosen.stats.phase = "goal"
    chosen.stats.goal_seconds = time.perf_counter() - started
    if chosen.goals is not None and not chosen.goals.reachable:
        chosen.goal_reason = goal_reason(c, directed.goal_conflicts, distances)
        if not directed.found and directed.stats.dap_exhausted:
            chosen.goal_reason = (f"the goal-directed search ran out of its budget ({limit:g} s or "
                                  f"{budget} decisions) before a safe plan; " + chosen.goal_reason)
    return chosen


def _safe_plan(domain: Domain, *, backend: str, abstraction: bool, budget: int, test_time: Fraction,
               seconds: float | None, verify: bool, symbolic: bool = True) -> SynthesisResult:
    """The portfolio of :func:`synthesize` (a safe plan, goals aside).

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
    >>> r = synthesize(d, abstraction=False, verify=False)
    >>> r.stats.planner, [rule.action for rule in r.plan.rules], r.stats.plan_nodes
    ('classic', ['push'], 2)
    """
    if not abstraction:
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
    symbolic_tried = not symbolic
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
            if phase == "eager" and not symbolic_tried and not result.found:
                symbolic_tried = True
                # DAP's first round failed: the structure is in the timing,
                # not in the features; the symbolic phase is tried once
                answer = _symbolic_phase(domain, backend, test_time, deadline, verify, total)
                if answer is not None:
                    total.into(answer.stats, started)
                    answer.stats.phase = "symbolic"
                    return answer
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


def _symbolic_phase(domain: Domain, backend: str, test_time: Fraction, deadline: float | None, verify: bool,
                    total: "_Totals") -> SynthesisResult | None:
    """The symbolic phase of the portfolio (:mod:`.symbolic`, issue 15): its
    plan, re-verified by the latency engine (with ``verify``), or None when
    it gave up or its plan did not verify (then never returned)."""
    left = None if deadline is None else max(0.0, deadline - time.perf_counter())
    limit = SYMBOLIC_SECONDS if left is None else min(left, SYMBOLIC_SECONDS)
    outcome = symbolic_plan(domain, backend=backend, test_time=test_time, seconds=limit)
    total.symbolic_steps += outcome.steps
    total.symbolic_seconds += outcome.seconds
    total.sums["backtracks"] += outcome.backtracks
    if outcome.plan is None:
        return None
    plan = outcome.plan
    stats = SynthesisStats(planner="dap", taps=len(plan.rules or ()), rounds=1, symbolic_steps=outcome.steps,
                           symbolic_seconds=outcome.seconds, plan_nodes=len(outcome.rules) + 1,
                           backtracks=outcome.backtracks, reachable_states=outcome.reached_states)
    nodes = tuple((tuple((name, tuple(v for f in domain.features if f.name == name for v in f.values
                                      if v in values)) for name, values in cube), rule.action)
                  for rule in outcome.rules for cube in rule.cubes)
    bounds = response_bounds(plan)
    response = tuple(dict.fromkeys((rule.action, bounds[rule.index]) for rule in plan.rules))
    result = SynthesisResult(plan, stats, None, None, nodes, response)
    if verify:
        before = time.perf_counter()
        verdict, engine = _verify(plan, backend)
        stats.verify_seconds = time.perf_counter() - before
        total.verify_seconds += stats.verify_seconds
        if not verdict.verified:
            total.rejected += 1
            return None
        result.verdict, result.goals = verdict, verdict.goals
        stats.verified_by = engine
        stats.verified_reachable_states = (verdict.stats or {}).get("reachable_states")
    return result


#: Seconds the symbolic phase of :func:`synthesize`'s portfolio may take at most.
SYMBOLIC_SECONDS = 30.0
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
        self.symbolic_steps = 0
        self.symbolic_seconds = 0.0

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
        stats.symbolic_steps = self.symbolic_steps
        stats.symbolic_seconds = self.symbolic_seconds
        stats.seconds = time.perf_counter() - started - self.verify_seconds



def synthesize_classic(domain: Domain, *, backend: str = "auto", budget: int = DEFAULT_BUDGET,
                       test_time: Fraction = Fraction(0), seconds: float | None = None,
                       verify: bool = True) -> SynthesisResult:
    """Plan over concrete states (the ``--no-abstraction`` baseline; the
    module docstring; :func:`synthesize` with ``abstraction`` False)."""
    return plan_search(domain, concrete=True, backend=backend, budget=budget, test_time=test_time,
                       seconds=seconds, verify=verify, planner="classic")


def with_plan_settings(synthesized: Plan, original: Plan) -> Plan:
    """The synthesized controller and loop in the place of ``original``
    (its path, engine and certificate kept; a stated ``response`` is not
    carried over, since the loop was built for the synthesized rules)."""
    return Plan(path=original.path, domain=original.domain, rules=synthesized.rules,
                schedule=synthesized.schedule, response=(), engine=original.engine,
                certificate=original.certificate, spans=original.spans)
