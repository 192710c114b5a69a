"""Export the closed loop (SEMANTICS.md section 3) as a TChecker model.

Two encodings: ``symbolic`` (the default; :mod:`.symbolic`: integer
variables, one edge per transition and outcome, monitor processes for the
state-dependent invariants, ``z := y`` as a clock copy) and ``states`` (one
location per reachable world state, ghost and clock role, :mod:`.common`).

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
from .symbolic import Clk, Cmp, Const, In, Ite, Not, SymbolicModel, Var, symbolic_model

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
def _member(var: str, allowed: frozenset[int], size: int) -> str | None:
    """``var`` in ``allowed`` as a TChecker expression; ``None`` when always true."""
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


def _cond(cond: tuple) -> str:
    """A conjunction; ``1`` when empty (true)."""
    parts = [part for part in (_atom(atom) for atom in cond) if part is not None]
    return " && ".join(parts) if parts else "1"


def _atom(atom) -> str | None:
    if isinstance(atom, In):
        return _member(atom.var, atom.allowed, atom.size)
    if isinstance(atom, Not):
        return f"(if {_cond(atom.cond)} then 0 else 1)==1"
    if isinstance(atom, Cmp):
        return f"{_term(atom.left)}{atom.op}{_term(atom.right)}"
    if isinstance(atom, Clk):
        return f"{atom.clock}{atom.op}{atom.ticks}"
    raise TypeError(f"not an atom: {atom!r}")


def _term(term) -> str:
    if isinstance(term, Var):
        return term.name
    if isinstance(term, Const):
        return str(term.value)
    if isinstance(term, Ite):
        return f"(if {_cond(term.cond)} then {_term(term.then)} else {_term(term.orelse)})"
    raise TypeError(f"not a term: {term!r}")


def _statement(statement: tuple) -> str:
    if statement[0] == "reset":
        _, clock, cond = statement
        return f"{clock}=0" if not cond else f"if {_cond(cond)} then {clock}=0 end"
    if statement[0] == "ghost":
        return "z=y; y=0"
    if statement[0] == "set":
        return f"{statement[1]}={_term(statement[2])}"
    raise TypeError(f"not a statement: {statement!r}")


def _symbolic_text(model: SymbolicModel) -> str:
    loop = model.loop
    lines = [
        "# The closed loop of SEMANTICS.md section 3, exported by circa-verify (symbolic encoding).",
        f"# plan: {model.plan_name}",
        f"# times are integers in ticks of 1/{loop.scale} s",
        "# Features are integers holding their value index; rule = rule(s), ghost = the pending ghost's rule,",
        f"# {model.none} standing for none. Process W is the world and the controller; the monitor processes",
        "# carry the invariants that depend on the state (one location per case, its condition in the invariant).",
        "# Safe iff no location labelled 'failure' is reachable (FAILURE, or an ambiguous state).",
        f"system:{model.name}",
        "",
    ]
    synced = {edge.event for edge in model.edges if edge.steps or edge.fires}
    lines += [f"event:{edge.event}" for edge in model.edges]
    if model.monitors:
        lines.append("event:step")
    if any(monitor.clock for monitor in model.monitors):
        lines.append("event:fire")
    if model.choices:
        lines.append("event:choose_initial")
    lines.append("")
    for var, size, initial, comment in model.features:
        lines.append(f"# {comment}")
        lines.append(f"int:1:0:{size - 1}:{initial}:{var}")
    lines.append(f"int:1:0:{model.none}:{model.none}:rule")
    lines.append(f"int:1:0:{model.none}:{model.none}:ghost")
    lines += [f"clock:1:{clock}" for clock in model.clocks]
    lines += ["", "process:W", "location:W:start{initial: : committed:}"]
    for j in range(1, len(model.choices) + 1):
        lines.append(f"location:W:start_{j}{{committed:}}")
    run = [("invariant", _cond(model.run_invariant))] if model.run_invariant else []
    lines.append(f"location:W:run{_attributes(run)}")
    lines.append("location:W:failure{labels: failure}")
    for j, (var, values) in enumerate(model.choices):
        source = "start" if j == 0 else f"start_{j}"
        for value in values:
            lines.append(f"edge:W:{source}:start_{j + 1}:choose_initial{{do: {var}={value}}}")
    for edge in model.edges:
        attributes = []
        guard = _cond(edge.guard)
        if guard != "1":
            attributes.append(("provided", guard))
        if edge.statements:
            attributes.append(("do", "; ".join(_statement(s) for s in edge.statements)))
        lines.append(f"# {edge.comment}")
        lines.append(f"edge:W:{edge.source}:{edge.target}:{edge.event}{_attributes(attributes)}")
    for monitor in model.monitors:
        lines += ["", f"# {monitor.comment}", f"process:{monitor.name}", f"location:{monitor.name}:boot{{initial:}}"]
        for name, cond in monitor.cases:
            lines.append(f"location:{monitor.name}:{name}{{invariant: {_cond(cond)}}}")
        for source in ["boot"] + [name for name, _ in monitor.cases]:
            for target, _ in monitor.cases:
                reset = monitor.clock is not None and target == "enabled" and source != "enabled"
                attributes = _attributes([("do", f"{monitor.clock}=0")] if reset else [])
                lines.append(f"edge:{monitor.name}:{source}:{target}:step{attributes}")
        if monitor.clock is not None:
            guard = [("provided", _cond(monitor.fire_guard))] if monitor.fire_guard else []
            lines.append(f"edge:{monitor.name}:enabled:enabled:fire{_attributes(guard + [('do', f'{monitor.clock}=0')])}")
            lines.append(f"edge:{monitor.name}:enabled:disabled:fire{_attributes(guard)}")
    if synced:
        lines.append("")
    for edge in model.edges:
        if edge.event in synced:
            fires = [f":{edge.fires}@fire"] if edge.fires else []
            lines.append("sync:W@" + edge.event + "".join(fires) + "".join(f":{name}@step" for name in edge.steps))
    return "\n".join(lines) + "\n"
