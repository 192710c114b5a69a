"""The tightest preemption of a plan the zone engine verified.

Issue 14, item 2; SEMANTICS.md section 3. A nonvolitional ``t`` with
``dmin(t) > 0`` and a FAILURE outcome fires once its clock ``x_t`` reaches
``dmin(t)`` while it stays enabled; a verified plan keeps every reachable
``x_t`` below it. :func:`zone_slack` is the smallest ``dmin(t) - sup x_t``
over the stored symbolic states where such a ``t`` is enabled (``sup x_t``
is the DBM entry ``x_t - 0 <= c``), with that ``t`` and the location.

Exact although the stored zones are extrapolated (``Extra+_LU``,
:func:`circa_verify.zones.dbm.extrapolate_lu_all`): ``L(x_t)`` is
``dmin(t)``. For any ``c <= dmin(t)``, add to every location enabling ``t``
an edge to a fresh sink with guard ``x_t >= c``: the constants stay the
same (``c <= L(x_t)``), so the search and its zones stay the same, and
``Extra+_LU`` preserves location reachability, so the sink is reached
abstractly (some stored zone meets ``x_t >= c``, its entry is at least
``(c, <=)``) iff some exact run reaches ``x_t = c`` with ``t`` enabled.
Hence the largest stored upper bound of ``x_t`` below ``dmin(t)`` is the
exact supremum over all runs. Every constraint of the automaton is
non-strict (guards ``x >= c``, invariants ``x <= c``), so the bounds are
non-strict and the supremum is attained; a strict bound would make the
value an infimum of slacks, not a slack some run has.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Mapping

import numpy as np

from ..results import Slack
from . import dbm

__all__ = ["zone_slack"]


def zone_slack(search, stored: Mapping) -> Slack | None:
    """The smallest ``dmin(t) - sup x_t`` over ``stored`` (location ->
    zone numbers of :class:`circa_verify.zones.engine.ZoneSearch`), or None
    when no stored location enables such a ``t``."""
    loop = search.loop
    watched = [(t, loop.clock_of[t.name]) for t in loop.clocked if t.dmin > 0 and t.leads_to_failure]
    if not watched:
        return None
    # the upper bound ``x - 0 <= c`` of every clock in every interned zone, in one table
    size = search.size
    table = np.frombuffer(b"".join(search.zone_bytes), dtype=search.dtype).reshape(-1, size, size)[:, :, 0]
    unbounded = dbm.INF32 if search.dtype == np.int32 else dbm.INF
    best: tuple[Fraction, str, object] | None = None
    for t, clock in watched:
        numbers: list[int] = []
        owners: list[object] = []
        for location, held in stored.items():
            if location[0] is not None and held and t.name in loop.enabled(location[0]):
                numbers.extend(held)
                owners.extend([location] * len(held))
        if not numbers:
            continue
        tops = table[np.asarray(numbers), clock]
        tops = np.where(tops >= unbounded, -1, tops)   # no finite bound: none in a verified plan
        k = int(tops.argmax())
        if tops[k] < 0:
            continue
        value = t.dmin - loop.seconds(dbm.bound_value(int(tops[k])))
        if best is None or value < best[0]:
            best = (value, t.name, owners[k])
    if best is None:
        return None
    value, name, location = best
    return Slack(engine="zone", value=value, transition=name, node=_describe(loop, location))


def _describe(loop, location) -> str:
    """A location as ``feature=value, ...`` (and ``ghost ACTION``), as the
    latency engine names its nodes."""
    state, ghost, _ = location
    text = loop.world.describe(state)
    if ghost is not None:
        text += f", ghost {loop.actions[ghost].name}"
    return text
