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

Two encodings, as for TChecker (:mod:`.tchecker`): ``symbolic`` (the
default, :mod:`.symbolic`) and ``states`` (one location per reachable
location of the closed loop). In the symbolic one the features, ``rule``
and ``ghost`` are ``int[lo,hi]`` variables, each edge's update is a
function of the declaration (so that a clock reset can depend on the
state), the episode clocks are ``e[2]`` with ``b`` saying which plays ``y``
(a ghost's creation flips ``b`` and resets the new ``y``: UPPAAL assigns
only integers to clocks), and the monitors and the controller ``C`` move
with ``W`` on broadcast channels, one channel per set of moves made
together. Their receiving edges are deterministic (the guards, integer
only, read the state before the update, as TChecker's do), so each receiver
takes exactly the move TChecker's synchronisation takes; a firing
transition's clock guard is on ``W``'s sending edge, since UPPAAL allows no
clock guard on a broadcast receiver.
"""

from __future__ import annotations

from xml.sax.saxutils import escape

from pathlib import Path

from ..language.model import Plan
from .common import layout
from .printing import ExpressionPrinter
from .symbolic import Clk, SymbolicModel, symbolic_model

__all__ = ["export_uppaal"]

_DOCTYPE = ("<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' "
            "'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>")


def _comment(text: str) -> str:
    return "<!-- " + text.replace("--", "- -") + " -->"


def export_uppaal(plan: Plan, encoding: str = "symbolic") -> tuple[str, str]:
    """``(model XML, query file text)`` for ``plan``'s closed loop."""
    if encoding == "symbolic":
        return _symbolic_xml(symbolic_model(plan))
    if encoding != "states":
        raise ValueError(f"unknown encoding {encoding!r}: one of symbolic, states")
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


# -- the symbolic encoding ----------------------------------------------------------
_CLOCK = {"y": "e[b]", "z": "e[1-b]"}


class _UppaalPrinter(ExpressionPrinter):
    """UPPAAL's C-like expressions; the logical clocks ``y`` and ``z`` are
    the array ``e`` read through the role bit ``b``."""

    def member(self, var: str, allowed: frozenset[int], size: int) -> str | None:
        values = sorted(allowed)
        if len(values) == size:
            return None
        if not values:
            return "false"
        excluded = sorted(set(range(size)) - allowed)
        if len(excluded) == 1 and len(values) > 1:
            return f"{var} != {excluded[0]}"
        if len(values) == 1:
            return f"{var} == {values[0]}"
        return "(" + " || ".join(f"{var} == {v}" for v in values) + ")"

    def negation(self, cond: str) -> str:
        return f"!({cond})"

    def comparison(self, left: str, op: str, right: str) -> str:
        return f"{left} {op} {right}"

    def clock(self, clock: str, op: str, ticks: int) -> str:
        return f"{_CLOCK.get(clock, clock)} {op} {ticks}"

    def conditional(self, cond: str, then: str, orelse: str) -> str:
        return f"({cond} ? {then} : {orelse})"

    def let(self, name: str, value: str) -> str:
        return f"int {name} = {value};"

    def reset(self, clock: str, cond: str | None) -> str:
        reset = f"{_CLOCK.get(clock, clock)} = 0;"
        return reset if cond is None else f"if ({cond}) {{ {reset} }}"

    def ghost(self) -> str:
        return "b = 1 - b; e[b] = 0;"

    def assign(self, name: str, value: str) -> str:
        return f"{name} = {value};"


_PRINTER = _UppaalPrinter()
_cond = _PRINTER.cond
_statement = _PRINTER.statement


def _assignment(statements: tuple) -> str:
    """A receiver's update (unconditional resets and the ghost's role swap
    only) as UPPAAL's comma-separated assignment, evaluated in order."""
    parts = []
    for statement in statements:
        if statement[0] == "reset" and not statement[2]:
            parts.append(f"{_CLOCK.get(statement[1], statement[1])} = 0")
        elif statement[0] == "ghost":
            parts += ["b = 1 - b", "e[b] = 0"]
        elif statement[0] == "clear":
            continue  # for TChecker's clock bounds; e[1-b] is overwritten by the swap
        else:
            raise TypeError(f"not an update a receiving edge makes: {statement!r}")
    return ", ".join(parts)


def _transition(source: str, target: str, guard: str, sync: str | None, update: str, comment: str = "") -> list[str]:
    out = ["\t\t" + _comment(comment)] if comment else []
    out += ["\t\t<transition>", f'\t\t\t<source ref="{source}"/>', f'\t\t\t<target ref="{target}"/>']
    if guard and guard != "true":
        out.append('\t\t\t<label kind="guard">' + escape(guard) + "</label>")
    if sync:
        out.append('\t\t\t<label kind="synchronisation">' + escape(sync) + "</label>")
    if update:
        out.append('\t\t\t<label kind="assignment">' + escape(update) + "</label>")
    out.append("\t\t</transition>")
    return out


def _symbolic_xml(model: SymbolicModel) -> tuple[str, str]:
    loop = model.loop
    world, others = model.processes[0], model.processes[1:]
    # one broadcast channel per set of moves made together (the pruning self-loops change nothing: left out)
    channels: dict[tuple[tuple[str, str], ...], str] = {}
    sent: list[str | None] = []
    for edge in world.edges:
        key = tuple(sync for sync in edge.syncs if sync not in model.pruning)
        if key and key not in channels:
            channels[key] = f"go_{len(channels)}"
        sent.append(channels[key] if key else None)
    declaration = [
        "// The closed loop of SEMANTICS.md section 3, exported by circa-verify (symbolic encoding).",
        f"// plan: {model.plan_name}",
        f"// times are integers in ticks of 1/{loop.scale} s",
        f"// features hold their value index; rule = rule(s), ghost = the pending ghost's rule, {model.none} = none",
    ]
    for var, size, initial, comment in model.features:
        declaration.append(f"int[0,{size - 1}] {var} = {initial}; // {comment}")
    declaration.append(f"int[0,{model.none}] rule = {model.none};")
    declaration.append(f"int[0,{model.none}] ghost = {model.none};")
    transition_clocks = [c for c in model.clocks if c not in ("y", "z")]
    if transition_clocks:
        declaration.append("clock " + ", ".join(transition_clocks) + ";")
    if model.episode:
        declaration.append("clock e[2]; // the episode clocks: e[b] plays y, e[1-b] plays z")
        declaration.append("int[0,1] b = 0;")
    for channel in channels.values():
        declaration.append(f"broadcast chan {channel};")
    for k, edge in enumerate(world.edges):
        if edge.statements:
            body = " ".join(_statement(s) for s in edge.statements)
            declaration.append(f"void update_{k}() {{ {body} }} // {edge.event}")
    out = ['<?xml version="1.0" encoding="utf-8"?>', _DOCTYPE, "<nta>"]
    out.append("\t<declaration>" + escape("\n".join(declaration)) + "</declaration>")
    for process in model.processes:
        ids = {location.name: f"{process.name}_{k}" for k, location in enumerate(process.locations)}
        out += ["\t<template>", f"\t\t<name>{process.name}</name>", "\t\t" + _comment(process.comment)]
        for k, location in enumerate(process.locations):
            out.append(f'\t\t<location id="{ids[location.name]}" x="{200 * k}" y="0">')
            out.append(f"\t\t\t<name>{location.name}</name>")
            if location.invariant:
                out.append('\t\t\t<label kind="invariant">' + escape(_cond(location.invariant)) + "</label>")
            if location.committed:
                out.append("\t\t\t<committed/>")
            out.append("\t\t</location>")
        initial = next(location.name for location in process.locations if location.initial)
        out.append(f'\t\t<init ref="{ids[initial]}"/>')
        if process is world:
            for k, (edge, channel) in enumerate(zip(world.edges, sent)):
                # the clock guard of a firing transition goes on the sender: UPPAAL's receivers of a broadcast
                # take no clock guard
                update = f"update_{k}()" if edge.statements else ""
                out += _transition(ids[edge.source], ids[edge.target], _cond(edge.guard + edge.fire_guard),
                                   f"{channel}!" if channel else None, update, f"{edge.event}: {edge.comment}")
        else:
            for key, channel in channels.items():
                events = {event for name, event in key if name == process.name}
                for edge in process.edges:
                    if edge.event in events:
                        guard = tuple(atom for atom in edge.guard if not isinstance(atom, Clk))
                        out += _transition(ids[edge.source], ids[edge.target], _cond(guard), f"{channel}?",
                                           _assignment(edge.statements))
        out.append("\t</template>")
    out.append(f"\t<system>system {', '.join(p.name for p in model.processes)};</system>")
    query = ("/* SEMANTICS.md section 3: the controller is safe iff no run reaches FAILURE or an ambiguous state "
             "(tck-reach -l failure answers REACHABLE false exactly when this holds). */\n"
             "A[] not (W.failure)\n")
    out.append("\t<queries>")
    out.append("\t\t<query>")
    out.append("\t\t\t<formula>A[] not (W.failure)</formula>")
    out.append("\t\t\t<comment>safe iff FAILURE and every ambiguous state are unreachable</comment>")
    out.append("\t\t</query>")
    out.append("\t</queries>")
    out.append("</nta>")
    return "\n".join(out) + "\n", query
