"""The closed loop of a controller and its world as one timed automaton.

SEMANTICS.md section 3 (seed, "Transition timing", "Ghosting"): this is THE
construction of that automaton; the zone engine (:mod:`circa_verify.zones`)
and both exporters (:mod:`circa_verify.exporters`) read it, and nothing else
builds section 3 edges except the independent re-derivations kept on purpose
for replaying runs and checking certificates (:mod:`circa_verify.zones.reference`).

Locations are ``(s, g, b)``: ``s`` a world state (a tuple of value indices,
:mod:`circa_verify.semantics.world`) or ``None`` for FAILURE, ``g`` the rule whose
ghost is pending (or ``None``), and ``b`` which of the two *episode clocks*
``e0``/``e1`` currently plays ``y``; the other one plays ``z``. Section 3
asks that ``z`` take the value ``y`` had when a ghost is created: instead of
copying a clock (which UPPAAL cannot do) the two clocks swap roles (``b``
flips) and the new ``y`` is reset. Every edge is thus a guard ``x >= c``, a
list of clocks reset to 0 and a target; every invariant is ``x <= c``: the
automaton is diagonal-free, which makes LU extrapolation sound.

Times are scaled to integers by the least common multiple of the
denominators of every constant (``scale`` ticks per second), so the DBMs and
the exported models count in ticks; :meth:`ClosedLoop.seconds` maps back.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from fractions import Fraction
from math import lcm
from typing import Iterator, NamedTuple

from .bounds import response_bounds
from .budget import checkpoint
from ..language.model import Plan, Transition
from .world import State, World

__all__ = ["Location", "FAILURE_LOCATION", "Edge", "Step", "ClosedLoop", "build_closed_loop",
           "KEEP", "RESTART_Y", "NEW_EPISODE", "CREATE_GHOST"]

#: ``(state, ghost rule, which episode clock plays y)``; state ``None`` is FAILURE.
Location = tuple[State | None, int | None, int]
FAILURE_LOCATION: Location = (None, None, 0)


@dataclass(frozen=True)
class Edge:
    """One edge of the automaton (SEMANTICS.md section 3, edge kinds 1-3).

    ``kind`` is the transition's kind (``event``, ``temporal``,
    ``reliable-temporal``), ``action`` for the current action of the rule
    (edge 2) or ``ghost`` for a pending ghost landing (edge 3). ``guard`` is
    ``((clock, ticks), ...)`` meaning ``clock >= ticks``; ``resets`` the clocks
    set to 0 (in increasing order). ``outcome`` indexes the transition's
    outcomes (``None`` for an inappropriate action, which goes to FAILURE
    without taking effect). ``ghost_created`` marks the second edge of a
    nonvolitional step that leaves a rule's region (the action in flight).
    """

    source: Location
    target: Location
    kind: str
    transition: str
    outcome: int | None
    guard: tuple[tuple[int, int], ...]
    resets: tuple[int, ...]
    ghost_created: bool = False
    inappropriate: bool = False

    @property
    def to_failure(self) -> bool:
        return self.target[0] is None


_UNSEEN = object()
#: a pending ghost, whichever it is (the transitions' steps do not depend on which)
_PENDING = -1

#: How a step treats the episode clocks (section 3): keeps them, restarts
#: ``y`` (the rule changed, a ghost stays pending), starts a new episode
#: (the rule changed and nothing is pending, or an action ran), or
#: creates a ghost (``z := y``, ``y := 0``).
KEEP, RESTART_Y, NEW_EPISODE, CREATE_GHOST = range(4)


class Step(NamedTuple):
    """One edge of section 3 with its episode clocks left open
    (:meth:`ClosedLoop.steps`); ``successor`` None is FAILURE."""

    kind: str
    transition: str
    outcome: int | None
    successor: State | None
    ghost: int | None
    guard: tuple[tuple[int, int], ...]
    resets: tuple[int, ...]
    episode: int
    inappropriate: bool = False


class ClosedLoop:
    """The timed automaton of SEMANTICS.md section 3 for one plan.

    Clock 0 is the DBM reference; clocks ``1..`` are the transition clocks
    ``x_t`` (nonvolitional ``t`` with ``dmin > 0`` or finite ``dmax``, in domain
    order) and then the episode clocks ``e0``, ``e1`` (when the controller has
    rules). Edges are computed on demand and cached.
    """

    def __init__(self, plan: Plan) -> None:
        if plan.rules is None:
            raise ValueError("the plan has no controller: synthesize one first")
        self.plan = plan
        self.domain = plan.domain
        self.rules = tuple(plan.rules)
        self.world = World(plan.domain, self.rules)
        #: ``R_i`` per rule, exact seconds, from :func:`circa_verify.semantics.bounds.response_bounds` only.
        self.response: tuple[Fraction, ...] = response_bounds(plan)
        self.nonvolitional: tuple[Transition, ...] = plan.domain.nonvolitional
        self.clocked: tuple[Transition, ...] = tuple(t for t in self.nonvolitional if t.has_clock)
        self.clock_of: dict[str, int] = {t.name: k + 1 for k, t in enumerate(self.clocked)}
        names = ["0"] + [f"x({t.name})" for t in self.clocked]
        if self.rules:
            self.episode: tuple[int, int] | None = (len(names), len(names) + 1)
            names += ["e0", "e1"]
        else:
            self.episode = None
        #: Clock names, index 0 the reference clock ``0``.
        self.clock_names: tuple[str, ...] = tuple(names)
        self.scale = self._scale()
        self.actions = tuple(self.world.action_of(i) for i in range(len(self.rules)))
        self._edges: dict[Location, tuple[Edge, ...]] = {}
        self._moves_cache: dict[State, list] = {}
        self._action_cache: dict[tuple[State, str], list | None] = {}
        self._state_part: dict[State, tuple] = {}
        self._shared_states: dict[State, State] = {}
        self._pending_moves: dict[State, list] = {}
        self._ambiguity: dict[State, tuple[int, int] | None] = {}
        self._response_ticks = tuple(self.ticks(r) for r in self.response)
        self._dmin_ticks = {t.name: self.ticks(t.dmin) for t in self.clocked}
        self._dmax_ticks = {t.name: self.ticks(t.dmax) for t in self.clocked if t.dmax is not None}
        self._rule: dict[State, int | None] = {}
        self._enabled: dict[State, frozenset[str]] = {}
        self._preconditions = tuple((t.name, self.world.compile(t.pre)) for t in self.nonvolitional)
        self._action_preconditions = {a.name: self.world.compile(a.pre) for a in set(self.actions)}
        #: per nonvolitional transition: its kind's name and its guard ``x_t >= dmin`` (none if dmin is 0)
        self._nonvolitional_guards = tuple(
            (t, str(t.kind), ((self.clock_of[t.name], self._dmin_ticks[t.name]),) if t.has_clock and t.dmin > 0 else ())
            for t in self.nonvolitional)

    # -- time ---------------------------------------------------------------
    def _scale(self) -> int:
        constants: list[Fraction] = list(self.response)
        for t in self.clocked:
            constants.append(t.dmin)
            if t.dmax is not None:
                constants.append(t.dmax)
        scale = 1
        for value in constants:
            scale = lcm(scale, Fraction(value).denominator)
        return scale

    def ticks(self, seconds: Fraction) -> int:
        value = Fraction(seconds) * self.scale
        if value.denominator != 1:
            raise ValueError(f"{seconds} s is not a whole number of ticks of 1/{self.scale} s")
        return int(value)

    def seconds(self, ticks: int | Fraction) -> Fraction:
        return Fraction(ticks) / self.scale

    @property
    def clock_count(self) -> int:
        """Number of clocks, not counting the reference clock."""
        return len(self.clock_names) - 1

    def max_constants(self) -> tuple[list[int | None], list[int | None]]:
        """Per-clock ``L`` (largest constant in a lower-bound guard) and ``U``
        (largest in an upper-bound invariant), in ticks; ``None`` is -inf."""
        lower: list[int | None] = [None] * len(self.clock_names)
        upper: list[int | None] = [None] * len(self.clock_names)
        for t in self.clocked:
            k = self.clock_of[t.name]
            if t.dmin > 0:
                lower[k] = self.ticks(t.dmin)
            if t.dmax is not None:
                upper[k] = self.ticks(t.dmax)
        if self.episode is not None:
            top = max(self.ticks(r) for r in self.response)
            for k in self.episode:
                upper[k] = top
        return lower, upper

    # -- the discrete part --------------------------------------------------
    def rule_of(self, state: State) -> int | None:
        rule = self._rule.get(state, -1)
        if rule == -1:
            rule = self.world.rule_of(state)
            self._rule[state] = rule
        return rule

    def enabled(self, state: State) -> frozenset[str]:
        """Names of the nonvolitional transitions enabled in ``state``."""
        names = self._enabled.get(state)
        if names is None:
            satisfies = self.world.satisfies
            names = frozenset([name for name, pre in self._preconditions if satisfies(state, pre)])
            self._enabled[state] = names
        return names

    def ambiguity(self, location: Location) -> tuple[int, int] | None:
        state = location[0]
        if state is None:
            return None
        if state not in self._ambiguity:
            self._ambiguity[state] = self.world.ambiguity(state)
        return self._ambiguity[state]

    def is_violation(self, location: Location) -> bool:
        """FAILURE, or a world state where two rules with different actions hold."""
        return location[0] is None or self.ambiguity(location) is not None

    def initial_locations(self) -> list[Location]:
        return [(s, None, 0) for s in self.world.initial_states()]

    def y_clock(self, location: Location) -> int | None:
        return None if self.episode is None else self.episode[location[2]]

    def z_clock(self, location: Location) -> int | None:
        return None if self.episode is None else self.episode[1 - location[2]]

    def _state_clocks(self, state: State) -> tuple[tuple[tuple[int, int], ...], frozenset[int]]:
        """The part of a location's invariant and active clocks that only
        its world state decides (every ghost and role shares it): ``x_t <=
        dmax`` and active ``x_t`` for enabled ``t``, and the rule's ``R``."""
        cached = self._state_part.get(state)
        if cached is None:
            enabled = self.enabled(state)
            bounds = [(self.clock_of[t.name], self._dmax_ticks[t.name])
                      for t in self.clocked if t.dmax is not None and t.name in enabled]
            active = frozenset(self.clock_of[t.name] for t in self.clocked if t.name in enabled)
            rule = self.rule_of(state)
            cached = (tuple(bounds), active, rule)
            self._state_part[state] = cached
        return cached

    def invariant(self, location: Location) -> tuple[tuple[int, int], ...]:
        """``((clock, ticks), ...)`` meaning ``clock <= ticks`` (section 3):
        ``x_t <= dmax`` for enabled ``t``, ``y <= R`` of the rule that
        applies, ``z <= R`` of the pending ghost's rule."""
        state, ghost, _ = location
        if state is None:
            return ()
        bounds, _, rule = self._state_clocks(state)
        if rule is not None:
            bounds = bounds + ((self.y_clock(location), self._response_ticks[rule]),)
        if ghost is not None:
            bounds = bounds + ((self.z_clock(location), self._response_ticks[ghost]),)
        return bounds

    def active_clocks(self, location: Location) -> frozenset[int]:
        """Clocks whose value can matter before they are next reset: ``x_t``
        for enabled ``t``, ``y`` where a rule applies, ``z`` where a ghost is
        pending. The others may be freed without changing any run's future."""
        state, ghost, _ = location
        if state is None:
            return frozenset()
        _, active, rule = self._state_clocks(state)
        extra = []
        if rule is not None:
            extra.append(self.y_clock(location))
        if ghost is not None:
            extra.append(self.z_clock(location))
        return active.union(extra) if extra else active

    def _newly_enabled_resets(self, state: State, successor: State, fired: str | None) -> list[int]:
        """The transition clocks restarted by a step (in clock order):
        those of the transitions it enables, and the fired one's if it stays enabled."""
        before = self._state_clocks(state)[1]
        after = self._state_clocks(successor)[1]
        restarted = after - before
        if fired is not None:
            clock = self.clock_of.get(fired)
            if clock is not None and clock in after:
                restarted = restarted | {clock}
        return sorted(restarted)

    def edges(self, location: Location) -> tuple[Edge, ...]:
        """Every edge out of ``location``, in a fixed order: nonvolitional
        transitions in domain order, then the current action, then the ghost."""
        cached = self._edges.get(location)
        if cached is None:
            cached = tuple(self._compute_edges(location))
            self._edges[location] = cached
        return cached

    def _moves(self, state: State) -> list[tuple[Transition, str, tuple, int, State | None, tuple[int, ...], bool]]:
        """The world-level part of edge kind 1, shared by every ghost and
        clock role: ``(t, kind, guard, outcome, successor, restarted
        transition clocks, rule changes)``."""
        moves = self._moves_cache.get(state)
        if moves is not None:
            return moves
        moves = []
        rule = self.rule_of(state)
        enabled = self.enabled(state)
        for t, kind, guard in self._nonvolitional_guards:
            if t.name not in enabled:
                continue
            for k, successor in enumerate(self._outcomes(t, state)):
                if successor is None:
                    moves.append((t, kind, guard, k, None, (), False))
                else:
                    moves.append((t, kind, guard, k, successor,
                                  tuple(self._newly_enabled_resets(state, successor, t.name)),
                                  self.rule_of(successor) != rule))
        self._moves_cache[state] = moves
        return moves

    def _outcomes(self, transition: Transition, state: State) -> tuple[State | None, ...]:
        """The world's successors, each state one shared tuple (the caches
        and the searches' locations hold millions of references to them)."""
        shared = self._shared_states
        return tuple(None if successor is None else shared.setdefault(successor, successor)
                     for successor in self.world.outcomes(transition, state))

    def _action_moves(self, state: State, action: Transition) -> list[tuple[int, State | None, tuple[int, ...], bool]] | None:
        """``None`` if ``action`` is inappropriate in ``state``, else per
        outcome ``(outcome, successor, restarted clocks, rule changes)``."""
        key = (state, action.name)
        moves = self._action_cache.get(key, _UNSEEN)
        if moves is not _UNSEEN:
            return moves
        moves = None
        if self.world.satisfies(state, self._action_preconditions[action.name]):
            rule = self.rule_of(state)
            moves = []
            for k, successor in enumerate(self._outcomes(action, state)):
                if successor is None:
                    moves.append((k, None, (), False))
                else:
                    moves.append((k, successor, tuple(self._newly_enabled_resets(state, successor, None)),
                                  self.rule_of(successor) != rule))
        self._action_cache[key] = moves
        return moves

    def steps(self, state: State, ghost: int | None) -> Iterator[Step]:
        """The edges out of every location ``(state, ghost, role)``, role
        left open, in the fixed order of :meth:`edges`: nonvolitional
        transitions in domain order, then the current action, then the
        ghost. This is the one reading of section 3's edge kinds 1-3; how
        a step treats the episode clocks is its ``episode``
        (:data:`KEEP`, :data:`RESTART_Y`, :data:`NEW_EPISODE`,
        :data:`CREATE_GHOST`), which :meth:`edges` turns into clocks per
        role and :meth:`canonical_moves` into the role-free form."""
        yield from self._transition_steps(state, ghost)
        yield from self._controller_steps(state, ghost)

    def _transition_steps(self, state: State, ghost: int | None) -> Iterator[Step]:
        """Edge kind 1, the nonvolitional transitions, in domain order."""
        rule = self.rule_of(state)
        for t, kind, guard, k, successor, resets, changed in self._moves(state):
            if successor is None:
                yield Step(kind, t.name, k, None, None, guard, (), KEEP)
            elif not changed:
                yield Step(kind, t.name, k, successor, ghost, guard, resets, KEEP)
            elif ghost is not None:
                yield Step(kind, t.name, k, successor, ghost, guard, resets, RESTART_Y)
            else:
                # a new episode: the new y restarts, the old y's value no longer matters
                yield Step(kind, t.name, k, successor, None, guard, resets, NEW_EPISODE)
                if rule is not None:
                    # the action may be in flight: a ghost, z := old y, new y = 0
                    yield Step(kind, t.name, k, successor, rule, guard, resets, CREATE_GHOST)

    def _controller_steps(self, state: State, ghost: int | None) -> Iterator[Step]:
        """Edge kinds 2 and 3: the current action (only when no ghost is
        pending), then the pending ghost."""
        rule = self.rule_of(state)
        if rule is not None and ghost is None:
            yield from self._action_steps(state, self.actions[rule], "action", new_episode=True)
        # 3. the pending ghost
        if ghost is not None:
            yield from self._action_steps(state, self.actions[ghost], "ghost", new_episode=False)

    def _action_steps(self, state: State, action: Transition, kind: str, *, new_episode: bool) -> Iterator[Step]:
        moves = self._action_moves(state, action)
        if moves is None:
            yield Step(kind, action.name, None, None, None, (), (), KEEP, inappropriate=True)
            return
        for k, successor, resets, changed in moves:
            if successor is None:
                yield Step(kind, action.name, k, None, None, (), (), KEEP)
            elif new_episode or changed:
                yield Step(kind, action.name, k, successor, None, (), resets, NEW_EPISODE)
            else:
                yield Step(kind, action.name, k, successor, None, (), resets, KEEP)

    def _compute_edges(self, location: Location) -> Iterator[Edge]:
        """The steps of :meth:`steps` with the episode clocks of ``role``:
        ``y`` is ``e[role]``; a ghost's creation swaps the roles (the new
        ``y`` is the other clock, reset; the old ``y`` now plays ``z``).
        Resets stay in increasing order: the episode clocks come last."""
        state, ghost, role = location
        if state is None:
            return
        episode = self.episode
        for step in self.steps(state, ghost):
            if step.successor is None:
                yield Edge(location, FAILURE_LOCATION, step.kind, step.transition, step.outcome, step.guard, (),
                           inappropriate=step.inappropriate)
            elif step.episode == KEEP:
                yield Edge(location, (step.successor, step.ghost, role), step.kind, step.transition, step.outcome,
                           step.guard, step.resets)
            elif step.episode == RESTART_Y:
                yield Edge(location, (step.successor, step.ghost, role), step.kind, step.transition, step.outcome,
                           step.guard, step.resets + (episode[role],))
            elif step.episode == NEW_EPISODE:
                yield Edge(location, (step.successor, None, 0), step.kind, step.transition, step.outcome,
                           step.guard, step.resets + (episode[0],))
            else:
                yield Edge(location, (step.successor, step.ghost, 1 - role), step.kind, step.transition,
                           step.outcome, step.guard, step.resets + (episode[1 - role],), ghost_created=True)

    def canonical_moves(self, state: State, ghost: int | None) -> list[tuple[Location, tuple, tuple[int, ...], bool]]:
        """The edges out of ``(state, ghost, 0)`` read with the roles fixed
        (``y`` is always ``e0``, ``z`` always ``e1``), in the order of
        :meth:`edges`: per step ``(target, guard, resets, copy)`` where
        ``copy`` means ``z := y`` happens first (a ghost's creation; the
        role swap of :meth:`edges` with the clocks renamed back). Section 3
        allows either form: a location ``(s, g, 1)`` with zone ``Z`` is
        ``(s, g, 0)`` with ``e0`` and ``e1`` exchanged in ``Z``, so the zone
        engine stores only role 0 (issue 13, item 2)."""
        if ghost is None:
            return self._canonical(self.steps(state, None))
        # the transitions' part is the same for every pending ghost but for
        # the ghost the targets keep: read it once per state
        shared = self._pending_moves.get(state)
        if shared is None:
            shared = self._pending_moves[state] = [
                (None if target[0] is None else target[0], guard, resets)
                for target, guard, resets, _ in self._canonical(self._transition_steps(state, _PENDING))]
        moves = [(FAILURE_LOCATION if target is None else (target, ghost, 0), guard, resets, False)
                 for target, guard, resets in shared]
        moves += self._canonical(self._controller_steps(state, ghost))
        return moves

    def _canonical(self, steps: Iterator[Step]) -> list[tuple[Location, tuple, tuple[int, ...], bool]]:
        moves = []
        e0 = self.episode[0] if self.episode else None
        for step in steps:
            if step.successor is None:
                moves.append((FAILURE_LOCATION, step.guard, (), False))
            elif step.episode == KEEP:
                moves.append(((step.successor, step.ghost, 0), step.guard, step.resets, False))
            else:
                moves.append(((step.successor, step.ghost, 0), step.guard, step.resets + (e0,),
                              step.episode == CREATE_GHOST))
        return moves

    # -- whole automaton (exporters) ----------------------------------------
    def reachable_locations(self) -> list[Location]:
        """Locations reachable from the initial ones along edges, ignoring
        clocks (a superset of those the timed semantics reaches), in
        breadth-first order."""
        seen: dict[Location, None] = {}
        queue = deque(self.initial_locations())
        for location in queue:
            seen.setdefault(location, None)
        while queue:
            location = queue.popleft()
            checkpoint(len(seen), "locations enumerated")
            for edge in self.edges(location):
                if edge.target not in seen:
                    seen[edge.target] = None
                    queue.append(edge.target)
        return list(seen)

    def describe(self, location: Location) -> str:
        state, ghost, _ = location
        if state is None:
            return "FAILURE"
        text = self.world.describe(state)
        if ghost is not None:
            text += f" [ghost of {self.actions[ghost].name} (rule {ghost}) pending]"
        return text


def build_closed_loop(plan: Plan) -> ClosedLoop:
    """The timed automaton of SEMANTICS.md section 3 for ``plan``."""
    return ClosedLoop(plan)
