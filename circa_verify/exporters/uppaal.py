"""Export the closed loop (SEMANTICS.md section 3) as a UPPAAL model.

The UPPAAL XML format (flat-1_2.dtd): ``<nta>`` holds a global
``<declaration>`` (here the clocks), ``<template>`` elements (``<name>``,
``<location id>`` with ``<name>``, ``<label kind="invariant">`` and
``<committed/>``, ``<init ref>``, ``<transition>`` with ``<source>``,
``<target>``, ``<label kind="guard">`` and ``<label kind="assignment">``)
and the ``<system>`` line. UPPAAL only assigns integers to clocks, which is
why the closed loop swaps its two episode clocks instead of copying one.
The query file asks ``A[] not (P.failure or ...)``: no FAILURE and no
ambiguous location is ever reached.
"""

from __future__ import annotations

from xml.sax.saxutils import escape

from pathlib import Path

from ..language.model import Plan
from .common import layout

__all__ = ["export_uppaal"]

_DOCTYPE = ("<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' "
            "'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>")


def _comment(text: str) -> str:
    return "<!-- " + text.replace("--", "- -") + " -->"


def export_uppaal(plan: Plan) -> tuple[str, str]:
    """``(model XML, query file text)`` for ``plan``'s closed loop."""
    lay = layout(plan)
    loop = lay.loop
    template = "P"
    ids: dict[str, str] = {}
    out = ['<?xml version="1.0" encoding="utf-8"?>', _DOCTYPE, "<nta>"]
    declaration = [
        "// The closed loop of SEMANTICS.md section 3, exported by circa-verify.",
        f"// plan: {Path(plan.path).name}",
        f"// times are integers in ticks of 1/{loop.scale} s",
        "// e0/e1 are the episode clocks y and z; each location's name ends in the one playing y.",
    ]
    if lay.clocks:
        declaration.append("clock " + ", ".join(lay.clocks) + ";")
    out.append("\t<declaration>" + escape("\n".join(declaration)) + "</declaration>")
    out.append("\t<template>")
    out.append(f"\t\t<name>{template}</name>")
    names = ([lay.start] if lay.start is not None else []) + [name for name, _ in lay.locations]
    for k, name in enumerate(names):
        ids[name] = f"id{k}"
    described = dict(lay.locations)
    for k, name in enumerate(names):
        x, y = 200 * (k % 8), 150 * (k // 8)
        if name in described:
            out.append("\t\t" + _comment(loop.describe(described[name])))
        out.append(f'\t\t<location id="{ids[name]}" x="{x}" y="{y}">')
        out.append(f"\t\t\t<name>{escape(name)}</name>")
        invariant = [f"{clock} <= {ticks}" for clock, ticks in lay.invariants.get(name, ())]
        if invariant:
            out.append('\t\t\t<label kind="invariant">' + escape(" && ".join(invariant)) + "</label>")
        if name == lay.start:
            out.append("\t\t\t<committed/>")
        out.append("\t\t</location>")
    first = lay.start if lay.start is not None else lay.initial[0] if lay.initial else names[0]
    out.append(f'\t\t<init ref="{ids[first]}"/>')
    transitions = []
    if lay.start is not None:
        transitions += [(lay.start, name, (), (), "start") for name in lay.initial]
    transitions += [(e.source, e.target, e.guard, e.resets, e.comment) for e in lay.edges]
    for source, target, guard, resets, comment in transitions:
        out.append("\t\t" + _comment(comment))
        out.append("\t\t<transition>")
        out.append(f'\t\t\t<source ref="{ids[source]}"/>')
        out.append(f'\t\t\t<target ref="{ids[target]}"/>')
        if guard:
            out.append('\t\t\t<label kind="guard">' + escape(" && ".join(f"{c} >= {v}" for c, v in guard)) + "</label>")
        if resets:
            out.append('\t\t\t<label kind="assignment">' + escape(", ".join(f"{c} = 0" for c in resets)) + "</label>")
        out.append("\t\t</transition>")
    out.append("\t</template>")
    out.append(f"\t<system>system {template};</system>")
    out.append("</nta>")
    model = "\n".join(out) + "\n"
    bad = " or ".join(f"{template}.{name}" for name in lay.violating)
    query = (
        "/* SEMANTICS.md section 3: the controller is safe iff no run reaches FAILURE or an ambiguous state. */\n"
        f"A[] not ({bad})\n"
    )
    return model, query
