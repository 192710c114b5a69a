"""The TAP compiler (circa_verify.synthesis.taps) and the plan writer.

What a user checks: the TAPs print as the seed's Fig. 3; each test holds on
exactly its rule's reachable states; tests of different actions never hold
together; Max-per keeps every preemption (at the extreme point, the plan
still verifies, and one grid step beyond it does not); the written plan
loads and verifies.
"""

from __future__ import annotations

import itertools
import os
import re
import shutil
from dataclasses import replace
from fractions import Fraction as F
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from circa_verify.semantics.bounds import max_separations
from circa_verify.cli import main
from circa_verify.latency.engine import verify_latency
from circa_verify.language.plan import load_plan
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.language.planwriter import plan_text, yaml_scalar
from circa_verify.reports.taps import render_taps, write_tap_plan
from circa_verify.synthesis.maxper import GRID
from circa_verify.synthesis.minimize import espresso_cubes, minimize
from circa_verify.synthesis.taps import compile_taps, tap_plan
from circa_verify.semantics.world import World

HERE = Path(__file__).parent / "cases"
# the small hand-derived cases, kept with the tests (the suite needs nothing
# outside the checkout; .ci/run runs ../shared's own copies through the CLI)
CONFORMANCE = Path(__file__).parent / "cases"


@pytest.fixture(scope="module")
def puma():
    plan = load_plan(str(HERE / "puma-fig3.yaml"))
    return plan, compile_taps(plan)


def reachable_states(plan):
    world = World(plan.domain, plan.rules)
    graph = explicit_plan_graph(plan)
    return world, {world.encode(dict(node.state)) for node in graph.nodes}


# -- Fig. 3 --------------------------------------------------------------------------

def test_puma_prints_as_fig3(puma):
    _plan, report = puma
    text = render_taps(report)
    assert report.schedulable, text
    assert re.search(r"^#<TAP 0>$", text, re.M)
    for label in ("  Tests : ", "  Acts  : ", "  Max-per : ", "  Runtime : "):
        assert label in text
    # runtimes in microseconds as in Fig. 3, readable units beside
    assert "  Runtime : 2520010    (2.52001 s)" in text
    assert "  Acts  : push_emergency_button" in text
    assert "(AND (EMERGENCY T)\n               (PART_IN_GRIPPER NIL))" in text
    assert "(NOT (TYPE_OF_CONVEYOR_PART SQUARE))" in text
    assert re.search(r"^Loop : [0-3]( [0-3])*$", text, re.M)
    assert "Compiled plan re-verified by the latency engine: verified" in text


def test_puma_loop_meets_every_max_per(puma):
    _plan, report = puma
    result = report.schedule
    runtimes = [tap.runtime for tap in report.taps]
    separations = max_separations(result.loop, runtimes)
    for tap, separation in zip(report.taps, separations):
        assert tap.separation == separation
        assert tap.max_per is not None and separation <= tap.max_per
        assert tap.max_per % GRID == 0            # on the 1 us grid
        assert tap.runtime == F(10, 10**6) + report.plan.domain.transition(tap.action).wcet


def test_puma_tests_are_exact_on_reachable_states_and_exclusive(puma):
    plan, report = puma
    world, reachable = reachable_states(plan)
    for tap in report.taps:
        region = {s for s in reachable if world.rule_of(s) in tap.rules}
        holds = {s for s in reachable if tap_rule_holds(tap, world, s)}
        assert holds == region
        assert tap.states == len(region)
    for a, b in itertools.combinations(report.taps, 2):
        if a.action != b.action:
            assert not any(tap_rule_holds(a, world, s) and tap_rule_holds(b, world, s) for s in reachable)


def tap_rule_holds(tap, world, state):
    values = world.decode(state)
    return any(all(lit.holds(values[lit.feature]) for lit in cube) for cube in tap.test)


def test_puma_written_plan_verifies(puma, tmp_path):
    plan, report = puma
    out = tmp_path / "out" / "puma-taps.yaml"
    out.parent.mkdir()
    write_tap_plan(report, str(out))
    text = out.read_text()
    reloaded = load_plan(str(out))
    # the domain is named relative to the written plan, and is the same file
    assert os.path.samefile(reloaded.domain.path, HERE / "puma-fig3.circa")
    assert not re.search(r"^domain: /", text, re.M)
    assert verify_latency(reloaded).verified
    assert reloaded.schedule.loop == report.schedule.loop
    assert [r.action for r in reloaded.rules] == [t.action for t in report.taps]
    assert "emergency: 'T'" in text and "part-in-gripper: 'nil'" in text
    assert tap_plan(report).schedule.loop == report.schedule.loop


