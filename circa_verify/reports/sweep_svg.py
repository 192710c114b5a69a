"""A sweep drawn as SVG with matplotlib (issue 16, item 4).

One parameter: the margin (tightest preemption slack, SEMANTICS.md
section 4) against the value, each point marked by its verdict, and the
boundary where the verdict changes drawn as a dashed line between the two
points on either side. Two parameters: a grid of cells coloured by verdict,
the margin written in each verified cell, the boundary drawn between
neighbouring cells whose verdicts differ. Axes in seconds, a legend.
Renders a :class:`~circa_verify.studies.SweepReport`; computes nothing.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

from ..language.errors import InputError
from ..language.times import format_time
from ..margins.parameters import parameter_label
from ..studies import SweepReport
from ..studies.grid import Axis

__all__ = ["write_sweep_svg", "check_drawable", "VERDICT_COLOURS"]

#: The colour of each verdict, in the picture and its legend.
VERDICT_COLOURS = {"verified": "#2e7d32", "violation": "#c62828", "bad input": "#9e9e9e",
                   "internal error": "#6a1b9a"}


def check_drawable(axes: Sequence[Axis]) -> None:
    """``--svg`` draws one or two parameters; more is bad input (before any point runs)."""
    if len(axes) > 2:
        raise InputError(f"--svg draws a study of one or two parameters, not {len(axes)}",
                         hint="leave out --svg, or vary at most two parameters")


def _axis_label(selector: str) -> str:
    kind, _, rest = selector.partition("(")
    return f"{parameter_label(kind, rest.rstrip(')') or None)} (s)"


def _figure():
    from matplotlib.figure import Figure  # deferred: startup time (matplotlib loads in about a second)

    return Figure(figsize=(8, 5), layout="constrained")


def _one_parameter(report: SweepReport, figure) -> None:
    from matplotlib.lines import Line2D  # deferred: startup time

    ax = figure.add_subplot()
    xs = [float(p.values[0]) for p in report.points]
    verified = [(x, float(p.margin)) for x, p in zip(xs, report.points) if p.verdict == "verified" and p.margin is not None]
    if verified:
        ax.plot(*zip(*verified), color=VERDICT_COLOURS["verified"], linewidth=1, zorder=1)
    for verdict, colour in VERDICT_COLOURS.items():
        chosen = [(x, float(p.margin) if p.margin is not None else 0.0)
                  for x, p in zip(xs, report.points) if p.verdict == verdict]
        if chosen:
            ax.scatter(*zip(*chosen), color=colour, marker="o" if verdict == "verified" else "x", zorder=2,
                       label=verdict)
    changes = [(a, b) for a, b in zip(report.points, report.points[1:]) if a.verdict != b.verdict]
    for a, b in changes:
        ax.axvline(float(a.values[0] + b.values[0]) / 2, color="black", linestyle="--", linewidth=1)
    if changes:
        ax.legend(handles=ax.get_legend_handles_labels()[0]
                  + [Line2D([], [], color="black", linestyle="--", label="verdict boundary")])
    else:
        ax.legend()
    ax.set_xlabel(_axis_label(report.selectors[0]))
    ax.set_ylabel("margin: tightest preemption slack (s); 0 where not verified")
    ax.grid(True, alpha=0.3)


def _two_parameters(report: SweepReport, figure) -> None:
    from matplotlib.patches import Patch  # deferred: startup time

    ax = figure.add_subplot()
    xs = sorted({p.values[0] for p in report.points})
    ys = sorted({p.values[1] for p in report.points})
    cells = {(xs.index(p.values[0]), ys.index(p.values[1])): p for p in report.points}
    for (i, j), point in cells.items():
        ax.add_patch(_cell(i, j, VERDICT_COLOURS[point.verdict]))
        if point.margin is not None:
            ax.text(i, j, format_time(point.margin), ha="center", va="center", fontsize=7, color="white")
    for (i, j), point in cells.items():   # the boundary: between neighbours whose verdicts differ
        right, up = cells.get((i + 1, j)), cells.get((i, j + 1))
        if right is not None and right.verdict != point.verdict:
            ax.plot([i + 0.5, i + 0.5], [j - 0.5, j + 0.5], color="black", linewidth=2.5)
        if up is not None and up.verdict != point.verdict:
            ax.plot([i - 0.5, i + 0.5], [j + 0.5, j + 0.5], color="black", linewidth=2.5)
    ax.set_xlim(-0.5, len(xs) - 0.5)
    ax.set_ylim(-0.5, len(ys) - 0.5)
    ax.set_xticks(range(len(xs)), [format_time(v) for v in xs], rotation=45 if len(xs) > 8 else 0)
    ax.set_yticks(range(len(ys)), [format_time(v) for v in ys])
    ax.set_xlabel(_axis_label(report.selectors[0]))
    ax.set_ylabel(_axis_label(report.selectors[1]))
    present = [v for v in VERDICT_COLOURS if report.count(v)]
    ax.legend(handles=[Patch(color=VERDICT_COLOURS[v], label=v) for v in present]
              + [Patch(facecolor="none", edgecolor="black", label="verdict boundary")],
              loc="upper left", bbox_to_anchor=(1.01, 1))


def _cell(i: int, j: int, colour: str):
    from matplotlib.patches import Rectangle  # deferred: startup time

    return Rectangle((i - 0.5, j - 0.5), 1, 1, facecolor=colour, edgecolor="white")


def write_sweep_svg(report: SweepReport, path: str) -> None:
    """Draw ``report`` (one or two parameters) into the SVG file ``path``."""
    if len(report.selectors) not in (1, 2):
        raise InputError(f"--svg draws a study of one or two parameters, not {len(report.selectors)}")
    figure = _figure()
    (_one_parameter if len(report.selectors) == 1 else _two_parameters)(report, figure)
    figure.suptitle(f"sweep of {report.plan} ({report.engine} engine): {len(report.points)} points")
    from matplotlib import rc_context  # deferred: startup time

    with rc_context({"svg.fonttype": "none", "svg.hashsalt": "circa-verify"}):   # text as text: searchable
        figure.savefig(path, format="svg", metadata={"Date": None})
