"""Multi-valued features onto boolean BDD variables, and the variable order.

This is the one place that knows how a state of the domain (a value per
feature, SEMANTICS.md section 1) becomes a boolean assignment; every backend
shares it and only adapts its BDD package.

Encoding: **binary** (log2). A feature with ``n`` values gets
``ceil(log2 n)`` variables (none when ``n == 1``), value ``j`` is the code of
``j`` most significant bit first, and the codes ``>= n`` are *invalid*: they
are excluded by the ``valid`` set, which every set of the space lies inside
(the space's ``full``). One-hot (``n`` variables and an exactly-one
constraint per feature) is also implemented, as ``encoding="onehot"``, only
so that the choice can be measured. Measured with
``benchmarks/bench_symbolic.py --encoding`` (closure of the alarm family,
three-valued alarms and boolean lamps, on cudd with the greedy order; CPU
seconds, chaining / breadth-first; BENCHMARKS.md has the whole table):

- 13 alarms (1,594,323 states): binary 65 nodes, 0.012 / 0.024 s;
  one-hot 130 nodes, 0.012 / 0.038 s;
- 20 alarms (3.5e9 states): binary 100 nodes, 0.013 / 0.097 s; one-hot 200
  nodes, 0.016 / 0.18 s;
- 32 alarms (1.9e15 states), breadth-first: binary 1.0 s, one-hot 2.8 s.

Binary needs fewer variables (2 instead of 3 for a three-valued feature),
its BDDs have half the nodes here, and breadth-first closure runs 1.6 to
2.8 times as fast; quantifying a feature away touches fewer levels. One-hot's
only advantage, a literal on one value being a single variable, does not pay
for its exactly-one constraints. So binary is the default.

Variable order (:func:`variable_order`): features that occur together in a
transition (its precondition or any outcome) are placed close together, so a
transition's image is a local rewrite of a few adjacent levels and correlated
features (a sensor and its alarm) do not multiply the BDD's width. Greedy, by
co-occurrence weight: ``w(f, g)`` is the number of transitions mentioning
both. Start with the feature of largest total weight (ties: declaration
order); then repeatedly append the unplaced feature whose weight to the
placed ones, each discounted by ``2 ** -distance`` from the end of the order,
is largest (ties: declaration order); a feature unconnected to the placed
ones starts a new cluster the same way. It matters: the declared order (all
alarms, then all lamps) gives 40,955 nodes and 0.44 s at 13 alarms instead
of 65 nodes and 0.012 s, and does not finish 20 alarms in a CPU minute.
Extra features (the engines' own
dimensions, named ``@...``, such as the pending ghost) come first, at the top
of the BDD: a small mode variable above the world splits it into a few
sub-BDDs that share structure. Each feature's variables are adjacent, most
significant bit first.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from ..language.model import Transition

__all__ = ["ENCODINGS", "Encoding", "variable_order", "build_encoding"]

#: The encodings :func:`build_encoding` knows.
ENCODINGS = ("binary", "onehot")


@dataclass(frozen=True)
class Encoding:
    """The boolean layout of a state space.

    ``features`` maps each feature to its values (declaration order, extras
    last); ``order`` is the variable order of the features (top first);
    ``bits[f]`` are the BDD variable indices (levels) of feature ``f``;
    ``codes[f][j]`` is the assignment of those variables meaning value ``j``.
    """

    kind: str
    features: Mapping[str, tuple[str, ...]]
    order: tuple[str, ...]
    bits: Mapping[str, tuple[int, ...]]
    codes: Mapping[str, tuple[tuple[bool, ...], ...]]
    nbits: int

    def value_index(self, feature: str, value: str) -> int:
        """The index of ``value`` in ``feature``'s domain (ValueError if none)."""
        values = self.values(feature)
        try:
            return values.index(value)
        except ValueError:
            raise ValueError(
                f"feature {feature!r} has no value {value!r} (values: {', '.join(values)})"
            ) from None

    def values(self, feature: str) -> tuple[str, ...]:
        try:
            return self.features[feature]
        except KeyError:
            raise ValueError(
                f"unknown feature {feature!r} (features: {', '.join(self.features)})"
            ) from None

    def point(self, feature: str, value: str) -> dict[int, bool]:
        """The variable assignment that means ``feature = value``."""
        code = self.codes[feature][self.value_index(feature, value)]
        return dict(zip(self.bits[feature], code))


