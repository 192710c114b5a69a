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
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable, Mapping, NamedTuple, Sequence

from ..semantics.bounds import default_loop, response_bounds, rule_runtimes, rule_timings
from ..language.errors import InputError
from ..model import Kind, Plan, Transition
from ..results import REASON_KINDS, Reason, Trace, TraceStep
from ..language.times import format_time
from ..semantics.world import State, World

__all__ = [
    "Distributions",
    "RuleResponse",
    "ReplayCheck",
    "SimulationReport",
    "simulate",
    "default_horizon",
    "largest_finite_bound",
    "replay",
    "replay_trace",
    "trace_from_json",
    "render_simulation",
    "format_trace",
]

#: The coarsest time grid the simulator draws on (1 us).
BASE_TICK = Fraction(1, 1_000_000)
_KINDS = ("event", "temporal", "reliable-temporal", "action", "ghost")


@dataclass(frozen=True)
class Distributions:
    """How the randomized world and RTS draw their delays (all settable).

    ``event_mean``: mean of an event's exponential delay after it becomes
    enabled. ``temporal_mean``: mean extra delay of a temporal after its
    MIN-DELAY; ``temporal_shape`` ``"exponential"`` or ``"uniform"`` (on
    ``[0, 2 * temporal_mean]``). Reliable temporals are uniform in their
    bounds, action execution times uniform in ``(0, WCET]``.
    ``bound_probability``: chance that a draw is exactly at a bound
    (a temporal's MIN-DELAY, either bound of a reliable temporal, an action's
    WCET, the previous slot's full length at the start).
    """

    event_mean: Fraction
    temporal_mean: Fraction
    temporal_shape: str = "exponential"
    bound_probability: float = 0.05

    def describe(self) -> str:
        shape = "exponential" if self.temporal_shape == "exponential" else f"uniform on [0, {format_time(2 * self.temporal_mean)}]"
        return (f"events: exponential, mean {format_time(self.event_mean)}; "
                f"temporals: MIN-DELAY + {shape} extra, mean {format_time(self.temporal_mean)}; "
                f"reliable temporals: uniform in [MIN-DELAY, MAX-DELAY]; actions: uniform in (0, WCET]; "
                f"exactly at a bound with probability {self.bound_probability:g}")


@dataclass(frozen=True)
class RuleResponse:
    """The worst observed response of one TAP against its bound ``R``.

    A response is the time from the start of an episode of the rule
    (SEMANTICS.md section 2) to its action taking effect, the world having
    stayed in the rule's states all along. ``worst`` is None when no response
    was observed. ``exceeded``: a response longer than ``R`` was seen (only
    possible when the plan states an ``R`` below what its loop delivers).
    """

    rule: int
    action: str
    bound: Fraction
    worst: Fraction | None
    count: int

    @property
    def exceeded(self) -> bool:
        return self.worst is not None and self.worst > self.bound


@dataclass(frozen=True)
class ReplayCheck:
    """One step of a replay: what the simulated world checked, and whether
    the step was possible there."""

    step: int
    transition: str
    time: Fraction
    ok: bool
    message: str


@dataclass(frozen=True)
class SimulationReport:
    """What a simulation (or a replay) saw.

    ``traces`` holds the first failing runs (at most ``keep_traces`` of
    them) as :class:`~circa_verify.results.Trace` objects with
    ``engine="simulate"``, ``failing_runs`` the index of every failing run.
    """

    plan_path: str
    runs: int
    seed: int | None
    horizon: Fraction
    tick: Fraction
    simulated_time: Fraction
    transitions: tuple[tuple[str, int], ...]
    tests: int
    responses: tuple[RuleResponse, ...]
    failures: int
    failing_runs: tuple[int, ...]
    traces: tuple[Trace, ...]
    distributions: Distributions | None
    reasons: tuple[tuple[str, int], ...] = ()
    replay: tuple[ReplayCheck, ...] | None = None
    replay_source: str | None = None
    plan: Plan | None = field(default=None, compare=False, repr=False)

    @property
    def failed(self) -> bool:
        return self.failures > 0

    def transition_count(self, kind: str) -> int:
        return dict(self.transitions).get(kind, 0)


# -- time grid and defaults ------------------------------------------------------

def _plan_times(plan: Plan) -> list[Fraction]:
    times: list[Fraction] = [plan.schedule.test_time]
    for t in plan.domain.transitions:
        for value in (t.min_delay, t.max_delay, t.wcet):
            if value is not None:
                times.append(value)
    times.extend(value for _, value in plan.response)
    if plan.rules:
        times.extend(response_bounds(plan))
    return times


