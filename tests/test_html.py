"""The HTML report (issue 14, item 4), read the way a person reads it.

Pages of the project's own cases (every plan of ``tests/cases`` in one
``verify`` run, the bad inputs and the violations among them, under the
latency and the zone engine; a ``simulate`` run) are opened in a real
headless Chromium (:mod:`headless`): the page renders (a screenshot of the
expected size that is not blank), and its laid-out text holds what the
engines said (each plan's verdict word, the "why" sentence, every step's
transition, the located error with its caret). Each page is also checked
as text: well-formed (every tag closed, ids unique, every reference to an
id resolved), self-contained (no http(s) reference, no script, no external
file). The expectations come from the engines, run here on their own, never
from a table of verdicts.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import io
import os
import re
from fractions import Fraction
from html import escape
from html.parser import HTMLParser
from pathlib import Path

import pytest

from casebook import copy_cases
from circa_verify import api
from circa_verify.cli import main
from circa_verify.language.errors import InputError
from circa_verify.language.times import format_time
from circa_verify.reports.goals import goal_heading
from circa_verify.reports.html import PlanRun, render_html_report, render_margin_html
from circa_verify.reports.html_parts import MAX_STEPS_SHOWN
from circa_verify.results import Margin, MarginReport, Slack
import headless
from headless import decode_png, pixel_facts, render

VOID = {"meta", "br", "hr", "img", "input", "link", "col", "area", "base", "wbr", "source", "track", "embed"}
WIDTH, HEIGHT = 1200, 900


class _Checker(HTMLParser):
    """Every element closed in order, ids unique, and what the page refers to."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.stack: list[tuple[str, tuple[int, int]]] = []
        self.problems: list[str] = []
        self.ids: list[str] = []
        self.references: list[str] = []
        self.tags: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self._attributes(tag, attrs)
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))

    def handle_startendtag(self, tag, attrs):
        self.tags.append(tag)
        self._attributes(tag, attrs)

    def _attributes(self, tag, attrs):
        values = dict(attrs)
        if "id" in values:
            self.ids.append(values["id"])
        for name in ("aria-labelledby", "aria-describedby"):
            if name in values:
                self.references.extend(values[name].split())
        href = values.get("href")
        if href is not None:
            if not href.startswith("#"):
                self.problems.append(f"<{tag}> links outside the page: {href}")
            self.references.append(href[1:])
        for value in re.findall(r"url\(#([^)]+)\)", " ".join(v or "" for v in values.values())):
            self.references.append(value)
        if "src" in values:
            self.problems.append(f"<{tag}> loads {values['src']}")

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack:
            self.problems.append(f"</{tag}> at {self.getpos()} closes nothing")
            return
        open_tag, where = self.stack.pop()
        if open_tag != tag:
            self.problems.append(f"<{open_tag}> opened at {where} is closed by </{tag}> at {self.getpos()}")


def check_page_text(text: str) -> _Checker:
    """The page as a file: well-formed, self-contained, one language."""
    checker = _Checker()
    checker.feed(text)
    checker.close()
    assert text.startswith("<!DOCTYPE html>\n<html lang=\"en\">")
    assert not checker.problems, checker.problems[:5]
    assert not checker.stack, f"never closed: {checker.stack[:5]}"
    duplicates = sorted({i for i in checker.ids if checker.ids.count(i) > 1})
    assert not duplicates, f"ids used twice: {duplicates}"
    missing = sorted(set(checker.references) - set(checker.ids))
    assert not missing, f"references to ids the page lacks: {missing}"
    assert not re.search(r"https?:", text), "the page refers to the network"
    for tag in ("script", "link", "iframe", "img", "object"):
        assert tag not in checker.tags, f"the page has a <{tag}>"
    return checker


