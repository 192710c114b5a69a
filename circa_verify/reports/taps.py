"""The compiled TAPs as the seed's Fig. 3 prints them, and as a plan file.

Seed, "CIRCA" (Fig. 3); INTERFACE.md section 2 (the plan file). Renders a
:class:`~circa_verify.synthesis.taps.TapReport`: each TAP's tests, action,
Max-per and Runtime (microseconds, readable units beside), the loop, the
preemptions relied on and the re-verification. Nothing here computes: the
figures are the TAP compiler's.
"""

from __future__ import annotations

from ..language.planwriter import plan_text
from ..language.times import format_time, format_us
from ..language.model import Literal
from ..synthesis.taps import TapReport, tap_plan

__all__ = ["render_taps", "tap_plan_text", "write_tap_plan"]


def _paper_literal(lit: Literal) -> str:
    name = lit.feature.upper().replace("-", "_")

    def value(v: str) -> str:
        return v.upper().replace("-", "_")

    shown = lit.written or tuple(sorted(lit.allowed))
    text = f"({name} {value(shown[0])})" if len(shown) == 1 else \
        f"({name} (ONE-OF {' '.join(value(v) for v in shown)}))"
    return f"(NOT {text})" if lit.negated else text


def _paper_test(test: tuple[tuple[Literal, ...], ...], indent: int) -> str:
    def cube_text(cube: tuple[Literal, ...], column: int) -> str:
        if not cube:
            return "T"
        if len(cube) == 1:
            return _paper_literal(cube[0])
        pad = "\n" + " " * (column + 5)
        return "(AND " + pad.join(_paper_literal(lit) for lit in cube) + ")"

    if len(test) == 1:
        return cube_text(test[0], indent)
    pad = "\n" + " " * (indent + 4)
    return "(OR " + pad.join(cube_text(c, indent + 4) for c in test) + ")"


def render_taps(report: TapReport) -> str:
    """The TAPs as the seed's Fig. 3 prints them (times in microseconds,
    readable units beside), then the loop and the check."""
    lines: list[str] = []
    if report.problem and not report.taps:
        lines.append(f"{report.plan.path}: {report.problem}")
        for note in report.notes:
            lines.append(f"  note: {note}")
        return "\n".join(lines)
    for tap in report.taps:
        lines.append(f"#<TAP {tap.index}>")
        lines.append(f"  Tests : {_paper_test(tap.test, len('  Tests : '))}")
        lines.append(f"  Acts  : {tap.action.replace('-', '_')}")
        if tap.max_per is None:
            lines.append("  Max-per : none (no preemption depends on it)")
        else:
            lines.append(f"  Max-per : {format_us(tap.max_per):<10} ({format_time(tap.max_per)})")
        lines.append(f"  Runtime : {format_us(tap.runtime):<10} ({format_time(tap.runtime)})")
        lines.append("")
    result = report.schedule
    if result is not None and result.schedulable:
        total = sum(report.taps[j].runtime for j in result.loop)
        lines.append(f"Loop : {' '.join(str(j) for j in result.loop)}")
        positions = f"{len(result.loop)} position" + ("" if len(result.loop) == 1 else "s")
        lines.append(f"  {positions}, {format_time(total)} per turn, density "
                     f"{float(result.density):.4f}, found by {result.method}")
        for tap in report.taps:
            bound = "no Max-per" if tap.max_per is None else f"Max-per {format_time(tap.max_per)}"
            lines.append(f"  TAP {tap.index}: longest separation {format_time(tap.separation)} ({bound}), "
                         f"R = {format_time(tap.response)}")
    elif result is not None:
        lines.append("Loop : none")
        lines.extend("  " + line for line in result.explanation.splitlines())
    lines.append(f"Max-per objective: {report.objective}")
    binding = [q for q in report.inequalities]
    if binding:
        lines.append(f"Preemptions relied on ({len(binding)} path inequalities), for example:")
        actions = [tap.action for tap in report.taps]
        for q in binding[:6]:
            lines.append(f"  {q.describe(actions)}")
    for note in report.notes:
        lines.append(f"Note: {note}")
    if report.compiled_verdict is not None:
        state = "verified" if report.compiled_verdict.verified else "NOT verified"
        lines.append(f"Compiled plan re-verified by the latency engine: {state} "
                     f"({report.reachable_states} reachable states)")
    if report.problem:
        lines.append(f"Problem: {report.problem}")
    return "\n".join(lines)


# -- writing the plan back ---------------------------------------------------------------------------

def _header(report: TapReport) -> list[str]:
    lines = [f"TAPs compiled by circa-verify from {report.plan.path} (seed Fig. 3): tests minimized on the",
             f"{report.reachable_states} reachable states; the loop meets every Max-per.", ""]
    for tap in report.taps:
        max_per = "none needed" if tap.max_per is None else f"{format_us(tap.max_per)} us ({format_time(tap.max_per)})"
        lines.append(f"TAP {tap.index}: {tap.action}: Max-per {max_per}, Runtime {format_us(tap.runtime)} us "
                     f"({format_time(tap.runtime)})")
    return lines


def tap_plan_text(report: TapReport, path: str) -> str:
    """The text of :func:`tap_plan`, to be written at ``path``."""
    plan = tap_plan(report)
    return plan_text(plan, path, header=_header(report))


def write_tap_plan(report: TapReport, path: str) -> None:
    """Write the compiled tests, the loop and the schedule as a plan file
    that ``circa-verify`` verifies."""
    text = tap_plan_text(report, path)
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(text)
