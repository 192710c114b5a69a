"""The TAP compiler: minimized tests, Max-per and Runtime, a loop, a plan.

Seed, "CIRCA" (Fig. 3 and 4) and "Actions"; SEMANTICS.md sections 2 and 4.
From a verified controller :func:`compile_taps` builds the test-action pairs
the RTS runs and the loop that runs them:

1. **Tests.** The latency engine's plan graph gives the reachable states.
   For each rule, the reachable states where it is the rule that applies
   (its *region*) become a short disjunction of feature cubes that holds on
   exactly that region among the reachable states; unreachable states are
   don't-cares. The minimizer (:func:`circa_verify.synthesis.minimize.minimize`) is multi-valued,
   espresso-style: each uncovered region state is expanded into a maximal
   cube that meets no reachable state outside the region (raising whole
   features first, then single values), the cubes are made irredundant by a
   greedy cover; for small boolean encodings pyeda's espresso is run too
   (:func:`~circa_verify.synthesis.minimize.espresso_cubes`) and the shorter test kept; the result is checked
   against the state sets it came from. Regions
   are disjoint, so tests of different TAPs never hold together on a
   reachable state: the loop order cannot change what the controller does.
   A rule with an empty region needs no TAP and is dropped. Rules of the
   same action are then merged into one TAP, pair by pair, wherever the
   merged controller still verifies (the latency engine is re-run: merging
   changes episodes and ghosts).
2. **Runtime** ``r = test_time + WCET(action)`` (SEMANTICS.md section 2).
3. **Max-per** (:mod:`circa_verify.synthesis.maxper`). Every preemption the verdict relied on (each ``Bound`` of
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
   :class:`~circa_verify.language.model.Plan` and verified again by the latency
   engine; the report says so (and keeps the original loop if it failed).
   :mod:`circa_verify.reports.taps` prints the report as Fig. 3 does.
"""


from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction

from ..latency.engine import verify_latency
from ..language.model import Literal, Plan, Rule, Schedule
from ..results import Verdict
from ..semantics.bounds import max_separations, rule_runtimes, rule_timings
from ..semantics.plangraph import PlanGraph, explicit_plan_graph, iter_states_of
from ..semantics.world import World
from ..semantics.cubes import cube_literals
from .maxper import GRID, Inequality, fill_max_pers, preemption_inequalities
from .minimize import state_test
from .pinwheel import loop_is_valid
from .schedule import ScheduleResult, find_loop

__all__ = [
    "Tap",
    "TapReport",
    "compile_taps",
    "tap_plan",
    "EXPLICIT_LIMIT",
]

#: Domains with at most this many states use the explicit finest plan graph.
EXPLICIT_LIMIT = 20_000

OBJECTIVE = ("max-min fairness of Max-per/Runtime (progressive filling, exact): the smallest "
             "ratio as large as possible, then the next")


@dataclass(frozen=True)
class Tap:
    """A compiled test-action pair (seed, Fig. 3).

    ``rules``: the original rules it compiles; ``test``: cubes of literals
    (a disjunction); ``max_per`` None means no preemption depends on it;
    ``separation``: its longest separation in the loop (``response``: its
    ``R`` there, by :mod:`circa_verify.semantics.bounds`); ``states``: the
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
    response: Fraction | None = None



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


# -- reachable states and regions ----------------------------------------------------------

def _graph(plan: Plan, backend: str) -> PlanGraph:
    """The plan graph the verdict rests on: the finest explicit one for
    small domains, else the latency engine's evidence."""
    if plan.domain.state_count() <= EXPLICIT_LIMIT:
        return explicit_plan_graph(plan)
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


def _compile_test(world: World, region: set, reachable: set) -> tuple[tuple[Literal, ...], ...]:
    """The test of one region, minimized (:func:`~circa_verify.synthesis.minimize.state_test`)
    and checked against the state sets it came from."""
    sizes = [len(f.values) for f in world.features]
    features = [(f.name, f.values) for f in world.features]
    cubes = state_test(sizes, region, reachable - region)
    test = tuple(cube_literals(features, c, negations=True) for c in cubes)
    # the check against the state sets it came from
    rule = Rule(0, test, "check")
    for state in reachable:
        if rule.holds(world.decode(state)) != (state in region):
            raise RuntimeError(f"minimized test disagrees with its region at {world.describe(state)}")
    return test


def _verify(plan: Plan, backend: str) -> Verdict:
    return verify_latency(plan, backend=backend)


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
    responses = None
    if separations:
        looped = Schedule(compiled.schedule.test_time, result.loop)
        responses = [timing.response for timing in rule_timings(compiled.domain, rules, looped)]
    taps = []
    for k, rule in enumerate(rules):
        members = groups[k]
        taps.append(Tap(
            index=k, rules=tuple(members), action=rule.action, test=rule.test, runtime=runtimes[k],
            max_per=max_pers[k] if max_pers else None,
            separation=separations[k] if separations else None,
            response=responses[k] if responses else None,
            states=sum(len(regions[i]) for i in members),
            binding=binding[k] if binding else "",
        ))
    problem = ""
    if final_plan is None:
        problem = "no loop meets every Max-per" if result is None or not result.schedulable else \
            "the compiled plan did not re-verify"
    return TapReport(plan, verdict, tuple(taps), result, final_plan, final_verdict, tuple(inequalities),
                     OBJECTIVE, tuple(notes), reachable_count, problem)


def tap_plan(report: TapReport) -> Plan:
    """The compiled controller with its loop, as a plan (verified)."""
    if report.compiled is None:
        raise ValueError(report.problem or "nothing was compiled")
    return report.compiled
