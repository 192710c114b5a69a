"""The symbolic phase of the planner: actions assigned to regions (issue 15).

Seed, "Dynamic Abstraction Planning" (counterexamples drive the refinement)
and "Actions"; SEMANTICS.md sections 2 and 4. The plan graph is the finest
one, held as BDD node sets by the latency engine itself
(:class:`~circa_verify.latency.loop.Loop` and
:func:`~circa_verify.latency.timed.least_fixpoint`: reachability, enabling
predecessors and ``L_min`` by the thresholds technique); this module never
re-derives a definition of section 4, it reads the fixpoint's sets.

The search keeps an ordered list of rules whose tests are disjoint regions
(rule ``k``'s test excludes every earlier test, so no reachable state is
ambiguous, SEMANTICS.md section 2). Each step computes the least plan graph
of the rules so far and reads off its **threats**: the reached nodes from
which a nonvolitional transition to FAILURE is not preempted, as one set per
transition. For the first threat (domain order) whose nodes lie where no
rule applies, the region that needs an action is the threat's precondition
outside every rule; an action is *helpful* there when it is enabled on part
of it and every outcome leaves the threat's precondition. The rule
``pre(threat) & pre(action) & no earlier rule`` is appended, its test
written as the region's cubes (:meth:`~circa_verify.symbolic.space.SymbolicSpace.cubes`,
``NOT`` where one value is excluded, as Fig. 3 writes them). When the plan
graph shows a threat inside a rule's own region, an inappropriate action or
a ghost landing where its action is disabled, the last assignment is undone
and the next helpful action tried (backtracking, as DAP does).

On the alarms family the threats are ``alarm-k-missed`` and the rules come
out as "alarm k on and every lower alarm not on -> answer-k": ``n`` rules,
one cube each, the controller the family ships with, found in ``n`` fixpoint
computations over ``3**n`` states that are never enumerated.

The phase is incomplete (one-step helpful actions, a round-robin loop): when
it gives up, the portfolio's other phases answer (:mod:`.planner`), and every
plan it returns is re-verified by the latency engine there.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from fractions import Fraction

from ..language.model import Domain, Plan, Rule, Schedule, Transition
from ..latency.loop import GHOST, Loop
from ..latency.timed import least_fixpoint
from ..semantics.cubes import cube_literals

__all__ = ["SymbolicSearch", "SymbolicOutcome", "symbolic_plan", "SYMBOLIC_STEPS"]

#: Fixpoint computations the symbolic phase may make (its budget), per rule
#: the domain could need: one per action, a few times over for backtracking.
SYMBOLIC_STEPS = 4
#: Most cubes one rule's test may have (a region the cubes cannot say briefly
#: is not the structure this phase is for).
MAX_TEST_CUBES = 64


@dataclass(frozen=True)
class RegionRule:
    """One assignment of the search: the test as cubes (feature -> allowed
    values, disjoint from every earlier rule's) and the action; ``threat``
    is the transition whose counterexample made it."""

    cubes: tuple[tuple[tuple[str, frozenset[str]], ...], ...]
    action: str
    threat: str


@dataclass
class SymbolicOutcome:
    """The symbolic phase's answer: ``plan`` (None when it gave up),
    ``why`` it gave up, and its figures."""

    plan: Plan | None
    why: str = ""
    #: fixpoint computations (one per candidate rule list)
    steps: int = 0
    backtracks: int = 0
    #: reached nodes ``(state, ghost)`` and world states of the last plan graph
    reached_nodes: int = 0
    reached_states: int = 0
    seconds: float = 0.0
    rules: tuple[RegionRule, ...] = field(default=())


def _rules(domain: Domain, assigned: list[RegionRule]) -> tuple[Rule, ...]:
    features = [(f.name, f.values) for f in domain.features]
    out = []
    for index, rule in enumerate(assigned):
        test = []
        for cube in rule.cubes:
            allowed = dict(cube)
            masks = [sum(1 << j for j, v in enumerate(values) if v in allowed.get(name, values))
                     for name, values in features]
            test.append(cube_literals(features, masks, negations=True))
        out.append(Rule(index, tuple(test), rule.action))
    return tuple(out)


def region_plan(domain: Domain, assigned: list[RegionRule], test_time: Fraction) -> Plan:
    """The plan of the rules so far: their order is the priority, the loop a
    round robin of every rule once."""
    rules = _rules(domain, assigned)
    return Plan(path=os.path.join(os.path.dirname(domain.path) or ".", "synthesized.yaml"), domain=domain,
                rules=rules, schedule=Schedule(test_time=test_time, loop=tuple(range(len(rules)))))


class SymbolicSearch:
    """Depth-first search over region assignments (the module docstring)."""

    def __init__(self, domain: Domain, *, backend: str = "auto", test_time: Fraction = Fraction(0),
                 seconds: float | None = None, steps: int | None = None) -> None:
        self.domain = domain
        self.backend = backend
        self.test_time = test_time
        self.deadline = None if seconds is None else time.perf_counter() + seconds
        self.budget = steps if steps is not None else SYMBOLIC_STEPS * max(1, len(domain.actions)) + 4
        self.steps = 0
        self.backtracks = 0
        self.reached_nodes = 0
        self.reached_states = 0

    def run(self) -> SymbolicOutcome:
        started = time.perf_counter()
        bad_wcet = [a.name for a in self.domain.actions if not (self.test_time + (a.wcet or 0)) > 0]
        if bad_wcet:
            raise ValueError(f"runtimes must be positive: action {bad_wcet[0]} has none")
        assigned: list[RegionRule] = []
        # one entry per rule: the alternatives not tried yet for it
        pending: list[list[RegionRule]] = []
        why = ""
        while True:
            if self.steps >= self.budget:
                why = f"the symbolic phase used its budget of {self.budget} fixpoint computations"
                break
            if self.deadline is not None and time.perf_counter() > self.deadline:
                why = "the symbolic phase ran out of time"
                break
            self.steps += 1
            verdict, choices = self._step(assigned)
            if verdict == "verified":
                return SymbolicOutcome(region_plan(self.domain, assigned, self.test_time), "", self.steps,
                                       self.backtracks, self.reached_nodes, self.reached_states,
                                       time.perf_counter() - started, tuple(assigned))
            if choices:
                assigned.append(choices[0])
                pending.append(choices[1:])
                continue
            why = verdict
            # a dead end: undo the latest assignment that has an alternative
            while pending and not pending[-1]:
                pending.pop()
                assigned.pop()
            if not pending:
                break
            self.backtracks += 1
            assigned[-1] = pending[-1].pop(0)
        return SymbolicOutcome(None, why, self.steps, self.backtracks, self.reached_nodes, self.reached_states,
                               time.perf_counter() - started)

    def _step(self, assigned: list[RegionRule]) -> tuple[str, list[RegionRule]]:
        """The least plan graph of ``assigned``: ``("verified", [])``, or why
        not and the rules that may be appended to remove its first threat."""
        plan = region_plan(self.domain, assigned, self.test_time)
        loop = Loop(plan, self.backend)
        sp = loop.space
        fix = least_fixpoint(loop)
        self.reached_nodes = sp.count(fix.reached)
        self.reached_states = sp.count(sp.image(fix.reached, {GHOST: "none"}))
        if not sp.is_empty(sp.intersect(fix.reached, loop.ambiguous)):
            return "a reached state is ambiguous", []
        threats: dict[str, object] = {}
        for arc in loop.arcs(fix.reached, fix.unpreempted):
            if not arc.failure or sp.is_empty(arc.source):
                continue
            if arc.via.volitional:
                return f"action {arc.transition} can take effect where it is not enabled", []
            held = threats.get(arc.transition, sp.empty)
            threats[arc.transition] = sp.union(held, arc.source)
        if not threats:
            return "verified", []
        for t in self.domain.nonvolitional:
            nodes = threats.get(t.name)
            if nodes is None:
                continue
            # where no rule applies; a threat inside a rule's region may only
            # be the echo of those (L_min sums over enabling predecessors)
            need = sp.intersect(sp.forget(nodes, [GHOST]), loop.norule)
            if sp.is_empty(need):
                continue
            choices = self._helpful(loop, t, need)
            if not choices:
                return f"no action helps against {t.name} where it threatens", []
            return f"{t.name} threatens", choices
        first = next(t for t in self.domain.nonvolitional if t.name in threats)
        return (f"{first.name} is not preempted inside the region of a rule "
                f"(the rule's action is too slow or does not help there)"), []

    def _helpful(self, loop: Loop, threat: Transition, need) -> list[RegionRule]:
        """The rules that remove part of ``need`` (where ``threat`` fires and
        no rule applies): an action enabled on part of it, every outcome of
        which leaves ``pre(threat)``; the region is ``pre(threat) &
        pre(action)`` outside every rule. Those covering all of ``need``
        first, then the rest, each in domain order."""
        sp = loop.space
        whole, partial = [], []
        for action in self.domain.actions:
            part = sp.intersect(need, loop.pre[action.name])
            if sp.is_empty(part):
                continue
            if any(o.failure or not sp.disjoint(sp.image(part, o.as_dict()), loop.pre[threat.name])
                   for o in action.outcomes):
                continue
            region = sp.forget(sp.intersect(sp.intersect(loop.pre[threat.name], loop.pre[action.name]),
                                            loop.norule), [GHOST])
            cubes = sp.cubes(region)
            if not cubes or len(cubes) > MAX_TEST_CUBES:
                continue
            rule = RegionRule(tuple(tuple((name, frozenset(values)) for name, values in cube.items()
                                          if name != GHOST) for cube in cubes), action.name, threat.name)
            (whole if sp.subset(need, part) else partial).append(rule)
        return whole + partial


def symbolic_plan(domain: Domain, *, backend: str = "auto", test_time: Fraction = Fraction(0),
                  seconds: float | None = None, steps: int | None = None) -> SymbolicOutcome:
    """Plan ``domain`` by assigning actions to regions of its finest plan
    graph (the module docstring); ``plan`` is None when the phase gives up
    (``why``). The plan is not re-verified here: :func:`.planner.synthesize` does.

    >>> from circa_verify.language.families import alarms_domain_only, alarms_min_whole_deadline
    >>> from circa_verify.language.grammar import parse_domain
    >>> d = parse_domain(alarms_domain_only(3, alarms_min_whole_deadline(3))[0], 'alarms-3.circa')
    >>> out = symbolic_plan(d)
    >>> for rule in out.plan.rules:
    ...     print(rule.action, rule.describe_test())
    answer-1 (alarm-1 on)
    answer-2 (AND (NOT (alarm-1 on)) (alarm-2 on))
    answer-3 (AND (NOT (alarm-1 on)) (NOT (alarm-2 on)) (alarm-3 on))
    >>> out.steps, out.backtracks
    (4, 0)
    """
    return SymbolicSearch(domain, backend=backend, test_time=test_time, seconds=seconds, steps=steps).run()
