"""The counterexample checker: a zone counterexample's every field, re-derived.

SEMANTICS.md section 5 (a counterexample of the exact semantics is a timed
run) and INTERFACE.md section 3 (the trace: numbered steps from an initial
state, each with its transition, kind, timing, the features that changed,
and why the end is a failure). ``circa-verify check TRACE.json`` reads the
verdict object of ``--engine zone --format json`` (or the bare trace), as
:mod:`circa_verify.language.trace_json` writes it, and calls it a valid
counterexample only if the run replays against section 3
(:func:`circa_verify.zones.replay.replay_run`, which shares no code with the
zone engine) to FAILURE or an ambiguous state, and every field says what
the replay recomputes:

- the verdict object: ``verdict`` is ``violation``, ``engine`` is the
  trace's (or ``exact``, with the ``route`` that found the violation, a zone
  route, and the zone engine's trace); ``plan`` names the plan (it is how the plan is found) and
  ``stats`` holds the search's figures (counts, seconds), informational:
  they cannot be recomputed without the search and are not checked;
- the trace: ``engine`` (``zone``), ``initial`` (every feature once),
  ``initial_rule``, and per step ``step`` (its number), ``transition``,
  ``kind``, ``dmin``/``dmax`` (the transition's, or ``0`` and ``R`` for an
  action or a landing ghost), ``delay``, ``state``, ``failure``,
  ``changed``, ``ghost``, ``rule`` and ``note``; the ``reason``: its
  ``kind``, ``transition``, ``rules``, both sides of the inequality with
  their labels, the false ``precondition``, and ``message``.

The notes and the reason's message are sentences; they are rebuilt here
from the replayed facts, on purpose a second copy of
:mod:`circa_verify.zones.trace`'s (``tests/test_check_mutations.py``
holds the two together on every zone counterexample of the test cases).
No field outside the format is allowed.
"""

from __future__ import annotations

import json
from fractions import Fraction
from typing import Any

from ..language.model import Plan
from ..language.times import exact_text, format_time
from ..results import ROUTES
from ..semantics.bounds import response_bounds
from ..semantics.world import World
from ..zones.replay import TakenEdge, replay_run
from .checker import _Invalid, fields, same

__all__ = ["check_counterexample_data", "VERDICT_FIELDS", "TRACE_FIELDS", "STEP_FIELDS", "REASON_FIELDS"]

#: the routes of engine exact that find a violation (a zone search; :data:`circa_verify.results.ROUTES`)
ZONE_ROUTES = tuple(route for route, engine in ROUTES.items() if engine == "zone")
#: the verdict object around a trace (``--format json``)
VERDICT_FIELDS = ("engine", "plan", "stats", "trace", "verdict")
TRACE_FIELDS = ("engine", "initial", "initial_rule", "steps", "reason")
STEP_FIELDS = ("step", "transition", "kind", "dmin", "dmax", "delay", "state", "failure", "changed", "ghost", "rule",
               "note")
REASON_FIELDS = ("kind", "message", "transition", "rules", "left", "right", "left_label", "right_label",
                 "precondition")


def check_counterexample_data(data: dict[str, Any], plan: Plan, trace) -> tuple[bool, str]:
    """(valid, what was found) for the counterexample ``data`` of ``plan``,
    read as ``trace`` (:func:`~circa_verify.language.trace_json.trace_from_data`)."""
    try:
        return True, _check(data, plan, trace)
    except _Invalid as invalid:
        return False, str(invalid)


def _check_engine(data: dict[str, Any], body: dict[str, Any]) -> None:
    """The verdict object's ``engine`` is its trace's; engine ``exact``
    (INTERFACE.md section 3) answers a violation with the zone engine's
    timed run and says by which zone route (``route``)."""
    route = data.get("route")
    if data["engine"] != "exact":
        if route is not None:
            _fail(f"the verdict object: `route` is {json.dumps(route)}, but only engine exact has a route")
        same("the verdict object", "engine", data["engine"], body.get("engine"), "its trace's engine is")
        return
    if route not in ZONE_ROUTES:
        _fail(f"the verdict object: `route` is {json.dumps(route)}, but an exact violation is found by one of "
              f"{', '.join(ZONE_ROUTES)}")
    same("the trace", "engine", body.get("engine"), "zone", "engine exact reports the zone engine's timed run:")


