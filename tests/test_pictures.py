"""Pictures: the SVG timeline of a counterexample and the plan graph as SVG.

The timeline is hand-written SVG (always tested); the plan-graph SVG needs
Graphviz's ``dot`` and is tested only where it is installed, while its DOT
text is tested always.
"""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from circa_verify.latency.engine import verify_latency
from circa_verify.reports.pictures import GraphvizFailed, GraphvizMissing, dot_available, dot_to_svg
from circa_verify.language.plan import load_plan
from circa_verify.simulator.engine import simulate
from circa_verify.reports.timeline import build_timeline, render_timeline_svg

HERE = Path(__file__).parent
CASES = HERE / "cases"
MODELS = HERE.parent / "models"
SVG = "{http://www.w3.org/2000/svg}"
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")


def plan_of(name: str):
    return load_plan(str(CASES / f"{name}.yaml"))


def texts(svg: str) -> list[str]:
    root = ET.fromstring(svg)
    assert root.tag == f"{SVG}svg"
    return ["".join(t.itertext()) for t in root.iter(f"{SVG}text")]


def red_shapes(svg: str) -> list[ET.Element]:
    root = ET.fromstring(svg)
    return [e for e in root.iter() if e.get("fill") == "#d62728" or e.get("stroke") == "#d62728"]


def zone_trace(name: str):
    zones = pytest.importorskip("circa_verify.zones.engine")
    plan = plan_of(name)
    verdict = zones.verify_zone(plan)
    assert not verdict.verified
    return plan, verdict.trace


def test_timeline_of_a_missed_deadline():
    plan, trace = zone_trace("fig2")
    svg = render_timeline_svg(trace, plan)
    labels = texts(svg)
    assert "emergency-failure (temporal)" in labels
    assert any(label.startswith("deadline 30 s") for label in labels)
    assert red_shapes(svg), "the deadline crossed is drawn in red"
    timeline = build_timeline(trace, plan)
    clock = next(lane for lane in timeline.lanes if lane.label.startswith("emergency-failure"))
    start, end = clock.bars[-1]
    assert end - start >= 30 and clock.red_bars and clock.red_bars[0][0] == start + 30
    assert timeline.exact and timeline.end == sum(step.delay for step in trace.steps)


def test_timeline_of_a_ghost_has_a_ghost_lane():
    plan = plan_of("ghost")
    trace = simulate(plan, runs=50, seed=1, stop_at_first=True).traces[0]
    svg = render_timeline_svg(trace, plan)
    labels = texts(svg)
    assert "pending ghost" in labels and "rule 0: switch-off" in labels
    timeline = build_timeline(trace, plan)
    ghost = next(lane for lane in timeline.lanes if lane.kind == "ghost")
    assert len(ghost.bars) == 1 and ghost.bars[0][1] == timeline.end
    episodes = next(lane for lane in timeline.lanes if lane.kind == "episode")
    assert any(text.startswith("R 2 s") for _, text, _ in episodes.marks)


def test_timeline_of_a_trace_without_delays():
    plan = plan_of("fig2")
    verdict = verify_latency(plan)
    assert not verdict.verified
    svg = render_timeline_svg(verdict.trace, plan)
    assert any("no delays" in label for label in texts(svg))
    assert not build_timeline(verdict.trace, plan).exact


def test_dot_missing_is_a_clear_error():
    with pytest.raises(GraphvizMissing, match="install"):
        dot_to_svg("digraph { a -> b }", program="no-such-graphviz-dot")
    assert not dot_available("no-such-graphviz-dot")


@needs_dot
def test_dot_to_svg_draws_a_graph():
    svg = dot_to_svg('digraph g { a [label="emergency=T"]; a -> b [color=red, label="emergency-failure"]; }')
    root = ET.fromstring(svg)
    assert root.tag == f"{SVG}svg"
    assert "emergency-failure" in "".join(root.itertext())


@needs_dot
def test_dot_rejects_bad_input_with_its_message():
    with pytest.raises(GraphvizFailed, match="could not draw"):
        dot_to_svg("digraph { a -> ")


def _plan_graph_dot(plan, trace):
    dot = pytest.importorskip("circa_verify.reports.dot")
    from circa_verify.semantics.plangraph import explicit_plan_graph

    return dot.render_dot(explicit_plan_graph(plan), trace)


def test_plan_graph_dot_text():
    plan = plan_of("fig2")
    text = _plan_graph_dot(plan, verify_latency(plan).trace)
    assert text.lstrip().startswith(("digraph", "strict digraph"))
    assert "emergency-failure" in text and ("red" in text or "#d62728" in text.lower())


@needs_dot
def test_plan_graph_svg():
    plan = plan_of("fig2")
    svg = dot_to_svg(_plan_graph_dot(plan, verify_latency(plan).trace))
    assert ET.fromstring(svg).tag == f"{SVG}svg"


def _shipped_plans():
    return sorted(str(p) for p in MODELS.glob("**/*.yaml")) if MODELS.is_dir() else []


@pytest.mark.parametrize("path", _shipped_plans() or [pytest.param(None, marks=pytest.mark.skip("no shipped models yet"))])
def test_pictures_for_the_shipped_models(path, tmp_path):
    from circa_verify.cli import main

    plan = load_plan(path)
    if plan.rules is None:
        pytest.skip("no controller: synthesized at verification time")
    out = tmp_path / "timeline.svg"
    graph = tmp_path / "graph.dot"
    # --cert keeps the certificate of a verified plan out of the repository
    args = [path, "--quiet", "--timeline", str(out), "--dot", str(graph), "--engine", "zone",
            "--cert", str(tmp_path / "plan.cert.json")]
    if dot_available():
        args += ["--svg", str(tmp_path / "graph.svg")]
    code = main(args)
    assert code in (0, 1)
    assert graph.read_text().lstrip().startswith(("digraph", "strict digraph"))
    if dot_available():
        ET.fromstring((tmp_path / "graph.svg").read_text())
    if code == 1:
        ET.fromstring(out.read_text())


def test_timeline_of_an_ambiguous_controller():
    plan, trace = zone_trace("handover-ambiguous")
    svg = render_timeline_svg(trace, plan)
    labels = texts(svg)
    assert "rule 0: ack" in labels and any("both hold" in label for label in labels)
