"""What the two dd backends (``dd.cudd`` and ``dd.autoref``) share.

Both packages have the same BDD interface (``declare``, ``var``, ``&``,
``|``, ``~``, ``exist``, ``let``, ``count``): this class adapts it once to
the boolean primitives of :class:`~circa_verify.symbolic.space.EncodedSpace`;
a backend only creates its manager and adds what its package does better
(CUDD's and-abstract, exact counting).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from .space import EncodedSpace

__all__ = ["DDSpace"]


class DDSpace(EncodedSpace):
    """An :class:`EncodedSpace` on a dd ``BDD`` manager held in ``_bdd``."""

    def _declare(self, nbits: int, primed: bool = False) -> None:
        """Declare the encoding's ``nbits`` variables on ``self._bdd``;
        ``primed``: each followed by its next-state copy ``y{i}`` (level
        ``2 i + 1``, variable ``x{i}`` at level ``2 i``), for relations."""
        self._bdd.configure(reordering=False)
        self._varnames = tuple(f"x{i}" for i in range(nbits))
        self._nextnames = tuple(f"y{i}" for i in range(nbits)) if primed else ()
        if primed:
            self._bdd.declare(*(name for i in range(nbits) for name in (self._varnames[i], self._nextnames[i])))
        elif nbits:
            self._bdd.declare(*self._varnames)
        self._vars = tuple(self._bdd.var(n) for n in self._varnames)
        self._nbits = nbits
        self._true = self._bdd.true
        self._false = self._bdd.false

    def _var(self, index: int) -> Any:
        return self._vars[index]

    def _and(self, a: Any, b: Any) -> Any:
        return a & b

    def _or(self, a: Any, b: Any) -> Any:
        return a | b

    def _not(self, a: Any) -> Any:
        return ~a

    def _eq(self, a: Any, b: Any) -> bool:
        return a == b

    def _prepare_vars(self, bits: Sequence[int]) -> Any:
        return [self._varnames[i] for i in bits]

    def _exist(self, prepared: Any, u: Any) -> Any:
        return self._bdd.exist(prepared, u)

    def _prepare_point(self, point: Mapping[int, bool]) -> Any:
        return {self._varnames[i]: value for i, value in point.items()}

    def _let(self, prepared: Any, u: Any) -> Any:
        return self._bdd.let(prepared, u)
