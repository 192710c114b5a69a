"""The command line as a user meets it: exit codes, located errors, outputs.

Every test calls ``main(argv)`` in-process (STYLE.md: mypy's main) and
checks what a user would check: the exit status, what is printed, and the
files written (or, for inputs, not overwritten).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from circa_verify import api, cli
from circa_verify.cli import main
from circa_verify.language.errors import EngineUnavailable

# ``work`` (conftest.py): a fresh folder with every case of tests/cases


def test_help_of_every_command_exits_zero(capsys):
    assert main(["--help"]) == 0
    for command in cli.COMMANDS:
        assert main([command, "--help"]) == 0
    out = capsys.readouterr().out
    assert "usage: circa-verify simulate" in out and "--replay" in out
    assert "--engine" in out and "--backend" in out


def test_no_arguments_is_bad_input(capsys):
    assert main([]) == 2
    assert "usage" in capsys.readouterr().err


def test_unknown_command_suggests_the_closest(capsys):
    assert main(["lnt", "x.circa"]) == 2
    assert "did you mean lint?" in capsys.readouterr().err


def test_unknown_option_is_bad_input_without_traceback(capsys):
    assert main(["verify", "plan.yaml", "--engine", "quantum"]) == 2
    err = capsys.readouterr().err
    assert "invalid choice" in err and "latency" in err and "Traceback" not in err


def test_missing_plan_file_is_bad_input(work, capsys):
    assert main([str(work / "nowhere.yaml")]) == 2
    err = capsys.readouterr().err
    assert "nowhere.yaml" in err and "Traceback" not in err


def test_misspelt_feature_in_plan_is_located(work, capsys):
    assert main([str(work / "bad-name.yaml")]) == 2
    err = capsys.readouterr().err
    assert f"{work / 'bad-name.yaml'}:3:" in err
    assert "did you mean emergency?" in err
    assert "^" in err


def test_verified_plan_exits_zero_and_violation_exits_one(work, capsys):
    assert main([str(work / "emergency.yaml")]) == 0
    assert "verified" in capsys.readouterr().out.lower()
    assert main([str(work / "emergency-tie.yaml")]) == 1
    out = capsys.readouterr().out
    assert "30 s is not < L_min(emergency-failure) = 30 s" in out


def test_engine_option_overrides_the_default(work):
    assert main([str(work / "handover-one-ack.yaml")]) == 1
    assert main([str(work / "handover-one-ack.yaml"), "--engine", "zone"]) == 0


def test_json_output_is_json_with_the_trace(work, capsys):
    assert main([str(work / "emergency-tie.yaml"), "--format", "json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["verdict"] == "violation"
    assert data["trace"]["steps"]


def test_certificate_written_then_checked_then_stale(work, capsys):
    cert = work / "emergency.cert.json"
    assert main([str(work / "emergency.yaml"), "--cert", str(cert)]) == 0
    first = cert.read_bytes()
    assert main([str(work / "emergency.yaml"), "--cert", str(cert)]) == 0
    assert cert.read_bytes() == first, "certificates must be byte-identical across runs"
    assert main(["check", str(cert)]) == 0
    domain = work / "emergency.circa"
    domain.write_text(domain.read_text().replace("30 [seconds]", "20 [seconds]"))
    capsys.readouterr()
    assert main(["check", str(cert)]) == 1
    assert "INVALID" in capsys.readouterr().out


def test_internal_error_exits_three_with_an_apology(work, capsys, monkeypatch):
    def broken(path):
        raise RuntimeError("boom")

    monkeypatch.setattr(api, "load_plan", broken)
    assert main([str(work / "emergency.yaml")]) == 3
    err = capsys.readouterr().err
    assert "internal error" in err and "--debug" in err and "Traceback" not in err
    assert main([str(work / "emergency.yaml"), "--debug"]) == 3
    assert "Traceback" in capsys.readouterr().err


def test_a_missing_program_exits_three_saying_so(work, capsys, monkeypatch):
    # every engine ships with circa_verify; a program it runs (Graphviz's
    # dot) may be missing, and that is exit 3, not bad input
    def unavailable(plan, engine=None, backend="auto", **options):
        raise EngineUnavailable("the teleporter is not available on this machine")

    monkeypatch.setattr(api, "verify", unavailable)
    assert main([str(work / "emergency.yaml")]) == 3
    assert "the teleporter is not available" in capsys.readouterr().err


def test_outputs_never_overwrite_an_input(work, capsys):
    plan = work / "emergency.yaml"
    before = plan.read_bytes()
    assert main(["verify", str(plan), "-o", str(plan)]) == 2
    assert plan.read_bytes() == before
    assert "refusing to overwrite" in capsys.readouterr().err


def test_lint_prints_a_summary(work, capsys):
    assert main(["lint", str(work / "emergency.circa"), str(work / "emergency.yaml")]) == 0
    out = capsys.readouterr().out
    assert "emergency-failure" in out and "push-emergency-button" in out


def test_python_dash_m_entry_point_exists():
    import importlib.util

    assert importlib.util.find_spec("circa_verify.__main__") is not None


def test_check_replays_a_zone_counterexample_and_rejects_a_tampered_one(work, capsys):
    plan = work / "emergency-tie.yaml"
    assert main([str(plan), "--engine", "zone", "--format", "json"]) == 1
    data = json.loads(capsys.readouterr().out)
    trace = work / "trace.json"
    trace.write_text(json.dumps(data))
    assert main(["check", str(trace), "--plan", str(plan)]) == 0
    assert "valid counterexample" in capsys.readouterr().out
    data["trace"]["steps"][-1]["delay"] = "1"
    trace.write_text(json.dumps(data))
    assert main(["check", str(trace), "--plan", str(plan)]) == 1
    assert "INVALID counterexample" in capsys.readouterr().out


def test_check_of_a_zone_certificate(work, capsys):
    cert = work / "zone.cert.json"
    assert main([str(work / "handover-one-ack.yaml"), "--engine", "zone", "--cert", str(cert)]) == 0
    assert main(["check", str(cert)]) == 0
    data = json.loads(cert.read_text())
    assert data["engine"] == "zone"


def test_no_cert_writes_nothing(work):
    plan = work / "emergency.yaml"
    plan.write_text(plan.read_text() + "certificate: emergency.cert.json\n")
    assert main([str(plan), "--no-cert"]) == 0
    assert not (work / "emergency.cert.json").exists()
    assert main([str(plan)]) == 0
    assert (work / "emergency.cert.json").exists()


def test_another_engine_does_not_replace_the_plans_certificate(work, capsys):
    plan = work / "emergency.yaml"
    plan.write_text(plan.read_text() + "certificate: emergency.cert.json\n")
    assert main([str(plan)]) == 0
    cert = work / "emergency.cert.json"
    latency_proof = cert.read_bytes()
    assert main([str(plan), "--engine", "zone"]) == 0
    assert cert.read_bytes() == latency_proof
    assert "use --cert" in capsys.readouterr().err


def test_several_plans_in_json_make_one_array(work, capsys):
    assert main([str(work / "emergency.yaml"), str(work / "emergency-tie.yaml"), "--format", "json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert [item["verdict"] for item in data] == ["verified", "violation"]


@pytest.mark.parametrize("body", [
    {"format": "circa-verify certificate 2", "files": {"domain": 5, "plan": "x"}},
    {"format": "circa-verify certificate 2", "files": {"domain": {"path": []}, "plan": {}}},
])
def test_a_garbled_certificate_is_invalid_not_an_internal_error(work, capsys, body):
    cert = work / "garbled.cert.json"
    cert.write_text(json.dumps(body))
    assert main(["check", str(cert)]) == 1
    assert "INVALID" in capsys.readouterr().out


def test_json_that_is_no_certificate_is_bad_input(work, capsys):
    cert = work / "list.json"
    cert.write_text("[1, 2, 3]")
    assert main(["check", str(cert)]) == 2
    assert "not a JSON certificate" in capsys.readouterr().err


def test_a_plan_without_controller_is_synthesized_verified_and_certified(work, capsys):
    plan = work / "open.yaml"
    plan.write_text("domain: emergency.circa\nschedule:\n  test-time: 10ms\ncertificate: open.cert.json\n")
    assert main([str(plan)]) == 0
    out = capsys.readouterr().out
    assert "PLAN FOUND" in out and "push-emergency-button" in out and "verified (latency engine)" in out
    cert = work / "open.cert.json"
    assert main(["check", str(cert)]) == 0
    data = json.loads(cert.read_text())
    assert data["synthesized"]["schedule"]["test-time"] == "10ms"
    data["synthesized"]["controller"][0]["do"] = "no-such-action"
    cert.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["check", str(cert)]) == 1
    assert "synthesized controller" in capsys.readouterr().out


def test_one_bad_plan_does_not_stop_the_others(work, capsys):
    status = main([str(work / "emergency-tie.yaml"), str(work / "bad-name.yaml"),
                   str(work / "emergency.yaml"), "--no-cert", "--quiet"])
    assert status == 2
    captured = capsys.readouterr()
    assert "emergency-tie.yaml: VIOLATION" in captured.out
    assert "emergency.yaml: verified" in captured.out
    assert "bad-name.yaml:3:" in captured.err


def test_zone_picture_says_it_is_the_latency_plan_graph(work):
    dot = work / "graph.dot"
    assert main([str(work / "handover-one-ack.yaml"), "--engine", "zone", "--dot", str(dot)]) == 0
    text = dot.read_text()
    assert text.startswith("digraph") and "latency plan graph" in text and "zone engine verified" in text


@pytest.mark.parametrize("argv, option, verdict", [
    (["synth", "{work}/emergency.circa", "-o", "{work}/missing/plan.yaml"], "-o", "PLAN FOUND"),
    (["{work}/emergency.yaml", "--cert", "{work}/missing/c.json"], "--cert", "verified"),
    (["taps", "{work}/emergency.yaml", "-o", "{work}/missing/t.yaml"], "-o", "TAP 0"),
    (["{work}/emergency.yaml", "--no-cert", "--dot", "{work}/missing/g.dot"], "--dot", "verified"),
    (["{work}/emergency.yaml", "--no-cert", "--format", "json", "-o", "{work}/missing/r.json"], "--output",
     '"verdict": "verified"'),
])
def test_an_unwritable_output_is_reported_after_the_verdict(work, capsys, argv, option, verdict):
    # INTERFACE.md section 3: an output path that cannot be written never costs the verdict
    assert main([word.format(work=work) for word in argv]) == 2
    captured = capsys.readouterr()
    assert verdict in captured.out
    assert f"error: {option}: cannot write" in captured.err and "does not exist" in captured.err
    assert not (work / "missing").exists()


def test_an_unwritable_export_is_refused_before_the_export(work, capsys):
    # export has no verdict to lose: its paths are checked first
    assert main(["export", str(work / "emergency.yaml"), "--to", "tchecker", "-o", str(work / "missing/m.tck")]) == 2
    assert "error: -o: cannot write" in capsys.readouterr().err
    assert not (work / "missing").exists()


def test_a_response_bound_for_an_action_no_rule_does_is_an_error(tmp_path, capsys):
    (tmp_path / "two.circa").write_text(
        "EVENT on PRECONDS: ((x nil)) POSTCONDS: ((x T))\n"
        "ACTION a PRECONDS: ((x T)) POSTCONDS: ((x nil)) WORST-CASE-EXEC-TIME: 1 [s]\n"
        "ACTION b PRECONDS: ((x T)) POSTCONDS: ((x nil)) WORST-CASE-EXEC-TIME: 1 [s]\n")
    plan = tmp_path / "p.yaml"
    plan.write_text("domain: two.circa\ncontroller:\n  - when: {x: T}\n    do: a\nresponse:\n  b: 5s\n")
    assert main(["lint", str(plan)]) == 2
    err = capsys.readouterr().err
    assert f"{plan}:6:" in err and "no rule does b" in err


# -- found by adversarial QA: outputs are refused before any work, verdicts are not bad input

def test_an_option_the_command_lacks_is_named_with_that_commands_usage(work, capsys):
    assert main(["synth", str(work / "emergency.circa"), "--engine", "zone", "-o", str(work / "p.yaml")]) == 2
    err = capsys.readouterr().err
    assert "'synth' has no such option" in err and "usage: circa-verify synth" in err
    assert not (work / "p.yaml").exists()
    assert main([str(work / "emergency.yaml"), "--no-crt"]) == 2
    assert "did you mean --no-cert" in capsys.readouterr().err


def test_simulate_rejects_an_unknown_time_unit(work, capsys):
    for option in ("--horizon", "--event-mean", "--temporal-mean"):
        assert main(["simulate", str(work / "emergency.yaml"), "--runs", "2", option, "5min"]) == 2
        err = capsys.readouterr().err
        assert f"{option} '5min' is not a time: unknown time unit 'min'" in err and "Traceback" not in err


def test_uppaal_model_and_query_paths_are_checked_before_writing(work, capsys):
    plan = str(work / "emergency.yaml")
    # -o NAME.q would put the model where its query goes
    assert main(["export", plan, "--to", "uppaal", "-o", str(work / "m.q")]) == 2
    assert "would both be" in capsys.readouterr().err
    assert not (work / "m.q").exists()
    # an existing query file stops the export before the model is written
    (work / "m.q").write_text("mine\n")
    assert main(["export", plan, "--to", "uppaal", "-o", str(work / "m.xml")]) == 2
    assert "m.q exists already" in capsys.readouterr().err
    assert not (work / "m.xml").exists() and (work / "m.q").read_text() == "mine\n"
    assert main(["export", plan, "--to", "uppaal", "-o", str(work / "m.xml"), "--force"]) == 0
    assert (work / "m.xml").exists() and "A[]" in (work / "m.q").read_text()


def test_pictures_onto_the_domain_are_refused_after_the_verdict(work, capsys):
    domain = work / "emergency.circa"
    before = domain.read_text()
    assert main([str(work / "emergency.yaml"), "--dot", str(domain), "--no-cert"]) == 2
    captured = capsys.readouterr()
    assert "refusing to" in captured.err and "emergency.circa" in captured.err and "--dot" in captured.err
    assert "verified" in captured.out
    assert domain.read_text() == before


def test_taps_output_of_an_unschedulable_plan_is_a_verdict_not_bad_input(work, capsys, tmp_path):
    taps_data = Path(__file__).parent / "cases"
    shutil.copy(taps_data / "puma-tight.yaml", work / "puma-tight.yaml")
    shutil.copy(taps_data / "puma-tight.circa", work / "puma-tight.circa")
    out = work / "out.yaml"
    assert main(["taps", str(work / "puma-tight.yaml"), "-o", str(out)]) == 1
    assert "nothing written" in capsys.readouterr().err
    assert not out.exists()


def test_check_locates_a_broken_certificate(work, capsys):
    broken = work / "broken.cert.json"
    broken.write_text('{"engine": "latency",\n  oops}\n')
    assert main(["check", str(broken)]) == 2
    err = capsys.readouterr().err
    assert f"{broken}:2:3: error:" in err and "Traceback" not in err
    assert main(["check", str(work)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_quiet_is_one_line_for_taps_and_synth(work, capsys):
    assert main(["taps", str(work / "emergency.yaml"), "--quiet"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines == [f"{work / 'emergency.yaml'}: 1 TAPs, loop 0: schedulable"]
    assert main(["synth", str(work / "emergency.circa"), "-o", str(work / "s.yaml"), "--quiet"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("PLAN FOUND: 1 TAPs")


def test_check_goes_on_after_a_bad_file_and_speaks_json(work, capsys):
    cert = work / "emergency.cert.json"
    assert main([str(work / "emergency.yaml"), "--cert", str(cert)]) == 0
    capsys.readouterr()
    missing = work / "missing.cert.json"
    assert main(["check", str(missing), str(cert), "--format", "json"]) == 2
    captured = capsys.readouterr()
    entries = json.loads(captured.out)
    assert [(e["file"], e["kind"], e["valid"]) for e in entries] == \
        [(str(missing), "bad input", False), (str(cert), "certificate", True)]
    assert "missing.cert.json" in captured.err


# -- found by QA of this release's own features

def test_taps_of_a_plan_without_controller_is_bad_input(work, capsys):
    (work / "open.yaml").write_text("domain: emergency.circa\n")
    assert main(["taps", str(work / "open.yaml")]) == 2
    err = capsys.readouterr().err
    assert "has no controller to compile" in err and "synth" in err and "Traceback" not in err


def test_a_text_report_file_keeps_every_plan(work, capsys):
    (work / "open.yaml").write_text("domain: emergency.circa\n")
    (work / "tight.circa").write_text((work / "emergency.circa").read_text().replace("30 [seconds]", "1 [seconds]"))
    (work / "hopeless.yaml").write_text("domain: tight.circa\n")
    report = work / "report.txt"
    plans = [str(work / n) for n in ("emergency.yaml", "bad-name.yaml", "hopeless.yaml")]
    assert main(plans + ["--no-cert", "-o", str(report)]) == 2
    capsys.readouterr()
    text = report.read_text()
    assert f"{work / 'emergency.yaml'}: verified" in text
    assert f"{work / 'bad-name.yaml'}: BAD INPUT" in text and "did you mean" in text
    assert f"{work / 'hopeless.yaml'}: NO PLAN FOUND" in text


def test_verify_never_writes_over_a_domain_or_plan(work, capsys):
    keep = work / "keep.yaml"
    keep.write_text("domain: emergency.circa\n")
    for option in ("-o", "--cert", "--dot"):
        assert main([str(work / "emergency.yaml"), option, str(keep)]) == 2
        assert "refusing to write over" in capsys.readouterr().err
    assert keep.read_text() == "domain: emergency.circa\n"


def test_a_replay_that_does_not_fit_is_bad_input_not_a_pass(work, capsys):
    trace = work / "cex.json"
    assert main([str(work / "emergency-tie.yaml"), "--engine", "zone", "--format", "json", "-o", str(trace),
                 "--no-cert"]) == 1
    assert main(["simulate", str(work / "emergency-tie.yaml"), "--replay", str(trace)]) == 1   # it replays
    data = json.loads(trace.read_text())
    for step in data["trace"]["steps"]:
        step["delay"] = None                          # a run without its delays: no exact timed run
    trace.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["simulate", str(work / "emergency-tie.yaml"), "--replay", str(trace)]) == 2
    assert "does not replay" in capsys.readouterr().err


def test_quiet_no_plan_is_one_line(work, capsys):
    (work / "tight.circa").write_text((work / "emergency.circa").read_text().replace("30 [seconds]", "1 [seconds]"))
    (work / "hopeless.yaml").write_text("domain: tight.circa\n")
    assert main([str(work / "hopeless.yaml"), "--quiet"]) == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{work / 'hopeless.yaml'}: NO PLAN FOUND")
