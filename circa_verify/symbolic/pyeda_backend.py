"""The ``pyeda`` backend: :mod:`pyeda.boolalg.bdd` under :class:`EncodedSpace`.

Only adapts the package; the meaning of every operation is in :mod:`.space`.
Three things pyeda does not do the way a state space needs (STYLE.md):

- its variables are process-wide (a global table keyed by name, ordered by
  creation): each space gets a unique prefix, so two spaces with the same
  feature names never share, or reorder, each other's variables;
- it has no computed table and smooths several variables by enumerating
  their cofactors: :meth:`_exist` quantifies one variable at a time;
- its ``ite`` (behind ``&`` and ``|``), its negation and its model count
  recurse without remembering shared subproblems, so they walk every *path*
  of the operands: exponential on a BDD with much sharing (the product of
  40 independent three-valued features has ``3**40`` paths and 80 nodes).
  Here conjunction, disjunction, negation and counting are the textbook
  recursions memoized on nodes for the duration of one call (as pyeda's own
  ``restrict`` already is), building nodes in pyeda's unique table with its
  ``_bddnode``; :attr:`PyedaSpace.memoized` ``= False`` falls back to pyeda's
  operators, which ``benchmarks/bench_symbolic.py`` measures too.
"""

from __future__ import annotations

import itertools
from typing import Any, Mapping, Sequence

from pyeda.boolalg import bdd as _bdd

from .encoding import Encoding
from .space import EncodedSpace

__all__ = ["PyedaSpace"]

_SPACES = itertools.count()
_ZERO = _bdd.BDDNODEZERO
_ONE = _bdd.BDDNODEONE


def _negate(node: Any, memo: dict[int, Any]) -> Any:
    if node is _ZERO:
        return _ONE
    if node is _ONE:
        return _ZERO
    found = memo.get(id(node))
    if found is None:
        found = _bdd._bddnode(node.root, _negate(node.lo, memo), _negate(node.hi, memo))
        memo[id(node)] = found
    return found


def _apply(f: Any, g: Any, memo: dict[tuple[int, int], Any], absorbing: Any, neutral: Any) -> Any:
    """``f & g`` (``absorbing`` the zero node, ``neutral`` the one node) or
    ``f | g`` (the other way round): the textbook recursion, memoized on
    node pairs for one call."""
    if f is absorbing or g is absorbing:
        return absorbing
    if f is neutral or f is g:
        return g
    if g is neutral:
        return f
    key = (id(f), id(g)) if id(f) < id(g) else (id(g), id(f))
    found = memo.get(key)
    if found is None:
        root = min(f.root, g.root)
        f0, f1 = (f.lo, f.hi) if f.root == root else (f, f)
        g0, g1 = (g.lo, g.hi) if g.root == root else (g, g)
        found = _bdd._bddnode(root, _apply(f0, g0, memo, absorbing, neutral),
                              _apply(f1, g1, memo, absorbing, neutral))
        memo[key] = found
    return found


class PyedaSpace(EncodedSpace):
    """A state space whose sets are :class:`pyeda.boolalg.bdd.BinaryDecisionDiagram`."""

    backend = "pyeda"
    #: memoize ``&``, ``|`` and ``~`` per call (False: pyeda's own operators)
    memoized = True

    def __init__(self, encoding: Encoding) -> None:
        super().__init__(encoding)

    def _init_bdd(self, nbits: int) -> None:
        #: the unique prefix of this space's variable names
        self.prefix = f"circa_space{next(_SPACES)}"
        self._vars = tuple(_bdd.bddvar(f"{self.prefix}_x{i}") for i in range(nbits))
        self._level = {v.uniqid: i for i, v in enumerate(self._vars)}
        levels = [v.uniqid for v in self._vars]
        if levels != sorted(levels):
            raise RuntimeError(f"pyeda variables of {self.prefix} were not created fresh")
        self._nbits = nbits
        self._true = _bdd.BDDONE
        self._false = _bdd.BDDZERO

    def _var(self, index: int) -> Any:
        return self._vars[index]

    def _and(self, a: Any, b: Any) -> Any:
        if not self.memoized:
            return a & b
        return _bdd._bdd(_apply(a.node, b.node, {}, _ZERO, _ONE))

    def _or(self, a: Any, b: Any) -> Any:
        if not self.memoized:
            return a | b
        return _bdd._bdd(_apply(a.node, b.node, {}, _ONE, _ZERO))

    def _not(self, a: Any) -> Any:
        if not self.memoized:
            return ~a
        return _bdd._bdd(_negate(a.node, {}))

    def _eq(self, a: Any, b: Any) -> bool:
        return a.node is b.node

    def _is_false(self, a: Any) -> bool:
        return a.node is _ZERO

    def _prepare_vars(self, bits: Sequence[int]) -> Any:
        return tuple(self._vars[i] for i in bits)

    def _exist(self, prepared: Any, u: Any) -> Any:
        for v in prepared:
            u = self._or(u.restrict({v: 0}), u.restrict({v: 1}))
        return u

    def _prepare_point(self, point: Mapping[int, bool]) -> Any:
        return {self._vars[i]: int(value) for i, value in point.items()}

    def _let(self, prepared: Any, u: Any) -> Any:
        return u.restrict(prepared)

    def _count(self, u: Any) -> int:
        return self._models(u.node, {}) * 2 ** self._depth(u.node)

    def _depth(self, node: Any) -> int:
        return self._nbits if node is _ZERO or node is _ONE else self._level[node.root]

    def _models(self, node: Any, memo: dict[int, int]) -> int:
        """Models over the variables at levels >= the node's."""
        if node is _ONE:
            return 1
        if node is _ZERO:
            return 0
        found = memo.get(id(node))
        if found is None:
            here = self._level[node.root]
            found = self._models(node.lo, memo) * 2 ** (self._depth(node.lo) - here - 1)
            found += self._models(node.hi, memo) * 2 ** (self._depth(node.hi) - here - 1)
            memo[id(node)] = found
        return found

    def _nodes(self, us: Sequence[Any]) -> int:
        seen: set[int] = set()
        stack = [u.node for u in us]
        while stack:
            node = stack.pop()
            if id(node) in seen:
                continue
            seen.add(id(node))
            if node.lo is not None:
                stack.append(node.lo)
                stack.append(node.hi)
        return len(seen)