def largest_finite_bound(plan: Plan) -> Fraction:
    """The largest finite delay bound of the domain and plan: MIN-DELAY,
    MAX-DELAY, WCET, test time and every response bound ``R``."""
    return max(_plan_times(plan), default=Fraction(0))


def default_horizon(plan: Plan) -> Fraction:
    """Three times :func:`largest_finite_bound` (1 s if every bound is 0)."""
    largest = largest_finite_bound(plan)
    return 3 * largest if largest > 0 else Fraction(1)


def _grid(values: Sequence[Fraction]) -> Fraction:
    denominator = BASE_TICK.denominator
    for value in values:
        denominator = denominator * value.denominator // math.gcd(denominator, value.denominator)
    return Fraction(1, denominator)


def _ticks(value: Fraction, tick: Fraction) -> int:
    scaled = value / tick
    if scaled.denominator != 1:
        raise ValueError(f"{value} is not on the grid {tick}")
    return scaled.numerator


def _check_plan(plan: Plan) -> None:
    if plan.rules is None:
        raise InputError(f"{plan.path} has no controller to simulate", hint="run 'circa-verify synth' first")
    runtimes = rule_runtimes(plan.domain, plan.rules, plan.schedule.test_time)
    for rule, runtime in zip(plan.rules, runtimes):
        if runtime <= 0:
            raise InputError(f"rule {rule.index} ({rule.action}) has runtime 0: the loop would stop time")


# -- the simulation context: everything fixed for a plan ------------------------------

class _Context:
    """The plan compiled to integer ticks, shared by every run."""

    def __init__(self, plan: Plan, horizon: Fraction, dist: Distributions) -> None:
        _check_plan(plan)
        self.plan = plan
        self.dist = dist
        rules = plan.rules or ()
        self.world = World(plan.domain, rules)
        self.rules = rules
        self.loop = plan.schedule.loop or default_loop(len(rules))
        self.bounds = response_bounds(plan)
        self.tick = _grid(_plan_times(plan) + [horizon])
        tick = self.tick
        self.horizon = _ticks(horizon, tick)
        self.test_ticks = _ticks(plan.schedule.test_time, tick)
        self.runtimes = [_ticks(r, tick) for r in rule_runtimes(plan.domain, rules, plan.schedule.test_time)]
        self.nonvolitional: tuple[Transition, ...] = plan.domain.nonvolitional
        self.actions = [plan.domain.transition(rule.action) for rule in rules]
        self.wcet = [_ticks(a.wcet or Fraction(0), tick) for a in self.actions]
        self.event_mean = float(dist.event_mean / tick)
        self.temporal_mean = float(dist.temporal_mean / tick)
        self.dmin = {t.name: _ticks(t.dmin, tick) for t in self.nonvolitional}
        self.dmax = {t.name: (None if t.dmax is None else _ticks(t.dmax, tick)) for t in self.nonvolitional}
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
            assert hi is not None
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


