"""The one cube algebra of the package: feature cubes as per-feature bit masks.

SEMANTICS.md section 1 (states are assignments of feature values). A *cube*
is a tuple with one bit mask per feature (bit ``j`` set: value ``j``
allowed); a *state* is a tuple of value indices. DAP's nodes (seed, "DAP
Technique"), the planner's tests and the TAP compiler's tests (seed, Fig. 3)
are all cubes or unions of cubes, and every operation on them is here:
meets, containment, images under a transition's effect, size, the states
of a cube, and the way back to :class:`~circa_verify.language.model.Literal` s.
:class:`CompiledDomain` holds a domain's transitions as masks. The
definitions of section 4 read cubes through
:class:`circa_verify.semantics.regions.CubeRegions`, which is built on this
module.
"""

from __future__ import annotations

import itertools
from typing import Iterable, Iterator, Sequence

from ..language.model import Domain, Kind, Literal

__all__ = [
    "Cube",
    "NOOP",
    "CompiledDomain",
    "meets",
    "within",
    "contains_state",
    "literal_count",
    "full_cube",
    "states_of",
    "cube_literals",
]

Cube = tuple[int, ...]   # per feature, a bitmask of allowed value indices

NOOP = -1  # the no-op "action": no transition index


def meets(a: Sequence[int], b: Sequence[int]) -> bool:
    """The cubes share a state."""
    return all(x & y for x, y in zip(a, b))


def within(a: Sequence[int], b: Sequence[int]) -> bool:
    """Every state of ``a`` is in ``b``."""
    return all(x & ~y == 0 for x, y in zip(a, b))


def contains_state(state: Sequence[int], cube: Sequence[int]) -> bool:
    """The state (value indices) lies in the cube."""
    return all(cube[k] >> v & 1 for k, v in enumerate(state))


def literal_count(cube: Sequence[int], full: Sequence[int]) -> int:
    """The features the cube constrains (its literals)."""
    return sum(1 for m, f in zip(cube, full) if m != f)


def full_cube(sizes: Sequence[int]) -> Cube:
    """The cube of every state, for features of ``sizes`` values.

    >>> full_cube([2, 3])
    (3, 7)
    """
    return tuple((1 << s) - 1 for s in sizes)


def states_of(cube: Sequence[int]) -> Iterator[tuple[int, ...]]:
    """The states of a cube, as value indices.

    >>> list(states_of((1, 6)))
    [(0, 1), (0, 2)]
    """
    return itertools.product(*([j for j in range(m.bit_length()) if m >> j & 1] for m in cube))


def cube_literals(features: Sequence[tuple[str, Sequence[str]]], cube: Sequence[int], *,
                  negations: bool) -> tuple[Literal, ...]:
    """A cube as literals over ``features`` (``(name, values)`` in order).

    The planner writes ``(F v)`` or ``(F (ONE-OF ..))`` (``negations``
    False); the TAP compiler also writes ``(NOT (F v))`` where one value is
    excluded (``negations`` True, as Fig. 3 does). The allowed values are
    the same either way."""
    out = []
    for k, (name, values) in enumerate(features):
        mask = cube[k]
        if mask == (1 << len(values)) - 1:
            continue
        allowed = tuple(v for j, v in enumerate(values) if mask >> j & 1)
        excluded = tuple(v for j, v in enumerate(values) if not mask >> j & 1)
        if negations and len(allowed) != 1 and len(excluded) == 1:
            out.append(Literal(name, frozenset(allowed), True, excluded))
        else:
            out.append(Literal(name, frozenset(allowed), False, allowed))
    return tuple(out)


