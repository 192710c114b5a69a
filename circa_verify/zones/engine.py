"""The zone engine: exact verification of SEMANTICS.md section 3.

Forward reachability on the zone graph of the closed loop
(:mod:`circa_verify.semantics.closedloop`), with a passed/waiting list and
inclusion subsumption (a new zone included in a stored zone of the same
location is dropped; stored zones included in a new one are retired).

How it is built for speed (issue 13, item 2):

- **One location per (world state, pending ghost).** The closed loop's
  episode clocks ``e0``/``e1`` swap roles at a ghost's creation; the search
  reads the edges with the roles fixed (:meth:`ClosedLoop.canonical_moves`:
  ``z := y`` is a clock copy, as section 3 allows), so locations do not
  double by which clock plays ``y``.
- **Zones are interned.** A zone is stored once, as the bytes of its
  canonical DBM (int32 when the constants allow), and named by a small
  integer; a location holds the integers of its zones. Canonical DBMs are
  unique, so equal zones are equal integers.
- **Successors are computed in batches and once.** The edges of a chunk of
  waiting locations are read first; every ``(zone, clock signature of the
  edge)`` pair not seen before is computed in one batch of numpy operations
  over a stack of DBMs (:mod:`.dbm`'s ``*_all`` functions), so numpy's
  per-call cost is paid per batch, not per zone, and locations that share a
  zone share its successors. The signature is everything the zone
  successor depends on: guard, copy, resets, target invariant, the target's
  inactive clocks and whether the target is a violation.

Two abstractions keep the search finite and small, both exact for location
reachability: clocks that cannot matter before their next reset are freed
(:meth:`ClosedLoop.active_clocks`), and every zone is extrapolated with
``Extra+_LU`` (:func:`.dbm.extrapolate_lu_all`). A violation's symbolic path
is turned into the closed loop's own edges (role by role) and into an exact
timed run by :mod:`.trace`, which recomputes the zones without abstraction,
and re-checked by the independent :mod:`.replay`.
"""

from __future__ import annotations

import time
from collections import deque
from typing import Callable

import numpy as np

from ..semantics.budget import checkpoint
from ..semantics.closedloop import ClosedLoop, Edge, Location, build_closed_loop
from ..semantics.world import State
from ..language.model import Plan
from ..results import Verdict
from . import dbm
from .evidence import zone_evidence
from .goals import zone_goals
from .replay import replay_run
from .slack import zone_slack
from .trace import build_trace

__all__ = ["verify_zone", "ZoneSearch", "SearchResult"]

_NEG = -(1 << 40)  # "no constant" (-inf) in the LU arrays
_BIG = 1 << 40
#: successor results besides a zone number
_EMPTY, _VIOLATION = -1, -2
#: how many waiting zones are expanded together
_CHUNK = 2048
#: memo entries kept at most (each is a few dozen bytes)
_MEMO_LIMIT = 8_000_000


class SearchResult:
    """What the search found: the violation's path (edges of the closed loop
    from an initial location) or None, and the stored zones per location."""

    def __init__(self) -> None:
        self.violation: list[Edge] | None = None
        self.violation_start: Location | None = None
        self.stored: dict[Location, list[int]] = {}   # the numbers of its zones (ZoneSearch.zone)
        self.explored = 0
        self.successors = 0
        self.locations = 0
        self.stored_count = 0
        self.distinct_zones = 0


