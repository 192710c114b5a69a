"""The pieces of the HTML report: the page, tables, runs as step tables,
the timeline figure and located errors (issue 14, item 4).

Renderers only (STYLE.md, habit 1): they lay out what a verdict, a trace or
an :class:`~circa_verify.language.errors.InputError` holds. Every colour on
the page is paired with a word (``VERIFIED``, ``VIOLATION``, ``FAILURE``),
every table has a caption and header cells with ``scope``, every picture an
accessible name; the style sheet is inline and there is no script, so the
page reads the same from a CI artifact opened without a network.
"""

from __future__ import annotations

import re
from html import escape
from typing import Sequence

from ..language.errors import InputError
from ..language.model import Plan
from ..language.times import format_time
from ..results import Trace, TraceStep
from .text import reason_title
from .timeline import render_timeline_svg

__all__ = ["CSS", "page", "table", "run_table", "why_paragraph", "timeline_figure", "error_block", "verdict_badge", "badge",
           "MAX_STEPS_SHOWN"]

#: a run longer than this shows its first and last steps, saying what it leaves out (JSON has them all)
MAX_STEPS_SHOWN = 200

# Colours: text on white of at least 4.5:1 (WCAG AA); each badge also says its word.
CSS = """
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; color: #1b1b1b;
       background: #ffffff; margin: 1.5rem auto; max-width: 78rem; padding: 0 1rem; line-height: 1.45; }
h1 { font-size: 1.6rem; margin-bottom: .2rem; }
h2 { font-size: 1.3rem; margin-top: 2.2rem; border-top: 2px solid #d0d0d0; padding-top: .8rem; }
h3 { font-size: 1.08rem; margin-top: 1.4rem; }
table { border-collapse: collapse; margin: .5rem 0 1rem; font-size: .92rem; }
caption { text-align: left; font-weight: 600; padding: .2rem 0; color: #333333; }
th, td { border: 1px solid #b8b8b8; padding: .25rem .5rem; text-align: left; vertical-align: top; }
thead th { background: #eef0f3; }
tbody th { background: #f7f7f8; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.failure td, tr.failure th { background: #fdecea; }
code, pre, .mono { font-family: ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: .88rem; }
pre { background: #f6f8fa; border: 1px solid #d0d7de; padding: .6rem .8rem; overflow-x: auto; white-space: pre; }
.badge { display: inline-block; padding: .05rem .45rem; border-radius: .3rem; font-weight: 700;
         border: 1px solid currentColor; white-space: nowrap; }
.verified { color: #116329; background: #e6f4ea; }
.violation { color: #a40e26; background: #fdecea; }
.bad-input { color: #7a4100; background: #fff4e0; }
.no-plan { color: #6e2594; background: #f5ecfb; }
.stopped { color: #3b4450; background: #eceff3; }
.why { border-left: 4px solid #a40e26; padding: .3rem .7rem; background: #fdf5f4; }
.note { color: #444444; }
.nowrap { white-space: nowrap; }
figure { margin: .6rem 0 1rem; overflow-x: auto; }
figure svg { max-width: 100%; height: auto; }
figcaption { font-size: .9rem; color: #333333; margin-bottom: .3rem; }
dl.facts { display: grid; grid-template-columns: max-content 1fr; gap: .15rem 1rem; }
dl.facts dt { font-weight: 600; }
dl.facts dd { margin: 0; }
a { color: #0550ae; }
@media print {
  body { max-width: none; margin: 0; font-size: 10pt; }
  h2 { break-before: auto; }
  figure, table, pre { break-inside: avoid; }
  pre, figure { overflow: visible; }
  a { color: inherit; text-decoration: none; }
}
"""

#: How each outcome is shown: (CSS class, the word beside the colour).
_BADGES = {
    "verified": ("verified", "\u2713 VERIFIED"),
    "violation": ("violation", "\u2717 VIOLATION"),
    "below margin": ("violation", "\u2717 VERIFIED, BELOW --min-margin"),
    "bad input": ("bad-input", "! BAD INPUT"),
    "no plan": ("no-plan", "\u2717 NO PLAN FOUND"),
    "resource limit": ("stopped", "\u25a0 STOPPED AT A RESOURCE LIMIT"),
    "failure seen": ("violation", "\u2717 FAILURE SEEN"),
    "no failure seen": ("verified", "\u2713 NO FAILURE SEEN"),
}


def badge(css: str, word: str) -> str:
    """A coloured badge (``css`` one of the outcome classes) that says ``word``."""
    return f'<span class="badge {css}">{escape(word)}</span>'


def verdict_badge(outcome: str) -> str:
    """The outcome as a coloured badge that also says it in words."""
    return badge(*_BADGES[outcome])


def page(title: str, body: Sequence[str]) -> str:
    """A whole HTML5 document: language, title, inline style, no script."""
    return "\n".join(["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
                      '<meta name="viewport" content="width=device-width, initial-scale=1">',
                      f"<title>{escape(title)}</title>", "<style>" + CSS + "</style>", "</head>", "<body>",
                      *body, "</body>", "</html>"]) + "\n"