def test_max_per_is_exactly_what_the_preemptions_allow():
    """At R = Max-per + Runtime the plan verifies; one grid step more and the
    binding preemption fails (conformance emergency: R < 30 s)."""
    plan = load_plan(str(CONFORMANCE / "emergency.yaml"))
    report = compile_taps(plan)
    assert report.schedulable
    (tap,) = report.taps
    assert tap.max_per == F(27999999, 10**6)
    at = replace(report.compiled, response=((tap.action, tap.max_per + tap.runtime),))
    assert verify_latency(at).verified
    beyond = replace(report.compiled, response=((tap.action, tap.max_per + tap.runtime + GRID),))
    assert not verify_latency(beyond).verified


def test_puma_extreme_point_verifies(puma):
    """With every TAP at its Max-per (R_i = Max-per_i + r_i, stated), every
    preemption the verdict relied on still holds."""
    _plan, report = puma
    stated = {}
    for tap in report.taps:
        stated[tap.action] = min(stated.get(tap.action, tap.max_per + tap.runtime), tap.max_per + tap.runtime)
    extreme = replace(report.compiled, response=tuple(sorted(stated.items())))
    assert verify_latency(extreme).verified
    for q in report.inequalities:
        assert q.holds([t.max_per for t in report.taps], [t.runtime for t in report.taps])


def test_merge_and_drop():
    plan = load_plan(str(HERE / "merge.yaml"))
    report = compile_taps(plan)
    assert report.schedulable
    assert len(report.taps) == 1
    assert report.taps[0].rules == (0, 1)
    assert any("rule 2" in note and "no reachable state" in note for note in report.notes)
    assert any("merged" in note for note in report.notes)
    assert verify_latency(report.compiled).verified


@pytest.mark.parametrize("name", ["emergency", "emergency-tight", "iru", "ghost-benign"])
def test_verified_conformance_plans_compile_and_reverify(name, tmp_path):
    plan = load_plan(str(CONFORMANCE / f"{name}.yaml"))
    report = compile_taps(plan)
    assert report.schedulable, render_taps(report)
    for f in CONFORMANCE.iterdir():
        if f.suffix == ".circa":
            shutil.copy(f, tmp_path / f.name)
    out = tmp_path / "out.yaml"
    write_tap_plan(report, str(out))
    assert verify_latency(load_plan(str(out))).verified


@pytest.mark.parametrize("name", ["fig2", "handover-split", "selfloop"])
def test_violating_plans_are_not_compiled(name):
    plan = load_plan(str(CONFORMANCE / f"{name}.yaml"))
    report = compile_taps(plan)
    assert not report.schedulable
    assert report.compiled is None
    assert "does not verify" in render_taps(report)


def test_cli_taps_writes_a_plan_that_verifies(tmp_path, capsys):
    shutil.copy(HERE / "puma-fig3.circa", tmp_path / "puma-fig3.circa")
    shutil.copy(HERE / "puma-fig3.yaml", tmp_path / "puma-fig3.yaml")
    out = tmp_path / "puma-taps.yaml"
    assert main(["taps", str(tmp_path / "puma-fig3.yaml"), "-o", str(out)]) == 0
    assert "#<TAP 0>" in capsys.readouterr().out
    assert main([str(out)]) == 0
    assert main(["taps", str(CONFORMANCE / "fig2.yaml")]) == 1


# -- the minimizer ---------------------------------------------------------------------

def test_minimizer_uses_dont_cares():
    # 2 x 3 features; on = {(0,0),(0,1)}, off = {(1,0),(0,2)}: feature 0 is a
    # don't-care once (1,1), (1,2) are unreachable: one literal on feature 1
    assert minimize([2, 3], [(0, 0), (0, 1)], [(1, 0), (0, 2)]) == ((1, 3),)
    assert minimize([2, 2], [(0, 0)], []) == ((3, 3),)          # everything else don't-care


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(2, 3), min_size=1, max_size=4), st.data())
def test_minimizer_is_exact_on_care_states(sizes, data):
    states = list(itertools.product(*(range(s) for s in sizes)))
    labels = data.draw(st.lists(st.sampled_from("01-"), min_size=len(states), max_size=len(states)))
    on = [s for s, l in zip(states, labels) if l == "1"]
    off = [s for s, l in zip(states, labels) if l == "0"]
    for cubes in (minimize(sizes, on, off), espresso_cubes(sizes, on, off)):
        assert cubes is not None
        inside = lambda s: any(all(c[k] >> v & 1 for k, v in enumerate(s)) for c in cubes)
        assert all(inside(s) for s in on)
        assert not any(inside(s) for s in off)
        assert len(cubes) <= max(1, len(on))


# -- the plan writer ------------------------------------------------------------------------

