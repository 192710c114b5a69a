"""Certificates of verified plans (INTERFACE.md section 4; SEMANTICS.md s. 5).

A certificate is one JSON file: a common envelope (format version, tool
version, engine, the sha256 of the domain and plan files with their paths
relative to the certificate, the response bounds used) and the engine's
evidence. For the latency engine the evidence is the plan graph the verdict
rests on: nodes as feature cubes with their rule and pending ghost, ``D_max``
with its source, the arcs, every ``L_min`` and every preemption inequality,
as exact strings (``"29999/1000"``). For the zone engine it is the zone
engine's own JSON-ready invariant, copied as is. A run of engine ``exact``
(INTERFACE.md section 3) writes the certificate of the engine whose proof
answered (``Verdict.proof_engine``: latency or zone), which names it.

The same inputs give the same bytes: keys sorted, no timestamps, no timing
figures, lists in a fixed order. :mod:`circa_verify.certify.checker` re-checks a
certificate without search.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

from .._version import __version__
from ..semantics.bounds import rule_timings
from ..language.model import Plan
from ..semantics.plangraph import PlanGraph
from ..results import Verdict, json_ready
from ..language.files import write_text_atomically
from ..language.limits import read_limited
from ..language.times import exact_text, time_text

__all__ = ["FORMAT", "write_certificate", "certificate_data", "certificate_text", "sha256_of", "latency_evidence"]

#: the certificate format this module writes and the checker reads
FORMAT = "circa-verify certificate 2"


def sha256_of(path: str | os.PathLike[str], what: str = "plan") -> str:
    """The hex sha256 of a file's bytes (a ``what`` file, within its size
    limit: :func:`~circa_verify.language.limits.read_limited`)."""
    return hashlib.sha256(read_limited(os.fspath(path), what)).hexdigest()


def _relative(path: str, base: Path) -> str:
    return Path(os.path.relpath(os.path.abspath(path), os.path.abspath(base))).as_posix()


def latency_evidence(graph: PlanGraph) -> dict[str, Any]:
    """The plan graph as JSON-ready evidence (SEMANTICS.md section 5)."""
    nodes = []
    for node in graph.nodes:
        nodes.append({
            "id": node.id,
            "cubes": [{feature: list(values) for feature, values in cube} for cube in node.cubes],
            "rule": node.rule,
            "ghost": node.ghost,
            "dmax": exact_text(node.dmax),
            "dmax_source": node.dmax_source,
            "initial": node.initial,
        })
    arcs = [
        {"source": a.source, "target": a.target, "transition": a.transition, "kind": a.kind, "why": a.why}
        for a in graph.arcs
    ]
    bounds = []
    for b in graph.bounds:
        relation = "<" if b.preempted else ">="
        bounds.append({
            "transition": b.transition,
            "node": b.node,
            "lmin": exact_text(b.lmin),
            "dmax": exact_text(b.dmax),
            "preempted": b.preempted,
            "inequality": f"D_max = {exact_text(b.dmax) or 'inf'} {relation} L_min = {exact_text(b.lmin)}",
        })
    return {
        "kind": "latency plan graph",
        "features": [[name, list(values)] for name, values in graph.features],
        "nodes": nodes,
        "arcs": arcs,
        "bounds": bounds,
    }


def controller_data(plan: Plan) -> dict[str, Any]:
    """The controller and loop of ``plan`` shaped like a plan file's
    ``controller`` and ``schedule`` (for a certificate of a synthesized
    controller, whose plan file has none: the checker rebuilds it from this)."""
    rules = []
    for rule in plan.rules or ():
        cubes = []
        for cube in rule.test:
            allowed: dict[str, set[str]] = {}
            for literal in cube:
                allowed[literal.feature] = allowed.get(literal.feature, set(literal.allowed)) & set(literal.allowed)
            cubes.append({feature: sorted(values) for feature, values in sorted(allowed.items())})
        rules.append({"when": cubes, "do": rule.action})
    loop = list(plan.schedule.loop) if plan.schedule.loop else list(range(len(rules)))
    return {"controller": rules, "schedule": {"test-time": time_text(plan.schedule.test_time), "loop": loop}}


def certificate_data(plan: Plan, verdict: Verdict, path: str | os.PathLike[str], *,
                     synthesized: bool = False) -> dict[str, Any]:
    """The certificate of a verified ``verdict`` as JSON-ready data
    (``synthesized``: the plan file has no controller; the certificate then
    carries the one that was synthesized and verified)."""
    if not verdict.verified:
        raise ValueError("only a verified plan has a certificate")
    if plan.rules is None:
        raise ValueError("the plan has no controller")
    if verdict.evidence is None:
        raise ValueError("the verdict carries no evidence: run the engine with evidence=True")
    timings = rule_timings(plan.domain, plan.rules, plan.schedule, dict(plan.response))
    if verdict.proof_engine == "latency":
        if not isinstance(verdict.evidence, PlanGraph):
            raise ValueError("latency evidence must be a PlanGraph")
        evidence = latency_evidence(verdict.evidence)
    else:
        evidence = json_ready(verdict.evidence)
    data = {
        "format": FORMAT,
        "tool": "circa-verify",
        "tool_version": __version__,
        "engine": verdict.proof_engine,   # engine exact: the engine whose proof this is
        "files": certificate_files(plan, path),
        "response_bounds": [
            {"rule": t.rule, "action": plan.rules[t.rule].action, "R": exact_text(t.response), "stated": t.stated}
            for t in timings
        ],
        "evidence": evidence,
    }
    if synthesized:
        data["synthesized"] = controller_data(plan)
    return data


def certificate_text(data: dict[str, Any]) -> str:
    """The canonical bytes of a certificate (sorted keys, fixed layout)."""
    return json.dumps(data, indent=1, sort_keys=True, ensure_ascii=True) + "\n"


def certificate_files(plan: Plan, path: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``files`` entry of a certificate written to ``path``: the domain
    and plan files, relative to the certificate's folder, with their sha256."""
    base = Path(path).parent
    return {
        "domain": {"path": _relative(plan.domain.path, base), "sha256": sha256_of(plan.domain.path, "domain")},
        "plan": {"path": _relative(plan.path, base), "sha256": sha256_of(plan.path)},
    }


def write_certificate(plan: Plan, verdict: Verdict, path: str | os.PathLike[str], *,
                      synthesized: bool = False) -> None:
    """Write the certificate of a verified plan to ``path`` (byte-identical
    across runs on the same inputs)."""
    write_certificate_data(certificate_data(plan, verdict, path, synthesized=synthesized), path)


def write_certificate_data(data: dict[str, Any], path: str | os.PathLike[str]) -> None:
    """Write certificate ``data`` (:func:`certificate_data` made for this
    ``path``) atomically."""
    text = certificate_text(data)
    target = Path(path)
    if target.parent and not target.parent.exists():
        target.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomically(target, text)
