"""Export the closed loop (SEMANTICS.md section 3) as a TChecker model.

Two encodings: ``symbolic`` (the default; :mod:`.symbolic`: integer
variables, one edge per transition and outcome, small processes holding
the clocks and their state-dependent invariants, ``z := y`` as a clock
copy) and ``states`` (one location per reachable world state, ghost and
clock role, :mod:`.common`).

The TChecker file format (ticktac-project/tchecker, ``doc/file-format.md``):
a ``system:`` declaration first, then ``event:``, ``clock:1:name``,
``process:``, ``location:P:l{attributes}`` and ``edge:P:src:tgt:event
{attributes}``, each declared before use; attributes are ``key: value``
pairs separated by ``:`` (``initial:``, ``committed:``, ``labels:``,
``invariant:``, ``provided:``, ``do:``). FAILURE and ambiguous locations
carry the label ``failure``, so ``tck-reach -l failure`` answers the
safety question: the controller is safe iff no ``failure`` location is
reachable. With several initial states a committed ``start`` location leads
to each of them.
"""

from __future__ import annotations

from pathlib import Path

from ..language.model import Plan
from .common import layout
from .printing import ExpressionPrinter
from .symbolic import SymbolicModel, symbolic_model

__all__ = ["export_tchecker", "ENCODINGS"]

#: The encodings both exporters write; the first is the default.
ENCODINGS = ("symbolic", "states")


def _conjunction(parts: list[str]) -> str:
    return "&&".join(parts)


def _attributes(pairs: list[tuple[str, str]]) -> str:
    if not pairs:
        return "{}"
    return "{" + " : ".join(f"{key}: {value}" if value else f"{key}:" for key, value in pairs) + "}"


def export_tchecker(plan: Plan, encoding: str = "symbolic") -> str:
    """The TChecker model text of ``plan``'s closed loop."""
    if encoding == "symbolic":
        return _symbolic_text(symbolic_model(plan))
    if encoding != "states":
        raise ValueError(f"unknown encoding {encoding!r}: one of {', '.join(ENCODINGS)}")
    lay = layout(plan)
    loop = lay.loop
    process = "P"
    lines = [
        "# The closed loop of SEMANTICS.md section 3, exported by circa-verify.",
        f"# plan: {Path(plan.path).name}",
        f"# times are integers in ticks of 1/{loop.scale} s",
        "# e0/e1 are the episode clocks y and z; each location's name ends in the one playing y",
        "# (e0 or e1); a ghost's creation swaps their roles instead of copying a clock.",
        "# Safe iff no location labelled 'failure' is reachable (FAILURE, or an ambiguous state).",
        f"system:{lay.name}",
        "",
    ]
    for event in lay.events:
        lines.append(f"event:{event}")
    lines.append("")
    for clock in lay.clocks:
        lines.append(f"clock:1:{clock}")
    lines.append("")
    lines.append(f"process:{process}")
    if lay.start is not None:
        lines.append(f"location:{process}:{lay.start}{_attributes([('initial', ''), ('committed', '')])}")
    for name, location in lay.locations:
        attributes: list[tuple[str, str]] = []
        if lay.start is None and name in lay.initial:
            attributes.append(("initial", ""))
        if name in lay.violating:
            attributes.append(("labels", "failure,ambiguous" if name in lay.ambiguous else "failure"))
        invariant = [f"{clock}<={ticks}" for clock, ticks in lay.invariants[name]]
        if invariant:
            attributes.append(("invariant", _conjunction(invariant)))
        lines.append(f"# {loop.describe(location)}")
        lines.append(f"location:{process}:{name}{_attributes(attributes)}")
    lines.append("")
    if lay.start is not None:
        for name in lay.initial:
            lines.append(f"edge:{process}:{lay.start}:{name}:start{{}}")
    for edge in lay.edges:
        attributes = []
        if edge.guard:
            attributes.append(("provided", _conjunction([f"{c}>={v}" for c, v in edge.guard])))
        if edge.resets:
            attributes.append(("do", ";".join(f"{c}=0" for c in edge.resets)))
        lines.append(f"# {edge.comment}")
        lines.append(f"edge:{process}:{edge.source}:{edge.target}:{edge.event}{_attributes(attributes)}")
    return "\n".join(lines) + "\n"