def _run(ctx: _Context, rng: random.Random) -> _Run:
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
            assert executing is not None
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
    assert run.reason is not None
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
    dist = _distributions(plan, event_mean, temporal_mean, temporal_shape, bound_probability)
    ctx = _Context(plan, horizon, dist)
    counts = {kind: 0 for kind in _KINDS}
    reasons: dict[str, int] = {}
    tests = 0
    total_time = 0
    failing: list[int] = []
    traces: list[Trace] = []
    worst: dict[int, tuple[int, int]] = {}
    every = max(1, runs // 100)
    done = 0
    for k in range(first_run, first_run + runs):
        rng = random.Random(f"circa-verify/simulate/{seed}/{k}")
        run = _run(ctx, rng)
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
    responses = tuple(
        RuleResponse(i, rule.action, ctx.bounds[i],
                     ctx.seconds(worst[i][0]) if i in worst else None, worst.get(i, (0, 0))[1])
        for i, rule in enumerate(ctx.rules))
    return SimulationReport(
        plan_path=plan.path, runs=done, seed=seed, horizon=horizon, tick=ctx.tick,
        simulated_time=ctx.seconds(total_time), transitions=tuple(counts.items()), tests=tests,
        responses=responses, failures=len(failing), failing_runs=tuple(failing), traces=tuple(traces),
        distributions=dist, reasons=tuple(sorted(reasons.items())), plan=plan)


# -- replay of a counterexample ----------------------------------------------------

def trace_from_json(data: Mapping[str, Any]) -> Trace:
    """A :class:`~circa_verify.results.Trace` from the JSON the renderer
    writes (``circa-verify --format json``): either the verdict object (with
    a ``trace`` member) or the trace itself. Times are exact decimal strings
    or numbers; ``null`` is infinity."""
    if not isinstance(data, Mapping):
        raise InputError("the replay file is not a JSON object")
    body: Any = data
    for key in ("trace", "counterexample"):
        if isinstance(body, Mapping) and isinstance(body.get(key), Mapping):
            body = body[key]
    if isinstance(body, Mapping) and isinstance(body.get("verdicts"), list) and body["verdicts"]:
        return trace_from_json(body["verdicts"][0])
    if isinstance(body, Mapping) and isinstance(body.get("results"), list) and body["results"]:
        return trace_from_json(body["results"][0])
    if not isinstance(body, Mapping) or not isinstance(body.get("steps"), list):
        raise InputError("the replay file has no counterexample trace (no 'steps' list)",
                         hint="write one with: circa-verify PLAN.yaml --engine zone --format json > TRACE.json")
    steps = []
    for number, item in enumerate(body["steps"], 1):
        if not isinstance(item, Mapping) or "transition" not in item:
            raise InputError(f"step {number} of the replay file has no transition")
        steps.append(TraceStep(
            transition=str(item["transition"]),
            kind=str(item.get("kind", "")),
            dmin=_json_time(item.get("dmin"), number),
            dmax=_json_time(item.get("dmax"), number),
            state=_json_state(item.get("state", item.get("after"))),
            changed=tuple(_json_changed(item.get("changed", ()))),
            delay=_json_time(item.get("delay"), number),
            ghost=item.get("ghost") if isinstance(item.get("ghost"), str) else None,
            rule=item.get("rule") if isinstance(item.get("rule"), int) else None,
            note=str(item.get("note", "") or ""),
        ))
    reason_data = body.get("reason") if isinstance(body.get("reason"), Mapping) else {}
    kind = str(reason_data.get("kind", "failure-outcome"))
    if kind not in REASON_KINDS:
        kind = "failure-outcome"
    rules = reason_data.get("rules") or ()
    reason = Reason(
        kind, str(reason_data.get("message", "") or ""),
        transition=reason_data.get("transition") if isinstance(reason_data.get("transition"), str) else None,
        rules=tuple(r for r in rules if isinstance(r, int)) if isinstance(rules, list) else (),
        left=_json_time(reason_data.get("left"), 0) if reason_data.get("left") is not None else None,
        right=_json_time(reason_data.get("right"), 0) if reason_data.get("right") is not None else None,
        left_label=str(reason_data.get("left_label") or ""),
        right_label=str(reason_data.get("right_label") or ""),
        precondition=reason_data.get("precondition") if isinstance(reason_data.get("precondition"), str) else None)
    return Trace(engine=str(body.get("engine", data.get("engine", "zone"))),
                 initial=_json_state(body.get("initial")) or (), steps=tuple(steps), reason=reason,
                 initial_rule=body.get("initial_rule") if isinstance(body.get("initial_rule"), int) else None)


def _json_time(value: Any, number: int) -> Fraction | None:
    if value is None or value == "inf":
        return None
    if isinstance(value, bool):
        raise InputError(f"step {number}: {value!r} is not a time")
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        return Fraction(str(value))
    if isinstance(value, Mapping):  # {"num": .., "den": ..} or {"seconds": ".."}
        if "num" in value and "den" in value:
            return Fraction(int(value["num"]), int(value["den"]))
        if "seconds" in value:
            return _json_time(value["seconds"], number)
    if isinstance(value, str):
        from ..language.times import parse_time_text

        text = value.strip().replace(" ", "")
        try:
            if "/" in text:
                return Fraction(text)
            return parse_time_text(text)
        except (ValueError, ZeroDivisionError):
            pass
    raise InputError(f"step {number}: {value!r} is not a time")


def _json_state(value: Any) -> tuple[tuple[str, str], ...] | None:
    if value is None or value == "FAILURE":
        return None
    if isinstance(value, Mapping):
        return tuple((str(k), str(v)) for k, v in value.items())
    if isinstance(value, list):
        return tuple((str(k), str(v)) for k, v in value)
    raise InputError(f"{value!r} is not a state")


def _json_changed(value: Any):
    if isinstance(value, Mapping):
        for feature, change in value.items():
            if isinstance(change, Mapping):
                yield (str(feature), str(change.get("old", change.get("from"))), str(change.get("new", change.get("to"))))
            elif isinstance(change, (list, tuple)) and len(change) == 2:
                yield (str(feature), str(change[0]), str(change[1]))
        return
    for item in value or ():
        if isinstance(item, Mapping):
            yield (str(item.get("feature")), str(item.get("old", item.get("from"))), str(item.get("new", item.get("to"))))
        elif isinstance(item, (list, tuple)) and len(item) == 3:
            yield tuple(str(x) for x in item)


def replay(plan: Plan, trace_json: Mapping[str, Any]) -> SimulationReport:
    """Drive the simulated world along a counterexample read from the JSON of
    ``circa-verify --engine zone --format json``; see :func:`replay_trace`."""
    return replay_trace(plan, trace_from_json(trace_json))


def replay_trace(plan: Plan, trace: Trace) -> SimulationReport:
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
    _check_plan(plan)
    rules = plan.rules or ()
    world = World(plan.domain, rules)
    bounds = response_bounds(plan)
    checks: list[ReplayCheck] = []
    counts = {kind: 0 for kind in _KINDS}
    responses: dict[int, tuple[Fraction, int]] = {}

    def state_of(pairs: tuple[tuple[str, str], ...]) -> State:
        try:
            values = {name: value for name, value in pairs}
            return world.encode({name: values[name] for name in world.names})
        except KeyError as error:
            missing = error.args[0] if error.args else "?"
            raise InputError(f"the trace's state {dict(pairs)} does not fit {plan.domain.path}: {missing} is missing "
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
        assert state is not None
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
        plan_path=plan.path, runs=1, seed=None, horizon=now, tick=_grid(_plan_times(plan)), simulated_time=now,
        transitions=tuple(counts.items()), tests=0, responses=rr, failures=1 if failed else 0,
        failing_runs=(0,) if failed else (), traces=(out_trace,) if out_trace else (), distributions=None,
        reasons=((reason.kind, 1),) if failed else (), replay=tuple(checks), replay_source=trace.engine, plan=plan)


# -- the summary ----------------------------------------------------------------------

def _table(rows: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(row[c]) for row in rows) for c in range(len(rows[0]))]
    lines = []
    for k, row in enumerate(rows):
        lines.append(("  " + "  ".join(cell.ljust(widths[c]) if c == 0 else cell.rjust(widths[c])
                                       for c, cell in enumerate(row))).rstrip())
        if k == 0:
            lines.append(("  " + "  ".join("-" * w for w in widths)).rstrip())
    return lines