def check_rendered(page: Path, *, shots: str | None = None):
    """The page in Chromium: the screenshot is the size asked for and shows
    something; the layout is accessible; returns what the browser read."""
    shown = render(page, width=WIDTH, height=HEIGHT)
    width, height, bpp, rows = decode_png(shown.png)
    assert (width, height) == (WIDTH, HEIGHT)
    inked, colours = pixel_facts(rows, bpp)
    assert 0.02 < inked < 0.9, f"{inked:.1%} of the screenshot is not white"
    assert len(colours) > 20, "the screenshot has hardly any colours: nothing rendered"
    folder = shots or os.environ.get("CIRCA_HTML_SHOTS")
    if folder:
        Path(folder, page.stem + ".png").write_bytes(shown.png)
    layout = shown.layout
    assert layout["lang"] == "en" and layout["title"]
    assert layout["width"] <= WIDTH, "the page scrolls sideways"
    assert layout["captions"] == layout["tables"], "a table without a caption"
    for svg_width, svg_height, label in layout["svgs"]:
        assert svg_width > 100 and svg_height > 50 and label, "a picture that did not render, or has no name"
    levels = [int(h[1]) for h in layout["headings"]]
    assert levels[0] == 1 and all(b <= a + 1 for a, b in zip(levels, levels[1:])), "headings skip a level"
    for word, colour, background in layout["badges"]:
        assert re.search(r"[A-Z]{2,}", word), "a coloured badge without its word"
        assert _contrast(colour, background) >= 4.5, f"badge {word!r}: contrast {colour} on {background}"
    return shown, colours


def _contrast(foreground: str, background: str) -> float:
    """WCAG contrast ratio of two CSS ``rgb(...)`` colours."""
    def luminance(css: str) -> float:
        channels = [int(v) / 255 for v in re.findall(r"\d+", css)[:3]]
        linear = [c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4 for c in channels]
        return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]
    high, low = sorted((luminance(foreground), luminance(background)), reverse=True)
    return (high + 0.05) / (low + 0.05)


def run_cli(*words: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(words))
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """Every case, plus a plan for each bad domain (so its error is met on
    the way to a verdict)."""
    where = copy_cases(tmp_path_factory.mktemp("cases"))
    for domain in ("bad-syntax.circa", "bad-temporal.circa"):
        (where / f"plan-of-{Path(domain).stem}.yaml").write_text(
            f"domain: {domain}\ncontroller:\n  - when: {{light: T}}\n    do: switch-off\n")
    return where


def plans_of(folder: Path) -> list[str]:
    return sorted(str(p) for p in folder.glob("*.yaml") if p.name != "expected.yaml")


@pytest.mark.parametrize("engine", ["latency", "zone"])
def test_the_page_of_every_case_renders_and_says_what_the_engines_said(folder, tmp_path, engine):
    plans = plans_of(folder)
    page = tmp_path / f"cases-{engine}.html"
    code, stdout, stderr = run_cli("verify", *plans, "--engine", engine, "--no-cert", "--quiet", "--html", str(page))
    assert code == 2, "the bad inputs among the cases make the run exit 2"
    assert page.exists(), stderr
    text = page.read_text()
    check_page_text(text)
    shown, colours = check_rendered(page)
    read = shown.text
    headings = shown.layout["headings"]
    assert "H2 Summary" in headings
    bad = violations = 0
    for number, path in enumerate(plans, 1):
        name = path
        try:
            plan = api.load_plan(path)
        except InputError as error:
            bad += 1
            assert f"H2 {number}. {name} ! BAD INPUT" in headings
            assert str(error.location) in read, "the error's file:line:col"
            assert error.message in read
            assert "^" in read and (error.hint is None or error.hint in read)
            continue
        verdict = api.verify(plan, engine, evidence=False)
        word = "\u2713 VERIFIED" if verdict.verified else "\u2717 VIOLATION"
        assert f"H2 {number}. {name} {word}" in headings, (name, word)
        if verdict.trace is not None:
            violations += 1
            assert verdict.trace.reason.message in read, f"{name}: the why sentence"
            for step in verdict.trace.steps[:150]:
                assert step.transition in read
    assert bad == 3 and violations > 0, "the run holds bad inputs and violations"
    assert f"{len(plans)} plans:" in read
    # the badges are drawn in their colours (sampled from the screenshot of the summary)
    assert (253, 236, 234) in colours and (230, 244, 234) in colours


def test_the_latency_counterexample_is_drawn_on_the_plan_graph(folder, tmp_path):
    page = tmp_path / "ghost.html"
    code, _, _ = run_cli("verify", str(folder / "ghost.yaml"), "--no-cert", "--html", str(page))
    assert code == 1
    text = page.read_text()
    check_page_text(text)
    shown, _ = check_rendered(page)
    trace = api.verify(api.load_plan(str(folder / "ghost.yaml")), "latency", evidence=False).trace
    # every step of the run is an arc of the graph, labelled with its number
    for number, step in enumerate(trace.steps, 1):
        assert re.search(rf"\[step (\d+, )*{number}(, \d+)*\] {re.escape(step.transition)}", text), step
    assert ">FAILURE</text>" in text and "(on the counterexample)" in text
    assert "Counterexample" in shown.text and "Plan graph" in shown.text


