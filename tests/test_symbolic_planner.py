"""The symbolic phase of the planner (issue 15): actions assigned to regions.

What a user checks: ``circa-verify synth`` on the alarms family from the
domain alone writes a plan that verifies, with one rule per alarm; the rules
are the regions "alarm k on and every lower alarm not on"; the phase
backtracks when an assignment leads to a dead end and gives up (the
portfolio answering instead) where one-step regions do not suffice; what it
finds verifies on the reference plan graph and exists by brute force.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from circa_verify.cli import main
from circa_verify.language.families import alarms_domain_only, alarms_min_whole_deadline
from circa_verify.language.grammar import load_domain, parse_domain
from circa_verify.language.plan import load_plan
from circa_verify.latency.engine import verify_latency
from circa_verify.synthesis.planner import synthesize, synthesize_classic
from circa_verify.symbolic import BACKENDS, available_backends
from circa_verify.synthesis.symbolic import symbolic_plan

from test_dap import brute_force, finest_verified, small_domains

ROOT = Path(__file__).resolve().parent.parent


def alarms(n: int, deadline: int | None = None):
    text = alarms_domain_only(n, alarms_min_whole_deadline(n) if deadline is None else deadline)[0]
    return parse_domain(text, f"alarms-{n}.circa")


def allowed(rule, feature: str) -> set[str] | None:
    """The values rule's one cube allows ``feature`` (None: unconstrained)."""
    (cube,) = rule.test
    for literal in cube:
        if literal.feature == feature:
            return set(literal.allowed)
    return None


@pytest.mark.parametrize("n", [4, 5, 6])
def test_alarms_rules_are_the_lowest_ringing_alarm_regions(n: int) -> None:
    out = symbolic_plan(alarms(n))
    assert out.plan is not None, out.why
    rules = out.plan.rules
    assert [r.action for r in rules] == [f"answer-{k}" for k in range(1, n + 1)]
    for k, rule in enumerate(rules, start=1):
        assert len(rule.test) == 1 and len(rule.test[0]) == k      # one cube of k literals
        assert allowed(rule, f"alarm-{k}") == {"on"}
        for j in range(1, k):
            assert allowed(rule, f"alarm-{j}") == {"off", "handled"}
        for j in range(k + 1, n + 1):
            assert allowed(rule, f"alarm-{j}") is None
    # one fixpoint per rule added, one more that shows no threat
    assert out.steps == n + 1 and out.backtracks == 0
    assert out.reached_states == 3 ** n
    assert verify_latency(out.plan).verified


def test_alarms_deadline_at_the_threshold_gives_up() -> None:
    """At ``D*`` itself no controller meets the latency bounds: the phase
    finds none and says why (the classic planner decides it)."""
    n = 3
    out = symbolic_plan(alarms(n, alarms_min_whole_deadline(n) - 1))
    assert out.plan is None
    assert "alarm-3-missed" in out.why and "region of a rule" in out.why
    assert not synthesize_classic(alarms(n, alarms_min_whole_deadline(n) - 1), verify=False).found


@pytest.mark.parametrize("n", [5, 6])
def test_portfolio_answers_alarms_with_the_symbolic_phase(n: int) -> None:
    result = synthesize(alarms(n))
    assert result.found and result.stats.phase == "symbolic"
    assert result.verdict.verified and result.stats.verified_by == "latency"
    assert result.stats.taps == n and len(result.plan.rules) == n
    assert result.stats.symbolic_steps == n + 1
    assert result.goals is not None and result.goals.reachable


@pytest.mark.parametrize("n", [4, 5, 6])
def test_cli_synth_alarms_from_the_domain_alone(n: int, tmp_path: Path, capsys) -> None:
    domain_text, _ = alarms_domain_only(n, alarms_min_whole_deadline(n))
    domain = tmp_path / f"alarms-{n}.circa"
    domain.write_text(domain_text)
    out = tmp_path / "plan.yaml"
    assert main(["synth", str(domain), "-o", str(out)]) == 0
    assert "PLAN FOUND" in capsys.readouterr().out
    plan = load_plan(str(out))
    assert len(plan.rules) == n
    assert verify_latency(plan).verified
    assert main([str(out)]) == 0
    assert "verified" in capsys.readouterr().out


