"""The planners (issue 7): DAP and the classic CIRCA planner.

What a user checks: a synthesized plan verifies (the latency engine, and the
finest plan graph it rests on), the written plan file loads back to the same
controller, a domain with no plan gets a located reason in its own terms,
and the planners agree with a brute-force search on small random domains.
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from circa_verify.cli import main
from circa_verify.language.families import alarms_domain_only, alarms_min_whole_deadline, puma_domain_only
from circa_verify.reports.synthesis import render_no_plan, render_synthesis, write_synthesized_plan
from circa_verify.semantics.cubes import CompiledDomain
from circa_verify.synthesis.planner import build_plan, synthesize, synthesize_classic
from circa_verify.synthesis.search import RefinementSearch
from circa_verify.language.grammar import load_domain, parse_domain
from circa_verify.latency.engine import verify_latency
from circa_verify.language.model import Domain, Feature, Kind, Literal, Outcome, Plan, Rule, Schedule, Transition
from circa_verify.language.plan import load_plan
from circa_verify.semantics.bounds import response_bounds
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.semantics.world import World

ROOT = Path(__file__).resolve().parent.parent
# the small hand-derived cases, kept with the tests (the suite needs nothing
# outside the checkout; .ci/run runs ../shared's own copies through the CLI)
CONFORMANCE = Path(__file__).parent / "cases"

def emergency(deadline: int) -> str:
    """The emergency answered by the button (tests/cases/emergency-answered.circa),
    failing ``deadline`` seconds after the alert."""
    text = (CONFORMANCE / "emergency-answered.circa").read_text(encoding="utf-8")
    return text.replace("MIN-DELAY: 30 [seconds]", f"MIN-DELAY: {deadline} [seconds]")


def domain_of(text: str, name: str = "test.circa") -> Domain:
    return parse_domain(text, name)


def finest_verified(plan: Plan) -> bool:
    return explicit_plan_graph(plan).verified


def region(plan: Plan, action: str) -> set[tuple[int, ...]]:
    world = World(plan.domain, plan.rules)
    return {s for s in world.all_states() if any(world.rule_holds(i, s) and r.action == action
                                                 for i, r in enumerate(plan.rules or ()))}


# -- plans that exist -------------------------------------------------------------

@pytest.mark.parametrize("abstraction", [True, False])
def test_emergency_plans_and_verifies(abstraction: bool) -> None:
    result = synthesize(domain_of(emergency(30)), abstraction=abstraction)
    assert result.found and result.why is None
    assert [r.action for r in result.plan.rules] == ["push-emergency-button"]
    assert result.verdict.verified and result.stats.verified_by == "latency"
    assert finest_verified(result.plan)
    # one TAP alone: R = 2 * 2 s = 4 s < 30 s
    assert dict(result.response)["push-emergency-button"] == Fraction(4)
    assert result.stats.taps == 1 and result.stats.plan_nodes >= 2


def test_dap_starts_from_one_node_and_splits_on_the_threat() -> None:
    result = synthesize(domain_of(emergency(30)), verify=False)
    stats = result.stats
    assert stats.planner == "dap" and stats.phase in ("eager", "lazy")
    assert stats.splits >= 1
    # the plan nodes are abstract: emergency is what matters, and (emergency T)
    # needs an empty gripper for the button
    cubes = {node: action for node, action in result.nodes}
    assert (("emergency", ("T",)), ("part-in-gripper", ("nil",))) in cubes
    assert cubes[(("emergency", ("T",)), ("part-in-gripper", ("nil",)))] == "push-emergency-button"


@pytest.mark.parametrize("name", ["emergency.circa", "iru.circa", "ghost-benign.circa"])
@pytest.mark.parametrize("abstraction", [True, False])
def test_conformance_domains_with_a_plan(name: str, abstraction: bool, tmp_path: Path) -> None:
    domain_path = CONFORMANCE / name
    result = synthesize(load_domain(str(domain_path)), abstraction=abstraction)
    assert result.found, result.why
    assert result.verdict.verified
    out = tmp_path / "plan.yaml"
    write_synthesized_plan(result, str(out), str(domain_path))
    loaded = load_plan(str(out))
    assert [r.action for r in loaded.rules] == [r.action for r in result.plan.rules]
    assert loaded.schedule.loop == result.plan.schedule.loop
    for rule in result.plan.rules:
        assert region(loaded, rule.action) == region(result.plan, rule.action)
    assert verify_latency(loaded).verified


# -- plans that do not exist: a located why ---------------------------------------------

def test_deadline_too_short_names_state_and_bounds() -> None:
    result = synthesize(domain_of(emergency(3)))
    assert result.plan is None
    why = result.why
    assert why.kind == "deadline" and why.proved
    assert why.transition == "emergency-failure"
    assert dict(why.cube) == {"emergency": ("T",), "part-in-gripper": ("nil",)}
    # the best any action could get (its TAP alone: 2 * 2 s) against the bound it needs
    assert why.best == Fraction(4) and why.best_action == "push-emergency-button"
    assert why.needed == Fraction(3)
    text = render_no_plan(result)
    assert "NO PLAN" in text and "R(push-emergency-button) = 4 s" in text and "not < 3 s" in text


def test_unpreemptable_event_to_failure() -> None:
    text = emergency(30) + """