def test_the_zone_engine_page_does_not_pretend_the_run_is_a_path_of_the_latency_graph(folder, tmp_path):
    page = tmp_path / "ghost-zone.html"
    run_cli("verify", str(folder / "ghost.yaml"), "--engine", "zone", "--no-cert", "--html", str(page))
    text = page.read_text()
    check_page_text(text)
    assert "[step" not in text and "latency pessimism" in text
    assert "after " in text, "the zone engine's exact delays"


def test_simulate_html_shows_the_summary_and_the_failing_runs(folder, tmp_path):
    page = tmp_path / "simulate.html"
    code, stdout, _ = run_cli("simulate", str(folder / "ghost.yaml"), "--runs", "40", "--seed", "3", "--html", str(page))
    assert code == 1 and "FAILURE SEEN in" in stdout
    check_page_text(page.read_text())
    shown, _ = check_rendered(page)
    report = api.simulate(api.load_plan(str(folder / "ghost.yaml")), runs=40, seed=3)
    assert report.traces, "the simulation keeps its failing runs"
    read = shown.text
    assert "FAILURE SEEN" in read and f"\n{report.failures}\n" in read.replace("\t", "\n")
    first = report.traces[0]
    assert f"Failing run {report.failing_runs[0]}" in read
    assert first.reason.message in read
    for step in first.steps:
        assert step.transition in read
    assert len(shown.layout["svgs"]) == len(report.traces), "a timeline per failing run"


def test_simulate_html_of_a_plan_that_never_fails(folder, tmp_path):
    page = tmp_path / "quiet.html"
    code, _, _ = run_cli("simulate", str(folder / "two-taps.yaml"), "--runs", "20", "--html", str(page))
    assert code == 0
    text = page.read_text()
    check_page_text(text)
    assert "NO FAILURE SEEN" in text and "proves nothing" in text


def test_the_same_run_makes_the_same_bytes_without_its_times(folder, tmp_path, monkeypatch):
    plans = [str(folder / n) for n in ("emergency.yaml", "ghost.yaml", "bad-name.yaml")]
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    first, second = tmp_path / "a.html", tmp_path / "b.html"
    run_cli("verify", *plans, "--no-cert", "--html", str(first))
    run_cli("verify", *plans, "--no-cert", "--html", str(second))
    a, b = first.read_text(), second.read_text()
    assert a.replace("a.html", "b.html") == b
    assert " UTC" not in a and '<th scope="col">time</th>' not in a and "seconds" not in a
    monkeypatch.delenv("SOURCE_DATE_EPOCH")
    run_cli("verify", *plans, "--no-cert", "--html", str(tmp_path / "c.html"))
    timed = (tmp_path / "c.html").read_text()
    assert " UTC" in timed and '<th scope="col">time</th>' in timed


def test_the_verdict_is_printed_when_the_page_cannot_be_written(folder, tmp_path):
    plan = str(folder / "emergency.yaml")
    code, stdout, stderr = run_cli("verify", plan, "--no-cert", "--html", str(tmp_path / "no" / "page.html"))
    assert code == 2
    assert "verified" in stdout
    assert "--html: cannot write" in stderr and "does not exist" in stderr
    before = Path(plan).read_text()
    code, stdout, stderr = run_cli("verify", plan, "--no-cert", "--html", plan)
    assert code == 2 and "verified" in stdout and "--html" in stderr
    assert Path(plan).read_text() == before, "an input is never written over"


def test_a_written_certificate_is_summarized(folder, tmp_path):
    cert = tmp_path / "emergency.cert.json"
    page = tmp_path / "cert.html"
    code, _, _ = run_cli("verify", str(folder / "emergency.yaml"), "--cert", str(cert), "--html", str(page))
    assert code == 0 and cert.exists()
    text = page.read_text()
    check_page_text(text)
    digest = hashlib.sha256((folder / "emergency.yaml").read_bytes()).hexdigest()
    assert digest in text and str(cert) in text and "plan-graph nodes" in text


