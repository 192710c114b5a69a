"""The timing parameters of a plan, their legal ranges, and the plan with
one of them set to an exact value (issue 14, item 1).

A parameter is one number of the model that ``circa-verify margin`` moves
while every other is held (SEMANTICS.md sections 1 and 2):

- ``min-delay(t)``: ``MIN-DELAY`` of a TEMPORAL or RELIABLE-TEMPORAL ``t``
  (its ``dmin``); legal from 0 (closed) up to its ``MAX-DELAY`` when it is
  reliable (closed), else unbounded;
- ``max-delay(t)``: ``MAX-DELAY`` of a RELIABLE-TEMPORAL (its ``dmax``);
  legal from its ``MIN-DELAY`` (closed), and above 0 (open when the
  ``MIN-DELAY`` is 0: INTERFACE.md section 1 wants ``MAX > 0``), unbounded
  upwards;
- ``wcet(a)``: ``WORST-CASE-EXEC-TIME`` of a controller action ``a``;
  above 0 (open: the language wants it positive, so every runtime
  ``r_i = test_time + wcet_i`` stays positive), and at most what a response
  bound the plan states for ``a`` leaves: ``R(a) - test_time`` (a stated
  ``R`` below ``r_i`` is bad input, section 2);
- ``test-time``: the schedule's test time, from 0 (closed) to the least
  ``R(a) - wcet(a)`` over the stated bounds;
- ``response(a)``: a response bound the plan states for ``a``, from the
  largest runtime of ``a``'s rules (closed) upwards.

The plan at a value is built from the loaded model's frozen dataclasses
(:func:`with_value`); the response bounds ``R_i`` of the new plan are then
computed where they always are, :func:`circa_verify.semantics.bounds.response_bounds`,
by the engine that verifies it. Nothing is re-parsed.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Sequence

from ..language.errors import InputError, did_you_mean
from ..language.model import Domain, Kind, Plan, canon_name
from ..results import MARGIN_KINDS
from ..semantics.bounds import rule_runtimes, rule_timings

__all__ = ["Parameter", "ParameterRange", "plan_parameters", "parse_parameter", "select_parameters",
           "with_value", "parameter_range", "time_grid", "HURTING", "parameter_label"]

#: The way each kind hurts a plan: -1 down (a delay that may be shorter),
#: +1 up (a longer execution, test or response, a later reliable deadline).
HURTING: dict[str, int] = {"min-delay": -1, "max-delay": +1, "wcet": +1, "test-time": +1, "response": +1}

_LABELS = {"min-delay": "MIN-DELAY of {}", "max-delay": "MAX-DELAY of {}", "wcet": "WORST-CASE-EXEC-TIME of {}",
           "test-time": "the test time", "response": "the response bound of {}"}


@dataclass(frozen=True)
class Parameter:
    """One timing parameter: ``kind`` (of :data:`MARGIN_KINDS`), ``name``
    (the transition or action; None for ``test-time``) and its ``value`` in
    the plan (exact seconds)."""

    kind: str
    name: str | None
    value: Fraction

    @property
    def selector(self) -> str:
        """How ``--param`` names it: ``wcet(answer-1)``, ``test-time``."""
        return self.kind if self.name is None else f"{self.kind}({self.name})"


def parameter_label(kind: str, name: str | None) -> str:
    """The parameter as a person reads it: ``WORST-CASE-EXEC-TIME of grab``."""
    return _LABELS[kind].format(name)


@dataclass(frozen=True)
class ParameterRange:
    """The legal values of a parameter, all others held: from ``low`` to
    ``high`` (None: unbounded), each end closed unless ``*_open``."""

    low: Fraction
    low_open: bool
    high: Fraction | None
    high_open: bool = False

    def contains(self, value: Fraction) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        if self.high is None:
            return above
        return above and (value < self.high if self.high_open else value <= self.high)


def _controller_actions(plan: Plan) -> list[str]:
    """The actions the controller's rules do, in rule order, once each."""
    seen: list[str] = []
    for rule in plan.iter_rules():
        if rule.action not in seen:
            seen.append(rule.action)
    return seen