def _check(data: dict[str, Any], plan: Plan, trace) -> str:
    if "trace" in data:
        fields(data, "the verdict object", VERDICT_FIELDS, optional=("route",))
        same("the verdict object", "verdict", data["verdict"], "violation", "a counterexample's verdict is")
        body = data["trace"]
        if not isinstance(body, dict):
            _fail("the verdict object: `trace` is not an object")
        _check_engine(data, body)
    else:
        body = data
    fields(body, "the trace", TRACE_FIELDS)
    if plan.rules is None:
        _fail("the plan has no controller")
    result = replay_run(plan, trace)
    if not result.ok:
        _fail(result.message)
    if not result.reaches_failure:
        _fail(f"not a counterexample: {result.message}")
    world = World(plan.domain, plan.rules)
    response = response_bounds(plan)
    names = set(world.names)
    initial = body["initial"]
    if set(initial) != names:
        extra = sorted(set(initial) - names)
        _fail(f"the trace: `initial` {'names the unknown feature ' + repr(extra[0]) if extra else 'leaves out a feature'}"
              f" (a state assigns each of {', '.join(world.names)})")
    state = world.encode(initial)
    same("the trace", "initial", initial, world.decode(state), "the initial state is")
    same("the trace", "initial_rule", body["initial_rule"], world.rule_of(state), "the rule of the initial state is")
    steps = body["steps"]
    for number, (item, taken) in enumerate(zip(steps, result.taken), start=1):
        state = _check_step(world, response, number, item, taken)
    if result.ambiguous:
        final = world.encode(initial) if not steps else state
        expected = _ambiguous(world, final)
    else:
        expected = _reason(world, response, result.taken[-1])
    _check_reason(body["reason"], expected)
    return result.message


def _fail(message: str) -> None:
    raise _Invalid(message)


def _check_step(world: World, response, number: int, item: Any, taken: TakenEdge):
    where = f"step {number}"
    fields(item, where, STEP_FIELDS)
    edge = taken.edge
    same(where, "step", item["step"], number, "it is step")
    if edge.kind in ("action", "ghost"):
        rule = taken.ghost if edge.kind == "ghost" else world.rule_of(taken.state)
        dmin, dmax = Fraction(0), response[rule]
    else:
        t = world.domain.transition(edge.transition)
        dmin, dmax = t.dmin, t.dmax
    same(where, "dmin", item["dmin"], exact_text(dmin), f"dmin of {edge.transition} is")
    same(where, "dmax", item["dmax"], exact_text(dmax), f"dmax of {edge.transition} is")
    if item["failure"] is not (edge.target is None):
        _fail(f"{where}: `failure` is {json.dumps(item['failure'])} but the step reaches "
              f"{'FAILURE' if edge.target is None else 'a state, not FAILURE'}")
    if item["state"] is not None and set(item["state"]) != set(world.names):
        _fail(f"{where}: `state` does not assign each feature once ({', '.join(world.names)})")
    before = world.decode(taken.state)
    after = None if edge.target is None else world.decode(edge.target)
    same(where, "state", item["state"], after, "the state it reaches is")
    changed = [] if after is None else [{"feature": f, "from": before[f], "to": after[f]}
                                        for f in world.names if before[f] != after[f]]
    same(where, "changed", item["changed"], changed, "the features that change are")
    ghost = None if edge.ghost is None or edge.target is None else world.action_of(edge.ghost).name
    same(where, "ghost", item["ghost"], ghost, "the pending ghost after it is")
    same(where, "rule", item["rule"], None if edge.target is None else world.rule_of(edge.target),
         "the rule of the state it reaches is")
    notes = []
    if edge.copy_z:
        notes.append(f"{world.action_of(world.rule_of(taken.state)).name} was already executing: a ghost is pending")
    if edge.kind == "ghost":
        notes.append("the ghost lands")
    if edge.guard is not None:
        notes.append(f"{edge.guard[0]} = {format_time(taken.clocks[edge.guard[0]])}")
    same(where, "note", item["note"], "; ".join(notes) or None, "the replay's note is")
    return edge.target