def test_slack_margins_and_dwell_are_shown_when_given(case, tmp_path):
    plan = case("emergency-tie.yaml")
    verdict = api.verify(plan, "latency", evidence=False)
    steps = tuple(dataclasses.replace(step, dwell=Fraction(4), dwell_source="R(push-emergency-button)")
                  for step in verdict.trace.steps)
    shown = dataclasses.replace(verdict, trace=dataclasses.replace(verdict.trace, steps=steps))
    good = api.verify(case("emergency.yaml"), "latency", evidence=False)
    good.slack = Slack("latency", Fraction(26), "emergency-failure", "emergency=T", lmin=Fraction(30), dmax=Fraction(4))
    margins = MarginReport(plan.path, "latency", "violation", [
        Margin("response", "push-emergency-button", Fraction(30), Fraction(59, 2), "verified", "structure"),
        Margin("min-delay", "emergency-alert", Fraction(0), None, None, "search", "an event: no minimum to move")])
    text = render_html_report([PlanRun(plan.path, plan, shown, margins=margins),
                               PlanRun("emergency.yaml", case("emergency.yaml"), good)], volatile=False)
    check_page_text(text)
    assert '<th scope="col">dwell</th>' in text and "R(push-emergency-button)" in text
    assert "29.5 s" in text and "never changes" in text and "verifies" in text
    assert "slack <strong>26 s</strong>" in text and "L_min = 30 s, D_max = 4 s" in text
    page = tmp_path / "margins.html"
    page.write_text(render_margin_html([margins], [plan], volatile=False))
    check_page_text(page.read_text())
    read = check_rendered(page)[0].text
    assert "response bound" in read and "29.5 s" in read and "VERIFIED" in read
    assert "verifies if the response bound of push-emergency-button is at most 29.5 s" in read, "the repair hint"


def test_no_chromium_fails_under_ci_and_skips_elsewhere(monkeypatch):
    monkeypatch.setenv("PATH", "")
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="CI"):
        headless.find_chromium()
    monkeypatch.delenv("CI")
    with pytest.raises(pytest.skip.Exception):
        headless.find_chromium()


def test_plans_without_a_verdict_and_synthesized_plans_are_on_the_page(folder, tmp_path):
    (folder / "slow-no-controller.yaml").write_text("domain: emergency-slow.circa\n")
    (folder / "emergency-no-controller.yaml").write_text("domain: emergency.circa\n")
    page = tmp_path / "planned.html"
    code, stdout, _ = run_cli("verify", str(folder / "slow-no-controller.yaml"), str(folder / "emergency-no-controller.yaml"),
                              "--no-cert", "--html", str(page))
    assert code == 1
    text = page.read_text()
    check_page_text(text)
    assert "NO PLAN FOUND" in text and "the planner found none" in text
    planned = api.verify(api.load_plan(str(folder / "emergency-no-controller.yaml")), "latency", evidence=False)
    assert planned.verified and "\u2713 VERIFIED" in text, "the synthesized plan's verdict"


def test_a_search_stopped_at_a_resource_limit_is_on_the_page(folder, tmp_path):
    page = tmp_path / "limit.html"
    code, _, stderr = run_cli("verify", str(folder / "emergency.yaml"), "--max-memory", "1K", "--no-cert",
                              "--html", str(page))
    assert code == 4 and "no verdict" in stderr
    text = page.read_text()
    check_page_text(text)
    assert "STOPPED AT A RESOURCE LIMIT" in text and "--max-memory" in text


def test_the_goal_report_of_a_verified_plan_is_on_the_page(tmp_path):
    models = Path(__file__).resolve().parent.parent / "models"
    page = tmp_path / "goals.html"
    code, _, _ = run_cli("verify", str(models / "puma.yaml"), "--no-cert", "--html", str(page))
    assert code == 0
    text = page.read_text()
    check_page_text(text)
    goals = api.verify(api.load_plan(str(models / "puma.yaml")), "latency", evidence=False).goals
    assert goals is not None
    assert "<h4>Goals</h4>" in text and escape(goal_heading(goals)) in text


def test_simulate_html_of_a_replayed_counterexample(folder, tmp_path):
    trace = tmp_path / "ghost-trace.json"
    run_cli("verify", str(folder / "ghost.yaml"), "--engine", "zone", "--format", "json", "-o", str(trace))
    page = tmp_path / "replay.html"
    code, _, _ = run_cli("simulate", str(folder / "ghost.yaml"), "--replay", str(trace), "--html", str(page))
    assert code == 1
    text = page.read_text()
    check_page_text(text)
    assert "Replay of a" in text and "failure reached at" in text and "Replayed run" in text
    assert "\u2713 OK" in text, "each replayed step the world could take"


