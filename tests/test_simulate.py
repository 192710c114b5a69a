"""The RTS simulator (issue 8): what a user checks after a proof.

A simulation must never show a failure for a plan the exact engine verifies,
must find the failures of plans that fail for ordinary timings (ghost, fig2,
handover-split, selfloop), must be reproducible from its seed, and every
failing run it prints must be a genuine run of the world (it replays). The
plans are the shared ``tests/cases/``, with the simulator column of
``tests/cases/expected.yaml``. The full 10,000-run figures live in
``benchmarks/bench_simulate.py``.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from circa_verify.semantics.bounds import response_bounds
from circa_verify.language.errors import InputError
from circa_verify.language.plan import load_plan
from circa_verify.reports.text import render_trace
from circa_verify.reports.simulation import render_simulation
from circa_verify.simulator.engine import simulate
from circa_verify.simulator.replay import replay_trace
from circa_verify.simulator.timing import default_horizon, largest_finite_bound

from casebook import CASES, SIMULATOR, stem


def plan_of(name: str):
    return load_plan(str(CASES / f"{name}.yaml"))


# plans the exact semantics verifies (iru-margin and handover-one-rule only
# the exact engine can prove; two-taps-stated claims an R its loop does not
# deliver, but the loop is still fast enough)
SAFE = sorted(stem(name) for name, seen in SIMULATOR.items() if seen == "safe")
# plans that fail for ordinary timings, with the reason a user sees
FAILING = {stem(name): seen for name, seen in SIMULATOR.items() if seen not in ("safe", "tie")}


@pytest.mark.parametrize("name", SAFE)
def test_no_failure_for_a_verified_plan(name):
    plan = plan_of(name)
    report = simulate(plan, runs=300, seed=11)
    assert report.failures == 0, render_simulation(report)
    assert report.traces == ()
    # the world and the controller did run: responses were observed
    assert report.transition_count("action") > 0
    assert all(r.count > 0 for r in report.responses)
    assert report.simulated_time == report.runs * report.horizon


@pytest.mark.parametrize("name", sorted(FAILING))
def test_failure_found_with_its_reason(name):
    plan = plan_of(name)
    report = simulate(plan, runs=200, seed=5)
    assert report.failures > 0
    assert len(report.failing_runs) == report.failures
    kinds = {trace.reason.kind for trace in report.traces}
    assert FAILING[name] in kinds, kinds
    for trace in report.traces:
        assert trace.engine == "simulate"
        assert all(step.delay is not None and step.delay >= 0 for step in trace.steps)


def test_ghost_failure_is_a_late_landing():
    report = simulate(plan_of("ghost"), runs=50, seed=1, stop_at_first=True)
    assert report.failures == 1 and report.runs <= 50
    trace = report.traces[0]
    last = trace.steps[-1]
    assert last.transition == "switch-off" and last.kind == "ghost" and last.state is None
    # the light went out by itself while switch-off was executing
    assert any(step.transition == "light-flickers-off" and step.ghost == "switch-off" for step in trace.steps)
    assert trace.reason.precondition == "(light T)"


def test_fig2_failure_is_the_missed_deadline():
    report = simulate(plan_of("fig2"), runs=50, seed=1, stop_at_first=True)
    trace = report.traces[0]
    assert trace.reason.kind == "deadline" and trace.reason.transition == "emergency-failure"
    assert trace.reason.left >= trace.reason.right == Fraction(30)
    # no rule can push the button: a part is in the gripper when the light is on
    assert trace.steps[-1].state is None
    before = dict(trace.initial)
    for step in trace.steps[:-1]:
        before = dict(step.state)
    assert before["emergency"] == "T" and before["part-in-gripper"] == "T"
    assert sum(step.delay for step in trace.steps) >= 30


def test_every_failing_run_replays_to_failure():
    """A simulated failure is a real run: the replay's own clocks accept
    every step (guards, MIN-DELAYs, R bounds) and reach FAILURE."""
    for name in FAILING:
        plan = plan_of(name)
        report = simulate(plan, runs=100, seed=3, keep_traces=5)
        assert report.traces
        for trace in report.traces:
            replayed = replay_trace(plan, trace)
            assert replayed.failed, render_simulation(replayed)
            assert all(check.ok for check in replayed.replay)


def test_replay_rejects_an_impossible_run():
    plan = plan_of("fig2")
    trace = simulate(plan, runs=50, seed=1, stop_at_first=True).traces[0]
    # squeeze the run: the deadline transition now fires before its MIN-DELAY
    from dataclasses import replace

    squeezed = replace(trace, steps=tuple(replace(step, delay=step.delay / 4) for step in trace.steps))
    replayed = replay_trace(plan, squeezed)
    assert not replayed.failed
    assert any(not check.ok and "MIN-DELAY" in check.message for check in replayed.replay)
    assert "did NOT happen" in render_simulation(replayed)


def test_reproducible_from_the_seed():
    plan = plan_of("ghost")
    first = simulate(plan, runs=60, seed=42)
    again = simulate(plan, runs=60, seed=42)
    assert first == again
    other = simulate(plan, runs=60, seed=43)
    assert (other.simulated_time, other.failing_runs) != (first.simulated_time, first.failing_runs)


def test_a_failing_run_can_be_repeated_alone():
    plan = plan_of("handover-split")
    report = simulate(plan, runs=100, seed=9)
    k = report.failing_runs[0]
    alone = simulate(plan, runs=1, seed=9, first_run=k)
    assert alone.failures == 1 and alone.failing_runs == (k,)
    assert alone.traces[0] == report.traces[0]


def test_default_horizon_is_three_times_the_largest_bound():
    plan = plan_of("emergency")
    assert largest_finite_bound(plan) == 30
    assert default_horizon(plan) == 90
    assert simulate(plan, runs=2, seed=0).horizon == 90
    # the response bound counts: a stated R larger than every delay
    tight = plan_of("emergency-tight")
    assert max(response_bounds(tight)) == Fraction(29999, 1000)
    assert default_horizon(tight) == 90
    assert simulate(plan, runs=2, seed=0, horizon=Fraction(7)).horizon == 7


def test_worst_response_stays_within_the_loops_bound():
    plan = plan_of("two-taps")
    report = simulate(plan, runs=300, seed=2)
    bounds = response_bounds(plan)
    assert [r.bound for r in report.responses] == list(bounds) == [Fraction(23, 10), Fraction(17, 5)]
    for r in report.responses:
        assert r.count > 0 and r.worst is not None and 0 < r.worst <= r.bound and not r.exceeded
    assert report.tests > report.transition_count("action")  # failed tests are counted too


def test_a_stated_bound_the_loop_cannot_keep_is_flagged():
    report = simulate(plan_of("two-taps-stated"), runs=300, seed=2)
    flagged = [r for r in report.responses if r.exceeded]
    assert [r.action for r in flagged] == ["clear-a"]
    assert flagged[0].bound == Fraction(7, 10) and flagged[0].worst > Fraction(7, 10)
    text = render_simulation(report)
    assert "EXCEEDS R" in text and "warning: rule 0 (clear-a)" in text


def test_reliable_temporals_fire_within_their_bounds():
    """iru-loose fails only when warming is late; each failing run warms
    (if at all) between MIN-DELAY 5 s and MAX-DELAY 8 s after powering."""
    plan = plan_of("iru-loose")
    report = simulate(plan, runs=300, seed=4, keep_traces=20)
    assert report.failures > 0
    for trace in report.traces:
        time = Fraction(0)
        powered = None
        for step in trace.steps:
            time += step.delay
            if step.transition == "power-iru":
                powered = time
            if step.transition == "iru-warms":
                assert powered is not None and 5 <= time - powered <= 8
        assert trace.reason.transition == "lost-in-space"


def test_distributions_are_settable_and_documented():
    plan = plan_of("ghost")
    slow = simulate(plan, runs=100, seed=1, event_mean=Fraction(100))
    fast = simulate(plan, runs=100, seed=1, event_mean=Fraction(1, 2))
    # rare events: few episodes, few ghosts; frequent flickers: many ghosts
    assert slow.transition_count("event") < fast.transition_count("event")
    assert fast.failures > slow.failures
    assert "mean 100 s" in render_simulation(slow)
    uniform = simulate(plan_of("iru-loose"), runs=50, seed=1, temporal_shape="uniform", temporal_mean=Fraction(1))
    assert uniform.distributions.temporal_shape == "uniform"
    with pytest.raises(InputError):
        simulate(plan, runs=10, seed=1, temporal_shape="gamma")
    with pytest.raises(InputError):
        simulate(plan, runs=0, seed=1)


def test_progress_is_reported():
    seen: list[int] = []
    simulate(plan_of("emergency"), runs=250, seed=1, progress=seen.append)
    assert seen and seen[-1] == 250 and seen == sorted(seen)


def test_summary_table_and_traces_in_the_verifiers_format():
    plan = plan_of("ghost")
    report = simulate(plan, runs=40, seed=1, keep_traces=2)
    text = render_simulation(report)
    for words in ("runs", "simulated time", "events fired", "ghost landings", "failures", "worst observed response",
                  "FAILURE SEEN"):
        assert words in text
    # the failing runs print exactly as the shared renderer prints a trace
    assert render_trace(plan, report.traces[0]) in text
    quiet = render_simulation(simulate(plan_of("emergency"), runs=20, seed=1))
    assert "no failure seen in 20 runs" in quiet and "Counterexample" not in quiet


def test_a_plan_without_controller_is_bad_input(tmp_path):
    (tmp_path / "d.circa").write_text((CASES / "emergency.circa").read_text())
    (tmp_path / "p.yaml").write_text("domain: d.circa\n")
    with pytest.raises(InputError):
        simulate(load_plan(str(tmp_path / "p.yaml")), runs=5, seed=0)


def test_cli_simulate_exit_codes(capsys):
    from circa_verify.cli import main

    assert main(["simulate", str(CASES / "emergency.yaml"), "--runs", "30", "--seed", "1"]) == 0
    assert "no failure seen" in capsys.readouterr().out
    assert main(["simulate", str(CASES / "ghost.yaml"), "--runs", "30", "--seed", "1"]) == 1
    out = capsys.readouterr().out
    assert "FAILURE SEEN" in out and "inappropriate action" in out


def test_ghosts_arise_from_the_timing_alone():
    """ghost-benign: the light flickers off while switch-off executes, the
    late switch-off lands anyway, harmlessly (its precondition is empty)."""
    report = simulate(plan_of("ghost-benign"), runs=200, seed=8)
    assert report.failures == 0
    assert report.transition_count("ghost") > 0
    # in ghost.yaml the same timing is fatal, and only ghost landings kill
    fatal = simulate(plan_of("ghost"), runs=200, seed=8, keep_traces=50)
    assert fatal.failures > 0
    assert all(t.steps[-1].kind == "ghost" for t in fatal.traces)


def test_quiet_prints_one_line(capsys):
    from circa_verify.cli import main

    assert main(["simulate", str(CASES / "iru.yaml"), "--runs", "5", "--seed", "1", "--quiet"]) == 0
    assert capsys.readouterr().out.strip().endswith("no failure seen in 5 runs (seed 1)")
    assert main(["simulate", str(CASES / "ghost.yaml"), "--runs", "50", "--seed", "1", "--quiet"]) == 1
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and "FAILURE seen in" in out[0] and "of 50 runs" in out[0]


def test_a_self_loop_action_is_named_as_what_keeps_the_clock_running():
    """selfloop: log acts again and again but never disables burn-out; the
    reason says so, not that the rule 'had not acted'."""
    report = simulate(plan_of("selfloop"), runs=50, seed=7, stop_at_first=True)
    message = report.traces[0].reason.message
    assert "rule 0 (log) leaves burn-out enabled, so its clock keeps running" in message
    assert "had not acted" not in message


def test_json_report_carries_the_summary_and_the_failing_runs(capsys):
    import json

    from circa_verify.cli import main

    assert main(["simulate", str(CASES / "ghost.yaml"), "--runs", "20", "--seed", "1", "--format", "json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["runs"] == 20 and data["failures"] == len(data["failing_runs"]) > 0
    assert data["reasons"] == {"inappropriate-action": data["failures"]}
    assert data["traces"] and data["traces"][0]["reason"]["kind"] == "inappropriate-action"
    assert all(Fraction(r["worst"]) <= Fraction(r["bound"]) for r in data["responses"] if r["worst"])
    # the same runs as the text report (same seed)
    assert main(["simulate", str(CASES / "ghost.yaml"), "--runs", "20", "--seed", "1", "--quiet"]) == 1
    assert f"FAILURE seen in {data['failures']} of 20 runs" in capsys.readouterr().out
