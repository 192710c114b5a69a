"""The plan graph as inline SVG for the HTML report, laid out here.

Seed, Figure 5 draws plan graphs as boxes (a node's states, its rule, the
pending ghost and ``D_max``) joined by arrows labelled with transitions; so
does :mod:`circa_verify.reports.dot`, for Graphviz. The HTML page must not
need Graphviz at run time and must be the same bytes for the same run, so
this module lays the graph out itself: rows are the breadth-first layers
from the initial nodes (SEMANTICS.md section 4: the graph grows from the
initial nodes ``(s, none)``), a layer of many nodes wrapped over several
rows, ``FAILURE`` in a row of its own at the bottom; arcs down go straight,
arcs up or along a row bend round the left. A renderer only: it draws the
:class:`~circa_verify.semantics.plangraph.PlanGraph` and the trace's path
(:func:`circa_verify.reports.dot.trace_path`) it is given.
"""

from __future__ import annotations

from html import escape

from ..language.times import format_time
from ..results import Trace
from ..semantics.plangraph import PlanArc, PlanGraph, PlanNode
from .dot import trace_path

__all__ = ["render_graph_svg", "graph_layers"]

HIGHLIGHT = "#b42318"   # the counterexample: dark red, 6.6:1 on white, and drawn thicker and dashed-free
_BOX_W, _LINE_H, _PAD, _COL_GAP, _ROW_GAP, _TOP, _LEFT, _PER_ROW = 230, 14, 6, 60, 70, 40, 170, 4


def graph_layers(graph: PlanGraph) -> list[list[int]]:
    """The node ids by breadth-first layer from the initial nodes (nodes no
    arc reaches from them, if any, in a last layer), each layer in id order.

    >>> from circa_verify.semantics.plangraph import PlanGraph, PlanNode, PlanArc
    >>> n = lambda i, init: PlanNode(i, (), None, None, None, "", initial=init)
    >>> g = PlanGraph((), (), (n(0, False), n(1, True), n(2, False)), (PlanArc(1, 0, "a", "event"),), ())
    >>> graph_layers(g)
    [[1], [0], [2]]
    """
    seen: set[int] = set()
    layer = sorted(node.id for node in graph.nodes if node.initial)
    layers: list[list[int]] = []
    while layer:
        layers.append(layer)
        seen.update(layer)
        layer = sorted({arc.target for arc in graph.arcs
                        if arc.source in layer and arc.target is not None and arc.target not in seen})
    rest = sorted(node.id for node in graph.nodes if node.id not in seen)
    if rest:
        layers.append(rest)
    return layers


def _node_lines(graph: PlanGraph, node: PlanNode) -> list[str]:
    lines = []
    for cube in node.cubes[:3]:
        lines.extend(_wrapped([f"{f}={'|'.join(vs)}" for f, vs in cube]) if cube else ["(any state)"])
    if len(node.cubes) > 3:
        lines.append(f"... ({len(node.cubes) - 3} more cubes)")
    if node.rule is None:
        lines.append("no rule")
    else:
        lines.append(f"rule {node.rule}: {graph.rule_actions[node.rule] if node.rule < len(graph.rule_actions) else '?'}")
    if node.ghost is not None:
        lines.append(f"ghost: {graph.rule_actions[node.ghost] if node.ghost < len(graph.rule_actions) else '?'}")
    lines.append(f"D_max = {format_time(node.dmax)}")
    if node.initial:
        lines.append("(initial)")
    if node.ambiguous is not None:
        lines.append(f"AMBIGUOUS: rules {node.ambiguous[0]} and {node.ambiguous[1]}")
    return lines


def _wrapped(items: list[str], width: int = 40) -> list[str]:
    """``items`` joined by commas, over as many lines of about ``width``
    characters as they need (a node's states are read in full)."""
    lines = [""]
    for item in items:
        if lines[-1] and len(lines[-1]) + len(item) + 2 > width:
            lines[-1] += ","
            lines.append("")
        lines[-1] += (", " if lines[-1] else "") + item
    return lines


def _clip(text: str, width: int = 40) -> str:
    return text if len(text) <= width else text[:width - 1] + "\u2026"


