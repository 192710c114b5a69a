"""A discrete-event simulation of the real-time subsystem (RTS) running a plan.

SEMANTICS.md sections 1 and 2, read as a machine rather than as an automaton:
this module does *not* reuse section 3's edges (ghost creation, ``z := y``,
episode resets). It runs the memoryless TAP loop of the seed ("Actions",
Fig. 3) against a randomized world, and ghosts and inappropriate actions
arise by themselves from the timing. It is an independent witness: every run
it shows is a run section 3 allows, so a failure seen here refutes a plan,
and a plan an exact engine verifies must never fail here.

The RTS (section 2, "one snapshot per test, one TAP at a time"):

- the loop is ``schedule.loop`` (default: each rule once, in order); at each
  position ``p`` the RTS takes a snapshot of the world, spends
  ``test_time`` testing TAP ``loop[p]``'s own test on that snapshot, and if
  the test held it executes the TAP's action, which takes a random time in
  ``(0, WORST-CASE-EXEC-TIME]`` and takes effect at its end in whatever state
  the world is in then (precondition false there: ``FAILURE``); then the
  next position follows at once. A slot therefore never takes longer than
  ``r_i = test_time + WCET``, which is what :mod:`circa_verify.semantics.bounds`
  assumes when it derives ``R_i``.
- A TAP tests its *own* test, as a real RTS does (it does not know the other
  rules). Section 2's ``rule(s)`` (first match) only differs from this where
  two rules hold in one state; with different actions that state is
  ambiguous, which the simulator reports as a violation the moment the world
  enters it; with the same action the own-test reading only makes that
  action run more often, never later than ``R`` of the first-matching rule.
- The loop starts at a random position, after a random part of the previous
  slot has elapsed (the RTS was already running when the run began).

The world (section 1): a transition clock starts when its transition becomes
enabled, keeps running across other transitions while it stays enabled, and
restarts when the transition fires. At each start the simulator draws the
transition's firing time from its distribution (:class:`Distributions`) and
cancels it if the transition becomes disabled first. Events: exponential
with mean ``event_mean``; temporals: ``MIN-DELAY`` plus an exponential (or
uniform) extra with mean ``temporal_mean``; reliable temporals: uniform in
``[MIN-DELAY, MAX-DELAY]``; with probability ``bound_probability`` a draw is
exactly at a bound, so ties (which are real, section 1) get exercised.
Simultaneous happenings are ordered at random. Outcomes are chosen uniformly.

Time is exact: every bound is an integer number of ticks of a grid at least
as fine as 1 us that divides every bound of the plan; random draws are
rounded to it. Runs are reproducible: run ``k`` of seed ``S`` uses its own
``random.Random`` seeded from ``(S, k)``.

The report types are in :mod:`circa_verify.simulator.report`, the time grid
in :mod:`circa_verify.simulator.timing`, the replay of a counterexample in
:mod:`circa_verify.simulator.replay`; :mod:`circa_verify.reports.simulation`
renders the report.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Callable, NamedTuple

from ..language.errors import InputError
from ..language.times import format_time
from ..language.model import Kind, Plan, Transition
from ..results import Reason, Trace, TraceStep
from ..semantics.budget import ResourceLimitReached, checkpoint
from ..semantics.bounds import default_loop, response_bounds, rule_runtimes
from ..semantics.world import State, World
from .report import TRANSITION_KINDS, Distributions, RuleResponse, SimulationReport
from .timing import check_simulable, check_workload, default_horizon, largest_finite_bound, plan_times, time_grid, to_ticks

__all__ = ["simulate"]


# -- the simulation context: everything fixed for a plan ------------------------------

class _Context:
    """The plan compiled to integer ticks, shared by every run."""

    def __init__(self, plan: Plan, horizon: Fraction, dist: Distributions) -> None:
        check_simulable(plan)
        self.plan = plan
        self.dist = dist
        rules = plan.rules or ()
        self.world = World(plan.domain, rules)
        self.rules = rules
        self.loop = plan.schedule.loop or default_loop(len(rules))
        self.bounds = response_bounds(plan)
        self.tick = time_grid(plan_times(plan) + [horizon])
        tick = self.tick
        self.horizon = to_ticks(horizon, tick)
        self.test_ticks = to_ticks(plan.schedule.test_time, tick)
        self.runtimes = [to_ticks(r, tick) for r in rule_runtimes(plan.domain, rules, plan.schedule.test_time)]
        self.nonvolitional: tuple[Transition, ...] = plan.domain.nonvolitional
        self.actions = [plan.domain.transition(rule.action) for rule in rules]
        self.wcet = [to_ticks(a.wcet or Fraction(0), tick) for a in self.actions]
        self.event_mean = float(dist.event_mean / tick)
        self.temporal_mean = float(dist.temporal_mean / tick)
        self.dmin = {t.name: to_ticks(t.dmin, tick) for t in self.nonvolitional}
        self.dmax = {t.name: (None if t.dmax is None else to_ticks(t.dmax, tick)) for t in self.nonvolitional}
        # INITIAL is a conjunction of literals, so the initial states are a
        # product of per-feature value sets: drawing each feature uniformly
        # from its set draws an initial state uniformly, without enumerating.
        allowed = [set(range(len(f.values))) for f in plan.domain.features]
        for k, values in self.world.compile(plan.domain.initial):
            allowed[k] &= values
        self.initial_values = [tuple(sorted(values)) for values in allowed]
        if any(not values for values in self.initial_values):
            raise InputError(f"{plan.domain.path}: no state satisfies INITIAL: nothing to simulate")
        # a full loop of failing tests: the period at which tests repeat
        self.cycle_ticks = self.test_ticks * len(self.loop)
        self._info: dict[State, _StateInfo] = {}
        self._outcomes: dict[tuple[str, State], tuple[State | None, ...]] = {}

    def info(self, state: State) -> "_StateInfo":
        """What the world and the controller make of ``state`` (memoized:
        the same few states recur across thousands of runs)."""
        found = self._info.get(state)
        if found is None:
            world = self.world
            holds = tuple(world.rule_holds(i, state) for i in range(len(self.rules)))
            region = next((i for i, held in enumerate(holds) if held), None)
            enabled = tuple(t for t in self.nonvolitional if world.enabled(t, state))
            found = _StateInfo(holds, region, world.ambiguity(state), enabled, frozenset(t.name for t in enabled),
                               tuple(world.enabled(a, state) for a in self.actions))
            self._info[state] = found
        return found

    def outcomes(self, t: Transition, state: State) -> tuple[State | None, ...]:
        key = (t.name, state)
        found = self._outcomes.get(key)
        if found is None:
            found = self._outcomes[key] = self.world.outcomes(t, state)
        return found

    def draw_initial(self, rng: random.Random) -> State:
        return tuple(rng.choice(values) for values in self.initial_values)

    def seconds(self, ticks: int) -> Fraction:
        return ticks * self.tick

    # -- random draws (rounded to the grid) --------------------------------------
    def draw(self, t: Transition, rng: random.Random) -> int:
        """The firing delay of a nonvolitional transition whose clock starts."""
        p = self.dist.bound_probability
        lo = self.dmin[t.name]
        if t.kind is Kind.EVENT:
            return int(rng.expovariate(1.0 / self.event_mean)) if self.event_mean > 0 else 0
        if t.kind is Kind.RELIABLE:
            hi = self.dmax[t.name]
            if hi is None:
                raise RuntimeError(f"internal error: the reliable temporal {t.name} has no MAX-DELAY")
            if rng.random() < p:
                return lo if rng.random() < 0.5 else hi
            return rng.randint(lo, hi)
        if rng.random() < p or self.temporal_mean <= 0:
            return lo
        if self.dist.temporal_shape == "uniform":
            return lo + rng.randint(0, int(2 * self.temporal_mean))
        return lo + int(rng.expovariate(1.0 / self.temporal_mean))

    def draw_exec(self, rule: int, rng: random.Random) -> int:
        wcet = self.wcet[rule]
        if wcet <= 1 or rng.random() < self.dist.bound_probability:
            return wcet
        return rng.randint(1, wcet)


# -- one run ------------------------------------------------------------------------

class _StateInfo(NamedTuple):
    holds: tuple[bool, ...]                 # each rule's own test
    region: int | None                      # rule(s): the first rule that holds
    ambiguous: tuple[int, int] | None
    enabled: tuple[Transition, ...]         # enabled nonvolitional transitions
    enabled_names: frozenset[str]
    action_enabled: tuple[bool, ...]        # per rule: its action's precondition

_RTS = "<rts>"
#: A run whose clock has not moved for this many happenings is Zeno.
_MAX_STALL = 100_000


@dataclass
class _Executing:
    rule: int
    snapshot: int            # when the snapshot was taken
    region: int | None       # rule(snapshot)
    left: bool = False       # the world has left that region since: a ghost


@dataclass
class _Run:
    """The record of one run: enough to rebuild its trace if it failed."""

    initial: State
    steps: list[tuple[int, str, str, State | None, tuple, str | None]] = field(default_factory=list)
    end: int = 0
    reason: Reason | None = None
    counts: dict[str, int] = field(default_factory=dict)
    tests: int = 0
    responses: dict[int, tuple[int, int]] = field(default_factory=dict)  # rule -> (worst ticks, count)


def _run(ctx: _Context, rng: random.Random, done: int) -> _Run:
    """One run; ``done`` runs before it are reported if the budget stops it."""
    state: State = ctx.draw_initial(rng)
    run = _Run(initial=state)
    now = 0
    due: dict[str, int] = {}
    since: dict[str, int] = {}
    info = ctx.info(state)
    for t in info.enabled:
        due[t.name] = ctx.draw(t, rng)
        since[t.name] = 0
    by_name = {t.name: t for t in ctx.nonvolitional}
    region = info.region
    episode = 0

    def fail(reason: Reason) -> _Run:
        run.reason = reason
        run.end = now
        return run

    if info.ambiguous is not None:
        return fail(_ambiguity_reason(ctx, info.ambiguous, state))

    n = len(ctx.loop)
    position = 0
    rts_time: int | None = None   # an empty controller never acts
    if n:
        position = rng.randrange(n)
        previous_slot = ctx.runtimes[ctx.loop[position - 1]]
        rts_time = previous_slot if rng.random() < ctx.dist.bound_probability else rng.randint(0, previous_slot)
    executing: _Executing | None = None
    failed_tests = 0   # consecutive failing tests with the world unchanged
    stalled = 0        # happenings at the current instant
    counts = run.counts

    while True:
        checkpoint(done, "runs completed")
        nearest = min(due.values()) if due else None
        if rts_time is not None and (nearest is None or rts_time < nearest):
            nearest = rts_time
        if nearest is None or nearest > ctx.horizon:
            run.end = ctx.horizon
            return run
        candidates = [name for name, when in due.items() if when == nearest]
        if rts_time == nearest:
            candidates.append(_RTS)
        pick = candidates[0] if len(candidates) == 1 else rng.choice(candidates)
        if nearest == now:
            stalled += 1
            if stalled > _MAX_STALL:
                raise InputError(f"{ctx.plan.path}: simulated time stopped at {format_time(ctx.seconds(now))}: "
                                 f"{_MAX_STALL} happenings at one instant (zero delays: a MIN-DELAY of 0 "
                                 f"with a zero temporal mean?)", hint="set a positive --temporal-mean")
        else:
            stalled = 0
        now = nearest

        if pick == _RTS and executing is None:
            # snapshot and test TAP loop[position] on it
            rule = ctx.loop[position]
            run.tests += 1
            if info.holds[rule]:
                executing = _Executing(rule, now, region)
                rts_time = now + ctx.test_ticks + ctx.draw_exec(rule, rng)
                continue
            position = (position + 1) % n
            failed_tests += 1
            rts_time = now + ctx.test_ticks
            if failed_tests >= n:
                # the world has not changed for a whole loop of failing tests:
                # they fail again until it does; skip ahead by whole loops.
                if ctx.cycle_ticks == 0 or not due:
                    rts_time = None
                else:
                    next_world = min(due.values())
                    if next_world > rts_time:
                        rts_time += (next_world - rts_time) // ctx.cycle_ticks * ctx.cycle_ticks
            continue

        if pick == _RTS:
            # the executing action takes effect now, in the world as it is now
            if executing is None:
                raise RuntimeError("internal error: the RTS acts with no action executing")
            rule = executing.rule
            action = ctx.actions[rule]
            ghost = executing.left
            kind = "ghost" if ghost else "action"
            counts[kind] = counts.get(kind, 0) + 1
            note = ("action", rule, executing.snapshot, now)
            old_region = region
            executing = None
            position = (position + 1) % n
            rts_time = now
            failed_tests = 0
            if not info.action_enabled[rule]:
                run.steps.append((now, action.name, kind, None, note, None))
                return fail(_inappropriate_reason(ctx, action, state, ghost, rule))
            successor = rng.choice(ctx.outcomes(action, state))
            run.steps.append((now, action.name, kind, successor, note, None))
            if successor is None:
                return fail(Reason("failure-outcome", f"{action.name} has the outcome failure", transition=action.name,
                                   rules=(rule,)))
            if not ghost and region is not None and ctx.rules[region].action == action.name:
                worst, count = run.responses.get(region, (0, 0))
                run.responses[region] = (max(worst, now - episode), count + 1)
            state = successor
            info = ctx.info(state)
            _move_clocks(ctx, rng, due, since, info, None, now)
            region = info.region
            if not ghost or region != old_region:
                episode = now  # the action ends the episode; a new one starts
            if info.ambiguous is not None:
                return fail(_ambiguity_reason(ctx, info.ambiguous, state))
            continue

        # a nonvolitional transition fires
        t = by_name[pick]
        counts[t.kind.value] = counts.get(t.kind.value, 0) + 1
        clock = now - since[pick]
        successor = rng.choice(ctx.outcomes(t, state))
        if successor is None:
            run.steps.append((now, t.name, t.kind.value, None, ("clock", clock, None), None))
            return fail(_failure_reason(ctx, t, clock, region, state))
        new_info = ctx.info(successor)
        new_region = new_info.region
        ghost_label = None
        became_ghost = None
        if executing is not None:
            if new_region != executing.region and not executing.left:
                executing.left = True
                became_ghost = ctx.actions[executing.rule].name
            if executing.left:
                ghost_label = ctx.actions[executing.rule].name
        run.steps.append((now, t.name, t.kind.value, successor, ("clock", clock, became_ghost), ghost_label))
        state = successor
        info = new_info
        _move_clocks(ctx, rng, due, since, info, t.name, now)
        if new_region != region:
            episode = now
        region = new_region
        failed_tests = 0
        if rts_time is None and n:
            rts_time = now
        if info.ambiguous is not None:
            return fail(_ambiguity_reason(ctx, info.ambiguous, state))


def _move_clocks(ctx: _Context, rng: random.Random, due: dict[str, int], since: dict[str, int],
                 info: _StateInfo, fired: str | None, now: int) -> None:
    """Section 1's clocks: keep running while enabled, restart on firing or
    on becoming enabled, stop when disabled."""
    enabled = info.enabled_names
    for name in [name for name in due if name not in enabled]:
        del due[name]
        del since[name]
    for t in info.enabled:
        if t.name == fired or t.name not in due:
            due[t.name] = now + ctx.draw(t, rng)
            since[t.name] = now


def _note_text(ctx: _Context, note: tuple) -> str:
    if note[0] == "action":
        _, rule, snapshot, _now = note
        return f"TAP {rule} tested a snapshot taken at {format_time(ctx.seconds(snapshot))}"
    _, clock, became_ghost = note
    text = f"clock {format_time(ctx.seconds(clock))}"
    if became_ghost:
        text += f"; {became_ghost} was executing: now a ghost"
    return text


# -- reasons ----------------------------------------------------------------------

def _ambiguity_reason(ctx: _Context, pair: tuple[int, int], state: State) -> Reason:
    a, b = pair
    ra, rb = ctx.rules[a], ctx.rules[b]
    return Reason("ambiguous",
                  f"rules {a} ({ra.action}) and {b} ({rb.action}) both hold in {ctx.world.describe(state)}",
                  rules=(a, b))


def _inappropriate_reason(ctx: _Context, action: Transition, state: State, ghost: bool, rule: int) -> Reason:
    pre = " ".join(str(lit) for lit in action.pre) or "T"
    which = "the ghost of " if ghost else ""
    return Reason("inappropriate-action",
                  f"{which}{action.name} took effect in {ctx.world.describe(state)}, where its precondition {pre} is false",
                  transition=action.name, rules=(rule,), precondition=pre)


def _failure_reason(ctx: _Context, t: Transition, clock: int, region: int | None, state: State) -> Reason:
    clock_s = ctx.seconds(clock)
    if t.dmin > 0:
        if region is None:
            who = "no rule applies"
        else:
            action = ctx.rules[region].action
            after = [s for s in ctx.world.outcomes(action, state) if s is not None]
            if after and all(ctx.world.enabled(t, s) for s in after):
                # acting would not have helped: SEMANTICS.md section 3, self-loops keep the clock
                who = (f"rule {region} ({action}) leaves {t.name} enabled, so its clock keeps running "
                       f"across the action")
            else:
                who = f"rule {region} ({action}) had not acted"
        return Reason("deadline",
                      f"{t.name} fired {format_time(clock_s)} after it became enabled, at or past its MIN-DELAY "
                      f"{format_time(t.dmin)}: {who}",
                      transition=t.name, rules=() if region is None else (region,),
                      left=clock_s, right=t.dmin, left_label=f"clock({t.name})", right_label=f"MIN-DELAY({t.name})")
    return Reason("failure-outcome", f"{t.kind} {t.name} leads to failure and nothing can preempt it",
                  transition=t.name, rules=() if region is None else (region,))


# -- building traces ------------------------------------------------------------

def _pairs(world: World, state: State | None) -> tuple[tuple[str, str], ...] | None:
    if state is None:
        return None
    return tuple(world.decode(state).items())


def _build_trace(ctx: _Context, run: _Run, engine: str = "simulate") -> Trace:
    world = ctx.world
    steps = []
    previous_time = 0
    previous_state: State = run.initial
    for when, name, kind, state, note, ghost in run.steps:
        changed: tuple[tuple[str, str, str], ...] = ()
        if state is not None:
            old = world.decode(previous_state)
            new = world.decode(state)
            changed = tuple((f, old[f], new[f]) for f in world.names if old[f] != new[f])
        steps.append(_step(ctx, name, kind, state, changed, ctx.seconds(when - previous_time), ghost,
                           f"at {format_time(ctx.seconds(when))}; {_note_text(ctx, note)}"))
        previous_time = when
        if state is not None:
            previous_state = state
    if run.reason is None:
        raise RuntimeError("internal error: a trace is built only for a failing run")
    return Trace(engine=engine, initial=_pairs(world, run.initial) or (), steps=tuple(steps), reason=run.reason,
                 initial_rule=world.rule_of(run.initial))


def _step(ctx: _Context, name: str, kind: str, state: State | None, changed, delay: Fraction,
          ghost: str | None, note: str) -> TraceStep:
    world = ctx.world
    t = ctx.plan.domain.transition(name)
    rule = None if state is None else world.rule_of(state)
    if t.volitional:
        owners = [i for i, r in enumerate(ctx.rules) if r.action == name]
        dmax = min((ctx.bounds[i] for i in owners), default=None)
        return TraceStep(name, kind, Fraction(0), dmax, _pairs(world, state), changed, delay, ghost, rule, None, note)
    return TraceStep(name, kind, t.dmin, t.dmax, _pairs(world, state), changed, delay, ghost, rule, None, note)


# -- the public entry points ------------------------------------------------------

def _distributions(plan: Plan, event_mean: Fraction | None, temporal_mean: Fraction | None,
                   temporal_shape: str, bound_probability: float) -> Distributions:
    largest = largest_finite_bound(plan)
    scale = largest if largest > 0 else Fraction(1)
    if event_mean is None:
        event_mean = scale / 4
    if temporal_mean is None:
        temporal_mean = scale / 10
    if event_mean <= 0 or temporal_mean < 0:
        raise InputError(f"the event mean must be positive and the temporal mean not negative "
                         f"(got {format_time(event_mean)} and {format_time(temporal_mean)})")
    if temporal_shape not in ("exponential", "uniform"):
        raise InputError(f"unknown temporal distribution {temporal_shape!r}", hint="use exponential or uniform")
    if not 0 <= bound_probability <= 1:
        raise InputError(f"bound_probability must lie in [0, 1], not {bound_probability}")
    return Distributions(Fraction(event_mean), Fraction(temporal_mean), temporal_shape, bound_probability)


def simulate(plan: Plan, *, runs: int, seed: int, horizon: Fraction | None = None,
             event_mean: Fraction | None = None, temporal_mean: Fraction | None = None,
             temporal_shape: str = "exponential", bound_probability: float = 0.05,
             keep_traces: int = 10, first_run: int = 0, stop_at_first: bool = False,
             progress: Callable[[int], None] | None = None) -> SimulationReport:
    """Run the plan's TAP loop ``runs`` times against a randomized world.

    Each run lasts ``horizon`` simulated seconds (default
    :func:`default_horizon`) or until the world reaches ``FAILURE`` or an
    ambiguous state. Run ``k`` (``first_run <= k < first_run + runs``) draws
    from ``random.Random`` seeded with ``(seed, k)``, so a failing run can be
    repeated alone. ``progress(done)`` is called now and then with the number
    of runs done. ``stop_at_first`` ends at the first failing run.
    """
    if runs <= 0:
        raise InputError(f"runs must be positive, not {runs}")
    if horizon is None:
        horizon = default_horizon(plan) if plan.rules is not None else Fraction(1)
    if horizon <= 0:
        raise InputError(f"the horizon must be positive, not {format_time(horizon)}")
    check_workload(plan, runs, horizon)
    dist = _distributions(plan, event_mean, temporal_mean, temporal_shape, bound_probability)
    ctx = _Context(plan, horizon, dist)
    counts = {kind: 0 for kind in TRANSITION_KINDS}
    reasons: dict[str, int] = {}
    tests = 0
    total_time = 0
    failing: list[int] = []
    traces: list[Trace] = []
    worst: dict[int, tuple[int, int]] = {}
    every = max(1, runs // 100)
    done = 0
    try:
        for k in range(first_run, first_run + runs):
            rng = random.Random(f"circa-verify/simulate/{seed}/{k}")
            run = _run(ctx, rng, done)
            done += 1
            total_time += run.end
            tests += run.tests
            for kind, count in run.counts.items():
                counts[kind] = counts.get(kind, 0) + count
            for rule, (ticks, count) in run.responses.items():
                best, seen = worst.get(rule, (0, 0))
                worst[rule] = (max(best, ticks), seen + count)
            if run.reason is not None:
                failing.append(k)
                reasons[run.reason.kind] = reasons.get(run.reason.kind, 0) + 1
                if len(traces) < keep_traces:
                    traces.append(_build_trace(ctx, run))
            if progress is not None and (done % every == 0 or done == runs):
                progress(done)
            if stop_at_first and failing:
                break
    except ResourceLimitReached as stop:
        # what the completed runs showed: a failure seen is a real run (SEMANTICS.md section 3)
        showed = (f"{len(failing):,} failing (first: run {failing[0]})" if failing else "no failure seen")
        stop.progress = f"{done:,} of {runs:,} runs completed, {showed}"
        raise
    responses = tuple(
        RuleResponse(i, rule.action, ctx.bounds[i],
                     ctx.seconds(worst[i][0]) if i in worst else None, worst.get(i, (0, 0))[1])
        for i, rule in enumerate(ctx.rules))
    return SimulationReport(
        plan_path=plan.path, runs=done, seed=seed, horizon=horizon, tick=ctx.tick,
        simulated_time=ctx.seconds(total_time), transitions=tuple(counts.items()), tests=tests,
        responses=responses, failures=len(failing), failing_runs=tuple(failing), traces=tuple(traces),
        distributions=dist, reasons=tuple(sorted(reasons.items())), plan=plan)