def table(caption: str, headers: Sequence[str], rows: Sequence[Sequence[str]], *, row_header: bool = False,
          row_classes: Sequence[str] | None = None, numeric: Sequence[int] = ()) -> str:
    """A table with a caption and ``scope``-d header cells. Cells are HTML
    already (escape text before); with ``row_header`` the first cell of a
    row is its header."""
    out = ["<table>", f"<caption>{escape(caption)}</caption>", "<thead><tr>"]
    out.extend(f'<th scope="col">{escape(h)}</th>' for h in headers)
    out.append("</tr></thead>")
    out.append("<tbody>")
    for k, row in enumerate(rows):
        css = row_classes[k] if row_classes else ""
        cells = []
        for c, cell in enumerate(row):
            if c == 0 and row_header:
                cells.append(f'<th scope="row">{cell}</th>')
            else:
                cells.append(f'<td class="num">{cell}</td>' if c in numeric else f"<td>{cell}</td>")
        out.append((f'<tr class="{css}">' if css else "<tr>") + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def _rule_text(plan: Plan | None, rule: int | None) -> str:
    if rule is None:
        return "no rule applies"
    rules = (plan.rules or ()) if plan is not None else ()
    return f"rule {rule}: {rules[rule].action}" if rule < len(rules) else f"rule {rule}"


def _timing(step: TraceStep) -> str:
    bounds = f"[{format_time(step.dmin) if step.dmin is not None else '0 s'}, {format_time(step.dmax)}]"
    if step.delay is not None:
        return (f'<span class="nowrap">after {escape(format_time(step.delay))}</span><br>'
                f'<span class="note nowrap">bounds {escape(bounds)}</span>')
    return f'<span class="nowrap">in {escape(bounds)}</span>'


def run_table(plan: Plan | None, initial: Sequence[tuple[str, str]], initial_rule: int | None,
              steps: Sequence[TraceStep], caption: str) -> str:
    """A run as a table: step 0 the initial state, then each step's delay
    (or its bounds), transition, kind, changes, the rule after it and, when
    the engine gave them, the dwell charged there and why. The step into
    FAILURE is marked in words. Runs over :data:`MAX_STEPS_SHOWN` steps show
    their beginning and end and say how many steps are left out."""
    dwell = any(step.dwell is not None for step in steps)
    headers = ["step", "delay", "transition", "kind", "changes", "rule after"] + (["dwell"] if dwell else []) + ["note"]
    initial_text = ", ".join(f"{f}={v}" for f, v in initial)
    rows = [["0", "", "(initial state)", "", escape(initial_text), escape(_rule_text(plan, initial_rule))]
            + ([""] if dwell else []) + [""]]
    classes = [""]
    shown = list(enumerate(steps, 1))
    if len(steps) > MAX_STEPS_SHOWN:
        head, tail = MAX_STEPS_SHOWN * 3 // 4, MAX_STEPS_SHOWN // 4
        shown = shown[:head] + [(0, None)] + shown[-tail:]   # type: ignore[list-item]
    for number, step in shown:
        if step is None:
            rows.append(["\u2026", "", f"{len(steps) - MAX_STEPS_SHOWN} steps left out here "
                         "(--format json lists every step)", "", "", ""] + ([""] if dwell else []) + [""])
            classes.append("")
            continue
        if step.state is None:
            changes, context = "<strong>\u2192 FAILURE</strong>", ""
            classes.append("failure")
        else:
            changes = escape(", ".join(f"{f}: {old} \u2192 {new}" for f, old, new in step.changed) or "nothing changes")
            context = escape(_rule_text(plan, step.rule)) + (f"; ghost pending: {escape(step.ghost)}" if step.ghost else "")
            classes.append("")
        row = [str(number), _timing(step), f"<code>{escape(step.transition)}</code>", escape(step.kind), changes, context]
        if dwell:
            row.append("" if step.dwell is None else escape(format_time(step.dwell))
                       + (f'<br><span class="note">{escape(step.dwell_source)}</span>' if step.dwell_source else ""))
        row.append(escape(step.note) if step.note and step.note not in ("failure-outcome", "inappropriate") else "")
        rows.append(row)
    return table(caption, headers, rows, row_header=True, row_classes=classes)


def why_paragraph(trace: Trace) -> str:
    """The reason the run is a failure, as the text report words it."""
    return (f'<p class="why"><strong>Why: {escape(reason_title(trace.reason.kind))}:</strong> '
            f"{escape(trace.reason.message)}</p>")


_XMLNS = re.compile(r'\s+xmlns="[^"]*"')


def timeline_figure(trace: Trace, plan: Plan, ident: str) -> str:
    """The counterexample's timeline (:func:`render_timeline_svg`) inline,
    with a caption and an accessible name. The namespace attribute goes:
    HTML parses inline SVG without it."""
    svg = _XMLNS.sub("", render_timeline_svg(trace, plan), count=1).strip()
    svg = svg.replace("<svg ", f'<svg role="img" aria-labelledby="{ident}-title" ', 1)
    svg = svg.replace("<title>", f'<title id="{ident}-title">', 1)
    what = "seconds on the axis (exact delays)" if all(s.delay is not None for s in trace.steps) else \
        "steps on the axis (this engine gives no delays)"
    return (f"<figure>\n<figcaption>Timeline: one lane per transition clock (while enabled) and per rule's "
            f"episodes, the steps as numbered dashed lines, the crossed deadline in red and labelled; {what}."
            f"</figcaption>\n{svg}\n</figure>")


def error_block(error: InputError) -> str:
    """A located bad-input error: where, what, the source line with its
    caret, and the hint (the did-you-mean), as the command prints it."""
    facts = []
    if error.location is not None:
        facts.append(("where", f"<code>{escape(str(error.location))}</code>"))
    facts.append(("error", escape(error.message)))
    if error.hint:
        facts.append(("hint", escape(error.hint)))
    rows = "".join(f"<dt>{name}</dt><dd>{value}</dd>" for name, value in facts)
    return (f'<dl class="facts">{rows}</dl>\n'
            f'<pre aria-label="the error as the command prints it">{escape(error.render())}</pre>')
