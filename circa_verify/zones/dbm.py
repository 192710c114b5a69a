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
    "INF32",
    "LE_ZERO",
    "compact_dtype",
    "widen",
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
    "nonempty_all",
    "close_all",
    "constrain_all",
    "up_all",
    "reset_all",
    "free_all",
    "includes_all",
    "extrapolate_lu_all",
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

#: "No bound" in a stack of int32 zones (:func:`compact_dtype`): three of them
#: still sum below 2**31.
INF32 = np.int32(1 << 29)
_INFINITY = {np.dtype(np.int64): (INF, _HUGE), np.dtype(np.int32): (INF32, INF32 >> 1)}


def compact_dtype(largest_constant: int, clocks: int) -> np.dtype:
    """int32 when every finite code of a zone over ``clocks`` clocks whose
    constants are at most ``largest_constant`` stays far inside int32
    (stored zones are bounded by the constants, a successor's closure sums
    at most ``clocks + 2`` of them), else int64. Half the bytes, and numpy
    runs about twice as fast on them."""
    return np.dtype(np.int32) if 8 * (clocks + 2) * (abs(largest_constant) + 1) < 1 << 26 else np.dtype(np.int64)


def widen(d: np.ndarray) -> np.ndarray:
    """An int64 copy of a zone or stack, with :data:`INF` for no bound."""
    if d.dtype == np.int64:
        return d.copy()
    wide = d.astype(np.int64)
    wide[wide >= INF32] = INF
    return wide


# ---------------------------------------------------------------- stacks
# Every operation works on a stack of zones, an int64 array of shape
# ``(k, n + 1, n + 1)``, so that the zone engine pays numpy's per-call cost
# once per batch of successors, not once per zone (issue 13, item 2). The
# single-zone functions further down are these with ``k = 1``.

def _sum(a: np.ndarray, b) -> np.ndarray:
    """Bound-code sum without masking: a sum involving INF stays >= _HUGE."""
    return a + b - ((a | b) & 1)


def _clamp(d: np.ndarray) -> None:
    inf, huge = _INFINITY[d.dtype]
    d[d >= huge] = inf


def nonempty_all(d: np.ndarray) -> np.ndarray:
    """Per zone of the stack: not empty (no negative diagonal)."""
    return np.diagonal(d, axis1=1, axis2=2).min(axis=1) >= LE_ZERO


def _relax(d: np.ndarray, left: np.ndarray, right: np.ndarray, total: np.ndarray, parity: np.ndarray) -> None:
    """``d = min(d, left + right)`` in bound codes, in place, with the
    temporaries ``total`` and ``parity`` (no allocation per call)."""
    np.add(left, right, out=total)
    np.bitwise_or(left, right, out=parity)
    np.bitwise_and(parity, 1, out=parity)
    np.subtract(total, parity, out=total)
    np.minimum(d, total, out=d)


def close_all(d: np.ndarray) -> np.ndarray:
    """Floyd-Warshall on every zone of the stack in place; per zone, not empty."""
    total = np.empty_like(d)
    parity = np.empty_like(d)
    for k in range(d.shape[1]):
        _relax(d, d[:, :, k : k + 1], d[:, k : k + 1, :], total, parity)
    _clamp(d)
    return nonempty_all(d)


def constrain_all(d: np.ndarray, i: np.ndarray, j: np.ndarray, code: np.ndarray) -> np.ndarray:
    """Intersect zone ``r`` of the (canonical) stack with ``x[i[r]] - x[j[r]]
    (code[r])`` and re-close in O(n^2) each; per zone, not empty (an empty
    zone is left in an unspecified state)."""
    rows = np.arange(d.shape[0])
    into_i = d[rows, :, i]           # d[x, i] per zone
    from_j = d[rows, j, :]           # d[j, y] per zone
    left = _sum(into_i, code.astype(d.dtype)[:, None])
    _relax(d, left[:, :, None], from_j[:, None, :], np.empty_like(d), np.empty_like(d))
    _clamp(d)
    return nonempty_all(d)


def up_all(d: np.ndarray) -> None:
    """Let time pass in every zone: drop every upper bound ``xi - 0``."""
    d[:, 1:, 0] = _INFINITY[d.dtype][0]


