"""Replay of a counterexample in the simulated world (SEMANTICS.md sections 1 and 2).

A zone-engine counterexample (a :class:`~circa_verify.results.Trace` with
exact delays, read from trace JSON by
:func:`circa_verify.language.trace_json.trace_from_data`) is driven step by
step through the world of :mod:`circa_verify.simulator.engine`, with this
module's own clocks, to show the failure happen (or say which step the world
cannot take). It does not reuse section 3's edges: it is an independent
witness, as the simulator is.
"""

from __future__ import annotations

from fractions import Fraction

from ..language.errors import InputError
from ..language.times import format_time
from ..language.model import Plan
from ..results import Trace, TraceStep
from ..semantics.bounds import response_bounds, rule_timings
from ..semantics.world import State, World
from .report import TRANSITION_KINDS, ReplayCheck, RuleResponse, SimulationReport
from .timing import check_simulable, plan_times, time_grid

__all__ = ["replay_trace"]


def replay_trace(plan: Plan, trace: Trace, source: str = "the trace") -> SimulationReport:
    """Drive the simulated world along ``trace`` (its delays are real) and
    show the failure happen.

    Each step is checked in the world of SEMANTICS.md sections 1 and 2, with
    this module's own clocks: a nonvolitional transition must be enabled with
    its clock at least MIN-DELAY, no reliable temporal may be overdue, an
    action must be the current rule's and land within ``R`` of its episode
    (a ghost: within ``R`` of the episode it was started in, and only after
    the world left that rule's states), and the step's outcome must be one
    the transition has. The report counts one failure iff every step was
    possible and the world ended in ``FAILURE`` or an ambiguous state.
    """
    check_simulable(plan)
    rules = plan.rules or ()
    world = World(plan.domain, rules)
    bounds = response_bounds(plan)
    checks: list[ReplayCheck] = []
    counts = {kind: 0 for kind in TRANSITION_KINDS}
    responses: dict[int, tuple[Fraction, int]] = {}

    def state_of(pairs: tuple[tuple[str, str], ...]) -> State:
        try:
            values = {name: value for name, value in pairs}
            return world.encode({name: values[name] for name in world.names})
        except KeyError as error:
            missing = error.args[0] if error.args else "?"
            raise InputError(f"{source}: the state {dict(pairs)} does not fit {plan.domain.path}: {missing} is missing "
                             f"from it or unknown to the domain",
                             hint="replay a counterexample of this plan's domain (check --plan names the plan)") from None

    state: State | None = state_of(trace.initial)
    now = Fraction(0)
    ok = True
    if not world.satisfies(state, world.compile(plan.domain.initial)):
        ok = False
        checks.append(ReplayCheck(0, "start", now, False, f"{world.describe(state)} is not an initial state"))
    else:
        checks.append(ReplayCheck(0, "start", now, True, f"initial state {world.describe(state)}"))
    since: dict[str, Fraction] = {t.name: now for t in plan.domain.nonvolitional if world.enabled(t, state)}
    region = world.rule_of(state)
    episode = now
    ghost: tuple[int, Fraction] | None = None  # (rule, its episode start)
    longest: dict[int, Fraction] = {}          # the longest episode per rule
    reached = False
    reason = trace.reason
    steps_out: list[TraceStep] = []
    if world.ambiguity(state) is not None:
        reached = True
    for number, step in enumerate(trace.steps, 1):
        if not ok or reached:
            break
        if step.delay is None:
            ok = False
            checks.append(ReplayCheck(number, step.transition, now, False,
                                      "the step has no delay: only a zone-engine trace (exact delays) can be replayed"))
            break
        if step.delay < 0:
            ok = False
            checks.append(ReplayCheck(number, step.transition, now, False, f"negative delay {step.delay}"))
            break
        now += step.delay
        if state is None:
            raise RuntimeError("internal error: the replay went on past FAILURE")
        problems = []
        if region is not None:
            longest[region] = max(longest.get(region, Fraction(0)), now - episode)
        for t in world.enabled_reliable(state):
            if t.dmax is not None and now - since[t.name] > t.dmax:
                problems.append(f"{t.name} is overdue (clock {format_time(now - since[t.name])} > MAX-DELAY {format_time(t.dmax)})")
        if region is not None and now - episode > bounds[region]:
            problems.append(f"rule {region}'s response bound is exceeded (episode {format_time(now - episode)} > R {format_time(bounds[region])})")
        if ghost is not None and now - ghost[1] > bounds[ghost[0]]:
            problems.append(f"the ghost of rule {ghost[0]} is overdue")
        try:
            t = plan.domain.transition(step.transition)
        except KeyError:
            ok = False
            checks.append(ReplayCheck(number, step.transition, now, False, f"{plan.domain.path} has no transition {step.transition}"))
            break
        is_ghost = step.kind == "ghost"
        if t.volitional:
            if is_ghost:
                if ghost is None or rules[ghost[0]].action != t.name:
                    problems.append(f"no ghost of {t.name} is pending")
            elif ghost is not None:
                problems.append(f"a ghost of {rules[ghost[0]].action} is pending: no other action can run")
            elif region is None or rules[region].action != t.name:
                current = "no rule applies" if region is None else f"the current action is {rules[region].action}"
                problems.append(f"{t.name} is not the current action ({current})")
        else:
            if not world.enabled(t, state):
                problems.append(f"{t.name} is not enabled in {world.describe(state)}")
            elif now - since[t.name] < t.dmin:
                problems.append(f"{t.name}'s clock is {format_time(now - since[t.name])} < MIN-DELAY {format_time(t.dmin)}")
        # the successor: the trace's state must be one of the outcomes
        candidates = world.outcomes(t, state)
        if t.volitional and not world.enabled(t, state):
            candidates = (None,)
        wanted = None if step.state is None else state_of(step.state)
        if wanted not in candidates:
            problems.append(f"{world.describe(wanted)} is not an outcome of {t.name} in {world.describe(state)}")
        clock_text = ""
        if not t.volitional:
            clock_text = f"clock {format_time(now - since.get(t.name, now))}, MIN-DELAY {format_time(t.dmin)}"
        elif is_ghost and ghost is not None:
            clock_text = f"{format_time(now - ghost[1])} after its episode began, R {format_time(bounds[ghost[0]])}"
        elif region is not None:
            clock_text = f"{format_time(now - episode)} into the episode, R {format_time(bounds[region])}"
        if problems:
            ok = False
            checks.append(ReplayCheck(number, t.name, now, False, "; ".join(problems)))
            break
        checks.append(ReplayCheck(number, t.name, now, True, clock_text or "possible"))
        kind = "ghost" if is_ghost else t.kind.value
        counts[kind] = counts.get(kind, 0) + 1
        old_region = region
        steps_out.append(step)
        if wanted is None:
            reached = True
            state = None
            break
        if t.volitional and not is_ghost and region is not None:
            worst, count = responses.get(region, (Fraction(0), 0))
            responses[region] = (max(worst, now - episode), count + 1)
        for u in plan.domain.nonvolitional:
            if not world.enabled(u, wanted):
                since.pop(u.name, None)
            elif u.name == t.name or u.name not in since:
                since[u.name] = now
        state = wanted
        region = world.rule_of(state)
        if is_ghost:
            ghost = None
            if region != old_region:
                episode = now
        elif t.volitional:
            episode = now
        else:
            if region != old_region:
                if ghost is None and old_region is not None and step.ghost:
                    ghost = (old_region, episode)   # the action in flight lands later
                episode = now
        if world.ambiguity(state) is not None:
            reached = True
    if ok and not reached and len(steps_out) == len(trace.steps):
        checks.append(ReplayCheck(len(trace.steps), "end", now, False,
                                  f"the trace ends in {world.describe(state)}: no failure reached"))
    if ok:
        loop_bounds = [t.response for t in rule_timings(plan.domain, rules, plan.schedule, None)]
        for i, duration in sorted(longest.items()):
            if duration > loop_bounds[i]:
                checks.append(ReplayCheck(len(trace.steps), "note", now, True,
                                          f"rule {i} ({rules[i].action}) waits {format_time(duration)} in this run: "
                                          f"allowed by its stated R = {format_time(bounds[i])}, though its TAP loop "
                                          f"alone responds within {format_time(loop_bounds[i])}"))
    failed = ok and reached
    out_trace = Trace("simulate-replay", trace.initial, tuple(steps_out), reason, trace.initial_rule) if failed else None
    rr = tuple(RuleResponse(i, r.action, bounds[i], responses[i][0] if i in responses else None,
                            responses.get(i, (0, 0))[1]) for i, r in enumerate(rules))
    return SimulationReport(
        plan_path=plan.path, runs=1, seed=None, horizon=now, tick=time_grid(plan_times(plan)), simulated_time=now,
        transitions=tuple(counts.items()), tests=0, responses=rr, failures=1 if failed else 0,
        failing_runs=(0,) if failed else (), traces=(out_trace,) if out_trace else (), distributions=None,
        reasons=((reason.kind, 1),) if failed else (), replay=tuple(checks), replay_source=trace.engine, plan=plan)

