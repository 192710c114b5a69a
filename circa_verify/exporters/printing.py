"""One walk over the symbolic model's expression tree, for every dialect.

:mod:`.symbolic` keeps guards, invariants, terms and updates as a small
tree (:class:`~.symbolic.In`, :class:`~.symbolic.Not`, ...); each exporter
prints it in its tool's syntax. The walk (which node is which, how a
conjunction is joined, which statement is which) is here, once; a dialect
(:mod:`.tchecker`, :mod:`.uppaal`) says only how each piece is spelt.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

from .symbolic import Clk, Cmp, Const, In, Ite, Not, Var

__all__ = ["ExpressionPrinter"]


class ExpressionPrinter(ABC):
    """Prints conditions, terms and statements; subclasses spell them."""

    #: the empty conjunction
    true = "true"

    # -- the dialect -------------------------------------------------------
    @abstractmethod
    def member(self, var: str, allowed: frozenset[int], size: int) -> str | None:
        """``var`` in ``allowed`` (of ``0..size-1``); None when always true."""

    @abstractmethod
    def negation(self, cond: str) -> str:
        ...

    @abstractmethod
    def comparison(self, left: str, op: str, right: str) -> str:
        ...

    @abstractmethod
    def clock(self, clock: str, op: str, ticks: int) -> str:
        ...

    @abstractmethod
    def conditional(self, cond: str, then: str, orelse: str) -> str:
        ...

    @abstractmethod
    def let(self, name: str, value: str) -> str:
        ...

    @abstractmethod
    def reset(self, clock: str, cond: str | None) -> str:
        """``clock := 0``, only where ``cond`` holds when it is given."""

    @abstractmethod
    def ghost(self) -> str:
        """A ghost's creation: ``z := y``, then ``y := 0``."""

    def clear(self, clock: str) -> str:
        raise TypeError(f"this dialect has no 'clear' statement ({clock})")

    @abstractmethod
    def assign(self, name: str, value: str) -> str:
        ...

    # -- the walk ----------------------------------------------------------
    def cond(self, cond: tuple) -> str:
        """A conjunction; :attr:`true` when empty."""
        parts = [part for part in (self.atom(atom) for atom in cond) if part is not None]
        return " && ".join(parts) if parts else self.true

    def atom(self, atom) -> str | None:
        if isinstance(atom, In):
            return self.member(atom.var if isinstance(atom.var, str) else self.term(atom.var), atom.allowed,
                               atom.size)
        if isinstance(atom, Not):
            return self.negation(self.cond(atom.cond))
        if isinstance(atom, Cmp):
            return self.comparison(self.term(atom.left), atom.op, self.term(atom.right))
        if isinstance(atom, Clk):
            return self.clock(atom.clock, atom.op, atom.ticks)
        raise TypeError(f"not an atom: {atom!r}")

    def term(self, term) -> str:
        if isinstance(term, Var):
            return term.name
        if isinstance(term, Const):
            return str(term.value)
        if isinstance(term, Ite):
            return self.conditional(self.cond(term.cond), self.term(term.then), self.term(term.orelse))
        raise TypeError(f"not a term: {term!r}")

    def statement(self, statement: tuple) -> str:
        kind = statement[0]
        if kind == "let":
            return self.let(statement[1], self.term(statement[2]))
        if kind == "reset":
            _, clock, cond = statement
            return self.reset(clock, self.cond(cond) if cond else None)
        if kind == "ghost":
            return self.ghost()
        if kind == "clear":
            return self.clear(statement[1])
        if kind == "set":
            return self.assign(statement[1], self.term(statement[2]))
        raise TypeError(f"not a statement: {statement!r}")
