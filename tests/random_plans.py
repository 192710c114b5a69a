"""Random small domains and controllers, for the engines' property tests.

One generator, shared by the latency and zone property tests so that both
engines are exercised on the same kind of input: 1-3 features of 2-3
values, a few transitions of every kind (SEMANTICS.md section 1), at least
one action, up to three rules, and sometimes a stated response bound.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

from hypothesis import strategies as st

from circa_verify.language.model import Domain, Feature, Kind, Literal, Outcome, Plan, Rule, Schedule, Transition

KINDS = [Kind.EVENT, Kind.TEMPORAL, Kind.RELIABLE, Kind.ACTION]


@st.composite
def literals(draw, features: Sequence[Feature], max_size: int = 2) -> tuple[Literal, ...]:
    """A conjunction of up to ``max_size`` literals, each admitting a proper,
    non-empty subset of its feature's values."""
    chosen = draw(st.lists(st.sampled_from(features), max_size=max_size, unique_by=lambda f: f.name))
    out = []
    for f in chosen:
        allowed = draw(st.lists(st.sampled_from(f.values), min_size=1, max_size=len(f.values) - 1, unique=True))
        out.append(Literal(f.name, frozenset(allowed)))
    return tuple(out)


@st.composite
def outcomes(draw, features: Sequence[Feature], may_fail: bool, failure_one_in: int) -> tuple[Outcome, ...]:
    """``(failure T)`` once in ``failure_one_in`` draws (when allowed), else
    one or two nondeterministic outcomes assigning one or two features."""
    if may_fail and draw(st.integers(0, failure_one_in - 1)) == 0:
        return (Outcome(failure=True),)
    result = []
    for _ in range(draw(st.integers(1, 2))):
        chosen = draw(st.lists(st.sampled_from(features), min_size=1, max_size=2, unique_by=lambda f: f.name))
        result.append(Outcome(tuple((f.name, draw(st.sampled_from(f.values))) for f in chosen)))
    return tuple(result)


@st.composite
def plans(draw, *, times: Sequence[Fraction], wcets: Sequence[Fraction], max_features: int = 3,
          max_transitions: int = 5, failure_one_in: int = 5, need_temporal: bool = False,
          precondition_tests: bool = False, max_cubes: int = 2) -> Plan:
    """A random plan. ``times`` are the delay bounds drawn, ``wcets`` the
    actions' worst cases; ``need_temporal`` adds a temporal when none was
    drawn (a deadline to race); ``precondition_tests`` lets a rule test
    exactly its action's precondition (so ghosts land inappropriately);
    ``max_cubes`` bounds the cubes of a rule's test (its OR)."""
    features = [Feature(f"f{k}", tuple(f"v{j}" for j in range(draw(st.integers(2, 3)))))
                for k in range(draw(st.integers(1, max_features)))]
    kinds = draw(st.lists(st.sampled_from(KINDS), min_size=1, max_size=max_transitions))
    kinds.append(Kind.ACTION)
    if need_temporal and Kind.TEMPORAL not in kinds:
        kinds.append(Kind.TEMPORAL)
    transitions = []
    for k, kind in enumerate(kinds):
        pre = draw(literals(features))
        outs = draw(outcomes(features, may_fail=kind is not Kind.ACTION, failure_one_in=failure_one_in))
        if kind is Kind.EVENT:
            transitions.append(Transition(f"e{k}", kind, pre, outs))
        elif kind is Kind.TEMPORAL:
            transitions.append(Transition(f"t{k}", kind, pre, outs, min_delay=draw(st.sampled_from(times))))
        elif kind is Kind.RELIABLE:
            low = draw(st.sampled_from(times))
            high = draw(st.sampled_from([t for t in times if t >= low]))
            transitions.append(Transition(f"r{k}", kind, pre, outs, min_delay=low, max_delay=high))
        else:
            transitions.append(Transition(f"a{k}", kind, pre, outs, wcet=draw(st.sampled_from(wcets))))
    initial = draw(literals(features, max_size=1))
    domain = Domain("random", "random.circa", tuple(features), initial, (), tuple(transitions), has_initial=True)
    actions = [t.name for t in transitions if t.kind is Kind.ACTION]
    rules = []
    for i in range(draw(st.integers(0, 3))):
        action = draw(st.sampled_from(actions))
        if precondition_tests and draw(st.booleans()):
            test: tuple[tuple[Literal, ...], ...] = (domain.transition(action).pre,)
        else:
            test = tuple(draw(literals(features)) for _ in range(draw(st.integers(1, max_cubes))))
        rules.append(Rule(i, test, action))
    response = ()
    if rules and draw(st.booleans()):
        action = rules[0].action
        response = ((action, domain.transition(action).wcet * draw(st.sampled_from([1, 2, 3]))),)
    return Plan("random.yaml", domain, tuple(rules), Schedule(), response)
