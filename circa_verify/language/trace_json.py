"""The one codec of trace JSON: a :class:`~circa_verify.results.Trace` to
JSON-ready data and back.

INTERFACE.md section 3: a counterexample is numbered steps from an initial
state, each with the transition, its kind and timing (the exact engine: the
delay before it), the features that changed, and at the end why it is a
failure. ``circa-verify --format json`` writes it (inside the verdict
object, as its ``trace``), the simulator writes its failing runs with it,
and ``circa-verify simulate --replay`` and ``circa-verify check`` read it
back. Writer and reader live here, so what one writes the other reads.

A time has one spelling, the exact one of
:func:`circa_verify.language.times.exact_text`: a string holding an integer
or a fraction of seconds (``"30"``, ``"29999/1000"``), ``null`` for
infinity (or for no delay). Any other spelling (a number, ``"30s"``, a
decimal) is bad input with a message that says which step and what to write.
"""

from __future__ import annotations

from typing import Any, Iterator, Mapping

from ..results import REASON_KINDS, Reason, Trace, TraceStep
from .errors import InputError
from .times import exact_text, parse_exact_text

__all__ = ["trace_to_data", "trace_from_data", "step_data"]

#: How a replay file that holds no trace is told to make one.
_HOW_TO_WRITE = "write one with: circa-verify PLAN.yaml --engine zone --format json > TRACE.json"


# -- writing ---------------------------------------------------------------------

def _reason_data(reason: Reason) -> dict[str, Any]:
    return {
        "kind": reason.kind,
        "message": reason.message,
        "transition": reason.transition,
        "rules": list(reason.rules),
        "left": exact_text(reason.left),
        "right": exact_text(reason.right),
        "left_label": reason.left_label or None,
        "right_label": reason.right_label or None,
        "precondition": reason.precondition,
    }


def step_data(number: int, step: TraceStep) -> dict[str, Any]:
    """One step as JSON-ready data; ``dwell``/``dwell_source`` only on the
    steps that carry them (``dwell`` ``null``: infinite)."""
    data = {
        "step": number,
        "transition": step.transition,
        "kind": step.kind,
        "dmin": exact_text(step.dmin),
        "dmax": exact_text(step.dmax),
        "delay": exact_text(step.delay),
        "state": None if step.state is None else dict(step.state),
        "failure": step.state is None,
        "changed": [{"feature": f, "from": old, "to": new} for f, old, new in step.changed],
        "ghost": step.ghost,
        "rule": step.rule,
        "note": step.note or None,
    }
    if step.dwell is not None or step.dwell_source:
        # a latency counterexample's step out of a node its L_min charges (issue 14, item 3)
        data["dwell"] = exact_text(step.dwell)
        data["dwell_source"] = step.dwell_source
    return data


def trace_to_data(trace: Trace) -> dict[str, Any]:
    """A trace as JSON-ready data (times exact strings, inf ``null``)."""
    return {
        "engine": trace.engine,
        "initial": dict(trace.initial),
        "initial_rule": trace.initial_rule,
        "steps": [step_data(k, s) for k, s in enumerate(trace.steps, start=1)],
        "reason": _reason_data(trace.reason),
    }


# -- reading ---------------------------------------------------------------------

def trace_from_data(data: Any, source: str = "the replay file") -> Trace:
    """The :class:`~circa_verify.results.Trace` in the JSON
    :func:`trace_to_data` writes: either the verdict object of
    ``circa-verify --format json`` (the trace is its ``trace`` member) or
    the trace itself. Bad input raises :class:`InputError` naming
    ``source`` (the file the data was read from), the step and the field."""
    if not isinstance(data, Mapping):
        raise InputError(f"{source} is not a JSON object", hint=_HOW_TO_WRITE)
    body: Any = data.get("trace") if isinstance(data.get("trace"), Mapping) else data
    if not isinstance(body.get("steps"), list):
        raise InputError(f"{source} has no counterexample trace (no 'steps' list)", hint=_HOW_TO_WRITE)
    steps = []
    for number, item in enumerate(body["steps"], 1):
        if not isinstance(item, Mapping) or "transition" not in item:
            raise InputError(f"{source}: step {number} has no transition")
        where = f"{source}: step {number}"
        steps.append(TraceStep(
            transition=str(item["transition"]),
            kind=str(item.get("kind", "")),
            dmin=_time(item.get("dmin"), where, "dmin"),
            dmax=_time(item.get("dmax"), where, "dmax"),
            state=_state(item.get("state"), where),
            changed=tuple(_changes(item.get("changed"), where)),
            delay=_time(item.get("delay"), where, "delay"),
            ghost=item.get("ghost") if isinstance(item.get("ghost"), str) else None,
            rule=item.get("rule") if isinstance(item.get("rule"), int) else None,
            note=str(item.get("note", "") or ""),
            dwell=_time(item.get("dwell"), where, "dwell"),
            dwell_source=str(item.get("dwell_source", "") or ""),
        ))
    reason_data = body.get("reason") if isinstance(body.get("reason"), Mapping) else {}
    kind = str(reason_data.get("kind", "failure-outcome"))
    if kind not in REASON_KINDS:
        kind = "failure-outcome"
    rules = reason_data.get("rules") or ()
    reason = Reason(
        kind, str(reason_data.get("message", "") or ""),
        transition=reason_data.get("transition") if isinstance(reason_data.get("transition"), str) else None,
        rules=tuple(r for r in rules if isinstance(r, int)) if isinstance(rules, list) else (),
        left=_time(reason_data.get("left"), f"{source}: the reason", "left"),
        right=_time(reason_data.get("right"), f"{source}: the reason", "right"),
        left_label=str(reason_data.get("left_label") or ""),
        right_label=str(reason_data.get("right_label") or ""),
        precondition=reason_data.get("precondition") if isinstance(reason_data.get("precondition"), str) else None)
    return Trace(engine=str(body.get("engine", data.get("engine", "zone"))),
                 initial=_state(body.get("initial"), f"{source}: the initial state") or (), steps=tuple(steps), reason=reason,
                 initial_rule=body.get("initial_rule") if isinstance(body.get("initial_rule"), int) else None)


def _time(value: Any, where: str, name: str):
    """A time written by :func:`trace_to_data`: an exact string, or ``null``."""
    if value is None:
        return None
    try:
        return parse_exact_text(value)
    except ValueError:
        raise InputError(f"{where}: {name} {value!r} is not a time of trace JSON",
                         hint='write exact seconds as a string, such as "30" or "29999/1000", and null for '
                              'infinity (as --format json writes them)') from None


def _state(value: Any, where: str) -> tuple[tuple[str, str], ...] | None:
    """A state: an object of feature values; ``null`` is FAILURE."""
    if value is None:
        return None
    if isinstance(value, Mapping):
        return tuple((str(k), str(v)) for k, v in value.items())
    raise InputError(f"{where}: {value!r} is not a state",
                     hint='a state is an object of feature values, such as {"emergency": "T"}; null is FAILURE')


def _changes(value: Any, where: str) -> Iterator[tuple[str, str, str]]:
    """The changed features: a list of ``{"feature", "from", "to"}``."""
    if value is None:
        return
    if not isinstance(value, list):
        raise InputError(f"{where}: 'changed' {value!r} is not a list",
                         hint='write the changes as a list of {"feature": F, "from": OLD, "to": NEW}')
    for item in value:
        if not isinstance(item, Mapping):
            raise InputError(f"{where}: the change {item!r} is not an object",
                             hint='write each change as {"feature": F, "from": OLD, "to": NEW}')
        yield (str(item.get("feature")), str(item.get("from")), str(item.get("to")))