def plan_parameters(plan: Plan) -> tuple[Parameter, ...]:
    """Every timing parameter of a plan with a controller, in a fixed order:
    the temporals' delays in domain order, the actions' execution times in
    rule order, the test time, the stated response bounds in plan order.

    >>> from circa_verify.api import load_plan
    >>> [p.selector for p in plan_parameters(load_plan("models/puma.yaml"))][:2]
    ['min-delay(emergency-failure)', 'min-delay(part-falls-off-conveyor)']
    """
    if plan.rules is None:
        raise ValueError("the plan has no controller")
    found: list[Parameter] = []
    for t in plan.domain.transitions:
        if t.kind in (Kind.TEMPORAL, Kind.RELIABLE):
            found.append(Parameter("min-delay", t.name, t.dmin))
    for t in plan.domain.transitions:
        if t.kind is Kind.RELIABLE and t.max_delay is not None:
            found.append(Parameter("max-delay", t.name, t.max_delay))
    for action in _controller_actions(plan):
        found.append(Parameter("wcet", action, plan.domain.transition(action).wcet or Fraction(0)))
    found.append(Parameter("test-time", None, plan.schedule.test_time))
    for action, bound in plan.response:
        found.append(Parameter("response", action, bound))
    return tuple(found)


_SELECTOR = re.compile(r"\s*([A-Za-z][A-Za-z_-]*)\s*(?:\(\s*([^()]*?)\s*\))?\s*")


def parse_parameter(text: str, plan: Plan, available: Sequence[Parameter] | None = None) -> Parameter:
    """The parameter ``--param`` names: ``min-delay(alarm-3-missed)``,
    ``wcet(answer-1)``, ``test-time``. Names are case-insensitive and may
    use ``_`` for ``-``, as in the domain language.

    Raises
    ------
    InputError
        Malformed text, an unknown kind, a name the plan does not have for
        that kind (with the closest names), or a name given to ``test-time``.
    """
    available = plan_parameters(plan) if available is None else available
    match = _SELECTOR.fullmatch(text)
    shape = "write KIND(NAME), e.g. wcet(grab), min-delay(emergency-failure), or test-time"
    if match is None:
        raise InputError(f"--param {text!r} is not KIND(NAME)", hint=shape)
    kind, name = match.group(1).lower().replace("_", "-"), match.group(2)
    if kind not in MARGIN_KINDS:
        raise InputError(f"--param {text!r}: unknown parameter kind {kind!r}: "
                         f"{did_you_mean(kind, MARGIN_KINDS, 'kinds')}", hint="the kinds: " + ", ".join(MARGIN_KINDS))
    names = [p.name for p in available if p.kind == kind]
    if kind == "test-time":
        if name:
            raise InputError(f"--param {text!r}: the test time is the schedule's, it takes no name",
                             hint="write --param test-time")
        return next(p for p in available if p.kind == kind)
    if not name:
        listed = ", ".join(f"{kind}({n})" for n in names[:6]) + (", ..." if len(names) > 6 else "")
        raise InputError(f"--param {text!r}: {kind} names a {'transition' if 'delay' in kind else 'action'}",
                         hint=f"e.g. {listed}" if names else f"this plan has no {kind} parameter")
    wanted = canon_name(name)
    for candidate in available:
        if candidate.kind == kind and candidate.name == wanted:
            return candidate
    raise InputError(f"--param {text!r}: {_why_not(kind, wanted, plan)}; "
                     f"{did_you_mean(wanted, names, f'{kind} names')}",
                     hint=f"the {kind} parameters of {plan.path}: " + (", ".join(names) if names else "none"))


def _why_not(kind: str, name: str, plan: Plan) -> str:
    """Why ``kind(name)`` is no parameter of ``plan``, in its terms."""
    try:
        t = plan.domain.transition(name)
    except KeyError:
        return f"{plan.domain.path} has no transition {name}"
    what = f"{'an' if t.kind.value[0] in 'aeiou' else 'a'} {t.kind.value}"
    if kind == "max-delay" and t.kind is not Kind.RELIABLE:
        return f"{name} is {what}: only a reliable-temporal has a MAX-DELAY"
    if kind == "min-delay":
        return f"{name} is {what}: only temporals have a MIN-DELAY"
    if kind == "wcet":
        if t.kind is not Kind.ACTION:
            return f"{name} is {what}: only actions have a WORST-CASE-EXEC-TIME"
        return f"no rule of the controller does {name}"
    return f"the plan states no response bound for {name} (its R comes from the loop: move wcet or test-time)"


def select_parameters(plan: Plan, texts: Sequence[str] | None) -> tuple[Parameter, ...]:
    """The parameters ``--param`` selects (all of them when ``texts`` is
    empty or None), each once, in the plan's order."""
    available = plan_parameters(plan)
    if not texts:
        return available
    chosen = {parse_parameter(text, plan, available) for text in texts}
    return tuple(p for p in available if p in chosen)


