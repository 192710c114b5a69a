"""Margins: how far each timing parameter may move before the verdict
changes (issue 14, item 1; ``circa-verify margin``).

:mod:`.parameters` names a plan's timing parameters, their legal ranges and
the plan with one of them set to an exact value; :mod:`.critical` finds
each critical value exactly (the latency bounds' structure where it
answers, else a search over exact rationals that re-verifies);
:func:`plan_margins` puts them together for one plan. The engines are run
through the caller's ``verify`` (:func:`circa_verify.api.margins`), so this
package never picks an engine itself and never prints.
"""

from __future__ import annotations

import time
from typing import Callable, Sequence

from ..language.model import Plan
from ..results import MarginReport, Verdict
from .critical import critical_value, simplest_between
from .parameters import Parameter, parameter_label, parameter_range, parse_parameter, plan_parameters, \
    select_parameters, time_grid, with_value

__all__ = ["plan_margins", "Parameter", "plan_parameters", "parse_parameter", "select_parameters",
           "parameter_range", "parameter_label", "with_value", "time_grid", "critical_value", "simplest_between"]


def plan_margins(plan: Plan, engine: str, verify: Callable[[Plan], Verdict],
                 parameters: Sequence[Parameter] | None = None, *, current: Verdict | None = None) -> MarginReport:
    """The margins of ``plan`` (a plan with a controller) under ``engine``:
    its verdict, then each parameter's critical value, all others held.
    ``verify(plan)`` runs the engine; ``current`` is the plan's verdict when
    already known."""
    started = time.perf_counter()
    current = verify(plan) if current is None else current
    chosen = plan_parameters(plan) if parameters is None else tuple(parameters)
    margins = [critical_value(plan, parameter, engine, verify, current) for parameter in chosen]
    stats = {"parameters": len(margins), "verifications": 1 + sum(m.verifications for m in margins),
             "seconds": round(time.perf_counter() - started, 6), "time grid": f"1/{time_grid(plan)} s"}
    return MarginReport(plan.path, engine, "verified" if current.verified else "violation", margins, stats)