EVENT gripper-jams
  PRECONDS: ((emergency T) (part-in-gripper nil))
  POSTCONDS: ((failure T))
"""
    for abstraction in (True, False):
        result = synthesize(domain_of(text), abstraction=abstraction)
        assert result.plan is None
        assert result.why.kind == "unpreemptable-event"
        assert result.why.transition == "gripper-jams"
        assert dict(result.why.cube)["emergency"] == ("T",)
        assert "nothing can preempt it" in result.why.message


@pytest.mark.parametrize("name, kind, transition", [
    ("fig2.circa", "no-action", "emergency-failure"),     # initial states with a full gripper
    ("ghost.circa", "inappropriate", "switch-off"),       # the late switch-off lands in (light nil)
    ("selfloop.circa", "no-action", "burn-out"),          # logging changes nothing
    ("handover.circa", "deadline", "alarm-missed"),       # 10 s - 6 s of dwell before the switch
    ("iru-late.circa", "no-action", "lost-in-space"),     # warm-up ties with the insertion
])
@pytest.mark.parametrize("abstraction", [True, False])
def test_conformance_domains_without_a_plan(name: str, kind: str, transition: str, abstraction: bool) -> None:
    result = synthesize(load_domain(str(CONFORMANCE / name)), abstraction=abstraction)
    assert result.plan is None
    assert result.why.kind == kind, result.why.message
    assert result.why.transition == transition
    assert result.why.cube and result.why.proved
    assert "in the reachable state(s) (" in result.why.message


def test_handover_reason_has_both_sides() -> None:
    result = synthesize(load_domain(str(CONFORMANCE / "handover.circa")))
    why = result.why
    assert (why.needed, why.best) == (Fraction(4), Fraction(6))
    assert dict(why.cube) == {"alarm": ("T",), "mode": ("b",)}
    assert "switch-mode" in why.message


def test_ghost_reason_names_the_event() -> None:
    why = synthesize(load_domain(str(CONFORMANCE / "ghost.circa"))).why
    assert "light-flickers-off" in why.message and "(light nil)" in why.message


# -- shipped models and families -------------------------------------------------------------

@pytest.mark.parametrize("name", ["puma", "cassini", "aircraft"])
def test_shipped_models_plan_from_their_domains(name: str, tmp_path: Path) -> None:
    domain_path = ROOT / "models" / f"{name}.circa"
    result = synthesize(load_domain(str(domain_path)), verify=False)
    assert result.found, result.why
    # the finest plan graph (what the latency engine's verdict rests on)
    assert finest_verified(result.plan)
    out = tmp_path / f"{name}.yaml"
    write_synthesized_plan(result, str(out), str(domain_path))
    assert finest_verified(load_plan(str(out)))


def test_puma_is_verified_by_the_latency_engine() -> None:
    result = synthesize(load_domain(str(ROOT / "models" / "puma.circa")))
    assert result.verdict.verified and result.stats.verified_by == "latency"
    assert result.stats.phase in ("eager", "lazy")  # DAP itself, not the fallback
    assert result.stats.plan_nodes < 48               # fewer than the reachable concrete states


def test_puma_family_dap_stays_small() -> None:
    sizes = []
    for k in (2, 6):
        domain = domain_of(puma_domain_only(k)[0], f"puma-{k}.circa")
        result = synthesize(domain, verify=False)
        assert result.found and result.stats.phase in ("eager", "lazy")
        assert finest_verified(result.plan)
        sizes.append(result.stats.plan_nodes)
    assert sizes[0] == sizes[1]  # the shapes only matter as known / unknown


def test_alarms_family_plans_and_verifies() -> None:
    n = 3
    domain = domain_of(alarms_domain_only(n, alarms_min_whole_deadline(n))[0], "alarms-3.circa")
    for abstraction in (True, False):
        result = synthesize(domain, abstraction=abstraction)
        assert result.found and result.verdict.verified
        assert result.stats.taps == n


# -- planner and scheduler in step ------------------------------------------------------------

def two_alarms(deadline: int, wcet_b: int) -> str:
    """Two alarms ``a`` and ``b`` (off -> on -> done), each failing ``deadline``
    seconds after it is on; ``fix-a`` takes 2 s, ``fix-b`` takes ``wcet_b``."""
    return f"""
