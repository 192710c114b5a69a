"""The planner's answer as text and as a plan file (issue 7, deliverables 3 and 4).

Renders a :class:`~circa_verify.synthesis.planner.SynthesisResult`: the
plan nodes, the TAPs and the loop, or why no plan was found
(:class:`~circa_verify.synthesis.explain.NoPlanReason`), and the plan file
text (INTERFACE.md section 2) by :mod:`circa_verify.language.planwriter`.
Nothing here computes: the figures are the planner's.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction
from typing import Any

from ..language.planwriter import plan_text
from ..language.times import format_time
from ..language.model import Plan
from ..synthesis.explain import LATENCY_BOUND_REASONS
from ..synthesis.planner import SynthesisResult, SynthesisStats

__all__ = [
    "plan_yaml",
    "write_synthesized_plan",
    "synthesized_plan_text",
    "render_no_plan",
    "no_plan_data",
    "render_synthesis",
]


def plan_yaml(plan: Plan, path: str, domain_path: str, stats: SynthesisStats | None = None,
              notes: tuple[str, ...] = ()) -> str:
    """The plan file text (INTERFACE.md section 2), by :mod:`circa_verify.language.planwriter`;
    ``notes`` are more header comment lines."""
    header = ["synthesized by circa-verify synth"]
    if stats is not None:
        header.append(_stats_line(stats))
    header.extend(notes)
    placed = replace(plan, domain=replace(plan.domain, path=domain_path))
    return plan_text(placed, path, header=header)


def write_synthesized_plan(result: SynthesisResult, path: str, domain_path: str) -> str:
    """Write ``result.plan`` to ``path`` (``domain:`` relative to it) and
    return the text. Raises ValueError when there is no plan."""
    text = synthesized_plan_text(result, path, domain_path)
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(text)
    return text


def synthesized_plan_text(result: SynthesisResult, path: str, domain_path: str) -> str:
    """The plan file :func:`write_synthesized_plan` would write (nothing written)."""
    if result.plan is None:
        raise ValueError(f"no plan to write: {result.why}")
    notes = tuple(line.strip() for line in _goal_lines(result))
    return plan_yaml(result.plan, path, domain_path, result.stats, notes)


def _stats_line(stats: SynthesisStats) -> str:
    line = (f"{stats.planner}: {stats.nodes_created} nodes created, {stats.splits} splits, "
            f"{stats.backtracks} backtracks, {stats.plan_nodes} plan nodes, {stats.taps} TAPs, "
            f"{stats.reachable_states} states in reachable nodes, {stats.seconds:.3f} s")
    if stats.verified_reachable_states is not None:
        line += f"; {stats.verified_reachable_states} reachable states (latency engine)"
    if stats.fallback:
        line += " (DAP gave up; the classic planner over concrete states decided)"
    if stats.phase == "symbolic":
        line += (f" (DAP gave up; the symbolic phase assigned actions to regions in {stats.symbolic_steps} "
                 f"fixpoint computations, {stats.symbolic_seconds:.3f} s)")
    return line


def render_no_plan(result: SynthesisResult) -> str:
    """Why no plan exists, in words (issue 7, deliverable 4)."""
    why = result.why
    # The search prunes on partial plans, and a property test found a domain
    # where it missed a plan that exists: an exhausted search is reported as
    # "none found", never as a proof that none exists.
    head = "NO PLAN FOUND"
    text = f"{head}: {why.message if why else 'the planner found no controller'}"
    text += "\n  " + _stats_line(result.stats)
    if why is None or why.kind in LATENCY_BOUND_REASONS:
        text += ("\n  note: the planner plans against the seed's latency bounds (SEMANTICS.md section 4); "
                 "a controller that only the exact zone engine proves safe is beyond it")
    return text


def no_plan_data(result: SynthesisResult) -> dict[str, Any]:
    """Why no plan was found, as JSON-ready data (``--format json``)."""
    why = result.why
    data: dict[str, Any] = {"stats": {k: (str(v) if isinstance(v, Fraction) else v)
                                      for k, v in result.stats.as_dict().items()}}
    if why is not None:
        data.update({
            "kind": why.kind,
            "message": why.message,
            "transition": why.transition,
            "state": {feature: list(values) for feature, values in why.cube},
            "needed": None if why.needed is None else str(why.needed),
            "best": None if why.best is None else str(why.best),
            "best_action": why.best_action,
            "proved": why.proved,
        })
    return data


def _goal_lines(result: SynthesisResult) -> list[str]:
    """Whether the goal is reachable under the plan written, and why not
    (issue 12, item 7)."""
    report = result.goals
    if report is None:
        return []
    goal = " ".join(report.goals)
    searched = (f" (goal-directed search {result.stats.goal_seconds:.3f} s)"
                if result.stats.goal_seconds else "")
    if report.reachable:
        count = len(report.steps)
        steps = "in an initial state" if count == 0 else f"in {count} step" + ("" if count == 1 else "s")
        return [f"  goal {goal}: reachable under this plan ({steps}, latency plan graph){searched}"]
    lines = [f"  goal {goal}: NOT reachable under this plan{searched}"]
    if report.unmet:
        lines.append("    no reachable state satisfies " + " ".join(report.unmet))
    if result.goal_reason:
        lines.append(f"    why: {result.goal_reason}")
    return lines


#: Plan nodes :func:`render_synthesis` lists before it abbreviates.
_SHOWN_NODES = 40


def render_synthesis(result: SynthesisResult) -> str:
    """The planner's answer as text: the nodes and their actions, the TAPs,
    the loop and the figures; or why there is no plan."""
    if result.plan is None:
        return render_no_plan(result)
    lines = [f"PLAN FOUND: {len(result.plan.rules or ())} TAPs over {result.stats.plan_nodes} plan nodes",
             "  " + _stats_line(result.stats)]
    if result.stats.verified_by:
        lines.append(f"  re-verified by the {result.stats.verified_by} engine ({result.stats.verify_seconds:.3f} s)")
    lines.extend(_goal_lines(result))
    lines.append("  nodes (reachable abstract states -> action):")
    shown = result.nodes[:_SHOWN_NODES]
    for cube, action in shown:
        text = " ".join(f"({f} {vs[0]})" if len(vs) == 1 else f"({f} (ONE-OF {' '.join(vs)}))" for f, vs in cube)
        lines.append(f"    {text or '(any state)'} -> {action or 'no-op'}")
    if len(result.nodes) > len(shown):
        lines.append(f"    ... and {len(result.nodes) - len(shown)} more")
    bounds = dict(result.response)
    lines.append("  TAPs:")
    for rule in result.plan.iter_rules():
        lines.append(f"    #{rule.index} {rule.describe_test()} -> {rule.action}"
                     + (f" (planned with R <= {format_time(bounds[rule.action])})" if rule.action in bounds else ""))
    loop = result.plan.schedule.loop
    if loop:
        lines.append("  loop: [" + ", ".join(str(i) for i in loop) + f"], test time {format_time(result.plan.schedule.test_time)}")
    return "\n".join(lines)