def _bits_needed(kind: str, size: int) -> int:
    if size <= 1:
        return 0
    if kind == "onehot":
        return size
    return (size - 1).bit_length()


def _codes(kind: str, size: int) -> tuple[tuple[bool, ...], ...]:
    width = _bits_needed(kind, size)
    if kind == "onehot":
        if width == 0:
            return ((),)
        return tuple(tuple(k == j for k in range(width)) for j in range(size))
    return tuple(tuple(bool((j >> (width - 1 - k)) & 1) for k in range(width)) for j in range(size))


def _mentions(transition: Transition) -> set[str]:
    names = {lit.feature for lit in transition.pre}
    for outcome in transition.outcomes:
        names.update(f for f, _ in outcome.assignments)
    return names


def variable_order(features: Sequence[str], transitions: Iterable[Transition] = ()) -> tuple[str, ...]:
    """The greedy co-occurrence order of ``features`` (see the module docstring).

    >>> from circa_verify.language.model import Outcome, Transition, Kind
    >>> t = lambda a, b: Transition(f"{a}{b}", Kind.EVENT, (), (Outcome(((a, "T"), (b, "T"))),))
    >>> variable_order(["a", "b", "c", "d"], [t("a", "c"), t("b", "d"), t("a", "c")])
    ('a', 'c', 'b', 'd')
    """
    position = {name: k for k, name in enumerate(features)}
    weight: dict[str, dict[str, int]] = {name: {} for name in features}
    for transition in transitions:
        mentioned = sorted((n for n in _mentions(transition) if n in position), key=position.__getitem__)
        for i, f in enumerate(mentioned):
            for g in mentioned[i + 1 :]:
                weight[f][g] = weight[f].get(g, 0) + 1
                weight[g][f] = weight[g].get(f, 0) + 1
    total = {name: sum(weight[name].values()) for name in features}
    order: list[str] = []
    unplaced = list(features)
    while unplaced:
        best = None
        best_score = 0.0
        for name in unplaced:
            score = 0.0
            for distance, placed in enumerate(reversed(order)):
                w = weight[name].get(placed)
                if w:
                    score += w * 2.0 ** -distance
            if score > best_score:
                best, best_score = name, score
        if best is None:
            # a new cluster: the most connected remaining feature
            best = max(unplaced, key=lambda n: (total[n], -position[n]))
        order.append(best)
        unplaced.remove(best)
    return tuple(order)


def build_encoding(
    features: Sequence[tuple[str, tuple[str, ...]]],
    transitions: Iterable[Transition] = (),
    extra: Sequence[tuple[str, tuple[str, ...]]] = (),
    kind: str = "binary",
    order: Sequence[str] | None = None,
) -> Encoding:
    """Lay out ``features`` (then ``extra``) on boolean variables.

    ``order`` overrides the variable order (it must list every feature,
    extras included, once); by default extras come first, then the domain's
    features in :func:`variable_order`.
    """
    if kind not in ENCODINGS:
        raise ValueError(f"unknown encoding {kind!r}; choose one of: {', '.join(ENCODINGS)}")
    table: dict[str, tuple[str, ...]] = {}
    for name, values in list(features) + list(extra):
        values = tuple(values)
        if name in table:
            raise ValueError(f"feature {name!r} is declared twice")
        if not values:
            raise ValueError(f"feature {name!r} has no values")
        if len(set(values)) != len(values):
            raise ValueError(f"feature {name!r} repeats a value: {values}")
        table[name] = values
    extra_names = [name for name, _ in extra]
    domain_names = [name for name, _ in features]
    if order is None:
        chosen = tuple(extra_names) + variable_order(domain_names, transitions)
    else:
        chosen = tuple(order)
        if sorted(chosen) != sorted(table):
            raise ValueError(f"order {chosen} must list each of the features {tuple(table)} once")
    bits: dict[str, tuple[int, ...]] = {}
    codes: dict[str, tuple[tuple[bool, ...], ...]] = {}
    level = 0
    for name in chosen:
        width = _bits_needed(kind, len(table[name]))
        bits[name] = tuple(range(level, level + width))
        codes[name] = _codes(kind, len(table[name]))
        level += width
    return Encoding(kind=kind, features=table, order=chosen, bits=bits, codes=codes, nbits=level)