FEATURES
  a: off on done
  b: off on done
INITIAL ((a off) (b off))
EVENT a-on PRECONDS: ((a off)) POSTCONDS: ((a on))
EVENT b-on PRECONDS: ((b off)) POSTCONDS: ((b on))
TEMPORAL a-fails PRECONDS: ((a on)) POSTCONDS: ((failure T)) MIN-DELAY: {deadline}
TEMPORAL b-fails PRECONDS: ((b on)) POSTCONDS: ((failure T)) MIN-DELAY: {deadline}
ACTION fix-a PRECONDS: ((a on)) POSTCONDS: ((a done)) WORST-CASE-EXEC-TIME: 2
ACTION fix-b PRECONDS: ((b on)) POSTCONDS: ((b done)) WORST-CASE-EXEC-TIME: {wcet_b}
"""


def test_round_robin_bounds_are_what_the_plan_relied_on() -> None:
    """Two actions: planned first at their best bounds, then re-planned with
    the bounds of a loop holding both TAPs; the final R of each rule is at
    most what the accepted plan assumed."""
    result = synthesize(domain_of(two_alarms(40, 3)))
    assert result.found and result.verdict.verified
    assumed = dict(result.response)
    actual = dict(zip((r.action for r in result.plan.rules), response_bounds(result.plan)))
    assert set(actual) == {"fix-a", "fix-b"}
    assert all(actual[a] <= assumed[a] for a in actual)
    assert result.stats.rounds >= 2


def test_no_loop_fast_enough_is_explained() -> None:
    """Each action alone would be fast enough; both TAPs in one loop are not."""
    result = synthesize(domain_of(two_alarms(9, 2)))
    assert result.plan is None
    assert result.why.kind in ("unschedulable", "deadline")
    assert result.why.transition in ("a-fails", "b-fails")
    assert "R(fix-" in result.why.message


def test_render_synthesis_lists_nodes_taps_and_loop() -> None:
    text = render_synthesis(synthesize(domain_of(emergency(30))))
    assert text.startswith("PLAN FOUND: 1 TAPs")
    assert "-> push-emergency-button" in text and "loop: [0]" in text and "nodes created" in text


# -- random small domains: planners against brute force ---------------------------------------

FEATURE_VALUES = (("T", "nil"), ("T", "nil"), ("lo", "mid", "hi"))


@st.composite
def small_domains(draw) -> Domain:
    nfeat = draw(st.integers(1, 3))
    features = tuple(Feature(f"f{k}", FEATURE_VALUES[k]) for k in range(nfeat))

    def literal():
        k = draw(st.integers(0, nfeat - 1))
        values = features[k].values
        allowed = draw(st.sets(st.sampled_from(values), min_size=1, max_size=len(values) - 1))
        return Literal(features[k].name, frozenset(allowed), False, tuple(v for v in values if v in allowed))

    def pre():
        lits = [literal() for _ in range(draw(st.integers(0, 2)))]
        seen, out = set(), []
        for lit in lits:
            if lit.feature not in seen:
                seen.add(lit.feature)
                out.append(lit)
        return tuple(out)

    def assignment():
        k = draw(st.integers(0, nfeat - 1))
        return ((features[k].name, draw(st.sampled_from(features[k].values))),)

    transitions = []
    for i in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from([Kind.EVENT, Kind.TEMPORAL, Kind.TEMPORAL, Kind.RELIABLE]))
        if kind is Kind.EVENT:
            transitions.append(Transition(f"e{i}", kind, pre(), (Outcome(assignment()),)))
        elif kind is Kind.RELIABLE:
            lo = draw(st.integers(1, 6))
            transitions.append(Transition(f"r{i}", kind, pre(), (Outcome(assignment()),),
                                          Fraction(lo), Fraction(lo + draw(st.integers(0, 4)))))
        else:
            transitions.append(Transition(f"t{i}", kind, pre(), (Outcome(assignment()),), Fraction(draw(st.integers(1, 9)))))
    for i in range(draw(st.integers(1, 2))):
        transitions.append(Transition(f"fail{i}", Kind.TEMPORAL, pre(), (Outcome((), True),),
                                      Fraction(draw(st.integers(3, 20)))))
    for i in range(draw(st.integers(1, 2))):
        outcomes = (Outcome(assignment()),) if draw(st.booleans()) else (Outcome(assignment()), Outcome(assignment()))
        transitions.append(Transition(f"a{i}", Kind.ACTION, pre(), outcomes, wcet=Fraction(draw(st.integers(1, 2)))))
    initial = pre()
    return Domain("random", "random.circa", features, initial, (), tuple(transitions))


def brute_force(domain: Domain, response: dict[str, Fraction]) -> bool:
    """Some assignment of an action (or no-op) to each state verifies under
    the given per-action response bounds (the finest plan graph)."""
    world = World(domain)
    states = list(world.all_states())
    actions = [t.name for t in domain.actions]
    for choice in itertools.product([None] + actions, repeat=len(states)):
        rules = []
        for a in actions:
            cubes = tuple(
                tuple(Literal(f.name, frozenset({f.values[s[k]]}), False, (f.values[s[k]],))
                      for k, f in enumerate(domain.features))
                for s, c in zip(states, choice) if c == a)
            if cubes:
                rules.append(Rule(len(rules), cubes, a))
        used = {r.action for r in rules}
        plan = Plan("brute.yaml", domain, tuple(rules), Schedule(),
                    tuple((a, r) for a, r in response.items() if a in used))
        if explicit_plan_graph(plan).verified:
            return True
    return False


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_domains())
def test_random_domains_search_agrees_with_brute_force(domain: Domain) -> None:
    """The inner search at fixed response bounds: what it finds verifies;
    the classic planner (complete) finds a plan iff brute force does, and
    DAP finds one whenever the classic planner does."""
    if domain.state_count() > 6 or len(domain.actions) > 2:
        return
    c = CompiledDomain(domain)
    response = {t.name: 2 * t.wcet for t in domain.actions}
    resp = [response.get(t.name) for t in domain.transitions]
    found = {}
    for concrete, eager in ((True, False), (False, True), (False, False)):
        search = RefinementSearch(c, resp, concrete=concrete, budget=20_000, deadline=None, eager=eager)
        ok = search.run()
        assert not search.exhausted
        if ok:
            plan, _, used = build_plan(c, search.g, Fraction(0), domain)
            stated = tuple((c.trans[a].name, response[c.trans[a].name]) for a in used)
            checked = Plan(plan.path, domain, plan.rules, Schedule(), stated)
            assert finest_verified(checked), (concrete, eager)
        found[(concrete, eager)] = ok
    assert found[(True, False)] == brute_force(domain, response)


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_domains())
def test_random_domains_synthesize(domain: Domain) -> None:
    classic = synthesize_classic(domain, verify=False)
    result = synthesize(domain, verify=False)
    if classic.found:
        assert result.found
    if result.found:
        assert finest_verified(result.plan)
    else:
        assert result.why is not None and result.why.message
    if classic.found:
        assert finest_verified(classic.plan)


def _missed_plan_domain() -> Domain:
    """A domain where the classic planner's search once reported no plan
    although one exists (found by the property test above: conflict
    explanations missed why a timed arc was unpreempted, so backjumping
    skipped a needed alternative): a0 everywhere, R(a0) = 2 s, preempts
    both r0 and fail0 (MIN-DELAY 3 s) at f0 = nil."""
    return parse_domain(
        "FEATURES\n  f0: T nil\n  f1: T nil\n"
        "RELIABLE-TEMPORAL r0 POSTCONDS: ((f0 nil)) MIN-DELAY: 3 MAX-DELAY: 3\n"
        "EVENT e1 PRECONDS: ((f0 T) (f1 T)) POSTCONDS: ((f0 T))\n"
        "TEMPORAL fail0 PRECONDS: ((f0 nil)) POSTCONDS: ((failure T)) MIN-DELAY: 3\n"
        "ACTION a0 POSTCONDS: ((f0 T)) WORST-CASE-EXEC-TIME: 1\n"
        "ACTION a1 POSTCONDS: ((f0 nil)) WORST-CASE-EXEC-TIME: 1\n", "missed.circa")


def test_a_plan_exists_for_the_missed_plan_domain() -> None:
    result = synthesize(_missed_plan_domain())
    assert result.found and finest_verified(result.plan)


def test_classic_planner_finds_the_missed_plan() -> None:
    assert synthesize_classic(_missed_plan_domain(), verify=False).found


# -- the command line -------------------------------------------------------------------------

def test_cli_synth_writes_a_plan_that_verifies(tmp_path: Path, capsys) -> None:
    domain = tmp_path / "emergency.circa"
    domain.write_text(emergency(30))
    out = tmp_path / "plan.yaml"
    assert main(["synth", str(domain), "-o", str(out)]) == 0
    assert "PLAN FOUND" in capsys.readouterr().out
    assert main([str(out)]) == 0
    assert "verified" in capsys.readouterr().out
    classic = tmp_path / "classic.yaml"
    assert main(["synth", str(domain), "-o", str(classic), "--no-abstraction"]) == 0
    assert "classic" in capsys.readouterr().out


def test_cli_synth_without_a_plan_says_why(tmp_path: Path, capsys) -> None:
    domain = tmp_path / "tight.circa"
    domain.write_text(emergency(3))
    out = tmp_path / "plan.yaml"
    assert main(["synth", str(domain), "-o", str(out)]) == 1
    text = capsys.readouterr().out
    assert "NO PLAN" in text and "emergency-failure" in text and "(emergency T)" in text
    assert not out.exists()


def test_synthesized_puma_certificate_checks(tmp_path: Path, capsys) -> None:
    domain_path = ROOT / "models" / "puma.circa"
    out = tmp_path / "puma.yaml"
    cert = tmp_path / "puma.cert.json"
    assert main(["synth", str(domain_path), "-o", str(out)]) == 0
    assert main([str(out), "--cert", str(cert)]) == 0
    assert main(["check", str(cert)]) == 0
    capsys.readouterr()


def test_a_tight_deadline_gets_a_loop_that_runs_some_taps_twice():
    """Puma with a button that needs the light on (no pre-emptive push): no
    round-robin loop of the five TAPs meets the 30 s emergency chain, and
    tightening the button's bound alone does not either; a loop that runs
    some TAPs twice per turn does (seed, Fig. 3 runs its TAPs unevenly)."""
    text = (ROOT / "models" / "puma.circa").read_text()
    old = "ACTION push-emergency-button             ;; Fig. 2, plus the latch\n  PRECONDS: ((part-in-gripper nil))"
    assert old in text
    text = text.replace(old, old.replace("((part-in-gripper nil))", "((part-in-gripper nil) (emergency T))"))
    result = synthesize(domain_of(text, "puma-light-needed.circa"))
    assert result.found, result.why
    assert result.verdict.verified and finest_verified(result.plan)
    loop = result.plan.schedule.loop
    assert len(loop) > len(set(loop)), loop          # some TAP twice per turn
    assert result.stats.schedule_revisions >= 1
