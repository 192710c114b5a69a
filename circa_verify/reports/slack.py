"""The tightest preemption of a verified plan, as people and CI read it.

Issue 14, item 2. Renderers only: they read :class:`~circa_verify.results.Slack`
(computed by the engines: :mod:`circa_verify.latency.slack`,
:mod:`circa_verify.zones.slack`) and :meth:`Verdict.below_margin`, and the
text, JSON, SARIF and JUnit reports use these sentences and this data.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from ..language.model import Plan
from ..language.times import exact_text, format_time
from ..results import Slack, Verdict

__all__ = ["slack_line", "slack_data", "margin_failure", "margin_data", "NO_SLACK"]

#: What a verified plan without a slack says.
NO_SLACK = "no transition to failure is enabled where the controller must preempt it"


def _reading(plan: Plan, slack: Slack) -> str:
    """Both sides of the slack: ``L_min``/``D_max`` (latency engine) or how
    near the clock comes to its MIN-DELAY (zone engine)."""
    if slack.lmin is not None and slack.dmax is not None:
        return f"L_min {format_time(slack.lmin)}, D_max {format_time(slack.dmax)}"
    dmin = plan.domain.transition(slack.transition).dmin
    return (f"its clock reaches at most {format_time(dmin - slack.value)} of its MIN-DELAY "
            f"{format_time(dmin)}")


def slack_line(plan: Plan, verdict: Verdict, min_margin: Fraction | None = None) -> str:
    """``Tightest preemption: emergency-failure, slack 3.5 s (L_min 8 s, D_max
    4.5 s) at node ...`` (or that there is none, and that it passes
    ``--min-margin``)."""
    slack = verdict.slack
    if slack is None:
        text = f"Tightest preemption: none ({NO_SLACK})"
        if min_margin is not None:
            text += f"; --min-margin {format_time(min_margin)} holds: there is no slack to fall below it"
        return text
    where = "node" if slack.engine == "latency" else "location"
    text = (f"Tightest preemption: {slack.transition}, slack {format_time(slack.value)} "
            f"({_reading(plan, slack)}) at {where} {slack.node}")
    if slack.engine != verdict.engine:
        text += f" (from the {slack.engine} engine)"
    return text


def margin_failure(verdict: Verdict, min_margin: Fraction) -> str:
    """``verified, but the tightest preemption slack 0.3 s is below
    --min-margin 1 s: emergency-failure at node ...``."""
    slack = verdict.slack
    if slack is None:
        raise ValueError("a margin failure without a slack")
    where = "node" if slack.engine == "latency" else "location"
    return (f"verified, but the tightest preemption slack {format_time(slack.value)} is below --min-margin "
            f"{format_time(min_margin)}: {slack.transition} at {where} {slack.node}")


def slack_data(slack: Slack | None) -> dict[str, Any] | None:
    """The JSON ``slack`` object: exact times as strings."""
    if slack is None:
        return None
    return {"engine": slack.engine, "value": exact_text(slack.value), "transition": slack.transition,
            "node": slack.node, "lmin": exact_text(slack.lmin), "dmax": exact_text(slack.dmax)}


def margin_data(verdict: Verdict, min_margin: Fraction) -> dict[str, Any]:
    """The JSON ``min_margin`` object: the time asked for, whether the plan
    holds it, and the failure sentence when it does not (verified plans:
    a violation fails anyway)."""
    below = verdict.below_margin(min_margin)
    return {"required": exact_text(min_margin), "met": not below,
            "message": margin_failure(verdict, min_margin) if below else None}
