"""The plan graph as Graphviz DOT, with a counterexample highlighted.

Seed, Figure 5 draws plan graphs this way: a box per node (its states, the
rule that applies, the pending ghost and ``D_max``), an arrow per arc
labelled by its transition, and ``FAILURE``. A renderer only: it draws a
:class:`~circa_verify.semantics.plangraph.PlanGraph` and a
:class:`~circa_verify.results.Trace` it is given, and computes nothing.
"""

from __future__ import annotations

from ..semantics.plangraph import PlanGraph, PlanNode
from ..results import Trace
from ..language.times import format_time

__all__ = ["render_dot", "trace_path"]

_HIGHLIGHT = "#d62728"


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _node_label(graph: PlanGraph, node: PlanNode) -> str:
    lines = []
    for cube in node.cubes[:4]:
        if not cube:
            lines.append("(any state)")
        else:
            lines.append(", ".join(f"{f}={'|'.join(vs)}" for f, vs in cube))
    if len(node.cubes) > 4:
        lines.append(f"... ({len(node.cubes) - 4} more cubes)")
    if node.rule is None:
        lines.append("no rule")
    else:
        action = graph.rule_actions[node.rule] if node.rule < len(graph.rule_actions) else "?"
        lines.append(f"rule {node.rule}: {action}")
    if node.ghost is not None:
        action = graph.rule_actions[node.ghost] if node.ghost < len(graph.rule_actions) else "?"
        lines.append(f"ghost: {action}")
    lines.append(f"D_max = {format_time(node.dmax)}")
    return "\n".join(lines)


def trace_path(graph: PlanGraph, trace: Trace) -> tuple[list[int | None], set[tuple[int, int | None, str]]]:
    """The nodes and arcs of ``graph`` the trace walks through (as far as it
    matches: a zone trace may leave the latency graph)."""
    node = graph.find(trace.initial, None)
    if node is None:
        return [], set()
    path: list[int | None] = [node.id]
    arcs: set[tuple[int, int | None, str]] = set()
    current = node.id
    for step in trace.steps:
        if step.state is None:
            arcs.add((current, None, step.transition))
            path.append(None)
            break
        # a pending ghost is named by its action: any rule of that action
        ghosts = [None] if step.ghost is None else [i for i, a in enumerate(graph.rule_actions) if a == step.ghost]
        found = [graph.find(step.state, g) for g in ghosts]
        found = [f for f in found if f is not None and any(
            a.source == current and a.target == f.id and a.transition == step.transition for a in graph.arcs)]
        if not found:
            break
        following = found[0]
        arcs.add((current, following.id, step.transition))
        path.append(following.id)
        current = following.id
    return path, arcs


def render_dot(graph: PlanGraph, trace: Trace | None = None) -> str:
    """The plan graph as DOT text; the trace's nodes and arcs in red."""
    path, trace_arcs = trace_path(graph, trace) if trace is not None else ([], set())
    on_path = {n for n in path if n is not None}
    lines = ["digraph plan_graph {", "  rankdir=LR;", '  node [shape=box, fontname="Helvetica", fontsize=10];',
             '  edge [fontname="Helvetica", fontsize=9];']
    for node in graph.nodes:
        attrs = [f"label={_quote(_node_label(graph, node))}"]
        if node.initial:
            attrs.append("peripheries=2")
        if node.ambiguous is not None:
            attrs.append('style=filled, fillcolor="#ffd8d8"')
        if node.id in on_path:
            attrs.append(f'color="{_HIGHLIGHT}", penwidth=2.5')
        lines.append(f"  n{node.id} [{', '.join(attrs)}];")
    if any(a.target is None for a in graph.arcs) or None in path:
        lines.append('  FAILURE [shape=octagon, style=filled, fillcolor="#f4b6b6", label="FAILURE"];')
    for arc in graph.arcs:
        target = "FAILURE" if arc.target is None else f"n{arc.target}"
        label = arc.transition if arc.kind != "ghost" else f"{arc.transition} (ghost)"
        if arc.why == "inappropriate":
            label += " (inappropriate)"
        attrs = [f"label={_quote(label)}"]
        if arc.kind in ("action", "ghost"):
            attrs.append("style=bold")
        elif arc.kind == "event":
            attrs.append("style=dashed")
        if arc.why == "ghost-created":
            attrs.append("arrowhead=empty")
        if (arc.source, arc.target, arc.transition) in trace_arcs:
            attrs.append(f'color="{_HIGHLIGHT}", fontcolor="{_HIGHLIGHT}", penwidth=2.5')
        lines.append(f"  n{arc.source} -> {target} [{', '.join(attrs)}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
