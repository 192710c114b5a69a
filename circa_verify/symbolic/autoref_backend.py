"""The ``autoref`` backend: :mod:`dd.autoref` (dd's pure-Python BDDs).

Only adapts the package; the meaning of every operation is in :mod:`.space`.
"""

from __future__ import annotations

from typing import Any, Sequence

from dd import autoref as _autoref
from dd import bdd as _ddbdd

from .encoding import Encoding
from .dd_space import DDSpace

__all__ = ["AutorefSpace"]


class _Manager(_ddbdd.BDD):
    """dd's pure-Python manager without its shutdown self-check.

    ``dd.bdd.BDD.__del__`` raises when nodes are still referenced; when a
    space is collected with a reference cycle, Python finalizes the manager
    and the :class:`dd.autoref.Function` objects in no fixed order, so the
    check would fire (as an unraisable exception) although nothing leaks.
    """

    def __del__(self) -> None:
        pass


class AutorefSpace(DDSpace):
    """A state space whose sets are :class:`dd.autoref.Function` nodes."""

    backend = "autoref"

    def __init__(self, encoding: Encoding) -> None:
        super().__init__(encoding)

    def _init_bdd(self, nbits: int) -> None:
        self._bdd = _autoref.BDD()
        manager = _Manager()
        self._bdd._bdd = manager
        self._bdd.vars = manager.vars
        self._declare(nbits)

    def _count(self, u: Any) -> int:
        return int(self._bdd.count(u, nvars=self._nbits))

    def _nodes(self, us: Sequence[Any]) -> int:
        if not us:
            return 0
        return len(us[0].manager.descendants([u.node for u in us]))
