"""Difference-bound matrices over exact rationals, in plain Python.

A second, deliberately simple implementation of zones (no numpy, no bound
codes): a bound is ``(value, strict)`` with ``value`` a
:class:`fractions.Fraction`, or ``None`` for infinity. The counterexample
builder uses it to pick exact rational points backward along a symbolic
path, and the certificate checker uses it so that it shares no zone code
with the engine (SEMANTICS.md section 5: a small, separate checker).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

__all__ = ["Bound", "QZone"]

Bound = tuple[Fraction, bool] | None  # (value, strict); None = no bound


def _add(a: Bound, b: Bound) -> Bound:
    if a is None or b is None:
        return None
    return (a[0] + b[0], a[1] or b[1])


def _lt(a: Bound, b: Bound) -> bool:
    """``a`` is a strictly tighter bound than ``b``."""
    if a is None:
        return False
    if b is None:
        return True
    if a[0] != b[0]:
        return a[0] < b[0]
    return a[1] and not b[1]


def _le(a: Bound, b: Bound) -> bool:
    return a == b or _lt(a, b)


_ZERO: Bound = (Fraction(0), False)


def _tighten(row: list[Bound], via: Bound, through: Sequence[Bound]) -> None:
    """``row[j] := min(row[j], via + through[j])`` for every ``j``: one
    relaxation step of the shortest-path closure (``through`` may be ``row``
    itself, read as it is updated, as Floyd-Warshall allows)."""
    for j, bound in enumerate(through):
        candidate = _add(via, bound)
        if _lt(candidate, row[j]):
            row[j] = candidate


class QZone:
    """A zone over ``n`` clocks (index 0 is the reference clock)."""

    def __init__(self, n: int, matrix: list[list[Bound]] | None = None) -> None:
        self.n = n
        if matrix is None:
            matrix = [[_ZERO] * (n + 1) for _ in range(n + 1)]
        self.m = matrix

    # -- construction ---------------------------------------------------------
    @classmethod
    def zero(cls, n: int) -> "QZone":
        return cls(n)

    @classmethod
    def universe(cls, n: int) -> "QZone":
        m: list[list[Bound]] = [[None] * (n + 1) for _ in range(n + 1)]
        for j in range(n + 1):
            m[0][j] = _ZERO
            m[j][j] = _ZERO
        return cls(n, m)

    @classmethod
    def from_constraints(cls, n: int, constraints: Sequence[tuple[int, int, Fraction, bool]]) -> "QZone":
        """``xi - xj <(=) c`` for each ``(i, j, c, strict)``, over all
        non-negative valuations; closed on return."""
        zone = cls.universe(n)
        for i, j, c, strict in constraints:
            if _lt((Fraction(c), strict), zone.m[i][j]):
                zone.m[i][j] = (Fraction(c), strict)
        zone.close()
        return zone

    def copy(self) -> "QZone":
        return QZone(self.n, [row[:] for row in self.m])

    # -- operations -------------------------------------------------------------
    def close(self) -> bool:
        m = self.m
        size = self.n + 1
        for k in range(size):
            mk = m[k]
            for i in range(size):
                mik = m[i][k]
                if mik is not None:
                    _tighten(m[i], mik, mk)
        return not self.is_empty()

    def is_empty(self) -> bool:
        return any(_lt(self.m[i][i], _ZERO) for i in range(self.n + 1))

    def up(self) -> None:
        for i in range(1, self.n + 1):
            self.m[i][0] = None

    def constrain(self, i: int, j: int, value: Fraction, strict: bool = False) -> bool:
        """Intersect a closed zone with ``xi - xj <(=) value`` and re-close
        in O(n^2); False if empty (the zone is then marked empty)."""
        new: Bound = (Fraction(value), strict)
        m = self.m
        if not _lt(new, m[i][j]):
            return not self.is_empty()
        if _lt(_add(m[j][i], new), _ZERO):
            m[0][0] = (Fraction(-1), False)
            return False
        m[i][j] = new
        size = self.n + 1
        col = [m[k][i] for k in range(size)]
        row = m[j][:]
        for k in range(size):
            left = _add(col[k], new)
            if left is not None:
                _tighten(m[k], left, row)
        return True

    def reset(self, x: int, value: Fraction = Fraction(0)) -> None:
        m = self.m
        for j in range(self.n + 1):
            m[x][j] = _add((Fraction(value), False), m[0][j])
            m[j][x] = _add(m[j][0], (-Fraction(value), False))
        m[x][x] = _ZERO

    def copy_clock(self, target: int, source: int) -> None:
        m = self.m
        for j in range(self.n + 1):
            m[target][j] = m[source][j]
            m[j][target] = m[j][source]
        m[target][target] = _ZERO
        m[target][source] = _ZERO
        m[source][target] = _ZERO

    def includes(self, other: "QZone") -> bool:
        """``other`` is a subset of ``self`` (both closed, ``other`` non-empty)."""
        return all(
            _le(other.m[i][j], self.m[i][j]) for i in range(self.n + 1) for j in range(self.n + 1)
        )

    def contains(self, point: Sequence[Fraction]) -> bool:
        """``point[0]`` must be 0."""
        for i in range(self.n + 1):
            for j in range(self.n + 1):
                b = self.m[i][j]
                if b is None:
                    continue
                diff = point[i] - point[j]
                if diff > b[0] or (diff == b[0] and b[1]):
                    return False
        return True

    def fix(self, x: int, value: Fraction) -> bool:
        """Intersect with ``x == value``."""
        return self.constrain(x, 0, value) and self.constrain(0, x, -value)

    def pick(self, order: Sequence[int] | None = None, prefer_low: bool = True) -> list[Fraction]:
        """An exact point of the (non-empty, closed) zone: clocks fixed one
        at a time, each to its smallest admissible value (a midpoint or
        bound + 1 where the bound is strict)."""
        zone = self.copy()
        point = [Fraction(0)] * (self.n + 1)
        for x in order if order is not None else range(1, self.n + 1):
            lo_bound = zone.m[0][x]
            hi_bound = zone.m[x][0]
            lo = -lo_bound[0] if lo_bound is not None else Fraction(0)
            lo_strict = lo_bound[1] if lo_bound is not None else False
            if prefer_low or hi_bound is None:
                if not lo_strict:
                    value = lo
                elif hi_bound is not None:
                    value = (lo + hi_bound[0]) / 2
                else:
                    value = lo + 1
            else:
                if not hi_bound[1]:
                    value = hi_bound[0]
                else:
                    value = (lo + hi_bound[0]) / 2
            if not zone.fix(x, value):
                raise RuntimeError(f"internal error: no point with clock {x} = {value} in a non-empty zone")
            point[x] = value
        return point

    def entries(self) -> list[tuple[int, int, Fraction, bool]]:
        """The finite off-diagonal bounds, row by row."""
        out = []
        for i in range(self.n + 1):
            for j in range(self.n + 1):
                b = self.m[i][j]
                if i != j and b is not None:
                    out.append((i, j, b[0], b[1]))
        return out
