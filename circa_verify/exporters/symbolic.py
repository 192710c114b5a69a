"""The closed loop of SEMANTICS.md section 3 as a network of small timed
automata over bounded integers: an export whose size grows with the domain
and the controller, not with the state space (the default encoding of both
exporters; :mod:`.common` lays out the per-state one).

- Each feature is an integer variable holding its value index (the order
  of the domain's FEATURES line); ``rule`` holds ``rule(s)`` and ``ghost``
  the pending ghost's rule, ``NONE`` (the number of rules) for none.
  ``rule`` is a function of the world state, kept in a variable only so
  that guards can name it: it adds no state.
- Process ``W`` is the world: one location ``run``, the location
  ``failure`` (FAILURE and every ambiguous state lead there), and one edge
  per transition and outcome (edge kinds 1-3 of section 3), with the
  precondition as guard and the outcome as update; a nonvolitional outcome
  that may change the rule has a second edge that creates the ghost.
- The invariants of section 3 depend on the state (``x_r <= dmax(r)`` only
  while ``r`` is enabled, ``y <= R_rule(s)`` only while a rule applies,
  ``z <= R_g`` only while a ghost is pending), the tools accept only
  constant bounds on locations, and their clock bounds (the LU bounds that
  decide which zones are told apart) are per location: so small processes
  hold the clocks, one location per case. The *monitor* of a clocked
  transition ``t`` (locations ``disabled``/``enabled``) holds ``x_t``: the
  guard ``x_t >= dmin(t)`` is on its edges that fire ``t``, ``x_t <= dmax``
  on ``enabled``, the resets on its edges into ``enabled``. Processes
  ``Y`` and ``Z`` hold the episode clocks: their location is the class of
  ``rule`` (of ``ghost``), a class being a value of ``R`` or ``free`` for
  none, with ``y <= R`` (``z <= R``) as its invariant. ``Y``'s edges reset
  ``y`` when a rule starts to apply, and copy ``z := y`` (then ``y := 0``)
  when a ghost is created; ``Z``'s edge of that step resets ``z`` first, a
  reset the copy overwrites (TChecker applies a synchronisation's updates
  in the order the ``sync`` lists them, and the export lists ``Z`` before
  ``Y``), written so that the tools' clock bounds see ``z`` as assigned,
  not carried, on entering a ghost. So a clock is *inactive* (never read
  before its next reset) exactly where section 3 does not read it, and
  the tools keep no zone apart by its value there.
- Every move of a monitor, of ``Y`` or of ``Z`` is a synchronisation with
  the edge of ``W`` that causes it, and it is *deterministic*: the edge of
  ``W`` knows from its guard and update where the process goes
  (``enable``, ``off``, ``fire_on``, ``rule_R0``, ...), or, when that
  depends on features the edge leaves alone, the process's edges for that
  one event carry the deciding guard on the state before the edge (the
  tools evaluate every guard of a synchronised step before its updates).
  No target is chosen by an invariant that filters it, and no location
  invariant mentions an integer: a step costs the tools one candidate, as
  in a model written by hand. Where ``W``'s guard decides a monitor's (or
  ``Z``'s) location, the edge also synchronises with a self-loop there
  (``is_on``, ``is_off``, ``no_ghost``, ``ghosting``: the model's
  ``pruning``) so that TChecker discards the edge by locations alone; the
  UPPAAL export leaves those out (a broadcast does not wait for a
  receiver, and ``W``'s guard says as much).
- Several initial states: committed locations before ``run`` choose the
  features INITIAL leaves open, one edge per allowed value; the edge into
  ``run`` (``begin``) places the monitors, ``Z`` and ``Y``.

The expressions are kept as a small tree (:data:`Cond`, :data:`Term`) so
that :mod:`.tchecker` and :mod:`.uppaal` print each in their syntax.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Union

from ..language.model import Plan, Transition
from ..semantics.closedloop import ClosedLoop, build_closed_loop
from .common import MAX_CONSTANT, constant_too_large, identifier

__all__ = ["SymbolicModel", "Process", "Location", "SymEdge", "symbolic_model",
           "In", "Not", "Cmp", "Clk", "Var", "Const", "Ite"]


# -- expressions ------------------------------------------------------------------
@dataclass(frozen=True)
class In:
    """``var`` (a variable's name, or a term) holds one of ``allowed`` out of ``0..size-1``."""
    var: "str | Term"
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



# -- the network ------------------------------------------------------------------
@dataclass(frozen=True)
class Location:
    name: str
    invariant: Cond = ()
    initial: bool = False
    committed: bool = False
    failure: bool = False


@dataclass(frozen=True)
class SymEdge:
    """One edge of a process. ``statements`` in order: ``("let", name,
    term)`` (a local integer, first), ``("reset", clock, cond)`` (``cond``
    ``()`` unconditional), ``("ghost",)`` (``z := y``, then ``y := 0``),
    ``("clear", clock)`` (a reset whose value the same step overwrites:
    written for TChecker's clock bounds only), ``("set", var, term)``. An edge of ``W`` names in ``syncs`` the
    ``(process, event)`` edges that move with it, and in ``fire_guard`` the
    clock guard of the transition it fires, which TChecker reads on the
    monitor's edges and UPPAAL on ``W``'s."""
    event: str
    source: str
    target: str
    guard: Cond
    statements: tuple
    comment: str = ""
    syncs: tuple[tuple[str, str], ...] = ()
    fire_guard: Cond = ()


@dataclass
class Process:
    name: str
    comment: str
    locations: list[Location] = field(default_factory=list)
    edges: list[SymEdge] = field(default_factory=list)


@dataclass
class SymbolicModel:
    loop: ClosedLoop
    name: str
    plan_name: str
    features: list[tuple[str, int, int, str]] = field(default_factory=list)  # var, size, initial, comment
    none: int = 0  # the value of rule/ghost for "none"
    clocks: list[str] = field(default_factory=list)  # transition clocks, then y, z
    episode: bool = False
    #: ``W`` first, then the monitors, then ``Z`` and ``Y``
    processes: list[Process] = field(default_factory=list)
    #: ``(process, event)`` moves that change nothing: self-loops that only
    #: let TChecker discard an edge of ``W`` by locations
    pruning: set[tuple[str, str]] = field(default_factory=set)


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


_DISABLED, _ENABLED, _BOOT = "disabled", "enabled", "boot"
#: The monitor's moves shared by every edge of ``W``: ``(source, target, resets, fires)``.
_MONITOR_MOVES = {
    "enable": ((_DISABLED, _ENABLED, True, False),),
    "disable": ((_ENABLED, _DISABLED, False, False),),
    "on": ((_DISABLED, _ENABLED, True, False), (_ENABLED, _ENABLED, False, False)),
    "off": ((_DISABLED, _DISABLED, False, False), (_ENABLED, _DISABLED, False, False)),
    "fire_on": ((_ENABLED, _ENABLED, True, True),),
    "fire_off": ((_ENABLED, _DISABLED, False, True),),
    "fire_fail": ((_ENABLED, _ENABLED, False, True),),
    "is_on": ((_ENABLED, _ENABLED, False, False),),
    "is_off": ((_DISABLED, _DISABLED, False, False),),
}


class _Monitor:
    """The process holding the clock of one transition (module docstring)."""

    def __init__(self, transition: Transition, clock: str, pre: Literals, bound: Cond, fire: Cond) -> None:
        self.transition, self.clock, self.pre, self.fire = transition, clock, pre, fire
        self.process = Process(identifier("M_" + clock),
                               f"the clock of {transition.name}: reset when it becomes enabled or fires"
                               + (", x <= dmax(r) while enabled" if bound else ""),
                               [Location(_BOOT, initial=True), Location(_DISABLED), Location(_ENABLED, bound)])
        self.shared: set[str] = set()

    def move(self, event: str) -> tuple[str, str]:
        """The shared move ``event`` (:data:`_MONITOR_MOVES`), made on first use."""
        if event not in self.shared:
            self.shared.add(event)
            for source, target, resets, fires in _MONITOR_MOVES[event]:
                self.process.edges.append(SymEdge(event, source, target, self.fire if fires else (),
                                                  (("reset", self.clock, ()),) if resets else ()))
        return self.process.name, event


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
        self.events: dict[str, None] = dict.fromkeys(_MONITOR_MOVES)  # the monitors' shared events
        #: every time constant written, with the transition whose delay it is (None: a response bound)
        self.constants: list[tuple[int, Transition | None]] = []
        self.monitors: dict[str, _Monitor] = {}
        self.pruning: set[tuple[str, str]] = set()
        self.W = Process("W", "the world: one edge per transition and outcome")

    # expressions
    def cond(self, literals: Literals) -> Cond:
        return tuple(In(self.var[k], allowed, self.sizes[k]) for k, allowed in literals)

    def negation(self, literals: Literals) -> Cond:
        if len(literals) == 1:
            k, allowed = literals[0]
            return (In(self.var[k], frozenset(range(self.sizes[k])) - allowed, self.sizes[k]),)
        return (Not(self.cond(literals)),)

    def pieces(self, literals: Literals) -> list[Literals]:
        """The negation of a conjunction ``l1 .. lj`` as disjoint
        conjunctions ``l1 .. l(m-1), not lm``."""
        out = []
        for m, (k, allowed) in enumerate(literals):
            rest = frozenset(range(self.sizes[k])) - allowed
            if rest:
                out.append(literals[:m] + ((k, rest),))
        return out

    def chain(self, assigned: dict[int, int], known: dict[int, frozenset[int]]) -> tuple[Term, list[int]]:
        """``rule(s')`` as a term over the state before the edge, and the
        values it may take (``none`` for no rule)."""
        entries: list[tuple[Cond, int]] = []
        known = dict(known)
        for i, tests in enumerate(self.tests):
            for cube in tests:
                residual = _simplify(cube, assigned, known)
                if residual is False:
                    continue
                if residual is True:
                    return self._chain(entries, Const(i)), sorted({i for _, i in entries} | {i})
                entries.append((self.cond(residual), i))
                if len(residual) == 1:  # past this entry, its one literal is false
                    k, allowed = residual[0]
                    known[k] = known.get(k, frozenset(range(self.sizes[k]))) - allowed
        return self._chain(entries, Const(self.none)), sorted({i for _, i in entries} | {self.none})

    @staticmethod
    def _chain(entries: list[tuple[Cond, int]], last: Term) -> Term:
        term = last
        for cond, i in reversed(entries):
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

    def ticks(self, seconds, transition: Transition | None = None) -> int:
        """``seconds`` in ticks, remembered with what it is a delay of."""
        value = self.loop.ticks(seconds)
        self.constants.append((value, transition))
        return value

    # the monitors of the transition clocks
    def monitor_syncs(self, event: str, assigned: dict[int, int], known: dict[int, frozenset[int]],
                      fired: str | None, failure: bool = False) -> list[tuple[str, str]]:
        """The monitors' moves with one edge of ``W`` (section 3, edge kind 1:
        ``x_u`` resets when ``u`` is enabled after the edge and fired or was
        disabled before). ``known`` is what the edge's guard says of the
        features it does not assign; ``failure``: the edge goes to FAILURE."""
        syncs = []
        for name, monitor in self.monitors.items():
            pre = monitor.pre
            before = _simplify(pre, {}, known)
            if name == fired:
                if failure:
                    syncs.append(monitor.move("fire_fail"))
                    continue
                after = _simplify(pre, assigned, known)
                if after is True or after is False:
                    syncs.append(monitor.move("fire_on" if after else "fire_off"))
                else:
                    syncs.append(self.guarded_moves(monitor, event, (_ENABLED,), after, fired=True))
                continue
            if not any(k in assigned for k, _ in pre) or failure:
                if before is True or before is False:
                    syncs.append(monitor.move("is_on" if before else "is_off"))
                continue
            after = _simplify(pre, assigned, known)
            if after is True:
                syncs.append(monitor.move({True: "is_on", False: "enable"}.get(before, "on")))
            elif after is False:
                syncs.append(monitor.move({True: "disable", False: "is_off"}.get(before, "off")))
            else:
                sources = {True: (_ENABLED,), False: (_DISABLED,)}.get(before, (_DISABLED, _ENABLED))
                syncs.append(self.guarded_moves(monitor, event, sources, after))
        return syncs

    def guarded_moves(self, monitor: _Monitor, event: str, sources: tuple[str, ...], after: Literals,
                      fired: bool = False) -> tuple[str, str]:
        """Moves for one edge of ``W`` whose monitor's next location depends
        on features the edge leaves alone: ``after`` decides, read before the
        edge (those features keep their values)."""
        fire = monitor.fire if fired else ()
        for source in sources:
            reset = (("reset", monitor.clock, ()),) if fired or source != _ENABLED else ()
            monitor.process.edges.append(SymEdge(event, source, _ENABLED, self.cond(after) + fire, reset))
            for piece in self.pieces(after):
                monitor.process.edges.append(SymEdge(event, source, _DISABLED, self.cond(piece) + fire, ()))
        return monitor.process.name, event

    # the controller: y and z, with the classes of rule and ghost
    def controller(self) -> None:
        """Processes ``Z`` and ``Y``: one location per class of the ghost's
        (the rule's) response bound, and ``free`` for none."""
        classes: dict[int, list[int]] = {}
        for i, response in enumerate(self.loop.response):
            classes.setdefault(self.ticks(response), []).append(i)
        self.bounds = sorted(classes)
        self.class_rules = [classes[b] for b in self.bounds]
        self.class_of: dict[int, int | None] = {i: n for n, rules in enumerate(self.class_rules) for i in rules}
        self.class_of[self.none] = None
        self.kinds: list[int | None] = [None, *range(len(self.bounds))]
        self.Z = Process("Z", "the ghost's episode clock z: z <= R_g while a ghost is pending (z := y at its creation)",
                         [Location(_BOOT, initial=True)])
        self.Y = Process("Y", "the rule's episode clock y: y <= R_rule(s) while a rule applies",
                         [Location(_BOOT, initial=True)])
        for process, clock in ((self.Z, "z"), (self.Y, "y")):
            process.locations += [Location(self.c_name(n), () if n is None else (Clk(clock, "<=", self.bounds[n]),))
                                  for n in self.kinds]
        self.c_shared: dict[tuple, str] = {}

    @staticmethod
    def c_name(n: int | None) -> str:
        return "free" if n is None else f"R{n}"

    def classes(self, rules) -> list[int | None]:
        return sorted({self.class_of[i] for i in rules}, key=lambda n: -1 if n is None else n)

    def shared(self, process: Process, key: tuple, name: str, edges: list[tuple]) -> tuple[str, str]:
        """A move of ``Y`` or ``Z`` made alike by several edges of ``W``:
        ``edges`` ``(source, target, guard, statements)``, made once."""
        event = self.c_shared.get((process.name, key))
        if event is None:
            event = self.c_shared[(process.name, key)] = self.event(name)
            process.edges += [SymEdge(event, *edge) for edge in edges]
        return process.name, event

    def y_sync(self, event: str, kind: str, new: Term, values: list[int], before: list[int]) -> tuple[str, str]:
        """``Y``'s move with one edge of ``W`` whose rule becomes ``new`` (a
        term over the state before, taking one of ``values``), the rule
        before being one of ``before``. ``kind`` ``rule``: ``y`` resets when a
        rule starts to apply (from ``free``; an edge of ``W`` resets it when
        the rule changes otherwise); ``ghost``: a ghost of the rule is
        created, ``z := y`` then ``y := 0`` (``Z`` has cleared ``z`` first,
        so that the tools see ``z`` unread while no ghost is pending). The
        move is shared when the new rule's class is known, else each target
        has the guard that says it."""
        targets = self.classes(values)
        sources = [a for a in self.classes(before) if kind != "ghost" or a is not None]

        def statements(a: int | None, n: int | None) -> tuple:
            if kind == "ghost":
                return (("ghost",),)
            return (("reset", "y", ()),) if a is None and n is not None else ()  # a rule starts to apply

        if len(targets) == 1:
            n = targets[0]
            return self.shared(self.Y, (kind, n, tuple(sources)), f"{kind}_{self.c_name(n)}",
                               [(self.c_name(a), self.c_name(n), (), statements(a, n)) for a in sources])
        for a in sources:
            for n in targets:
                rules = self.class_rules[n] if n is not None else [self.none]
                self.Y.edges.append(SymEdge(event, self.c_name(a), self.c_name(n),
                                            (In(new, frozenset(rules), self.none + 1),), statements(a, n)))
        return "Y", event

    def z_sync(self, kind: str, rules: list[int] | None = None) -> tuple[str, str]:
        """``Z``'s move: ``ghost`` (created: to the class of the rule before
        the edge, ``z`` cleared for ``Y``'s copy), ``land`` (the ghost of one
        of ``rules`` lands), ``no_ghost`` / ``ghosting`` (self-loops that
        only let TChecker discard edges by locations)."""
        classes = [n for n in self.kinds if n is not None]
        if kind == "ghost":
            return self.shared(self.Z, ("ghost",), "ghost_created", [
                (self.c_name(None), self.c_name(n),
                 () if len(classes) == 1 else self.member("rule", self.class_rules[n]), (("clear", "z"),))
                for n in classes])
        if kind == "land":
            sources = self.classes(rules)
            return self.shared(self.Z, ("land", tuple(sources)), "land",
                               [(self.c_name(n), self.c_name(None), (), ()) for n in sources])
        if kind == "no_ghost":
            sync = self.shared(self.Z, ("no_ghost",), "no_ghost", [(self.c_name(None), self.c_name(None), (), ())])
        else:
            sources = self.classes(rules)
            sync = self.shared(self.Z, ("ghosting", tuple(sources)), "ghosting",
                               [(self.c_name(n), self.c_name(n), (), ()) for n in sources])
        self.pruning.add(sync)
        return sync

    # the model
    def build(self) -> SymbolicModel:
        loop, plan = self.loop, self.plan
        base = plan.domain.name or Path(str(plan.path)).stem
        model = SymbolicModel(loop=loop, name=identifier("circa_" + base), plan_name=Path(str(plan.path)).name,
                              none=self.none)
        initial = _known(self.world.compile(plan.domain.initial))
        choices: list[tuple[str, list[int]]] = []
        for k, feature in enumerate(self.world.features):
            allowed = sorted(initial.get(k, frozenset(range(self.sizes[k]))))
            if not allowed:
                allowed = [0]  # INITIAL is unsatisfiable: the start location has no way out
                choices.append((self.var[k], []))
            elif len(allowed) > 1:
                choices.append((self.var[k], allowed))
            values = " ".join(f"{j}={v}" for j, v in enumerate(feature.values))
            model.features.append((self.var[k], self.sizes[k], allowed[0], f"{feature.name}: {values}"))
        model.clocks = [self.clock[t.name] for t in loop.clocked]
        model.episode = bool(self.rules)
        if model.episode:
            model.clocks += ["y", "z"]
        run_invariant: list = []
        for t in loop.clocked:
            clock = self.clock[t.name]
            bound = (Clk(clock, "<=", self.ticks(t.dmax, t)),) if t.dmax is not None else ()
            fire: Cond = (Clk(clock, ">=", self.ticks(t.dmin, t)),) if t.dmin > 0 else ()
            if not self.pre[t.name]:
                run_invariant += bound  # always enabled: its clock is always read
                continue
            self.monitors[t.name] = _Monitor(t, clock, self.pre[t.name], bound, fire)
        W = self.W
        W.locations.append(Location("start", initial=True, committed=True))
        W.locations += [Location(f"start_{j}", committed=True) for j in range(1, len(choices) + 1)]
        W.locations += [Location("run", tuple(run_invariant)), Location("failure", failure=True)]
        for j, (var, values) in enumerate(choices):
            source = "start" if j == 0 else f"start_{j}"
            W.edges += [SymEdge("choose_initial", source, f"start_{j + 1}", (), (("set", var, Const(value)),),
                                "an initial state") for value in values]
        if self.rules:
            self.controller()
        self._begin(f"start_{len(choices)}" if choices else "start", initial)
        self._nonvolitional()
        self._actions()
        self._ambiguity()
        # Z before Y: in a step that creates a ghost, Z clears z before Y copies z := y
        model.processes = [W, *(m.process for m in self.monitors.values()), *([self.Z, self.Y] if self.rules else [])]
        model.pruning = self.pruning | {(m.process.name, event) for m in self.monitors.values()
                                        for event in ("is_on", "is_off")}
        order = {process.name: k for k, process in enumerate(model.processes)}
        W.edges = [replace(edge, syncs=tuple(sorted(edge.syncs, key=lambda sync: order[sync[0]])))
                   for edge in W.edges]
        largest, transition = max(self.constants, key=lambda c: c[0], default=(0, None))
        if largest > MAX_CONSTANT:
            raise constant_too_large(plan, loop, largest, transition)
        return model

    def _begin(self, start: str, initial: dict[int, frozenset[int]]) -> None:
        """The edge into ``run``: the monitors, ``Z`` and ``Y`` leave ``boot``
        for the locations of the initial state (all clocks are 0)."""
        event = self.event("begin")
        syncs = []
        for monitor in self.monitors.values():
            now = _simplify(monitor.pre, {}, initial)
            cases = [(_ENABLED, ())] if now is True else [(_DISABLED, ())] if now is False else \
                [(_ENABLED, self.cond(now))] + [(_DISABLED, self.cond(p)) for p in self.pieces(now)]
            monitor.process.edges += [SymEdge(event, _BOOT, target, guard, ()) for target, guard in cases]
            syncs.append((monitor.process.name, event))
        statements: tuple = ()
        if self.rules:
            rule, values = self.chain({}, initial)
            statements = (("set", "rule", rule),)
            targets = self.classes(values)
            for n in targets:
                guard = () if len(targets) == 1 else (In(rule, frozenset(self.class_rules[n] if n is not None
                                                                         else [self.none]), self.none + 1),)
                self.Y.edges.append(SymEdge(event, _BOOT, self.c_name(n), guard, ()))
            self.Z.edges.append(SymEdge(event, _BOOT, self.c_name(None), (), ()))
            syncs += [("Z", event), ("Y", event)]
        self.W.edges.append(SymEdge(event, start, "run", (), statements,
                                    "the initial state is chosen: the monitors, Z and Y take their places",
                                    tuple(syncs)))

    def _nonvolitional(self) -> None:
        """Section 3, edge kind 1: one edge per transition and outcome, and
        the second one creating a ghost where the rule may change."""
        ghost_none = Cmp(Var("ghost"), "==", Const(self.none))
        for t in self.loop.nonvolitional:
            pre = self.pre[t.name]
            known = _known(pre)
            guard = self.cond(pre)
            monitored = t.name in self.monitors
            fire: Cond = self.monitors[t.name].fire if monitored else ()
            if t.has_clock and t.dmin > 0 and not monitored:
                guard += (Clk(self.clock[t.name], ">=", self.ticks(t.dmin, t)),)
            for k, effect in enumerate(self.effects[t.name]):
                what = f"{t.kind} {t.name}, outcome {k}"
                event = self.event(f"{t.name}_{k}")
                if effect is None:
                    syncs = self.monitor_syncs(event, {}, known, t.name, failure=True)
                    self.W.edges.append(SymEdge(event, "run", "failure", guard, (), what + ": failure",
                                                tuple(syncs), fire))
                    continue
                assigned = dict(effect)
                resets = self.unmonitored_resets(assigned, known, t.name)
                sets = [("set", self.var[f], Const(v)) for f, v in effect]
                changes = bool(self.rules) and bool(self.rule_features & set(assigned))
                statements: list = resets + sets
                syncs = self.monitor_syncs(event, assigned, known, t.name)
                if changes:
                    new, values = self.chain(assigned, known)
                    statements = [("let", "new_rule", new), ("reset", "y", (Cmp(Var("new_rule"), "!=", Var("rule")),))]
                    statements += resets + sets + [("set", "rule", Var("new_rule"))]
                    before = self.chain({}, known)[1]
                    syncs.append(self.y_sync(event, "rule", new, values, before))
                self.W.edges.append(SymEdge(event, "run", "run", guard, tuple(statements),
                                            what + " (the ghost, if any, is kept)", tuple(syncs), fire))
                if changes and any(i != self.none for i in before):  # else no rule applies before: no ghost
                    ghost_event = self.event(f"{t.name}_{k}_ghost")
                    ghost_guard = guard + (ghost_none, Cmp(Var("rule"), "!=", Const(self.none)),
                                           Cmp(new, "!=", Var("rule")))
                    statements = [("set", "ghost", Var("rule"))] + resets + sets + [("set", "rule", new)]
                    syncs = self.monitor_syncs(ghost_event, assigned, known, t.name)
                    syncs += [self.z_sync("ghost"), self.y_sync(ghost_event, "ghost", new, values, before)]
                    self.W.edges.append(SymEdge(ghost_event, "run", "run", ghost_guard, tuple(statements),
                                                what + ": leaves the rule's region with its action in flight, "
                                                       "a ghost is created (z := y)", tuple(syncs), fire))

    def unmonitored_resets(self, assigned: dict[int, int], known: dict[int, frozenset[int]],
                           fired: str | None) -> list[tuple]:
        """The clocks of transitions without a precondition (always enabled,
        so kept by ``W``): reset when fired."""
        return [("reset", self.clock[u.name], ()) for u in self.loop.clocked
                if u.name == fired and u.name not in self.monitors]

    def _actions(self) -> None:
        """Section 3, edge kinds 2 and 3, per action: the current action of
        its rules (no ghost pending; ``y`` resets) and their pending ghost
        (``y`` resets iff the rule changes); to FAILURE if inappropriate."""
        by_action: dict[str, list[int]] = {}
        for i, action in enumerate(self.loop.actions):
            by_action.setdefault(action.name, []).append(i)
        for name, rules in by_action.items():
            pre = self.pre[name]
            known = _known(pre)
            for kind in ("action", "ghost"):
                var = "rule" if kind == "action" else "ghost"
                base = self.member(var, rules)
                if kind == "action":
                    base += (Cmp(Var("ghost"), "==", Const(self.none)),)
                prefix = "" if kind == "action" else "ghost_"
                what = f"{'current action' if kind == 'action' else 'pending ghost'} {name}"
                # no ghost pending / the ghost of one of these rules: said by Z's location too
                pruning = [self.z_sync("no_ghost") if kind == "action" else self.z_sync("ghosting", rules)]
                if pre:
                    event = self.event(f"{prefix}{name}_inappropriate")
                    negated = _known(self.pieces(pre)[0]) if len(pre) == 1 else {}
                    syncs = self.monitor_syncs(event, {}, negated, None, failure=True) + pruning
                    self.W.edges.append(SymEdge(event, "run", "failure", base + self.negation(pre), (),
                                                what + ": inappropriate", tuple(syncs)))
                guard = base + self.cond(pre)
                for k, effect in enumerate(self.effects[name]):
                    event = self.event(f"{prefix}{name}_{k}")
                    if effect is None:
                        syncs = self.monitor_syncs(event, {}, known, None, failure=True) + pruning
                        self.W.edges.append(SymEdge(event, "run", "failure", guard, (),
                                                    what + f", outcome {k}: failure", tuple(syncs)))
                        continue
                    assigned = dict(effect)
                    sets = [("set", self.var[f], Const(v)) for f, v in effect]
                    syncs = self.monitor_syncs(event, assigned, known, None)
                    syncs.append(pruning[0] if kind == "action" else self.z_sync("land", rules))
                    changes = bool(self.rule_features & set(assigned))
                    statements: list = []
                    if changes:
                        new, values = self.chain(assigned, known)
                        statements.append(("let", "new_rule", new))
                    if kind == "action":
                        statements.append(("reset", "y", ()))
                    elif changes:
                        statements.append(("reset", "y", (Cmp(Var("new_rule"), "!=", Var("rule")),)))
                    if kind == "ghost":
                        statements.append(("set", "ghost", Const(self.none)))
                    statements += sets
                    if changes:
                        statements.append(("set", "rule", Var("new_rule")))
                        before = rules if kind == "action" else self.chain({}, known)[1]
                        syncs.append(self.y_sync(event, "rule", new, values, before))
                    self.W.edges.append(SymEdge(event, "run", "run", guard, tuple(statements), what + f", outcome {k}",
                                                tuple(syncs)))

    def _ambiguity(self) -> None:
        """Two rules with different actions hold: ambiguous (section 2)."""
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
                        self.W.edges.append(SymEdge(self.event(f"ambiguous_{a}_{b}"), "run", "failure",
                                                    self.cond(literals), (),
                                                    f"rules {a} and {b} both hold and their actions differ: ambiguous"))


def symbolic_model(plan: Plan) -> SymbolicModel:
    """The symbolic encoding of ``plan``'s closed loop (module docstring)."""
    return _Builder(plan).build()
