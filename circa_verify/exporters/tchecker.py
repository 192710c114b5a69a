"""Export the closed loop (SEMANTICS.md section 3) as a TChecker model.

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

__all__ = ["export_tchecker"]


def _conjunction(parts: list[str]) -> str:
    return "&&".join(parts)


def _attributes(pairs: list[tuple[str, str]]) -> str:
    if not pairs:
        return "{}"
    return "{" + " : ".join(f"{key}: {value}" if value else f"{key}:" for key, value in pairs) + "}"


def export_tchecker(plan: Plan) -> str:
    """The TChecker model text of ``plan``'s closed loop."""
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
