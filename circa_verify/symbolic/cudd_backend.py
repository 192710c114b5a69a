"""The ``cudd`` backend: :mod:`dd.cudd` (CUDD in C) under :class:`EncodedSpace`.

Only adapts the package; the meaning of every operation is in :mod:`.space`.
Dynamic reordering stays off: the order of :mod:`.encoding` is chosen from
the domain, and a fixed order keeps run times reproducible. Each variable
``x{i}`` has a next-state copy ``y{i}`` just below it (sets never mention
them): a :meth:`~CuddSpace.relation` is one BDD over both, so that its image
is one and-abstract and a renaming instead of one image per part (with the
copies interleaved, the frame ``y{i} = x{i}`` of a relation stays small).
"""

from __future__ import annotations

import atexit
import ctypes
import weakref
from typing import Any, Sequence

from dd import cudd as _cudd

from .encoding import Encoding
from .dd_space import DDSpace

__all__ = ["CuddSpace"]

#: CUDD counts minterms in a double: exact below 2**53.
_EXACT_DOUBLE = 2**53


# Managers outlive their spaces until no node of theirs is referenced.
# ``dd.cudd.BDD.__dealloc__`` raises (an unraisable AssertionError, an error
# under ``filterwarnings = error``) if it runs while Functions are alive,
# which the cycle collector can arrange when a space sits in a reference
# cycle; holding the manager here keeps it out of any garbage cycle.
_MANAGERS: list[tuple[weakref.ref, Any]] = []


def _sweep() -> None:
    """Release the managers whose space is gone and whose nodes all are."""
    _MANAGERS[:] = [(space, bdd) for space, bdd in _MANAGERS if space() is not None or len(bdd) > 0]


@atexit.register
def _leak_at_exit() -> None:
    # at interpreter exit, managers still referenced are leaked on purpose
    # rather than finalized before their Functions
    _sweep()
    for _, bdd in _MANAGERS:
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(bdd))


class CuddSpace(DDSpace):
    """A state space whose sets are :class:`dd.cudd.Function` nodes."""

    backend = "cudd"

    def __init__(self, encoding: Encoding) -> None:
        super().__init__(encoding)

    def _init_bdd(self, nbits: int) -> None:
        _sweep()
        self._bdd = _cudd.BDD()
        _MANAGERS.append((weakref.ref(self), self._bdd))
        self._declare(nbits, primed=True)
        self._next_of = {x: y for x, y in zip(self._varnames, self._nextnames)}
        self._current_of = {y: x for x, y in zip(self._varnames, self._nextnames)}
        self._frames: dict[tuple[str, ...], Any] = {}
        #: the last ``within`` of :meth:`relation_image` and its next-state copy
        self._within: tuple[Any, Any] = (None, None)

    def _is_false(self, a: Any) -> bool:
        return a == self._false

    def _and_exist(self, prepared: Any, a: Any, b: Any) -> Any:
        return _cudd.and_exists(a, b, prepared)

    def _frame(self, features: tuple[str, ...]) -> Any:
        """``y{i} = x{i}`` for every bit outside ``features``."""
        frame = self._frames.get(features)
        if frame is None:
            changed = {b for name in features for b in self.encoding.bits[name]}
            frame = self._true
            for i in reversed(range(self._nbits)):
                if i not in changed:
                    frame = frame & self._bdd.apply("<=>", self._vars[i], self._bdd.var(self._nextnames[i]))
            self._frames[features] = frame
        return frame

    def relation(self, parts: Any) -> Any:
        """One BDD over current and next variables: ``guard(x)``,
        ``onto(y)`` and the frame, for each part, in one union."""
        relation = self._false
        for guard, features, onto in parts:
            if onto == self._false:
                continue
            key = tuple(sorted(set(features)))
            for name in key:
                self.encoding.values(name)
            relation = relation | (guard & self._bdd.let(self._next_of, onto) & self._frame(key))
        return relation

    def relation_image(self, pairs: Any, within: Any = None) -> Any:
        # the images over the next-state variables, united and cut there,
        # so that one renaming (a full rebuild of the result) brings them back
        moved = self._false
        for states, relation in pairs:
            if states != self._false:
                moved = moved | _cudd.and_exists(states, relation, self._varnames)
        if moved == self._false:
            return moved
        if within is not None:
            if self._within[0] is not within:
                self._within = (within, self._bdd.let(self._next_of, within))
            moved = moved & self._within[1]
        return self._bdd.let(self._current_of, moved)

    def _count(self, u: Any) -> int:
        approximate = self._bdd.count(u, nvars=self._nbits)
        if approximate < _EXACT_DOUBLE:
            return int(approximate)
        return self._exact_count(u)

    def _exact_count(self, u: Any) -> int:
        """Models over all variables, in Python integers (complement edges:
        the cofactors of a negated node are the negated children)."""
        return self._models(u, {}) * 2 ** self._depth(u)

    def _depth(self, f: Any) -> int:
        # the sets' variables sit at the even levels (next-state copies between)
        return self._nbits if f == self._true or f == self._false else f.level // 2

    def _models(self, f: Any, memo: dict[int, int]) -> int:
        """Models over the variables at levels >= the node's."""
        if f == self._true:
            return 1
        if f == self._false:
            return 0
        key = int(f)
        found = memo.get(key)
        if found is None:
            low, high = f.low, f.high
            if f.negated:
                low, high = ~low, ~high
            here = f.level // 2
            found = self._models(low, memo) * 2 ** (self._depth(low) - here - 1)
            found += self._models(high, memo) * 2 ** (self._depth(high) - here - 1)
            memo[key] = found
        return found

    def _nodes(self, us: Sequence[Any]) -> int:
        return _cudd.count_nodes(list(us))
