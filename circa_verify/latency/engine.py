"""The latency-bound verifier: the seed's CIRCA model on BDD node sets.

Seed, "Definitions" and "Algorithm"; SEMANTICS.md section 4, exactly. The
verdict is the verdict of the *finest* plan graph (one node per reachable
``(state, pending ghost)``), computed without enumerating states, by the
definitions of :mod:`circa_verify.semantics.definitions`:

1. **Coarse pass** (:mod:`circa_verify.latency.coarse`): one node per rule
   region and pending ghost, split where its counterexamples point, within
   a fixed budget. A coarse graph that verifies proves the finest one
   (SEMANTICS.md sections 4 and 5), and its nodes are the certificate.
2. **The finest partition, symbolically** (:mod:`circa_verify.latency.timed`):
   past the budget, node sets are BDDs over the world features plus
   ``@ghost`` (:mod:`circa_verify.latency.loop`); the least fixpoint
   alternates reachability and preemption until stable. A coarse
   counterexample that is real reappears here; one that is spurious does
   not.
3. **Evidence and counterexample**: the finest graph grouped by its bound
   values (:mod:`circa_verify.latency.evidence`), or a shortest path to the
   violation built backwards from the fixpoint's BFS layers
   (:mod:`circa_verify.latency.witness`).
"""

from __future__ import annotations

import time
from typing import Any

from ..language.model import Plan
from ..results import Verdict
from .coarse import coarse_pass
from .evidence import arc_count, finest_evidence
from .goals import latency_goals
from .loop import GHOST, Loop
from .slack import latency_slack
from .timed import least_fixpoint
from .witness import witness

__all__ = ["verify_latency", "GHOST"]


def verify_latency(plan: Plan, *, backend: str = "auto", evidence: bool = False, coarse: bool = True,
                   goals: bool = True, slack: bool = True) -> Verdict:
    """Verify ``plan`` under the latency-bound semantics (SEMANTICS.md s. 4).

    Returns a :class:`~circa_verify.results.Verdict` with ``engine="latency"``:
    verified, or a counterexample :class:`~circa_verify.results.Trace` whose
    last step is the violation. ``evidence=True`` attaches the
    :class:`~circa_verify.semantics.plangraph.PlanGraph` a certificate is written from
    (coarse nodes when the coarse pass proved it, else the finest graph with
    nodes grouped by their bound values). ``coarse=False`` skips the coarse
    pass (the verdict is the same; for tests and measurements).

    ``stats``: ``nodes`` and ``arcs`` of the final graph (the coarse graph
    when it proved the plan; else the finest graph: reachable
    ``(state, ghost)`` pairs and arcs counted per source and outcome),
    ``reachable_states`` (world states of the finest graph; None when the
    coarse pass decided), ``coarse_nodes``/``coarse_arcs``/``coarse_splits``
    (the last coarse graph), ``refinements`` (coarse splits, plus one for
    the step to the finest partition), ``iterations`` (alternations of
    reachability and preemption), ``thresholds`` (most ``W`` threshold sets
    for one transition), ``layers``, ``bdd_nodes``, ``seconds``, ``backend``.

    A verified plan carries ``slack`` (:func:`~circa_verify.latency.slack.latency_slack`:
    the tightest preemption of the finest graph; ``slack=False`` skips it).
    When the coarse pass proved the plan, the finest fixpoint is computed
    for it (``benchmarks/bench_slack.py`` measures what that costs).
    """
    started = time.perf_counter()
    loop = Loop(plan, backend)
    stats: dict[str, Any] = {"backend": loop.space.backend}
    if coarse:
        ok, graph, coarse_stats = coarse_pass(loop)
        stats.update(coarse_stats)
        if ok:
            if graph is None:
                raise RuntimeError("a verified coarse pass without its graph (internal error)")
            stats.update(nodes=len(graph.nodes), arcs=len(graph.arcs), refinements=stats["coarse_splits"],
                         reachable_states=None, iterations=None, seconds=time.perf_counter() - started)
            verdict = Verdict("latency", True, None, stats, graph if evidence else None)
            verdict.goals = latency_goals(loop) if goals else None
            if slack:
                verdict.slack = latency_slack(loop, least_fixpoint(loop))
            return verdict
    fix = least_fixpoint(loop)
    sp = loop.space
    stats.update(
        refinements=stats.get("coarse_splits", 0) + (1 if coarse else 0),
        nodes=sp.count(fix.reached),
        reachable_states=sp.count(sp.image(fix.reached, {GHOST: "none"})),
        iterations=fix.iterations,
        thresholds=fix.thresholds,
        explicit_bounds=fix.explicit,
        layers=len(fix.layers),
        bdd_nodes=sp.node_count([fix.reached] + list(fix.unpreempted.values())),
    )
    bad = loop.bad(fix.reached, fix.unpreempted)
    if sp.is_empty(bad):
        stats["arcs"] = arc_count(loop, fix)
        graph = finest_evidence(loop, fix) if evidence else None
        verdict = Verdict("latency", True, None, stats, graph, latency_goals(loop, fix) if goals else None)
        if slack:
            verdict.slack = latency_slack(loop, fix)
        stats["seconds"] = time.perf_counter() - started
        return verdict
    trace = witness(loop, fix)
    stats["arcs"] = arc_count(loop, fix)
    stats["seconds"] = time.perf_counter() - started
    return Verdict("latency", False, trace, stats, None)