def simulation_data(report: SimulationReport) -> dict:
    """The report as JSON-ready data (``--format json``): the summary, the
    worst response per TAP, and each kept failing run as the verifier's
    trace JSON (times exact strings)."""
    from ..reports.text import trace_to_data

    data = {
        "plan": report.plan_path,
        "runs": report.runs,
        "seed": report.seed,
        "horizon": str(report.horizon),
        "simulated_time": str(report.simulated_time),
        "tests": report.tests,
        "transitions": dict(report.transitions),
        "failures": report.failures,
        "failing_runs": list(report.failing_runs),
        "reasons": dict(report.reasons),
        "responses": [{"rule": r.rule, "action": r.action, "bound": str(r.bound),
                       "worst": None if r.worst is None else str(r.worst), "count": r.count,
                       "exceeded": r.exceeded} for r in report.responses],
        "traces": [trace_to_data(trace) for trace in report.traces],
    }
    if report.replay is not None:
        data["replay"] = [{"step": c.step, "transition": c.transition, "time": str(c.time), "ok": c.ok,
                           "message": c.message} for c in report.replay]
    return data


def render_simulation_line(report: SimulationReport) -> str:
    """The outcome in one line (``--quiet``)."""
    if report.replay is not None:
        return (f"{report.plan_path}: replay: failure reached at {format_time(report.simulated_time)}"
                if report.failed else f"{report.plan_path}: replay: the failure did NOT happen")
    if not report.failures:
        return f"{report.plan_path}: no failure seen in {report.runs} runs (seed {report.seed})"
    first = report.failing_runs[0] if report.failing_runs else "?"
    return (f"{report.plan_path}: FAILURE seen in {report.failures} of {report.runs} runs "
            f"(seed {report.seed}, first in run {first})")


