"""The plan graph as inline SVG for the HTML report, laid out here.

Seed, Figure 5 draws plan graphs as boxes (a node's states, its rule, the
pending ghost and ``D_max``) joined by arrows labelled with transitions; so
does :mod:`circa_verify.reports.dot`, for Graphviz. The HTML page must not
need Graphviz at run time and must be the same bytes for the same run, so
this module lays the graph out itself: columns are the breadth-first layers
from the initial nodes (SEMANTICS.md section 4: the graph grows from the
initial nodes ``(s, none)``), ``FAILURE`` in a column of its own after the
last, nodes in a column in id order. A renderer only: it draws the
:class:`~circa_verify.semantics.plangraph.PlanGraph` and the trace's path
(:func:`circa_verify.reports.dot.trace_path`) it is given.
"""

from __future__ import annotations

from html import escape

from ..language.times import format_time
from ..results import Trace
from ..semantics.plangraph import PlanGraph, PlanNode
from .dot import trace_path

__all__ = ["render_graph_svg", "graph_layers"]

HIGHLIGHT = "#b42318"   # the counterexample: dark red, 6.6:1 on white, and drawn thicker and dashed-free
_BOX_W, _LINE_H, _PAD, _COL_GAP, _ROW_GAP = 250, 14, 6, 110, 26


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
        lines.append(", ".join(f"{f}={'|'.join(vs)}" for f, vs in cube) if cube else "(any state)")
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


def _clip(text: str, width: int = 40) -> str:
    return text if len(text) <= width else text[:width - 1] + "\u2026"


def render_graph_svg(graph: PlanGraph, trace: Trace | None, *, ident: str, caption: str) -> str:
    """The plan graph as an ``<svg>`` element for an HTML page (no XML
    namespace attribute: HTML parses inline SVG without it). ``ident`` makes
    the element ids unique on the page; ``caption`` is its accessible name.
    The trace's nodes and arcs are drawn thick and dark red, and their
    labels say "(counterexample)", so the path reads without colour."""
    path, trace_arcs = trace_path(graph, trace) if trace is not None else ([], set())
    on_path = {n for n in path if n is not None}
    layers = graph_layers(graph)
    has_failure = any(arc.target is None for arc in graph.arcs)
    lines_of = {node.id: _node_lines(graph, node) for node in graph.nodes}
    height_of = {i: len(lines) * _LINE_H + 2 * _PAD for i, lines in lines_of.items()}
    place: dict[int | None, tuple[float, float, float]] = {}   # id -> (x, y, height)
    column_heights = []
    for column, layer in enumerate(layers):
        y = 40.0
        for node_id in layer:
            place[node_id] = (20.0 + column * (_BOX_W + _COL_GAP), y, height_of[node_id])
            y += height_of[node_id] + _ROW_GAP
        column_heights.append(y)
    total_h = max(column_heights + [120.0]) + 20
    if has_failure:
        place[None] = (20.0 + len(layers) * (_BOX_W + _COL_GAP), 40.0, 3 * _LINE_H + 2 * _PAD)
    columns = len(layers) + (1 if has_failure else 0)
    width = 40 + columns * _BOX_W + max(0, columns - 1) * _COL_GAP
    height = int(total_h)
    out = [f'<svg class="graph" role="img" aria-labelledby="{ident}-title" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="Helvetica, Arial, sans-serif" font-size="11">',
           f'<title id="{ident}-title">{escape(caption)}</title>',
           "<defs>",
           f'<marker id="{ident}-arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" markerHeight="7" '
           'orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="#333333"/></marker>',
           f'<marker id="{ident}-arrow-hot" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" markerHeight="7" '
           f'orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="{HIGHLIGHT}"/></marker>',
           "</defs>",
           f'<rect x="0" y="0" width="{width}" height="{height}" fill="white"/>',
           f'<text x="10" y="20" font-size="12">{escape(_clip(caption, 140))}</text>']
    # arcs first, under the boxes; parallel arcs between two nodes fan out
    fan: dict[tuple[int, int | None], int] = {}
    for arc in graph.arcs:
        key = (arc.source, arc.target)
        offset = fan.get(key, 0)
        fan[key] = offset + 1
        sx, sy, sh = place[arc.source]
        tx, ty, th = place[arc.target]
        hot = (arc.source, arc.target, arc.transition) in trace_arcs
        colour = HIGHLIGHT if hot else "#333333"
        label = arc.transition + (" (ghost)" if arc.kind == "ghost" else "") + \
            (" (inappropriate)" if arc.why == "inappropriate" else "") + (" (counterexample)" if hot else "")
        dash = ' stroke-dasharray="5,3"' if arc.kind == "event" else ""
        stroke_w = 3 if hot else (1.8 if arc.kind in ("action", "ghost") else 1.1)
        marker = f"url(#{ident}-arrow-hot)" if hot else f"url(#{ident}-arrow)"
        if arc.target == arc.source:
            x0, y0 = sx + _BOX_W, sy + 12 + 10 * offset
            d = f"M {x0:.1f} {y0:.1f} C {x0 + 50:.1f} {y0 - 25:.1f}, {x0 + 50:.1f} {y0 + 35:.1f}, {x0:.1f} {y0 + 14:.1f}"
            lx, ly = x0 + 42, y0 - 8
        else:
            forward = tx > sx
            x0 = sx + (_BOX_W if forward else 0) if tx != sx else sx + _BOX_W
            x1 = tx + (0 if forward else _BOX_W) if tx != sx else tx + _BOX_W
            y0 = sy + min(sh - 4, 12 + 12 * offset)
            y1 = ty + min(th - 4, th / 2 + 8 * offset)
            bend = 0 if forward else (60 + 14 * offset)
            if tx == sx:
                bend = 60 + 14 * offset
            cx = (x0 + x1) / 2 + (bend if tx == sx else 0)
            cy = (y0 + y1) / 2 - (bend if tx < sx else 0)
            d = f"M {x0:.1f} {y0:.1f} Q {cx:.1f} {cy:.1f} {x1:.1f} {y1:.1f}"
            lx, ly = (x0 + 2 * cx + x1) / 4, (y0 + 2 * cy + y1) / 4 - 3
        out.append(f'<g class="arc{" hot" if hot else ""}"><title>{escape(label)}</title>'
                   f'<path d="{d}" fill="none" stroke="{colour}" stroke-width="{stroke_w}"{dash} marker-end="{marker}"/>'
                   f'<text x="{lx:.1f}" y="{ly:.1f}" font-size="10" text-anchor="middle" fill="{colour}" '
                   f'paint-order="stroke" stroke="white" stroke-width="3">{escape(_clip(label, 46))}</text></g>')
    for node in graph.nodes:
        x, y, h = place[node.id]
        hot = node.id in on_path
        fill = "#fde2e1" if node.ambiguous is not None else "#ffffff"
        stroke = HIGHLIGHT if hot else "#333333"
        node_lines = lines_of[node.id] + (["(on the counterexample)"] if hot else [])
        h_drawn = h + (_LINE_H if hot else 0)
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
    out.append("</svg>")
    return "\n".join(out)
