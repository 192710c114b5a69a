"""Write a :class:`~circa_verify.language.model.Plan` back as a plan file.

INTERFACE.md section 2 is the format; :func:`circa_verify.language.plan.load_plan`
reads what this writes back to an equal plan (tests, loop, times). The text
is deterministic: keys in the order of section 2, features of a test in the
domain's order, times as exact decimals with a unit. Every value is written
as a plain scalar only when no YAML reader could take it for anything but
that string: YAML 1.1 reads ``off``/``on``/``yes``/``no``/``y``/``n`` as
booleans and ``~``/``null`` as null, and the seed's ``T``/``nil`` look like
them, so those (and numbers, and anything with YAML punctuation) are quoted.
"""

from __future__ import annotations

import os
import re
from typing import Iterable, Sequence

from .model import Literal, Plan, Rule
from .times import time_text

__all__ = ["plan_text", "write_plan", "yaml_scalar", "when_text"]

#: Plain scalars YAML 1.1 or 1.2 would read as booleans or null (any case
#: variant is checked), plus the seed's own T and nil.
_RESERVED = {
    "y", "yes", "n", "no", "true", "false", "on", "off", "null", "~", "t", "nil", "",
}
_NUMBER = re.compile(r"[-+]?(\.?\d[\d_]*(\.[\d_]*)?([eE][-+]?\d+)?|\.(inf|nan)|0x[0-9a-fA-F_]+|0o?[0-7_]+|[\d_]+(:[0-5]?\d)+(\.\d*)?)",
                     re.IGNORECASE)
_PLAIN = re.compile(r"[A-Za-z_/.][A-Za-z0-9_./-]*")


def yaml_scalar(text: str) -> str:
    """``text`` as a YAML scalar that every reader takes for that string.

    >>> yaml_scalar("over-box"), yaml_scalar("off"), yaml_scalar("T"), yaml_scalar("it's")
    ('over-box', "'off'", "'T'", "'it''s'")
    """
    if text.lower() not in _RESERVED and not _NUMBER.fullmatch(text) and _PLAIN.fullmatch(text):
        return text
    return "'" + text.replace("'", "''") + "'"


def _literal_value(lit: Literal, values: Sequence[str]) -> str:
    """The YAML value of one literal: ``v``, ``[a, b]`` or ``{not: ...}``."""
    allowed = [v for v in values if v in lit.allowed]
    excluded = [v for v in values if v not in lit.allowed]
    if len(allowed) == 1:
        return yaml_scalar(allowed[0])
    if len(excluded) == 1:
        return "{not: " + yaml_scalar(excluded[0]) + "}"
    if len(excluded) < len(allowed):
        return "{not: [" + ", ".join(yaml_scalar(v) for v in excluded) + "]}"
    return "[" + ", ".join(yaml_scalar(v) for v in allowed) + "]"


def _cube_text(cube: Iterable[Literal], plan: Plan) -> str:
    order = {f.name: k for k, f in enumerate(plan.domain.features)}
    parts = []
    for lit in sorted(cube, key=lambda lit: order[lit.feature]):
        values = plan.domain.feature(lit.feature).values
        parts.append(f"{yaml_scalar(lit.feature)}: {_literal_value(lit, values)}")
    return "{" + ", ".join(parts) + "}"


def when_text(rule: Rule, plan: Plan) -> str:
    """The ``when`` of a rule: one map, or a list of maps (a disjunction)."""
    if len(rule.test) == 1:
        return _cube_text(rule.test[0], plan)
    return "[" + ", ".join(_cube_text(cube, plan) for cube in rule.test) + "]"


def _relative(target: str, start_dir: str) -> str:
    try:
        return os.path.relpath(os.path.abspath(target), os.path.abspath(start_dir)).replace(os.sep, "/")
    except ValueError:  # another drive (Windows)
        return os.path.abspath(target)


def plan_text(plan: Plan, path: str, *, header: Sequence[str] = (), certificate: str | None = None) -> str:
    """The plan file for ``plan``, to be written at ``path`` (the domain is
    named relative to it). ``header`` lines become leading comments."""
    lines = [f"# {line}" if line else "#" for line in header]
    lines.append(f"domain: {yaml_scalar(_relative(plan.domain.path, os.path.dirname(path) or '.'))}")
    if plan.rules is not None:
        if not plan.rules:
            lines.append("controller: []")
        else:
            lines.append("controller:")
            for rule in plan.rules:
                lines.append(f"  - when: {when_text(rule, plan)}")
                lines.append(f"    do: {yaml_scalar(rule.action)}")
    schedule = plan.schedule
    if schedule.test_time or schedule.loop:
        lines.append("schedule:")
        if schedule.test_time:
            lines.append(f"  test-time: {time_text(schedule.test_time)}")
        if schedule.loop:
            lines.append("  loop: [" + ", ".join(str(i) for i in schedule.loop) + "]")
    if plan.response:
        lines.append("response:")
        for action, bound in plan.response:
            lines.append(f"  {yaml_scalar(action)}: {time_text(bound)}")
    if plan.engine:
        lines.append(f"engine: {yaml_scalar(plan.engine)}")
    if certificate:
        lines.append(f"certificate: {yaml_scalar(certificate)}")
    return "\n".join(lines) + "\n"


def write_plan(plan: Plan, path: str, *, header: Sequence[str] = ()) -> None:
    """Write :func:`plan_text` to ``path``."""
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(plan_text(plan, path, header=header))