def reset_all(d: np.ndarray, clocks: np.ndarray) -> None:
    """``x := 0`` for every clock ``x`` with ``clocks[r, x]`` set, in zone ``r``."""
    d[:] = np.where(clocks[:, :, None], d[:, 0:1, :], d)
    d[:] = np.where(clocks[:, None, :], d[:, :, 0:1], d)


def free_all(d: np.ndarray, clocks: np.ndarray) -> None:
    """Forget everything about the clocks set in ``clocks[r]`` (but ``x >= 0``), in zone ``r``."""
    d[:] = np.where(clocks[:, :, None], _INFINITY[d.dtype][0], d)
    d[:] = np.where(clocks[:, None, :], d[:, :, 0:1], d)  # x - y: only x >= 0 is known; 0 - x <= 0
    size = d.shape[1]
    diagonal = d[:, np.arange(size), np.arange(size)]
    d[:, np.arange(size), np.arange(size)] = np.where(clocks, LE_ZERO, diagonal)


def includes_all(big: np.ndarray, small: np.ndarray) -> np.ndarray:
    """Per pair ``r``: ``small[r]`` is a subset of ``big[r]`` (canonical, non-empty)."""
    return (small <= big).all(axis=(1, 2))


def extrapolate_lu_all(d: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """``Extra+_LU`` on every zone of the stack in place, then re-close the
    zones it loosened; per zone, not empty.

    ``lower``/``upper`` hold per clock the largest constant ``x >= c``
    resp. ``x <= c`` is compared with (a very negative value for none);
    entry 0 must be a very large value so the reference row and column are
    never dropped by the first three rules.
    """
    inf = _INFINITY[d.dtype][0]
    value = d >> 1
    low = -value[:, 0, :]  # lower bound of each clock, per zone
    drop = (d < inf) & (value > lower[None, :, None])
    drop |= (low > lower[None, :])[:, :, None]
    above_upper = low > upper[None, :]
    above_upper[:, 0] = False
    drop[:, 1:, :] |= above_upper[:, None, :]
    new = np.where(drop, inf, d)
    # the reference row: x_j > U_j keeps only the strict bound (U_j, <), or x_j >= 0
    replacement = np.minimum(np.where(upper >= 0, 2 * (-upper), LE_ZERO), LE_ZERO)
    new[:, 0, :] = np.where(above_upper, replacement.astype(d.dtype)[None, :], new[:, 0, :])
    size = d.shape[1]
    new[:, np.arange(size), np.arange(size)] = LE_ZERO
    loosened = (new != d).any(axis=(1, 2))
    result = nonempty_all(d)
    if loosened.any():
        changed = np.flatnonzero(loosened)
        block = new[changed]
        result[changed] = close_all(block)
        d[changed] = block
    return result


# ---------------------------------------------------------------- one zone
def close(d: np.ndarray) -> bool:
    """Floyd-Warshall in place; False if empty."""
    stack = d[None]
    return bool(close_all(stack)[0])


def is_empty(d: np.ndarray) -> bool:
    return bool((np.diagonal(d) < LE_ZERO).any())


def up(d: np.ndarray) -> None:
    """Let time pass: drop every upper bound ``xi - 0``."""
    d[1:, 0] = INF


def constrain(d: np.ndarray, i: int, j: int, code: int) -> bool:
    """Intersect with ``xi - xj (code)`` and re-close in O(n^2); False if
    the result is empty (``d`` is then left in an unspecified state)."""
    return bool(constrain_all(d[None], np.array([i]), np.array([j]), np.array([code], dtype=np.int64))[0])


def _one_clock(d: np.ndarray, x: int) -> np.ndarray:
    mask = np.zeros((1, d.shape[0]), dtype=bool)
    mask[0, x] = True
    return mask


def reset(d: np.ndarray, x: int) -> None:
    """``x := 0``."""
    reset_all(d[None], _one_clock(d, x))


def free(d: np.ndarray, x: int) -> None:
    """Forget everything about ``x`` except ``x >= 0``."""
    free_all(d[None], _one_clock(d, x))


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
    """``Extra+_LU`` in place, then re-close (:func:`extrapolate_lu_all`);
    False if empty."""
    return bool(extrapolate_lu_all(d[None], lower, upper)[0])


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
