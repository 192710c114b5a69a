"""Messages that said the wrong thing (issue 12, item 5): each names the
real reason, the file at fault and, where one exists, what to do.
(Non-ASCII names are cases of tests/located-errors.yaml.)"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from circa_verify.cli import main


def test_taps_of_a_plan_that_does_not_verify_says_so(work, capsys):
    out = work / "out.yaml"
    assert main(["taps", str(work / "emergency-tie.yaml"), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "does not verify" in err and "no loop meets every Max-per" not in err
    assert not out.exists()


def test_a_zone_violation_says_nothing_of_a_proof_it_does_not_have(work, capsys):
    plan = work / "tie.yaml"
    plan.write_text((work / "emergency-tie.yaml").read_text() + "certificate: tie.cert.json\n")
    assert main([str(plan), "--engine", "zone"]) == 1
    captured = capsys.readouterr()
    assert "VIOLATION" in captured.out
    assert "not written over" not in captured.err and "proof" not in captured.err
    assert not (work / "tie.cert.json").exists()


def test_a_zone_proof_of_a_latency_certificate_plan_says_where_it_is_not_written(work, capsys):
    plan = work / "ok.yaml"
    plan.write_text((work / "emergency.yaml").read_text() + "certificate: ok.cert.json\n")
    assert main([str(plan), "--engine", "zone"]) == 0
    assert "the zone engine's proof is not written over" in capsys.readouterr().err
    assert not (work / "ok.cert.json").exists()


@pytest.mark.parametrize("command", [[], ["verify"], ["taps"], ["export", "--to", "tchecker", "-o", "m.tck"],
                                     ["simulate"]])
def test_a_domain_given_where_a_plan_is_wanted(work, capsys, command):
    domain = str(work / "emergency.circa")
    argv = command[:1] + [domain] + command[1:] if command else [domain]
    assert main(argv) == 2
    err = capsys.readouterr().err
    name = command[0] if command else "verify"
    assert f"{name} takes a plan (.yaml); {domain} is a domain: lint it, or synth it with `circa-verify synth`" in err
    assert "YAML" not in err


def test_a_plan_given_to_synth_is_told_to_verify(work, capsys):
    plan = str(work / "emergency.yaml")
    assert main(["synth", plan, "-o", str(work / "p.yaml")]) == 2
    assert f"synth takes a domain (.circa); {plan} is a plan" in capsys.readouterr().err


@pytest.mark.parametrize("argv, said", [
    (["verfy", "x.yaml"], "unknown command 'verfy' (did you mean verify?)"),
    (["chek"], "unknown command 'chek' (did you mean check?)"),
    (["--engine", "zone", "verfy", "x.yaml"], "unknown command 'verfy' (did you mean verify?)"),
    (["Lint", "x.circa"], "unknown command 'Lint' (did you mean lint?)"),
    (["frobnicate", "x.yaml"], "unknown command 'frobnicate', and no file of that name"),
])
def test_an_unknown_command_is_not_read_as_a_plan(capsys, argv, said):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert said in err and "no such plan file" not in err


def test_a_plan_alone_and_options_before_it_still_verify(work, capsys):
    plan = str(work / "emergency.yaml")
    assert main([plan, "--no-cert"]) == 0
    assert main(["--engine", "zone", plan, "--no-cert"]) == 0
    assert main(["--quiet", plan, "--no-cert"]) == 0
    assert "verified" in capsys.readouterr().out


def test_a_missing_plan_file_is_still_a_missing_plan_file(work, capsys):
    assert main([str(work / "nope.yaml")]) == 2
    assert "no such plan file" in capsys.readouterr().err


def test_a_replay_file_that_is_not_utf8_is_a_located_error(work, capsys):
    trace = work / "t.json"
    trace.write_bytes(b'{"steps": \xff}')
    assert main(["simulate", str(work / "emergency.yaml"), "--replay", str(trace)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{trace}:1:11: error: ") and "UTF-8" in err


@pytest.mark.parametrize("content", [
    "[1, 2]",
    "{}",
    '{"steps": [{"delay": "1"}]}',
    '{"steps": [{"transition": "emergency-alert", "delay": "1s"}]}',
    '{"initial": {"nothing": "T"}, "steps": []}',
])
def test_every_replay_error_names_its_file(work, capsys, content):
    trace = work / "t.json"
    trace.write_text(content)
    assert main(["simulate", str(work / "emergency.yaml"), "--replay", str(trace)]) == 2
    err = capsys.readouterr().err
    assert str(trace) in err and "Traceback" not in err


def test_a_replay_file_that_is_not_json_is_located_before_the_word_error(work, capsys):
    trace = work / "t.json"
    trace.write_text("not json\n")
    assert main(["simulate", str(work / "emergency.yaml"), "--replay", str(trace)]) == 2
    assert capsys.readouterr().err.startswith(f"{trace}:1:1: error: not a JSON trace")


def test_a_counterexample_check_names_its_file(work, capsys):
    trace = work / "t.json"
    trace.write_text(json.dumps({"plan": "emergency.yaml", "steps": [{"delay": "1"}]}))
    assert main(["check", str(trace)]) == 2
    assert f"{trace}: step 1 has no transition" in capsys.readouterr().err
