"""The closed loop of SEMANTICS.md section 3 as a network of small timed
automata over bounded integers: an export whose size grows with the domain
and the controller, not with the state space (the default encoding of both
exporters; :mod:`.common` lays out the per-state one).

- Each feature is an integer variable holding its value index (the order
  of the domain's FEATURES line); ``rule`` holds ``rule(s)`` and ``ghost``
  the pending ghost's rule, ``NONE`` (the number of rules) for none.
  ``rule`` is a function of the world state, kept in a variable only so
  that guards and invariants can name it: it adds no state.
- Process ``W`` is the world and the controller: one location ``run``, the
  location ``failure`` (FAILURE and every ambiguous state lead there), and
  one edge per transition and outcome (edge kinds 1-3 of section 3), with
  the precondition as guard and the outcome as update. Clock resets follow
  section 3 exactly: ``x_u`` when ``u`` fires or becomes enabled, ``y`` when
  the rule changes or the current action fires, ``z := y`` when a ghost is
  created (kind 1, second edge).
- The invariants of section 3 depend on the state (``x_r <= dmax(r)`` only
  while ``r`` is enabled, ``y <= R_rule(s)`` only while a rule applies,
  ``z <= R_g`` only while a ghost is pending), and the tools accept only
  constant bounds on locations: small *monitor* processes carry them, one
  location per case with the case's condition in its invariant. A monitor
  moves with every edge that may change its case (a synchronisation) and
  the target invariant, evaluated after the update, leaves it exactly one
  location to go to; edges that cannot change its case leave it alone.
  Each transition clock ``x_t`` lives in the monitor of ``t`` (locations
  ``disabled``/``enabled``): the guard ``x_t >= dmin(t)`` is on its
  ``fire`` edges and the resets on its edges into ``enabled``, so the
  tools' clock bounds per location see ``x_t`` inactive while ``t`` is
  disabled (its value is never read before the reset that enables ``t``
  again, so this changes no run of section 3).
- Several initial states: committed locations before ``run`` choose the
  features INITIAL leaves open, one edge per allowed value.

The expressions are kept as a small tree (:data:`Cond`, :data:`Term`) so
that :mod:`.tchecker` and :mod:`.uppaal` print each in their syntax.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

from ..language.model import Plan, Transition
from ..semantics.closedloop import ClosedLoop, build_closed_loop
from .common import MAX_CONSTANT, constant_too_large, identifier

__all__ = ["SymbolicModel", "Monitor", "SymEdge", "symbolic_model", "In", "Not", "Cmp", "Clk", "Var", "Const", "Ite"]


# -- expressions ------------------------------------------------------------------
@dataclass(frozen=True)
class In:
    """``var`` holds one of ``allowed`` (value indices) out of ``0..size-1``."""
    var: str
    allowed: frozenset[int]
    size: int


@dataclass(frozen=True)
class Not:
    """The negation of a conjunction."""
    cond: tuple


@dataclass(frozen=True)
class Cmp:
    left: "Term"
    op: str
    right: "Term"


@dataclass(frozen=True)
class Clk:
    """``clock op ticks``; ``clock`` is ``y``/``z`` for the episode clocks."""
    clock: str
    op: str
    ticks: int


@dataclass(frozen=True)
class Var:
    name: str


@dataclass(frozen=True)
class Const:
    value: int


@dataclass(frozen=True)
class Ite:
    cond: tuple
    then: "Term"
    orelse: "Term"


Atom = Union[In, Not, Cmp, Clk]
#: A conjunction of atoms; ``()`` is true.
Cond = tuple
Term = Union[Var, Const, Ite]


@dataclass(frozen=True)
class Monitor:
    """A process whose locations carry one state-dependent invariant each."""
    name: str
    cases: tuple[tuple[str, Cond], ...]  # (location, invariant)
    comment: str
    #: for a transition's monitor: its clock (reset on entering ``enabled``
    #: and when the transition fires into it) and the guard of firing
    clock: str | None = None
    fire_guard: Cond = ()


@dataclass(frozen=True)
class SymEdge:
    """One edge of ``W``. ``statements`` in order: ``("reset", clock, cond)``
    (``cond`` ``()`` unconditional), ``("ghost",)`` (``z := y``, ``y := 0``),
    ``("set", var, term)``. ``steps`` names the monitors that move with it,
    ``fires`` the monitor of the transition it fires (if any: the clock
    guard is that monitor's)."""
    event: str
    source: str
    target: str
    guard: Cond
    statements: tuple
    steps: tuple[str, ...]
    comment: str
    fires: str | None = None


@dataclass
class SymbolicModel:
    loop: ClosedLoop
    name: str
    plan_name: str
    features: list[tuple[str, int, int, str]] = field(default_factory=list)  # var, size, initial, comment
    none: int = 0  # the value of rule/ghost for "none"
    clocks: list[str] = field(default_factory=list)  # transition clocks, then y, z
    episode: bool = False
    run_invariant: Cond = ()
    choices: list[tuple[str, list[int]]] = field(default_factory=list)  # committed start: var, values
    monitors: list[Monitor] = field(default_factory=list)
    edges: list[SymEdge] = field(default_factory=list)


# -- building ---------------------------------------------------------------------
Literals = tuple[tuple[int, frozenset[int]], ...]


def _simplify(literals: Literals, assigned: dict[int, int], known: dict[int, frozenset[int]]) -> Literals | bool:
    """A conjunction of compiled literals in the state after ``assigned``
    (feature -> value index), knowing ``known`` (feature -> values it may
    hold, from the edge's guard, for features the edge does not assign):
    ``True``, ``False`` or the literals still open."""
    rest = []
    for k, allowed in literals:
        if k in assigned:
            if assigned[k] not in allowed:
                return False
            continue
        if k in known:
            if known[k] <= allowed:
                continue
            if not (known[k] & allowed):
                return False
        rest.append((k, allowed))
    return tuple(rest) if rest else True


def _known(literals: Literals) -> dict[int, frozenset[int]]:
    known: dict[int, frozenset[int]] = {}
    for k, allowed in literals:
        known[k] = known.get(k, allowed) & allowed
    return known


class _Builder:
    def __init__(self, plan: Plan) -> None:
        self.plan = plan
        self.loop = loop = build_closed_loop(plan)
        self.world = loop.world
        names = [identifier("f_" + name) for name in self.world.names]
        if len(set(names)) != len(names):
            names = [f"f{k}" for k in range(len(names))]
        self.var = names
        self.sizes = [len(f.values) for f in self.world.features]
        clocks = [identifier("x_" + t.name) for t in loop.clocked]
        if len(set(clocks)) != len(clocks):
            clocks = [f"x{k}" for k in range(1, len(clocks) + 1)]
        self.clock = dict(zip((t.name for t in loop.clocked), clocks))
        self.rules = loop.rules
        self.none = len(self.rules)
        self.tests: list[tuple[Literals, ...]] = [
            tuple(self.world.compile(cube) for cube in rule.test) for rule in self.rules]
        self.rule_features = {k for tests in self.tests for cube in tests for k, _ in cube}
        self.pre = {t.name: self.world.compile(t.pre) for t in plan.domain.transitions}
        world = self.world
        self.effects = {
            t.name: tuple(None if o.failure else tuple((world.index[f], world.value_index[world.index[f]][v])
                                                       for f, v in o.assignments) for o in t.outcomes)
            for t in plan.domain.transitions}
        self.events: dict[str, None] = {}
        #: every time constant written, with the transition whose delay it is (None: a response bound)
        self.constants: list[tuple[int, Transition | None]] = []

    # expressions
    def cond(self, literals: Literals) -> Cond:
        return tuple(In(self.var[k], allowed, self.sizes[k]) for k, allowed in literals)

    def negation(self, literals: Literals) -> Cond:
        if len(literals) == 1:
            k, allowed = literals[0]
            return (In(self.var[k], frozenset(range(self.sizes[k])) - allowed, self.sizes[k]),)
        return (Not(self.cond(literals)),)

    def new_rule(self, assigned: dict[int, int], known: dict[int, frozenset[int]]) -> Term:
        """``rule(s')`` as a term over the state before the edge."""
        chain: list[tuple[Cond, int]] = []
        for i, tests in enumerate(self.tests):
            for cube in tests:
                residual = _simplify(cube, assigned, known)
                if residual is False:
                    continue
                if residual is True:
                    return self._chain(chain, Const(i))
                chain.append((self.cond(residual), i))
        return self._chain(chain, Const(self.none))

    @staticmethod
    def _chain(chain: list[tuple[Cond, int]], last: Term) -> Term:
        term = last
        for cond, i in reversed(chain):
            term = Ite(cond, Const(i), term)
        return term

    def member(self, var: str, rules: list[int]) -> Cond:
        return (In(var, frozenset(rules), self.none + 1),)

    def event(self, text: str) -> str:
        name = identifier(text)
        candidate, n = name, 1
        while candidate in self.events:
            n += 1
            candidate = f"{name}_{n}"
        self.events[candidate] = None
        return candidate

    # clocks
    def transition_resets(self, assigned: dict[int, int], known: dict[int, frozenset[int]],
                          fired: str | None) -> list[tuple]:
        """Section 3, edge kind 1: ``x_u`` resets when ``u`` is enabled after
        the edge and either fired or was disabled before."""
        out = []
        for u in self.loop.clocked:
            if u.name in self.monitor_of:
                continue  # its monitor resets it
            pre = self.pre[u.name]
            after = _simplify(pre, assigned, known)
            if after is False:
                continue
            cond: Cond = () if after is True else self.cond(after)
            if u.name != fired:
                if not any(k in assigned for k, _ in pre):
                    continue  # its enabledness does not change
                before = _simplify(pre, {}, known)
                if before is True:
                    continue
                if before is not False:
                    cond = cond + self.negation(before)
            out.append(("reset", self.clock[u.name], cond))
        return out

    def steps(self, assigned: dict[int, int], ghost_changes: bool, fired: str | None = None) -> tuple[str, ...]:
        names = []
        for monitor in self.monitors:
            if fired is not None and self.monitor_of.get(fired) == monitor.name:
                continue
            if monitor.name == "Y" and self.rule_features & set(assigned):
                names.append("Y")
            elif monitor.name == "Z" and ghost_changes:
                names.append("Z")
            elif monitor.name in self.monitor_features and self.monitor_features[monitor.name] & set(assigned):
                names.append(monitor.name)
        return tuple(names)

    def ticks(self, seconds, transition: Transition | None = None) -> int:
        """``seconds`` in ticks, remembered with what it is a delay of."""
        value = self.loop.ticks(seconds)
        self.constants.append((value, transition))
        return value

    # the model
    def build(self) -> SymbolicModel:
        loop, plan = self.loop, self.plan
        base = plan.domain.name or Path(str(plan.path)).stem
        model = SymbolicModel(loop=loop, name=identifier("circa_" + base), plan_name=Path(str(plan.path)).name,
                              none=self.none)
        initial = _known(self.world.compile(plan.domain.initial))
        for k, feature in enumerate(self.world.features):
            allowed = sorted(initial.get(k, frozenset(range(self.sizes[k]))))
            if not allowed:
                allowed = [0]  # INITIAL is unsatisfiable: the start location has no way out
                model.choices.append((self.var[k], []))
            elif len(allowed) > 1:
                model.choices.append((self.var[k], allowed))
            values = " ".join(f"{j}={v}" for j, v in enumerate(feature.values))
            model.features.append((self.var[k], self.sizes[k], allowed[0], f"{feature.name}: {values}"))
        model.clocks = [self.clock[t.name] for t in loop.clocked]
        model.episode = bool(self.rules)
        if model.episode:
            model.clocks += ["y", "z"]
        # monitors
        self.monitors: list[Monitor] = []
        self.monitor_features: dict[str, set[int]] = {}
        self.monitor_of: dict[str, str] = {}
        run_invariant: list = []
        for t in loop.clocked:
            clock = self.clock[t.name]
            bound = (Clk(clock, "<=", self.ticks(t.dmax, t)),) if t.dmax is not None else ()
            fire: Cond = (Clk(clock, ">=", self.ticks(t.dmin, t)),) if t.dmin > 0 else ()
            pre = self.pre[t.name]
            if not pre:
                run_invariant += bound
                continue
            # the clock lives in the monitor: its guard, its bound and its resets, so that the
            # tools' clock bounds per location see it inactive while t is disabled
            name = identifier("M_" + clock)
            self.monitors.append(Monitor(name, (("disabled", self.negation(pre)), ("enabled", self.cond(pre) + bound)),
                                         f"the clock of {t.name}: reset when it becomes enabled or fires"
                                         + (", x <= dmax(r) while enabled" if bound else ""),
                                         clock=clock, fire_guard=fire))
            self.monitor_features[name] = {k for k, _ in pre}
            self.monitor_of[t.name] = name
        model.run_invariant = tuple(run_invariant)
        if self.rules:
            for clock, var, name, what in (("y", "rule", "Y", "y <= R_rule(s) while a rule applies"),
                                           ("z", "ghost", "Z", "z <= R_g while a ghost is pending")):
                classes: dict[int, list[int]] = {}
                for i, response in enumerate(loop.response):
                    classes.setdefault(self.ticks(response), []).append(i)
                cases = [("free", (Cmp(Var(var), "==", Const(self.none)),))]
                for n, (ticks, rules) in enumerate(sorted(classes.items())):
                    cases.append((f"R{n}", self.member(var, rules) + (Clk(clock, "<=", ticks),)))
                self.monitors.append(Monitor(name, tuple(cases), what))
        model.monitors = self.monitors
        self._edges(model)
        largest, transition = max(self.constants, key=lambda c: c[0], default=(0, None))
        if largest > MAX_CONSTANT:
            raise constant_too_large(plan, loop, largest, transition)
        return model

    def _edges(self, model: SymbolicModel) -> None:
        loop = self.loop
        edges = model.edges
        everyone = tuple(m.name for m in self.monitors)
        begin = [("set", "rule", self.new_rule({}, {}))] if self.rules else []
        start = f"start_{len(model.choices)}" if model.choices else "start"
        edges.append(SymEdge(self.event("begin"), start, "run", (), tuple(begin), everyone,
                             "the initial state is chosen: the monitors take their places"))
        ghost_none = Cmp(Var("ghost"), "==", Const(self.none))
        # 1. nonvolitional transitions
        for t in loop.nonvolitional:
            pre = self.pre[t.name]
            known = _known(pre)
            guard = self.cond(pre)
            fires = self.monitor_of.get(t.name)
            if t.has_clock and t.dmin > 0 and fires is None:
                guard += (Clk(self.clock[t.name], ">=", self.ticks(t.dmin, t)),)
            for k, effect in enumerate(self.effects[t.name]):
                what = f"{t.kind} {t.name}, outcome {k}"
                if effect is None:
                    edges.append(SymEdge(self.event(f"{t.name}_{k}"), "run", "failure", guard, (), (),
                                         what + ": failure", fires))
                    continue
                assigned = dict(effect)
                resets = self.transition_resets(assigned, known, t.name)
                sets = [("set", self.var[f], Const(v)) for f, v in effect]
                changes = bool(self.rules) and bool(self.rule_features & set(assigned))
                if changes:
                    new = self.new_rule(assigned, known)
                    differs = (Cmp(new, "!=", Var("rule")),)
                    statements = [("reset", "y", differs)] + resets + sets + [("set", "rule", new)]
                else:
                    statements = resets + sets
                edges.append(SymEdge(self.event(f"{t.name}_{k}"), "run", "run", guard, tuple(statements),
                                     self.steps(assigned, False, t.name), what + " (the ghost, if any, is kept)",
                                     fires))
                if changes:
                    ghost_guard = guard + (ghost_none, Cmp(Var("rule"), "!=", Const(self.none))) + differs
                    statements = ([("ghost",), ("set", "ghost", Var("rule"))] + resets + sets
                                  + [("set", "rule", new)])
                    edges.append(SymEdge(self.event(f"{t.name}_{k}_ghost"), "run", "run", ghost_guard,
                                         tuple(statements), self.steps(assigned, True, t.name),
                                         what + ": leaves the rule's region with its action in flight, "
                                                "a ghost is created (z := y)", fires))
        # 2./3. the current action and the pending ghost, per action
        by_action: dict[str, list[int]] = {}
        for i, action in enumerate(loop.actions):
            by_action.setdefault(action.name, []).append(i)
        for name, rules in by_action.items():
            action = loop.actions[rules[0]]
            pre = self.pre[name]
            known = _known(pre)
            for kind in ("action", "ghost"):
                var = "rule" if kind == "action" else "ghost"
                base = self.member(var, rules) + ((ghost_none,) if kind == "action" else ())
                prefix = "" if kind == "action" else "ghost_"
                what = f"{'current action' if kind == 'action' else 'pending ghost'} {name}"
                if pre:
                    edges.append(SymEdge(self.event(f"{prefix}{name}_inappropriate"), "run", "failure",
                                         base + self.negation(pre), (), (), what + ": inappropriate"))
                guard = base + self.cond(pre)
                for k, effect in enumerate(self.effects[name]):
                    if effect is None:
                        edges.append(SymEdge(self.event(f"{prefix}{name}_{k}"), "run", "failure", guard, (), (),
                                             what + f", outcome {k}: failure"))
                        continue
                    assigned = dict(effect)
                    resets = self.transition_resets(assigned, known, None)
                    sets = [("set", self.var[f], Const(v)) for f, v in effect]
                    new = self.new_rule(assigned, known) if self.rule_features & set(assigned) else None
                    statements: list = []
                    if kind == "action":
                        statements.append(("reset", "y", ()))
                    elif new is not None:
                        statements.append(("reset", "y", (Cmp(new, "!=", Var("rule")),)))
                    statements += resets
                    if kind == "ghost":
                        statements.append(("set", "ghost", Const(self.none)))
                    statements += sets
                    if new is not None:
                        statements.append(("set", "rule", new))
                    edges.append(SymEdge(self.event(f"{prefix}{name}_{k}"), "run", "run", guard, tuple(statements),
                                         self.steps(assigned, kind == "ghost"), what + f", outcome {k}"))
        # ambiguity: two rules with different actions hold
        for a in range(len(self.rules)):
            for b in range(a + 1, len(self.rules)):
                if self.rules[a].action == self.rules[b].action:
                    continue
                for cube_a in self.tests[a]:
                    for cube_b in self.tests[b]:
                        both = _known(cube_a + cube_b)
                        if any(not allowed for allowed in both.values()):
                            continue
                        literals = tuple(sorted(both.items()))
                        edges.append(SymEdge(self.event(f"ambiguous_{a}_{b}"), "run", "failure",
                                             self.cond(literals), (), (),
                                             f"rules {a} and {b} both hold and their actions differ: ambiguous"))


def symbolic_model(plan: Plan) -> SymbolicModel:
    """The symbolic encoding of ``plan``'s closed loop (module docstring)."""
    return _Builder(plan).build()
