"""A counterexample as a picture: an SVG timeline of which clocks run when.

SEMANTICS.md section 1 (transition clocks) and section 2 (episodes and the
response bound ``R``). One lane per transition clock (drawn while the
transition is enabled, restarting where it fires, with its MIN-DELAY and
MAX-DELAY marked), one lane per rule's episodes (with ``R`` marked), one lane
for a pending ghost; the steps as numbered vertical lines; the deadline that
was crossed in red. Hand-written SVG: no dependency. Coordinates are floats,
but every label is the exact time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from html import escape

from ..semantics.bounds import response_bounds
from ..language.model import Plan
from ..results import Trace
from ..language.times import format_time
from ..semantics.world import State, World

__all__ = ["Lane", "Timeline", "build_timeline", "render_timeline_svg"]

RED = "#d62728"


@dataclass
class Lane:
    """One row of the picture: labelled intervals and marks."""

    label: str
    kind: str                                   # clock | episode | ghost
    bars: list[tuple[Fraction, Fraction]] = field(default_factory=list)
    marks: list[tuple[Fraction, str, bool]] = field(default_factory=list)   # (time, label, red)
    fires: list[Fraction] = field(default_factory=list)
    red_bars: list[tuple[Fraction, Fraction]] = field(default_factory=list)


@dataclass
class Timeline:
    """The timeline of a trace: step times, lanes, and whether times are exact
    (zone engine, simulator) or step indices (a trace without delays)."""

    times: list[Fraction]
    labels: list[str]
    lanes: list[Lane]
    exact: bool
    end: Fraction
    reason: str


def _fill_lane(lane: Lane, times: list[Fraction], end: Fraction, active: list[bool],
               ends_here: list[bool]) -> list[Fraction]:
    """Add to ``lane`` a bar for each stretch of steps where ``active`` holds,
    closed early by a step where ``ends_here`` (the transition fired, the
    action acted; each such step is also a firing), the last bar running to
    ``end``. Returns the time each bar starts."""
    starts: list[Fraction] = []
    start: Fraction | None = None
    for now, is_active, ends in zip(times, active, ends_here):
        if start is not None and (ends or not is_active):
            lane.bars.append((start, now))
            start = None
        if ends:
            lane.fires.append(now)
        if is_active and start is None:
            start = now
            starts.append(now)
    if start is not None:
        lane.bars.append((start, end))
    return starts


def build_timeline(trace: Trace, plan: Plan) -> Timeline:
    """Replay ``trace`` over explicit states and collect the lanes."""
    world = World(plan.domain, plan.rules or ())
    bounds = response_bounds(plan) if plan.rules else ()
    exact = all(step.delay is not None for step in trace.steps)
    times = [Fraction(0)]
    for k, step in enumerate(trace.steps):
        times.append(times[-1] + (step.delay if exact and step.delay is not None else Fraction(0 if exact else 1)))
    end = times[-1] if times[-1] > 0 else Fraction(1)

    def encode(pairs) -> State:
        values = dict(pairs)
        return world.encode({name: values[name] for name in world.names})

    states: list[State | None] = [encode(trace.initial)]
    for step in trace.steps:
        states.append(None if step.state is None else encode(step.state))

    lanes: list[Lane] = []
    failing = trace.reason.transition if trace.reason.kind in ("deadline", "missed-preemption", "failure-outcome") else None
    for t in plan.domain.nonvolitional:
        lane = Lane(f"{t.name} ({t.kind})", "clock")
        enabled = [state is not None and world.enabled(t, state) for state in states]
        fired = [k > 0 and trace.steps[k - 1].transition == t.name for k in range(len(states))]
        starts = _fill_lane(lane, times, end, enabled, fired)
        for now in starts:
            if exact and t.dmin > 0:
                lane.marks.append((now + t.dmin, f"MIN {format_time(t.dmin)}", False))
            if exact and t.dmax is not None:
                lane.marks.append((now + t.dmax, f"MAX {format_time(t.dmax)}", False))
        if not lane.bars:
            continue
        if failing == t.name and lane.bars:
            clock_start, clock_end = lane.bars[-1]
            if exact and t.dmin > 0:
                deadline = clock_start + t.dmin
                lane.marks = [m for m in lane.marks if m[0] != deadline] + [(deadline, f"deadline {format_time(t.dmin)}", True)]
                if deadline <= clock_end:
                    lane.red_bars.append((deadline, clock_end))
            else:
                lane.red_bars.append((clock_start, clock_end))
        lanes.append(lane)

    for index, rule in enumerate(plan.rules or ()):
        lane = Lane(f"rule {index}: {rule.action}", "episode")
        applies = [state is not None and world.rule_of(state) == index for state in states]
        acted = [k > 0 and trace.steps[k - 1].kind == "action" and trace.steps[k - 1].transition == rule.action
                 for k in range(len(states))]
        _fill_lane(lane, times, end, applies, acted)
        if not lane.bars:
            continue
        if exact:
            bound = bounds[index]
            for begin, finish in lane.bars:
                over = begin + bound < finish or (begin + bound == finish and trace.reason.kind == "deadline"
                                                  and index in trace.reason.rules)
                lane.marks.append((begin + bound, f"R {format_time(bound)}", over))
                if begin + bound < finish:
                    lane.red_bars.append((begin + bound, finish))
        lanes.append(lane)

    ghost_lane = Lane("pending ghost", "ghost")
    start = None
    for k, step in enumerate(trace.steps, 1):
        if step.ghost and start is None and step.kind != "ghost":
            start = times[k]
        if step.kind == "ghost":
            if start is None:
                start = times[k - 1]
            ghost_lane.bars.append((start, times[k]))
            ghost_lane.fires.append(times[k])
            if step.state is None:
                ghost_lane.red_bars.append((times[k], times[k]))
            start = None
    if start is not None:
        ghost_lane.bars.append((start, end))
    if ghost_lane.bars:
        lanes.append(ghost_lane)

    for lane in lanes:
        _prune_marks(lane)
    labels = [f"{k}. {step.transition}" for k, step in enumerate(trace.steps, 1)]
    return Timeline(times=times, labels=labels, lanes=lanes, exact=exact, end=end, reason=trace.reason.message)


def _prune_marks(lane: Lane) -> None:
    """Keep the marks a clock or episode reached, and those of the last bar
    (where the run ends: how close it came)."""
    if not lane.bars:
        return
    last_begin = lane.bars[-1][0]
    lane.marks = [m for m in lane.marks
                  if m[2] or m[0] >= last_begin or any(b <= m[0] <= f for b, f in lane.bars)]


def _nice_step(span: float) -> float:
    raw = span / 8 if span > 0 else 1.0
    magnitude = 10 ** len(str(int(raw))) / 10 if raw >= 1 else 1.0
    while magnitude > raw:
        magnitude /= 10
    for factor in (1, 2, 5, 10):
        if magnitude * factor >= raw:
            return magnitude * factor
    return magnitude * 10


def render_timeline_svg(trace: Trace, plan: Plan) -> str:
    """The timeline of a counterexample as a standalone SVG document."""
    timeline = build_timeline(trace, plan)
    left, right, top, lane_h = 230, 40, 70, 30
    plot_w = 720
    entries = [f"{k}. {step.transition}" + (f" @ {format_time(timeline.times[k])}" if timeline.exact else "")
               for k, step in enumerate(trace.steps, 1)]
    legend_lines: list[str] = []
    for entry in entries:
        if legend_lines and len(legend_lines[-1]) + len(entry) + 2 <= 150:
            legend_lines[-1] += "; " + entry
        else:
            legend_lines.append(entry)
    height = top + lane_h * len(timeline.lanes) + 60 + 14 * len(legend_lines) + 20
    width = left + plot_w + right
    end = float(timeline.end) * 1.08 if timeline.exact else float(timeline.end) + 0.5

    def x(value: Fraction | float) -> float:
        return left + plot_w * float(value) / end

    out: list[str] = []
    out.append(f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
               f'viewBox="0 0 {width} {height}" font-family="Helvetica, Arial, sans-serif" font-size="12">')
    out.append(f"<title>{escape(trace.engine)} counterexample for {escape(plan.path)}</title>")
    out.append(f'<rect x="0" y="0" width="{width}" height="{height}" fill="white"/>')
    out.append(f'<text x="10" y="22" font-size="15" font-weight="bold">{escape(plan.path)}: counterexample '
               f'({escape(trace.engine)} engine)</text>')
    out.append(f'<text x="10" y="42" fill="{RED}">{escape(timeline.reason)}</text>')
    axis_y = top + lane_h * len(timeline.lanes) + 10
    # lanes
    for row, lane in enumerate(timeline.lanes):
        y = top + row * lane_h
        if row % 2 == 0:
            out.append(f'<rect x="0" y="{y}" width="{width}" height="{lane_h}" fill="#f4f4f4"/>')
        out.append(f'<text x="10" y="{y + lane_h * 0.65:.1f}">{escape(lane.label)}</text>')
        color = {"clock": "#1f77b4", "episode": "#2ca02c", "ghost": "#9467bd"}[lane.kind]
        for begin, finish in lane.bars:
            out.append(f'<rect x="{x(begin):.1f}" y="{y + 8}" width="{max(1.0, x(finish) - x(begin)):.1f}" '
                       f'height="{lane_h - 16}" fill="{color}" fill-opacity="0.55">'
                       f'<title>{escape(lane.label)}: {escape(format_time(begin))} to {escape(format_time(finish))}</title></rect>')
        for begin, finish in lane.red_bars:
            out.append(f'<rect x="{x(begin):.1f}" y="{y + 8}" width="{max(2.0, x(finish) - x(begin)):.1f}" '
                       f'height="{lane_h - 16}" fill="{RED}"/>')
        for when in lane.fires:
            out.append(f'<circle cx="{x(when):.1f}" cy="{y + lane_h / 2}" r="4" fill="black"/>')
        for when, text, red in lane.marks:
            if float(when) > end:
                continue
            stroke = RED if red else "#555555"
            out.append(f'<line x1="{x(when):.1f}" y1="{y + 3}" x2="{x(when):.1f}" y2="{y + lane_h - 3}" '
                       f'stroke="{stroke}" stroke-width="{2.5 if red else 1.2}"/>')
            out.append(f'<text x="{x(when) + 3:.1f}" y="{y + 10}" font-size="9" fill="{stroke}">{escape(text)}</text>')
    # steps
    for k, when in enumerate(timeline.times[1:], 1):
        step = trace.steps[k - 1]
        stroke = RED if step.state is None else "#888888"
        out.append(f'<line x1="{x(when):.1f}" y1="{top - 6}" x2="{x(when):.1f}" y2="{axis_y}" stroke="{stroke}" '
                   f'stroke-dasharray="3,3"><title>{escape(timeline.labels[k - 1])}</title></line>')
        out.append(f'<text x="{x(when):.1f}" y="{top - 10}" font-size="10" text-anchor="middle" fill="{stroke}">{k}</text>')
    # axis
    out.append(f'<line x1="{left}" y1="{axis_y}" x2="{left + plot_w}" y2="{axis_y}" stroke="black"/>')
    if timeline.exact:
        step_size = _nice_step(end)
        value = 0.0
        while value <= end + 1e-12:
            out.append(f'<line x1="{x(value):.1f}" y1="{axis_y}" x2="{x(value):.1f}" y2="{axis_y + 5}" stroke="black"/>')
            label = format_time(Fraction(str(round(value, 9))).limit_denominator(10**9))
            out.append(f'<text x="{x(value):.1f}" y="{axis_y + 18}" text-anchor="middle" font-size="10">{escape(label)}</text>')
            value += step_size
        out.append(f'<text x="{left + plot_w}" y="{axis_y + 34}" text-anchor="end" font-size="10">time</text>')
    else:
        out.append(f'<text x="{left + plot_w}" y="{axis_y + 18}" text-anchor="end" font-size="10">'
                   f'step (this engine gives no delays)</text>')
    for row, line in enumerate(legend_lines):
        out.append(f'<text x="10" y="{axis_y + 52 + 14 * row}" font-size="10">{escape(line)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"
