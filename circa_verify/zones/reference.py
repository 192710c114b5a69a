"""SEMANTICS.md section 3, re-derived plainly, for the checkers.

The zone engine and the exporters read :mod:`circa_verify.semantics.closedloop`; the
run replayer (:mod:`.replay`) and the certificate checker
(:mod:`.certcheck`) read this module instead, on purpose (STYLE.md habit 3:
the checker re-derives). It speaks of the *logical* clocks of section 3:
``x(t)`` per clocked nonvolitional transition, ``y`` (the episode) and ``z``
(the ghost's episode), and a ghost's creation is the copy ``z := y``
followed by ``y := 0``, exactly as the section words it.

Section 3's edges have one home, :mod:`circa_verify.semantics.closedloop`;
this is the one deliberate second copy (a run or a certificate must not be
checked by the code that made it). ``tests/test_closedloop.py`` checks that
the two give the same edges and invariants on every model.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Iterator, Sequence

from ..language.model import Domain, Transition
from ..semantics.world import State, World

__all__ = ["Step", "logical_clocks", "invariant_bounds", "successors"]


@dataclass(frozen=True)
class Step:
    """One edge of section 3: kind (transition kind, ``action`` or
    ``ghost``), the transition, its guard ``clock >= value`` (or None), the
    target ``(state, ghost)`` (state None: FAILURE), whether ``z := y`` comes
    first, then the clocks reset to 0."""

    kind: str
    transition: str
    guard: tuple[str, Fraction] | None
    target: State | None
    ghost: int | None
    copy_z: bool
    resets: frozenset[str]
    inappropriate: bool = False


def clock_name(transition: Transition) -> str:
    return f"x({transition.name})"


def logical_clocks(domain: Domain, has_rules: bool) -> list[str]:
    """``x(t)`` for every nonvolitional ``t`` with ``dmin > 0`` or finite
    ``dmax`` (domain order), then ``y`` and ``z`` if there are rules."""
    names = [clock_name(t) for t in domain.transitions if not t.volitional and (t.dmin > 0 or t.dmax is not None)]
    return names + (["y", "z"] if has_rules else [])


def invariant_bounds(world: World, response: Sequence[Fraction], state: State | None,
                     ghost: int | None) -> list[tuple[str, Fraction]]:
    """``clock <= bound`` for each invariant conjunct of ``(state, ghost)``."""
    if state is None:
        return []
    out = []
    for t in world.domain.transitions:
        if t.volitional or t.dmax is None:
            continue
        if world.enabled(t, state):
            out.append((clock_name(t), t.dmax))
    rule = world.rule_of(state)
    if rule is not None:
        out.append(("y", response[rule]))
    if ghost is not None:
        out.append(("z", response[ghost]))
    return out


def _clocked(t: Transition) -> bool:
    return not t.volitional and (t.dmin > 0 or t.dmax is not None)


def _restarted(world: World, before: State, after: State, fired: str | None) -> set[str]:
    """Transition clocks restarted by a step ``before -> after`` (section 1:
    the fired transition itself, and every one newly enabled)."""
    out = set()
    for u in world.domain.transitions:
        if not _clocked(u) or not world.enabled(u, after):
            continue
        if u.name == fired or not world.enabled(u, before):
            out.add(clock_name(u))
    return out


def successors(world: World, state: State, ghost: int | None) -> Iterator[Step]:
    """Every edge out of ``(state, ghost)`` per section 3, items 1-3."""
    rule = world.rule_of(state)
    for t in world.domain.transitions:
        if t.volitional or not world.enabled(t, state):
            continue
        guard = (clock_name(t), t.dmin) if t.dmin > 0 else None
        for after in world.outcomes(t, state):
            if after is None:
                yield Step(str(t.kind), t.name, guard, None, None, False, frozenset())
                continue
            resets = _restarted(world, state, after, t.name)
            if world.rule_of(after) == rule:
                yield Step(str(t.kind), t.name, guard, after, ghost, False, frozenset(resets))
                continue
            resets.add("y")
            yield Step(str(t.kind), t.name, guard, after, ghost, False, frozenset(resets))
            if ghost is None and rule is not None:
                yield Step(str(t.kind), t.name, guard, after, rule, True, frozenset(resets))
    if ghost is None and rule is not None:
        yield from _action(world, state, world.action_of(rule), "action", always_new_episode=True)
    if ghost is not None:
        yield from _action(world, state, world.action_of(ghost), "ghost", always_new_episode=False)


def _action(world: World, state: State, action: Transition, kind: str, *, always_new_episode: bool) -> Iterator[Step]:
    if not world.enabled(action, state):
        yield Step(kind, action.name, None, None, None, False, frozenset(), inappropriate=True)
        return
    rule = world.rule_of(state)
    for after in world.outcomes(action, state):
        if after is None:
            yield Step(kind, action.name, None, None, None, False, frozenset())
            continue
        resets = _restarted(world, state, after, None)
        if always_new_episode or world.rule_of(after) != rule:
            resets.add("y")
        yield Step(kind, action.name, None, after, None, False, frozenset(resets))
