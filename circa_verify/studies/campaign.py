"""A simulation campaign on Dask (issue 16, item 5): the runs of
``circa-verify simulate`` split into batches of consecutive run numbers,
simulated on the workers of :mod:`.runner`'s client, and their statistics
merged.

Run ``k`` of seed ``S`` draws from its own ``random.Random`` seeded from
``(S, k)`` (:func:`circa_verify.simulator.engine.simulate`, ``first_run``),
so a batch ``[first, first + count)`` is exactly those runs of the
single-process simulation, and the merge (sums of counts and simulated
time, the worst response per rule, failing runs and their traces in run
order, at most ``keep_traces`` traces) gives the same report however many
workers ran it and however the runs were split. A batch that raises is
retried once; a campaign does not go on without one of its batches.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction
from typing import Any, Callable, Mapping, Sequence

from ..language.limits import read_user_file
from ..language.model import Plan
from ..simulator.engine import simulate
from ..simulator.report import RuleResponse, SimulationReport
from .runner import _loaded, open_client, run_jobs

__all__ = ["batches", "simulate_batch", "merge_reports", "run_campaign", "KEEP_TRACES"]

#: The failing runs whose traces a report keeps (as the single-process simulation does).
KEEP_TRACES = 10
#: The most runs in one batch: small enough to balance two workers, large enough to cost little to send.
MAX_BATCH = 25_000


def batches(runs: int, workers: int) -> list[tuple[int, int]]:
    """``(first_run, count)`` of each batch: about four per worker, at most
    :data:`MAX_BATCH` runs each.

    >>> batches(10, 1)
    [(0, 3), (3, 3), (6, 3), (9, 1)]
    """
    size = max(1, min(MAX_BATCH, -(-runs // (4 * max(1, workers)))))
    return [(first, min(size, runs - first)) for first in range(0, runs, size)]


def simulate_batch(job: Mapping[str, Any], _unused: object = None) -> SimulationReport:
    """The runs ``[first_run, first_run + runs)`` of the job's plan (built
    from its text), without the plan in the report (the caller has it)."""
    plan = _loaded(*job["domain"], *job["plan"])
    options = dict(job["options"])
    report = simulate(plan, runs=job["runs"], seed=job["seed"], first_run=job["first_run"],
                      keep_traces=KEEP_TRACES, **options)
    return replace(report, plan=None)


def merge_reports(parts: Sequence[SimulationReport], plan: Plan | None = None) -> SimulationReport:
    """One report of ``parts`` (batches of one campaign, in run order)."""
    first = parts[0]
    transitions: dict[str, int] = {}
    reasons: dict[str, int] = {}
    for part in parts:
        for kind, count in part.transitions:
            transitions[kind] = transitions.get(kind, 0) + count
        for kind, count in part.reasons:
            reasons[kind] = reasons.get(kind, 0) + count
    responses = []
    for i, response in enumerate(first.responses):
        seen = [part.responses[i] for part in parts]
        worsts = [r.worst for r in seen if r.worst is not None]
        responses.append(RuleResponse(response.rule, response.action, response.bound,
                                      max(worsts) if worsts else None, sum(r.count for r in seen)))
    return replace(first, runs=sum(p.runs for p in parts), simulated_time=sum((p.simulated_time for p in parts),
                                                                             Fraction(0)),
                   transitions=tuple(transitions.items()), tests=sum(p.tests for p in parts),
                   responses=tuple(responses), failures=sum(p.failures for p in parts),
                   failing_runs=tuple(k for p in parts for k in p.failing_runs),
                   traces=tuple(t for p in parts for t in p.traces)[:KEEP_TRACES],
                   reasons=tuple(sorted(reasons.items())), plan=plan)


def run_campaign(plan: Plan, *, runs: int, seed: int, options: Mapping[str, Any], workers: int | None = None,
                 scheduler: str | None = None, progress: Callable[[int], None] | None = None) -> SimulationReport:
    """``runs`` runs of ``plan`` from ``seed`` on a local pool of ``workers``
    processes or the cluster at ``scheduler``; ``options`` are
    :func:`~circa_verify.simulator.engine.simulate`'s distributions and
    horizon. ``progress(done)`` after each batch."""
    texts = (read_user_file(plan.domain.path, "domain"), read_user_file(plan.path, "plan"))
    simulate(plan, runs=1, seed=seed, **options)   # bad options are bad input here, before any worker starts
    done: dict[int, SimulationReport] = {}
    with open_client(workers, scheduler) as client:
        count = len(client.scheduler_info().get("workers", {})) or 1
        plan_batches = batches(runs, count)
        jobs = [(index, {"domain": [plan.domain.path, texts[0]], "plan": [plan.path, texts[1]], "seed": seed,
                         "first_run": first, "runs": size, "options": dict(options)})
                for index, (first, size) in enumerate(plan_batches)]
        failed: list[str] = []

        def answered(index: int, result: Any) -> None:
            if isinstance(result, SimulationReport):
                done[index] = result
                if progress is not None:
                    progress(sum(r.runs for r in done.values()))
            else:
                failed.append(result["message"])

        interrupted = run_jobs(client, jobs, None, answered, function=simulate_batch)
    if interrupted:
        raise KeyboardInterrupt
    if failed:
        raise RuntimeError(f"a batch of the campaign failed twice: {failed[0]}")
    return merge_reports([done[i] for i in sorted(done)], plan)