def render_simulation(report: SimulationReport, *, plan: Plan | None = None, traces: bool = True,
                      trace_renderer: Callable[[Trace], str] | None = None) -> str:
    """The summary table of a simulation (or a replay), then each kept
    failing run as a trace in the verifier's format."""
    lines: list[str] = []
    if report.replay is not None:
        lines.append(f"{report.plan_path}: replay of a {report.replay_source} counterexample in the simulated world")
        for check in report.replay:
            mark = "ok " if check.ok else "NO "
            lines.append(f"  {mark} step {check.step:>2} at {format_time(check.time):>10}  {check.transition}: {check.message}")
        if report.failed:
            lines.append(f"  failure reached at {format_time(report.simulated_time)}: {report.traces[0].reason.message}")
        else:
            lines.append("  the failure did NOT happen in the simulated world")
    else:
        lines.append(f"{report.plan_path}: simulated {report.runs} runs (seed {report.seed}, "
                     f"horizon {format_time(report.horizon)} per run, time grid {format_time(report.tick)})")
        if report.distributions is not None:
            lines.append(f"  {report.distributions.describe()}")
        rows = [("what", "value"),
                ("runs", str(report.runs)),
                ("simulated time", format_time(report.simulated_time)),
                ("TAP tests", str(report.tests))]
        for kind, count in report.transitions:
            rows.append((f"{kind}s fired" if kind != "ghost" else "ghost landings", str(count)))
        rows.append(("failures", str(report.failures)))
        for kind, count in report.reasons:
            rows.append((f"  {kind}", str(count)))
        lines.extend(_table(rows))
    if report.responses and (report.replay is None or any(r.count for r in report.responses)):
        lines.append("")
        lines.append("  worst observed response per TAP (episode start to action), against its bound R:")
        exceeded = [r for r in report.responses if r.exceeded]
        rows = [("rule", "action", "responses", "worst", "R") + (("",) if exceeded else ())]
        for r in report.responses:
            rows.append((str(r.rule), r.action, str(r.count), format_time(r.worst) if r.worst is not None else "-",
                         format_time(r.bound)) + (("EXCEEDS R" if r.exceeded else "",) if exceeded else ()))
        lines.extend(_table(rows))
        for r in exceeded:
            lines.append(f"  warning: rule {r.rule} ({r.action}) responded after {format_time(r.worst)}, later than "
                         f"its R = {format_time(r.bound)}: the loop does not deliver the response bound the plan "
                         f"states, so a verdict that assumes it does not hold for this loop")
    if report.replay is None:
        lines.append("")
        if report.failures:
            shown = ", ".join(str(k) for k in report.failing_runs[:10])
            more = "" if report.failures <= 10 else f" and {report.failures - 10} more"
            lines.append(f"FAILURE SEEN in {report.failures} of {report.runs} runs (runs {shown}{more})")
            if traces and report.traces and report.failures > len(report.traces):
                lines.append(f"  the first {len(report.traces)} failing runs follow; run k alone repeats with "
                             f"--seed {report.seed} (simulate(..., first_run=k, runs=1))")
        else:
            lines.append(f"no failure seen in {report.runs} runs (a simulation proves nothing; the engines do)")
    if traces and report.traces:
        render = trace_renderer or _default_trace_renderer(plan or report.plan)
        label = "replayed run" if report.replay is not None else "run"
        for k, trace in enumerate(report.traces):
            lines.append("")
            index = report.failing_runs[k] if k < len(report.failing_runs) else k
            lines.append(f"{label} {index}:")
            lines.append(render(trace).rstrip("\n"))
    return "\n".join(lines) + "\n"


def _default_trace_renderer(plan: Plan | None) -> Callable[[Trace], str]:
    """The shared text renderer (:func:`circa_verify.reports.text.render_trace`),
    so a simulated run prints exactly like an engine's counterexample."""
    if plan is not None:
        try:
            from ..reports.text import render_trace
        except ImportError:
            render_trace = None
        if render_trace is not None:
            return lambda trace: render_trace(plan, trace)
    return format_trace


def format_trace(trace: Trace) -> str:
    """A plain rendering of a trace (used until the shared renderer exists)."""
    lines = [f"counterexample ({trace.engine}), from the initial state "
             + ", ".join(f"{f}={v}" for f, v in trace.initial)]
    for number, step in enumerate(trace.steps, 1):
        delay = "" if step.delay is None else f"after {format_time(step.delay)}: "
        change = ", ".join(f"{f} {a} -> {b}" for f, a, b in step.changed)
        target = "FAILURE" if step.state is None else (change or "no change")
        lines.append(f"  {number:>2}. {delay}{step.transition} [{step.kind}] -> {target}")
        if step.note:
            lines.append(f"      {step.note}")
    lines.append(f"  why: {trace.reason.kind}: {trace.reason.message}")
    return "\n".join(lines)
