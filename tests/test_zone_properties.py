"""Properties of the zone engine on random small domains and controllers.

- its verdict equals that of an obviously-correct oracle: section 3 with
  integer (digital) clocks, written out here from SEMANTICS.md alone; the
  closed loop has only non-strict guards (x >= c) and invariants (x <= c),
  so integer-time runs reach exactly the locations dense-time runs reach
  (Henzinger, Manna and Pnueli, "What good are digital clocks?");
- every counterexample replays (circa_verify.zones.replay) and reaches
  FAILURE or an ambiguous state;
- every proof is a certificate the separate checker accepts;
- latency-verified implies zone-verified (SEMANTICS.md section 5).
"""

from __future__ import annotations

import importlib.util
from collections import deque
from fractions import Fraction
from math import lcm

import pytest
from hypothesis import HealthCheck, given, settings

from circa_verify.semantics.bounds import response_bounds
from circa_verify.language.model import Plan
from circa_verify.semantics.world import World
from circa_verify.zones.certcheck import check_zone_certificate
from circa_verify.zones.engine import verify_zone
from circa_verify.zones.replay import replay_run

import random_plans

TIMES = [Fraction(1, 2), Fraction(1), Fraction(3, 2), Fraction(2), Fraction(3)]
WCETS = [Fraction(1, 2), Fraction(1)]


def plans():
    return random_plans.plans(times=TIMES, wcets=WCETS, max_features=2, max_transitions=4, failure_one_in=4,
                              need_temporal=True, precondition_tests=True, max_cubes=1)


# -- the oracle: section 3 with integer clocks, from SEMANTICS.md alone ------------


def digital_verdict(plan: Plan) -> bool:
    """True iff no integer-time run reaches FAILURE or an ambiguous state."""
    domain = plan.domain
    world = World(domain, plan.rules)
    R = response_bounds(plan)
    clocked = [t for t in domain.transitions if not t.volitional and (t.dmin > 0 or t.dmax is not None)]
    constants = [t.dmin for t in clocked] + [t.dmax for t in clocked if t.dmax is not None] + list(R)
    scale = 1
    for c in constants:
        scale = lcm(scale, c.denominator)
    cap = int(max(constants, default=Fraction(0)) * scale) + 1
    names = [t.name for t in clocked]
    slot = {name: k for k, name in enumerate(names)}
    Y, Z = len(names), len(names) + 1

    def ticks(value):
        return int(value * scale)

    def invariant_ok(s, g, clocks):
        for t in clocked:
            if t.dmax is not None and world.enabled(t, s) and clocks[slot[t.name]] > ticks(t.dmax):
                return False
        rule = world.rule_of(s)
        if rule is not None and clocks[Y] > ticks(R[rule]):
            return False
        return g is None or clocks[Z] <= ticks(R[g])

    def restart(clocks, before, after, fired):
        clocks = list(clocks)
        for t in clocked:
            if world.enabled(t, after) and (t.name == fired or not world.enabled(t, before)):
                clocks[slot[t.name]] = 0
        return clocks

    def moves(s, g, clocks):
        """(target state or None, ghost, clocks) for every section 3 edge."""
        rule = world.rule_of(s)
        for t in domain.transitions:
            if t.volitional or not world.enabled(t, s):
                continue
            if t.dmin > 0 and clocks[slot[t.name]] < ticks(t.dmin):
                continue
            for after in world.outcomes(t, s):
                if after is None:
                    yield None, None, clocks
                    continue
                new = restart(clocks, s, after, t.name)
                if world.rule_of(after) == rule:
                    yield after, g, new
                    continue
                old_y = new[Y]
                new[Y] = 0
                yield after, g, new
                if g is None and rule is not None:
                    ghostly = list(new)
                    ghostly[Z] = old_y
                    yield after, rule, ghostly
        if g is not None:
            acting = [(world.action_of(g), False)]  # the ghost lands; no other action meanwhile
        elif rule is not None:
            acting = [(world.action_of(rule), True)]  # the current action
        else:
            acting = []
        for action, current in acting:
            if not world.enabled(action, s):
                yield None, None, clocks
                continue
            for after in world.outcomes(action, s):
                if after is None:
                    yield None, None, clocks
                    continue
                new = restart(clocks, s, after, None)
                if current or world.rule_of(after) != rule:
                    new[Y] = 0
                yield after, None, new

    start = []
    for s in world.initial_states():
        if world.ambiguity(s) is not None:
            return False
        start.append((s, None, (0,) * (len(names) + 2)))
    seen = set(start)
    queue = deque(start)
    while queue:
        s, g, clocks = queue.popleft()
        successors = []
        later = tuple(min(c + 1, cap) for c in clocks)
        if invariant_ok(s, g, later):
            successors.append((s, g, later))
        for after, ghost, new in moves(s, g, list(clocks)):
            if after is None:
                return False
            new = tuple(new)
            if not invariant_ok(after, ghost, new):
                continue
            if world.ambiguity(after) is not None:
                return False
            successors.append((after, ghost, new))
        for item in successors:
            if item not in seen:
                seen.add(item)
                queue.append(item)
    return True


PROPERTY = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(plans())
def test_zone_verdict_equals_the_digital_clock_oracle(plan):
    verdict = verify_zone(plan)
    assert verdict.verified is digital_verdict(plan)


@PROPERTY
@given(plans())
def test_every_counterexample_replays_and_every_proof_checks(plan):
    verdict = verify_zone(plan, evidence=True)
    if verdict.verified:
        assert check_zone_certificate({"engine": "zone", "evidence": verdict.evidence}, plan) is None
    else:
        result = replay_run(plan, verdict.trace)
        assert result.ok, result.message
        assert result.reaches_failure
        if verdict.trace.reason.kind == "ambiguous":
            assert result.ambiguous


@pytest.mark.skipif(importlib.util.find_spec("circa_verify.latency.engine") is None, reason="latency engine not there yet")
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plans())
def test_latency_verified_implies_zone_verified(plan):
    from circa_verify.latency.engine import verify_latency

    if verify_latency(plan).verified:
        assert verify_zone(plan).verified