def test_yaml_scalars_that_yaml_11_would_misread_are_quoted():
    for word in ("off", "on", "yes", "no", "y", "n", "T", "nil", "true", "False", "null", "~", "1", "0.5", "1e3", ""):
        assert yaml_scalar(word).startswith("'"), word
    for word in ("over-box", "square", "push-emergency-button", "a"):
        assert yaml_scalar(word) == word


def test_plan_text_round_trips(tmp_path):
    for name in ("iru", "emergency", "handover-split", "ghost"):
        plan = load_plan(str(CONFORMANCE / f"{name}.yaml"))
        for f in CONFORMANCE.iterdir():
            if f.suffix == ".circa":
                shutil.copy(f, tmp_path / f.name)
        out = tmp_path / f"{name}-copy.yaml"
        text = plan_text(plan, str(out))
        out.write_text(text)
        again = load_plan(str(out))
        assert [(r.action, [[(l.feature, l.allowed) for l in c] for c in r.test]) for r in again.rules] == \
            [(r.action, [[(l.feature, l.allowed) for l in c] for c in r.test]) for r in plan.rules]
        assert again.schedule.test_time == plan.schedule.test_time
        assert again.schedule.loop == plan.schedule.loop
        assert again.response == plan.response
        assert plan_text(again, str(out)) == text           # deterministic


def test_project_puma_model_prints_as_fig3_with_a_loop_that_verifies(tmp_path):
    """The project's Puma model (models/puma.yaml), issue 6's "done when"."""
    path = Path(__file__).parents[1] / "models" / "puma.yaml"
    if not path.exists():
        pytest.skip("models/puma.yaml is not in this checkout")
    plan = load_plan(str(path))
    report = compile_taps(plan)
    assert report.schedulable, render_taps(report)
    text = render_taps(report)
    assert text.count("#<TAP ") == len(report.taps) >= 3
    out = tmp_path / "puma-taps.yaml"
    write_tap_plan(report, str(out))
    assert verify_latency(load_plan(str(out))).verified


def test_symbolic_evidence_gives_the_same_taps(monkeypatch, puma):
    """Above EXPLICIT_LIMIT states the compiler reads the latency engine's
    evidence graph instead of the explicit one: same TAPs, same Max-pers."""
    import circa_verify.synthesis.taps as taps_module

    plan, report = puma
    monkeypatch.setattr(taps_module, "EXPLICIT_LIMIT", 0)
    again = compile_taps(plan)
    assert again.schedulable
    assert [(t.test, t.max_per) for t in again.taps] == [(t.test, t.max_per) for t in report.taps]


def test_no_loop_is_reported_with_what_would_have_to_give(tmp_path):
    """Deadlines the stated R meet but no loop of these runtimes can: the
    report names the clashing TAPs, the density and the factor on Max-per."""
    plan = load_plan(str(HERE / "puma-tight.yaml"))
    assert verify_latency(plan).verified
    report = compile_taps(plan)
    assert not report.schedulable and report.compiled is None
    text = render_taps(report)
    assert "Loop : none" in text
    assert "no loop exists" in text and "exceeds 1" in text
    assert "TAPs that cannot share a loop: " in text
    assert "all Max-pers times" in text
    assert report.schedule.exists is False and report.schedule.core
    assert main(["taps", str(HERE / "puma-tight.yaml")]) == 1
    assert main(["taps", str(HERE / "puma-tight.yaml"), "-o", str(tmp_path / "x.yaml")]) == 1   # not schedulable: a verdict, nothing written
    assert not (tmp_path / "x.yaml").exists()


def test_a_controller_that_never_acts_compiles_to_no_tap(tmp_path, capsys):
    """A verified plan whose only rule applies in no reachable state: the
    empty controller is the same controller there; taps says so, exits 0,
    and -o writes a plan with no rule that verifies."""
    (tmp_path / "idle.circa").write_text(
        "FEATURES\n  light: T nil\nINITIAL ((light nil))\n"
        "ACTION switch-on\n  PRECONDS: ((light nil))\n  POSTCONDS: ((light T))\n  WORST-CASE-EXEC-TIME: 1 [seconds]\n"
        "TEMPORAL burn-out\n  PRECONDS: ((light T))\n  POSTCONDS: ((failure T))\n  MIN-DELAY: 10 [seconds]\n")
    (tmp_path / "idle.yaml").write_text("domain: idle.circa\ncontroller:\n  - when: {light: T}\n    do: switch-on\n")
    out = tmp_path / "none.yaml"
    assert main(["taps", str(tmp_path / "idle.yaml"), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "no rule applies in any reachable state" in text and "applies in no reachable state: no TAP" in text
    assert load_plan(str(out)).rules == ()
    assert main([str(out), "--no-cert"]) == 0