SLOW_THEN_FAST = """
FEATURES
  x: off on
INITIAL ((x off))
EVENT rings PRECONDS: ((x off)) POSTCONDS: ((x on))
TEMPORAL missed PRECONDS: ((x on)) POSTCONDS: ((failure T)) MIN-DELAY: 10
ACTION slow-answer PRECONDS: ((x on)) POSTCONDS: ((x off)) WORST-CASE-EXEC-TIME: 20
ACTION fast-answer PRECONDS: ((x on)) POSTCONDS: ((x off)) WORST-CASE-EXEC-TIME: 1
"""


def test_a_dead_end_is_undone_and_the_next_action_tried() -> None:
    out = symbolic_plan(parse_domain(SLOW_THEN_FAST, "slow.circa"))
    assert out.plan is not None and out.backtracks == 1
    assert [r.action for r in out.plan.rules] == ["fast-answer"]
    assert finest_verified(out.plan)


def test_puma_needs_more_than_one_step_regions() -> None:
    """The emergency is answered after the gripper lets go (two actions):
    the phase gives up, and the portfolio's DAP answers as before."""
    domain = load_domain(str(ROOT / "models" / "puma.circa"))
    out = symbolic_plan(domain)
    assert out.plan is None and "emergency-failure" in out.why
    assert synthesize(domain, verify=False).stats.phase == "eager"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_domains())
def test_random_domains_symbolic_plans_verify_and_exist(domain) -> None:
    """What the phase finds verifies on the reference (explicit) plan graph,
    and a plan exists by brute force (each action at its best bound, which
    a round-robin loop's bounds never beat); the classic planner finds one."""
    out = symbolic_plan(domain)
    if out.plan is None:
        assert out.why
        return
    assert finest_verified(out.plan)
    assert synthesize_classic(domain, verify=False).found
    if domain.state_count() <= 6 and len(domain.actions) <= 2:
        assert brute_force(domain, {t.name: 2 * t.wcet for t in domain.actions})


def test_the_test_time_counts_in_every_response_bound() -> None:
    """R = (n + 1) * (test_time + wcet): the deadline made for a zero test
    time is too short with one, the one made for the test time is not."""
    tenth = Fraction(1, 10)
    assert symbolic_plan(alarms(3), test_time=tenth).plan is None
    text = alarms_domain_only(3, alarms_min_whole_deadline(3, test_time=tenth))[0]
    out = symbolic_plan(parse_domain(text, "alarms-3.circa"), test_time=tenth)
    assert out.plan is not None and out.plan.schedule.test_time == tenth
    assert verify_latency(out.plan).verified


@pytest.mark.parametrize("backend", [pytest.param(name, marks=pytest.mark.skipif(
    name not in available_backends(), reason=f"{name} is not installed")) for name in BACKENDS])
def test_every_backend_gives_the_same_rules(backend: str) -> None:
    reference = symbolic_plan(alarms(4))
    out = symbolic_plan(alarms(4), backend=backend)
    assert out.plan is not None and out.plan.rules == reference.plan.rules


def test_when_the_symbolic_phase_gives_up_the_classic_planner_answers() -> None:
    """Cassini: eager DAP's first round fails, the symbolic phase is tried
    and gives up (no single action helps against the attitude loss), and
    the classic phase answers with the plan it found before issue 15."""
    domain = load_domain(str(ROOT / "models" / "cassini.circa"))
    result = synthesize(domain)
    before = synthesize(domain, symbolic=False)
    assert result.stats.symbolic_steps > 0 and before.stats.symbolic_steps == 0
    assert result.stats.phase == before.stats.phase == "classic"
    assert result.verdict.verified
    assert result.plan.rules == before.plan.rules