def _check_reason(stated: Any, expected: dict[str, Any]) -> None:
    fields(stated, "the reason", REASON_FIELDS)
    for name in REASON_FIELDS:
        same("the reason", name, stated[name], expected[name], "the replay finds")


def _reason_data(kind: str, message: str, *, transition=None, rules=(), left=None, right=None,
                 left_label=None, right_label=None, precondition=None) -> dict[str, Any]:
    return {"kind": kind, "message": message, "transition": transition, "rules": list(rules),
            "left": exact_text(left), "right": exact_text(right), "left_label": left_label,
            "right_label": right_label, "precondition": precondition}


def _ambiguous(world: World, state) -> dict[str, Any]:
    a, b = world.ambiguity(state)  # type: ignore[misc]
    rules = world.rules
    return _reason_data("ambiguous", f"rules {a} ({rules[a].action}) and {b} ({rules[b].action}) both hold in "
                                     f"{world.describe(state)}", rules=(a, b))


def _reason(world: World, response, taken: TakenEdge) -> dict[str, Any]:
    """Why the last edge, to FAILURE, is a failure (the replay's own words)."""
    edge, state, ghost, clocks = taken.edge, taken.state, taken.ghost, taken.clocks
    rule = world.rule_of(state)
    if edge.inappropriate:
        action = world.domain.transition(edge.transition)
        values = world.decode(state)
        false = [lit for lit in action.pre if not lit.holds(values[lit.feature])]
        pre = " ".join(str(lit) for lit in false)
        who = (f"the ghost of {action.name} (rule {ghost}), started before the world left its rule's region,"
               if edge.kind == "ghost" else f"{action.name} (rule {rule})")
        found = ", ".join(f"{lit.feature}={values[lit.feature]}" for lit in false)
        return _reason_data("inappropriate-action", f"{who} takes effect where its precondition {pre} is false ({found})",
                            transition=action.name, rules=(ghost if edge.kind == "ghost" else rule,), precondition=pre)
    if edge.kind in ("action", "ghost"):
        who = ghost if edge.kind == "ghost" else rule
        return _reason_data("failure-outcome", f"{edge.transition} (rule {who}) has the outcome failure",
                            transition=edge.transition, rules=(who,))
    t = world.domain.transition(edge.transition)
    rules = (rule,) if rule is not None else ()
    if t.dmin > 0:
        x = clocks[f"x({t.name})"]
        parts = [f"{t.name} fires at {format_time(x)} after it became enabled (MIN-DELAY {format_time(t.dmin)})"]
        if ghost is not None:
            parts.append(f"the ghost of {world.action_of(ghost).name} (rule {ghost}) is still pending "
                         f"({format_time(clocks['z'])} into its episode, R = {format_time(response[ghost])}), "
                         f"so no action can run")
        elif rule is None:
            parts.append("no rule applies in this state")
        else:
            y, bound, action = clocks["y"], response[rule], world.action_of(rule)
            outcomes = world.outcomes(action, state) if world.enabled(action, state) else ()
            if outcomes and not all(s is None or not world.enabled(t, s) for s in outcomes):
                parts.append(f"{action.name} (rule {rule}) leaves {t.name} enabled, so its clock keeps running across it")
            else:
                text = (f"{action.name} (rule {rule}) was due by R = {format_time(bound)} into its episode, "
                        f"which had run {format_time(y)}")
                parts.append(text + (" (a tie: preemption needs <)" if y == bound else ""))
        return _reason_data("deadline", "; ".join(parts), transition=t.name, rules=rules, left=x, right=t.dmin,
                            left_label=f"x({t.name})", right_label=f"MIN-DELAY({t.name})")
    where = "no rule applies" if rule is None else f"rule {rule} ({world.action_of(rule).name}) applies"
    return _reason_data("failure-outcome", f"{t.name} ({t.kind}, no minimum delay) goes to failure; {where}",
                        transition=t.name, rules=rules)