class CompiledDomain:
    """A domain as bit masks: each transition's precondition cube and the
    effect of each outcome (None: to failure)."""

    meets = staticmethod(meets)
    within = staticmethod(within)

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.names = domain.feature_names
        self.index = {n: k for k, n in enumerate(self.names)}
        self.values = [f.values for f in domain.features]
        self.vindex = [{v: j for j, v in enumerate(vs)} for vs in self.values]
        self.full = full_cube([len(vs) for vs in self.values])
        self.trans = domain.transitions
        self.pre = [self.cube_of(t.pre) for t in self.trans]
        self.effects: list[tuple[tuple[tuple[int, int], ...] | None, ...]] = []
        for t in self.trans:
            outs = []
            for o in t.outcomes:
                if o.failure:
                    outs.append(None)
                else:
                    outs.append(tuple((self.index[f], 1 << self.vindex[self.index[f]][v]) for f, v in o.assignments))
            self.effects.append(tuple(outs))
        self.nonvol = [i for i, t in enumerate(self.trans) if not t.volitional]
        self.timed = [i for i in self.nonvol if self.trans[i].dmin > 0]
        self.actions = [i for i, t in enumerate(self.trans) if t.volitional]
        self.reliable = [i for i in self.nonvol if self.trans[i].kind is Kind.RELIABLE]
        self.failing = {i for i, t in enumerate(self.trans) if t.leads_to_failure}
        self.initial = self.cube_of(domain.initial)
        self.goals = [self.cube_of((g,)) for g in domain.goals]
        self.pre_features = [frozenset(k for k in range(len(self.names)) if self.pre[i][k] != self.full[k])
                             for i in range(len(self.trans))]
        self.post_features = [frozenset(k for eff in self.effects[i] if eff for k, _ in eff)
                              for i in range(len(self.trans))]

    def cube_of(self, literals: Iterable[Literal]) -> Cube:
        masks = list(self.full)
        for lit in literals:
            k = self.index[lit.feature]
            allowed = 0
            for v in lit.allowed:
                allowed |= 1 << self.vindex[k][v]
            masks[k] &= allowed
        return tuple(masks)

    def mask_of(self, named: dict[str, Iterable[str]]) -> Cube:
        """The cube of ``{feature: allowed values}`` (the symbolic layer's cubes)."""
        masks = list(self.full)
        for name, values in named.items():
            k = self.index[name]
            masks[k] = sum(1 << self.vindex[k][v] for v in values)
        return tuple(masks)

    def named(self, cube: Sequence[int]) -> dict[str, frozenset[str]]:
        """The constrained features of a cube and their allowed values (the
        symbolic layer's form of a cube)."""
        return {self.names[k]: frozenset(v for j, v in enumerate(self.values[k]) if m >> j & 1)
                for k, m in enumerate(cube) if m != self.full[k]}

    def image(self, cube: Sequence[int], t: int, effect) -> Cube:
        out = [x & y for x, y in zip(cube, self.pre[t])]
        for k, bit in effect:
            out[k] = bit
        return tuple(out)

    def size(self, cube: Sequence[int]) -> int:
        n = 1
        for m in cube:
            n *= bin(m).count("1")
        return n

    def literal_count(self, cube: Sequence[int]) -> int:
        return literal_count(cube, self.full)

    def literals(self, cube: Sequence[int]) -> tuple[Literal, ...]:
        """The cube as the planner's literals (no negations)."""
        return cube_literals(list(zip(self.names, self.values)), cube, negations=False)

    def describe(self, cube: Sequence[int]) -> tuple[tuple[str, tuple[str, ...]], ...]:
        """The constrained features of a cube, with their values."""
        out = []
        for k, m in enumerate(cube):
            if m != self.full[k]:
                out.append((self.names[k], tuple(v for j, v in enumerate(self.values[k]) if m >> j & 1)))
        return tuple(out)

    def text(self, cube: Sequence[int]) -> str:
        parts = []
        for name, vs in self.describe(cube):
            parts.append(f"({name} {vs[0]})" if len(vs) == 1 else f"({name} (ONE-OF {' '.join(vs)}))")
        return " ".join(parts) if parts else "(any state)"

    def goal_count(self, cube: Sequence[int]) -> int:
        return sum(1 for g in self.goals if self.within(cube, g))