class _Signatures:
    """The clock signatures of edges, interned, with their parts as padded
    numpy tables for the batches: guard atoms ``x >= c`` (as ``0 - x <=
    -c``), the copy ``z := y``, the reset clocks, the target invariant
    ``x <= c``, the freed clocks, and the kind of target."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.ids: dict[tuple, int] = {}
        self._rows: list[tuple] = []
        self._built = 0          # rows already in the tables
        self._tables: list[np.ndarray] | None = None

    def intern(self, guard: tuple, copy: bool, resets: tuple, invariant: tuple, inactive: tuple, kind: int) -> int:
        key = (guard, copy, resets, invariant, inactive, kind)
        number = self.ids.get(key)
        if number is None:
            number = len(self._rows)
            self.ids[key] = number
            self._rows.append(key)
        return number

    def _block(self, rows: list[tuple]) -> list[np.ndarray]:
        """The tables of ``rows`` alone."""
        size, count = self.size, len(rows)
        width_g = max([len(r[0]) for r in rows] + [1])
        width_i = max([len(r[3]) for r in rows] + [1])
        guard_clock = np.full((count, width_g), -1, dtype=np.int64)
        guard_code = np.zeros((count, width_g), dtype=np.int64)
        inv_clock = np.full((count, width_i), -1, dtype=np.int64)
        inv_code = np.zeros((count, width_i), dtype=np.int64)
        copy = np.zeros(count, dtype=bool)
        resets = np.zeros((count, size), dtype=bool)
        inactive = np.zeros((count, size), dtype=bool)
        kind = np.zeros(count, dtype=np.int8)
        for r, (g, c, rs, inv, ina, k) in enumerate(rows):
            for a, (clock, ticks) in enumerate(g):
                guard_clock[r, a] = clock
                guard_code[r, a] = dbm.bound(-ticks)
            for a, (clock, ticks) in enumerate(inv):
                inv_clock[r, a] = clock
                inv_code[r, a] = dbm.bound(ticks)
            copy[r] = c
            resets[r, list(rs)] = True
            inactive[r, list(ina)] = True
            kind[r] = k
        return [guard_clock, guard_code, copy, resets, inv_clock, inv_code, inactive, kind]

    def tables(self) -> tuple:
        """``(guard clocks, guard codes, copy, resets, invariant clocks,
        invariant codes, inactive, kind)``, one row per signature; the rows
        interned since the last call are appended (atom columns padded)."""
        if self._built < len(self._rows):
            block = self._block(self._rows[self._built:])
            if self._tables is None:
                self._tables = block
            else:
                for column in (0, 1, 4, 5):  # atom tables: pad the narrower one
                    old, new = self._tables[column], block[column]
                    fill = -1 if column in (0, 4) else 0
                    width = max(old.shape[1], new.shape[1])
                    if old.shape[1] < width:
                        old = np.hstack([old, np.full((old.shape[0], width - old.shape[1]), fill, dtype=old.dtype)])
                    if new.shape[1] < width:
                        new = np.hstack([new, np.full((new.shape[0], width - new.shape[1]), fill, dtype=new.dtype)])
                    self._tables[column], block[column] = old, new
                self._tables = [np.concatenate([old, new]) for old, new in zip(self._tables, block)]
            self._built = len(self._rows)
        return tuple(self._tables)


#: target kinds of a signature
_ORDINARY, _TO_FAILURE, _AMBIGUOUS = 0, 1, 2


class ZoneSearch:
    """Breadth-first zone-graph search over one :class:`ClosedLoop`.

    ``allowed``: when given, a set of world states; edges into other states
    are dropped and the states remembered in :attr:`outside` (the search
    of the automaton cut down to ``allowed``, :mod:`.exact`)."""

    def __init__(self, loop: ClosedLoop, allowed: set[State] | None = None,
                 initial: list[Location] | None = None) -> None:
        self.loop = loop
        self.n = loop.clock_count
        self.size = self.n + 1
        self.allowed = allowed
        self.outside: set[State] = set()
        self._initial = initial
        lower, upper = loop.max_constants()
        largest = max([v for v in lower + upper if v is not None], default=0)
        if largest >= 1 << 46:
            raise ValueError(f"a delay bound of {loop.seconds(largest)} s is too large for ticks of "
                             f"1/{loop.scale} s: the zone engine counts in 64-bit integers")
        #: the zones' integer type: int32 when the constants allow (:func:`.dbm.compact_dtype`)
        self.dtype = dbm.compact_dtype(largest, self.n)
        self.lower = np.array([_BIG] + [_NEG if v is None else v for v in lower[1:]], dtype=np.int64)
        self.upper = np.array([_BIG] + [_NEG if v is None else v for v in upper[1:]], dtype=np.int64)
        self.episode = loop.episode
        if self.episode is not None:
            e0, e1 = self.episode
            order = list(range(self.size))
            order[e0], order[e1] = e1, e0
            self._copy_order = np.array(order)
        self.signatures = _Signatures(self.size)
        self._target_class: dict[Location, int] = {}   # location -> its class number
        self._class_ids: dict[tuple, int] = {}          # (invariant, inactive clocks, kind) -> number
        self._inactive: dict[frozenset[int], tuple[int, ...]] = {}  # active clocks -> the others
        self._classes: list[tuple] = []
        self._signature_of: dict[tuple, int] = {}       # (guard, copy, resets, class) -> signature
        self.zone_bytes: list[bytes] = []
        self.zone_ids: dict[bytes, int] = {}
        self.zone_weight: list[int] = []
        self._memo: dict[int, int] = {}
        self._inclusions: dict[int, bool] = {}  # big << 32 | small: small is included in big
        self.memo_hits = 0

    # -- zones ----------------------------------------------------------------
    def intern(self, zone: np.ndarray) -> int:
        """The number of ``zone`` (a canonical DBM), given on first sight."""
        return self._intern_stack(np.ascontiguousarray(zone, dtype=self.dtype)[None])[0]

    def _intern_stack(self, stack: np.ndarray) -> list[int]:
        """The numbers of the zones of ``stack``, new ones numbered in turn
        (with their :attr:`zone_weight`: how many bounds are infinite, then
        the sum of the finite ones, which strictly grows with strict
        inclusion, since a subset's bounds are each at most the superset's)."""
        data = np.ascontiguousarray(stack).tobytes()
        width = self.size * self.size * self.dtype.itemsize
        infinite = stack >= (dbm.INF32 if self.dtype == np.int32 else dbm.INF)
        weights = ((infinite.sum(axis=(1, 2)).astype(np.int64) << 58)
                   + np.where(infinite, 0, stack).sum(axis=(1, 2), dtype=np.int64) + (1 << 57)).tolist()
        ids, zone_bytes, zone_weight = self.zone_ids, self.zone_bytes, self.zone_weight
        numbers = []
        for k in range(len(stack)):
            piece = data[k * width:(k + 1) * width]
            number = ids.get(piece)
            if number is None:
                number = ids[piece] = len(zone_bytes)
                zone_bytes.append(piece)
                zone_weight.append(weights[k])
            numbers.append(number)
        return numbers

    def zone(self, number: int) -> np.ndarray:
        """The zone named ``number``, as an int64 DBM (:data:`.dbm.INF` for no bound)."""
        return dbm.widen(np.frombuffer(self.zone_bytes[number], dtype=self.dtype).reshape(self.size, self.size))

    def _stack(self, numbers, writable: bool = True) -> np.ndarray:
        data = b"".join([self.zone_bytes[k] for k in numbers])
        stack = np.frombuffer(data, dtype=self.dtype).reshape(-1, self.size, self.size)
        return stack.copy() if writable else stack

    # -- the discrete part ------------------------------------------------------
    def _class(self, target: Location) -> tuple:
        """What the zone successor needs of ``target``: invariant, inactive clocks, kind."""
        loop = self.loop
        if target[0] is None:
            return ((), (), _TO_FAILURE)
        active = loop.active_clocks(target)
        inactive = self._inactive.get(active)
        if inactive is None:
            inactive = self._inactive[active] = tuple(k for k in range(1, self.size) if k not in active)
        return (loop.invariant(target), inactive, _AMBIGUOUS if loop.is_violation(target) else _ORDINARY)

    def moves(self, location: Location) -> list[tuple[int, Location, int]]:
        """``(edge index, target, signature)`` for the edges out of the
        (role 0) ``location``; the index is the edge's in
        :meth:`ClosedLoop.edges` of every role of the location."""
        out = []
        classes = self._target_class
        signatures = self._signature_of
        allowed = self.allowed
        for index, (target, guard, resets, copy) in enumerate(self.loop.canonical_moves(location[0], location[1])):
            if allowed is not None and target[0] is not None and target[0] not in allowed:
                self.outside.add(target[0])
                continue
            number = classes.get(target)
            if number is None:
                number = classes[target] = self._class_number(target)
            signature = signatures.get((guard, copy, resets, number))
            if signature is None:
                signature = self._signature(guard, copy, resets, number)
            out.append((index, target, signature))
        return out

    def _signature(self, guard: tuple, copy: bool, resets: tuple, number: int) -> int:
        """The signature of an edge with ``guard``, ``copy`` and ``resets``
        into a target of class ``number`` (remembered under that key)."""
        invariant, inactive, kind = self._classes[number]
        if kind == _TO_FAILURE:
            signature = self.signatures.intern(guard, False, (), (), (), kind)
        else:
            signature = self.signatures.intern(guard, copy, resets, invariant, inactive, kind)
        self._signature_of[(guard, copy, resets, number)] = signature
        return signature

    def _class_number(self, target: Location) -> int:
        found = self._class(target)
        number = self._class_ids.get(found)
        if number is None:
            number = self._class_ids[found] = len(self._classes)
            self._classes.append(found)
        return number

    def initial_locations(self) -> list[Location]:
        if self._initial is not None:
            return [loc for loc in self._initial if self.allowed is None or loc[0] in self.allowed]
        return self.loop.initial_locations()

    # -- zone successors ----------------------------------------------------------
    def _constrain_slots(self, d: np.ndarray, alive: np.ndarray, clocks: np.ndarray, codes: np.ndarray,
                         lower_bound: bool) -> None:
        """Intersect every zone with its atoms (one column of ``clocks`` per
        slot, -1 for none): ``0 - x <= code`` or ``x - 0 <= code``."""
        for slot in range(clocks.shape[1]):
            rows = np.flatnonzero(alive & (clocks[:, slot] >= 0))
            if rows.size == 0:
                continue
            block = d[rows]
            clock = clocks[rows, slot]
            zero = np.zeros(rows.size, dtype=np.int64)
            if lower_bound:
                ok = dbm.constrain_all(block, zero, clock, codes[rows, slot])
            else:
                ok = dbm.constrain_all(block, clock, zero, codes[rows, slot])
            d[rows] = block
            alive[rows] &= ok

    def successors(self, pairs: list[int]) -> dict[int, int]:
        """For memo keys ``zone << 32 | signature``: the number of the
        abstracted successor zone, :data:`_EMPTY`, or :data:`_VIOLATION` (a
        non-empty entry into FAILURE or an ambiguous state). Memoized."""
        memo = self._memo
        answer: dict[int, int] = {}
        todo = []
        for key in dict.fromkeys(pairs):
            found = memo.get(key)
            if found is None:
                todo.append(key)
            else:
                answer[key] = found
        self.memo_hits += len(pairs) - len(todo)
        if todo:
            results = self._compute(todo)
            answer.update(results)
            if len(memo) < _MEMO_LIMIT:
                memo.update(results)
        return answer

    def _compute(self, keys: list[int]) -> dict[int, int]:
        guard_clock, guard_code, copy, resets, inv_clock, inv_code, inactive, kind = self.signatures.tables()
        zones = [key >> 32 for key in keys]
        sigs = np.array([key & 0xFFFFFFFF for key in keys], dtype=np.int64)
        d = self._stack(zones)
        count = len(keys)
        alive = np.ones(count, dtype=bool)
        self._constrain_slots(d, alive, guard_clock[sigs], guard_code[sigs], lower_bound=True)
        kinds = kind[sigs]
        result = np.full(count, _EMPTY, dtype=np.int64)
        result[alive & (kinds == _TO_FAILURE)] = _VIOLATION
        alive &= kinds != _TO_FAILURE
        go = np.flatnonzero(alive)
        if go.size:
            # copy z := y, then the resets, then the target invariant
            swapped = go[copy[sigs[go]]]
            if swapped.size:
                d[swapped] = d[swapped][:, self._copy_order][:, :, self._copy_order]
            block = d[go]
            dbm.reset_all(block, resets[sigs[go]])
            d[go] = block
            inv_c, inv_k = inv_clock[sigs], inv_code[sigs]
            self._constrain_slots(d, alive, inv_c, inv_k, lower_bound=False)
            ambiguous = alive & (kinds == _AMBIGUOUS)
            result[ambiguous] = _VIOLATION
            alive &= ~ambiguous
            go = np.flatnonzero(alive)
        if go.size:
            # delay within the invariant, free the inactive clocks, extrapolate, keep the invariant
            block = d[go]
            dbm.up_all(block)
            d[go] = block
            self._constrain_slots(d, alive, inv_c, inv_k, lower_bound=False)
            go = np.flatnonzero(alive)
        if go.size:
            block = d[go]
            dbm.free_all(block, inactive[sigs[go]])
            alive[go] &= dbm.extrapolate_lu_all(block, self.lower, self.upper)
            d[go] = block
            self._constrain_slots(d, alive, inv_c, inv_k, lower_bound=False)
            rows = np.flatnonzero(alive)
            if rows.size:
                result[rows] = self._intern_stack(d[rows])
        return dict(zip(keys, result.tolist()))

    def initial_zone(self, location: Location) -> int:
        """The number of the initial zone of ``location`` (all clocks 0, then
        what every successor gets: the invariant, time let pass within it,
        the abstraction), :data:`_EMPTY`, or :data:`_VIOLATION` when
        ``location`` is a violation: the successor of the all-zero zone
        along an edge without guard or reset."""
        zero = self.intern(np.full((self.size, self.size), dbm.LE_ZERO, dtype=self.dtype))
        signature = self._signature((), False, (), self._class_number(location))
        key = zero << 32 | signature
        return self.successors([key])[key]

    # -- the search -------------------------------------------------------------------
    def explore(self, *, retire: bool = True, is_goal: Callable[[Location], bool] | None = None,
                progress=None, every: int = 2000) -> SearchResult:
        """Explore the zone graph breadth first, chunk by chunk.

        Without ``is_goal``: stop at the first violation (its path in
        :attr:`SearchResult.violation`), else explore everything. With
        ``is_goal``: skip violations, never retire a stored zone (so the
        first location found is at the least depth), and stop at the first
        location ``is_goal`` accepts, its path in ``violation``.
        ``progress(explored, waiting)`` is called every ``every`` explored
        zones (for a progress line: engines never print)."""
        loop = self.loop
        out = SearchResult()
        where: list[Location] = []
        zone_of: list[int] = []
        parent: list[int] = []
        via: list[int] = []
        alive = bytearray()
        passed: dict[Location, list[int]] = {}   # location -> its live nodes
        waiting: deque[int] = deque()

        def add(location: Location, zone: int, source: int, index: int) -> None:
            node = len(where)
            where.append(location)
            zone_of.append(zone)
            parent.append(source)
            via.append(index)
            alive.append(1)
            passed.setdefault(location, []).append(node)
            waiting.append(node)

        def finish(node: int, last: int | None) -> SearchResult:
            indices = [] if last is None else [last]
            while parent[node] >= 0:
                indices.append(via[node])
                node = parent[node]
            indices.reverse()
            start = where[node]
            edges: list[Edge] = []
            location = start
            for index in indices:
                edge = loop.edges(location)[index]
                edges.append(edge)
                location = edge.target
            out.violation, out.violation_start = edges, start
            out.locations = len(passed)
            out.stored_count = sum(alive)
            return out

        for location in self.initial_locations():
            zone = self.initial_zone(location)
            if zone == _EMPTY:
                continue
            if zone == _VIOLATION:
                if is_goal is None:
                    out.violation, out.violation_start = [], location
                    return out
                continue
            if is_goal is not None and is_goal(location):
                out.violation, out.violation_start = [], location
                return out
            add(location, zone, -1, -1)

        next_report = every
        while waiting:
            chunk = []
            while waiting and len(chunk) < _CHUNK:
                node = waiting.popleft()
                if alive[node]:
                    chunk.append(node)
            if not chunk:
                break
            out.explored += len(chunk)
            checkpoint(out.explored, "symbolic states (zones) explored")
            if progress is not None and out.explored >= next_report:
                next_report = out.explored + every
                progress(out.explored, len(waiting))
            pending = []
            keys = []
            inclusions = self._inclusions
            for node in chunk:
                high = zone_of[node] << 32
                for index, target, signature in self.moves(where[node]):
                    key = high | signature
                    pending.append((node, index, target, key))
                    keys.append(key)
            results = self.successors(keys)
            out.successors += len(pending)
            candidates: dict[Location, list[tuple[int, int, int]]] = {}
            for node, index, target, key in pending:
                zone = results[key]
                if zone == _EMPTY:
                    continue
                if zone == _VIOLATION:
                    if is_goal is None:
                        return finish(node, index)
                    continue
                if is_goal is not None and is_goal(target):
                    return finish(node, index)
                stored = passed.get(target)
                if stored is not None and len(stored) == 1:
                    have = zone_of[stored[0]]
                    if have == zone or inclusions.get(have << 32 | zone):
                        continue  # the zone the location has, or one known to be inside it (the common cases)
                found = candidates.get(target)
                if found is None:
                    candidates[target] = [(zone, node, index)]
                else:
                    found.append((zone, node, index))
            self._store(candidates, passed, where, zone_of, alive, add, retire)

        out.locations = len(passed)
        out.stored_count = sum(alive)
        zones_seen = set()
        for location, nodes in passed.items():
            live = [zone_of[k] for k in nodes if alive[k]]
            if live:
                zones_seen.update(live)
                out.stored[location] = live
        out.distinct_zones = len(zones_seen)
        return out

    def _store(self, candidates, passed, where, zone_of, alive, add, retire: bool) -> None:
        """Store the chunk's successor zones: a zone included in a stored one
        (or in another new one) is dropped; with ``retire``, stored zones
        included in a new one are retired. Inclusions not known yet are
        tested in one batch and remembered.

        A location's zones are taken in decreasing :attr:`zone_weight`: a
        zone is never included in one of lower weight, so a new zone is
        only tested against the heavier ones kept before it, and only the
        lighter stored ones can be retired by it."""
        plans = []
        pairs: list[int] = []
        known = self._inclusions
        weight = self.zone_weight
        for target, found in candidates.items():
            existing = passed.get(target, ())   # its live nodes
            if not existing and len(found) == 1:
                zone, node, index = found[0]
                add(target, zone, node, index)
                continue
            have = {zone_of[k]: k for k in existing}
            fresh = {}
            for entry in found:
                if entry[0] not in have and entry[0] not in fresh:
                    fresh[entry[0]] = entry
            if not fresh:
                continue
            if not existing and len(fresh) == 1:
                zone, node, index = next(iter(fresh.values()))
                add(target, zone, node, index)
                continue
            order = sorted([*have, *fresh], key=weight.__getitem__, reverse=True)
            for position, zone in enumerate(order):
                if zone in fresh:
                    for heavier in order[:position]:
                        if (heavier << 32 | zone) not in known:
                            pairs.append(heavier << 32 | zone)
                elif retire:
                    for heavier in order[:position]:
                        if heavier in fresh and (heavier << 32 | zone) not in known:
                            pairs.append(heavier << 32 | zone)
            plans.append((target, order, have, fresh))
        if not plans:
            return
        if pairs:
            pairs = list(dict.fromkeys(pairs))
            big = self._stack([p >> 32 for p in pairs], writable=False)
            small = self._stack([p & 0xFFFFFFFF for p in pairs], writable=False)
            answers = dbm.includes_all(big, small).tolist()
            if len(known) < _MEMO_LIMIT:
                known.update(zip(pairs, answers))
            else:
                known = {**known, **dict(zip(pairs, answers))}
        for target, order, have, fresh in plans:
            kept = []
            retired = False
            for zone in order:
                if zone in have:
                    if retire and any(other in fresh and known.get(other << 32 | zone) for other in kept):
                        alive[have[zone]] = 0
                        retired = True
                    else:
                        kept.append(zone)
                elif not any(known.get(other << 32 | zone) for other in kept):
                    kept.append(zone)
            if retired:
                passed[target] = [have[zone] for zone in kept if zone in have]
            for zone in kept:
                if zone in fresh:
                    _, node, index = fresh[zone]
                    add(target, zone, node, index)

    def run(self, progress=None, every: int = 2000) -> SearchResult:
        """Explore until a violation (see :meth:`explore`)."""
        return self.explore(progress=progress, every=every)


def verify_zone(plan: Plan, *, evidence: bool = False, progress=None, goals: bool = True) -> Verdict:
    """Decide SEMANTICS.md section 3 exactly for ``plan`` (engine ``zone``).

    A violation comes with an exact timed counterexample (a
    :class:`~circa_verify.results.Trace` whose steps carry the delay before
    each step); a verified plan, when ``evidence`` is asked for, with the
    reachable symbolic states as an inductive invariant (JSON-ready).
    ``progress(explored, waiting)`` is called now and then on long searches.
    ``goals``: a verified plan of a domain with GOALS gets its
    :class:`~circa_verify.results.GoalReport` (:mod:`.goals`). A verified
    plan carries ``slack`` (:func:`.slack.zone_slack`).
    """
    started = time.perf_counter()
    loop = build_closed_loop(plan)
    search = ZoneSearch(loop)
    result = search.run(progress=progress)
    stats = {
        "locations": result.locations,
        "zones explored": result.explored,
        "zones stored": result.stored_count,
        "successors": result.successors,
        "memo hits": search.memo_hits,
        "clocks": loop.clock_count,
        "ticks per second": loop.scale,
    }
    if result.violation is not None:
        trace = build_trace(loop, result.violation_start, result.violation)
        check = replay_run(plan, trace)
        if not (check.ok and check.reaches_failure):
            raise RuntimeError(f"internal error: the zone counterexample does not replay: {check.message}")
        stats["seconds"] = round(time.perf_counter() - started, 6)
        return Verdict(engine="zone", verified=False, trace=trace, stats=stats)
    # how much the locations share their zones
    stats["distinct zones"] = result.distinct_zones
    verdict = Verdict(engine="zone", verified=True, stats=stats)
    verdict.slack = zone_slack(search, result.stored)
    if evidence:
        verdict.evidence = zone_evidence(loop, {location: [search.zone(k) for k in zones]
                                                for location, zones in result.stored.items()})
    stats["seconds"] = round(time.perf_counter() - started, 6)
    if goals:
        verdict.goals = zone_goals(search, result.stored)
    return verdict