def render_graph_svg(graph: PlanGraph, trace: Trace | None, *, ident: str, caption: str) -> str:
    """The plan graph as an ``<svg>`` element for an HTML page (no XML
    namespace attribute: HTML parses inline SVG without it). ``ident`` makes
    the element ids unique on the page; ``caption`` is its accessible name.
    The trace's nodes and arcs are drawn thick and dark red, a node's text
    says "(on the counterexample)" and an arc's label starts with the
    numbers of the steps that take it, so the path reads without colour."""
    path, trace_arcs = trace_path(graph, trace) if trace is not None else ([], set())
    on_path = {n for n in path if n is not None}
    layers = graph_layers(graph)
    has_failure = any(arc.target is None for arc in graph.arcs) or None in path
    lines_of = {node.id: _node_lines(graph, node) for node in graph.nodes}
    height_of = {i: (len(lines) + (1 if i in on_path else 0)) * _LINE_H + 2 * _PAD for i, lines in lines_of.items()}
    place: dict[int | None, tuple[float, float, float]] = {}   # id -> (x, y, height)
    row_of: dict[int | None, int] = {}
    rows = [layer[k:k + _PER_ROW] for layer in layers for k in range(0, len(layer), _PER_ROW)]
    if has_failure:
        rows.append([None])   # type: ignore[list-item]
    y = float(_TOP)
    for row, members in enumerate(rows):
        tallest = max(height_of.get(m, 2 * _LINE_H + 2 * _PAD) for m in members)   # type: ignore[arg-type]
        for column, node_id in enumerate(members):
            place[node_id] = (_LEFT + column * (_BOX_W + _COL_GAP), y, height_of.get(node_id, tallest))   # type: ignore[arg-type]
            row_of[node_id] = row
        y += tallest + _ROW_GAP
    height = int(y)
    width = int(_LEFT + max(len(r) for r in rows) * (_BOX_W + _COL_GAP) + 170)
    out = [f'<svg class="graph" role="img" aria-labelledby="{ident}-title" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="Helvetica, Arial, sans-serif" font-size="11">',
           f'<title id="{ident}-title">{escape(caption)}</title>',
           "<defs>",
           f'<marker id="{ident}-arrow" viewBox="0 0 10 10" refX="10" refY="5" markerUnits="userSpaceOnUse" markerWidth="10" markerHeight="10" '
           'orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="#333333"/></marker>',
           f'<marker id="{ident}-arrow-hot" viewBox="0 0 10 10" refX="10" refY="5" markerUnits="userSpaceOnUse" markerWidth="10" markerHeight="10" '
           f'orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="{HIGHLIGHT}"/></marker>',
           "</defs>",
           f'<rect x="0" y="0" width="{width}" height="{height}" fill="white"/>']
    # arcs first, under the boxes; the arcs of one node start and end at staggered heights
    steps_of: dict[tuple[int, int | None, str], list[int]] = {}
    for k in range(len(path) - 1):
        if path[k] is not None and trace is not None and k < len(trace.steps):
            steps_of.setdefault((path[k], path[k + 1], trace.steps[k].transition), []).append(k + 1)   # type: ignore[arg-type]
    drawn = list(graph.arcs) + [PlanArc(s, t, name, "failure") for s, t, name in sorted(
        trace_arcs - {(a.source, a.target, a.transition) for a in graph.arcs}, key=str)]
    labels: list[str] = []
    outgoing: dict[int, int] = {}
    incoming: dict[int | None, int] = {}
    for arc in drawn:
        out_k = outgoing.get(arc.source, 0)
        outgoing[arc.source] = out_k + 1
        in_k = incoming.get(arc.target, 0)
        incoming[arc.target] = in_k + 1
        sx, sy, sh = place[arc.source]
        tx, ty, th = place[arc.target]
        key = (arc.source, arc.target, arc.transition)
        hot = key in trace_arcs
        colour = HIGHLIGHT if hot else "#333333"
        label = arc.transition + (" (ghost)" if arc.kind == "ghost" else "") + \
            (" (inappropriate)" if arc.why == "inappropriate" else "")
        if hot:
            numbers = steps_of.get(key, [])
            label = (f"[step {', '.join(map(str, numbers))}] " if numbers else "[counterexample] ") + label
        dash = ' stroke-dasharray="5,3"' if arc.kind == "event" else ""
        stroke_w = 3 if hot else (1.8 if arc.kind in ("action", "ghost") else 1.1)
        marker = f"url(#{ident}-arrow-hot)" if hot else f"url(#{ident}-arrow)"
        clip = 60
        if arc.target == arc.source:   # a loop on the right side
            x0, y0 = sx + _BOX_W, sy + 10 + 9 * (out_k % 4)
            d = f"M {x0:.1f} {y0:.1f} C {x0 + 45:.1f} {y0 - 18:.1f}, {x0 + 45:.1f} {y0 + 26:.1f}, {x0:.1f} {y0 + 10:.1f}"
            lx, ly, anchor = x0 + 34, y0 - 6, "start"
            clip = 22
        elif row_of[arc.target] > row_of[arc.source] + 1:   # down past other rows: round the right
            x0, y0 = sx + _BOX_W, sy + min(sh - 4, 10 + 9 * (out_k % 4))
            x1, y1 = tx + _BOX_W, ty + min(th - 4, th / 2 + 9 * (in_k % 3))
            bend = max(sx, tx) + _BOX_W + 34 + 12 * (out_k % 4)
            d = f"M {x0:.1f} {y0:.1f} C {bend:.1f} {y0:.1f}, {bend:.1f} {y1:.1f}, {x1:.1f} {y1:.1f}"
            lx, ly, anchor = 0.25 * (x0 + x1) + 0.5 * bend + 3, (y0 + y1) / 2, "start"
            clip = 26
        elif row_of[arc.target] > row_of[arc.source]:   # down to the next row: bottom side to top side
            x0, y0 = sx + _BOX_W / 2 - 40 + 16 * (out_k % 6), sy + sh
            x1, y1 = tx + _BOX_W / 2 - 40 + 16 * (in_k % 6), ty
            d = f"M {x0:.1f} {y0:.1f} L {x1:.1f} {y1:.1f}"
            along = 0.3 + 0.2 * (out_k % 3)
            lx, ly, anchor = x0 + (x1 - x0) * along + 4, y0 + (y1 - y0) * along + 3, "start"
        else:   # up, or along a row: out of the left side and round
            x0, y0 = sx, sy + min(sh - 4, 10 + 9 * (out_k % 4))
            x1, y1 = tx, ty + min(th - 4, th / 2 + 9 * (in_k % 3))
            bend = min(sx, tx) - 34 - 12 * (in_k % 4)
            d = f"M {x0:.1f} {y0:.1f} C {bend:.1f} {y0:.1f}, {bend:.1f} {y1:.1f}, {x1:.1f} {y1:.1f}"
            lx, ly, anchor = 0.25 * (x0 + x1) + 0.5 * bend - 3, (y0 + y1) / 2, "end"
            clip = 26
        out.append(f'<g class="arc{" hot" if hot else ""}"><title>{escape(label)}</title>'
                   f'<path d="{d}" fill="none" stroke="{colour}" stroke-width="{stroke_w}"{dash} marker-end="{marker}"/></g>')
        # labels go over the boxes, drawn last
        bold = ' font-weight="bold"' if hot else ""
        labels.append(f'<text x="{lx:.1f}" y="{ly:.1f}" font-size="10" text-anchor="{anchor}" fill="{colour}" '
                      f'paint-order="stroke" stroke="white" stroke-width="3"{bold}>'
                      f'<title>{escape(label)}</title>{escape(_clip(label, clip))}</text>')
    for node in graph.nodes:
        x, y, h = place[node.id]
        hot = node.id in on_path
        fill = "#fde2e1" if node.ambiguous is not None else "#ffffff"
        stroke = HIGHLIGHT if hot else "#333333"
        node_lines = lines_of[node.id] + (["(on the counterexample)"] if hot else [])
        h_drawn = h
        out.append(f'<g class="node{" hot" if hot else ""}"><title>node {node.id}: {escape("; ".join(node_lines))}</title>'
                   f'<rect x="{x:.1f}" y="{y:.1f}" width="{_BOX_W}" height="{h_drawn}" rx="4" fill="{fill}" '
                   f'stroke="{stroke}" stroke-width="{3 if hot else 1.2}"/>')
        if node.initial:
            out.append(f'<rect x="{x + 3:.1f}" y="{y + 3:.1f}" width="{_BOX_W - 6}" height="{h_drawn - 6}" rx="3" '
                       f'fill="none" stroke="{stroke}" stroke-width="0.8"/>')
        for row, text in enumerate(node_lines):
            out.append(f'<text x="{x + _PAD + 2:.1f}" y="{y + _PAD + _LINE_H * (row + 1) - 3:.1f}">'
                       f'{escape(_clip(text))}</text>')
        out.append("</g>")
    if has_failure:
        x, y, h = place[None]
        hot = None in path
        out.append(f'<g class="node failure"><title>FAILURE</title>'
                   f'<rect x="{x:.1f}" y="{y:.1f}" width="{_BOX_W}" height="{h}" rx="10" fill="#fde2e1" '
                   f'stroke="{HIGHLIGHT}" stroke-width="{3 if hot else 1.5}"/>'
                   f'<text x="{x + _BOX_W / 2:.1f}" y="{y + h / 2 + 4:.1f}" text-anchor="middle" font-weight="bold" '
                   f'fill="{HIGHLIGHT}">FAILURE</text></g>')
    out.extend(labels)
    out.append("</svg>")
    return "\n".join(out)