def with_value(plan: Plan, parameter: Parameter, value: Fraction) -> Plan:
    """``plan`` with ``parameter`` set to ``value`` (exact seconds), every
    other number held. The value is not range-checked here
    (:func:`parameter_range` gives the legal values)."""
    value = Fraction(value)
    kind, name = parameter.kind, parameter.name
    if kind == "test-time":
        return replace(plan, schedule=replace(plan.schedule, test_time=value))
    if kind == "response":
        return replace(plan, response=tuple((a, value if a == name else r) for a, r in plan.response))
    field_name = {"min-delay": "min_delay", "max-delay": "max_delay", "wcet": "wcet"}[kind]
    transitions = tuple(replace(t, **{field_name: value}) if t.name == name else t for t in plan.domain.transitions)
    return replace(plan, domain=replace(plan.domain, transitions=transitions))


def parameter_range(plan: Plan, parameter: Parameter) -> ParameterRange:
    """The legal values of ``parameter`` with every other number held (see
    the module docstring).

    >>> from circa_verify.api import load_plan
    >>> plan = load_plan("models/puma.yaml")
    >>> parameter_range(plan, plan_parameters(plan)[0])
    ParameterRange(low=Fraction(0, 1), low_open=False, high=None, high_open=False)
    """
    kind, name, domain = parameter.kind, parameter.name, plan.domain
    stated = dict(plan.response)
    if kind == "min-delay":
        t = domain.transition(name)
        return ParameterRange(Fraction(0), False, t.max_delay if t.kind is Kind.RELIABLE else None)
    if kind == "max-delay":
        low = domain.transition(name).dmin
        return ParameterRange(low, low == 0, None)
    if kind == "wcet":
        high = stated[name] - plan.schedule.test_time if name in stated else None
        return ParameterRange(Fraction(0), True, high)
    if kind == "test-time":
        highs = [stated[a] - (domain.transition(a).wcet or Fraction(0)) for a in _controller_actions(plan) if a in stated]
        return ParameterRange(Fraction(0), False, min(highs) if highs else None)
    runtimes = rule_runtimes(domain, plan.rules or (), plan.schedule.test_time)
    low = max(r for rule, r in zip(plan.iter_rules(), runtimes) if rule.action == name)
    return ParameterRange(low, False, None)


def _times(plan: Plan) -> list[Fraction]:
    """Every time the model states: delays, execution times, test time, stated bounds."""
    values: list[Fraction] = [plan.schedule.test_time]
    for t in plan.domain.transitions:
        values += [v for v in (t.min_delay, t.max_delay, t.wcet) if v is not None]
    values += [r for _, r in plan.response]
    return values


def time_grid(plan: Plan) -> int:
    """``Q``: the lcm of the denominators of all the model's times in seconds,
    so every time of the model is a multiple of ``1/Q``.

    >>> from circa_verify.api import load_plan
    >>> time_grid(load_plan("models/puma.yaml"))
    100
    """
    return math.lcm(*(v.denominator for v in _times(plan)))


def largest_constant(plan: Plan, parameter: Parameter) -> Fraction:
    """``M``: the largest number the latency bounds compare a moving
    parameter with, other than through itself: every ``dmin``, every finite
    ``dmax`` and every response bound ``R_i`` at the plan's current values."""
    values = [Fraction(0)]
    for t in plan.domain.transitions:
        if not t.volitional:
            values.append(t.dmin)
            if t.dmax is not None:
                values.append(t.dmax)
    if plan.rules is not None:
        values += [timing.response for timing in rule_timings(plan.domain, plan.rules, plan.schedule,
                                                              dict(plan.response))]
    return max(values)


def coefficient_bound(plan: Plan, parameter: Parameter) -> int:
    """The largest number of times ``parameter`` enters one dwell ``D_max(S)``
    (SEMANTICS.md section 4): a response bound ``R_i = maxsep_i + r_i`` holds
    the test time once per loop position of its separation and once for
    ``r_i`` (at most ``len(loop) + 1`` times), an execution time once per
    occurrence of its action in the loop and once more; a delay bound or a
    stated ``R`` once."""
    if parameter.kind in ("min-delay", "max-delay", "response"):
        return 1
    rules = plan.rules or ()
    loop = plan.schedule.loop or tuple(range(len(rules)))
    if parameter.kind == "test-time":
        return len(loop) + 1
    return sum(1 for position in loop if rules[position].action == parameter.name) + 1


def node_bound(domain: Domain, rule_count: int) -> int:
    """An upper bound on the nodes of the finest plan graph: one per world
    state and pending ghost (none or one of the rules; SEMANTICS.md s. 4)."""
    return domain.state_count() * (rule_count + 1)
