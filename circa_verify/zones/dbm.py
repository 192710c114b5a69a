"""Difference-bound matrices on numpy integer arrays.

A zone over clocks ``x1..xn`` is a square int64 array ``D`` of size
``n + 1`` (index 0 is the reference clock, always 0): ``D[i, j]`` bounds
``xi - xj``. A bound ``(v, <=)`` is encoded ``2v + 1`` and ``(v, <)`` is
``2v``, so a smaller code is a tighter bound and the sum of two bounds is
``a + b - ((a | b) & 1)`` (Bengtsson and Yi, "Timed automata: semantics,
algorithms and tools"); :data:`INF` encodes no bound. Every operation here
keeps a canonical (shortest-path closed) DBM canonical; :func:`close`
re-closes after a bulk change. Emptiness shows as a negative diagonal.

Extrapolation is ``Extra+_LU`` (Behrmann, Bouyer, Larsen and Pelanek,
"Lower and upper bounds in zone-based abstractions of timed automata"),
sound for diagonal-free automata such as the closed loop of SEMANTICS.md
section 3.

>>> import numpy as np
>>> d = zero(1); up(d); constrain(d, 1, 0, bound(3)); constrain(d, 0, 1, bound(-2))
True
True
>>> describe(d, ["0", "x"])
'2<=x<=3'
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

import numpy as np

__all__ = [
    "INF",
    "LE_ZERO",
    "LT_ZERO",
    "bound",
    "bound_value",
    "bound_strict",
    "add",
    "zero",
    "universe",
    "close",
    "is_empty",
    "up",
    "constrain",
    "reset",
    "free",
    "copy_clock",
    "includes",
    "extrapolate_lu",
    "describe",
    "contains_point",
]

#: The code of "no bound" (infinity).
INF = np.int64(1 << 60)
#: ``(0, <=)`` and ``(0, <)``.
LE_ZERO = 1
LT_ZERO = 0


def bound(value: int, strict: bool = False) -> int:
    """The code of ``(value, <)`` (strict) or ``(value, <=)``."""
    return 2 * int(value) + (0 if strict else 1)


def bound_value(code: int) -> int:
    return int(code) >> 1


def bound_strict(code: int) -> bool:
    return (int(code) & 1) == 0


def add(a, b):
    """Sum of bound codes (elementwise on arrays); INF absorbs."""
    a = np.asarray(a, dtype=np.int64)
    b = np.asarray(b, dtype=np.int64)
    total = a + b - ((a | b) & 1)
    return np.where((a >= INF) | (b >= INF), INF, total)


def zero(n: int) -> np.ndarray:
    """The zone where all ``n`` clocks are 0."""
    return np.full((n + 1, n + 1), LE_ZERO, dtype=np.int64)


def universe(n: int) -> np.ndarray:
    """All non-negative valuations."""
    d = np.full((n + 1, n + 1), INF, dtype=np.int64)
    d[0, :] = LE_ZERO
    np.fill_diagonal(d, LE_ZERO)
    return d


#: Sums at or above this are infinite: finite codes stay far below (|code| < 2**50),
#: so INF plus any finite code stays above it and no masking is needed while closing.
_HUGE = INF >> 1


def close(d: np.ndarray) -> bool:
    """Floyd-Warshall in place (vectorized per pivot); False if empty."""
    size = d.shape[0]
    for k in range(size):
        col = d[:, k : k + 1]
        row = d[k : k + 1, :]
        np.minimum(d, col + row - ((col | row) & 1), out=d)
        if d[k, k] < LE_ZERO:
            return False
    d[d >= _HUGE] = INF
    return not bool((np.diagonal(d) < LE_ZERO).any())


def is_empty(d: np.ndarray) -> bool:
    return bool((np.diagonal(d) < LE_ZERO).any())


def up(d: np.ndarray) -> None:
    """Let time pass: drop every upper bound ``xi - 0``."""
    d[1:, 0] = INF


def constrain(d: np.ndarray, i: int, j: int, code: int) -> bool:
    """Intersect with ``xi - xj (code)`` and re-close in O(n^2); False if
    the result is empty (``d`` is then left in an unspecified state)."""
    if code >= d[i, j]:
        return True
    back = d[j, i]
    if back < INF:
        total = int(code) + int(back) - ((int(code) | int(back)) & 1)
        if total < LE_ZERO:
            d[0, 0] = -1
            return False
    d[i, j] = code
    col = d[:, i : i + 1]
    row = d[j : j + 1, :]
    left = col + code - ((col | code) & 1)
    np.minimum(d, left + row - ((left | row) & 1), out=d)
    d[d >= _HUGE] = INF
    return True


def reset(d: np.ndarray, x: int) -> None:
    """``x := 0``."""
    d[x, :] = d[0, :]
    d[:, x] = d[:, 0]
    d[x, x] = LE_ZERO


def free(d: np.ndarray, x: int) -> None:
    """Forget everything about ``x`` except ``x >= 0``."""
    d[x, :] = INF
    d[:, x] = d[:, 0]
    d[x, x] = LE_ZERO
    d[0, x] = LE_ZERO


def copy_clock(d: np.ndarray, target: int, source: int) -> None:
    """``target := source``."""
    d[target, :] = d[source, :]
    d[:, target] = d[:, source]
    d[target, target] = LE_ZERO
    d[target, source] = LE_ZERO
    d[source, target] = LE_ZERO


def includes(big: np.ndarray, small: np.ndarray) -> bool:
    """``small`` is a subset of ``big`` (both canonical, non-empty)."""
    return bool((small <= big).all())


def extrapolate_lu(d: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """``Extra+_LU`` in place, then re-close.

    ``lower``/``upper`` hold per clock the largest constant ``x >= c``
    resp. ``x <= c`` is compared with (a very negative value for none);
    entry 0 must be a very large value so the reference row and column are
    never dropped by the first three rules. Returns False if empty.
    """
    value = d >> 1
    finite = d < INF
    low = -value[0, :]  # lower bound of each clock
    drop = finite & (value > lower[:, None])
    drop |= (low > lower)[:, None]
    above_upper = low > upper
    drop[1:, :] |= above_upper[None, :]
    new = np.where(drop, INF, d)
    # the reference row: x_j > U_j keeps only the strict bound (U_j, <), or x_j >= 0
    row_mask = above_upper.copy()
    row_mask[0] = False
    if row_mask.any():
        replacement = np.where(upper >= 0, 2 * (-upper), LE_ZERO)
        new[0, row_mask] = np.minimum(replacement[row_mask], LE_ZERO)
    np.fill_diagonal(new, LE_ZERO)
    if (new == d).all():
        return not is_empty(d)  # nothing loosened: still canonical
    d[:, :] = new
    return close(d)


def contains_point(d: np.ndarray, point: Sequence) -> bool:
    """Whether the valuation ``point`` (index 0 must be 0) lies in ``d``;
    exact for integer or Fraction coordinates."""
    size = d.shape[0]
    for i in range(size):
        for j in range(size):
            code = int(d[i, j])
            if code >= INF:
                continue
            diff = point[i] - point[j]
            limit = code >> 1
            if diff > limit or (diff == limit and (code & 1) == 0):
                return False
    return True


def describe(d: np.ndarray, names: Sequence[str], scale: int = 1) -> str:
    """A readable conjunction of the non-trivial constraints."""
    def num(code: int) -> str:
        return str(Fraction(code >> 1, scale))

    parts: list[str] = []
    size = d.shape[0]
    for i in range(1, size):
        lo, hi = int(d[0, i]), int(d[i, 0])
        text = ""
        if lo != LE_ZERO:
            text = f"{Fraction(-(lo >> 1), scale)}{'<' if lo & 1 == 0 else '<='}"
        text += names[i]
        if hi < INF:
            text += f"{'<' if hi & 1 == 0 else '<='}{num(hi)}"
        if text != names[i]:
            parts.append(text)
    for i in range(1, size):
        for j in range(1, size):
            if i != j and int(d[i, j]) < INF:
                code = int(d[i, j])
                parts.append(f"{names[i]}-{names[j]}{'<' if code & 1 == 0 else '<='}{num(code)}")
    return " && ".join(parts) if parts else "true"
