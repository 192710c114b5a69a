"""The grid of a design-space sweep (issue 16, item 1): ``--vary`` texts
read into axes, and the points in grid order.

An axis is one timing parameter of :mod:`circa_verify.margins.parameters`
(the kinds of ``circa-verify margin``, SEMANTICS.md sections 1 and 2) with
the exact values it takes: ``KIND(NAME)=FROM..TO/STEP`` (FROM, FROM+STEP,
... up to TO included when a step lands on it) or ``KIND(NAME)=V1,V2,...``.
Values are times (``30s``, ``500ms``, a bare number of seconds), read
exactly. Several axes make the cartesian product, the first axis slowest
(grid order), as ``itertools.product`` gives it.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterator, Sequence

from ..language.errors import InputError
from ..language.model import Plan
from ..language.times import parse_time_text
from ..margins.parameters import Parameter, parse_parameter, plan_parameters

__all__ = ["Axis", "parse_vary", "parse_axes", "grid_points", "point_count", "MAX_POINTS"]

#: The most points one sweep may have: past it a typo in a step (``/1us``)
#: would build a grid no study means to run.
MAX_POINTS = 1_000_000

_SHAPE = "write KIND(NAME)=FROM..TO/STEP or KIND(NAME)=V1,V2,..., e.g. 'min-delay(alarm-3-missed)=30s..40s/1s'"


@dataclass(frozen=True)
class Axis:
    """One ``--vary``: the ``parameter`` (its plan value in ``.value``) and
    the exact ``values`` it takes, in order."""

    parameter: Parameter
    values: tuple[Fraction, ...]

    @property
    def selector(self) -> str:
        """How the parameter is named: ``min-delay(alarm-3-missed)``."""
        return self.parameter.selector


def _time(text: str, vary: str, what: str) -> Fraction:
    try:
        return parse_time_text(text)
    except ValueError as error:
        raise InputError(f"--vary {vary!r}: {what} {text.strip()!r} is not a time: {error}", hint=_SHAPE) from None


def parse_vary(text: str, plan: Plan, available: Sequence[Parameter] | None = None) -> Axis:
    """The axis one ``--vary`` text names.

    >>> from circa_verify.api import load_plan
    >>> axis = parse_vary("test-time=10ms..30ms/10ms", load_plan("models/puma.yaml"))
    >>> axis.selector, [str(v) for v in axis.values]
    ('test-time', ['1/100', '1/50', '3/100'])

    Raises
    ------
    InputError
        No ``=``, a parameter the plan does not have (with the closest
        names, as ``margin --param`` says it), a value that is no time, a
        range that is empty or whose step is not positive, or too many points.
    """
    selector, equals, values = text.partition("=")
    if not equals or not values.strip():
        raise InputError(f"--vary {text!r} gives no values", hint=_SHAPE)
    try:
        parameter = parse_parameter(selector, plan, available)
    except InputError as error:
        raise InputError(error.message.replace("--param", "--vary", 1), hint=error.hint) from None
    if ".." in values:
        low_text, _, rest = values.partition("..")
        high_text, slash, step_text = rest.partition("/")
        if not slash:
            raise InputError(f"--vary {text!r}: a range needs a step: FROM..TO/STEP", hint=_SHAPE)
        low, high = _time(low_text, text, "FROM"), _time(high_text, text, "TO")
        step = _time(step_text, text, "STEP")
        if step <= 0:
            raise InputError(f"--vary {text!r}: the step must be positive, not {step_text.strip()}", hint=_SHAPE)
        if high < low:
            raise InputError(f"--vary {text!r}: TO is below FROM, the range is empty", hint=_SHAPE)
        count = (high - low) // step + 1
        if count > MAX_POINTS:
            raise InputError(f"--vary {text!r} makes {count} values (at most {MAX_POINTS})",
                             hint="use a larger step")
        chosen = tuple(low + i * step for i in range(int(count)))
    else:
        chosen = tuple(_time(item, text, "value") for item in values.split(","))
    if any(v < 0 for v in chosen):
        raise InputError(f"--vary {text!r}: a time is never negative", hint=_SHAPE)
    return Axis(parameter, chosen)


def parse_axes(texts: Sequence[str], plan: Plan) -> tuple[Axis, ...]:
    """The axes of several ``--vary`` texts, in the order given; a
    parameter varied twice is bad input."""
    if not texts:
        raise InputError("sweep needs at least one --vary", hint=_SHAPE)
    available = plan_parameters(plan)
    axes = tuple(parse_vary(text, plan, available) for text in texts)
    seen: set[str] = set()
    for axis in axes:
        if axis.selector in seen:
            raise InputError(f"--vary: {axis.selector} is varied twice", hint="give each parameter one --vary")
        seen.add(axis.selector)
    if point_count(axes) > MAX_POINTS:
        raise InputError(f"the grid has {point_count(axes)} points (at most {MAX_POINTS})", hint="use larger steps")
    return axes


def point_count(axes: Sequence[Axis]) -> int:
    """How many points the grid of ``axes`` has."""
    count = 1
    for axis in axes:
        count *= len(axis.values)
    return count


def grid_points(axes: Sequence[Axis]) -> Iterator[tuple[Fraction, ...]]:
    """The points of the grid in grid order: one value per axis, the last
    axis fastest."""
    return itertools.product(*(axis.values for axis in axes))
