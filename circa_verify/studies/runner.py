"""Where a study's points run (issue 16, item 2): a pool of worker
processes on this machine, or a running Dask cluster, through
``dask.distributed`` in both cases (no scheduler of our own).

A point travels as text (:func:`point_job`: the domain and plan files'
text, the parameter values as exact rationals written ``p/q``), so a worker
needs only the package; :func:`evaluate_point` rebuilds the plan there with
:func:`circa_verify.margins.parameters.with_value` and runs the caller's
``verify`` (:func:`circa_verify.api.verify`) on it, in full. A point that
raises is retried once (``retries=1``), and a point whose worker dies is
rescheduled once (the local scheduler's ``allowed-failures``); after that it
is an internal error with its parameters, and the study goes on.
"""

from __future__ import annotations

import contextlib
import logging
import os
import time
from fractions import Fraction
from functools import lru_cache
from typing import Any, Callable, Iterator, Mapping, Sequence

from ..language.errors import InputError
from ..language.grammar import parse_domain
from ..language.model import Plan
from ..language.plan import plan_from_text
from ..margins.parameters import parameter_range, plan_parameters, with_value

__all__ = ["point_job", "evaluate_point", "run_jobs", "open_client", "internal_error"]

#: How long to wait for a cluster's scheduler to answer, in seconds.
CONNECT_TIMEOUT = 20


def point_job(domain: tuple[str, str], plan: tuple[str, str], engine: str, backend: str,
              params: Sequence[tuple[str, str | None, Fraction]]) -> dict[str, Any]:
    """One point as plain data: ``domain`` and ``plan`` are ``(path, text)``,
    ``params`` the ``(kind, name, value)`` it sets."""
    return {"domain": list(domain), "plan": list(plan), "engine": engine, "backend": backend,
            "params": [[kind, name, str(Fraction(value))] for kind, name, value in params]}


@lru_cache(maxsize=8)
def _loaded(domain_path: str, domain_text: str, plan_path: str, plan_text: str) -> Plan:
    """The plan a worker builds from the texts (once per worker and study)."""
    return plan_from_text(plan_text, plan_path, domain=parse_domain(domain_text, domain_path))


def _point_plan(job: Mapping[str, Any]) -> Plan:
    """The job's plan with its parameters set; bad input when a value lies
    outside its legal range with the point's other values held."""
    plan = _loaded(*job["domain"], *job["plan"])
    available = {(p.kind, p.name): p for p in plan_parameters(plan)}
    chosen = [(available[(kind, name)], Fraction(value)) for kind, name, value in job["params"]]
    for parameter, value in chosen:
        plan = with_value(plan, parameter, value)
    for parameter, value in chosen:
        legal = parameter_range(plan, parameter)
        if not legal.contains(value):
            low = ("above " if legal.low_open else "from ") + str(legal.low)
            high = "" if legal.high is None else (" below " if legal.high_open else " up to ") + str(legal.high)
            raise InputError(f"{parameter.selector} = {value} s is outside its legal values ({low}{high} s) "
                             f"at this point")
    return plan


def evaluate_point(job: Mapping[str, Any], verify: Callable[..., Any]) -> dict[str, Any]:
    """Verify one point in full: ``{"verdict", "margin", "seconds",
    "message"}``; ``margin`` is the verified plan's
    :attr:`~circa_verify.results.Verdict.slack` (exact ``p/q`` seconds;
    None for a violation or when nothing must be preempted). Bad input at
    the point is the verdict ``bad input``; anything else raised is raised
    (the runner retries it)."""
    started = time.perf_counter()
    try:
        verdict = verify(_point_plan(job), job["engine"], job["backend"], evidence=False)
    except InputError as error:
        return {"verdict": "bad input", "margin": None, "seconds": time.perf_counter() - started,
                "message": error.message}
    seconds = time.perf_counter() - started
    if verdict.verified:
        slack = verdict.slack
        return {"verdict": "verified", "margin": None if slack is None else str(slack.value), "seconds": seconds,
                "message": None if slack is None else f"tightest preemption: {slack.transition}"}
    trace = verdict.trace
    why = None if trace is None or trace.reason is None else trace.reason.kind
    return {"verdict": "violation", "margin": None, "seconds": seconds, "message": why}


def internal_error(error: BaseException) -> dict[str, Any]:
    """The result of a point that failed twice."""
    return {"verdict": "internal error", "margin": None, "seconds": None,
            "message": f"{type(error).__name__}: {error}"}


@contextlib.contextmanager
def open_client(workers: int | None = None, scheduler: str | None = None) -> Iterator[Any]:
    """A ``distributed.Client``: to the cluster at ``scheduler``
    (``tcp://HOST:PORT``), else to a local cluster of ``workers`` worker
    processes (default: one per core), one thread each, closed on exit."""
    import dask  # deferred: startup time (dask loads in about a second)
    from distributed import Client, LocalCluster  # deferred: startup time

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as error:
            raise InputError(f"--scheduler {scheduler}: no Dask scheduler answers there ({error})",
                             hint="start one with `dask scheduler` and workers with `dask worker ADDRESS`") from None
        with client:
            yield client
        return
    count = workers if workers is not None else (os.cpu_count() or 1)
    if count < 1:
        raise InputError(f"--workers must be at least 1, not {count}")
    with dask.config.set({"distributed.scheduler.allowed-failures": 1,
                          "distributed.worker.preload": ["circa_verify.studies.quiet_worker"]}):
        with LocalCluster(n_workers=count, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address="127.0.0.1:0",
                          silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            yield client


def run_jobs(client: Any, jobs: Sequence[tuple[int, Mapping[str, Any]]], verify: Callable[..., Any],
             on_done: Callable[[int, dict[str, Any]], None], *, function: Callable[..., Any] = evaluate_point) -> bool:
    """Run ``function(job, verify)`` for every ``(index, job)`` on the
    client's workers and call ``on_done(index, result)`` as each answers
    (in the order they finish). Returns True when interrupted (Ctrl-C): the
    points not done are cancelled, those done have been handed over."""
    from distributed import as_completed  # deferred: startup time

    stamp = f"{os.getpid()}-{time.monotonic_ns()}"
    futures = {client.submit(function, job, verify, key=f"circa-point-{stamp}-{index}", retries=1, pure=False): index
               for index, job in jobs}
    try:
        for future in as_completed(futures):
            index = futures.pop(future)
            if future.status == "finished":
                on_done(index, future.result())
            else:
                on_done(index, internal_error(future.exception()))
    except KeyboardInterrupt:
        client.cancel(list(futures))
        return True
    return False
