"""A design-space sweep (issue 16, item 1): every point of a grid of
timing parameters (:mod:`.grid`) is the plan with those values
substituted, verified in full (:mod:`.runner`), its answer kept in a
:class:`SweepReport` in grid order and, with a store, in :mod:`.store`.

A point's verdict is ``verified``, ``violation`` (the engine's verdict on the
substituted plan, exactly as ``circa-verify`` gives it), ``bad input`` (a
value outside its legal range, SEMANTICS.md sections 1 and 2) or
``internal error`` (a point that failed twice); its margin is the verified
plan's tightest preemption slack (SEMANTICS.md section 4 / 3).
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable, Sequence

from ..language.limits import read_user_file
from ..language.model import Plan
from .grid import Axis, grid_points, point_count
from .runner import open_client, point_job, run_jobs
from .store import PointStore, params_key, plan_hash

__all__ = ["SweepPoint", "SweepReport", "run_sweep", "stored_reports", "VERDICTS"]

#: A point's possible verdicts.
VERDICTS = ("verified", "violation", "bad input", "internal error")


@dataclass(frozen=True)
class SweepPoint:
    """One point: ``params`` maps each selector to its exact value in
    seconds (``p/q`` text, as JSON writes it), ``values`` the same as
    Fractions; ``verdict`` (of :data:`VERDICTS`); ``margin`` exact seconds
    or None; ``seconds`` the verification's wall time (None when unknown);
    ``message`` (the violation's reason, the bad input, the error);
    ``stored``: taken from the store, not run now."""

    params: dict[str, str]
    values: tuple[Fraction, ...]
    verdict: str
    margin: Fraction | None
    seconds: float | None
    message: str | None = None
    stored: bool = False


@dataclass
class SweepReport:
    """A study: ``plan`` (its path), ``engine``, the varied ``selectors``,
    the ``points`` answered in grid order, ``total`` points in the grid,
    ``interrupted`` (Ctrl-C: only the points done are here), ``stats``."""

    plan: str
    engine: str
    selectors: tuple[str, ...]
    points: list[SweepPoint]
    total: int
    interrupted: bool = False
    stats: dict[str, Any] = field(default_factory=dict)

    def count(self, verdict: str) -> int:
        return sum(1 for p in self.points if p.verdict == verdict)

    @property
    def complete(self) -> bool:
        """Every point answered (none interrupted, none an internal error)."""
        return not self.interrupted and len(self.points) == self.total and not self.count("internal error")


def _point(axes_selectors: Sequence[str], values: Sequence[Fraction], result: dict[str, Any], stored: bool) -> SweepPoint:
    margin = result.get("margin")
    return SweepPoint({s: str(v) for s, v in zip(axes_selectors, values)}, tuple(values), result["verdict"],
                      None if margin is None else Fraction(margin), result.get("seconds"), result.get("message"), stored)


def run_sweep(plan: Plan, axes: Sequence[Axis], engine: str, backend: str, verify: Callable[..., Any], *,
              workers: int | None = None, scheduler: str | None = None, store: str | None = None,
              progress: Callable[[SweepReport], None] | None = None) -> SweepReport:
    """Run the study of ``axes`` on ``plan`` (its domain and plan files are
    read again as text, which the workers are sent): each point not already
    in ``store`` goes to a worker; ``progress(report)`` is called after each
    point answers."""
    started = time.perf_counter()
    texts = (read_user_file(plan.domain.path, "domain"), read_user_file(plan.path, "plan"))
    selectors = tuple(axis.selector for axis in axes)
    grid = list(grid_points(axes))
    report = SweepReport(plan.path, engine, selectors, [], point_count(axes))
    digest = plan_hash(*texts)
    done: dict[int, SweepPoint] = {}
    keys = [params_key([(s, str(v)) for s, v in zip(selectors, values)]) for values in grid]
    with (PointStore(store) if store is not None else contextlib.nullcontext()) as kept:
        known = kept.answered(digest, engine) if kept is not None else {}
        for index, key in enumerate(keys):
            if key in known:
                done[index] = _point(selectors, grid[index], known[key], True)
        todo = [(index, point_job((plan.domain.path, texts[0]), (plan.path, texts[1]), engine, backend,
                                  [(axis.parameter.kind, axis.parameter.name, value)
                                   for axis, value in zip(axes, grid[index])]))
                for index in range(len(grid)) if index not in done]

        def answered(index: int, result: dict[str, Any]) -> None:
            done[index] = _point(selectors, grid[index], result, False)
            if kept is not None:
                kept.put(digest, engine, keys[index], plan.path, result)
            if progress is not None:
                report.points = [done[i] for i in sorted(done)]
                progress(report)

        interrupted = False
        if todo:
            try:
                with open_client(workers, scheduler) as client:
                    report.stats["workers"] = len(client.scheduler_info().get("workers", {}))
                    interrupted = run_jobs(client, todo, verify, answered)
            except KeyboardInterrupt:
                interrupted = True
    report.points = [done[i] for i in sorted(done)]
    report.interrupted = interrupted
    report.stats.update({"points": report.total, "run": len(todo), "stored": report.total - len(todo),
                         "seconds": round(time.perf_counter() - started, 6), "plan hash": digest})
    return report


def stored_reports(path: str) -> list[SweepReport]:
    """What a store holds, one report per plan (by hash) and engine, its
    points ordered by their values."""
    reports = []
    with PointStore(path) as kept:
        for plan, digest, engine, rows in kept.studies():
            selectors = tuple(s for s, _ in rows[0][0])
            points = sorted((_point(tuple(s for s, _ in params), [Fraction(v) for _, v in params], result, True)
                             for params, result in rows), key=lambda p: (tuple(p.params), p.values))
            reports.append(SweepReport(plan, engine, selectors, points, len(points), stats={"plan hash": digest}))
    return reports