def test_a_very_long_run_shows_its_beginning_and_its_end(case):
    plan = case("flicker.yaml")
    verdict = api.verify(plan, "zone", evidence=False)
    steps = verdict.trace.steps
    looping = steps[:-1] * (MAX_STEPS_SHOWN // max(1, len(steps) - 1) + 2) + steps[-1:]
    long = dataclasses.replace(verdict, trace=dataclasses.replace(verdict.trace, steps=looping))
    text = render_html_report([PlanRun(plan.path, plan, long)], volatile=False)
    check_page_text(text)
    assert f"{len(looping) - MAX_STEPS_SHOWN} steps left out here" in text
    assert f'<th scope="row">{len(looping)}</th>' in text and "\u2192 FAILURE" in text, "the last step, into FAILURE"
    assert f'<th scope="row">{MAX_STEPS_SHOWN * 3 // 4 + 1}</th>' not in text


def test_a_certificate_that_could_not_be_written_is_said_on_the_page(folder, tmp_path):
    page = tmp_path / "unwritten.html"
    code, stdout, stderr = run_cli("verify", str(folder / "emergency.yaml"), "--cert", str(tmp_path / "no" / "c.json"),
                                   "--html", str(page))
    assert code == 2 and "verified" in stdout and "--cert" in stderr
    text = page.read_text()
    check_page_text(text)
    assert "Outputs not written" in text and "--cert: cannot write" in text


def test_of_a_big_plan_graph_the_counterexample_path_is_drawn(tmp_path):
    models = Path(__file__).resolve().parent.parent / "models"
    page = tmp_path / "puma-slow.html"
    code, _, _ = run_cli("verify", str(models / "puma-slow.yaml"), "--no-cert", "--html", str(page))
    assert code == 1
    text = page.read_text()
    check_page_text(text)
    found = re.search(r"the (\d+) of its (\d+) nodes the counterexample goes through", text)
    assert found and int(found.group(1)) < int(found.group(2))
    trace = api.verify(api.load_plan(str(models / "puma-slow.yaml")), "latency", evidence=False).trace
    for number, step in enumerate(trace.steps, 1):
        assert re.search(rf"\[step (\d+, )*{number}(, \d+)*\] {re.escape(step.transition)}", text), step


def test_a_plan_below_min_margin_is_not_shown_as_passing(folder, tmp_path):
    """``--min-margin`` fails a verified plan whose slack is too small: the
    page says so in words (the badge and the plan's section), as the exit
    code does, and a margin it meets passes on the page too."""
    plan = str(folder / "emergency.yaml")
    verdict = api.verify(plan, evidence=False)
    assert verdict.verified and verdict.slack is not None
    page = tmp_path / "margin.html"
    above = format_time(verdict.slack.value + 1).replace(" ", "")
    code, _, _ = run_cli("verify", plan, "--no-cert", "--min-margin", above, "--html", str(page))
    assert code == 1
    shown, _ = check_rendered(page)
    assert "VERIFIED, BELOW --min-margin" in shown.text and "Below the margin:" in shown.text
    code, _, _ = run_cli("verify", plan, "--no-cert", "--min-margin", format_time(verdict.slack.value).replace(" ", ""),
                         "--html", str(page))
    assert code == 0
    shown, _ = check_rendered(page)
    assert "BELOW" not in shown.text and "\u2713 VERIFIED" in shown.text


def test_margin_html_holds_each_plans_critical_values_and_its_bad_input(folder, tmp_path):
    """``circa-verify margin --html``: the page of the run holds every
    plan, the critical value the command printed (exact, with its verdict),
    and a plan that could not be read, located; the exit status stays the
    command's (2: one plan was bad input)."""
    page = tmp_path / "margins.html"
    plan = str(folder / "emergency.yaml")
    report = api.margins(plan, params=["min-delay(emergency-failure)"])
    (margin,) = report.margins
    assert margin.critical is not None
    code, printed, err = run_cli("margin", plan, str(folder / "bad-name.yaml"), "--param",
                                 "min-delay(emergency-failure)", "--html", str(page))
    assert code == 2 and format_time(margin.critical) in printed
    check_page_text(page.read_text())
    shown, _ = check_rendered(page)
    assert format_time(margin.critical) in shown.text
    assert "MIN-DELAY" in shown.text and "emergency-failure" in shown.text
    assert "bad-name.yaml:3:12" in shown.text and "did you mean emergency?" in shown.text
    assert "\u2713 VERIFIED" in shown.text and "! BAD INPUT" in shown.text