# -- the symbolic encoding ----------------------------------------------------------
class _TCheckerPrinter(ExpressionPrinter):
    """TChecker's expression syntax (``file-format.md``): no boolean
    negation or disjunction, so both are written as integer conditionals."""

    true = "1"

    def member(self, var: str, allowed: frozenset[int], size: int) -> str | None:
        values = sorted(allowed)
        if len(values) == size:
            return None
        if not values:
            return "0==1"
        if len(values) == 1:
            return f"{var}=={values[0]}"
        excluded = sorted(set(range(size)) - allowed)
        if len(excluded) == 1:
            return f"{var}!={excluded[0]}"
        if values[-1] - values[0] + 1 == len(values):
            return f"{var}>={values[0]} && {var}<={values[-1]}"
        term = "0"
        for value in reversed(values):
            term = f"(if {var}=={value} then 1 else {term})"
        return f"{term}==1"

    def negation(self, cond: str) -> str:
        return f"(if {cond} then 0 else 1)==1"

    def comparison(self, left: str, op: str, right: str) -> str:
        return f"{left}{op}{right}"

    def clock(self, clock: str, op: str, ticks: int) -> str:
        return f"{clock}{op}{ticks}"

    def conditional(self, cond: str, then: str, orelse: str) -> str:
        return f"(if {cond} then {then} else {orelse})"

    def let(self, name: str, value: str) -> str:
        return f"local {name} = {value}"

    def reset(self, clock: str, cond: str | None) -> str:
        return f"{clock}=0" if cond is None else f"if {cond} then {clock}=0 end"

    def ghost(self) -> str:
        return "z=y; y=0"

    def clear(self, clock: str) -> str:
        return f"{clock}=0"

    def assign(self, name: str, value: str) -> str:
        return f"{name}={value}"


_PRINTER = _TCheckerPrinter()
_cond = _PRINTER.cond
_statement = _PRINTER.statement


def _location(process: str, location) -> str:
    attributes: list[tuple[str, str]] = []
    if location.initial:
        attributes.append(("initial", ""))
    if location.committed:
        attributes.append(("committed", ""))
    if location.failure:
        attributes.append(("labels", "failure"))
    if location.invariant:
        attributes.append(("invariant", _cond(location.invariant)))
    return f"location:{process}:{location.name}{_attributes(attributes)}"


def _edge(process: str, edge) -> str:
    attributes = []
    guard = _cond(edge.guard)
    if guard != "1":
        attributes.append(("provided", guard))
    if edge.statements:
        attributes.append(("do", "; ".join(_statement(s) for s in edge.statements)))
    return f"edge:{process}:{edge.source}:{edge.target}:{edge.event}{_attributes(attributes)}"


def _symbolic_text(model: SymbolicModel) -> str:
    loop = model.loop
    lines = [
        "# The closed loop of SEMANTICS.md section 3, exported by circa-verify (symbolic encoding).",
        f"# plan: {model.plan_name}",
        f"# times are integers in ticks of 1/{loop.scale} s",
        "# Features are integers holding their value index; rule = rule(s), ghost = the pending ghost's rule,",
        f"# {model.none} standing for none. Process W is the world; each monitor M_x holds the clock of one",
        "# transition (enabled or not), Y and Z the episode clocks y and z (the classes of rule and ghost);",
        "# they move with the edges of W that change them (the sync declarations at the end, whose",
        "# updates TChecker applies in the order listed: Z clears z before Y copies z := y).",
        "# Safe iff no location labelled 'failure' is reachable (FAILURE, or an ambiguous state).",
        f"system:{model.name}",
        "",
    ]
    events: dict[str, None] = {}
    for process in model.processes:
        for edge in process.edges:
            events.setdefault(edge.event, None)
    lines += [f"event:{event}" for event in events]
    lines.append("")
    for var, size, initial, comment in model.features:
        lines.append(f"# {comment}")
        lines.append(f"int:1:0:{size - 1}:{initial}:{var}")
    lines.append(f"int:1:0:{model.none}:{model.none}:rule")
    lines.append(f"int:1:0:{model.none}:{model.none}:ghost")
    lines += [f"clock:1:{clock}" for clock in model.clocks]
    for process in model.processes:
        lines += ["", f"# {process.comment}", f"process:{process.name}"]
        lines += [_location(process.name, location) for location in process.locations]
        for edge in process.edges:
            if edge.comment:
                lines.append(f"# {edge.comment}")
            lines.append(_edge(process.name, edge))
    world = model.processes[0]
    synced = [edge for edge in world.edges if edge.syncs]
    if synced:
        lines.append("")
    for edge in synced:
        lines.append(f"sync:{world.name}@{edge.event}" + "".join(f":{p}@{e}" for p, e in edge.syncs))
    return "\n".join(lines) + "\n"
